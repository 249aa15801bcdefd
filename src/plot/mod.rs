//! Figures: Pareto fronts, convergence, grasps, snapshots and metric comparisons, as PNG or
//! SVG (by the output's extension) with an embedded font (DejaVu Sans, registered at first
//! use), so they render on a machine with no fonts installed.
//!
//! Each figure is a plain-data type implementing [`Figure`]; [`render`] draws it to a file.
//!
//! ```
//! use graspswarm::plot::{render, FrontFigure, FrontSeries, Size};
//! let fig = FrontFigure {
//!     title: "ZDT1".into(),
//!     labels: vec!["f1".into(), "f2".into()],
//!     series: vec![FrontSeries {
//!         name: "smpso".into(),
//!         front: vec![vec![0.0, 1.0], vec![0.25, 0.5], vec![1.0, 0.0]],
//!         dominated: vec![vec![0.8, 0.9]],
//!     }],
//!     reference: None,
//! };
//! let path = std::env::temp_dir().join(format!("gs-doc-front-{}.svg", std::process::id()));
//! render(&fig, &path, Size::default()).unwrap();
//! assert!(std::fs::read_to_string(&path).unwrap().contains("<svg"));
//! std::fs::remove_file(&path).unwrap();
//! ```

mod convergence;
mod front;
mod grasp;
mod metrics;

pub use convergence::{ConvergenceFigure, ConvergenceGroup, ConvergenceRun};
pub use front::{FrontFigure, FrontSeries};
pub use grasp::{GraspFigure, GraspPanel, SnapshotsFigure, View};
pub use metrics::{spearman, MetricsFigure};

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Figure size in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
}

impl Default for Size {
    fn default() -> Self {
        Size {
            width: 1000,
            height: 750,
        }
    }
}

/// A drawing failure, as text (plotters' errors are generic over the backend).
pub type DrawResult = std::result::Result<(), String>;

/// Something that can be drawn on any plotters backend.
pub trait Figure {
    /// Draw onto the whole area.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// Map a plotters error to text.
pub(crate) fn e<T: std::fmt::Debug>(err: T) -> String {
    format!("{err:?}")
}

/// Register the embedded font once.
pub fn register_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // DejaVu Sans is valid TrueType; registration cannot fail on it.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Draw a figure into `path`: `.png` or `.svg`.
pub fn render(fig: &impl Figure, path: &Path, size: Size) -> Result<()> {
    register_fonts();
    let bad = |reason: String| Error::Plot {
        path: path.to_path_buf(),
        reason,
    };
    if size.width < 100 || size.height < 100 || size.width > 20_000 || size.height > 20_000 {
        return Err(bad(format!(
            "size {}x{} is outside 100..20000 pixels",
            size.width, size.height
        )));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            return Err(bad(format!("folder {} does not exist", dir.display())));
        }
    }
    let ext = path
        .extension()
        .and_then(|x| x.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => {
            let root = BitMapBackend::new(path, (size.width, size.height)).into_drawing_area();
            root.fill(&WHITE).map_err(|x| bad(e(x)))?;
            fig.draw(&root).map_err(bad)?;
            root.present().map_err(|x| bad(e(x)))?;
        }
        Some("svg") => {
            let root = SVGBackend::new(path, (size.width, size.height)).into_drawing_area();
            root.fill(&WHITE).map_err(|x| bad(e(x)))?;
            fig.draw(&root).map_err(bad)?;
            root.present().map_err(|x| bad(e(x)))?;
        }
        _ => {
            return Err(bad(
                "unknown image format (expected a .png or .svg file name)".into(),
            ))
        }
    }
    Ok(())
}

/// An axis label with units for an objective or metric name.
pub fn axis_label(name: &str) -> String {
    let (base, neg) = match name.strip_prefix('-') {
        Some(b) => (b, true),
        None => (name, false),
    };
    let text = match base {
        "stability" => "stability index Q (0 best)".to_string(),
        "mngf" => "max normal grasping force (N)".to_string(),
        "epsilon-l1" | "epsilon-linf" | "epsilon-l1-lin" => format!("{base} (wrench-space radius)"),
        "sigma-min" => "sigma-min of G".to_string(),
        "isotropy" => "isotropy sigma-min/sigma-max".to_string(),
        "force-closure" => "force closure (1 = yes)".to_string(),
        "hypervolume" => "hypervolume".to_string(),
        other => other.to_string(),
    };
    if neg {
        format!("-{text}")
    } else {
        text
    }
}

/// A padded range covering values (finite ones only); `(0, 1)` when there are none.
pub(crate) fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-3)
    };
    (lo - pad, hi + pad)
}

/// The n-th of a colour-blind-safe palette (Okabe-Ito, then plotters' Palette99).
pub(crate) fn color(i: usize) -> RGBColor {
    const OKABE_ITO: [RGBColor; 7] = [
        RGBColor(0, 114, 178),
        RGBColor(213, 94, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(230, 159, 0),
        RGBColor(86, 180, 233),
        RGBColor(120, 120, 120),
    ];
    if i < OKABE_ITO.len() {
        OKABE_ITO[i]
    } else {
        let c = Palette99::pick(i).to_rgba();
        RGBColor(c.0, c.1, c.2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_labels() {
        assert_eq!(range([1.0, 3.0].into_iter()), (0.9, 3.1));
        assert_eq!(range(std::iter::empty()), (0.0, 1.0));
        assert_eq!(range([f64::NAN, 2.0].into_iter()), (1.0, 3.0));
        assert_eq!(axis_label("mngf"), "max normal grasping force (N)");
        assert!(axis_label("-epsilon-l1").starts_with("-epsilon-l1"));
    }
}

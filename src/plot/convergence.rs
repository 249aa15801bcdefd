//! Convergence: hypervolume and the best value of each objective against evaluations, for
//! one or several runs; runs that share a configuration (different seeds) are drawn as their
//! median with a min-max band.

use super::{axis_label, color, e, range, DrawResult, Figure};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One run's history.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConvergenceRun {
    /// Evaluations at each history row.
    pub evaluations: Vec<f64>,
    /// Hypervolume at each row (`None` when undefined).
    pub hypervolume: Vec<Option<f64>>,
    /// Best value per objective at each row (empty rows when nothing was feasible).
    pub best: Vec<Vec<f64>>,
}

/// Runs of one configuration.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConvergenceGroup {
    /// Legend entry (e.g. `smpso on sphere, 5 seeds`).
    pub name: String,
    /// The runs.
    pub runs: Vec<ConvergenceRun>,
}

/// A convergence figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConvergenceFigure {
    /// Title.
    pub title: String,
    /// Objective names.
    pub objectives: Vec<String>,
    /// The groups.
    pub groups: Vec<ConvergenceGroup>,
}

/// Median, minimum and maximum over runs at each row index (rows where a run has a value).
fn band(
    runs: &[ConvergenceRun],
    value: impl Fn(&ConvergenceRun, usize) -> Option<f64>,
) -> Vec<(f64, f64, f64, f64)> {
    let rows = runs.iter().map(|r| r.evaluations.len()).max().unwrap_or(0);
    let mut out = Vec::new();
    for i in 0..rows {
        let mut v: Vec<f64> = runs
            .iter()
            .filter_map(|r| value(r, i))
            .filter(|x| x.is_finite())
            .collect();
        let ev: Vec<f64> = runs
            .iter()
            .filter_map(|r| r.evaluations.get(i).copied())
            .collect();
        if v.is_empty() || ev.is_empty() {
            continue;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        let x = ev.iter().sum::<f64>() / ev.len() as f64;
        out.push((x, median, v[0], v[n - 1]));
    }
    out
}

impl ConvergenceFigure {
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        label: &str,
        value: &dyn Fn(&ConvergenceRun, usize) -> Option<f64>,
        legend: bool,
    ) -> DrawResult {
        let bands: Vec<Vec<(f64, f64, f64, f64)>> =
            self.groups.iter().map(|g| band(&g.runs, value)).collect();
        let (x0, x1) = range(bands.iter().flatten().map(|b| b.0));
        let (y0, y1) = range(bands.iter().flatten().flat_map(|b| [b.2, b.3]));
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(70)
            .build_cartesian_2d(x0.max(0.0)..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("evaluations")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_desc(label)
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .x_labels(8)
            .y_labels(5)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        for (k, (g, b)) in self.groups.iter().zip(&bands).enumerate() {
            let c = color(k);
            if g.runs.len() > 1 && !b.is_empty() {
                let mut poly: Vec<(f64, f64)> = b.iter().map(|p| (p.0, p.3)).collect();
                poly.extend(b.iter().rev().map(|p| (p.0, p.2)));
                chart
                    .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.2).filled())))
                    .map_err(e)?;
            }
            let what = if g.runs.len() > 1 {
                format!("{} (median of {}, min-max band)", g.name, g.runs.len())
            } else {
                g.name.clone()
            };
            chart
                .draw_series(LineSeries::new(
                    b.iter().map(|p| (p.0, p.1)),
                    c.stroke_width(2),
                ))
                .map_err(e)?
                .label(what)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2))
                });
        }
        if legend {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .label_font(("sans-serif", 13))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(e)?;
        }
        Ok(())
    }
}

impl Figure for ConvergenceFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let area = area.titled(&self.title, ("sans-serif", 24)).map_err(e)?;
        let panels = 1 + self.objectives.len();
        let cells = area.split_evenly((panels, 1));
        self.panel(
            &cells[0],
            "hypervolume",
            &|r, i| r.hypervolume.get(i).copied().flatten(),
            true,
        )?;
        for (k, name) in self.objectives.iter().enumerate() {
            let label = format!("best {}", axis_label(name));
            self.panel(
                &cells[k + 1],
                &label,
                &|r, i| r.best.get(i).and_then(|b| b.get(k)).copied(),
                false,
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_is_median_min_max() {
        let run = |v: [f64; 2]| ConvergenceRun {
            evaluations: vec![100.0, 200.0],
            hypervolume: v.iter().map(|x| Some(*x)).collect(),
            best: vec![],
        };
        let runs = vec![run([1.0, 4.0]), run([3.0, 2.0]), run([2.0, 9.0])];
        let b = band(&runs, |r, i| r.hypervolume[i]);
        assert_eq!(b, vec![(100.0, 2.0, 1.0, 3.0), (200.0, 4.0, 2.0, 9.0)]);
        let even = band(&runs[..2], |r, i| r.hypervolume[i]);
        assert_eq!(even[0], (100.0, 2.0, 1.0, 3.0));
    }
}

//! The metric comparison figure: a scatter-plot matrix of quality metrics over many grasps,
//! a histogram on the diagonal, and Spearman's rank correlation on every panel.

use super::{color, e, range, DrawResult, Figure};

/// A short axis label for a panel of the matrix.
fn short_label(name: &str) -> String {
    match name {
        "stability" => "stability Q".into(),
        "mngf" => "mngf (N)".into(),
        n => n.to_string(),
    }
}
use plotters::coord::Shift;
use plotters::prelude::*;

/// Spearman's rank correlation of paired samples (average ranks for ties); `None` with fewer
/// than 3 pairs or a constant sample.
///
/// ```
/// use graspswarm::plot::spearman;
/// // d^2 = 0 + 1 + 1 + 0: rho = 1 - 6 * 2 / (4 * 15) = 0.8.
/// let r = spearman(&[1.0, 2.0, 3.0, 4.0], &[1.0, 3.0, 2.0, 4.0]).unwrap();
/// assert!((r - 0.8).abs() < 1e-12);
/// ```
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 3 {
        return None;
    }
    let rx = ranks(x);
    let ry = ranks(y);
    let n = x.len() as f64;
    let (mx, my) = (rx.iter().sum::<f64>() / n, ry.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    if sxx <= 0.0 || syy <= 0.0 {
        return None;
    }
    Some(sxy / (sxx * syy).sqrt())
}

/// Ranks 1..n, ties sharing their average rank.
fn ranks(v: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && v[idx[j + 1]].total_cmp(&v[idx[i]]).is_eq() {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0 + 1.0;
        for k in &idx[i..=j] {
            r[*k] = avg;
        }
        i = j + 1;
    }
    r
}

/// A scatter-plot matrix of metrics.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MetricsFigure {
    /// Title.
    pub title: String,
    /// Metric names.
    pub names: Vec<String>,
    /// One row per grasp, a value (or none) per metric.
    pub rows: Vec<Vec<Option<f64>>>,
    /// At most this many points drawn per panel (an even stride; correlations use all).
    pub max_points: usize,
}

impl MetricsFigure {
    fn pairs(&self, i: usize, j: usize) -> (Vec<f64>, Vec<f64>) {
        self.rows
            .iter()
            .filter_map(|r| Some((r.get(i).copied().flatten()?, r.get(j).copied().flatten()?)))
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .unzip()
    }
}

impl Figure for MetricsFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let area = area
            .titled(
                &format!("{} ({} grasps)", self.title, self.rows.len()),
                ("sans-serif", 22),
            )
            .map_err(e)?;
        let k = self.names.len().max(1);
        let cells = area.split_evenly((k, k));
        let font = if k > 5 { 10 } else { 12 };
        for i in 0..k {
            for j in 0..k {
                let cell = &cells[i * k + j];
                // Row i is the y metric, column j the x metric.
                let (xs, ys) = self.pairs(j, i);
                let (x0, x1) = range(xs.iter().copied());
                let label_x = if i == k - 1 {
                    short_label(&self.names[j])
                } else {
                    String::new()
                };
                let label_y = if j == 0 {
                    short_label(&self.names[i])
                } else {
                    String::new()
                };
                if i == j {
                    let bins = 20usize;
                    let mut counts = vec![0u32; bins];
                    for v in &xs {
                        let b = (((v - x0) / (x1 - x0)) * bins as f64).floor() as isize;
                        counts[b.clamp(0, bins as isize - 1) as usize] += 1;
                    }
                    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.1;
                    let mut chart = ChartBuilder::on(cell)
                        .margin(4)
                        .x_label_area_size(if i == k - 1 { 2 * font + 8 } else { font + 6 })
                        .y_label_area_size(if j == 0 { 3 * font + 22 } else { 3 * font })
                        .caption(&self.names[i], ("sans-serif", font + 1))
                        .build_cartesian_2d(x0..x1, 0.0..top)
                        .map_err(e)?;
                    chart
                        .configure_mesh()
                        .disable_mesh()
                        .x_labels(4)
                        .y_labels(3)
                        .x_desc(label_x)
                        .y_desc(if j == 0 {
                            "count".to_string()
                        } else {
                            String::new()
                        })
                        .y_label_formatter(&|v| format!("{v:.0}"))
                        .label_style(("sans-serif", font))
                        .draw()
                        .map_err(e)?;
                    let wbin = (x1 - x0) / bins as f64;
                    chart
                        .draw_series(counts.iter().enumerate().map(|(b, c)| {
                            let l = x0 + b as f64 * wbin;
                            Rectangle::new(
                                [(l, 0.0), (l + wbin, *c as f64)],
                                color(0).mix(0.6).filled(),
                            )
                        }))
                        .map_err(e)?;
                    continue;
                }
                let (y0, y1) = range(ys.iter().copied());
                let rho = spearman(&xs, &ys);
                let mut chart = ChartBuilder::on(cell)
                    .margin(4)
                    .x_label_area_size(if i == k - 1 { 2 * font + 8 } else { font + 6 })
                    .y_label_area_size(if j == 0 { 3 * font + 22 } else { 3 * font })
                    .caption(
                        rho.map_or("rho = -".to_string(), |r| format!("Spearman rho = {r:.2}")),
                        ("sans-serif", font + 1),
                    )
                    .build_cartesian_2d(x0..x1, y0..y1)
                    .map_err(e)?;
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .x_labels(4)
                    .y_labels(4)
                    .x_desc(label_x)
                    .y_desc(label_y)
                    .label_style(("sans-serif", font))
                    .draw()
                    .map_err(e)?;
                let stride = xs.len().div_ceil(self.max_points.max(1)).max(1);
                let c = color(0);
                if xs.len() / stride > 3000 {
                    chart
                        .draw_series(
                            xs.iter()
                                .zip(&ys)
                                .step_by(stride)
                                .map(|(a, b)| Pixel::new((*a, *b), c.mix(0.5))),
                        )
                        .map_err(e)?;
                } else {
                    chart
                        .draw_series(
                            xs.iter()
                                .zip(&ys)
                                .step_by(stride)
                                .map(|(a, b)| Circle::new((*a, *b), 2, c.mix(0.5).filled())),
                        )
                        .map_err(e)?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spearman_against_hand_values() {
        // Monotone: 1 and -1.
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        let sq: Vec<f64> = x.iter().map(|v| v * v * v).collect();
        assert!((spearman(&x, &sq).unwrap() - 1.0).abs() < 1e-12);
        let neg: Vec<f64> = x.iter().map(|v| -v).collect();
        assert!((spearman(&x, &neg).unwrap() + 1.0).abs() < 1e-12);
        // Ties: ranks x = [1, 2.5, 2.5, 4], y = [1, 2, 3, 4]; rho = 4.5 / sqrt(4.5 * 5).
        let r = spearman(&[1.0, 2.0, 2.0, 3.0], &[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert!((r - 4.5 / (4.5f64 * 5.0).sqrt()).abs() < 1e-12);
        assert_eq!(spearman(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]), None);
        assert_eq!(spearman(&[1.0, 2.0], &[1.0, 2.0]), None);
        assert_eq!(ranks(&[3.0, 1.0, 3.0, 2.0]), vec![3.5, 1.0, 3.5, 2.0]);
    }
}

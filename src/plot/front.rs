//! The Pareto front of one or several runs: objectives on labelled axes, the non-dominated
//! points joined, dominated archive members faint, the true front (benchmarks) in grey; for
//! three or more objectives a matrix of pairwise projections.

use super::{axis_label, color, e, range, DrawResult, Figure};
use crate::db::GraspRecord;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// One run's (or group's) points.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontSeries {
    /// Legend entry.
    pub name: String,
    /// Non-dominated feasible objective vectors.
    pub front: Vec<Vec<f64>>,
    /// Other archive members (dominated or infeasible), drawn faint.
    pub dominated: Vec<Vec<f64>>,
}

impl FrontSeries {
    /// Split an archive of minimised objective vectors into its non-dominated feasible points
    /// (rank 0, violation 0) and the rest, each objective multiplied by its sign in `signs`
    /// (-1 shows a negated higher-is-better metric with its own sign). A member with an
    /// objective without a value (`None`) is left out: there is nothing to draw for it.
    ///
    /// ```
    /// use graspswarm::plot::FrontSeries;
    /// let pts = vec![
    ///     vec![Some(0.1), Some(-2.0)],
    ///     vec![Some(0.3), Some(-1.0)],
    ///     vec![Some(0.4), Some(-3.0)],
    ///     vec![Some(0.2), None],
    /// ];
    /// let s = FrontSeries::from_archive("run".into(), &pts, &[0, 0, 1, 0], &[0.0, 0.0, 0.0, 1e-4], &[1.0, -1.0]);
    /// assert_eq!(s.front, vec![vec![0.1, 2.0], vec![0.3, 1.0]]);
    /// assert_eq!(s.dominated, vec![vec![0.4, 3.0]]);
    /// ```
    pub fn from_archive(
        name: String,
        points: &[Vec<Option<f64>>],
        ranks: &[usize],
        cv: &[f64],
        signs: &[f64],
    ) -> Self {
        let members = (points.iter().zip(ranks).zip(cv)).map(|((f, r), c)| {
            let natural = f.iter().zip(signs).map(|(v, s)| v.map(|v| v * s)).collect();
            (natural, *r == 0 && *c <= 0.0)
        });
        FrontSeries::split(name, members)
    }

    /// The points of stored grasp records (one run's archive, as [`crate::db`] or
    /// [`crate::plan`] gives them): the `objectives`' metric values with their own signs,
    /// feasible Pareto-rank-0 grasps on the front, the others faint, grasps without a value
    /// of some objective left out.
    ///
    /// ```
    /// use graspswarm::db::{GraspRecord, MetricRecord};
    /// use graspswarm::plot::FrontSeries;
    /// let g = |rank, feasible, s: f64, m: Option<f64>| GraspRecord {
    ///     pareto_rank: rank, feasible,
    ///     metrics: vec![
    ///         MetricRecord { metric: "stability".into(), value: Some(s), status: "ok".into() },
    ///         MetricRecord { metric: "mngf".into(), value: m, status: "ok".into() },
    ///     ],
    ///     ..serde_json::from_str(r#"{"dofs": [], "wrist": {"xyz": [0,0,0], "quat_wxyz": [1,0,0,0]},
    ///         "quality_input": {"contacts": []}, "fingers": [], "feasible": true, "violation": 0,
    ///         "objectives": [], "pareto_rank": 0, "metrics": []}"#).unwrap()
    /// };
    /// let records = [g(0, true, 0.1, Some(2.0)), g(1, true, 0.3, Some(3.0)), g(0, false, 0.2, None)];
    /// let s = FrontSeries::from_records("seed 1".into(), &records, &["stability", "mngf"]);
    /// assert_eq!((s.front, s.dominated), (vec![vec![0.1, 2.0]], vec![vec![0.3, 3.0]]));
    /// ```
    pub fn from_records(name: String, records: &[GraspRecord], objectives: &[&str]) -> Self {
        let members = records.iter().map(|g| {
            let values = objectives.iter().map(|o| g.metric(o)).collect();
            (values, g.feasible && g.pareto_rank == 0)
        });
        FrontSeries::split(name, members)
    }

    /// Members (their points, `None` without a value to draw, and whether each is on the
    /// front) into the series' two lists.
    fn split(name: String, members: impl Iterator<Item = (Option<Vec<f64>>, bool)>) -> Self {
        let (mut front, mut dominated) = (Vec::new(), Vec::new());
        for (point, on_front) in members {
            match point {
                Some(p) if on_front => front.push(p),
                Some(p) => dominated.push(p),
                None => {}
            }
        }
        FrontSeries {
            name,
            front,
            dominated,
        }
    }
}

/// A front figure.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontFigure {
    /// Title.
    pub title: String,
    /// Objective names (axis labels get units from [`axis_label`]).
    pub labels: Vec<String>,
    /// The series.
    pub series: Vec<FrontSeries>,
    /// The true front, if known.
    pub reference: Option<Vec<Vec<f64>>>,
}

impl FrontFigure {
    /// One series of grasp records ([`FrontSeries::from_records`]) on axes named by
    /// `objectives`.
    pub fn from_records(title: &str, records: &[GraspRecord], objectives: &[&str]) -> Self {
        FrontFigure {
            title: title.into(),
            labels: objectives.iter().map(|o| o.to_string()).collect(),
            series: vec![FrontSeries::from_records(title.into(), records, objectives)],
            reference: None,
        }
    }

    fn objectives(&self) -> usize {
        self.labels.len().max(
            self.series
                .iter()
                .flat_map(|s| s.front.iter().chain(&s.dominated))
                .map(Vec::len)
                .max()
                .unwrap_or(2),
        )
    }

    fn values(&self, k: usize) -> impl Iterator<Item = f64> + '_ {
        self.series
            .iter()
            .flat_map(|s| s.front.iter().chain(&s.dominated))
            .chain(self.reference.iter().flatten())
            .filter_map(move |p| p.get(k).copied())
    }

    fn label(&self, k: usize) -> String {
        self.labels
            .get(k)
            .map_or(format!("f{}", k + 1), |l| axis_label(l))
    }

    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        (i, j): (usize, usize),
        legend: bool,
        font: u32,
    ) -> DrawResult {
        let (x0, x1) = range(self.values(i));
        let (y0, y1) = range(self.values(j));
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(font * 2 + 6)
            .y_label_area_size(font * 3 + 20)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(self.label(i))
            .y_desc(self.label(j))
            .label_style(("sans-serif", font))
            .axis_desc_style(("sans-serif", font + 2))
            .x_labels(6)
            .y_labels(6)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        let pick = |p: &Vec<f64>| (p.get(i).copied(), p.get(j).copied());
        if let Some(r) = &self.reference {
            let mut pts: Vec<(f64, f64)> = r
                .iter()
                .filter_map(|p| match pick(p) {
                    (Some(a), Some(b)) => Some((a, b)),
                    _ => None,
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let grey = RGBColor(150, 150, 150);
            if self.objectives() == 2 {
                chart
                    .draw_series(LineSeries::new(pts, grey.stroke_width(2)))
                    .map_err(e)?
                    .label("true front")
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], grey));
            } else {
                chart
                    .draw_series(pts.into_iter().map(|p| Pixel::new(p, grey)))
                    .map_err(e)?;
            }
        }
        for (k, s) in self.series.iter().enumerate() {
            let c = color(k);
            let faint = c.mix(0.25);
            let dominated: Vec<(f64, f64)> = s
                .dominated
                .iter()
                .filter_map(|p| match pick(p) {
                    (Some(a), Some(b)) => Some((a, b)),
                    _ => None,
                })
                .collect();
            chart
                .draw_series(
                    dominated
                        .into_iter()
                        .map(|p| Circle::new(p, 3, faint.filled())),
                )
                .map_err(e)?;
            let mut front: Vec<(f64, f64)> = s
                .front
                .iter()
                .filter_map(|p| match pick(p) {
                    (Some(a), Some(b)) => Some((a, b)),
                    _ => None,
                })
                .collect();
            front.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.total_cmp(&a.1)));
            if self.objectives() == 2 {
                chart
                    .draw_series(LineSeries::new(front.clone(), c.stroke_width(1)))
                    .map_err(e)?;
            }
            let size = if front.len() > 2000 { 2 } else { 4 };
            chart
                .draw_series(front.into_iter().map(|p| Circle::new(p, size, c.filled())))
                .map_err(e)?
                .label(format!("{} ({} non-dominated)", s.name, s.front.len()))
                .legend(move |(x, y)| Circle::new((x + 8, y), 4, c.filled()));
        }
        if self.reference.is_none() && self.series.iter().all(|s| s.front.is_empty()) {
            // Say why the panel is empty rather than leave a blank plot.
            let style = TextStyle::from(("sans-serif", font + 4).into_font())
                .color(&RGBColor(110, 110, 110))
                .pos(Pos::new(HPos::Center, VPos::Center));
            let centre = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
            chart
                .draw_series(std::iter::once(Text::new(
                    "no feasible grasp",
                    centre,
                    style,
                )))
                .map_err(e)?;
        }
        if legend {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", font))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(e)?;
        }
        Ok(())
    }
}

impl Figure for FrontFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let area = area.titled(&self.title, ("sans-serif", 24)).map_err(e)?;
        let m = self.objectives();
        if m <= 2 {
            return self.panel(&area, (0, 1), true, 15);
        }
        // Pairwise projections: panel (r, c) shows objective c against objective r.
        let cells = area.split_evenly((m - 1, m - 1));
        for r in 1..m {
            for c in 0..r {
                let cell = &cells[(r - 1) * (m - 1) + c];
                self.panel(cell, (c, r), r == 1 && c == 0, 12)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run without a feasible grasp gets a caption saying so, not a blank panel; a run with
    /// some gets none.
    #[test]
    fn an_empty_front_says_there_is_no_feasible_grasp() {
        let dir = std::env::temp_dir().join(format!("gs-front-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let svg = |front: Vec<Vec<f64>>| {
            let fig = FrontFigure {
                title: "t".into(),
                labels: vec!["stability".into(), "mngf".into()],
                series: vec![FrontSeries {
                    name: "run 1".into(),
                    front,
                    dominated: vec![vec![0.5, 2.0]],
                }],
                reference: None,
            };
            let path = dir.join("f.svg");
            super::super::render(&fig, &path, super::super::Size::default()).unwrap();
            std::fs::read_to_string(&path).unwrap()
        };
        assert!(svg(Vec::new()).contains("no feasible grasp"));
        assert!(!svg(vec![vec![0.2, 1.0]]).contains("no feasible grasp"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

//! From the swarm's solutions to the database's plain records: a grasp's record (its
//! objectives only, or every metric), a run's history row, and the observer that keeps the
//! history as the run goes (in memory, or straight into a [`Database`]).

use crate::db::{Database, GraspRecord, HistoryRow, MetricRecord, WristRecord};
use crate::grasp::{Grasp, GraspProblem, Workspace};
use crate::mopso::{indicators::hypervolume, Observer, Problem, Progress, Solution};
use crate::quality::input::ContactsFile;
use crate::quality::{Metric, MetricValue};

/// The record of an evaluated grasp with its objectives' metrics only (cheap: for history
/// snapshots).
pub fn brief_record(problem: &GraspProblem, g: &Grasp, pareto_rank: usize) -> GraspRecord {
    let objectives = &problem.settings().objectives;
    record(
        problem,
        g,
        pareto_rank,
        objectives.iter().copied().zip(&g.metrics),
    )
}

/// The full record: every metric this build evaluates ([`Metric::available`]), computed on
/// the grasp's contacts.
pub fn full_record(problem: &GraspProblem, g: &Grasp, pareto_rank: usize) -> GraspRecord {
    let values: Vec<(Metric, MetricValue)> = (Metric::available().into_iter())
        .filter_map(|m| Some((m, m.metric()?.evaluate(&g.contacts, problem.context()))))
        .collect();
    record(problem, g, pareto_rank, values.iter().map(|(m, v)| (*m, v)))
}

fn record<'a>(
    problem: &GraspProblem,
    g: &Grasp,
    pareto_rank: usize,
    metrics: impl Iterator<Item = (Metric, &'a MetricValue)>,
) -> GraspRecord {
    GraspRecord {
        id: None,
        run: None,
        hand: None,
        object: None,
        dofs: g.dofs.clone(),
        wrist: WristRecord::from_iso(&g.wrist),
        quality_input: ContactsFile::from_contacts(&g.contacts, problem.context()),
        fingers: (g.contacts.iter())
            .map(|c| problem.hand().fingers()[c.finger].name.clone())
            .collect(),
        feasible: g.violation <= 0.0,
        violation: g.violation,
        objectives: g.objectives.clone(),
        pareto_rank,
        metrics: metrics
            .map(|(m, v)| MetricRecord {
                metric: m.name().to_string(),
                value: v.value,
                status: v.status.name().into(),
            })
            .collect(),
    }
}

/// Full records of a final archive (every metric, in parallel on the current rayon pool),
/// with Pareto ranks, sorted by violation then the first objective.
pub fn archive_records(problem: &GraspProblem, archive: &[Solution]) -> Vec<GraspRecord> {
    use rayon::prelude::*;
    let f: Vec<Vec<f64>> = archive.iter().map(|s| s.f.clone()).collect();
    let cv: Vec<f64> = archive.iter().map(|s| s.cv).collect();
    let ranks = crate::mopso::pareto_ranks(&f, &cv);
    let mut records: Vec<GraspRecord> = archive
        .par_iter()
        .zip(ranks.par_iter())
        .map_init(
            || problem.new_workspace(),
            |ws, (s, r)| full_record(problem, &problem.grasp(&s.x, ws), *r),
        )
        .collect();
    records.sort_by(|a, b| {
        (a.violation.total_cmp(&b.violation))
            .then_with(|| a.objectives[0].total_cmp(&b.objectives[0]))
    });
    records
}

/// One history row: archive size, feasible count, best values, hypervolume (of the feasible
/// members inside `reference`), and the best member's brief record (least violation, then
/// first objective, feasible or not: the snapshot `plot snapshots` draws).
pub fn history_row(
    problem: &GraspProblem,
    ws: &mut Workspace,
    reference: Option<&[f64]>,
    p: &Progress,
    front: &[Solution],
) -> HistoryRow {
    let feasible: Vec<&Solution> = front.iter().filter(|s| s.is_feasible()).collect();
    let m = problem.num_objectives();
    let best: Vec<f64> = if feasible.is_empty() {
        Vec::new()
    } else {
        (0..m)
            .map(|k| {
                feasible
                    .iter()
                    .map(|s| s.f[k])
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    };
    let hypervolume = reference.map(|r| {
        let pts: Vec<Vec<f64>> = (feasible.iter())
            .filter(|s| s.f.iter().zip(r).all(|(a, b)| a < b))
            .map(|s| s.f.clone())
            .collect();
        hypervolume(&pts, r)
    });
    let mut order: Vec<&Solution> = front.iter().collect();
    order.sort_by(|a, b| {
        a.cv.total_cmp(&b.cv)
            .then_with(|| a.f[0].total_cmp(&b.f[0]))
    });
    let snapshot = (order.first()).map(|s| brief_record(problem, &problem.grasp(&s.x, ws), 0));
    HistoryRow {
        iteration: p.iteration,
        evaluations: p.evaluations,
        archive_size: front.len(),
        feasible: feasible.len(),
        hypervolume,
        best,
        front: order.iter().map(|s| s.f.clone()).collect(),
        snapshot,
    }
}

/// Keeps a run's history: every row in memory, and each row written into the database's run
/// as it comes when one is given. The first write error stops the writing and is kept.
pub(super) struct HistoryKeeper<'a> {
    pub problem: &'a GraspProblem,
    pub ws: Workspace,
    pub reference: Option<Vec<f64>>,
    pub rows: Vec<HistoryRow>,
    pub db: Option<(&'a mut Database, i64)>,
    pub error: Option<crate::Error>,
}

impl Observer for HistoryKeeper<'_> {
    fn observe(&mut self, p: &Progress, front: &[Solution]) {
        let row = history_row(
            self.problem,
            &mut self.ws,
            self.reference.as_deref(),
            p,
            front,
        );
        if let (Some((db, run)), None) = (self.db.as_mut(), &self.error) {
            if let Err(e) = db.add_history(*run, &row) {
                self.error = Some(e);
            }
        }
        self.rows.push(row);
    }
}

/// Why an infeasible grasp is infeasible, in words (for a user told that a run found no
/// feasible grasp): too few fingertip contacts, an objective without a value and why, a link
/// that touches or penetrates.
pub fn why_infeasible(g: &GraspRecord, objectives: &[Metric], min_contacts: usize) -> String {
    let n = g.quality_input.contacts.len();
    let mut why = Vec::new();
    if n < min_contacts {
        why.push(format!(
            "{n} fingertip contacts, at least {min_contacts} needed"
        ));
    }
    for o in objectives {
        let undefined = (g.metrics.iter()).find(|m| m.metric == o.name() && m.value.is_none());
        if let Some(m) = undefined {
            why.push(if *o == Metric::Mngf && m.status == "infeasible" {
                "mngf infeasible: some task wrench cannot be resisted, the contacts are on too few sides of the object".into()
            } else {
                format!("{o} {}", m.status.replace('_', " "))
            });
        }
    }
    // Undefined objectives cost less than a link contact or a penetration of a millimetre.
    if n >= min_contacts && (why.is_empty() || g.violation >= crate::grasp::LINK_CONTACT) {
        why.push("a link other than a fingertip touches or penetrates the object".into());
    }
    why.join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasp::GraspSettings;
    use rand::SeedableRng;

    /// A grasp with enough fingertips whose link touches is said to fail by the link (the
    /// CLI tests cover too few fingertips and unresisted tasks, which whole runs end with).
    #[test]
    fn the_reasons_name_a_touching_link() {
        let o = crate::object::Object::builtin("sphere").unwrap();
        let hand = crate::hand::human::human_hand();
        let p = GraspProblem::new(hand, o.clone(), GraspSettings::for_object(&o)).unwrap();
        let objectives = p.settings().objectives.clone();
        let mut ws = p.new_workspace();
        let mut rng = crate::math::SwarmRng::seed_from_u64(2);
        let open = p.initial_guesses().remove(0);
        let mut linked = 0;
        for _ in 0..300 {
            let x = crate::mopso::sample_around(&p, &open, 0.6, &mut rng);
            let g = p.grasp(&x, &mut ws);
            let why = why_infeasible(&brief_record(&p, &g, 0), &objectives, 3);
            let link = why.contains("a link other than a fingertip touches or penetrates");
            if g.contacts.len() >= 3 && g.violation >= crate::grasp::LINK_CONTACT {
                assert!(link, "{why}");
                linked += 1;
            }
        }
        assert!(linked >= 10, "{linked} with a link");
    }

    /// A full record holds every available metric, each the metric's own value on the
    /// grasp's contacts; a brief one the objectives' values as the problem computed them.
    #[test]
    fn records_hold_the_metrics_of_the_contacts() {
        let o = crate::object::Object::builtin("sphere").unwrap();
        let p = GraspProblem::new(
            crate::hand::human::human_hand(),
            o.clone(),
            GraspSettings::for_object(&o),
        )
        .unwrap();
        let mut ws = p.new_workspace();
        let g = p.grasp(&p.initial_guesses()[0], &mut ws);
        assert!(g.contacts.len() >= 3, "the open hand closes on the sphere");
        let full = full_record(&p, &g, 4);
        assert_eq!(full.pareto_rank, 4);
        assert_eq!(full.metrics.len(), Metric::available().len());
        for (m, r) in Metric::available().iter().zip(&full.metrics) {
            let v = m.metric().unwrap().evaluate(&g.contacts, p.context());
            assert_eq!((r.metric.as_str(), r.value), (m.name(), v.value));
        }
        let brief = brief_record(&p, &g, 0);
        let names: Vec<&str> = brief.metrics.iter().map(|m| m.metric.as_str()).collect();
        assert_eq!(names, ["stability", "mngf"]);
        assert_eq!(brief.metrics[0].value, g.metrics[0].value);
        assert_eq!(brief.fingers.len(), g.contacts.len());
    }
}

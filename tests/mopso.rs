//! The swarm engine: reproducibility across threads, save and resume, constraints,
//! termination, history, and quality on the standard benchmarks.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use graspswarm::benchmarks::{Dtlz, Zdt};
use graspswarm::mopso::indicators::{hypervolume, igd};
use graspswarm::mopso::{
    Algorithm, Driver, Mopso, Omopso, Problem, Pso, PsoForm, PsoParams, Smpso, SwarmRng,
    Termination,
};
use std::sync::atomic::{AtomicUsize, Ordering};

fn fronts_equal(a: &[graspswarm::mopso::Solution], b: &[graspswarm::mopso::Solution]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            x.x.iter()
                .zip(&y.x)
                .all(|(p, q)| p.to_bits() == q.to_bits())
                && x.f
                    .iter()
                    .zip(&y.f)
                    .all(|(p, q)| p.to_bits() == q.to_bits())
        })
}

fn same_for_any_thread_count<A: Algorithm + Sync, P: Problem>(alg: &A, p: &P) {
    let one = Driver::new(Termination::evaluations(3_000));
    let two = Driver {
        threads: 2,
        ..one.clone()
    };
    let (_, a) = one.run(alg, p, 7, &mut []);
    let (_, b) = two.run(alg, p, 7, &mut []);
    assert!(
        fronts_equal(&a.archive, &b.archive),
        "{}: thread count changed the result",
        alg.name()
    );
    let (_, c) = one.run(alg, p, 8, &mut []);
    assert!(
        !fronts_equal(&a.archive, &c.archive),
        "another seed gives another result"
    );
}

#[test]
fn bit_identical_for_any_number_of_threads() {
    same_for_any_thread_count(&Smpso::default(), &Zdt::new(1));
    same_for_any_thread_count(&Omopso::default(), &Dtlz::new(2));
    same_for_any_thread_count(&Mopso::default(), &Zdt::new(2));
    same_for_any_thread_count(&Pso::default(), &Zdt::new(3));
}

fn resume_matches<A: Algorithm + Sync, P: Problem>(alg: &A, p: &P) {
    let full = Driver::new(Termination::iterations(30));
    let (_, uninterrupted) = full.run(alg, p, 3, &mut []);
    let paused = Driver {
        pause_at: Some(12),
        ..full.clone()
    };
    let (state, part) = paused.run(alg, p, 3, &mut []);
    assert_eq!(part.progress.iteration, 12);
    let saved = serde_json::to_string(&state).unwrap();
    let restored: A::State = serde_json::from_str(&saved).unwrap();
    let (_, resumed) = full.resume(alg, p, restored, &mut []);
    assert_eq!(resumed.progress, uninterrupted.progress);
    assert!(
        fronts_equal(&resumed.archive, &uninterrupted.archive),
        "{}: resume differs",
        alg.name()
    );
}

#[test]
fn save_and_resume_gives_the_uninterrupted_result() {
    resume_matches(&Smpso::default(), &Zdt::new(1));
    resume_matches(&Omopso::default(), &Zdt::new(3));
    resume_matches(&Mopso::default(), &Dtlz::new(2));
    resume_matches(&Pso::default(), &Zdt::new(1));
}

/// Binh and Korn (1997): min (4x^2 + 4y^2, (x-5)^2 + (y-5)^2) subject to
/// (x-5)^2 + y^2 <= 25 and (x-8)^2 + (y+3)^2 >= 7.7; x in [0,5], y in [0,3].
struct BinhKorn;
impl Problem for BinhKorn {
    type Workspace = ();
    fn name(&self) -> &str {
        "binh-korn"
    }
    fn num_variables(&self) -> usize {
        2
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn bounds(&self, i: usize) -> (f64, f64) {
        if i == 0 {
            (0.0, 5.0)
        } else {
            (0.0, 3.0)
        }
    }
    fn new_workspace(&self) {}
    fn evaluate(&self, x: &[f64], f: &mut [f64], _: &mut ()) -> f64 {
        f[0] = 4.0 * x[0] * x[0] + 4.0 * x[1] * x[1];
        f[1] = (x[0] - 5.0).powi(2) + (x[1] - 5.0).powi(2);
        let g1 = ((x[0] - 5.0).powi(2) + x[1] * x[1] - 25.0).max(0.0);
        let g2 = (7.7 - (x[0] - 8.0).powi(2) - (x[1] + 3.0).powi(2)).max(0.0);
        g1 + g2
    }
}

#[test]
fn constrained_problems_end_with_feasible_fronts() {
    let d = Driver::new(Termination::evaluations(10_000));
    let (_, r) = d.run(&Smpso::default(), &BinhKorn, 1, &mut []);
    assert!(r.archive.len() > 50);
    assert!(
        r.archive.iter().all(|s| s.is_feasible()),
        "constrained dominance keeps the front feasible"
    );
    // The known front spans f1 in [0, ~140], f2 in [~4, 50].
    let f1max = r.archive.iter().map(|s| s.f[0]).fold(0.0, f64::max);
    assert!(f1max > 100.0 && f1max < 141.0, "{f1max}");
}

struct Regen {
    calls: AtomicUsize,
}
impl Problem for Regen {
    type Workspace = ();
    fn name(&self) -> &str {
        "sphere-with-a-forbidden-half"
    }
    fn num_variables(&self) -> usize {
        3
    }
    fn num_objectives(&self) -> usize {
        1
    }
    fn bounds(&self, _: usize) -> (f64, f64) {
        (-1.0, 1.0)
    }
    fn new_workspace(&self) {}
    fn evaluate(&self, x: &[f64], f: &mut [f64], _: &mut ()) -> f64 {
        f[0] = x.iter().map(|v| (v - 0.3).powi(2)).sum();
        (-x[0]).max(0.0) // x0 < 0 is infeasible
    }
    fn regenerate(&self, x: &mut [f64], _ws: &mut (), rng: &mut SwarmRng) -> bool {
        use rand::RngExt;
        self.calls.fetch_add(1, Ordering::Relaxed);
        x[0] = rng.random::<f64>();
        true
    }
}

#[test]
fn pso_converges_and_regenerates_infeasible_particles() {
    for form in [PsoForm::Paper, PsoForm::Inertia] {
        let p = Regen {
            calls: AtomicUsize::new(0),
        };
        let alg = Pso {
            params: PsoParams {
                form,
                weight: if form == PsoForm::Paper { 0.7 } else { 0.729 },
                c1: if form == PsoForm::Paper { 2.0 } else { 1.49445 },
                c2: if form == PsoForm::Paper { 2.0 } else { 1.49445 },
                ..Default::default()
            },
        };
        let (_, r) = Driver::new(Termination::iterations(100)).run(&alg, &p, 5, &mut []);
        let best = &r.archive[0];
        assert!(best.is_feasible());
        assert!(best.f[0] < 1e-6, "{form:?}: {:?}", best);
        assert!(
            p.calls.load(Ordering::Relaxed) > 0,
            "the regeneration hook was used"
        );
        // Evaluations include the re-evaluations after regeneration.
        assert!(r.progress.evaluations > 100 * 101);
        // The best fitness never gets worse along the history.
        for w in r.history.windows(2) {
            assert!(w[1].best[0] <= w[0].best[0]);
        }
    }
}

/// [`Regen`] that screens: an `x0 < 0` is regenerated without being evaluated (the note is
/// unused), and evaluations are counted.
struct Screened {
    inner: Regen,
    evaluated: AtomicUsize,
    screened: AtomicUsize,
}
impl Problem for Screened {
    type Workspace = ();
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn num_variables(&self) -> usize {
        self.inner.num_variables()
    }
    fn num_objectives(&self) -> usize {
        self.inner.num_objectives()
    }
    fn bounds(&self, i: usize) -> (f64, f64) {
        self.inner.bounds(i)
    }
    fn new_workspace(&self) {}
    fn evaluate(&self, x: &[f64], f: &mut [f64], ws: &mut ()) -> f64 {
        self.evaluated.fetch_add(1, Ordering::Relaxed);
        self.inner.evaluate(x, f, ws)
    }
    fn regenerate(&self, x: &mut [f64], ws: &mut (), rng: &mut SwarmRng) -> bool {
        self.inner.regenerate(x, ws, rng)
    }
    fn screen(&self, x: &[f64], _: &mut ()) -> bool {
        let doomed = x[0] < 0.0;
        self.screened
            .fetch_add(usize::from(doomed), Ordering::Relaxed);
        doomed
    }
}

#[test]
fn a_screened_row_is_regenerated_without_its_evaluation_and_the_run_is_the_same() {
    // The paper's PSO with one regeneration a row: a row its problem screens as certain to
    // be regenerated is redrawn without being evaluated, the same draws, the same run.
    let make = || Regen {
        calls: AtomicUsize::new(0),
    };
    let d = Driver::new(Termination::iterations(30));
    let (plain, screened) = (
        make(),
        Screened {
            inner: make(),
            evaluated: AtomicUsize::new(0),
            screened: AtomicUsize::new(0),
        },
    );
    let (_, a) = d.run(&Pso::default(), &plain, 4, &mut []);
    let (_, b) = d.run(&Pso::default(), &screened, 4, &mut []);
    assert_eq!(a.archive, b.archive);
    assert_eq!(a.progress, b.progress);
    let best = |r: &graspswarm::mopso::RunResult| -> Vec<Vec<f64>> {
        r.history.iter().map(|h| h.best.clone()).collect()
    };
    assert_eq!(best(&a), best(&b));
    // Every screened row skipped one evaluation, still counted as one.
    let (n, s) = (
        screened.evaluated.load(Ordering::Relaxed),
        screened.screened.load(Ordering::Relaxed),
    );
    assert!(s > 100, "{s} rows screened");
    assert_eq!(n + s, b.progress.evaluations, "{n} evaluated, {s} screened");
    assert_eq!(
        plain.calls.load(Ordering::Relaxed),
        screened.inner.calls.load(Ordering::Relaxed)
    );
}

#[test]
fn termination_history_and_observers() {
    struct Count(usize);
    impl graspswarm::mopso::Observer for Count {
        fn observe(&mut self, _: &graspswarm::mopso::Progress, _: &[graspswarm::mopso::Solution]) {
            self.0 += 1;
        }
    }
    let mut c = Count(0);
    let d = Driver {
        every: 5,
        reference: Some(vec![1.1, 7.0]),
        ..Driver::new(Termination::iterations(20))
    };
    let (_, r) = d.run(&Smpso::default(), &Zdt::new(1), 1, &mut [&mut c]);
    assert_eq!(r.progress.iteration, 20);
    assert_eq!(r.progress.evaluations, 2100);
    assert_eq!(r.history.len(), 5, "iterations 0, 5, 10, 15, 20");
    assert_eq!(c.0, 5);
    assert!(r.history.iter().all(|h| h.hypervolume.is_some()));
    assert!(r.history.last().unwrap().hypervolume > r.history[0].hypervolume);
    // Evaluations: stops at the first iteration reaching the budget.
    let (_, r) = Driver::new(Termination::evaluations(1000)).run(
        &Smpso::default(),
        &Zdt::new(1),
        1,
        &mut [],
    );
    assert_eq!(r.progress.evaluations, 1000);
    // Time: a zero budget stops right after initialisation.
    let t = Termination {
        time: Some(std::time::Duration::ZERO),
        ..Default::default()
    };
    let (_, r) = Driver::new(t).run(&Smpso::default(), &Zdt::new(1), 1, &mut []);
    assert_eq!(r.progress.iteration, 0);
}

#[test]
fn smpso_reaches_the_published_quality_on_zdt1() {
    // 25,000 evaluations, 100 particles, archive 100: HV >= 0.871 (the best 100-point front
    // scores 0.8714) with the reference point 1.1.
    let (_, r) = Driver::new(Termination::evaluations(25_000)).run(
        &Smpso::default(),
        &Zdt::new(1),
        1,
        &mut [],
    );
    let f: Vec<Vec<f64>> = r.archive.iter().map(|s| s.f.clone()).collect();
    let hv = hypervolume(&f, &[1.1, 1.1]);
    assert!(hv >= 0.871, "{hv}");
    assert!(igd(&f, &Zdt::new(1).front(1000)) < 0.005);
    assert_eq!(r.archive.len(), 100);
}

/// Binh and Korn with three starting guesses: one in the bounds, one out of them with a NaN,
/// one of the wrong length.
struct Guessed;
impl Problem for Guessed {
    type Workspace = ();
    fn name(&self) -> &str {
        "binh-korn-guessed"
    }
    fn num_variables(&self) -> usize {
        2
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn bounds(&self, i: usize) -> (f64, f64) {
        BinhKorn.bounds(i)
    }
    fn new_workspace(&self) {}
    fn evaluate(&self, x: &[f64], f: &mut [f64], ws: &mut ()) -> f64 {
        BinhKorn.evaluate(x, f, ws)
    }
    fn initial_guesses(&self) -> Vec<Vec<f64>> {
        vec![vec![1.0, 2.0], vec![1.0], vec![9.0, f64::NAN]]
    }
}

#[test]
fn swarms_start_at_the_problems_guesses_and_elsewhere_where_they_would_have() {
    use graspswarm::mopso::Swarm;
    use rand::SeedableRng;
    let plain = Swarm::random(&BinhKorn, 10, &mut SwarmRng::seed_from_u64(4));
    let guessed = Swarm::random(&Guessed, 10, &mut SwarmRng::seed_from_u64(4));
    // The first guess as it is; the wrong-length one ignored; the third clamped to the upper
    // bound of x, its NaN y left at the random draw.
    assert_eq!(&guessed.x[..2], &[1.0, 2.0]);
    assert_eq!(&guessed.x[2..4], &[5.0, plain.x[3]]);
    assert_eq!(&guessed.x[4..], &plain.x[4..]);
    // Every algorithm starts from them: the guess is evaluated in the first generation.
    let driver = Driver::new(Termination::iterations(0));
    let (st, _) = driver.run(&Smpso::default(), &Guessed, 4, &mut []);
    assert_eq!(&st.swarm.x[..2], &[1.0, 2.0]);
    let mut f = [0.0; 2];
    BinhKorn.evaluate(&[1.0, 2.0], &mut f, &mut ());
    assert_eq!(&st.swarm.f[..2], &f);
}

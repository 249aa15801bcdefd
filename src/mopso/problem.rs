//! The optimisation problem a swarm solves: box-bounded decision variables, objectives to
//! minimise and an optional constraint violation (0 = feasible).

use crate::math::Real;

/// A multi-objective minimisation problem.
///
/// `evaluate` must not allocate: anything it needs lives in its [`Problem::Workspace`], one per
/// thread. It returns the total constraint violation (>= 0, 0 when feasible).
///
/// ```
/// use graspswarm::mopso::Problem;
/// struct Sphere;
/// impl Problem for Sphere {
///     type Workspace = ();
///     fn name(&self) -> &str { "sphere" }
///     fn num_variables(&self) -> usize { 2 }
///     fn num_objectives(&self) -> usize { 1 }
///     fn bounds(&self, _i: usize) -> (f64, f64) { (-1.0, 1.0) }
///     fn new_workspace(&self) {}
///     fn evaluate(&self, x: &[f64], f: &mut [f64], _ws: &mut ()) -> f64 {
///         f[0] = x[0] * x[0] + x[1] * x[1];
///         0.0
///     }
/// }
/// let mut f = [0.0];
/// assert_eq!(Sphere.evaluate(&[0.5, 0.5], &mut f, &mut ()), 0.0);
/// assert_eq!(f[0], 0.5);
/// ```
pub trait Problem: Sync {
    /// Per-thread scratch space for evaluations.
    type Workspace: Send;
    /// A short name.
    fn name(&self) -> &str;
    /// Number of decision variables.
    fn num_variables(&self) -> usize;
    /// Number of objectives (all minimised).
    fn num_objectives(&self) -> usize;
    /// Lower and upper bound of variable `i`.
    fn bounds(&self, i: usize) -> (Real, Real);
    /// A fresh workspace.
    fn new_workspace(&self) -> Self::Workspace;
    /// Evaluate `x` into `f` (length [`Problem::num_objectives`]); return the constraint
    /// violation (0 when feasible).
    fn evaluate(&self, x: &[Real], f: &mut [Real], ws: &mut Self::Workspace) -> Real;
    /// Replace an infeasible decision vector by a new one (the paper's PSO regenerates a
    /// finger that collides). Return true when `x` was changed. The default does nothing.
    fn regenerate(
        &self,
        _x: &mut [Real],
        _ws: &mut Self::Workspace,
        _rng: &mut super::SwarmRng,
    ) -> bool {
        false
    }
    /// Decision vectors known to be good places to start (a planner's pre-shapes): a swarm
    /// starts its first particles there ([`crate::mopso::Swarm::random`]). The default has
    /// none.
    fn initial_guesses(&self) -> Vec<Vec<Real>> {
        Vec::new()
    }
    /// [`Problem::evaluate`], also returning a note about `x` for
    /// [`Problem::regenerate_noted`] (opaque to the engine; 0 means none), so that what the
    /// evaluation found need not be computed again. The default notes nothing.
    fn evaluate_noted(&self, x: &[Real], f: &mut [Real], ws: &mut Self::Workspace) -> (Real, u64) {
        (self.evaluate(x, f, ws), 0)
    }
    /// Screen `x` before evaluating it where a regeneration may follow: the note
    /// [`Problem::evaluate_noted`] would return for `x`, found without computing the
    /// objectives, when part of an evaluation shows that `x` is infeasible and that
    /// [`Problem::regenerate_noted`] with that note changes it (so the objectives would be
    /// thrown away). `None` when the problem cannot tell that cheaply; the default. The
    /// workspace may keep what the screen found for the evaluation or regeneration after it;
    /// results must not depend on whether a problem screens.
    fn screen(&self, _x: &[Real], _ws: &mut Self::Workspace) -> Option<u64> {
        None
    }
    /// [`Problem::regenerate`] given the note [`Problem::evaluate_noted`] returned for `x`
    /// (in the same workspace, just before, so a problem may keep in it what the evaluation
    /// found; results must not depend on whether it does). It
    /// must change `x` and draw from `rng` exactly as `regenerate` would, so results do not
    /// depend on whether a note was used. The default ignores the note.
    fn regenerate_noted(
        &self,
        x: &mut [Real],
        _note: u64,
        ws: &mut Self::Workspace,
        rng: &mut super::SwarmRng,
    ) -> bool {
        self.regenerate(x, ws, rng)
    }
}

/// A decision vector drawn around `x`: each variable uniformly within `spread` times its range
/// centred on `x`'s value (`x_j + spread (u_j - l_j) (r - 1/2)`, `r ~ U(0, 1)`), clamped into
/// the bounds. Local samples around a good point (a planner's pre-shape).
///
/// ```
/// use graspswarm::mopso::{sample_around, Problem, SwarmRng};
/// use rand::SeedableRng;
/// # struct Square;
/// # impl Problem for Square {
/// #     type Workspace = ();
/// #     fn name(&self) -> &str { "square" }
/// #     fn num_variables(&self) -> usize { 2 }
/// #     fn num_objectives(&self) -> usize { 1 }
/// #     fn bounds(&self, _i: usize) -> (f64, f64) { (0.0, 1.0) }
/// #     fn new_workspace(&self) {}
/// #     fn evaluate(&self, x: &[f64], f: &mut [f64], _ws: &mut ()) -> f64 { f[0] = x[0]; 0.0 }
/// # }
/// let mut rng = SwarmRng::seed_from_u64(1);
/// for _ in 0..100 {
///     let y = sample_around(&Square, &[0.95, 0.5], 0.2, &mut rng);
///     assert!(y[0] >= 0.85 && y[0] <= 1.0 && (y[1] - 0.5).abs() <= 0.1);
/// }
/// ```
pub fn sample_around<P: Problem>(
    problem: &P,
    x: &[Real],
    spread: Real,
    rng: &mut super::SwarmRng,
) -> Vec<Real> {
    use rand::RngExt;
    (0..problem.num_variables())
        .map(|j| {
            let (l, u) = problem.bounds(j);
            (x[j] + spread * (u - l) * (rng.random::<Real>() - 0.5)).clamp(l, u)
        })
        .collect()
}

/// Evaluate a batch of decision vectors (row-major, `n` per row) into objectives (`m` per
/// row) and violations, on the current rayon pool. Rows are independent, so the result does
/// not depend on the number of threads.
pub fn evaluate_batch<P: Problem>(
    problem: &P,
    x: &[Real],
    f: &mut [Real],
    cv: &mut [Real],
    threads: usize,
) {
    let mut notes = vec![0; cv.len()];
    evaluate_batch_noted(problem, x, f, cv, &mut notes, threads);
}

/// [`evaluate_batch`], also keeping each row's note ([`Problem::evaluate_noted`]).
pub fn evaluate_batch_noted<P: Problem>(
    problem: &P,
    x: &[Real],
    f: &mut [Real],
    cv: &mut [Real],
    notes: &mut [u64],
    threads: usize,
) {
    use rayon::prelude::*;
    let n = problem.num_variables();
    let m = problem.num_objectives();
    let rows = cv.len();
    let run = |x: &[Real], f: &mut [Real], cv: &mut [Real], notes: &mut [u64]| {
        let mut ws = problem.new_workspace();
        for (i, (c, note)) in cv.iter_mut().zip(notes.iter_mut()).enumerate() {
            (*c, *note) =
                problem.evaluate_noted(&x[i * n..(i + 1) * n], &mut f[i * m..(i + 1) * m], &mut ws);
        }
    };
    if threads <= 1 || rows < 2 {
        run(x, f, cv, notes);
        return;
    }
    // One workspace per chunk, a chunk per thread (and a few more for balance).
    let chunk = rows.div_ceil(threads * 4).max(1);
    f.par_chunks_mut(chunk * m)
        .zip(cv.par_chunks_mut(chunk))
        .zip(notes.par_chunks_mut(chunk))
        .zip(x.par_chunks(chunk * n))
        .for_each(|(((fc, cc), nc), xc)| run(xc, fc, cc, nc));
}

/// [`evaluate_batch_noted`] with the paper PSO's Step 5 for every row: while a row is
/// infeasible (at most `attempts` times), [`Problem::regenerate_noted`] redraws it from its own
/// generator (seeded by `seeds[row]`) and it is evaluated again, in the workspace of its first
/// evaluation. A row [`Problem::screen`] shows will be regenerated is regenerated without
/// being evaluated in full first (with the same draws and result as after a full evaluation;
/// still counted as an evaluation). Rows stay independent, so the result does not depend on
/// the number of threads. Returns the number of extra evaluations.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_batch_regenerating<P: Problem>(
    problem: &P,
    x: &mut [Real],
    f: &mut [Real],
    cv: &mut [Real],
    notes: &mut [u64],
    seeds: &[u64],
    attempts: usize,
    threads: usize,
) -> usize {
    use rand::SeedableRng;
    use rayon::prelude::*;
    let n = problem.num_variables();
    let m = problem.num_objectives();
    let rows = cv.len();
    let run = |x: &mut [Real],
               f: &mut [Real],
               cv: &mut [Real],
               notes: &mut [u64],
               seeds: &[u64]| {
        let mut ws = problem.new_workspace();
        let mut extra = 0;
        for (i, ((c, note), seed)) in cv.iter_mut().zip(notes.iter_mut()).zip(seeds).enumerate() {
            let (xi, fi) = (&mut x[i * n..(i + 1) * n], &mut f[i * m..(i + 1) * m]);
            let mut rng = super::SwarmRng::seed_from_u64(*seed);
            let mut left = attempts;
            loop {
                // A row the problem can tell will be regenerated is not evaluated in
                // full first (the same draws, the same result).
                if left > 0 {
                    if let Some(seen) = problem.screen(xi, &mut ws) {
                        if problem.regenerate_noted(xi, seen, &mut ws, &mut rng) {
                            left -= 1;
                            extra += 1;
                            continue;
                        }
                    }
                }
                (*c, *note) = problem.evaluate_noted(xi, fi, &mut ws);
                if left == 0 || *c <= 0.0 || !problem.regenerate_noted(xi, *note, &mut ws, &mut rng)
                {
                    break;
                }
                left -= 1;
                extra += 1;
            }
        }
        extra
    };
    if threads <= 1 || rows < 2 {
        return run(x, f, cv, notes, seeds);
    }
    let chunk = rows.div_ceil(threads * 4).max(1);
    f.par_chunks_mut(chunk * m)
        .zip(cv.par_chunks_mut(chunk))
        .zip(notes.par_chunks_mut(chunk))
        .zip(x.par_chunks_mut(chunk * n))
        .zip(seeds.par_chunks(chunk))
        .map(|((((fc, cc), nc), xc), sc)| run(xc, fc, cc, nc, sc))
        .sum()
}

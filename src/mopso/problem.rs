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
    ///
    /// The engine calls it right after [`Problem::evaluate`] or [`Problem::screen`] of the
    /// same `x` in the same workspace, so a problem may reuse what that call left in the
    /// workspace (which fingers collide); results must not depend on whether it does.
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
    /// Screen `x` before evaluating it where a regeneration may follow: true when part of an
    /// evaluation already shows that `x` is infeasible and that [`Problem::regenerate`]
    /// changes it (so its objectives would be thrown away); the engine then regenerates `x`
    /// without evaluating it. False when the problem cannot tell that cheaply; the default.
    /// Results must not depend on whether a problem screens.
    fn screen(&self, _x: &[Real], _ws: &mut Self::Workspace) -> bool {
        false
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
    use rayon::prelude::*;
    let n = problem.num_variables();
    let m = problem.num_objectives();
    let rows = cv.len();
    let run = |x: &[Real], f: &mut [Real], cv: &mut [Real]| {
        let mut ws = problem.new_workspace();
        for (i, c) in cv.iter_mut().enumerate() {
            *c = problem.evaluate(&x[i * n..(i + 1) * n], &mut f[i * m..(i + 1) * m], &mut ws);
        }
    };
    if threads <= 1 || rows < 2 {
        run(x, f, cv);
        return;
    }
    let chunk = rows.div_ceil(threads * 4).max(1);
    f.par_chunks_mut(chunk * m)
        .zip(cv.par_chunks_mut(chunk))
        .zip(x.par_chunks(chunk * n))
        .for_each(|((fc, cc), xc)| run(xc, fc, cc));
}

/// [`evaluate_batch`] with the paper PSO's Step 5 for every row: while a row is infeasible
/// (at most `attempts` times), [`Problem::regenerate`] redraws it from its own generator
/// (seeded by `seeds[row]`) and it is evaluated again, in the workspace of its first
/// evaluation. A row [`Problem::screen`] shows will be regenerated is regenerated without
/// being evaluated in full first (with the same draws and result as after a full evaluation;
/// still counted as an evaluation). Rows stay independent, so the result does not depend on
/// the number of threads. Returns the number of extra evaluations.
pub fn evaluate_batch_regenerating<P: Problem>(
    problem: &P,
    (x, f, cv): (&mut [Real], &mut [Real], &mut [Real]),
    seeds: &[u64],
    attempts: usize,
    threads: usize,
) -> usize {
    use rand::SeedableRng;
    use rayon::prelude::*;
    let n = problem.num_variables();
    let m = problem.num_objectives();
    let rows = cv.len();
    let run = |x: &mut [Real], f: &mut [Real], cv: &mut [Real], seeds: &[u64]| {
        let mut ws = problem.new_workspace();
        let mut extra = 0;
        for (i, (c, seed)) in cv.iter_mut().zip(seeds).enumerate() {
            let (xi, fi) = (&mut x[i * n..(i + 1) * n], &mut f[i * m..(i + 1) * m]);
            let mut rng = super::SwarmRng::seed_from_u64(*seed);
            let mut left = attempts;
            loop {
                // A row the problem can tell will be regenerated is not evaluated in
                // full first (the same draws, the same result).
                if left > 0
                    && problem.screen(xi, &mut ws)
                    && problem.regenerate(xi, &mut ws, &mut rng)
                {
                    left -= 1;
                    extra += 1;
                    continue;
                }
                *c = problem.evaluate(xi, fi, &mut ws);
                if left == 0 || *c <= 0.0 || !problem.regenerate(xi, &mut ws, &mut rng) {
                    break;
                }
                left -= 1;
                extra += 1;
            }
        }
        extra
    };
    if threads <= 1 || rows < 2 {
        return run(x, f, cv, seeds);
    }
    let chunk = rows.div_ceil(threads * 4).max(1);
    f.par_chunks_mut(chunk * m)
        .zip(cv.par_chunks_mut(chunk))
        .zip(x.par_chunks_mut(chunk * n))
        .zip(seeds.par_chunks(chunk))
        .map(|(((fc, cc), xc), sc)| run(xc, fc, cc, sc))
        .sum()
}

//! The single-objective PSO of Walha, Bezine and Alimi (2012), Steps 1-6.
//!
//! Step 1: positions uniform within the bounds and velocities uniform in
//! `+-init_velocity * (u - l)`. Steps 2-3: evaluate; each particle's personal best and the
//! swarm's global best by fitness (the first objective; a feasible particle beats an
//! infeasible one, two infeasible ones compare by violation). Step 4 (the paper's form):
//! `v <- v + c1 r1 (pbest - x) + c2 r2 (gbest - x)`, `x <- x + v`, then `v <- w v`, with
//! `r1, r2 ~ U(0,1)` per variable. [`PsoForm::Inertia`] is the usual
//! `v <- w v + c1 r1 (pbest - x) + c2 r2 (gbest - x)`, `x <- x + v`. Velocities are bounded
//! by `v_max` of the variable range and positions clamped at the bounds (the velocity
//! component there set to 0). Step 5: an infeasible particle's coordinates are regenerated
//! through [`Problem::regenerate`] (the paper regenerates a finger that collides) and
//! re-evaluated, right after its evaluation and from its own generator (seeded from the
//! swarm's in particle order), so particles regenerate in parallel. Step 6: repeat. The
//! result is the global best.

use super::{Algorithm, Context, Progress, Swarm};
use crate::math::Real;
use crate::mopso::solution::Solution;
use crate::mopso::{Problem, SwarmRng};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

/// Velocity update form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum PsoForm {
    /// The paper's: accelerate, move, then damp the velocity by `w`.
    #[default]
    Paper,
    /// The usual inertia-weight form.
    Inertia,
}

/// PSO parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PsoParams {
    /// Particles.
    pub swarm_size: usize,
    /// Cognitive coefficient.
    pub c1: Real,
    /// Social coefficient.
    pub c2: Real,
    /// Inertia (or damping) weight.
    pub weight: Real,
    /// Initial velocities: uniform in +- this fraction of each range.
    pub init_velocity: Real,
    /// Velocity bound as a fraction of each range.
    pub v_max: Real,
    /// Update form.
    pub form: PsoForm,
    /// Regeneration attempts for an infeasible particle per iteration.
    pub regenerate_attempts: usize,
}

impl Default for PsoParams {
    fn default() -> Self {
        PsoParams {
            swarm_size: 100,
            c1: 2.0,
            c2: 2.0,
            weight: 0.7,
            init_velocity: 0.1,
            v_max: 0.5,
            form: PsoForm::Paper,
            regenerate_attempts: 1,
        }
    }
}

/// The paper's PSO.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Pso {
    /// Parameters.
    pub params: PsoParams,
}

/// PSO state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PsoState {
    /// Counters.
    pub progress: Progress,
    /// Random generator.
    pub rng: SwarmRng,
    /// The swarm.
    pub swarm: Swarm,
    /// The global best, as a one-element front.
    pub best: Vec<Solution>,
}

/// `a` better than `b`: feasibility first, then the first objective.
fn better(fa: Real, cva: Real, fb: Real, cvb: Real) -> bool {
    match (cva > 0.0, cvb > 0.0) {
        (false, true) => true,
        (true, false) => false,
        (true, true) => cva < cvb,
        (false, false) => fa < fb,
    }
}

impl Pso {
    fn update_bests(s: &mut Swarm, best: &mut Vec<Solution>) {
        let m = s.m;
        for i in 0..s.size {
            if better(s.f[i * m], s.cv[i], s.best_f[i * m], s.best_cv[i]) {
                s.remember(i);
            }
        }
        let mut g = 0;
        for i in 1..s.size {
            if better(s.best_f[i * m], s.best_cv[i], s.best_f[g * m], s.best_cv[g]) {
                g = i;
            }
        }
        let cand = Solution {
            x: s.best_x[g * s.n..(g + 1) * s.n].to_vec(),
            f: s.best_f[g * m..(g + 1) * m].to_vec(),
            cv: s.best_cv[g],
        };
        match best.first() {
            Some(b) if !better(cand.f[0], cand.cv, b.f[0], b.cv) => {}
            _ => *best = vec![cand],
        }
    }
}

impl Algorithm for Pso {
    type State = PsoState;
    fn name(&self) -> &'static str {
        "pso"
    }
    fn swarm_size(&self) -> usize {
        self.params.swarm_size
    }
    fn init<P: Problem>(&self, problem: &P, seed: u64, ctx: &Context) -> PsoState {
        let mut rng = SwarmRng::seed_from_u64(seed);
        let mut swarm = Swarm::random(problem, self.params.swarm_size, &mut rng);
        let n = swarm.n;
        for (k, v) in swarm.v.iter_mut().enumerate() {
            let (l, u) = problem.bounds(k % n);
            *v = (2.0 * rng.random::<Real>() - 1.0) * self.params.init_velocity * (u - l);
        }
        let extra = swarm.evaluate_regenerating(
            problem,
            self.params.regenerate_attempts,
            &mut rng,
            ctx.threads,
        );
        swarm.init_memory();
        let mut best = Vec::new();
        Pso::update_bests(&mut swarm, &mut best);
        PsoState {
            progress: Progress {
                iteration: 0,
                evaluations: swarm.size + extra,
            },
            rng,
            swarm,
            best,
        }
    }
    fn step<P: Problem>(&self, problem: &P, mut st: PsoState, ctx: &Context) -> PsoState {
        let p = &self.params;
        let s = &mut st.swarm;
        let n = s.n;
        let g = st.best[0].x.clone();
        let vmax: Vec<Real> = (0..n)
            .map(|j| {
                let (l, u) = problem.bounds(j);
                p.v_max * (u - l)
            })
            .collect();
        // Particle by particle, variable by variable (the generator's order); the usual form
        // damps the velocity before the pull, the paper's after the move (below).
        let inertia = p.form == PsoForm::Inertia;
        let rows = (s.v.chunks_mut(n.max(1)))
            .zip(s.x.chunks(n.max(1)))
            .zip(s.best_x.chunks(n.max(1)));
        for ((vs, xs), bs) in rows.take(s.size) {
            for ((((v, &x), &b), &gj), &vmax) in vs.iter_mut().zip(xs).zip(bs).zip(&g).zip(&vmax) {
                let r1: Real = st.rng.random();
                let r2: Real = st.rng.random();
                let pull = p.c1 * r1 * (b - x) + p.c2 * r2 * (gj - x);
                let v0 = if inertia { p.weight * *v } else { *v };
                let w = v0 + pull;
                // `clamp` as selects (no check of its bounds, no branch).
                let w = if w < -vmax { -vmax } else { w };
                *v = if w > vmax { vmax } else { w };
            }
        }
        s.move_and_bounce(problem, 0.0);
        if p.form == PsoForm::Paper {
            s.v.iter_mut().for_each(|v| *v *= p.weight);
        }
        let extra =
            s.evaluate_regenerating(problem, p.regenerate_attempts, &mut st.rng, ctx.threads);
        Pso::update_bests(s, &mut st.best);
        st.progress.iteration += 1;
        st.progress.evaluations += s.size + extra;
        st
    }
    fn progress(st: &PsoState) -> Progress {
        st.progress
    }
    fn front(st: &PsoState) -> &[Solution] {
        &st.best
    }
}

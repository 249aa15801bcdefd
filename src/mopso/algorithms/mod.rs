//! The swarm algorithms. Each is a value with its parameters and a pure
//! `step(problem, state) -> state`; the [`super::Driver`] owns the loop.

mod coello;
mod omopso;
mod pso;
mod smpso;

pub use coello::{Mopso, MopsoParams, MopsoState};
pub use omopso::{Omopso, OmopsoParams, OmopsoState};
pub use pso::{Pso, PsoForm, PsoParams, PsoState};
pub use smpso::{Constriction, Smpso, SmpsoParams, SmpsoState};

use super::solution::{dominance, Dominance, Solution};
use super::{evaluate_batch, Problem, SwarmRng};
use crate::math::Real;
use rand::RngExt;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// What an algorithm needs to know about the run it is in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Context {
    /// Threads for evaluation (1 = sequential).
    pub threads: usize,
    /// The iteration budget the schedule-dependent operators (non-uniform mutation, MOPSO's
    /// mutation) plan for.
    pub planned_iterations: usize,
}

/// Counters every state carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub struct Progress {
    /// Completed iterations (0 after initialisation).
    pub iteration: usize,
    /// Objective evaluations so far.
    pub evaluations: usize,
}

/// A swarm algorithm: initialisation and one pure step.
pub trait Algorithm {
    /// The whole state, random generator included; serialisable so a run can be resumed.
    type State: Clone + Serialize + DeserializeOwned + Send;
    /// Name (`smpso`, ...).
    fn name(&self) -> &'static str;
    /// Particles per iteration.
    fn swarm_size(&self) -> usize;
    /// Random initial swarm, evaluated, with its archive.
    fn init<P: Problem>(&self, problem: &P, seed: u64, ctx: &Context) -> Self::State;
    /// One iteration.
    fn step<P: Problem>(&self, problem: &P, state: Self::State, ctx: &Context) -> Self::State;
    /// Counters.
    fn progress(state: &Self::State) -> Progress;
    /// The current result set (the archive the algorithm reports).
    fn front(state: &Self::State) -> &[Solution];
}

/// Positions, velocities, objectives and personal bests of a swarm, row-major.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Swarm {
    /// Particles.
    pub size: usize,
    /// Variables per particle.
    pub n: usize,
    /// Objectives per particle.
    pub m: usize,
    /// Positions.
    pub x: Vec<Real>,
    /// Velocities.
    pub v: Vec<Real>,
    /// Objectives.
    pub f: Vec<Real>,
    /// Violations.
    pub cv: Vec<Real>,
    /// Personal best positions.
    pub best_x: Vec<Real>,
    /// Personal best objectives.
    pub best_f: Vec<Real>,
    /// Personal best violations.
    pub best_cv: Vec<Real>,
}

impl Swarm {
    /// Uniform random positions within the bounds, zero velocities, not yet evaluated; the
    /// first particles then move to the problem's [`Problem::initial_guesses`] (clamped into
    /// the bounds; a guess of the wrong length is ignored, a coordinate that is not finite
    /// keeps its random value). Every particle's random position is drawn first, so the
    /// others are where they would be without guesses.
    pub fn random<P: Problem>(problem: &P, size: usize, rng: &mut SwarmRng) -> Swarm {
        let (n, m) = (problem.num_variables(), problem.num_objectives());
        let mut x = vec![0.0; size * n];
        for row in x.chunks_mut(n) {
            for (j, xj) in row.iter_mut().enumerate() {
                let (l, u) = problem.bounds(j);
                *xj = l + (u - l) * rng.random::<Real>();
            }
        }
        let guesses = problem.initial_guesses();
        let fitting = guesses.iter().filter(|g| g.len() == n);
        for (row, guess) in x.chunks_mut(n).zip(fitting) {
            for (j, (xj, g)) in row.iter_mut().zip(guess).enumerate() {
                if g.is_finite() {
                    let (l, u) = problem.bounds(j);
                    *xj = g.clamp(l, u);
                }
            }
        }
        Swarm {
            size,
            n,
            m,
            best_x: x.clone(),
            x,
            v: vec![0.0; size * n],
            f: vec![0.0; size * m],
            cv: vec![0.0; size],
            best_f: vec![0.0; size * m],
            best_cv: vec![0.0; size],
        }
    }
    /// The usual start: a generator seeded with `seed`, a uniform random swarm of `size`,
    /// evaluated, every personal best at its particle.
    pub fn initial<P: Problem>(
        problem: &P,
        size: usize,
        seed: u64,
        threads: usize,
    ) -> (SwarmRng, Swarm) {
        use rand::SeedableRng;
        let mut rng = SwarmRng::seed_from_u64(seed);
        let mut swarm = Swarm::random(problem, size, &mut rng);
        swarm.evaluate(problem, threads);
        swarm.init_memory();
        (rng, swarm)
    }
    /// Evaluate every particle.
    pub fn evaluate<P: Problem>(&mut self, problem: &P, threads: usize) {
        evaluate_batch(problem, &self.x, &mut self.f, &mut self.cv, threads);
    }
    /// Evaluate every particle, regenerating an infeasible one and evaluating it again (at
    /// most `attempts` times) from its own generator, seeded from `rng` in particle order
    /// ([`crate::mopso::evaluate_batch_regenerating`]); returns the extra evaluations.
    pub fn evaluate_regenerating<P: Problem>(
        &mut self,
        problem: &P,
        attempts: usize,
        rng: &mut SwarmRng,
        threads: usize,
    ) -> usize {
        use rand::RngExt;
        let seeds: Vec<u64> = (0..self.size).map(|_| rng.random()).collect();
        let rows = (&mut self.x[..], &mut self.f[..], &mut self.cv[..]);
        super::evaluate_batch_regenerating(problem, rows, &seeds, attempts, threads)
    }
    /// Set every personal best to the current position.
    pub fn init_memory(&mut self) {
        self.best_x.copy_from_slice(&self.x);
        self.best_f.copy_from_slice(&self.f);
        self.best_cv.copy_from_slice(&self.cv);
    }
    /// Particle `i` as a solution.
    pub fn solution(&self, i: usize) -> Solution {
        Solution {
            x: self.x[i * self.n..(i + 1) * self.n].to_vec(),
            f: self.f[i * self.m..(i + 1) * self.m].to_vec(),
            cv: self.cv[i],
        }
    }
    /// Objectives of particle `i`.
    pub fn fi(&self, i: usize) -> &[Real] {
        &self.f[i * self.m..(i + 1) * self.m]
    }
    /// Personal best objectives of particle `i`.
    pub fn best_fi(&self, i: usize) -> &[Real] {
        &self.best_f[i * self.m..(i + 1) * self.m]
    }
    /// Copy particle `i` into its memory.
    pub fn remember(&mut self, i: usize) {
        let (n, m) = (self.n, self.m);
        self.best_x[i * n..(i + 1) * n].copy_from_slice(&self.x[i * n..(i + 1) * n]);
        self.best_f[i * m..(i + 1) * m].copy_from_slice(&self.f[i * m..(i + 1) * m]);
        self.best_cv[i] = self.cv[i];
    }
    /// jMetal's memory update: replace the personal best unless it dominates the particle.
    pub fn update_memory_unless_dominated(&mut self) {
        for i in 0..self.size {
            if dominance(self.fi(i), self.cv[i], self.best_fi(i), self.best_cv[i])
                != Dominance::Second
            {
                self.remember(i);
            }
        }
    }
    /// Move by the velocity; at a bound, stop there and multiply that velocity component by
    /// `bounce` (-1 reverses it, 0 stops it).
    pub fn move_and_bounce<P: Problem>(&mut self, problem: &P, bounce: Real) {
        let bounds: Vec<(Real, Real)> = (0..self.n).map(|j| problem.bounds(j)).collect();
        let n = self.n.max(1);
        for (xs, vs) in self.x.chunks_mut(n).zip(self.v.chunks_mut(n)) {
            for ((x, v), &(l, u)) in xs.iter_mut().zip(vs.iter_mut()).zip(&bounds) {
                // Selects, not branches: positions meet the bounds often and unpredictably.
                let y = *x + *v;
                let (below, above) = (y < l, y > u);
                *x = if below {
                    l
                } else if above {
                    u
                } else {
                    y
                };
                // A factor, not a branch (the same bits: `v * 1.0` is `v`).
                *v *= if below | above { bounce } else { 1.0 };
            }
        }
    }
}

//! Grasp quality metrics over a set of contacts.
//!
//! Every metric implements [`QualityMetric`]: a name, a direction (lower or higher is better)
//! and an evaluation over contacts and a [`GraspContext`] (object centre of mass, torque scale
//! `rho`, mass, gravity, task wrenches). The result is a [`MetricValue`]: a value with a
//! [`Status`]; a failed or unbounded solve is a status, never a NaN and never a panic.
//!
//! | name | metric | better |
//! |---|---|---|
//! | `stability` | polygon stability index of Kim et al. 2001 ([`stability`]) | lower |
//! | `mngf` | max normal grasping force of Liu et al. 2004, Clarabel SOCP ([`mngf`]) | lower |
//! | `sigma-min` | smallest singular value of the grasp matrix ([`singular`]) | higher |
//! | `isotropy` | `sigma_min / sigma_max` of the grasp matrix | higher |
//! | `force-closure` | 1 when the origin is strictly inside `W_L1` (exact cones), else 0 ([`closure`]) | higher |
//! | `epsilon-l1`, `epsilon-linf` | Ferrari-Canny ball radius with exact cones ([`epsilon`]) | higher |
//! | `epsilon-l1-lin` | the same on GraspIt's linearised cones through Qhull (feature `qhull`) | higher |
//!
//! ```
//! use graspswarm::contact::{Contact, ContactModel};
//! use graspswarm::math::Vec3;
//! use graspswarm::quality::{metric_by_name, GraspContext, Status};
//! // Three contacts on a sphere's equator, 120 degrees apart.
//! let contacts: Vec<Contact> = (0..3).map(|i| {
//!     let a = i as f64 * 2.0 * std::f64::consts::PI / 3.0;
//!     let p = Vec3::new(a.cos(), a.sin(), 0.0) * 0.025;
//!     Contact { point: p, normal: -p.normalize(), mu: 0.5, finger: i, model: ContactModel::Hard, gap: 0.0 }
//! }).collect();
//! let ctx = GraspContext::new(Vec3::zeros(), 0.025);
//! let q = metric_by_name("stability").unwrap().evaluate(&contacts, &ctx);
//! assert_eq!(q.status, Status::Ok);
//! assert!(q.value.unwrap().abs() < 1e-12); // a regular polygon scores 0
//! ```

pub mod closure;
pub mod epsilon;
mod grasp_matrix;
pub mod hull_distance;
pub mod input;
#[cfg(feature = "qhull")]
pub mod linearized;
mod metric;
pub mod mngf;
pub mod singular;
mod socp;
pub mod stability;

pub use grasp_matrix::{contact_wrenches, grasp_matrix, tangents, ContactWrenches};
pub use metric::{metric_by_name, metric_names, Metric, METRICS};

use crate::contact::Contact;
use crate::math::{Real, Vec3};
use serde::{Deserialize, Serialize};

/// Whether lower or higher values are better.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Lower is better.
    Lower,
    /// Higher is better.
    Higher,
}

/// The status of a metric evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// A valid value.
    Ok,
    /// The grasp is not force closure (the value, where given, is the metric's floor).
    NotForceClosure,
    /// Some task wrench cannot be resisted.
    Infeasible,
    /// The solver stopped at reduced accuracy (the value is its best estimate).
    Inaccurate,
    /// The metric does not apply (too few contacts, collinear points).
    NotApplicable,
}

impl Status {
    /// The status's name as written in files (`ok`, `not_force_closure`, `infeasible`,
    /// `inaccurate`, `not_applicable`), the same as its serde name.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::NotForceClosure => "not_force_closure",
            Status::Infeasible => "infeasible",
            Status::Inaccurate => "inaccurate",
            Status::NotApplicable => "not_applicable",
        }
    }
}

/// A metric's value and status; `value` is `None` unless the status carries one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MetricValue {
    /// The value.
    pub value: Option<Real>,
    /// The status.
    pub status: Status,
}

impl MetricValue {
    /// An `Ok` value (a non-finite value becomes `Inaccurate` with no value).
    pub fn ok(v: Real) -> Self {
        if v.is_finite() {
            MetricValue {
                value: Some(v),
                status: Status::Ok,
            }
        } else {
            MetricValue::none(Status::Inaccurate)
        }
    }
    /// A status with no value.
    pub fn none(status: Status) -> Self {
        MetricValue {
            value: None,
            status,
        }
    }
}

/// A set of task wrenches (`[f; tau / rho]`) a grasp must resist.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TaskSet {
    /// The object's weight `m g`.
    Gravity,
    /// The weight `m |g|` along +-x, +-y, +-z: whatever the hand's orientation.
    Gravity6,
    /// `N` unit wrenches spread deterministically over the unit sphere of `[f; tau / rho]`.
    Ball(usize),
}

impl TaskSet {
    /// The most wrenches `ball:N` may ask for (each is an SOCP per grasp: ten thousand take
    /// about a second per grasp).
    pub const MAX_BALL: usize = 10_000;

    /// The fewest wrenches `ball:N` may ask for: the 12 signed axes, so that the set spans
    /// every direction of force and torque.
    pub const MIN_BALL: usize = 12;

    /// Parse `gravity`, `gravity6` or `ball:N` ([`TaskSet::MIN_BALL`] `<= N <=`
    /// [`TaskSet::MAX_BALL`]).
    ///
    /// ```
    /// use graspswarm::quality::TaskSet;
    /// assert_eq!(TaskSet::parse("ball:12"), Some(TaskSet::Ball(12)));
    /// assert_eq!(TaskSet::parse("ball:0"), None);
    /// assert_eq!(TaskSet::parse("ball:11"), None); // would leave an axis out
    /// assert_eq!(TaskSet::parse("ball:100000000000"), None);
    /// ```
    pub fn parse(s: &str) -> Option<TaskSet> {
        match s {
            "gravity" => Some(TaskSet::Gravity),
            "gravity6" => Some(TaskSet::Gravity6),
            _ => s
                .strip_prefix("ball:")
                .and_then(|n| n.parse::<usize>().ok())
                .filter(|n| (Self::MIN_BALL..=Self::MAX_BALL).contains(n))
                .map(TaskSet::Ball),
        }
    }
    /// The wrenches for an object of `mass` under `gravity`.
    pub fn wrenches(&self, mass: Real, gravity: &Vec3) -> Vec<[Real; 6]> {
        match self {
            TaskSet::Gravity => {
                let f = gravity * mass;
                vec![[f.x, f.y, f.z, 0.0, 0.0, 0.0]]
            }
            TaskSet::Gravity6 => {
                let w = mass * gravity.norm();
                (0..6)
                    .map(|k| {
                        let mut v = [0.0; 6];
                        v[k / 2] = if k % 2 == 0 { w } else { -w };
                        v
                    })
                    .collect()
            }
            TaskSet::Ball(n) => ball_directions(*n),
        }
    }
}

/// `n` deterministic, well-spread unit vectors of R^6: the 12 signed axes first, then points
/// of a 6-D Halton sequence (bases 2, 3, 5, 7, 11, 13) kept when inside the unit ball (and not
/// too near its centre) and normalised, which is uniform on the sphere.
pub fn ball_directions(n: usize) -> Vec<[Real; 6]> {
    let mut out = Vec::with_capacity(n);
    for k in 0..12.min(n) {
        let mut v = [0.0; 6];
        v[k / 2] = if k % 2 == 0 { 1.0 } else { -1.0 };
        out.push(v);
    }
    let radical = |mut i: usize, b: usize| {
        let (mut f, mut r) = (1.0, 0.0);
        while i > 0 {
            f /= b as Real;
            r += f * (i % b) as Real;
            i /= b;
        }
        r
    };
    let mut i = 1;
    while out.len() < n {
        let v: Vec<Real> = [2, 3, 5, 7, 11, 13]
            .iter()
            .map(|&b| 2.0 * radical(i, b) - 1.0)
            .collect();
        i += 1;
        let l = v.iter().map(|x| x * x).sum::<Real>().sqrt();
        if (0.05..=1.0).contains(&l) {
            let mut u = [0.0; 6];
            for k in 0..6 {
                u[k] = v[k] / l;
            }
            out.push(u);
        }
    }
    out
}

/// What a metric needs besides the contacts.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspContext {
    /// Object centre of mass (world).
    pub center: Vec3,
    /// Torque scale `rho` (m).
    pub torque_scale: Real,
    /// Object mass (kg).
    pub mass: Real,
    /// Gravity (m/s^2, world).
    pub gravity: Vec3,
    /// The task wrenches, `[f; tau / rho]`.
    pub tasks: Vec<[Real; 6]>,
}

impl GraspContext {
    /// A context with mass 0.1 kg, gravity `(0, 0, -9.81)` and the `gravity6` task set.
    pub fn new(center: Vec3, torque_scale: Real) -> Self {
        let gravity = Vec3::new(0.0, 0.0, -9.81);
        GraspContext {
            center,
            torque_scale,
            mass: 0.1,
            tasks: TaskSet::Gravity6.wrenches(0.1, &gravity),
            gravity,
        }
    }
    /// Replace the task wrenches by a task set for this context's mass and gravity.
    pub fn with_tasks(mut self, set: &TaskSet) -> Self {
        self.tasks = set.wrenches(self.mass, &self.gravity);
        self
    }
    /// Set the mass (and recompute `gravity`-type task wrenches with `set`).
    pub fn with_mass(mut self, mass: Real, set: &TaskSet) -> Self {
        self.mass = mass;
        self.tasks = set.wrenches(mass, &self.gravity);
        self
    }
}

/// A grasp quality metric.
pub trait QualityMetric: Send + Sync {
    /// The metric's name (`stability`, `mngf`, ...).
    fn name(&self) -> &'static str;
    /// Whether lower or higher is better.
    fn direction(&self) -> Direction;
    /// Evaluate on contacts.
    fn evaluate(&self, contacts: &[Contact], ctx: &GraspContext) -> MetricValue;
    /// Whether an evaluation solves an optimisation problem (a Clarabel SOCP, a search over
    /// wrench directions, a convex hull): tens of microseconds or more, where the others take
    /// well under one. A planner skips these for grasps already infeasible for other reasons
    /// ([`crate::grasp`]). The default is false.
    fn expensive(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn task_sets() {
        let g = Vec3::new(0.0, 0.0, -9.81);
        assert_eq!(
            TaskSet::Gravity.wrenches(2.0, &g),
            vec![[0.0, 0.0, -19.62, 0.0, 0.0, 0.0]]
        );
        let six = TaskSet::Gravity6.wrenches(1.0, &g);
        assert_eq!(six.len(), 6);
        assert!(six
            .iter()
            .all(|w| (w.iter().map(|x| x.abs()).sum::<f64>() - 9.81).abs() < 1e-12));
        let ball = TaskSet::parse("ball:50").unwrap().wrenches(1.0, &g);
        assert_eq!(ball.len(), 50);
        assert!(ball
            .iter()
            .all(|w| (w.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12));
        // Deterministic.
        assert_eq!(ball, ball_directions(50));
        assert!(TaskSet::parse("ball:0").is_none() && TaskSet::parse("nope").is_none());
    }
}

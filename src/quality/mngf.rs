//! The Max-Normal-Grasping-Force quality of G. Liu, J. Xu, X. Wang and Z. Li (2004), "On
//! quality functions for grasp synthesis, fixture planning, and coordinated manipulation",
//! IEEE Transactions on Automation Science and Engineering 1(2):146-162 (the reference
//! Walha et al. 2012 give for it), here with the exact (second-order) friction cones.
//!
//! For a task wrench `w`, `p(w) = min t` subject to `G f = -w` (the contact forces balance
//! `w`), every `f_i` in its friction cone (`|f_t| <= mu f_n`; soft fingers also
//! `|tau_n| <= gamma f_n`) and `f_i,n <= t`. The metric over a task set is `max_w p(w)` in
//! newtons, lower is better: the largest normal force any finger must apply to resist the
//! worst task wrench. It is `Infeasible` where some `w` cannot be resisted. A zero task wrench
//! (zero gravity) needs no force: `p = 0` exactly, without a solve.
//!
//! Solved with Clarabel: variables `(f, t)`, a `ZeroConeT(6)` for equilibrium, a
//! `NonnegativeConeT` for the bounds (and soft-finger torsion), a `SecondOrderConeT(3)` per
//! contact. One solver serves all wrenches of a set: only `b` changes (`update_b`, presolve
//! off). The wrenches are scaled to a largest norm of 10 before solving and the values scaled
//! back (`p` is positively homogeneous), which suits the solver's absolute tolerances.
//!
//! ```
//! use graspswarm::contact::{Contact, ContactModel};
//! use graspswarm::math::Vec3;
//! use graspswarm::quality::{mngf::Mngf, GraspContext, QualityMetric, TaskSet};
//! // 4 contacts on the equator of a sphere hold 0.1 kg against gravity along -z:
//! // each needs m g / (k mu) = 0.981 / (4 * 0.5) N.
//! let contacts: Vec<Contact> = (0..4).map(|i| {
//!     let a = i as f64 * std::f64::consts::FRAC_PI_2;
//!     let p = Vec3::new(a.cos(), a.sin(), 0.0) * 0.025;
//!     Contact { point: p, normal: -p.normalize(), mu: 0.5, finger: i, model: ContactModel::Hard, gap: 0.0 }
//! }).collect();
//! let ctx = GraspContext::new(Vec3::zeros(), 0.025).with_tasks(&TaskSet::Gravity);
//! let v = Mngf.evaluate(&contacts, &ctx);
//! assert!((v.value.unwrap() - 0.981 / 2.0).abs() < 1e-6);
//! ```

use super::socp::{layout, Builder};
use super::{Direction, GraspContext, MetricValue, QualityMetric, Status};
use crate::contact::Contact;
use crate::math::Real;
use clarabel::solver::{IPSolver, SolverStatus};

/// The mngf metric.
#[derive(Debug, Clone, Copy, Default)]
pub struct Mngf;

/// The metric value of a solved mngf SOCP whose variable `t` is the largest normal force.
fn outcome(s: &clarabel::solver::DefaultSolution<Real>, t: usize) -> MetricValue {
    match s.status {
        SolverStatus::Solved => MetricValue::ok(s.x[t].max(0.0)),
        SolverStatus::AlmostSolved => MetricValue {
            value: Some(s.x[t].max(0.0)).filter(|v| v.is_finite()),
            status: Status::Inaccurate,
        },
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            MetricValue::none(Status::Infeasible)
        }
        _ => MetricValue::none(Status::Inaccurate),
    }
}

/// A cheap exact rejection: the contact forces must sum to `v = -w_force`, and if every
/// friction cone lies strictly on the far side of the plane normal to `v`
/// (`v . n_i + mu_i |v_t,i| < 0` for every contact, the largest `v . c` over the cone's unit
/// normal slice), no sum of cone members can equal `v`: `w` is infeasible. It never rejects a
/// feasible wrench (it only tests a separating direction), so values are unchanged.
pub fn force_separable(contacts: &[Contact], w: &[Real; 6]) -> bool {
    let v = -crate::math::Vec3::new(w[0], w[1], w[2]);
    let norm = v.norm();
    if norm <= 1e-12 {
        return false;
    }
    let v = v / norm;
    contacts.iter().all(|c| {
        let vn = v.dot(&c.normal);
        let vt = (v - c.normal * vn).norm();
        vn + c.mu * vt < -1e-9
    })
}

/// The norm the largest task wrench is scaled to before solving. Clarabel's absolute
/// tolerances (1e-8) suit data of that order: over 60 random grasps (3-6 contacts, 0.01-3 kg,
/// gravity6, 360 solves) it takes 7.7% fewer interior-point iterations than the wrenches in
/// newtons and halves the worst error against a solve at 1e-13 tolerances (3.8e-8 against
/// 7.3e-8 relative).
const WRENCH_NORM: Real = 10.0;

/// `p(w)` for every task wrench of the context, in order.
pub fn per_wrench(contacts: &[Contact], ctx: &GraspContext) -> Vec<MetricValue> {
    solve_wrenches(contacts, ctx, false)
}

/// [`per_wrench`], optionally stopping after the first wrench that is not `Ok` (the metric is
/// then decided).
fn solve_wrenches(contacts: &[Contact], ctx: &GraspContext, stop_early: bool) -> Vec<MetricValue> {
    if contacts.is_empty() || ctx.tasks.is_empty() {
        return vec![MetricValue::none(Status::NotApplicable); ctx.tasks.len()];
    }
    let l = layout(contacts, ctx);
    let t = l.nforce; // index of t
    let nvars = l.nforce + 1;
    let mut b = Builder::new();
    // `p` is positively homogeneous (`p(s w) = s p(w)`): solve for the task wrenches scaled to
    // a largest norm of `WRENCH_NORM` and scale the values back.
    let largest = ctx
        .tasks
        .iter()
        .map(|w| w.iter().map(|x| x * x).sum::<Real>().sqrt())
        .fold(0.0, Real::max);
    let scale = if largest > 0.0 && largest.is_finite() {
        WRENCH_NORM / largest
    } else {
        1.0
    };
    let w0 = ctx.tasks[0];
    let rhs: [Real; 6] = std::array::from_fn(|r| -w0[r] * scale);
    b.equilibrium(&l, &rhs);
    let mut nonneg = 0;
    for &o in &l.offset {
        b.le_row(&[(o, 1.0), (t, -1.0)], 0.0);
        nonneg += 1;
    }
    nonneg += b.torsion_rows(&l, None);
    b.close_nonneg(nonneg);
    b.friction_cones(&l, None);
    let Some(mut solver) = b.linear_solver(nvars, t, 1.0) else {
        return vec![MetricValue::none(Status::Inaccurate); ctx.tasks.len()];
    };
    let mut out = Vec::with_capacity(ctx.tasks.len());
    let mut bvec = b.b.clone();
    for (k, w) in ctx.tasks.iter().enumerate() {
        // No wrench to resist (zero gravity): no force is needed, exactly.
        if w.iter().all(|x| *x == 0.0) {
            out.push(MetricValue::ok(0.0));
            continue;
        }
        if k > 0 {
            for r in 0..6 {
                bvec[r] = -w[r] * scale;
            }
            if solver.update_b(&bvec).is_err() {
                out.push(MetricValue::none(Status::Inaccurate));
                continue;
            }
        }
        solver.solve();
        let mut v = outcome(&solver.solution, t);
        v.value = v.value.map(|x| x / scale);
        out.push(v);
        if stop_early && !matches!(v.status, Status::Ok | Status::Inaccurate) {
            break;
        }
    }
    out
}

/// `max_w p(w)` over all task wrenches as one SOCP: the problems are independent, so
/// `max_w min_{f_w} t_w = min_{f_1..f_W, T} T` subject to every block's constraints with
/// `f_w,n <= T`. One solve instead of one per wrench (compare [`per_wrench`]).
pub fn joint(contacts: &[Contact], ctx: &GraspContext) -> MetricValue {
    if contacts.is_empty() || ctx.tasks.is_empty() {
        return MetricValue::none(Status::NotApplicable);
    }
    let base = layout(contacts, ctx);
    let nb = base.nforce;
    let t = nb * ctx.tasks.len();
    let nvars = t + 1;
    let mut b = Builder::new();
    let blocks: Vec<super::socp::Layout> = (0..ctx.tasks.len())
        .map(|k| super::socp::Layout {
            wrenches: base.wrenches.clone(),
            offset: base.offset.iter().map(|o| o + k * nb).collect(),
            nforce: nb,
        })
        .collect();
    for (l, w) in blocks.iter().zip(&ctx.tasks) {
        b.equilibrium(l, &[-w[0], -w[1], -w[2], -w[3], -w[4], -w[5]]);
    }
    let mut nonneg = 0;
    for l in &blocks {
        for &o in &l.offset {
            b.le_row(&[(o, 1.0), (t, -1.0)], 0.0);
            nonneg += 1;
        }
        nonneg += b.torsion_rows(l, None);
    }
    b.close_nonneg(nonneg);
    for l in &blocks {
        b.friction_cones(l, None);
    }
    let Some(mut solver) = b.linear_solver(nvars, t, 1.0) else {
        return MetricValue::none(Status::Inaccurate);
    };
    solver.solve();
    let s = &solver.solution;
    outcome(s, t)
}

impl QualityMetric for Mngf {
    fn name(&self) -> &'static str {
        "mngf"
    }
    fn direction(&self) -> Direction {
        Direction::Lower
    }
    fn expensive(&self) -> bool {
        true
    }
    fn evaluate(&self, contacts: &[Contact], ctx: &GraspContext) -> MetricValue {
        // A wrench whose force no friction cone can help with is infeasible: skip the solves.
        if !contacts.is_empty() && ctx.tasks.iter().any(|w| force_separable(contacts, w)) {
            return MetricValue::none(Status::Infeasible);
        }
        let all = solve_wrenches(contacts, ctx, true);
        if all.is_empty() {
            return MetricValue::none(Status::NotApplicable);
        }
        let mut worst: Option<Real> = None;
        let mut status = Status::Ok;
        for v in &all {
            match v.status {
                Status::Ok => {}
                Status::Inaccurate if v.value.is_some() => status = Status::Inaccurate,
                other => return MetricValue::none(other),
            }
            worst = Some(worst.map_or(v.value.unwrap_or(0.0), |x: Real| {
                x.max(v.value.unwrap_or(0.0))
            }));
        }
        MetricValue {
            value: worst,
            status,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Clarabel's statuses as metric statuses: `Solved` is `ok`; `AlmostSolved` (reduced
    /// accuracy) is `inaccurate` with its value, which the planner uses as it is (the status is
    /// stored with it); a primal infeasibility is `infeasible`; anything else `inaccurate`
    /// without a value, which the planner counts as an undefined objective.
    #[test]
    fn solver_statuses_become_metric_statuses() {
        let mut s = clarabel::solver::DefaultSolution::<Real>::new(2, 1);
        s.x = vec![0.0, 0.75];
        let cases = [
            (SolverStatus::Solved, Status::Ok, Some(0.75)),
            (SolverStatus::AlmostSolved, Status::Inaccurate, Some(0.75)),
            (SolverStatus::PrimalInfeasible, Status::Infeasible, None),
            (
                SolverStatus::AlmostPrimalInfeasible,
                Status::Infeasible,
                None,
            ),
            (SolverStatus::MaxIterations, Status::Inaccurate, None),
            (SolverStatus::NumericalError, Status::Inaccurate, None),
        ];
        for (solver, status, value) in cases {
            s.status = solver;
            let v = outcome(&s, 1);
            let bits = |x: Option<Real>| x.map(Real::to_bits);
            assert_eq!(
                (v.status, bits(v.value)),
                (status, bits(value)),
                "{solver:?}"
            );
        }
    }

    #[test]
    fn a_zero_task_wrench_needs_no_force_exactly() {
        // Zero gravity: every gravity6 wrench is zero, so p = 0 for any contacts (f = 0),
        // not the solver's 1e-10.
        let cs = crate::contact::sphere_contacts(3, 0.03, 0.2, 0.5);
        for k in [1, 3] {
            let mut ctx = GraspContext::new(crate::math::Vec3::zeros(), 0.03);
            ctx.gravity = crate::math::Vec3::zeros();
            let ctx = ctx.with_tasks(&super::super::TaskSet::Gravity6);
            let v = Mngf.evaluate(&cs[..k], &ctx);
            assert_eq!(v.status, Status::Ok);
            assert_eq!(v.value, Some(0.0));
        }
    }

    #[test]
    fn the_separation_test_only_rejects_infeasible_wrenches() {
        // Random contact sets, one-sided ones included: whenever the test rejects a wrench,
        // the SOCP says infeasible; and the metric is unchanged by the shortcut.
        use rand::{RngExt, SeedableRng};
        let mut rng = crate::math::SwarmRng::seed_from_u64(11);
        let mut rejected = 0;
        for trial in 0..300 {
            let k = 2 + trial % 4;
            let spread: Real = rng.random_range(0.2..3.2);
            let cs: Vec<Contact> = (0..k)
                .map(|i| {
                    let a: Real = rng.random_range(0.0..spread);
                    let b: Real = rng.random_range(-1.2..1.2);
                    let p = crate::math::Vec3::new(a.cos() * b.cos(), a.sin() * b.cos(), b.sin())
                        * 0.03;
                    Contact {
                        point: p,
                        normal: -p.normalize(),
                        mu: rng.random_range(0.1..1.0),
                        finger: i,
                        model: crate::contact::ContactModel::Hard,
                        gap: 0.0,
                    }
                })
                .collect();
            let ctx = GraspContext::new(crate::math::Vec3::zeros(), 0.03);
            let each = per_wrench(&cs, &ctx);
            for (w, v) in ctx.tasks.iter().zip(&each) {
                if force_separable(&cs, w) {
                    rejected += 1;
                    assert_eq!(v.status, Status::Infeasible, "trial {trial}: {v:?}");
                }
            }
            let full = Mngf.evaluate(&cs, &ctx);
            let slow = if each.iter().any(|v| v.status == Status::Infeasible) {
                Status::Infeasible
            } else {
                full.status
            };
            assert_eq!(full.status, slow, "trial {trial}");
        }
        assert!(
            rejected > 20,
            "the test should fire on one-sided sets ({rejected})"
        );
    }
    use crate::contact::ContactModel;
    use crate::math::{rpy, Iso3, Vec3};
    use crate::quality::TaskSet;
    use nalgebra as na;
    use proptest::prelude::*;

    fn equator(k: usize, r: f64, mu: f64) -> Vec<Contact> {
        (0..k)
            .map(|i| {
                let a = i as f64 * 2.0 * std::f64::consts::PI / k as f64;
                let p = Vec3::new(a.cos(), a.sin(), 0.0) * r;
                Contact {
                    point: p,
                    normal: -p.normalize(),
                    mu,
                    finger: i,
                    model: ContactModel::Hard,
                    gap: 0.0,
                }
            })
            .collect()
    }

    #[test]
    fn equatorial_contacts_hold_weight_with_mg_over_k_mu() {
        for k in 3..7 {
            for mu in [0.3, 0.5, 1.0] {
                let ctx = GraspContext::new(Vec3::zeros(), 0.025).with_mass(0.2, &TaskSet::Gravity);
                let v = Mngf.evaluate(&equator(k, 0.025, mu), &ctx);
                let expect = 0.2 * 9.81 / (k as f64 * mu);
                assert_eq!(v.status, Status::Ok);
                assert!(
                    (v.value.unwrap() - expect).abs() < 1e-6 * expect,
                    "k {k} mu {mu}: {v:?} vs {expect}"
                );
            }
        }
    }

    /// `p` is positively homogeneous and the wrenches are solved at one norm, so the value is
    /// proportional to the mass to rounding (in newtons it varied at 1e-8 across masses).
    #[test]
    fn value_is_proportional_to_the_mass() {
        let cs = crate::contact::sphere_contacts(5, 0.025, 0.3, 0.5);
        let per_kg = |m: f64| {
            let ctx = GraspContext::new(Vec3::zeros(), 0.025).with_mass(m, &TaskSet::Gravity6);
            Mngf.evaluate(&cs, &ctx).value.unwrap() / m
        };
        let base = per_kg(1.0);
        for m in [1e-3, 0.0327, 0.4, 7.0, 250.0] {
            let v = per_kg(m);
            assert!(
                (v - base).abs() <= 1e-12 * base,
                "mass {m}: {v} vs {base} per kg"
            );
        }
    }

    #[test]
    fn in_plane_push_needs_the_antipodal_force() {
        // Two antipodal contacts on x with mu = 0.5 resist a push of 1 N along +x: the contact
        // at -x pushes +x... the one at +x (normal -x) cannot pull, so the force comes from the
        // contact at -x (normal +x): f_n = 1 N, plus squeezing is free: p = 1.
        let cs = equator(2, 0.05, 0.5);
        let ctx = GraspContext {
            tasks: vec![[-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]],
            ..GraspContext::new(Vec3::zeros(), 0.05)
        };
        let v = Mngf.evaluate(&cs, &ctx);
        assert!((v.value.unwrap() - 1.0).abs() < 1e-6, "{v:?}");
        // Two hard contacts cannot resist a torque about their axis: infeasible.
        let ctx = GraspContext {
            tasks: vec![[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]],
            ..ctx
        };
        assert_eq!(Mngf.evaluate(&cs, &ctx).status, Status::Infeasible);
        // Soft fingers can: |tau| <= gamma f_n each, so f_n = tau rho / (2 gamma) with the
        // wrench's torque row tau / rho = 1 -> tau = rho.
        let soft: Vec<Contact> = cs
            .iter()
            .map(|c| Contact {
                model: ContactModel::Soft { gamma: 0.01 },
                ..*c
            })
            .collect();
        let v = Mngf.evaluate(&soft, &ctx);
        assert!(
            (v.value.unwrap() - 0.05 / (2.0 * 0.01)).abs() < 1e-5,
            "{v:?}"
        );
    }

    #[test]
    fn joint_solve_equals_the_worst_single_solve() {
        for k in 3..6 {
            let mut cs = equator(k, 0.03, 0.6);
            for (i, c) in cs.iter_mut().enumerate() {
                c.point.z = 0.003 * i as f64;
            }
            for set in [TaskSet::Gravity6, TaskSet::Ball(10)] {
                let ctx = GraspContext::new(Vec3::zeros(), 0.03).with_tasks(&set);
                let each = per_wrench(&cs, &ctx);
                let j = joint(&cs, &ctx);
                if each.iter().all(|v| v.status == Status::Ok) {
                    let worst = each.iter().map(|v| v.value.unwrap()).fold(0.0, f64::max);
                    assert!(
                        (j.value.unwrap() - worst).abs() <= 1e-7 * worst,
                        "{k}: {j:?} vs {worst}"
                    );
                } else {
                    assert_eq!(j.status, Status::Infeasible);
                }
            }
        }
    }

    #[test]
    fn gravity6_is_the_worst_axis_and_reuses_one_solver() {
        let cs = equator(4, 0.025, 0.5);
        let ctx = GraspContext::new(Vec3::zeros(), 0.025);
        let each = per_wrench(&cs, &ctx);
        assert_eq!(each.len(), 6);
        let worst = each.iter().map(|v| v.value.unwrap()).fold(0.0, f64::max);
        assert!((Mngf.evaluate(&cs, &ctx).value.unwrap() - worst).abs() < 1e-12);
        // Along z (perpendicular to the contact plane) it is m g / (k mu) = 0.4905.
        assert!((each[4].value.unwrap() - 0.981 / 2.0).abs() < 1e-6);
        assert!((each[5].value.unwrap() - 0.981 / 2.0).abs() < 1e-6);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn invariant_under_rigid_motion_and_permutation(r in -3.0f64..3.0, p in -1.5f64..1.5, y in -3.0f64..3.0, shift in 0usize..5) {
            let mut cs = equator(5, 0.03, 0.6);
            for (i, c) in cs.iter_mut().enumerate() {
                c.point.z = 0.004 * (i as f64 - 2.0);
            }
            let ctx = GraspContext::new(Vec3::zeros(), 0.03).with_tasks(&TaskSet::Ball(8));
            let v0 = Mngf.evaluate(&cs, &ctx);
            // Move contacts and task wrenches rigidly (forces and torques rotate).
            let iso = Iso3::from_parts(na::Translation3::new(0.2, -0.1, 0.5), rpy(r, p, y));
            let mut moved: Vec<Contact> = cs.iter().map(|c| c.moved(&iso)).collect();
            moved.rotate_left(shift);
            let tasks = ctx.tasks.iter().map(|w| {
                let f = iso.rotation * Vec3::new(w[0], w[1], w[2]);
                let t = iso.rotation * Vec3::new(w[3], w[4], w[5]);
                [f.x, f.y, f.z, t.x, t.y, t.z]
            }).collect();
            let mctx = GraspContext { center: iso.translation.vector, tasks, ..ctx.clone() };
            let v1 = Mngf.evaluate(&moved, &mctx);
            prop_assert_eq!(v0.status, v1.status);
            if let (Some(a), Some(b)) = (v0.value, v1.value) {
                prop_assert!((a - b).abs() < 1e-6 * a.max(1.0), "{a} vs {b}");
            }
        }
    }
}

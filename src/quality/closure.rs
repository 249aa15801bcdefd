//! Force closure with exact friction cones (Murray, Li and Sastry 1994, Prop. 5.2): the
//! origin lies strictly inside `W_L1` iff `G` has rank 6 and some internal force `G f = 0`
//! has every `f_i` strictly inside its cone. Decided by the SOCP
//! `max delta  s.t.  G f = 0,  sum f_n = 1,  (mu_i f_i,n - delta, f_i,t) in SOC(3)` (soft
//! fingers also `gamma f_n - |tau| >= delta`), `delta <= 1`: force closure iff `delta > 1e-9`
//! and `sigma_min(G) > 1e-9`. The metric's value is 1 (force closure) or 0.

use super::socp::{layout, Builder};
use super::{
    singular::singular_values, Direction, GraspContext, MetricValue, QualityMetric, Status,
};
use crate::contact::Contact;
use crate::math::Real;
use clarabel::solver::{IPSolver, SolverStatus};

/// The force-closure test.
#[derive(Debug, Clone, Copy, Default)]
pub struct ForceClosure;

/// The interior margin `delta` of the best internal force (`None` if the solver failed).
pub fn interior_margin(contacts: &[Contact], ctx: &GraspContext) -> Option<Real> {
    if contacts.is_empty() {
        return Some(0.0);
    }
    let l = layout(contacts, ctx);
    let d = l.nforce;
    let nvars = d + 1;
    let mut b = Builder::new();
    b.equilibrium(&l, &[0.0; 6]);
    // sum f_n = 1 as a zero-cone row.
    let entries: Vec<(usize, Real)> = l.offset.iter().map(|&o| (o, 1.0)).collect();
    b.le_row(&entries, 1.0);
    b.close_zero(1);
    let mut nonneg = 1;
    b.le_row(&[(d, 1.0)], 1.0);
    nonneg += b.torsion_rows(&l, Some(d));
    b.close_nonneg(nonneg);
    b.friction_cones(&l, Some(d));
    let mut solver = b.linear_solver(nvars, d, -1.0)?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(solver.solution.x[d]),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Some(Real::NEG_INFINITY)
        }
        _ => None,
    }
}

/// True when the grasp is force closure.
pub fn is_force_closure(contacts: &[Contact], ctx: &GraspContext) -> Option<bool> {
    if singular_values(contacts, ctx)[5] <= 1e-9 {
        return Some(false);
    }
    interior_margin(contacts, ctx).map(|d| d > 1e-9)
}

impl QualityMetric for ForceClosure {
    fn name(&self) -> &'static str {
        "force-closure"
    }
    fn direction(&self) -> Direction {
        Direction::Higher
    }
    fn expensive(&self) -> bool {
        true
    }
    fn evaluate(&self, contacts: &[Contact], ctx: &GraspContext) -> MetricValue {
        match is_force_closure(contacts, ctx) {
            Some(true) => MetricValue::ok(1.0),
            Some(false) => MetricValue {
                value: Some(0.0),
                status: Status::NotForceClosure,
            },
            None => MetricValue::none(Status::Inaccurate),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::ContactModel;
    use crate::math::Vec3;

    fn on_sphere(dirs: &[Vec3], mu: f64, model: ContactModel) -> Vec<Contact> {
        dirs.iter()
            .enumerate()
            .map(|(i, d)| {
                let p = d.normalize() * 0.03;
                Contact {
                    point: p,
                    normal: -p.normalize(),
                    mu,
                    finger: i,
                    model,
                    gap: 0.0,
                }
            })
            .collect()
    }

    #[test]
    fn classic_cases() {
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        let tri: Vec<Vec3> = (0..3)
            .map(|i| {
                let a = i as f64 * 2.0944;
                Vec3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        // Three hard contacts with friction on a sphere's equator: force closure (tangential
        // forces make every torque about the centre); without friction, not.
        assert_eq!(
            is_force_closure(&on_sphere(&tri, 0.5, ContactModel::Hard), &ctx),
            Some(true)
        );
        assert_eq!(
            is_force_closure(&on_sphere(&tri, 0.0, ContactModel::Hard), &ctx),
            Some(false)
        );
        // Two antipodal hard contacts cannot resist torque about their axis; soft ones can.
        let pair = [Vec3::x(), -Vec3::x()];
        assert_eq!(
            is_force_closure(&on_sphere(&pair, 0.5, ContactModel::Hard), &ctx),
            Some(false)
        );
        assert_eq!(
            is_force_closure(
                &on_sphere(&pair, 0.5, ContactModel::Soft { gamma: 0.01 }),
                &ctx
            ),
            Some(true)
        );
        // Cube: two pairs of antipodal contacts, off-centre, hard, mu = 0.5: force closure.
        let h = 0.035;
        let cube = vec![
            Contact {
                point: Vec3::new(h, 0.01, 0.01),
                normal: -Vec3::x(),
                mu: 0.5,
                finger: 0,
                model: ContactModel::Hard,
                gap: 0.0,
            },
            Contact {
                point: Vec3::new(-h, 0.01, 0.01),
                normal: Vec3::x(),
                mu: 0.5,
                finger: 1,
                model: ContactModel::Hard,
                gap: 0.0,
            },
            Contact {
                point: Vec3::new(-0.01, h, -0.01),
                normal: -Vec3::y(),
                mu: 0.5,
                finger: 2,
                model: ContactModel::Hard,
                gap: 0.0,
            },
            Contact {
                point: Vec3::new(-0.01, -h, -0.01),
                normal: Vec3::y(),
                mu: 0.5,
                finger: 3,
                model: ContactModel::Hard,
                gap: 0.0,
            },
        ];
        let cctx = GraspContext::new(Vec3::zeros(), h * 3f64.sqrt());
        assert_eq!(is_force_closure(&cube, &cctx), Some(true));
        // Without friction it is not.
        let slick: Vec<Contact> = cube.iter().map(|c| Contact { mu: 0.0, ..*c }).collect();
        assert_eq!(is_force_closure(&slick, &cctx), Some(false));
        // Contacts all on one side cannot squeeze: not force closure.
        let side: Vec<Contact> = cube
            .iter()
            .map(|c| Contact {
                normal: -Vec3::x(),
                point: Vec3::new(h, c.point.y, c.point.z),
                ..*c
            })
            .collect();
        assert_eq!(is_force_closure(&side, &cctx), Some(false));
    }
}

//! `epsilon-l1-lin`: the Ferrari-Canny L1 quality on linearised friction cones, as GraspIt
//! computes it, through Qhull (the library GraspIt and Dex-Net use). Behind the cargo feature
//! `qhull` (its bindings need libclang when building).
//!
//! Each cone is replaced by `m` edges (default 8) `n + mu (cos(2 pi j/m) t1 + sin(2 pi j/m) t2)`,
//! with GraspIt's tangents `t1 = normalise(n x X)` (or `n x Y` when `|n . X| > 0.9`) and
//! `t2 = n x t1`; a soft contact's edges also carry `+-gamma` of torsion. The grasp wrench
//! space is the convex hull of all edge wrenches `[f; (r x f) / rho]`; Qhull returns its
//! facets as unit outward normals `a` and offsets `b` (`a . w + b = 0` on the facet), and
//! `epsilon = min_facets (-b)`, the distance from the origin to the nearest facet plane; 0 with
//! `NotForceClosure` when the origin is not strictly inside (some `-b <= 0`) or the hull is
//! not full-dimensional. Qhull runs on joggled input (`QJ`, as GraspIt runs it); a Qhull
//! failure is `Inaccurate` without a value, never 0.

use super::{contact_wrenches, Direction, GraspContext, MetricValue, QualityMetric, Status};
use crate::contact::Contact;
use crate::math::Real;

/// The linearised L1 epsilon with `edges` edges per friction cone.
#[derive(Debug, Clone, Copy)]
pub struct EpsilonLinearized {
    /// Edges per cone.
    pub edges: usize,
}

impl Default for EpsilonLinearized {
    fn default() -> Self {
        EpsilonLinearized { edges: 8 }
    }
}

/// The edge wrenches of every contact's linearised cone (row-major, 6 per wrench).
pub fn edge_wrenches(contacts: &[Contact], ctx: &GraspContext, edges: usize) -> Vec<Real> {
    let mut out = Vec::new();
    for c in contacts {
        let w = contact_wrenches(c, ctx);
        for j in 0..edges {
            let base = w.cone_edge(j, edges);
            if w.soft {
                for sign in [1.0, -1.0] {
                    out.extend((0..6).map(|k| base[k] + sign * w.gamma * w.torsion[k]));
                }
            } else {
                out.extend_from_slice(&base);
            }
        }
    }
    out
}

/// The linearised epsilon (0 when not force closure), or `None` when Qhull fails (an error
/// status, never a value).
pub fn epsilon_linearized(contacts: &[Contact], ctx: &GraspContext, edges: usize) -> Option<Real> {
    let pts = edge_wrenches(contacts, ctx, edges);
    if pts.len() < 7 * 6 {
        return Some(0.0);
    }
    let scale = pts.iter().fold(0.0, |m: Real, x| m.max(x.abs()));
    // Joggled input (`QJ`), as GraspIt runs Qhull: a flat (lower-dimensional) wrench set
    // gives a hull whose facets pass within rounding of the origin, not an error.
    let builder = qhull::Qh::builder().compute(true).qhull_args(["QJ"]).ok()?;
    let qh = builder.build_managed(6, pts).ok()?;
    let mut eps = Real::INFINITY;
    for f in qh.facets() {
        f.normal()?;
        eps = eps.min(-f.offset());
    }
    // The joggle moves the points by some 1e-11 of their size: a hull face through the origin
    // ends that close to it (a flat wrench set, two contacts), which is no ball.
    Some(if eps.is_finite() && eps > 1e-8 * scale {
        eps
    } else {
        0.0
    })
}

impl QualityMetric for EpsilonLinearized {
    fn name(&self) -> &'static str {
        "epsilon-l1-lin"
    }
    fn direction(&self) -> Direction {
        Direction::Higher
    }
    fn expensive(&self) -> bool {
        true
    }
    fn evaluate(&self, contacts: &[Contact], ctx: &GraspContext) -> MetricValue {
        if contacts.is_empty() {
            return MetricValue::none(Status::NotApplicable);
        }
        match epsilon_linearized(contacts, ctx, self.edges) {
            Some(e) if e > 1e-12 => MetricValue::ok(e),
            Some(_) => MetricValue {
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
    use crate::quality::epsilon::{epsilon, Norm};

    fn grasp(k: usize, tilt: f64, mu: f64) -> Vec<Contact> {
        crate::contact::sphere_contacts(k, 0.03, tilt, mu)
    }

    #[test]
    fn linearised_is_sandwiched_by_exact_epsilons() {
        // The m-gon inscribed in each friction disk contains the disk of radius mu cos(pi/m):
        // eps_exact(mu cos(pi/m)) <= eps_lin(m) <= eps_exact(mu), and it grows with nested m.
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        for (k, tilt) in [(4, 0.4), (5, 0.3)] {
            let exact = epsilon(&grasp(k, tilt, 0.5), &ctx, Norm::L1).value;
            let mut prev = 0.0;
            for m in [4, 8, 16, 32] {
                let lin = epsilon_linearized(&grasp(k, tilt, 0.5), &ctx, m).unwrap();
                let shrunk = epsilon(
                    &grasp(k, tilt, 0.5 * (std::f64::consts::PI / m as f64).cos()),
                    &ctx,
                    Norm::L1,
                )
                .value;
                assert!(
                    lin <= exact * (1.0 + 1e-6),
                    "k {k} m {m}: lin {lin} > exact {exact}"
                );
                assert!(
                    lin >= shrunk * (1.0 - 1e-4),
                    "k {k} m {m}: lin {lin} < shrunk-cone exact {shrunk}"
                );
                assert!(
                    lin >= prev * (1.0 - 1e-9),
                    "nested edges never lower epsilon"
                );
                prev = lin;
            }
            assert!(
                (exact - prev) / exact < 0.01,
                "m = 32 is within 1% of the exact value"
            );
        }
    }

    #[test]
    fn frictionless_polytope_matches_the_exact_minimisation() {
        // Without friction the exact wrench space is the polytope Qhull builds: both agree.
        let h = 0.035;
        let mut cs = Vec::new();
        for (axis, n) in [(0usize, Vec3::x()), (1, Vec3::y()), (2, Vec3::z())] {
            for s in [1.0, -1.0] {
                for off in [-0.01, 0.012] {
                    let mut p = Vec3::zeros();
                    p[axis] = s * h;
                    p[(axis + 1) % 3] = off;
                    p[(axis + 2) % 3] = 0.5 * off;
                    cs.push(Contact {
                        point: p,
                        normal: -s * n,
                        mu: 0.0,
                        finger: cs.len(),
                        model: ContactModel::Hard,
                        gap: 0.0,
                    });
                }
            }
        }
        let ctx = GraspContext::new(Vec3::zeros(), h * 3f64.sqrt());
        let lin = epsilon_linearized(&cs, &ctx, 4).unwrap();
        let exact = epsilon(&cs, &ctx, Norm::L1).value;
        assert!(
            lin > 0.0,
            "12 frictionless contacts on the cube's faces: force closure"
        );
        assert!(
            (lin - exact).abs() <= 1e-6 * lin,
            "qhull {lin} vs exact {exact}"
        );
    }

    #[test]
    fn two_contacts_are_not_force_closure() {
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        let v = EpsilonLinearized::default().evaluate(&grasp(2, 0.0, 0.5), &ctx);
        assert_eq!(v.status, Status::NotForceClosure);
    }
}

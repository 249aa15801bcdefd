//! Singular values of the grasp matrix: `sigma-min`, the smallest of the six singular values
//! of `G` (0 when `G` has fewer than 6 columns or rank below 6; the wrench hardest to produce,
//! Li and Sastry 1988), and `isotropy`, `sigma_min / sigma_max` (Kim et al. 2001's grasp
//! isotropy index), both higher-is-better.
//!
//! ```
//! use graspswarm::contact::{Contact, ContactModel};
//! use graspswarm::math::Vec3;
//! use graspswarm::quality::{singular::singular_values, GraspContext};
//! let c = Contact { point: Vec3::x(), normal: -Vec3::x(), mu: 0.5, finger: 0, model: ContactModel::Hard, gap: 0.0 };
//! let s = singular_values(&[c], &GraspContext::new(Vec3::zeros(), 1.0));
//! assert_eq!(s[5], 0.0); // one contact cannot span six wrench dimensions
//! ```

use super::{grasp_matrix, Direction, GraspContext, MetricValue, QualityMetric, Status};
use crate::contact::Contact;
use crate::math::Real;

/// The six singular values of `G`, descending (zeros past its column count).
pub fn singular_values(contacts: &[Contact], ctx: &GraspContext) -> [Real; 6] {
    let g = grasp_matrix(contacts, ctx);
    let mut out = [0.0; 6];
    if g.ncols() == 0 {
        return out;
    }
    let mut s: Vec<Real> = g.singular_values().iter().copied().collect();
    s.sort_by(|a, b| b.total_cmp(a));
    for (o, v) in out.iter_mut().zip(s) {
        *o = v;
    }
    out
}

/// `sigma-min`.
#[derive(Debug, Clone, Copy, Default)]
pub struct SigmaMin;

impl QualityMetric for SigmaMin {
    fn name(&self) -> &'static str {
        "sigma-min"
    }
    fn direction(&self) -> Direction {
        Direction::Higher
    }
    fn evaluate(&self, contacts: &[Contact], ctx: &GraspContext) -> MetricValue {
        if contacts.is_empty() {
            return MetricValue::none(Status::NotApplicable);
        }
        MetricValue::ok(singular_values(contacts, ctx)[5])
    }
}

/// `isotropy`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Isotropy;

impl QualityMetric for Isotropy {
    fn name(&self) -> &'static str {
        "isotropy"
    }
    fn direction(&self) -> Direction {
        Direction::Higher
    }
    fn evaluate(&self, contacts: &[Contact], ctx: &GraspContext) -> MetricValue {
        let s = singular_values(contacts, ctx);
        if s[0] <= 0.0 {
            return MetricValue::none(Status::NotApplicable);
        }
        MetricValue::ok(s[5] / s[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::ContactModel;
    use crate::math::{rpy, Iso3, Vec3};
    use nalgebra as na;
    use proptest::prelude::*;

    fn contact(p: Vec3, n: Vec3) -> Contact {
        Contact {
            point: p,
            normal: n,
            mu: 0.5,
            finger: 0,
            model: ContactModel::Hard,
            gap: 0.0,
        }
    }

    #[test]
    fn singular_values_match_the_eigenvalues_of_g_gt() {
        let cs: Vec<Contact> = (0..4)
            .map(|i| {
                let a = i as f64 * 1.7;
                let p = Vec3::new(a.cos(), a.sin(), 0.3 * a.sin()).normalize() * 0.04;
                contact(p, -p.normalize())
            })
            .collect();
        let ctx = GraspContext::new(Vec3::zeros(), 0.04);
        let s = singular_values(&cs, &ctx);
        let g = grasp_matrix(&cs, &ctx);
        let mut e: Vec<f64> = na::SymmetricEigen::new(&g * g.transpose())
            .eigenvalues
            .iter()
            .map(|l| l.max(0.0).sqrt())
            .collect();
        e.sort_by(|a, b| b.total_cmp(a));
        for k in 0..6 {
            assert!((s[k] - e[k]).abs() < 1e-9, "{k}: {} vs {}", s[k], e[k]);
        }
    }

    #[test]
    fn single_contact_singular_values_by_hand() {
        // Contact at (r,0,0) pushing -x with rho = r: columns -x; t1 = -x cross y ... the
        // three unit forces give G^T G = I + (torque part): tangential columns have torque
        // r x t / rho of unit norm, so their singular value is sqrt(2); the normal one 1.
        let ctx = GraspContext::new(Vec3::zeros(), 0.05);
        let s = singular_values(&[contact(Vec3::new(0.05, 0.0, 0.0), -Vec3::x())], &ctx);
        assert!((s[0] - 2f64.sqrt()).abs() < 1e-12 && (s[1] - 2f64.sqrt()).abs() < 1e-12);
        assert!((s[2] - 1.0).abs() < 1e-12 && s[3] == 0.0);
    }

    proptest! {
        #[test]
        fn invariant_under_rotation_of_the_whole_grasp(r in -3.0f64..3.0, p in -1.5f64..1.5, y in -3.0f64..3.0) {
            let cs: Vec<Contact> = (0..4).map(|i| {
                let a = i as f64 * 1.3 + 0.2;
                let q = Vec3::new(a.cos(), a.sin(), (2.0 * a).sin()).normalize() * 0.03;
                contact(q, -q.normalize())
            }).collect();
            let ctx = GraspContext::new(Vec3::zeros(), 0.03);
            let iso = Iso3::from_parts(na::Translation3::new(0.1, 0.2, 0.3), rpy(r, p, y));
            let moved: Vec<Contact> = cs.iter().map(|c| c.moved(&iso)).collect();
            let mctx = GraspContext::new(iso.translation.vector, 0.03);
            let (a, b) = (singular_values(&cs, &ctx), singular_values(&moved, &mctx));
            for k in 0..6 { prop_assert!((a[k] - b[k]).abs() < 1e-10); }
        }
    }
}

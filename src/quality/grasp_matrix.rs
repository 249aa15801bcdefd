//! Contact frames and the grasp matrix.
//!
//! Contact `i` at `p_i` with inward unit normal `n_i` gets tangents
//! `t1 = normalise(n x X)` (X the world x axis, or the y axis when `|n . X| > 0.9`) and
//! `t2 = n x t1`, GraspIt's convention. A local force `(f_n, f_t1, f_t2)` is the world force
//! `f_n n + f_t1 t1 + f_t2 t2`; its wrench about the centre `c` is `[f; (r x f) / rho]` with
//! `r = p - c` and `rho` the torque scale. The grasp matrix `G` stacks, per contact, the
//! wrenches of the unit local forces: 3 columns for a hard finger, 4 for a soft finger (the
//! fourth is the torsion `[0; n / rho]`), so `w = G f`.
//!
//! ```
//! use graspswarm::contact::{Contact, ContactModel};
//! use graspswarm::math::Vec3;
//! use graspswarm::quality::{grasp_matrix, GraspContext};
//! let c = Contact { point: Vec3::new(0.1, 0.0, 0.0), normal: -Vec3::x(), mu: 0.5, finger: 0,
//!                   model: ContactModel::Hard, gap: 0.0 };
//! let g = grasp_matrix(&[c], &GraspContext::new(Vec3::zeros(), 0.1));
//! assert_eq!(g.shape(), (6, 3));
//! // The normal force column: f = -x, torque r x f = 0.
//! assert_eq!(g.column(0).as_slice(), &[-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
//! ```

use super::GraspContext;
use crate::contact::{Contact, ContactModel};
use crate::math::{Real, Vec3};
use nalgebra as na;

/// The tangent pair of a contact normal (GraspIt's rule).
pub fn tangents(n: &Vec3) -> (Vec3, Vec3) {
    let axis = if n.x.abs() > 0.9 {
        Vec3::y()
    } else {
        Vec3::x()
    };
    let t1 = n.cross(&axis).normalize();
    let t2 = n.cross(&t1);
    (t1, t2)
}

/// The unit-force wrenches of one contact: normal, two tangents, and (soft) torsion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactWrenches {
    /// Wrench of a unit normal force.
    pub normal: [Real; 6],
    /// Wrenches of unit tangential forces.
    pub tangent: [[Real; 6]; 2],
    /// Wrench of a unit torsional moment about the normal (soft finger), `[0; n / rho]`.
    pub torsion: [Real; 6],
    /// Friction coefficient.
    pub mu: Real,
    /// Torsional friction coefficient (0 for a hard finger).
    pub gamma: Real,
    /// Whether the contact is soft.
    pub soft: bool,
}

impl ContactWrenches {
    /// Edge `j` of `edges` of the linearised friction cone (GraspIt's; torsion left out):
    /// `n + mu (cos(2 pi j / edges) t1 + sin(2 pi j / edges) t2)`, the quarter turns' cosines
    /// and sines exactly 0 and +-1.
    pub fn cone_edge(&self, j: usize, edges: usize) -> [Real; 6] {
        let (s, c) = if (4 * j) % edges == 0 {
            [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)][(4 * j / edges) % 4]
        } else {
            (std::f64::consts::TAU * j as Real / edges as Real).sin_cos()
        };
        std::array::from_fn(|k| {
            self.normal[k] + self.mu * (c * self.tangent[0][k] + s * self.tangent[1][k])
        })
    }
}

fn wrench(f: &Vec3, r: &Vec3, rho: Real) -> [Real; 6] {
    let t = r.cross(f) / rho;
    [f.x, f.y, f.z, t.x, t.y, t.z]
}

/// The unit wrenches of a contact.
pub fn contact_wrenches(c: &Contact, ctx: &GraspContext) -> ContactWrenches {
    let n = c.normal;
    let (t1, t2) = tangents(&n);
    let r = c.point - ctx.center;
    let rho = ctx.torque_scale;
    let (gamma, soft) = match c.model {
        ContactModel::Hard => (0.0, false),
        ContactModel::Soft { gamma } => (gamma, true),
    };
    let tn = n / rho;
    ContactWrenches {
        normal: wrench(&n, &r, rho),
        tangent: [wrench(&t1, &r, rho), wrench(&t2, &r, rho)],
        torsion: [0.0, 0.0, 0.0, tn.x, tn.y, tn.z],
        mu: c.mu,
        gamma,
        soft,
    }
}

/// The grasp matrix (6 x sum of 3 per hard and 4 per soft contact).
pub fn grasp_matrix(contacts: &[Contact], ctx: &GraspContext) -> na::DMatrix<Real> {
    let cols: usize = contacts
        .iter()
        .map(|c| {
            if matches!(c.model, ContactModel::Soft { .. }) {
                4
            } else {
                3
            }
        })
        .sum();
    let mut g = na::DMatrix::zeros(6, cols);
    let mut k = 0;
    for c in contacts {
        let w = contact_wrenches(c, ctx);
        let mut put = |col: &[Real; 6]| {
            for (r, v) in col.iter().enumerate() {
                g[(r, k)] = *v;
            }
            k += 1;
        };
        put(&w.normal);
        put(&w.tangent[0]);
        put(&w.tangent[1]);
        if w.soft {
            put(&w.torsion);
        }
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::float_cmp)] // the quarter turns are exact
    fn cone_edges_are_the_friction_cone_edges() {
        let c = Contact {
            point: Vec3::new(0.01, 0.02, 0.0),
            normal: Vec3::new(1.0, 2.0, -3.0).normalize(),
            mu: 0.4,
            finger: 0,
            model: crate::contact::ContactModel::Hard,
            gap: 0.0,
        };
        let w = contact_wrenches(&c, &GraspContext::new(Vec3::zeros(), 0.05));
        let lin = |a: Real, b: Real| -> [Real; 6] {
            std::array::from_fn(|k| w.normal[k] + 0.4 * (a * w.tangent[0][k] + b * w.tangent[1][k]))
        };
        // Four edges: exactly n + mu t1, n + mu t2, n - mu t1, n - mu t2.
        for (j, (a, b)) in [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)]
            .into_iter()
            .enumerate()
        {
            assert_eq!(w.cone_edge(j, 4), lin(a, b), "edge {j}");
        }
        // Eight edges: the quarter turns exact, the others at 45 degrees.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert_eq!(w.cone_edge(2, 8), lin(0.0, 1.0));
        let e = w.cone_edge(3, 8);
        let x = lin(-h, h);
        assert!(
            e.iter().zip(&x).all(|(p, q)| (p - q).abs() < 1e-15),
            "{e:?} {x:?}"
        );
    }

    #[test]
    fn tangents_are_orthonormal_and_follow_graspit() {
        for n in [
            Vec3::x(),
            -Vec3::x(),
            Vec3::y(),
            Vec3::new(1.0, 2.0, -3.0).normalize(),
        ] {
            let (t1, t2) = tangents(&n);
            assert!((t1.norm() - 1.0).abs() < 1e-12 && (t2.norm() - 1.0).abs() < 1e-12);
            assert!(
                t1.dot(&n).abs() < 1e-12 && t2.dot(&n).abs() < 1e-12 && t1.dot(&t2).abs() < 1e-12
            );
            assert!((n.cross(&t1) - t2).norm() < 1e-12);
        }
        // n = z: t1 = z x X = y.
        let (t1, _) = tangents(&Vec3::z());
        assert!((t1 - Vec3::y()).norm() < 1e-12);
    }

    #[test]
    fn torque_rows_are_r_cross_f_over_rho() {
        let c = Contact {
            point: Vec3::new(0.0, 0.05, 0.0),
            normal: -Vec3::y(),
            mu: 0.5,
            finger: 0,
            model: ContactModel::Soft { gamma: 0.01 },
            gap: 0.0,
        };
        let ctx = GraspContext::new(Vec3::zeros(), 0.05);
        let g = grasp_matrix(&[c], &ctx);
        assert_eq!(g.shape(), (6, 4));
        // Tangent t1 = normalise(-y x X) = z; r x z = 0.05 y x z = 0.05 x; / rho = x.
        let (t1, _) = tangents(&-Vec3::y());
        assert!((t1 - Vec3::z()).norm() < 1e-12);
        assert!((g[(3, 1)] - 1.0).abs() < 1e-12);
        // Torsion column: [0; n / rho] = [0; -y / 0.05].
        assert!((g[(4, 3)] + 20.0).abs() < 1e-12);
    }
}

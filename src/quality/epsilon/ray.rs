//! Ray shooting in the grasp wrench space: how far the space extends from the origin along a
//! direction, an SOCP independent of the search (its check, and a tool for a user who wants
//! the extent along a task wrench).

use super::support::{Norm, V6};
use crate::contact::Contact;
use crate::math::Real;
use crate::quality::GraspContext;

/// Ray shooting: the largest `s` with `s d` in `W` (an SOCP solved with Clarabel), the exact
/// radial extent of the wrench space along `d`; `None` when the solver fails.
pub fn ray_length(contacts: &[Contact], ctx: &GraspContext, d: &V6, norm: Norm) -> Option<Real> {
    use crate::quality::socp::{layout, Builder};
    use clarabel::solver::{IPSolver, SolverStatus};
    let l = layout(contacts, ctx);
    let s = l.nforce;
    let nvars = s + 1;
    let mut b = Builder::new();
    let r0 = b.equilibrium(&l, &[0.0; 6]);
    for (k, dk) in d.iter().enumerate() {
        b.push(r0 + k, s, -dk);
    }
    let mut nonneg = 0;
    match norm {
        Norm::L1 => {
            let e: Vec<(usize, Real)> = l.offset.iter().map(|&o| (o, 1.0)).collect();
            b.le_row(&e, 1.0);
            nonneg += 1;
        }
        Norm::Linf => {
            for &o in &l.offset {
                b.le_row(&[(o, 1.0)], 1.0);
                nonneg += 1;
            }
        }
    }
    nonneg += b.torsion_rows(&l, None);
    b.close_nonneg(nonneg);
    b.friction_cones(&l, None);
    let mut solver = b.linear_solver(nvars, s, -1.0)?;
    solver.solve();
    matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    )
    .then(|| solver.solution.x[s])
}

#[cfg(test)]
mod tests {
    use super::super::epsilon;
    use super::super::testing::grasp;
    use super::*;
    use crate::math::Vec3;

    #[test]
    fn minimum_agrees_with_ray_shooting() {
        for (k, tilt) in [(3, 0.0), (4, 0.4), (5, 0.3)] {
            let cs = grasp(k, tilt, 0.5);
            let ctx = GraspContext::new(Vec3::zeros(), 0.03);
            for norm in [Norm::L1, Norm::Linf] {
                let r = epsilon(&cs, &ctx, norm);
                let (e, u) = (r.value, r.direction);
                assert!(e > 0.0, "k {k}: force closure");
                // The ray along the minimiser ends on the boundary at distance epsilon.
                let r = ray_length(&cs, &ctx, &u, norm).unwrap();
                assert!(
                    (r - e).abs() <= 1e-6 * e,
                    "k {k} {norm:?}: ray {r} vs epsilon {e}"
                );
                // No direction reaches the boundary closer than epsilon.
                for d in crate::quality::ball_directions(60) {
                    let rd = ray_length(&cs, &ctx, &d, norm).unwrap();
                    assert!(
                        rd >= e * (1.0 - 1e-6),
                        "k {k} {norm:?}: ray {rd} < epsilon {e}"
                    );
                }
            }
        }
    }
}

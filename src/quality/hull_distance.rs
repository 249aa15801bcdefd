//! How far a grasp is from resisting its task wrenches: for each task wrench `w`, the
//! Euclidean distance from `-w / |w|` to the cone spanned by the grasp's primitive contact
//! wrenches, each friction cone linearised by 4 edges `n +- mu t1`, `n +- mu t2` (torsion of
//! soft contacts left out), wrenches `[f; (r x f)/rho]`.
//!
//! It is 0 when every task wrench can be resisted on those inscribed pyramids (and so on the
//! exact cones) and grows as the contacts crowd onto one side of the object: a graded measure
//! for guiding a search toward grasps that hold, where a metric that is merely infeasible
//! gives no direction.
//!
//! Computed exactly by the active-set method for non-negative least squares (Lawson and
//! Hanson 1974, `min |E l - target|` over `l >= 0`, `E` the edge wrenches as columns): it adds
//! the edge most aligned with the residual, solves the least-squares problem on the active
//! edges (Cholesky of their Gram matrix, at most 6 in six dimensions), and steps back to
//! keep every weight non-negative, ending when no edge makes an acute angle with the
//! residual (the optimality condition `E^T r <= 0`). No allocation once `buf` has grown.
//!
//! ```
//! use graspswarm::contact::{Contact, ContactModel};
//! use graspswarm::math::Vec3;
//! use graspswarm::quality::{hull_distance::task_cone_distance, GraspContext};
//! let c = |x: f64| Contact {
//!     point: Vec3::zeros(),
//!     normal: Vec3::new(x, 0.0, 0.0),
//!     mu: 0.5,
//!     finger: 0,
//!     model: ContactModel::Hard,
//!     gap: 0.0,
//! };
//! let mut ctx = GraspContext::new(Vec3::zeros(), 1.0);
//! // A load pushing along -x: a push along +x at the centre holds it; a push along -x
//! // cannot (its cone's nearest point to (1,0,...) is the apex: distance 1).
//! ctx.tasks = vec![[-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]];
//! let mut buf = Vec::new();
//! assert!(task_cone_distance(&[c(1.0)], &ctx, &mut buf) < 1e-6);
//! assert!((task_cone_distance(&[c(-1.0)], &ctx, &mut buf) - 1.0).abs() < 1e-6);
//! ```

// Fixed-size 6-vector and small matrix arithmetic reads best with indices.
#![allow(clippy::needless_range_loop)]

use super::{contact_wrenches, GraspContext};
use crate::contact::Contact;
use crate::math::Real;

/// Edges per linearised cone.
const EDGES: usize = 4;
/// Active edges at most (the dimension of wrench space).
const DIM: usize = 6;

fn dot(a: &[Real; 6], b: &[Real; 6]) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// How far the grasp is from resisting each of its task wrenches: the mean over the tasks
/// `w` of the distance from `-w / |w|` to the cone spanned by the edge wrenches, each in
/// `[0, 1]` (the cone holds the origin). 0 when every task wrench can be resisted on the
/// linearised cones; 0 without tasks; 1 without contacts.
pub fn task_cone_distance(
    contacts: &[Contact],
    ctx: &GraspContext,
    buf: &mut Vec<([Real; 6], Real)>,
) -> Real {
    if ctx.tasks.is_empty() {
        return 0.0;
    }
    if contacts.is_empty() {
        return 1.0;
    }
    edge_columns(contacts, ctx, buf);
    let mut sum = 0.0;
    for w in &ctx.tasks {
        let norm = dot(w, w).sqrt();
        if norm <= 0.0 {
            continue;
        }
        let target: [Real; 6] = std::array::from_fn(|k| -w[k] / norm);
        sum += cone_distance(buf, &target).min(1.0);
    }
    sum / ctx.tasks.len() as Real
}

/// Every contact's 4 edge wrenches into `buf`, as columns with zero weights.
fn edge_columns(contacts: &[Contact], ctx: &GraspContext, buf: &mut Vec<([Real; 6], Real)>) {
    buf.clear();
    for c in contacts {
        let w = contact_wrenches(c, ctx);
        buf.extend((0..EDGES).map(|j| (w.cone_edge(j, EDGES), 0.0)));
    }
}

/// Least squares on the active columns: `z` minimising `|sum_i z_i cols[active_i] - target|`,
/// by Cholesky of the Gram matrix; `false` when the active columns are (numerically)
/// dependent: a pivot below 1e-20 of the column's squared norm, an angle of 1e-10 to the
/// others' span. (At 1e-12, an angle of 1e-6, an edge the nearest point needed was turned
/// away and the distance came out 2e-5 relative too large.)
fn active_least_squares(
    cols: &[([Real; 6], Real)],
    active: &[usize],
    target: &[Real; 6],
    z: &mut [Real; DIM],
) -> bool {
    let m = active.len();
    let mut l = [[0.0; DIM]; DIM];
    for r in 0..m {
        for c in 0..=r {
            let mut v = dot(&cols[active[r]].0, &cols[active[c]].0);
            for k in 0..c {
                v -= l[r][k] * l[c][k];
            }
            if r == c {
                let d = dot(&cols[active[r]].0, &cols[active[r]].0);
                if v <= 1e-20 * d {
                    return false;
                }
                l[r][r] = v.sqrt();
            } else {
                l[r][c] = v / l[c][c];
            }
        }
    }
    for r in 0..m {
        let mut v = dot(&cols[active[r]].0, target);
        for k in 0..r {
            v -= l[r][k] * z[k];
        }
        z[r] = v / l[r][r];
    }
    for r in (0..m).rev() {
        let mut v = z[r];
        for k in r + 1..m {
            v -= l[k][r] * z[k];
        }
        z[r] = v / l[r][r];
    }
    true
}

/// Distance from `target` to the cone `{ sum_j l_j cols_j : l >= 0 }` by Lawson and Hanson's
/// NNLS; the weights are left in `cols[j].1`.
fn cone_distance(cols: &mut [([Real; 6], Real)], target: &[Real; 6]) -> Real {
    for c in cols.iter_mut() {
        c.1 = 0.0;
    }
    let scale = cols
        .iter()
        .map(|c| dot(&c.0, &c.0))
        .fold(0.0, Real::max)
        .sqrt();
    let mut active = [0usize; DIM];
    let mut na = 0;
    let mut r = *target;
    let mut z = [0.0; DIM];
    // Edges (the first 64) found numerically dependent on the active ones since the active
    // set last grew: passed over for the next most aligned edge.
    let mut passed: u64 = 0;
    // Finite in exact arithmetic; the cap guards against rounding cycles.
    'outer: for _ in 0..4 * cols.len() + 10 {
        // The edge most aligned with the residual.
        let mut best = (usize::MAX, 1e-13 * scale);
        for (j, c) in cols.iter().enumerate() {
            let g = dot(&c.0, &r);
            let skip = j < 64 && passed & (1 << j) != 0;
            if g > best.1 && !skip && !active[..na].contains(&j) {
                best = (j, g);
            }
        }
        if best.0 == usize::MAX || na == DIM {
            break;
        }
        active[na] = best.0;
        na += 1;
        loop {
            if !active_least_squares(cols, &active[..na], target, &mut z) {
                // The new edge is nearly in the span of the active ones (the residual is
                // orthogonal to that span, so it gains little): try the next one.
                na -= 1;
                if best.0 >= 64 {
                    break 'outer;
                }
                passed |= 1 << best.0;
                continue 'outer;
            }
            if z[..na].iter().all(|&v| v > 0.0) {
                for (i, &j) in active[..na].iter().enumerate() {
                    cols[j].1 = z[i];
                }
                passed = 0;
                break;
            }
            // Step from the current weights toward z as far as they stay non-negative, and
            // drop the edges whose weight reaches zero.
            let mut alpha: Real = 1.0;
            for (i, &j) in active[..na].iter().enumerate() {
                if z[i] <= 0.0 {
                    let l = cols[j].1;
                    alpha = alpha.min(l / (l - z[i]));
                }
            }
            let mut kept = 0;
            for i in 0..na {
                let j = active[i];
                let l = cols[j].1 + alpha * (z[i] - cols[j].1);
                if l > 1e-15 {
                    cols[j].1 = l;
                    active[kept] = j;
                    kept += 1;
                } else {
                    cols[j].1 = 0.0;
                }
            }
            na = kept;
            if na == 0 {
                break;
            }
        }
        r = residual(cols, target);
    }
    let r = residual(cols, target);
    dot(&r, &r).sqrt()
}

/// `target - sum_j l_j cols_j`.
fn residual(cols: &[([Real; 6], Real)], target: &[Real; 6]) -> [Real; 6] {
    let mut r = *target;
    for (c, l) in cols {
        if *l != 0.0 {
            for k in 0..6 {
                r[k] -= l * c[k];
            }
        }
    }
    r
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::ContactModel;
    use crate::math::Vec3;

    fn contact(p: [Real; 3], n: [Real; 3], mu: Real) -> Contact {
        Contact {
            point: Vec3::new(p[0], p[1], p[2]),
            normal: Vec3::new(n[0], n[1], n[2]).normalize(),
            mu,
            finger: 0,
            model: ContactModel::Hard,
            gap: 0.0,
        }
    }

    /// The distance from `target` to the cone of `cs`'s edge wrenches, and the weights.
    fn cone(
        cs: &[Contact],
        ctx: &GraspContext,
        target: [Real; 6],
    ) -> (Real, Vec<([Real; 6], Real)>) {
        let mut buf = Vec::new();
        edge_columns(cs, ctx, &mut buf);
        let d = cone_distance(&mut buf, &target);
        (d, buf)
    }

    #[test]
    fn cone_distances_by_hand() {
        let ctx = GraspContext::new(Vec3::zeros(), 1.0);
        // Two pushes at the centre along +x and +y (mu = 0.5): the edges are (1, +-0.5, 0),
        // (1, 0, +-0.5), (+-0.5, 1, 0), (0, 1, +-0.5), no torque. The nearest point to
        // (-1, 0, 0) is its projection on the edge (-0.5, 1, 0), (-0.2, 0.4, 0): the residual
        // (-0.8, -0.4, 0) makes no acute angle with any edge, distance sqrt(0.8).
        let two = [
            contact([0.0; 3], [1.0, 0.0, 0.0], 0.5),
            contact([0.0; 3], [0.0, 1.0, 0.0], 0.5),
        ];
        let (d, w) = cone(&two, &ctx, [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((d - 0.8_f64.sqrt()).abs() < 1e-14, "{d}");
        let x: [Real; 6] = std::array::from_fn(|k| w.iter().map(|(e, l)| l * e[k]).sum::<Real>());
        assert!(
            (x[0] + 0.2).abs() < 1e-14 && (x[1] - 0.4).abs() < 1e-14,
            "{x:?}"
        );
        // Inside the cone: distance 0; a pure torque, which forces at the centre cannot
        // make: the apex, distance 1.
        assert!(cone(&two, &ctx, [0.6, 0.8, 0.0, 0.0, 0.0, 0.0]).0 < 1e-14);
        assert!((cone(&two, &ctx, [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]).0 - 1.0).abs() < 1e-14);
        // Three pushes 120 degrees apart in the xy plane at the centre: the normals sum to
        // zero, so the edges n - 0.5 z sum to -1.5 z: -z is in the cone (distance 0), and so
        // is every force in the plane.
        let tri: Vec<Contact> = (0..3)
            .map(|k| {
                let a = std::f64::consts::TAU * k as Real / 3.0;
                contact([0.0; 3], [a.cos(), a.sin(), 0.0], 0.5)
            })
            .collect();
        assert!(cone(&tri, &ctx, [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]).0 < 1e-12);
        assert!(cone(&tri, &ctx, [-0.6, 0.8, 0.0, 0.0, 0.0, 0.0]).0 < 1e-12);
    }

    /// The distance from `t` to the cone of `cols` by Clarabel (an independent solver).
    fn socp_distance(cols: &[([Real; 6], Real)], t: &[Real; 6]) -> Real {
        use clarabel::algebra::CscMatrix;
        use clarabel::solver::{DefaultSolver, IPSolver, SupportedConeT};
        let n = cols.len();
        let (mut rows, mut cs, mut vals) = (vec![], vec![], vec![]);
        // Rows 0..n: -l + z = 0, z >= 0. Row n: -s + z0 = 0; rows n+1..n+7: z = E l - t.
        for j in 0..n {
            rows.push(j);
            cs.push(j);
            vals.push(-1.0);
        }
        rows.push(n);
        cs.push(n);
        vals.push(-1.0);
        for (j, (e, _)) in cols.iter().enumerate() {
            for k in 0..6 {
                rows.push(n + 1 + k);
                cs.push(j);
                vals.push(-e[k]);
            }
        }
        let a = CscMatrix::new_from_triplets(n + 7, n + 1, rows, cs, vals);
        let mut b = vec![0.0; n + 7];
        for k in 0..6 {
            b[n + 1 + k] = -t[k];
        }
        let mut q = vec![0.0; n + 1];
        q[n] = 1.0;
        let cones = [
            SupportedConeT::NonnegativeConeT(n),
            SupportedConeT::SecondOrderConeT(7),
        ];
        let settings = clarabel::solver::DefaultSettingsBuilder::default()
            .verbose(false)
            .build()
            .unwrap();
        let p = CscMatrix::zeros((n + 1, n + 1));
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).unwrap();
        solver.solve();
        solver.solution.x[n]
    }

    proptest::proptest! {
        /// The optimality conditions of the nearest cone point (an independent certificate):
        /// weights non-negative, no edge at an acute angle with the residual `r`, and every
        /// weighted edge orthogonal to it.
        #[test]
        fn nnls_meets_its_optimality_conditions(
            pts in proptest::collection::vec(proptest::array::uniform3(-1.0f64..1.0), 1..6),
            task in proptest::array::uniform6(-1.0f64..1.0),
            mu in 0.1f64..1.0,
        ) {
            let cs: Vec<Contact> = pts
                .iter()
                .map(|p| {
                    let v = Vec3::new(p[0], p[1], p[2]).normalize() * 0.03;
                    contact([v.x, v.y, v.z], [-v.x, -v.y, -v.z], mu)
                })
                .collect();
            let ctx = GraspContext::new(Vec3::zeros(), 0.03);
            let n = dot(&task, &task).sqrt();
            proptest::prop_assume!(n > 1e-3);
            let t: [Real; 6] = std::array::from_fn(|k| task[k] / n);
            let (d, w) = cone(&cs, &ctx, t);
            let r: [Real; 6] =
                std::array::from_fn(|k| t[k] - w.iter().map(|(e, l)| l * e[k]).sum::<Real>());
            proptest::prop_assert!((dot(&r, &r).sqrt() - d).abs() < 1e-12);
            proptest::prop_assert!(d <= 1.0 + 1e-12);
            // The same distance as an SOCP solved by Clarabel: min s, |E l - t| <= s, l >= 0.
            // (Clarabel's value settles about 1e-6 above a distance of 0.)
            proptest::prop_assert!((d - socp_distance(&w, &t)).abs() < 2e-6, "{d} vs {}", socp_distance(&w, &t));
            // Targets near the cone can need huge weights on nearly dependent edges
            // (friction torques about the centre), where rounding limits the residual.
            if d < 1e-3 {
                return Ok(());
            }
            for (e, l) in &w {
                proptest::prop_assert!(*l >= 0.0);
                let g = dot(e, &r);
                proptest::prop_assert!(g <= 1e-9, "edge at an acute angle: {g}");
                proptest::prop_assert!((l * g).abs() <= 1e-9, "complementarity: {l} {g}");
            }
        }
    }

    #[test]
    fn task_distances_by_hand() {
        let mut buf = Vec::new();
        // One contact at the centre pushing +z (mu = 0.5) against the task "push -z" (a
        // weight hanging on it: the hand must supply +z): resisted, distance 0. Against
        // "push +z" (the hand must pull): the cone {z >= 2 |f_xy|} is farthest from -z; its
        // nearest point to (0,0,-1) is the apex, distance 1.
        let up = [contact([0.0; 3], [0.0, 0.0, 1.0], 0.5)];
        let with_task = |w: [Real; 6]| {
            let mut c = GraspContext::new(Vec3::zeros(), 1.0);
            c.tasks = vec![w];
            c
        };
        let task = |z: Real| with_task([0.0, 0.0, z, 0.0, 0.0, 0.0]);
        assert!(task_cone_distance(&up, &task(-1.0), &mut buf) < 1e-6);
        assert!((task_cone_distance(&up, &task(1.0), &mut buf) - 1.0).abs() < 1e-6);
        // The task "push along +x" needs -x from a +z push: the nearest pyramid point to
        // (-1,0,0) lies on the edge z = 2|x| (the edge (-0.5,0,1) direction): distance
        // |(-1,0,0) x (-0.5,0,1)| / |(-0.5,0,1)| = 1 / sqrt(1.25).
        let side = with_task([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let d = task_cone_distance(&up, &side, &mut buf);
        assert!((d - 1.0 / 1.25_f64.sqrt()).abs() < 1e-6, "{d}");
    }
}

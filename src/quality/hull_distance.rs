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
//! Computed by pairwise Frank-Wolfe (Lacoste-Julien and Jaggi 2015) on
//! `min |x - target|^2 / 2` over the hull of the cone's apex and its edges (truncated at 10
//! times their length), which converges linearly for polytopes; it stops when the duality gap
//! is below `1e-14` or after 400 steps. No allocation once `buf` has grown.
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

use super::{contact_wrenches, GraspContext};
use crate::contact::Contact;
use crate::math::Real;

/// Edges per linearised cone.
const EDGES: usize = 4;
/// Most steps per task wrench.
const STEPS: usize = 400;

fn dot(a: &[Real; 6], b: &[Real; 6]) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// How far the grasp is from resisting each of its task wrenches: the mean over the tasks
/// `w` of the distance from `-w / |w|` to the cone spanned by the edge wrenches (the cone
/// truncated at 10 times the edges' length, which holds the nearest point for any but
/// grazing cones), each in `[0, 1]`. 0 when every task wrench can be resisted on the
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
    let mut sum = 0.0;
    for w in &ctx.tasks {
        let norm = dot(w, w).sqrt();
        if norm <= 0.0 {
            continue;
        }
        let target: [Real; 6] = std::array::from_fn(|k| -w[k] / norm);
        edge_points(contacts, ctx, 10.0, buf);
        buf.push(([0.0; 6], 0.0));
        sum += nearest(buf, &target, STEPS).min(1.0);
    }
    sum / ctx.tasks.len() as Real
}

/// The edge wrenches of every contact's 4-edge pyramid, times `scale`, with zero weights.
fn edge_points(
    contacts: &[Contact],
    ctx: &GraspContext,
    scale: Real,
    buf: &mut Vec<([Real; 6], Real)>,
) {
    buf.clear();
    for c in contacts {
        let w = contact_wrenches(c, ctx);
        for j in 0..EDGES {
            let (t, s) = match j {
                0 => (0, 1.0),
                1 => (0, -1.0),
                2 => (1, 1.0),
                _ => (1, -1.0),
            };
            let p: [Real; 6] =
                std::array::from_fn(|k| scale * (w.normal[k] + s * w.mu * w.tangent[t][k]));
            buf.push((p, 0.0));
        }
    }
}

/// Pairwise Frank-Wolfe on `min |x - target|^2 / 2` over the hull of `buf`'s points (their
/// weights are overwritten); the distance reached.
fn nearest(buf: &mut [([Real; 6], Real)], target: &[Real; 6], steps: usize) -> Real {
    let sub = |a: &[Real; 6], b: &[Real; 6]| -> [Real; 6] { std::array::from_fn(|k| a[k] - b[k]) };
    for p in buf.iter_mut() {
        p.1 = 0.0;
    }
    // Start at the vertex nearest the target.
    let first = (0..buf.len())
        .min_by(|&a, &b| {
            let (da, db) = (sub(&buf[a].0, target), sub(&buf[b].0, target));
            dot(&da, &da).total_cmp(&dot(&db, &db))
        })
        .unwrap_or(0);
    buf[first].1 = 1.0;
    let mut x = buf[first].0;
    for _ in 0..steps {
        let g = sub(&x, target);
        // Toward: the vertex minimising g . p; away: the weighted vertex maximising it.
        let (mut s, mut v) = (0, first);
        let (mut lo, mut hi) = (Real::INFINITY, Real::NEG_INFINITY);
        for (i, (p, a)) in buf.iter().enumerate() {
            let d = dot(&g, p);
            if d < lo {
                lo = d;
                s = i;
            }
            if *a > 0.0 && d > hi {
                hi = d;
                v = i;
            }
        }
        let gap = dot(&g, &x) - lo;
        if gap <= 1e-14 || s == v {
            break;
        }
        let d = sub(&buf[s].0, &buf[v].0);
        let dd = dot(&d, &d);
        if dd <= 0.0 {
            break;
        }
        let gamma = (-dot(&g, &d) / dd).clamp(0.0, buf[v].1);
        if gamma <= 0.0 {
            break;
        }
        for (xk, dk) in x.iter_mut().zip(&d) {
            *xk += gamma * dk;
        }
        buf[s].1 += gamma;
        buf[v].1 -= gamma;
    }
    let g = sub(&x, target);
    dot(&g, &g).sqrt()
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

    #[test]
    fn distances_by_hand() {
        // The distance from the origin to the hull of the edge wrenches themselves.
        let origin_distance = |cs: &[Contact], ctx: &GraspContext, buf: &mut Vec<_>| {
            edge_points(cs, ctx, 1.0, buf);
            nearest(buf, &[0.0; 6], 2000)
        };
        let ctx = GraspContext::new(Vec3::zeros(), 1.0);
        let mut buf = Vec::new();
        // Two contacts at the centre pushing along +x and +y (mu = 0.5): their 8 edge forces
        // span a convex set whose nearest point to the origin is on the segment between the
        // normals' directions pulled by friction: the edges (1, -0.5, 0) and (-0.5, 1, 0)
        // bound it, and the nearest point of that segment is (0.25, 0.25, 0): distance
        // sqrt(0.125).
        let d = origin_distance(
            &[
                contact([0.0; 3], [1.0, 0.0, 0.0], 0.5),
                contact([0.0; 3], [0.0, 1.0, 0.0], 0.5),
            ],
            &ctx,
            &mut buf,
        );
        assert!((d - 0.125_f64.sqrt()).abs() < 1e-6, "{d}");
        // Three pushes 120 degrees apart in the xy plane, at the centre: forces balance in
        // the plane but nothing resists z... still the origin is in the hull (the pyramids
        // of the three cones contain their normals, which sum to zero): distance 0.
        let tri: Vec<Contact> = (0..3)
            .map(|k| {
                let a = std::f64::consts::TAU * k as Real / 3.0;
                contact([0.0; 3], [a.cos(), a.sin(), 0.0], 0.5)
            })
            .collect();
        assert!(origin_distance(&tri, &ctx, &mut buf) < 1e-6);
        // Moving the same contacts to the surface of a 2.5 cm sphere (pushing inward) keeps
        // the forces balanced and adds no torque: still 0. All three on one side (normals
        // within 30 degrees of -x): far from closure.
        let sphere: Vec<Contact> = (0..3)
            .map(|k| {
                let a = std::f64::consts::TAU * k as Real / 3.0;
                contact(
                    [0.025 * a.cos(), 0.025 * a.sin(), 0.0],
                    [-a.cos(), -a.sin(), 0.0],
                    0.5,
                )
            })
            .collect();
        let ctx = GraspContext::new(Vec3::zeros(), 0.025);
        assert!(origin_distance(&sphere, &ctx, &mut buf) < 1e-6);
        let one_side: Vec<Contact> = (-1..=1)
            .map(|k| {
                let a = std::f64::consts::PI + 0.5 * k as Real;
                contact(
                    [0.025 * a.cos(), 0.025 * a.sin(), 0.0],
                    [-a.cos(), -a.sin(), 0.0],
                    0.5,
                )
            })
            .collect();
        let far = origin_distance(&one_side, &ctx, &mut buf);
        assert!(far > 0.3, "{far}");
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

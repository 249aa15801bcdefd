//! The directions the search starts from: the sampled direction sets (made once per size
//! and shared), the selection of the best samples, and the directions orthogonal to two
//! contacts' whole cones.

// Fixed-size 6-vector arithmetic reads best with indices.
#![allow(clippy::needless_range_loop)]

use super::support::{blocks_of, dot, Block, V6};
use crate::math::Real;
use crate::quality::ContactWrenches;
use std::sync::{Arc, Mutex, OnceLock};

/// A sampled direction set: the unit directions and the same in blocks of eight lanes
/// ([`blocks_of`]) for [`super::support::support_blocks`].
#[derive(Debug)]
pub(super) struct Directions {
    pub(super) dirs: Vec<V6>,
    pub(super) blocks: Vec<Block>,
}

/// The set of `n` sampled directions ([`crate::quality::ball_directions`]): made on the first
/// request for `n` in the process and shared after (a handful of sizes are ever asked for).
pub(super) fn directions(n: usize) -> Arc<Directions> {
    static SETS: OnceLock<Mutex<Vec<Arc<Directions>>>> = OnceLock::new();
    let mut sets =
        (SETS.get_or_init(|| Mutex::new(Vec::new())).lock()).unwrap_or_else(|e| e.into_inner());
    if let Some(d) = sets.iter().find(|d| d.dirs.len() == n) {
        return Arc::clone(d);
    }
    let dirs = crate::quality::ball_directions(n);
    let blocks = blocks_of(&dirs);
    let d = Arc::new(Directions { dirs, blocks });
    sets.push(Arc::clone(&d));
    d
}

/// In order of value, the first `descents` samples of `values` that lie farther than
/// `spread` (radians) from every one chosen before, looked for among `scored` (the best
/// samples, [`smallest`]) first and then among the best `pool` (the order is the same as
/// over all of them).
pub(super) fn spread_starts(
    (scored, sample): (&mut Vec<(Real, usize)>, &mut Vec<Real>),
    (values, dirs): (&[Real], &[V6]),
    (descents, spread, pool): (usize, Real, usize),
    chosen: &mut Vec<(Real, usize)>,
) {
    let c = spread.cos();
    chosen.clear();
    let mut k = 0;
    while chosen.len() < descents {
        if k == scored.len() {
            if scored.len() >= pool.min(values.len()) {
                break;
            }
            smallest(values, pool, sample, scored);
        }
        let (h, i) = scored[k];
        if chosen.iter().all(|&(_, j)| dot(&dirs[i], &dirs[j]) < c) {
            chosen.push((h, i));
        }
        k += 1;
    }
}

/// The `n` smallest of `values` (at least one) as `(value, index)`, in order of value, ties
/// by index (as a stable sort orders them). Only the values up to a threshold are selected
/// and sorted: the rank `1.5 n` value among every eighth one (where fewer than `n` values lie
/// below it, all of them).
pub(super) fn smallest(
    values: &[Real],
    n: usize,
    sample: &mut Vec<Real>,
    out: &mut Vec<(Real, usize)>,
) {
    let n = n.clamp(1, values.len().max(1));
    let by_value = |a: &(Real, usize), b: &(Real, usize)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
    out.clear();
    if 4 * n < values.len() {
        sample.clear();
        sample.extend(values.iter().step_by(8).copied());
        let rank = (3 * n / 16 + 8).min(sample.len() - 1);
        sample.select_nth_unstable_by(rank, |a, b| a.total_cmp(b));
        let t = sample[rank];
        out.extend(
            (values.iter().enumerate())
                .filter(|(_, v)| v.total_cmp(&t).is_le())
                .map(|(i, &v)| (v, i)),
        );
        if out.len() < n {
            out.clear();
        }
    }
    if out.is_empty() {
        out.extend(values.iter().enumerate().map(|(i, &v)| (v, i)));
    }
    if n < out.len() {
        out.select_nth_unstable_by(n - 1, by_value);
        out.truncate(n);
    }
    out.sort_unstable_by(by_value);
}

/// Unit directions orthogonal to every unit wrench (normal, tangents, torsion) of two
/// contacts, both signs, for each pair whose wrenches leave such a direction (rank below 6).
pub(super) fn pair_directions(ws: &[ContactWrenches], out: &mut Vec<V6>) {
    out.clear();
    let project_off = |v: &mut V6, basis: &[V6]| {
        for b in basis {
            let d = dot(v, b);
            for k in 0..6 {
                v[k] -= d * b[k];
            }
        }
    };
    for i in 0..ws.len() {
        for j in i + 1..ws.len() {
            // Gram-Schmidt over the pair's wrenches.
            let mut basis = [[0.0; 6]; 8];
            let mut nb = 0;
            for w in [&ws[i], &ws[j]] {
                let scale = dot(&w.normal, &w.normal).sqrt();
                let torsion = w.soft.then_some(w.torsion);
                for mut v in [
                    Some(w.normal),
                    Some(w.tangent[0]),
                    Some(w.tangent[1]),
                    torsion,
                ]
                .into_iter()
                .flatten()
                {
                    project_off(&mut v, &basis[..nb]);
                    let l = dot(&v, &v).sqrt();
                    if l > 1e-9 * scale {
                        basis[nb] = std::array::from_fn(|k| v[k] / l);
                        nb += 1;
                    }
                }
            }
            if nb >= 6 {
                continue;
            }
            // The standard axis farthest from the span, projected off it.
            let mut far = ([0.0; 6], 0.0);
            for a in 0..6 {
                let mut v = [0.0; 6];
                v[a] = 1.0;
                project_off(&mut v, &basis[..nb]);
                let l = dot(&v, &v);
                if l > far.1 {
                    far = (v, l);
                }
            }
            let l = far.1.sqrt();
            let u: V6 = std::array::from_fn(|k| far.0[k] / l);
            out.push(u);
            out.push(std::array::from_fn(|k| -u[k]));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::Contact;
    use crate::quality::{contact_wrenches, GraspContext};

    #[test]
    fn smallest_is_the_head_of_a_stable_sort() {
        let mut rnd = super::super::testing::lcg(5);
        for len in [1usize, 7, 100, 4096] {
            // Ties (values rounded to a few levels) and a NaN among them.
            let mut v: Vec<Real> = (0..len).map(|_| (rnd() * 50.0).round()).collect();
            if len > 10 {
                v[3] = Real::NAN;
            }
            let mut sorted: Vec<(Real, usize)> =
                v.iter().enumerate().map(|(i, &x)| (x, i)).collect();
            sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
            for n in [1, 5, 40, 160, 640, 5000] {
                let mut got = Vec::new();
                smallest(&v, n, &mut Vec::new(), &mut got);
                let want = &sorted[..n.min(len)];
                assert_eq!(got.len(), want.len());
                for (g, w) in got.iter().zip(want) {
                    assert_eq!(
                        (g.0.to_bits(), g.1),
                        (w.0.to_bits(), w.1),
                        "len {len} n {n}"
                    );
                }
            }
        }
    }

    #[test]
    fn pair_directions_are_the_moment_about_the_line_through_two_contacts() {
        use crate::contact::ContactModel;
        use crate::math::Vec3;
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        let c = |p: Vec3, model| Contact {
            point: p,
            normal: -p.normalize(),
            mu: 0.5,
            finger: 0,
            model,
            gap: 0.0,
        };
        // Antipodal hard contacts on the x axis: the only direction orthogonal to both cones
        // is the moment about x (torque part along x, no force part), both signs.
        let hard = [
            c(Vec3::new(0.03, 0.0, 0.0), ContactModel::Hard),
            c(Vec3::new(-0.03, 0.0, 0.0), ContactModel::Hard),
        ];
        let ws: Vec<ContactWrenches> = hard.iter().map(|x| contact_wrenches(x, &ctx)).collect();
        let mut d = Vec::new();
        pair_directions(&ws, &mut d);
        assert_eq!(d.len(), 2);
        for u in &d {
            assert!((u[3].abs() - 1.0).abs() < 1e-12, "{u:?}");
            for w in &ws {
                for v in [w.normal, w.tangent[0], w.tangent[1]] {
                    assert!(dot(u, &v).abs() < 1e-12);
                }
            }
        }
        // Soft contacts resist that moment by torsion: no such direction.
        let soft = hard.map(|x| Contact {
            model: ContactModel::Soft { gamma: 0.1 },
            ..x
        });
        let ws: Vec<ContactWrenches> = soft.iter().map(|x| contact_wrenches(x, &ctx)).collect();
        pair_directions(&ws, &mut d);
        assert!(d.is_empty());
    }
}

//! The L1 norm's descent: a proximal bundle method on the support function
//! `h(u) = max(0, max_i h_i(u))` over the unit sphere of wrench directions, and the way out
//! of a saddle it ends on.
//!
//! Each step minimises the cutting-plane model `max_i (h_i + g_i . d) + rho/2 |d|^2` over the
//! tangent space (`g_i` the pieces' gradients projected on it), through its dual, a quadratic
//! programme on the simplex ([`simplex_qp`]). Where a step fails because the highest piece at
//! the trial point is near its cone's kink (where one gradient cannot model it), that piece's
//! support point there joins the model as a cut (`h(v) >= s . v` everywhere, `s` a point of
//! the wrench space). An end is near its basin's minimum when the model predicts almost no
//! decrease, no active piece is near its kink and the Lagrangian curves up along the active
//! pieces' valley ([`curves_up`]); else it is first-order stationary, at a kink or on a
//! saddle ([`saddle_direction`]), which [`escape`] leaves along its most negative curvature.

// Fixed-size 6-vector arithmetic reads best with indices.
#![allow(clippy::needless_range_loop)]

use super::curvature::{curves_up, saddle_direction};
use super::descent::{
    model_direction, model_pieces, model_step, normalise, refine, set_cut, Buffers,
};
use super::params::SearchParams;
use super::qp::{simplex_qp, MODEL_CAP};
use super::support::{dot, larger, piece, piece_value, support, Norm, V6};
use crate::math::Real;
use crate::quality::ContactWrenches;

/// How a model descent ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum End {
    /// Near its basin's minimum (see [`refine_model`]).
    Near,
    /// Out of steps (or a fallback descent).
    Stopped,
    /// Within [`SearchParams::join_radius`] of a known near-minimum end, and no lower: in its basin.
    Joined,
    /// First-order stationary but not known to be a minimum: at a cone's kink (or with kink
    /// cuts), or not curving up along the active pieces' valley (a point of a flat valley's
    /// floor).
    Stationary,
    /// First-order stationary with negative curvature along the active pieces' valley: a
    /// saddle, and the valley direction that curves down most.
    Saddle(V6),
}

/// Local minimisation of the L1 support function on the sphere from `u` by a proximal
/// cutting-plane model of every piece: the step `d` minimises
/// `max_i (h_i + g_i . d) + rho/2 |d|^2` (`g_i` the pieces' gradients projected on the
/// sphere's tangent space), from its dual (a quadratic programme on the simplex,
/// [`simplex_qp`], warm-started from the last step's active pieces, each corral's affine
/// minimiser by [`affine_minimiser`]). A step that does not
/// lower the value by a tenth of the model's prediction is halved (twice); if none does and
/// the highest piece at the last point tried is near its cone's kink (where one gradient
/// cannot model it), that point's support point of the piece joins the model as a further
/// cut (`h(v) >= s . v` holds everywhere, `s` being a point of `W`), a proximal bundle
/// method, and `rho` doubles; otherwise `rho` grows eight-fold (four such failures end the
/// descent). `rho` halves after a full step. Unlike a descent along the
/// min-norm subgradient, the model sees the pieces just below the maximum, so steps do not
/// overshoot onto them, and it converges to the basin's minimum; without the kink cuts,
/// descents toward a kink stalled there for up to 30 steps. Returns the value, the
/// direction, and how it ended: near its basin's minimum (the last model predicted less than
/// [`SearchParams::near_minimum`] of a decrease, with `rho` not stiffened a thousand-fold, no piece at its
/// kink, no kink cut, and curving up, [`curves_up`]), first-order stationary otherwise (at a
/// kink or on a saddle), stopped, or joined. More than [`MODEL_CAP`] contacts fall back to
/// [`refine`].
pub(super) fn refine_model(
    ws: &[ContactWrenches],
    mut u: V6,
    p: &SearchParams,
    known: &[(Real, V6)],
    b: &mut Buffers,
) -> (Real, V6, End) {
    let k = ws.len();
    if k > MODEL_CAP {
        let (h, u) = refine(ws, u, Norm::L1, p.steps, b);
        return (h, u, End::Stopped);
    }
    let mut converged = false;
    let mut rho0: Real = 0.0;
    let mut hs = [0.0; MODEL_CAP];
    let mut gs = [[0.0; 6]; MODEL_CAP];
    let mut q = [[0.0; MODEL_CAP]; MODEL_CAP];
    let mut cs = [0.0; MODEL_CAP];
    let mut lam = [0.0; MODEL_CAP];
    // The bundle: support points of the pieces met at rejected trial points (each a cut
    // `h(v) >= s . v` valid everywhere), and when each was added.
    let mut cuts = [[0.0; 6]; MODEL_CAP];
    let mut cut_age = [0usize; MODEL_CAP];
    let mut n_cuts = 0;
    let mut added = 0;
    let mut rho: Real = 0.0;
    let mut h = support(ws, &u, Norm::L1);
    let same = p.join_radius.cos();
    'steps: for _ in 0..p.steps {
        if h <= 0.0 {
            break;
        }
        if known.iter().any(|(e, v)| h >= *e && dot(v, &u) >= same) {
            return (h, u, End::Joined);
        }
        model_pieces(ws, &u, &mut hs, &mut gs, &mut q);
        for j in 0..n_cuts {
            set_cut(&cuts[j], &u, k + j, &mut hs, &mut gs, &mut q);
        }
        if rho == 0.0 {
            rho = (0..k).map(|i| q[i][i].sqrt()).fold(1e-300, Real::max) * 2.0;
            rho0 = rho;
        }
        let mut plain = 0;
        for _ in 0..8 {
            let m = k + n_cuts;
            for i in 0..m {
                cs[i] = -rho * (hs[i] - h);
            }
            simplex_qp(&q, m, &cs[..m], &mut lam[..m]);
            let d = model_direction(&gs[..m], &lam[..m], rho);
            let model = (0..m)
                .map(|i| hs[i] + dot(&gs[i], &d))
                .fold(Real::NEG_INFINITY, larger);
            let predicted = h - model;
            converged = predicted <= p.near_minimum * h && rho <= 1e3 * rho0;
            if predicted <= p.model_stop * h {
                break 'steps;
            }
            let trial = match model_step(ws, Norm::L1, (&u, h), &d, predicted, &mut rho) {
                Ok(next) => {
                    (u, h) = next;
                    continue 'steps;
                }
                Err(trial) => trial,
            };
            // The highest piece at the trial point: near its cone's kink, where one gradient
            // cannot model it, its support point there joins the bundle (in place of the
            // oldest cut without weight when the bundle is full) and `rho` doubles; else
            // `rho` grows eight-fold, and four such failures end the descent.
            // (The first highest by value, `piece_value` being `piece`'s value to the bit;
            // then only its support point.)
            let (_, i) = (0..k).map(|i| (piece_value(&ws[i], &trial), i)).fold(
                (Real::NEG_INFINITY, 0),
                |a, b| if b.0 > a.0 { b } else { a },
            );
            let (_, s) = piece(&ws[i], &trial);
            let near = |v| near_kink(&ws[i], v, h, p.kink_near);
            let slot = if !(near(&trial) || near(&u)) {
                None
            } else if k + n_cuts < MODEL_CAP {
                n_cuts += 1;
                Some(n_cuts - 1)
            } else {
                (0..n_cuts)
                    .filter(|&j| lam[k + j] <= 0.0)
                    .min_by_key(|&j| cut_age[j])
            };
            let Some(slot) = slot else {
                rho *= 8.0;
                plain += 1;
                if plain == 4 {
                    break 'steps;
                }
                continue;
            };
            rho *= 2.0;
            cuts[slot] = s;
            cut_age[slot] = added;
            added += 1;
            lam[k + slot] = 0.0;
            set_cut(&s, &u, k + slot, &mut hs, &mut gs, &mut q);
        }
        break;
    }
    // At a cone's kink (an active piece's tangential or torsional part near zero), or with
    // kink cuts in the model, a converged end is first-order stationary but not known to be a
    // minimum (there is no curvature test for kinks).
    let at_kink = ws
        .iter()
        .any(|w| piece_value(w, &u) >= h * (1.0 - 1e-3) && near_kink(w, &u, h, p.kink_near));
    let end = if !converged {
        End::Stopped
    } else if at_kink || n_cuts > 0 {
        End::Stationary
    } else if curves_up(ws, &u, h, &gs[..k], &lam[..k]) {
        End::Near
    } else {
        saddle_direction(ws, &u, h, &gs[..k], &lam[..k]).map_or(End::Stationary, End::Saddle)
    };
    (h, u, end)
}

/// From a saddle end `(u, h)` of an L1 model descent, along its valley direction `d` of most
/// negative curvature: on each side, a step of [`SearchParams::saddle_step`] and a model descent from there
/// that joins the basins of `known`. `None` when both sides join known basins; else the lower
/// end of a side that does not, where it is below the saddle (else the saddle, as first-order
/// stationary). (The step is not required to lower the value: the pieces
/// fall together only along a curve, which the descent finds; on the five-contact example's
/// saddle between its two lowest minima, no step of 0.025-0.1 rad along the straight
/// direction is lower.)
pub(super) fn escape(
    ws: &[ContactWrenches],
    (u, h): (&V6, Real),
    d: &V6,
    p: &SearchParams,
    known: &[(Real, V6)],
    b: &mut Buffers,
) -> Option<(Real, V6, End)> {
    let mut lowest: Option<(Real, V6, End)> = None;
    let mut joined = 0;
    for sign in [1.0, -1.0] {
        let mut v: V6 = std::array::from_fn(|k| u[k] + sign * p.saddle_step * d[k]);
        normalise(&mut v);
        let end = refine_model(ws, v, p, known, b);
        if end.2 == End::Joined {
            joined += 1;
        } else if lowest.is_none_or(|l| end.0 < l.0) {
            lowest = Some(end);
        }
    }
    // `None` when both sides joined; a side that ends no lower than the saddle leaves it to
    // the usual polish.
    debug_assert!(joined == 2 || lowest.is_some());
    lowest.map(|l| if l.0 < h { l } else { (h, *u, End::Stationary) })
}

/// Whether a piece's tangential (or torsional) part at `u` is within `kink_near` of the
/// value `h`: near its cone's kink.
fn near_kink(w: &ContactWrenches, u: &V6, h: Real, kink_near: Real) -> bool {
    let (a1, a2) = (dot(u, &w.tangent[0]), dot(u, &w.tangent[1]));
    let tan = w.mu * (a1 * a1 + a2 * a2).sqrt();
    let tor = if w.soft {
        w.gamma * dot(u, &w.torsion).abs()
    } else {
        Real::INFINITY
    };
    tan.min(tor) <= kink_near * h
}

#[cfg(test)]
mod tests {
    use super::super::epsilon;
    use super::super::polish::polish;
    use super::super::testing::{grasp, hard_and_soft_wrenches, lcg};
    use super::*;
    use crate::contact::Contact;
    use crate::math::{rpy, Iso3, Vec3};
    use crate::quality::{contact_wrenches, GraspContext};
    use nalgebra as na;

    /// A model descent that says it ended near its minimum did: the convex-concave procedure
    /// run to convergence from there lowers the value by less than 1e-4 relative. From the spread starts of the module's
    /// five-contact example (where most do), and of a five-contact grasp with more friction,
    /// hard and soft (whose minima sit at a cone's kink, where the model's one gradient per
    /// piece zigzags: none does, and every end is polished).
    #[test]
    fn a_converged_model_descent_ends_at_its_minimum() {
        let p = SearchParams::l1();
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        let example: Vec<ContactWrenches> = grasp(5, 0.3, 0.5)
            .iter()
            .map(|c| contact_wrenches(c, &ctx))
            .collect();
        let [hard, soft] = hard_and_soft_wrenches();
        for (ws, at_least) in [(example, p.descents / 4), (hard, 0), (soft, 0)] {
            let dirs = crate::quality::ball_directions(p.samples);
            let mut scored: Vec<(Real, usize)> = dirs
                .iter()
                .enumerate()
                .map(|(i, u)| (support(&ws, u, Norm::L1), i))
                .collect();
            scored.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut chosen: Vec<usize> = Vec::new();
            for &(_, i) in &scored {
                if chosen.len() == p.descents {
                    break;
                }
                if chosen
                    .iter()
                    .all(|&j| dot(&dirs[i], &dirs[j]) < p.spread.cos())
                {
                    chosen.push(i);
                }
            }
            let (mut converged, mut stationary) = (0, Vec::new());
            let mut best_near = Real::INFINITY;
            for &i in &chosen {
                let (h, u, end) = refine_model(&ws, dirs[i], &p, &[], &mut Buffers::default());
                assert!(h <= scored.iter().find(|s| s.1 == i).unwrap().0, "rose");
                if matches!(end, End::Stationary | End::Saddle(_)) {
                    stationary.push((h, u, end));
                }
                if end != End::Near {
                    continue;
                }
                converged += 1;
                // The convex-concave procedure, a descent that cannot leave the basin, barely
                // lowers it (Newton's method may jump to a lower stationary point nearby).
                let (e, _) = polish(&ws, u, h, Norm::L1);
                assert!(e <= h * (1.0 + 1e-12) && (h - e) < 1e-4 * h, "{h} -> {e}");
                best_near = best_near.min(h);
            }
            assert!(converged >= at_least, "{converged} of {}", chosen.len());
            // The other first-order stationary ends (at a kink, where the bundle of kink cuts
            // converges too, or on a saddle or a valley's floor) are not polished when more
            // than `CONVERGED_MARGIN` above the best: from every such end the convex-concave
            // procedure (a descent that cannot leave the basin) reaches no value below the
            // best minimum, whatever basin it leads into.
            assert!(
                stationary.len() >= at_least / 4,
                "{} stationary",
                stationary.len()
            );
            for (h, u, end) in stationary {
                if h > best_near * (1.0 + p.converged_margin) {
                    let (e, _) = polish(&ws, u, h, Norm::L1);
                    assert!(
                        e >= best_near * (1.0 - 1e-9),
                        "{end:?} {h} -> {e} < {best_near}"
                    );
                }
            }
        }
    }

    /// Moved rigidly, the five-contact example's descents sometimes end on a saddle where all
    /// five pieces are equal, 3.6e-4 above the minimum and 0.13 rad from its two lowest
    /// minima. Such an end is a saddle indeed: from a step along its direction of most negative
    /// curvature, on each side, a plain model descent (joining nothing) falls below it, toward
    /// those minima; and the search, leaving the saddle that way instead of polishing it, finds
    /// the grasp's minimum.
    #[test]
    fn a_saddle_end_is_left_along_its_negative_curvature() {
        let cs = grasp(5, 0.3, 0.5);
        let canonical = GraspContext::new(Vec3::zeros(), 0.03);
        let minimum = epsilon(&cs, &canonical, Norm::L1).value;
        let p = SearchParams::l1();
        let dirs = crate::quality::ball_directions(p.samples);
        let mut rnd = lcg(5);
        let mut saddles = 0;
        for _ in 0..24 {
            let iso = Iso3::from_parts(
                na::Translation3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5),
                rpy(6.0 * rnd() - 3.0, 3.0 * rnd() - 1.5, 6.0 * rnd() - 3.0),
            );
            let ctx = GraspContext::new(iso.translation.vector, 0.03);
            let moved: Vec<Contact> = cs.iter().map(|c| c.moved(&iso)).collect();
            let ws: Vec<ContactWrenches> =
                moved.iter().map(|c| contact_wrenches(c, &ctx)).collect();
            let mut scored: Vec<(Real, usize)> = (dirs.iter().enumerate())
                .map(|(i, u)| (support(&ws, u, Norm::L1), i))
                .collect();
            scored.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut chosen: Vec<usize> = Vec::new();
            for &(_, i) in &scored {
                if chosen.len() < p.descents
                    && (chosen.iter()).all(|&j| dot(&dirs[i], &dirs[j]) < p.spread.cos())
                {
                    chosen.push(i);
                }
            }
            for &i in &chosen {
                let (h, u, end) = refine_model(&ws, dirs[i], &p, &[], &mut Buffers::default());
                let End::Saddle(d) = end else {
                    continue;
                };
                if h > minimum * (1.0 + p.converged_margin) {
                    continue;
                }
                saddles += 1;
                assert!((dot(&d, &d) - 1.0).abs() < 1e-12 && dot(&d, &u).abs() < 1e-9);
                assert!(h > minimum * (1.0 + 1e-6), "{h} at the minimum {minimum}");
                for sign in [1.0, -1.0] {
                    let mut v: V6 = std::array::from_fn(|k| u[k] + sign * p.saddle_step * d[k]);
                    normalise(&mut v);
                    let (e, _, _) = refine_model(&ws, v, &p, &[], &mut Buffers::default());
                    assert!(e < h * (1.0 - 1e-5), "side {sign}: {h} -> {e}");
                    assert!(e >= minimum * (1.0 - 1e-9), "side {sign}: {e} < {minimum}");
                }
            }
            let e = epsilon(&moved, &ctx, Norm::L1).value;
            assert!((e - minimum).abs() <= 1e-9 * minimum, "{e} vs {minimum}");
        }
        assert!(saddles >= 2, "{saddles} saddles");
    }
}

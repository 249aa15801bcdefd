//! The Ferrari-Canny quality (Ferrari and Canny 1992) with exact friction cones: the radius
//! of the largest ball centred at the origin inside the grasp wrench space
//!
//! - `W_L1 = { G f : f_i in FC_i, sum_i f_i,n <= 1 }` (`epsilon-l1`), the convex hull of the
//!   contacts' unit cone sections, or
//! - `W_Linf = { G f : f_i in FC_i, f_i,n <= 1 }` (`epsilon-linf`), their Minkowski sum.
//!
//! With `a = (u . W_n, u . W_t1, u . W_t2, u . W_tau)` the projections of a wrench direction
//! `u` on a contact's unit wrenches, the contact's support value is
//! `h_i(u) = a_n + mu |a_t| (+ gamma |a_tau|)`, and `W`'s support function is
//! `h(u) = max(0, max_i h_i(u))` (L1) or `sum_i max(0, h_i(u))` (Linf). The ball radius is
//! `epsilon = min_{|u| = 1} h(u)`; 0, with `NotForceClosure`, when the origin is not inside.
//!
//! The minimisation samples the support function on well-spread directions (the signed axes
//! and a Halton sequence; 4,096 for L1, 2,048 for Linf), descends on the sphere from the best
//! of them that lie at least
//! 0.5 rad apart (40 for L1, 64 for Linf, picked among the best 16 times as many samples: the
//! best samples crowd into the same few basins), and polishes the
//! distinct local minima exactly (16 at most): Newton's method on the stationarity equations
//! for the active structures plausible there (which pieces are active, which sit at a cone's
//! kink; see `newton`), converging quadratically.
//!
//! - L1 descends by a proximal cutting-plane model of every piece (`refine_model`: the step
//!   minimises `max_i (h_i + g_i . d) + rho/2 |d|^2` over the tangent space, a quadratic
//!   programme on the simplex in its dual; 45 steps at most, stopping when the model predicts
//!   less than 1e-5 of a decrease), which converges to the basin's minimum: from the
//!   five-contact example's 128 best samples it ends in 13 places, where 10 steps of the
//!   eta-steepest descent below ended in 91. An end is taken to be at its basin's minimum when
//!   the model predicts less than 1e-4, no active piece is near its cone's kink (where one
//!   gradient per piece misjudges the decrease) and the Lagrangian's curvature along the
//!   active pieces' valley is positive semi-definite (`curves_up`: the example has a saddle
//!   where all five pieces are equal, 0.489 against the minimum's 0.345, that a first-order
//!   model cannot leave). Such an end more than 1% above the best value so far is not
//!   polished, Newton's method takes the first structure that converges there (the pieces all
//!   but equal first), and a later descent that comes within 0.1 rad of it, no lower, stops
//!   (it is in that basin). Where a step fails because the highest piece at the trial point is
//!   near its cone's kink, that piece's support point there joins the model as one more cut (a
//!   proximal bundle method): descents toward a kink then converge in 7-11 steps where they
//!   stalled for up to 30. Such first-order stationary ends (at a kink, or on a saddle) more
//!   than 1% above the best are not polished either: their polish found the stationary point
//!   again (the saddle above) or a basin other descents hold (a test checks that the
//!   convex-concave procedure from each such end reaches no value below the best minimum).
//!   A saddle within 1% is left along the valley direction of most negative curvature (the
//!   Lagrangian's curvature matrix's lowest eigenvector; `escape`): a step of 0.1 rad to each
//!   side and a model descent from there; where both join known basins the saddle is done,
//!   else the lower new end is polished in its place. Moved rigidly, the five-contact example
//!   has such a saddle 3.6e-4 above its minimum, between its two lowest minima, in about one
//!   motion in ten; the convex-concave procedure that polished it (Clarabel SOCPs) took 44% of
//!   the moved grasp's mean time.
//! - Linf descends by the same kind of model, `sum_i max(0, h_i + g_i . d) + rho/2 |d|^2`,
//!   whose dual is a quadratic programme on the box `[0, 1]^k` (projected coordinate descent;
//!   `refine_model_linf`), and every end is polished. The eta-steepest descent it replaces (10
//!   steps; minus the min-norm element, by Wolfe's algorithm, of the projected gradients of
//!   the pieces within `eta` of the maximum; a piece's gradient is its support point `G_i f*`)
//!   stays for the polish's stalled ends and for more than 16 contacts.
//!
//! Two point contacts cannot resist the moment about the line through them, so for every pair
//! the direction orthogonal to both cones is evaluated too: the face there holds both cone
//! sections, a frequent minimum of the Linf norm where the stationarity equations have
//! dependent rows. A descent that stalls far from its minimum is brought nearer by 10 more
//! descent steps, then by rounds of the convex-concave procedure on the polar set
//! (`epsilon = 1 / max |u|` over `{h(u) <= 1}`, one Clarabel SOCP per step, which also proves
//! non-force-closure when the polar set is unbounded; 2, 2, 2, then 4 steps a round), Newton's
//! method and the pair directions tried after each; where these never succeed, the rounds
//! stop when one no longer lowers the value (the procedure has converged; at most 74 steps).
//!
//! Every value is a true boundary distance and a local minimum (the tests check the ray along
//! the minimiser, solved as a separate SOCP by [`ray_length`], to 1e-6, and that no sampled
//! ray is shorter). Limits: the support function can have many close local minima (on the
//! five-contact example below, five within 1.5% of the smallest, the nearest 1.6e-5 above),
//! so the global one can be missed. `cargo run --release --example eps_misses [MOTIONS]
//! [SEED]` counts the misses over random rigid motions of that grasp, of a flatter one (tilt
//! 0.1, mu 0.8) and of a four- and a six-contact one: none in 1,000 motions each for seeds
//! 5-8, either norm, and 5-10 for L1 (with 32 L1 descents, 0.1% of the first grasp's motions
//! missed by 1.6e-5; with starts not spread, 1%; with 1,024 L1 samples, 0.1-0.3%). Over 600 random grasps (3-6
//! contacts, a fifth soft, jittered normals), against the best of six searches (this one, one
//! with four times the samples and descents, the earlier one of 10 eta-steepest steps from the
//! best 128 of 4,096 samples, and eta-steepest Linf searches from 64 and 128 spread starts):
//! neither norm misses a value (with 2,048 L1 samples one L1 value by 2.8e-4, a narrow basin
//! no spread start reached; with 40 Linf starts one Linf value by 1.2%), where every
//! eta-steepest Linf search missed 7-9, by up to 8.4%. Over 1,000 random grasps of another
//! seed (43), the L1 search without kink cuts missed two values (by 4% and 0.65%) this one
//! finds, and misses none of its values. One L1 evaluation of the five-contact example
//! (`eps_timing`) is 2.08 million instructions, about 0.18-0.19 ms (0.31 ms without the kink
//! cuts, 0.36 ms also without the eight-lane sampling, in an earlier version, side by side;
//! 4.5 and 10.7 million instructions for the two earlier searches), Linf 1.6-1.8 ms (0.9-1.2
//! ms for the eta-steepest search, with the misses above; the first evaluation of a process
//! also builds the direction sets). Moved rigidly at random, the same grasp takes 2.06 million
//! instructions on average (4.49 million when its saddle was polished by the convex-concave
//! procedure).
//! GraspIt's linearised epsilon through Qhull (`quality::linearized`, feature `qhull`) takes several
//! times as long with 8 edges per cone, and is 4% low.
//!
//! ```
//! use graspswarm::contact::{Contact, ContactModel};
//! use graspswarm::math::Vec3;
//! use graspswarm::quality::epsilon::{epsilon, ray_length, Norm};
//! use graspswarm::quality::GraspContext;
//! let cs: Vec<Contact> = (0..4).map(|i| {
//!     let a = i as f64 * std::f64::consts::FRAC_PI_2;
//!     let p = Vec3::new(a.cos(), a.sin(), if i % 2 == 0 { 0.3 } else { -0.3 }).normalize() * 0.03;
//!     Contact { point: p, normal: -p.normalize(), mu: 0.5, finger: i, model: ContactModel::Hard, gap: 0.0 }
//! }).collect();
//! let ctx = GraspContext::new(Vec3::zeros(), 0.03);
//! let (e, u) = epsilon(&cs, &ctx, Norm::L1);
//! assert!(e > 0.0);
//! let r = ray_length(&cs, &ctx, &u, Norm::L1).unwrap();
//! assert!((r - e).abs() < 1e-6 * e);
//! ```

// Fixed-size 6-vector arithmetic reads best with indices.
#![allow(clippy::needless_range_loop)]

use super::{
    contact_wrenches, ContactWrenches, Direction, GraspContext, MetricValue, QualityMetric, Status,
};
use crate::contact::Contact;
use crate::math::Real;

mod newton;
mod qp;
mod support;

use qp::{min_norm_point, simplex_qp, MODEL_CAP};

use support::{blocks_of, dot, larger, piece, piece_value, support_blocks, Block, LANES, V6};
pub use support::{support, Norm};

fn normalise(u: &mut V6) -> Real {
    let l = dot(u, u).sqrt();
    if l > 0.0 {
        u.iter_mut().for_each(|x| *x /= l);
    }
    l
}

/// The subgradient candidates of the support function at `u` within `eta`, projected onto the
/// sphere's tangent space.
fn candidates(
    ws: &[ContactWrenches],
    u: &V6,
    norm: Norm,
    eta: Real,
    out: &mut Vec<V6>,
    pieces: &mut Vec<(Real, V6)>,
) -> Real {
    out.clear();
    pieces.clear();
    pieces.extend(ws.iter().map(|w| piece(w, u)));
    let pieces = &pieces[..];
    let project = |g: &V6| {
        let d = dot(g, u);
        let mut p = *g;
        for k in 0..6 {
            p[k] -= d * u[k];
        }
        p
    };
    match norm {
        Norm::L1 => {
            let h = pieces.iter().map(|p| p.0).fold(0.0, Real::max);
            for (v, g) in pieces {
                if *v >= h - eta {
                    out.push(project(g));
                }
            }
            if h <= eta {
                out.push([0.0; 6]);
            }
            h
        }
        Norm::Linf => {
            let h: Real = pieces.iter().map(|p| p.0.max(0.0)).sum();
            let mut base = [0.0; 6];
            // At most 6 pieces at their kink are combined (64 candidates).
            let mut kinks = [[0.0; 6]; 6];
            let mut nk = 0;
            for (v, g) in pieces {
                if *v > eta {
                    for k in 0..6 {
                        base[k] += g[k];
                    }
                } else if *v >= -eta && nk < 6 {
                    kinks[nk] = *g;
                    nk += 1;
                }
            }
            let kinks = &kinks[..nk];
            for mask in 0..(1usize << kinks.len()) {
                let mut g = base;
                for (b, kg) in kinks.iter().enumerate() {
                    if mask & (1 << b) != 0 {
                        for k in 0..6 {
                            g[k] += kg[k];
                        }
                    }
                }
                out.push(project(&g));
            }
            h
        }
    }
}

/// Local minimisation of the support function on the sphere from `u`; returns (value, u).
/// An eta-steepest descent: the direction is minus the min-norm element of the projected
/// gradients of the pieces within `eta` of the value; a failed line search widens `eta` (a
/// safer direction), a vanishing direction narrows it, until `eta` is below 1e-11 of the value.
fn refine(ws: &[ContactWrenches], mut u: V6, norm: Norm, steps: usize) -> (Real, V6) {
    let mut h = support(ws, &u, norm);
    let scale = ws
        .iter()
        .map(|w| dot(&w.normal, &w.normal).sqrt())
        .fold(1e-300, Real::max);
    let mut eta = 0.05 * h.max(1e-300);
    let mut step: Real = 0.05;
    let mut cands = Vec::new();
    let mut pieces = Vec::with_capacity(ws.len());
    for _ in 0..steps {
        if h <= 0.0 {
            break;
        }
        candidates(ws, &u, norm, eta, &mut cands, &mut pieces);
        let d = min_norm_point(&cands);
        let dn = dot(&d, &d).sqrt();
        if dn <= 1e-12 * scale {
            if eta <= 1e-11 * h {
                break;
            }
            eta *= 0.1;
            continue;
        }
        let e: V6 = std::array::from_fn(|k| -d[k] / dn);
        let mut t = step.min(0.5);
        let mut moved = false;
        for _ in 0..40 {
            let (st, ct) = crate::math::sin_cos(t);
            let mut v: V6 = std::array::from_fn(|k| ct * u[k] + st * e[k]);
            normalise(&mut v);
            let hv = support(ws, &v, norm);
            if hv < h - 1e-3 * t * dn {
                u = v;
                h = hv;
                step = t * 2.0;
                moved = true;
                break;
            }
            t *= 0.5;
        }
        if !moved {
            if eta >= h {
                break;
            }
            eta = (eta * 4.0).min(h);
            step = 0.05;
        }
    }
    (h, u)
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
/// [`NEAR_MINIMUM`] of a decrease, with `rho` not stiffened a thousand-fold, no piece at its
/// kink, no kink cut, and curving up, [`curves_up`]), first-order stationary otherwise (at a
/// kink or on a saddle), stopped, or joined. More than [`MODEL_CAP`] contacts fall back to
/// [`refine`].
fn refine_model(
    ws: &[ContactWrenches],
    mut u: V6,
    steps: usize,
    known: &[(Real, V6)],
) -> (Real, V6, End) {
    let k = ws.len();
    if k > MODEL_CAP {
        let (h, u) = refine(ws, u, Norm::L1, steps);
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
    let same = JOIN_RADIUS.cos();
    'steps: for _ in 0..steps {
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
            converged = predicted <= NEAR_MINIMUM * h && rho <= 1e3 * rho0;
            if predicted <= MODEL_STOP * h {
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
            let slot = if !(near_kink(&ws[i], &trial, h) || near_kink(&ws[i], &u, h)) {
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
        .any(|w| piece_value(w, &u) >= h * (1.0 - 1e-3) && near_kink(w, &u, h));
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
/// negative curvature: on each side, a step of [`SADDLE_STEP`] and a model descent from there
/// that joins the basins of `known`. `None` when both sides join known basins; else the lower
/// end of a side that does not, where it is below the saddle (else the saddle, as first-order
/// stationary). (The step is not required to lower the value: the pieces
/// fall together only along a curve, which the descent finds; on the five-contact example's
/// saddle between its two lowest minima, no step of 0.025-0.1 rad along the straight
/// direction is lower.)
fn escape(
    ws: &[ContactWrenches],
    (u, h): (&V6, Real),
    d: &V6,
    steps: usize,
    known: &[(Real, V6)],
) -> Option<(Real, V6, End)> {
    let mut lowest: Option<(Real, V6, End)> = None;
    let mut joined = 0;
    for sign in [1.0, -1.0] {
        let mut v: V6 = std::array::from_fn(|k| u[k] + sign * SADDLE_STEP * d[k]);
        normalise(&mut v);
        let end = refine_model(ws, v, steps, known);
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

/// Whether a piece's tangential (or torsional) part at `u` is within [`KINK_NEAR`] of the
/// value `h`: near its cone's kink.
fn near_kink(w: &ContactWrenches, u: &V6, h: Real) -> bool {
    let (a1, a2) = (dot(u, &w.tangent[0]), dot(u, &w.tangent[1]));
    let tan = w.mu * (a1 * a1 + a2 * a2).sqrt();
    let tor = if w.soft {
        w.gamma * dot(u, &w.torsion).abs()
    } else {
        Real::INFINITY
    };
    tan.min(tor) <= KINK_NEAR * h
}

/// Row `r` of a model descent's pieces for the cut of support point `s` at `u`: its value
/// `s . u`, its gradient projected on the tangent space, and its Gram entries with rows
/// `0..=r`.
fn set_cut(
    s: &V6,
    u: &V6,
    r: usize,
    hs: &mut [Real; MODEL_CAP],
    gs: &mut [V6; MODEL_CAP],
    q: &mut [[Real; MODEL_CAP]; MODEL_CAP],
) {
    let v = dot(s, u);
    hs[r] = v;
    for kk in 0..6 {
        gs[r][kk] = s[kk] - v * u[kk];
    }
    for j in 0..=r {
        q[r][j] = dot(&gs[r], &gs[j]);
        q[j][r] = q[r][j];
    }
}

/// The step `d = -sum_i lam_i g_i / rho` of a model descent's dual solution.
fn model_direction(gs: &[V6], lam: &[Real], rho: Real) -> V6 {
    let mut d = [0.0; 6];
    let r = -1.0 / rho;
    for (g, l) in gs.iter().zip(lam) {
        let f = l * r;
        for kk in 0..6 {
            d[kk] += f * g[kk];
        }
    }
    d
}

/// The second-order condition at a first-order stationary end `u` (value `h`) of a model
/// descent, whose last step's multipliers are `lam` (projected gradients `g`): along the
/// directions that keep the pieces with a multiplier equal to first order (the valley,
/// orthogonal to `u`), the Lagrangian's curvature `sum_i lam_i mu_i / |a_t,i| q_i q_i^T - h I`
/// (`q_i` the unit tangential direction orthogonal to `a_t,i`; `-h I` the sphere's) must be
/// positive semi-definite (to 1e-6 of `h`), else the end is a saddle: five pieces equal with
/// their gradients' hull holding the origin can still descend along their valley, where the
/// model's first-order pieces see no decrease.
fn curves_up(ws: &[ContactWrenches], u: &V6, h: Real, g: &[V6], lam: &[Real]) -> bool {
    let Some((valley, mut c)) = valley_curvature(ws, u, h, g, lam) else {
        return false;
    };
    let m = valley.len();
    // Cholesky: positive definite (after the 1e-6 h shift) or not.
    for j in 0..m {
        let mut d = c[j][j];
        for k in 0..j {
            d -= c[j][k] * c[j][k];
        }
        if d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        c[j][j] = d;
        for i in j + 1..m {
            let mut v = c[i][j];
            for k in 0..j {
                v -= c[i][k] * c[j][k];
            }
            c[i][j] = v / d;
        }
    }
    true
}

/// [`curves_up`]'s valley (an orthonormal basis of the directions orthogonal to `u` that
/// keep the active pieces equal to first order) and the Lagrangian's curvature on it, shifted
/// by `1e-6 h`; `None` where an active piece sits exactly at its kink.
fn valley_curvature(
    ws: &[ContactWrenches],
    u: &V6,
    h: Real,
    g: &[V6],
    lam: &[Real],
) -> Option<(Vec<V6>, [[Real; 6]; 6])> {
    let active: Vec<usize> = (0..g.len()).filter(|&i| lam[i] > 1e-9).collect();
    // An orthonormal basis of the constraints (u and the active gradients' differences), then
    // of its complement, by Gram-Schmidt.
    let mut basis: Vec<V6> = Vec::with_capacity(6);
    let add = |v: V6, basis: &mut Vec<V6>| {
        let mut w = v;
        for b in basis.iter() {
            let c = dot(&w, b);
            for k in 0..6 {
                w[k] -= c * b[k];
            }
        }
        let n = dot(&w, &w).sqrt();
        if n > 1e-8 * dot(&v, &v).sqrt().max(1e-300) {
            basis.push(std::array::from_fn(|k| w[k] / n));
        }
    };
    add(*u, &mut basis);
    if let Some((&first, rest)) = active.split_first() {
        for &i in rest {
            add(std::array::from_fn(|k| g[i][k] - g[first][k]), &mut basis);
        }
    }
    let constraints = basis.len();
    for e in 0..6 {
        let mut v = [0.0; 6];
        v[e] = 1.0;
        add(v, &mut basis);
    }
    let valley = basis.split_off(constraints);
    let m = valley.len();
    let mut c = [[0.0; 6]; 6];
    if m == 0 {
        // No valley: nothing to curve (whatever the active pieces' kinks).
        return Some((valley, c));
    }
    for a in 0..m {
        c[a][a] = -h + 1e-6 * h;
    }
    for &i in &active {
        let w = &ws[i];
        let (a1, a2) = (dot(u, &w.tangent[0]), dot(u, &w.tangent[1]));
        let at = (a1 * a1 + a2 * a2).sqrt();
        if at <= 1e-300 {
            return None;
        }
        let q: V6 = std::array::from_fn(|k| (-a2 * w.tangent[0][k] + a1 * w.tangent[1][k]) / at);
        let kappa = lam[i] * w.mu / at;
        let qv: Vec<Real> = valley.iter().map(|v| dot(&q, v)).collect();
        for a in 0..m {
            for b in 0..m {
                c[a][b] += kappa * qv[a] * qv[b];
            }
        }
    }
    Some((valley, c))
}

/// At a saddle end of a model descent ([`curves_up`] false with no kink), the valley
/// direction of the most negative curvature (unit, orthogonal to `u`): along it the active
/// pieces stay equal to first order and fall to second order.
fn saddle_direction(ws: &[ContactWrenches], u: &V6, h: Real, g: &[V6], lam: &[Real]) -> Option<V6> {
    let (valley, c) = valley_curvature(ws, u, h, g, lam)?;
    let m = valley.len();
    if m == 0 {
        return None;
    }
    let e = nalgebra::DMatrix::from_fn(m, m, |a, b| c[a][b]).symmetric_eigen();
    let (j, &lowest) = e
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    if lowest.is_nan() || lowest >= 0.0 {
        return None;
    }
    let mut d = [0.0; 6];
    for (a, v) in valley.iter().enumerate() {
        for k in 0..6 {
            d[k] += e.eigenvectors[(a, j)] * v[k];
        }
    }
    (normalise(&mut d) > 0.0).then_some(d)
}

/// The pieces of a model descent at `u`: values, gradients projected on the sphere's tangent
/// space, and their Gram matrix (the first `ws.len()` of each).
fn model_pieces(
    ws: &[ContactWrenches],
    u: &V6,
    hs: &mut [Real; MODEL_CAP],
    gs: &mut [V6; MODEL_CAP],
    q: &mut [[Real; MODEL_CAP]; MODEL_CAP],
) {
    // Compiled for each small number of contacts, as `simplex_qp`.
    match ws.len() {
        3 => model_pieces_body(&ws[..3], u, hs, gs, q),
        4 => model_pieces_body(&ws[..4], u, hs, gs, q),
        5 => model_pieces_body(&ws[..5], u, hs, gs, q),
        6 => model_pieces_body(&ws[..6], u, hs, gs, q),
        _ => model_pieces_body(ws, u, hs, gs, q),
    }
}

/// [`model_pieces`]'s body, inlined into each of its sizes.
#[inline(always)]
fn model_pieces_body(
    ws: &[ContactWrenches],
    u: &V6,
    hs: &mut [Real; MODEL_CAP],
    gs: &mut [V6; MODEL_CAP],
    q: &mut [[Real; MODEL_CAP]; MODEL_CAP],
) {
    for (i, w) in ws.iter().enumerate() {
        let (v, g) = piece(w, u);
        hs[i] = v;
        for kk in 0..6 {
            gs[i][kk] = g[kk] - v * u[kk];
        }
    }
    for i in 0..ws.len() {
        for j in 0..=i {
            q[i][j] = dot(&gs[i], &gs[j]);
            q[j][i] = q[i][j];
        }
    }
}

/// A model descent's step from `(u, h)` along `d`, the model predicting `predicted`: the step,
/// then halves of it, accepted where the value falls by a tenth of the prediction (`rho`
/// halves after a full step); else the last point tried.
fn model_step(
    ws: &[ContactWrenches],
    norm: Norm,
    (u, h): (&V6, Real),
    d: &V6,
    predicted: Real,
    rho: &mut Real,
) -> Result<(V6, Real), V6> {
    let mut t = 1.0;
    let mut v: V6 = *u;
    for halving in 0..3 {
        v = std::array::from_fn(|kk| u[kk] + t * d[kk]);
        normalise(&mut v);
        let hv = support(ws, &v, norm);
        if hv <= h - 0.1 * t * predicted {
            if halving == 0 {
                *rho *= 0.5;
            }
            return Ok((v, hv));
        }
        t *= 0.5;
    }
    Err(v)
}

/// [`refine_model`] for the Linf norm: the model `sum_i max(0, h_i + g_i . d) + rho/2 |d|^2`,
/// whose dual is a quadratic programme on the box `[0, 1]^k` (projected coordinate descent).
fn refine_model_linf(ws: &[ContactWrenches], mut u: V6, steps: usize) -> (Real, V6) {
    let k = ws.len();
    if k > MODEL_CAP {
        return refine(ws, u, Norm::Linf, steps);
    }
    let mut hs = [0.0; MODEL_CAP];
    let mut gs = [[0.0; 6]; MODEL_CAP];
    let mut q = [[0.0; MODEL_CAP]; MODEL_CAP];
    let mut lam = [0.0; MODEL_CAP];
    let mut rho: Real = 0.0;
    let mut h = support(ws, &u, Norm::Linf);
    'steps: for _ in 0..steps {
        if h <= 0.0 {
            break;
        }
        model_pieces(ws, &u, &mut hs, &mut gs, &mut q);
        if rho == 0.0 {
            rho = (0..k).map(|i| q[i][i].sqrt()).fold(1e-300, Real::max) * 2.0;
            for i in 0..k {
                lam[i] = if hs[i] > 0.0 { 1.0 } else { 0.0 };
            }
        }
        for _ in 0..4 {
            // min 1/2 l'Ql - rho h.l on the box, coordinate by coordinate.
            for _ in 0..60 {
                let mut change: Real = 0.0;
                for i in 0..k {
                    let mut r = rho * hs[i];
                    for j in 0..k {
                        if j != i {
                            r -= q[i][j] * lam[j];
                        }
                    }
                    let new = if q[i][i] > 1e-300 {
                        (r / q[i][i]).clamp(0.0, 1.0)
                    } else if r > 0.0 {
                        1.0
                    } else {
                        0.0
                    };
                    change = change.max((new - lam[i]).abs());
                    lam[i] = new;
                }
                if change <= 1e-12 {
                    break;
                }
            }
            let d = model_direction(&gs[..k], &lam[..k], rho);
            let model: Real = (0..k).map(|i| (hs[i] + dot(&gs[i], &d)).max(0.0)).sum();
            let predicted = h - model;
            if predicted <= MODEL_STOP * h {
                break 'steps;
            }
            if let Ok(next) = model_step(ws, Norm::Linf, (&u, h), &d, predicted, &mut rho) {
                (u, h) = next;
                continue 'steps;
            }
            rho *= 8.0;
        }
        break;
    }
    (h, u)
}

/// How a model descent ended.
#[derive(Debug, Clone, Copy, PartialEq)]
enum End {
    /// Near its basin's minimum (see [`refine_model`]).
    Near,
    /// Out of steps (or a fallback descent).
    Stopped,
    /// Within [`JOIN_RADIUS`] of a known near-minimum end, and no lower: in its basin.
    Joined,
    /// First-order stationary but not known to be a minimum: at a cone's kink (or with kink
    /// cuts), or not curving up along the active pieces' valley (a point of a flat valley's
    /// floor).
    Stationary,
    /// First-order stationary with negative curvature along the active pieces' valley: a
    /// saddle, and the valley direction that curves down most.
    Saddle(V6),
}

/// [`polish_steps`] run to convergence (60 steps at most): the tests' independent check of a
/// local minimum.
#[cfg(test)]
fn polish(ws: &[ContactWrenches], u: V6, h: Real, norm: Norm) -> (Real, V6) {
    polish_steps(ws, u, h, norm, 60)
}

/// Exact polish by the convex-concave procedure on the polar set
/// `K = { u : h(u) <= 1 }`: `epsilon = 1 / max_{u in K} |u|`, and each step
/// `u' = argmax_{u in K} u_k . u` (an SOCP, Clarabel) increases `|u|` monotonically to a local
/// maximum; an unbounded step means the origin is not inside `W` (epsilon = 0). At most
/// `steps` SOCP solves, by one solver whose objective is updated.
fn polish_steps(ws: &[ContactWrenches], u: V6, h: Real, norm: Norm, steps: usize) -> (Real, V6) {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
    if h <= 0.0 {
        return (h, u);
    }
    let k = ws.len();
    let nsoft = ws.iter().filter(|w| w.soft).count();
    let linf = norm == Norm::Linf;
    // Variables: u (6), s_i for soft contacts, t_i for Linf.
    let soft_col: Vec<Option<usize>> = {
        let mut c = 6;
        ws.iter()
            .map(|w| {
                w.soft.then(|| {
                    c += 1;
                    c - 1
                })
            })
            .collect()
    };
    let t0 = 6 + nsoft;
    let nvars = t0 + if linf { k } else { 0 };
    let (mut rows, mut cols, mut vals, mut b) = (vec![], vec![], vec![], vec![]);
    let push = |r: usize,
                c: usize,
                v: Real,
                rows: &mut Vec<usize>,
                cols: &mut Vec<usize>,
                vals: &mut Vec<Real>| {
        if v != 0.0 {
            rows.push(r);
            cols.push(c);
            vals.push(v);
        }
    };
    let mut nonneg = 0;
    for (i, w) in ws.iter().enumerate() {
        if let Some(sc) = soft_col[i] {
            for (sign, row) in [(1.0, b.len()), (-1.0, b.len() + 1)] {
                for c in 0..6 {
                    push(row, c, sign * w.torsion[c], &mut rows, &mut cols, &mut vals);
                }
                push(row, sc, -1.0, &mut rows, &mut cols, &mut vals);
            }
            b.extend([0.0, 0.0]);
            nonneg += 2;
        }
        if linf {
            push(b.len(), t0 + i, -1.0, &mut rows, &mut cols, &mut vals);
            b.push(0.0);
            nonneg += 1;
        }
    }
    if linf {
        let r = b.len();
        for i in 0..k {
            push(r, t0 + i, 1.0, &mut rows, &mut cols, &mut vals);
        }
        b.push(1.0);
        nonneg += 1;
    }
    let mut cones = Vec::new();
    if nonneg > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(nonneg));
    }
    for (i, w) in ws.iter().enumerate() {
        let r = b.len();
        for c in 0..6 {
            push(r, c, w.normal[c], &mut rows, &mut cols, &mut vals);
            push(
                r + 1,
                c,
                -w.mu * w.tangent[0][c],
                &mut rows,
                &mut cols,
                &mut vals,
            );
            push(
                r + 2,
                c,
                -w.mu * w.tangent[1][c],
                &mut rows,
                &mut cols,
                &mut vals,
            );
        }
        if let Some(sc) = soft_col[i] {
            push(r, sc, w.gamma, &mut rows, &mut cols, &mut vals);
        }
        if linf {
            push(r, t0 + i, -1.0, &mut rows, &mut cols, &mut vals);
            b.extend([0.0, 0.0, 0.0]);
        } else {
            b.extend([1.0, 0.0, 0.0]);
        }
        cones.push(SupportedConeT::SecondOrderConeT(3));
    }
    let a = CscMatrix::new_from_triplets(b.len(), nvars, rows, cols, vals);
    let p = CscMatrix::zeros((nvars, nvars));
    let mut x: V6 = std::array::from_fn(|c| u[c] / h);
    let mut best = (h, u);
    // One solver for every step: only the objective changes (`update_q`).
    let mut q = vec![0.0; nvars];
    let mut solver: Option<DefaultSolver<Real>> = None;
    for _ in 0..steps {
        for c in 0..6 {
            q[c] = -x[c];
        }
        if solver.as_mut().is_some_and(|s| s.update_q(&q).is_err()) {
            solver = None;
        }
        let solver = match &mut solver {
            Some(s) => s,
            None => {
                let Ok(s) = DefaultSolver::new(&p, &q, &a, &b, &cones, super::socp::settings())
                else {
                    break;
                };
                solver.insert(s)
            }
        };
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                return (0.0, best.1)
            }
            _ => break,
        }
        let y: V6 = std::array::from_fn(|c| solver.solution.x[c]);
        let (ny, nx) = (dot(&y, &y).sqrt(), dot(&x, &x).sqrt());
        let mut dir = y;
        normalise(&mut dir);
        let e = support(ws, &dir, norm);
        if e < best.0 {
            best = (e, dir);
        }
        if ny <= nx * (1.0 + 1e-12) {
            break;
        }
        x = y;
    }
    best
}

/// The exact local minimum near `u` (a descent's end, value `h`): Newton's method on the
/// stationarity equations for the active structures plausible at `u` (the top `m` pieces by
/// value active, for every `m`; pieces whose tangential or torsional part is small relative
/// to the value at a kink, for a few thresholds); the lowest genuine stationary point below
/// `h`, or `None` when none converges.
fn exact(ws: &[ContactWrenches], u: &V6, h: Real, norm: Norm) -> Option<(Real, V6)> {
    exact_from(ws, u, h, norm, false)
}

/// [`exact`], or with `first` the first structure that converges (in the order of
/// [`newton::structures_near`], the pieces all but equal at `u` first): for a converged model
/// descent, whose end is within reach of one stationary point only.
fn exact_from(
    ws: &[ContactWrenches],
    u: &V6,
    h: Real,
    norm: Norm,
    first: bool,
) -> Option<(Real, V6)> {
    let mut best: Option<(Real, V6)> = None;
    let mut tried: Vec<Vec<newton::Structure>> = Vec::new();
    for st in newton::structures_near(ws, u, norm) {
        if tried.iter().any(|t| newton::same(t, &st)) {
            continue;
        }
        if let Some(v) = newton::newton(ws, &st, u, norm) {
            let e = support(ws, &v, norm);
            if e <= h * (1.0 + 1e-12) && best.is_none_or(|b| e < b.0) {
                best = Some((e, v));
                if first {
                    return best;
                }
            }
        }
        tried.push(st);
    }
    best
}

/// Unit directions orthogonal to every unit wrench (normal, tangents, torsion) of two
/// contacts, both signs, for each pair whose wrenches leave such a direction (rank below 6).
fn pair_directions(ws: &[ContactWrenches]) -> Vec<V6> {
    let mut out = Vec::new();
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
            let mut basis: Vec<V6> = Vec::with_capacity(8);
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
                    project_off(&mut v, &basis);
                    let l = dot(&v, &v).sqrt();
                    if l > 1e-9 * scale {
                        basis.push(std::array::from_fn(|k| v[k] / l));
                    }
                }
            }
            if basis.len() >= 6 {
                continue;
            }
            // The standard axis farthest from the span, projected off it.
            let mut far = ([0.0; 6], 0.0);
            for a in 0..6 {
                let mut v = [0.0; 6];
                v[a] = 1.0;
                project_off(&mut v, &basis);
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
    out
}

/// Directions sampled, descents run, and exact polishes made.
const SAMPLES: usize = 4096;
const DESCENTS: usize = 128;
const DESCENT_STEPS: usize = 10;
const POLISHES: usize = 16;
/// Descent steps added where Newton's method fails at a descent's end.
const MORE_STEPS: usize = 10;
/// Rounds of convex-concave steps (2, 2, 2, then 4 steps each, Newton's method tried after
/// each; at most 74 SOCPs) before a polish gives up.
const CCP_ROUNDS: usize = 20;
/// A descent's end this close (radians) to a polished minimum, and no lower, is taken to be in
/// its basin and not polished.
const SAME_BASIN: Real = 0.05;
/// A model descent that comes this close (radians) to a known near-minimum end, no lower,
/// stops: it is in that basin.
const JOIN_RADIUS: Real = 0.1;
/// The L1 norm's model descents (see [`refine_model`]), how far apart their starts are
/// (radians; both norms; neighbouring samples of 4,096 are about 0.27 apart) and how many,
/// picked from the best `SPREAD_POOL` times as many samples; the samples of each norm (2,048
/// L1 samples miss a narrow basin on one of 600 random grasps).
const L1_DESCENTS: usize = 40;
const L1_SPREAD: Real = 0.5;
/// Steps of an L1 model descent: in narrow valleys it converges linearly (a flat
/// five-contact grasp, tilt 0.1 and mu 0.8, has descents still falling after 30 steps, whose
/// ends the convex-concave procedure then polished: 8.9 million instructions an evaluation,
/// 4.8 million with 45 steps; 600 random grasps, 10% fewer).
const L1_STEPS: usize = 45;
/// Steps of a Linf model descent.
const LINF_STEPS: usize = 30;
const L1_SAMPLES: usize = 4096;
const LINF_SAMPLES: usize = 2048;
const LINF_DESCENTS: usize = 64;
const SPREAD_POOL: usize = 16;
/// How far above the best value so far (relative) a converged model descent's end is not
/// polished.
const CONVERGED_MARGIN: Real = 0.01;
/// A model descent whose model predicts less than this (relative) is near its minimum; it
/// stops when its model predicts less than `MODEL_STOP` (Newton's method does the rest).
const NEAR_MINIMUM: Real = 1e-4;
const MODEL_STOP: Real = 1e-5;
/// An active piece whose tangential (or torsional) part is below this fraction of the value is
/// near its cone's kink.
const KINK_NEAR: Real = 0.05;
/// The step (radians) from a saddle along its valley's most negative curvature before the
/// model descents that leave it ([`escape`]).
const SADDLE_STEP: Real = 0.1;
/// A radius at most this (times the largest wrench of a unit normal force) is zero.
const ZERO_RADIUS: Real = 1e-12;

/// The Ferrari-Canny radius and its minimising direction: the support function on 4,096
/// sampled directions (2,048 for Linf), model descents from the best of them that lie 0.5 rad
/// apart (40 for L1, 64 for Linf), exact polishes of up to 16 distinct local minima (the
/// function has many close local minima).
pub fn epsilon(contacts: &[Contact], ctx: &GraspContext, norm: Norm) -> (Real, V6) {
    let ws: Vec<ContactWrenches> = contacts.iter().map(|c| contact_wrenches(c, ctx)).collect();
    search(&ws, norm, &Search::for_norm(norm))
}

/// The effort of the multi-start search.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Search {
    pub samples: usize,
    pub descents: usize,
    pub steps: usize,
    pub polishes: usize,
    /// Starts at least this far apart (radians; 0 for the best-ranked samples as they come).
    pub spread: Real,
}

impl Search {
    /// The Linf norm's search: crude descents from many starts.
    pub(crate) const DEFAULT: Search = Search {
        samples: SAMPLES,
        descents: DESCENTS,
        steps: DESCENT_STEPS,
        polishes: POLISHES,
        spread: 0.0,
    };
    /// The L1 norm's: converging model descents from fewer, spread starts.
    pub(crate) const L1: Search = Search {
        descents: L1_DESCENTS,
        spread: L1_SPREAD,
        steps: L1_STEPS,
        samples: L1_SAMPLES,
        ..Search::DEFAULT
    };
    /// The Linf norm's: model descents from more spread starts, every end polished.
    pub(crate) const LINF: Search = Search {
        descents: LINF_DESCENTS,
        spread: L1_SPREAD,
        samples: LINF_SAMPLES,
        steps: LINF_STEPS,
        ..Search::DEFAULT
    };
    pub(crate) fn for_norm(norm: Norm) -> Search {
        match norm {
            Norm::L1 => Search::L1,
            Norm::Linf => Search::LINF,
        }
    }
}

/// The `n` smallest of `values` (at least one) as `(value, index)`, in order of value, ties
/// by index (as a stable sort orders them). Only the values up to a threshold are selected
/// and sorted: the rank `1.5 n` value among every eighth one (where fewer than `n` values lie
/// below it, all of them).
fn smallest(values: &[Real], n: usize) -> Vec<(Real, usize)> {
    let n = n.clamp(1, values.len().max(1));
    let by_value = |a: &(Real, usize), b: &(Real, usize)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
    let mut out: Vec<(Real, usize)> = Vec::new();
    if 4 * n < values.len() {
        let mut sample: Vec<Real> = values.iter().step_by(8).copied().collect();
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
    out
}

pub(crate) fn search(ws: &[ContactWrenches], norm: Norm, p: &Search) -> (Real, V6) {
    /// Sampled direction sets by size (and in blocks), made once.
    type Cache = std::sync::Mutex<Vec<(usize, &'static [V6], &'static [Block])>>;
    static DIRS: std::sync::OnceLock<Cache> = std::sync::OnceLock::new();
    let (dirs, blocks): (&'static [V6], &'static [Block]) = {
        let mut cache = DIRS
            .get_or_init(|| std::sync::Mutex::new(Vec::new()))
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        match cache.iter().find(|(n, _, _)| *n == p.samples) {
            Some((_, d, b)) => (d, b),
            None => {
                let d: &'static [V6] =
                    Box::leak(super::ball_directions(p.samples).into_boxed_slice());
                let b: &'static [Block] = Box::leak(blocks_of(d).into_boxed_slice());
                cache.push((p.samples, d, b));
                (d, b)
            }
        }
    };
    // Filled by appending (not zeroed first: 32 KiB).
    let mut values = Vec::with_capacity(blocks.len() * LANES);
    support_blocks(ws, blocks, norm, &mut values);
    let values = &values[..dirs.len()];
    let spread = p.spread;
    // Spread starts are picked from the best `SPREAD_POOL` times as many samples, and mostly
    // found among the best four times as many: those are selected and sorted first, the rest
    // of the pool only if needed (the order is the same).
    let (head, pool) = if spread > 0.0 {
        (p.descents * 4, p.descents * SPREAD_POOL)
    } else {
        (p.descents, p.descents)
    };
    let mut scored = smallest(values, head);
    if scored[0].0 <= 0.0 {
        return (0.0, dirs[scored[0].1]);
    }
    if spread > 0.0 {
        // In order of value, each sample farther than `spread` from every start chosen.
        let c = spread.cos();
        let mut chosen: Vec<(Real, usize)> = Vec::with_capacity(p.descents);
        let mut k = 0;
        while chosen.len() < p.descents {
            if k == scored.len() {
                if scored.len() >= pool.min(values.len()) {
                    break;
                }
                scored = smallest(values, pool);
            }
            let (h, i) = scored[k];
            if chosen.iter().all(|&(_, j)| dot(&dirs[i], &dirs[j]) < c) {
                chosen.push((h, i));
            }
            k += 1;
        }
        scored = chosen;
    }
    // In order of their starts' values; an L1 descent that comes into the basin of an end
    // already near its minimum stops there.
    let mut local: Vec<(Real, V6, End)> = Vec::with_capacity(p.descents);
    let mut near: Vec<(Real, V6)> = Vec::new();
    for &(_, i) in scored.iter().take(p.descents) {
        let end = match norm {
            Norm::L1 => refine_model(ws, dirs[i], p.steps, &near),
            Norm::Linf => {
                let (h, u) = refine_model_linf(ws, dirs[i], p.steps);
                (h, u, End::Stopped)
            }
        };
        if end.2 == End::Near {
            near.push((end.0, end.1));
        }
        local.push(end);
    }
    local.sort_by(|a, b| a.0.total_cmp(&b.0));
    // The directions orthogonal to two contacts' whole cones (two point contacts cannot
    // resist the moment about the line through them): there the face holds both cone
    // sections, a frequent minimum (of the Linf norm above all) where the stationarity
    // equations have dependent rows and Newton's method cannot converge. Each is an exact
    // support value.
    let mut best = (Real::INFINITY, [0.0; 6]);
    let pairs: Vec<(Real, V6)> = pair_directions(ws)
        .into_iter()
        .map(|u| (support(ws, &u, norm), u))
        .collect();
    for &(h, u) in &pairs {
        if h < best.0 {
            best = (h, u);
        }
    }
    let mut polished: Vec<Real> = Vec::new();
    // The polished minima (value, direction).
    let mut minima: Vec<(Real, V6)> = Vec::new();
    for (h, u, end) in local {
        // A converged model descent ended at its basin's minimum (within far less than
        // `CONVERGED_MARGIN`): one well above the best value so far cannot hold the global one;
        // one that joined such an end's basin is polished with it. A first-order stationary
        // end that is not known to be a minimum (at a kink or on a saddle) well above the best
        // leads into basins other descents hold.
        let stationary = matches!(end, End::Near | End::Stationary | End::Saddle(_));
        if end == End::Joined || (stationary && h > best.0 * (1.0 + CONVERGED_MARGIN)) {
            continue;
        }
        if polished.len() >= p.polishes || h <= 0.0 {
            if h <= 0.0 {
                best = (0.0, u);
            }
            break;
        }
        // Skip starts that descended to an already polished minimum.
        if polished.iter().any(|q| (q - h).abs() <= 1e-9 * h) {
            continue;
        }
        // Skip starts that ended within `SAME_BASIN` of a polished minimum and no lower:
        // polishing them again finds that minimum again, and the polish is better spent on
        // another basin (over random rigid motions of symmetric grasps this is what finds the
        // global minimum where 16 polishes of the best-ranked starts did not; `eps_misses`).
        if minima
            .iter()
            .any(|(e, v)| h >= *e && dot(v, &u) >= SAME_BASIN.cos())
        {
            continue;
        }
        // A saddle is left along its valley's most negative curvature, on both sides, by model
        // descents: where both join known basins no lower, it leads nowhere new (its
        // convex-concave polish reached those minima again); else the lower new end is
        // polished in its place.
        let (h, u, end) = match end {
            End::Saddle(d) => {
                let known: Vec<(Real, V6)> = near.iter().chain(&minima).copied().collect();
                match escape(ws, (&u, h), &d, p.steps, &known) {
                    Some(e) => e,
                    None => continue,
                }
            }
            _ => (h, u, end),
        };
        let converged = end == End::Near;
        polished.push(h);
        // Newton's method; failing that, a pair direction near the descent's end and no
        // higher (the face the descent was heading for); only then the slow polish.
        let near_pair = |u: &V6, h: Real| {
            pairs
                .iter()
                .filter(|(hp, v)| *hp <= h * (1.0 + 1e-12) && dot(v, u) > 0.9)
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .copied()
        };
        let exact_or_pair = |u: &V6, h: Real| exact(ws, u, h, norm).or_else(|| near_pair(u, h));
        // A descent can stall far from its minimum: more descent steps, then rounds of
        // convex-concave steps (big ones, far away) bring it near enough for Newton's method
        // or a pair direction; the procedure runs on until it converges only where these
        // never succeed.
        let closer = || {
            // `refine` only takes steps that lower the value: never above `h`.
            let (mut h2, mut u2) = refine(ws, u, norm, MORE_STEPS);
            if let Some(r) = exact_or_pair(&u2, h2) {
                return r;
            }
            for round in 0..CCP_ROUNDS {
                let before = h2;
                (h2, u2) = polish_steps(ws, u2, h2, norm, if round < 3 { 2 } else { 4 });
                if h2 >= before {
                    break;
                }
                if let Some(r) = exact_or_pair(&u2, h2) {
                    return r;
                }
            }
            (h2, u2)
        };
        let quick = if converged {
            exact_from(ws, &u, h, norm, true)
        } else {
            None
        };
        let (e, v) = quick
            .or_else(|| exact_or_pair(&u, h))
            .unwrap_or_else(closer);
        minima.push((e, v));
        if e < best.0 {
            best = (e, v);
        }
    }
    // Descents toward a boundary through the origin approach zero without reaching it: a
    // radius within rounding of zero (relative to the wrenches of unit normal forces) is zero.
    let scale = ws
        .iter()
        .map(|w| dot(&w.normal, &w.normal).sqrt())
        .fold(0.0, Real::max);
    if best.0 <= ZERO_RADIUS * scale {
        best.0 = 0.0;
    }
    best
}

/// `epsilon-l1` or `epsilon-linf`.
#[derive(Debug, Clone, Copy)]
pub struct Epsilon(pub Norm);

impl QualityMetric for Epsilon {
    fn name(&self) -> &'static str {
        match self.0 {
            Norm::L1 => "epsilon-l1",
            Norm::Linf => "epsilon-linf",
        }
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
        let (e, _) = epsilon(contacts, ctx, self.0);
        let scale = contacts.len() as Real;
        if e <= 1e-10 * scale {
            MetricValue {
                value: Some(0.0),
                status: Status::NotForceClosure,
            }
        } else {
            MetricValue::ok(e)
        }
    }
}

/// Ray shooting: the largest `s` with `s d` in `W` (an SOCP solved with Clarabel), the exact
/// radial extent of the wrench space along `d`; `None` when the solver fails.
pub fn ray_length(contacts: &[Contact], ctx: &GraspContext, d: &V6, norm: Norm) -> Option<Real> {
    use super::socp::{layout, Builder};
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
    use super::*;
    use crate::contact::ContactModel;
    use crate::math::{rpy, Iso3, Vec3};
    use nalgebra as na;
    use proptest::prelude::*;

    fn grasp(k: usize, tilt: f64, mu: f64) -> Vec<Contact> {
        crate::contact::sphere_contacts(k, 0.03, tilt, mu)
    }

    /// The unit wrenches of a five-contact grasp, hard and then soft.
    fn hard_and_soft_wrenches() -> [Vec<ContactWrenches>; 2] {
        [ContactModel::Hard, ContactModel::Soft { gamma: 0.03 }].map(|model| {
            let ctx = GraspContext::new(Vec3::zeros(), 0.03);
            grasp(5, 0.3, 0.6)
                .into_iter()
                .map(|c| contact_wrenches(&Contact { model, ..c }, &ctx))
                .collect()
        })
    }

    #[test]
    fn piece_value_is_the_value_of_piece_to_the_bit() {
        let mut rnd = super::sweep_tests::lcg(3);
        for ws in hard_and_soft_wrenches() {
            for w in &ws {
                for _ in 0..200 {
                    let u: V6 = std::array::from_fn(|_| 2.0 * rnd() - 1.0);
                    assert_eq!(piece_value(w, &u).to_bits(), piece(w, &u).0.to_bits());
                }
            }
        }
    }

    #[test]
    fn smallest_is_the_head_of_a_stable_sort() {
        let mut rnd = super::sweep_tests::lcg(5);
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
                let got = smallest(&v, n);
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
    fn support_blocks_are_support_to_the_bit() {
        if crate::math::skip_without_simd("support_blocks_are_support_to_the_bit") {
            return;
        }
        let mut rnd = super::sweep_tests::lcg(11);
        for ws in hard_and_soft_wrenches() {
            for norm in [Norm::L1, Norm::Linf] {
                // 101 directions: twelve full blocks and a padded one.
                let u: Vec<V6> = (0..101)
                    .map(|_| std::array::from_fn(|_| 2.0 * rnd() - 1.0))
                    .collect();
                let blocks = blocks_of(&u);
                let mut h = Vec::new();
                support_blocks(&ws, &blocks, norm, &mut h);
                let mut plain = Vec::new();
                super::support::support_blocks_body(&ws, &blocks, norm, &mut plain);
                for l in 0..u.len() {
                    assert_eq!(h[l].to_bits(), support(&ws, &u[l], norm).to_bits());
                    assert_eq!(plain[l].to_bits(), h[l].to_bits());
                }
            }
        }
    }

    #[test]
    fn minimum_agrees_with_ray_shooting() {
        for (k, tilt) in [(3, 0.0), (4, 0.4), (5, 0.3)] {
            let cs = grasp(k, tilt, 0.5);
            let ctx = GraspContext::new(Vec3::zeros(), 0.03);
            for norm in [Norm::L1, Norm::Linf] {
                let (e, u) = epsilon(&cs, &ctx, norm);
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

    #[test]
    fn not_force_closure_is_zero_and_norms_nest() {
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        let pair = grasp(2, 0.0, 0.5);
        let v = Epsilon(Norm::L1).evaluate(&pair, &ctx);
        assert_eq!(v.status, Status::NotForceClosure);
        assert_eq!(v.value, Some(0.0));
        let soft: Vec<Contact> = pair
            .iter()
            .map(|c| Contact {
                model: ContactModel::Soft { gamma: 0.01 },
                ..*c
            })
            .collect();
        assert_eq!(Epsilon(Norm::L1).evaluate(&soft, &ctx).status, Status::Ok);
        // W_L1 is inside W_Linf, which is inside k W_L1.
        let cs = grasp(4, 0.4, 0.6);
        let l1 = epsilon(&cs, &ctx, Norm::L1).0;
        let li = epsilon(&cs, &ctx, Norm::Linf).0;
        assert!(
            l1 <= li * (1.0 + 1e-9) && li <= 4.0 * l1 * (1.0 + 1e-9),
            "{l1} {li}"
        );
        // More friction, larger epsilon.
        assert!(epsilon(&grasp(4, 0.4, 0.8), &ctx, Norm::L1).0 > l1);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(12))]
        #[test]
        fn invariant_under_rigid_motion_and_permutation(r in -3.0f64..3.0, p in -1.5f64..1.5, y in -3.0f64..3.0, shift in 0usize..5) {
            let cs = grasp(5, 0.3, 0.5);
            let ctx = GraspContext::new(Vec3::zeros(), 0.03);
            let e0 = epsilon(&cs, &ctx, Norm::L1).0;
            let iso = Iso3::from_parts(na::Translation3::new(0.2, -0.1, 0.5), rpy(r, p, y));
            let mut moved: Vec<Contact> = cs.iter().map(|c| c.moved(&iso)).collect();
            moved.rotate_left(shift);
            let e1 = epsilon(&moved, &GraspContext::new(iso.translation.vector, 0.03), Norm::L1).0;
            // The start directions are fixed in the world frame, so close local minima can
            // trade places under a rigid motion: 1.6e-5 above the smallest here, for 0.6% of
            // 1,500 random motions (6.8% with half the search effort).
            prop_assert!((e0 - e1).abs() <= 5e-5 * e0, "{e0} vs {e1}");
        }
    }

    /// A model descent that says it ended near its minimum did: the convex-concave procedure
    /// run to convergence from there lowers the value by less than 1e-4 relative. From the spread starts of the module's
    /// five-contact example (where most do), and of a five-contact grasp with more friction,
    /// hard and soft (whose minima sit at a cone's kink, where the model's one gradient per
    /// piece zigzags: none does, and every end is polished).
    #[test]
    fn a_converged_model_descent_ends_at_its_minimum() {
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        let example: Vec<ContactWrenches> = grasp(5, 0.3, 0.5)
            .iter()
            .map(|c| contact_wrenches(c, &ctx))
            .collect();
        let [hard, soft] = hard_and_soft_wrenches();
        for (ws, at_least) in [(example, L1_DESCENTS / 4), (hard, 0), (soft, 0)] {
            let dirs = crate::quality::ball_directions(SAMPLES);
            let mut scored: Vec<(Real, usize)> = dirs
                .iter()
                .enumerate()
                .map(|(i, u)| (support(&ws, u, Norm::L1), i))
                .collect();
            scored.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut chosen: Vec<usize> = Vec::new();
            for &(_, i) in &scored {
                if chosen.len() == L1_DESCENTS {
                    break;
                }
                if chosen
                    .iter()
                    .all(|&j| dot(&dirs[i], &dirs[j]) < L1_SPREAD.cos())
                {
                    chosen.push(i);
                }
            }
            let (mut converged, mut stationary) = (0, Vec::new());
            let mut best_near = Real::INFINITY;
            for &i in &chosen {
                let (h, u, end) = refine_model(&ws, dirs[i], L1_STEPS, &[]);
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
                if h > best_near * (1.0 + CONVERGED_MARGIN) {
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
        let (minimum, _) = epsilon(&cs, &canonical, Norm::L1);
        let dirs = crate::quality::ball_directions(SAMPLES);
        let mut rnd = super::sweep_tests::lcg(5);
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
                if chosen.len() < L1_DESCENTS
                    && (chosen.iter()).all(|&j| dot(&dirs[i], &dirs[j]) < L1_SPREAD.cos())
                {
                    chosen.push(i);
                }
            }
            for &i in &chosen {
                let (h, u, end) = refine_model(&ws, dirs[i], L1_STEPS, &[]);
                let End::Saddle(d) = end else {
                    continue;
                };
                if h > minimum * (1.0 + CONVERGED_MARGIN) {
                    continue;
                }
                saddles += 1;
                assert!((dot(&d, &d) - 1.0).abs() < 1e-12 && dot(&d, &u).abs() < 1e-9);
                assert!(h > minimum * (1.0 + 1e-6), "{h} at the minimum {minimum}");
                for sign in [1.0, -1.0] {
                    let mut v: V6 = std::array::from_fn(|k| u[k] + sign * SADDLE_STEP * d[k]);
                    normalise(&mut v);
                    let (e, _, _) = refine_model(&ws, v, L1_STEPS, &[]);
                    assert!(e < h * (1.0 - 1e-5), "side {sign}: {h} -> {e}");
                    assert!(e >= minimum * (1.0 - 1e-9), "side {sign}: {e} < {minimum}");
                }
            }
            let (e, _) = epsilon(&moved, &ctx, Norm::L1);
            assert!((e - minimum).abs() <= 1e-9 * minimum, "{e} vs {minimum}");
        }
        assert!(saddles >= 2, "{saddles} saddles");
    }
}

#[cfg(test)]
mod mnp_tests {
    use super::*;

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
        let d = pair_directions(&ws);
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
        assert!(pair_directions(&ws).is_empty());
    }
}

#[cfg(test)]
mod sweep_tests {
    use super::*;
    use crate::math::{rpy, Iso3};
    use nalgebra as na;

    /// A small deterministic generator of uniform numbers in [0, 1) for the tests.
    pub(in crate::quality::epsilon) fn lcg(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Forty rotations of each of two grasps with many close local minima: every value lies
    /// within 1e-6 of the smallest found. A regression test of the search effort: with half
    /// of it some of these rotations settle in local minima 1.6e-5 above (over 1,500 random
    /// motions, 6.8% and 2.5% of the values miss the smallest, by up to 3.7e-4; with the
    /// default effort 0.6% and 0.2%).
    #[test]
    fn rotations_agree_within_the_documented_tolerance() {
        for (tilt, mu) in [(0.3, 0.5), (0.1, 0.8)] {
            rotations_agree(&crate::contact::sphere_contacts(5, 0.03, tilt, mu));
        }
    }

    /// Rigid motions (translation, roll-pitch-yaw) of the two grasps above for which the
    /// search returned a local minimum (1.6e-5 and 3.7e-4 above the global one, found by
    /// `eps_misses`) before it stopped polishing starts that ended in a polished minimum's
    /// basin.
    #[test]
    fn motions_that_missed_the_global_minimum_find_it() {
        /// Tilt, mu, the global minimum, translation, roll-pitch-yaw.
        type Motion = (Real, Real, Real, [Real; 3], [Real; 3]);
        let cases: [Motion; 4] = [
            (
                0.3,
                0.5,
                0.3453941465068914,
                [
                    -0.2842251320890713,
                    0.025941931156169273,
                    -0.2515754943802401,
                ],
                [-0.48148709891310215, 0.356545439434806, 2.2292632888289763],
            ),
            (
                0.3,
                0.5,
                0.3453941465068914,
                [-0.3584645229427724, 0.4407665161719614, 0.2969566760946851],
                [-2.825182377083615, 0.759693641229485, -0.13469761756118803],
            ),
            (
                0.1,
                0.8,
                0.551581437712882,
                [-0.3199920502452477, 0.20752675005932486, 0.2077313656386548],
                [-1.377391858266548, -0.9440602510532569, -2.269297156854417],
            ),
            (
                0.1,
                0.8,
                0.551581437712882,
                [0.1456472282638266, -0.1591439142299299, 0.48958432769908233],
                [
                    -0.49698887674296977,
                    0.6503918041101042,
                    -2.8543024076374577,
                ],
            ),
        ];
        for (tilt, mu, global, t, a) in cases {
            let iso = Iso3::from_parts(
                na::Translation3::new(t[0], t[1], t[2]),
                rpy(a[0], a[1], a[2]),
            );
            let moved: Vec<Contact> = crate::contact::sphere_contacts(5, 0.03, tilt, mu)
                .iter()
                .map(|c| c.moved(&iso))
                .collect();
            let ctx = GraspContext::new(iso.translation.vector, 0.03);
            let e = epsilon(&moved, &ctx, Norm::L1).0;
            assert!(
                (e - global).abs() <= 1e-9 * global,
                "tilt {tilt}: {e} vs {global}"
            );
        }
    }

    fn rotations_agree(cs: &[Contact]) {
        let mut rnd = lcg(5);
        let values: Vec<f64> = (0..40)
            .map(|_| {
                let iso = Iso3::from_parts(
                    na::Translation3::new(0.2, -0.1, 0.5),
                    rpy(6.0 * rnd() - 3.0, 3.0 * rnd() - 1.5, 6.0 * rnd() - 3.0),
                );
                let moved: Vec<Contact> = cs.iter().map(|c| c.moved(&iso)).collect();
                epsilon(
                    &moved,
                    &GraspContext::new(iso.translation.vector, 0.03),
                    Norm::L1,
                )
                .0
            })
            .collect();
        let best = values.iter().copied().fold(f64::INFINITY, f64::min);
        for v in &values {
            assert!((v - best) / best <= 1e-6, "{v} vs {best}");
        }
    }
}

#[cfg(test)]
mod search_tests {
    use super::*;
    use crate::contact::ContactModel;
    use crate::math::{rpy, Iso3, Point3, Vec3};

    /// A contact as `(point, normal, mu, soft-finger gamma)`.
    type Spec = ([f64; 3], [f64; 3], f64, Option<f64>);

    /// Contacts from their specs.
    fn contacts_of(spec: &[Spec]) -> Vec<Contact> {
        (spec.iter().enumerate())
            .map(|(i, (p, n, mu, gamma))| Contact {
                point: Vec3::from(*p),
                normal: Vec3::from(*n),
                mu: *mu,
                finger: i,
                model: gamma.map_or(ContactModel::Hard, |gamma| ContactModel::Soft { gamma }),
                gap: 0.0,
            })
            .collect()
    }

    /// The smallest support value a search unlike the library's finds: 100,000 random unit
    /// directions (their own generator), then from each of the best 100 a derivative-free
    /// pattern search on the sphere (64 random trial steps a round, the step halved when none
    /// improves, down to 1e-10 rad). Each value is a support value, an upper bound of epsilon.
    fn brute_minimum(ws: &[ContactWrenches], norm: Norm) -> Real {
        let mut rnd = sweep_tests::lcg(2024);
        let mut unit = |scale: Real| -> V6 {
            let mut u: V6 = std::array::from_fn(|_| scale * (2.0 * rnd() - 1.0));
            let l = dot(&u, &u).sqrt();
            u.iter_mut().for_each(|x| *x /= l);
            u
        };
        let mut samples: Vec<(Real, V6)> = (0..100_000)
            .map(|_| {
                let u = unit(1.0);
                (support(ws, &u, norm), u)
            })
            .collect();
        samples.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut best = Real::INFINITY;
        for &(mut h, mut u) in samples.iter().take(100) {
            let mut step = 0.05;
            while step > 1e-10 {
                let mut improved = false;
                for _ in 0..64 {
                    let d = unit(1.0);
                    let mut v: V6 = std::array::from_fn(|k| u[k] + step * d[k]);
                    let l = dot(&v, &v).sqrt();
                    v.iter_mut().for_each(|x| *x /= l);
                    let hv = support(ws, &v, norm);
                    if hv < h {
                        (h, u, improved) = (hv, v, true);
                    }
                }
                if !improved {
                    step *= 0.5;
                }
            }
            best = best.min(h);
        }
        best
    }

    /// Grasps where earlier searches missed the minimum: a five-contact grasp (two soft) whose
    /// Linf minimum the eta-steepest descent missed by 5.5% from 128 or 512 starts, and two
    /// whose L1 minima the search without kink cuts missed (by 4% and 0.65%). The search's
    /// value is a support value (the ray shot along its minimiser, an SOCP, reaches the same
    /// boundary) and agrees with the brute-force minimum of [`brute_minimum`]: the search is
    /// never above it by more than rounding, and the brute force comes within 0.1% of it (its
    /// pattern steps stall above the minimum where several pieces meet, 2e-6 relative on the
    /// Linf grasp and 8e-4 on the second L1 grasp).
    #[test]
    fn the_search_finds_the_minima_earlier_searches_missed() {
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        let linf = contacts_of(&[
            (
                [
                    -0.016253857522996382,
                    -0.022271761751068493,
                    -0.011822890683998406,
                ],
                [0.43196400627135306, 0.7704362631996855, 0.46886571812503763],
                0.3283548277518544,
                None,
            ),
            (
                [
                    -0.020115514790243264,
                    -0.007080934698670955,
                    -0.02110038929775141,
                ],
                [0.6636054507373736, 0.3815505298320911, 0.6434648389278916],
                0.3786278154325235,
                Some(0.05),
            ),
            (
                [
                    -0.029714169133326016,
                    -0.00402655096435264,
                    -0.0009246837554353394,
                ],
                [
                    0.9829889703322926,
                    0.12872709928071044,
                    -0.13100388588066114,
                ],
                0.7324855803857777,
                None,
            ),
            (
                [
                    -0.02096020094612279,
                    0.01992580632962537,
                    -0.007976980532282553,
                ],
                [0.7987883762685521, -0.5947867710604814, 0.09036496505668772],
                0.7400068381894321,
                None,
            ),
            (
                [
                    0.02364438387120404,
                    0.018457916163986145,
                    -0.0004984398001816793,
                ],
                [
                    -0.7708947955182983,
                    -0.6264898812147855,
                    0.11502887888823823,
                ],
                0.5272899681312655,
                Some(0.05),
            ),
        ]);
        let l1_a = contacts_of(&[
            (
                [
                    0.017290113512440548,
                    0.004351525489720098,
                    0.024127084379162705,
                ],
                [
                    -0.5927720133222403,
                    -0.10385144154543123,
                    -0.7986464914534049,
                ],
                0.7004807726681224,
                Some(0.05),
            ),
            (
                [
                    -0.01554125242472364,
                    -0.024633528694951126,
                    -0.007187401276263968,
                ],
                [0.5865857340027534, 0.6902247448221386, 0.4236826386573621],
                0.683253452763461,
                None,
            ),
            (
                [
                    -0.013998107985235408,
                    -0.008478878200603255,
                    -0.025142823972120233,
                ],
                [0.43515099128631485, 0.22682590664673133, 0.8713171769547677],
                0.301334923922789,
                None,
            ),
            (
                [
                    0.017182269804338176,
                    0.022702868326841368,
                    0.009452479786015502,
                ],
                [-0.5737189677614484, -0.7358546132367988, -0.359672815498836],
                0.7627486546448197,
                Some(0.05),
            ),
        ]);
        let l1_b = contacts_of(&[
            (
                [
                    0.005739108048566524,
                    0.006672254607584016,
                    0.028680021918723368,
                ],
                [
                    -0.024978009733992355,
                    -0.23625410125086826,
                    -0.9713702171015298,
                ],
                0.3086025058839414,
                Some(0.05),
            ),
            (
                [
                    -0.011076352390405327,
                    -0.02049733359449791,
                    -0.01889904053753601,
                ],
                [0.5151293006489239, 0.6129199726010122, 0.5991418119274642],
                0.4765626154708679,
                None,
            ),
            (
                [
                    0.02724819982856891,
                    0.010123337838250604,
                    -0.00741981381943111,
                ],
                [
                    -0.9110882113319372,
                    -0.23961544020392725,
                    0.3354142393933947,
                ],
                0.4293509393852718,
                None,
            ),
            (
                [
                    -0.004064557652235894,
                    0.028664167202881265,
                    -0.007864152189328275,
                ],
                [
                    0.25532892665805124,
                    -0.9644018216006134,
                    0.06882053258342345,
                ],
                0.5974276692277458,
                None,
            ),
        ]);
        for (cs, norm) in [(linf, Norm::Linf), (l1_a, Norm::L1), (l1_b, Norm::L1)] {
            let (e, u) = epsilon(&cs, &ctx, norm);
            let ws: Vec<ContactWrenches> = cs.iter().map(|c| contact_wrenches(c, &ctx)).collect();
            let brute = brute_minimum(&ws, norm);
            assert!(
                e <= brute * (1.0 + 1e-9),
                "{norm:?}: search {e} above brute force {brute}"
            );
            assert!(
                brute <= e * (1.0 + 1e-3),
                "{norm:?}: brute force {brute} against {e}"
            );
            let r = ray_length(&cs, &ctx, &u, norm).unwrap();
            assert!((r - e).abs() < 1e-6 * e, "{norm:?}: ray {r} vs {e}");
        }
    }

    /// A grasp whose wrench space's boundary passes through the origin (three contacts whose
    /// cones leave a wrench direction unresisted): descents approach zero without reaching
    /// it; the metric says it is not force closure, with the value 0.
    #[test]
    fn a_boundary_through_the_origin_is_not_force_closure() {
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        let cs = contacts_of(&[
            (
                [
                    0.014431649264342875,
                    -0.012011189184089416,
                    0.02339783823123421,
                ],
                [-0.6229169354280844, 0.2735125140731621, -0.732915681509314],
                0.7335390721527842,
                None,
            ),
            (
                [
                    -0.02421237001890017,
                    -0.012293550654889301,
                    -0.012752636996462145,
                ],
                [0.8035229855434941, 0.31243171038107254, 0.5066924491756585],
                0.5121210798378528,
                None,
            ),
            (
                [
                    -0.012184585316302612,
                    -0.019698099860068947,
                    0.019066219934021907,
                ],
                [0.3105487189034338, 0.7975388968853845, -0.5171955153926611],
                0.47889555906966275,
                None,
            ),
        ]);
        let v = Epsilon(Norm::L1).evaluate(&cs, &ctx);
        assert_eq!(v.status, Status::NotForceClosure);
        assert_eq!(v.value, Some(0.0));
    }

    /// Random grasps: k contacts on a sphere, jittered normals, mixed friction and models.
    fn grasps() -> Vec<Vec<ContactWrenches>> {
        let mut rnd = super::sweep_tests::lcg(11);
        let mut out = Vec::new();
        for g in 0..40 {
            let k = 3 + g % 3;
            let mu = 0.3 + 0.7 * rnd();
            let cs = crate::contact::sphere_contacts(k, 0.03, 0.6 * rnd() - 0.3, mu);
            let iso = Iso3::from_parts(
                nalgebra::Translation3::new(0.0, 0.0, 0.0),
                rpy(6.0 * rnd() - 3.0, 3.0 * rnd() - 1.5, 6.0 * rnd() - 3.0),
            );
            let soft = g % 4 == 3;
            let cs: Vec<Contact> = cs
                .iter()
                .map(|c| {
                    let jit = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 0.4;
                    Contact {
                        point: iso.transform_point(&Point3::from(c.point)).coords,
                        normal: (iso.rotation * c.normal + jit).normalize(),
                        model: if soft {
                            ContactModel::Soft { gamma: 0.02 }
                        } else {
                            c.model
                        },
                        ..*c
                    }
                })
                .collect();
            let ctx = GraspContext::new(Vec3::zeros(), 0.03);
            out.push(cs.iter().map(|c| contact_wrenches(c, &ctx)).collect());
        }
        out
    }

    /// The default search against one with twice the samples and descents, 6 times the steps
    /// and 1.5 times the polishes, on random grasps: within 1e-6 relative.
    #[test]
    fn default_search_matches_a_much_larger_one() {
        let gs = grasps();
        let reference = Search {
            samples: 8192,
            descents: 256,
            steps: 60,
            polishes: 24,
            spread: 0.0,
        };
        for norm in [Norm::L1, Norm::Linf] {
            for w in gs.iter().take(16) {
                let r = search(w, norm, &reference).0;
                let v = search(w, norm, &Search::for_norm(norm)).0;
                assert!(
                    v >= r * (1.0 - 1e-9) - 1e-12,
                    "{norm:?}: {v} below the reference {r}"
                );
                assert!(v - r <= 1e-6 * r.abs(), "{norm:?}: {v} vs reference {r}");
            }
        }
    }

    /// Every value the search returns, by whichever path (Newton's method, a pair direction,
    /// or the convex-concave rounds that stop when a round no longer lowers the value), is a
    /// local minimum to 1e-9: the procedure run to convergence from it does not improve it.
    #[test]
    fn every_result_is_a_local_minimum_of_the_convex_concave_procedure() {
        for norm in [Norm::L1, Norm::Linf] {
            for w in grasps().iter().take(24) {
                let (e, u) = search(w, norm, &Search::for_norm(norm));
                if e <= 0.0 {
                    continue;
                }
                let (again, _) = polish(w, u, e, norm);
                assert!(again >= e * (1.0 - 1e-9), "{norm:?}: {again} below {e}");
            }
        }
    }

    /// From a descent's end the Newton polish (when a structure converges, most of the time)
    /// reaches a local minimum: the convex-concave procedure (a descent method, one Clarabel
    /// SOCP per step) started there does not improve it.
    #[test]
    fn newton_polish_reaches_a_local_minimum_on_the_boundary() {
        let gs = grasps();
        let dirs = super::super::ball_directions(256);
        let mut checked = 0;
        for norm in [Norm::L1, Norm::Linf] {
            for w in gs.iter().take(10) {
                let start = dirs
                    .iter()
                    .min_by(|a, b| support(w, a, norm).total_cmp(&support(w, b, norm)))
                    .unwrap();
                let (h, u) = refine(w, *start, norm, DESCENT_STEPS);
                if h <= 0.0 {
                    continue;
                }
                let Some((e, v)) = exact(w, &u, h, norm) else {
                    continue;
                };
                assert!(e <= h * (1.0 + 1e-12));
                let (again, _) = polish(w, v, e, norm);
                assert!(again >= e * (1.0 - 1e-9), "{norm:?}: {again} below {e}");
                checked += 1;
            }
        }
        assert!(checked >= 10, "only {checked} of 20 polished by Newton");
    }
}

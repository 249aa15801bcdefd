//! Local descents of the support function on the unit sphere of wrench directions.
//!
//! - [`refine`]: an eta-steepest descent. The direction is minus the min-norm element
//!   ([`min_norm_point`], Wolfe's algorithm) of the projected gradients of the pieces within
//!   `eta` of the value (a piece's gradient is its support point `G_i f*`); a failed line
//!   search widens `eta`, a vanishing direction narrows it. It serves more than
//!   [`MODEL_CAP`] contacts and the polish's stalled ends.
//! - [`refine_model_linf`]: a proximal cutting-plane model of the Linf support function,
//!   `sum_i max(0, h_i + g_i . d) + rho/2 |d|^2` over the sphere's tangent space, whose dual is
//!   a quadratic programme on the box `[0, 1]^k` (projected coordinate descent).
//! - The parts the L1 model descent ([`super::bundle`]) shares: the pieces' values, projected
//!   gradients and Gram matrix ([`model_pieces`]), a cut's row ([`set_cut`]), the primal step
//!   of a dual solution ([`model_direction`]) and the step's line search ([`model_step`]).
//!
//! Directions are unit 6-vectors `u`; a step `d` is in the tangent space at `u` and the next
//! direction is `(u + t d) / |u + t d|`.

// Fixed-size 6-vector arithmetic reads best with indices.
#![allow(clippy::needless_range_loop)]

use super::params::SearchParams;
use super::qp::{min_norm_point, MODEL_CAP};
use super::support::{dot, piece, support, Norm, V6};
use crate::math::Real;
use crate::quality::ContactWrenches;

pub(super) fn normalise(u: &mut V6) -> Real {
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

/// The buffers of [`refine`], reused from one call to the next.
#[derive(Debug, Default)]
pub(super) struct Buffers {
    cands: Vec<V6>,
    pieces: Vec<(Real, V6)>,
}

/// Local minimisation of the support function on the sphere from `u`; returns (value, u).
/// An eta-steepest descent: the direction is minus the min-norm element of the projected
/// gradients of the pieces within `eta` of the value; a failed line search widens `eta` (a
/// safer direction), a vanishing direction narrows it, until `eta` is below 1e-11 of the value.
pub(super) fn refine(
    ws: &[ContactWrenches],
    mut u: V6,
    norm: Norm,
    steps: usize,
    b: &mut Buffers,
) -> (Real, V6) {
    let mut h = support(ws, &u, norm);
    let scale = ws
        .iter()
        .map(|w| dot(&w.normal, &w.normal).sqrt())
        .fold(1e-300, Real::max);
    let mut eta = 0.05 * h.max(1e-300);
    let mut step: Real = 0.05;
    let Buffers { cands, pieces } = b;
    for _ in 0..steps {
        if h <= 0.0 {
            break;
        }
        candidates(ws, &u, norm, eta, cands, pieces);
        let d = min_norm_point(cands);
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

/// The pieces of a model descent at `u`: values, gradients projected on the sphere's tangent
/// space, and their Gram matrix (the first `ws.len()` of each).
pub(super) fn model_pieces(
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

/// Row `r` of a model descent's pieces for the cut of support point `s` at `u`: its value
/// `s . u`, its gradient projected on the tangent space, and its Gram entries with rows
/// `0..=r`.
pub(super) fn set_cut(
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
pub(super) fn model_direction(gs: &[V6], lam: &[Real], rho: Real) -> V6 {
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

/// A model descent's step from `(u, h)` along `d`, the model predicting `predicted`: the step,
/// then halves of it, accepted where the value falls by a tenth of the prediction (`rho`
/// halves after a full step); else the last point tried.
pub(super) fn model_step(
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

/// [`super::bundle::refine_model`] for the Linf norm: the model `sum_i max(0, h_i + g_i . d) + rho/2 |d|^2`,
/// whose dual is a quadratic programme on the box `[0, 1]^k` (projected coordinate descent).
pub(super) fn refine_model_linf(
    ws: &[ContactWrenches],
    mut u: V6,
    p: &SearchParams,
    b: &mut Buffers,
) -> (Real, V6) {
    let k = ws.len();
    if k > MODEL_CAP {
        return refine(ws, u, Norm::Linf, p.steps, b);
    }
    let mut hs = [0.0; MODEL_CAP];
    let mut gs = [[0.0; 6]; MODEL_CAP];
    let mut q = [[0.0; MODEL_CAP]; MODEL_CAP];
    let mut lam = [0.0; MODEL_CAP];
    let mut rho: Real = 0.0;
    let mut h = support(ws, &u, Norm::Linf);
    'steps: for _ in 0..p.steps {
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
            if predicted <= p.model_stop * h {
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

//! The multi-start search that drives the parts: sample the support function on a fixed
//! direction set, descend from the best samples that lie apart, and polish the distinct local
//! minima exactly; the smallest polished value is epsilon (see the module docs of
//! [`super`] for the method and its limits).

use super::bundle::{escape, refine_model, End};
use super::descent::{self, refine, refine_model_linf};
use super::directions::{directions, pair_directions, smallest, spread_starts};
use super::params::SearchParams;
use super::polish::{self, exact, exact_from, polish_steps};
use super::support::{dot, support, support_blocks, Norm, V6};
use crate::math::Real;
use crate::quality::ContactWrenches;

/// The buffers of a search, reused from one evaluation to the next (so that one allocates
/// nothing once they have grown, but where Clarabel runs: the convex-concave procedure of a
/// polish that Newton's method could not finish, and the eigen-decomposition at a saddle).
#[derive(Debug, Default)]
pub(super) struct Workspace {
    /// The contacts' unit wrenches (filled by the caller).
    pub(super) wrenches: Vec<ContactWrenches>,
    values: Vec<Real>,
    sample: Vec<Real>,
    scored: Vec<(Real, usize)>,
    chosen: Vec<(Real, usize)>,
    /// The descents' ends and their positions in the order of their starts.
    ends: Vec<(Real, V6, End, usize)>,
    near: Vec<(Real, V6)>,
    pair_dirs: Vec<V6>,
    pairs: Vec<(Real, V6)>,
    polished: Vec<Real>,
    minima: Vec<(Real, V6)>,
    known: Vec<(Real, V6)>,
    descent: descent::Buffers,
    polish: polish::Buffers,
}

/// This thread's workspace for `f` (a fresh one should `f` call back into the search).
pub(super) fn with_workspace<R>(f: impl FnOnce(&mut Workspace) -> R) -> R {
    thread_local! {
        static WORKSPACE: std::cell::RefCell<Workspace> = std::cell::RefCell::default();
    }
    WORKSPACE.with(|w| match w.try_borrow_mut() {
        Ok(mut w) => f(&mut w),
        Err(_) => f(&mut Workspace::default()),
    })
}

/// `min_{|u| = 1} h(u)` and its minimiser for the unit wrenches `ws`: 0 (and a direction
/// where the support function is at most 0) when the origin is not inside the wrench space.
#[cfg(test)]
pub(super) fn search(ws: &[ContactWrenches], norm: Norm, p: &SearchParams) -> (Real, V6) {
    with_workspace(|w| search_in(ws, norm, p, w))
}

/// [`search`] in the buffers of `w` (its `wrenches` unused).
pub(super) fn search_in(
    ws: &[ContactWrenches],
    norm: Norm,
    p: &SearchParams,
    w: &mut Workspace,
) -> (Real, V6) {
    let set = directions(p.samples);
    let dirs = &set.dirs[..];
    // Filled by appending (not zeroed first: 32 KiB).
    w.values.clear();
    support_blocks(ws, &set.blocks, norm, &mut w.values);
    let values = &w.values[..dirs.len()];
    let head = if p.spread > 0.0 {
        p.descents * 4
    } else {
        p.descents
    };
    smallest(values, head, &mut w.sample, &mut w.scored);
    if w.scored[0].0 <= 0.0 {
        return (0.0, dirs[w.scored[0].1]);
    }
    let starts = if p.spread > 0.0 {
        let pool = p.descents * p.spread_pool;
        let scored = (&mut w.scored, &mut w.sample);
        spread_starts(
            scored,
            (values, dirs),
            (p.descents, p.spread, pool),
            &mut w.chosen,
        );
        &w.chosen
    } else {
        &w.scored
    };
    // In order of their starts' values; an L1 descent that comes into the basin of an end
    // already near its minimum stops there.
    let (ends, near) = (&mut w.ends, &mut w.near);
    ends.clear();
    near.clear();
    for &(_, i) in starts.iter().take(p.descents) {
        let end = match norm {
            Norm::L1 => refine_model(ws, dirs[i], p, near, &mut w.descent),
            Norm::Linf => {
                let (h, u) = refine_model_linf(ws, dirs[i], p, &mut w.descent);
                (h, u, End::Stopped)
            }
        };
        if end.2 == End::Near {
            near.push((end.0, end.1));
        }
        ends.push((end.0, end.1, end.2, ends.len()));
    }
    // By value, ties in the order of their starts (a stable sort, without its buffer).
    ends.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.3.cmp(&b.3)));
    // The directions orthogonal to two contacts' whole cones (two point contacts cannot
    // resist the moment about the line through them): there the face holds both cone
    // sections, a frequent minimum (of the Linf norm above all) where the stationarity
    // equations have dependent rows and Newton's method cannot converge. Each is an exact
    // support value.
    pair_directions(ws, &mut w.pair_dirs);
    w.pairs.clear();
    (w.pairs).extend(w.pair_dirs.iter().map(|u| (support(ws, u, norm), *u)));
    let mut best = (Real::INFINITY, [0.0; 6]);
    for &(h, u) in &w.pairs {
        if h < best.0 {
            best = (h, u);
        }
    }
    let best = polish_ends(ws, (norm, p), w, best);
    // Descents toward a boundary through the origin approach zero without reaching it: a
    // radius within rounding of zero (relative to the wrenches of unit normal forces) is zero.
    let scale = (ws.iter())
        .map(|w| dot(&w.normal, &w.normal).sqrt())
        .fold(0.0, Real::max);
    if best.0 <= p.zero_radius * scale {
        return (0.0, best.1);
    }
    best
}

/// The descents' ends (`w.ends`, in order of value) polished, the distinct basins once each,
/// up to `p.polishes` of them; the lowest value (and `best`, the pair directions' lowest,
/// where lower).
fn polish_ends(
    ws: &[ContactWrenches],
    (norm, p): (Norm, &SearchParams),
    w: &mut Workspace,
    mut best: (Real, V6),
) -> (Real, V6) {
    let Workspace {
        ends,
        near,
        pairs,
        polished,
        minima,
        known,
        descent,
        polish,
        ..
    } = w;
    polished.clear();
    // The polished minima (value, direction).
    minima.clear();
    for &(h, u, end, _) in ends.iter() {
        // A converged model descent ended at its basin's minimum (within far less than
        // `converged_margin`): one well above the best value so far cannot hold the global
        // one; one that joined such an end's basin is polished with it. A first-order
        // stationary end that is not known to be a minimum (at a kink or on a saddle) well
        // above the best leads into basins other descents hold.
        let stationary = matches!(end, End::Near | End::Stationary | End::Saddle(_));
        if end == End::Joined || (stationary && h > best.0 * (1.0 + p.converged_margin)) {
            continue;
        }
        if polished.len() >= p.polishes || h <= 0.0 {
            if h <= 0.0 {
                best = (0.0, u);
            }
            break;
        }
        // Skip starts that descended to an already polished minimum, or ended within
        // `same_basin` of one and no lower: polishing them again finds that minimum again,
        // and the polish is better spent on another basin.
        if polished.iter().any(|q| (q - h).abs() <= 1e-9 * h)
            || (minima.iter()).any(|(e, v)| h >= *e && dot(v, &u) >= p.same_basin.cos())
        {
            continue;
        }
        // A saddle is left along its valley's most negative curvature, on both sides, by
        // model descents: where both join known basins no lower, it leads nowhere new; else
        // the lower new end is polished in its place.
        let (h, u, end) = match end {
            End::Saddle(d) => {
                known.clear();
                known.extend(near.iter().chain(minima.iter()).copied());
                match escape(ws, (&u, h), &d, p, known, descent) {
                    Some(e) => e,
                    None => continue,
                }
            }
            _ => (h, u, end),
        };
        polished.push(h);
        let bufs = (&mut *descent, &mut *polish);
        let (e, v) = polish_end(ws, (norm, p), pairs, (h, u), end == End::Near, bufs);
        minima.push((e, v));
        if e < best.0 {
            best = (e, v);
        }
    }
    best
}

/// One descent's end `(h, u)` polished: Newton's method (for a `converged` model descent,
/// the first structure that converges); failing that, a pair direction near it and no
/// higher (the face the descent was heading for); only then more descent steps and rounds of
/// convex-concave steps (big ones, far away) that bring it near enough for either, the
/// procedure run on until a round no longer lowers the value where these never succeed.
fn polish_end(
    ws: &[ContactWrenches],
    (norm, p): (Norm, &SearchParams),
    pairs: &[(Real, V6)],
    (h, u): (Real, V6),
    converged: bool,
    (descent, polish): (&mut descent::Buffers, &mut polish::Buffers),
) -> (Real, V6) {
    let near_pair = |u: &V6, h: Real| {
        (pairs.iter())
            .filter(|(hp, v)| *hp <= h * (1.0 + 1e-12) && dot(v, u) > 0.9)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .copied()
    };
    if converged {
        if let Some(r) = exact_from(ws, &u, h, norm, true, polish) {
            return r;
        }
    }
    let mut exact_or_pair =
        |u: &V6, h: Real| exact(ws, u, h, norm, polish).or_else(|| near_pair(u, h));
    if let Some(r) = exact_or_pair(&u, h) {
        return r;
    }
    // `refine` only takes steps that lower the value: never above `h`.
    let (mut h2, mut u2) = refine(ws, u, norm, p.more_steps, descent);
    if let Some(r) = exact_or_pair(&u2, h2) {
        return r;
    }
    for round in 0..p.ccp_rounds {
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
}

//! The active structures Newton's method is tried on near a descent's end ([`super::newton`]):
//! which pieces are in the equations, and which sit at their cone's kink.

use super::support::{dot, piece_value, support, Norm, V6};
use crate::math::Real;
use crate::quality::ContactWrenches;

/// What a contact is in the guessed active structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Role {
    /// Below the value (L1) or negative (Linf): not in the equations.
    Inactive,
    /// An equation `h_j = t` (L1) or `h_j = 0` (Linf) with a multiplier.
    Equal,
    /// Linf only: a positive piece, summed into the objective with weight 1.
    Positive,
}

/// A contact's role and kinks.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Structure {
    pub role: Role,
    pub tan_kink: bool,
    pub tor_kink: bool,
}

/// The thresholds `kappa` below which an active piece's tangential (torsional) part, relative
/// to the value, is put at its kink. Without `0` (at a kink only where the part vanishes):
/// those structures differ from the `1e-3` ones only in pieces very near their kink treated
/// as smooth, where Newton's method meets curvatures of `mu / |a_t|` and fails; over 300
/// random grasps (3-6 contacts, hard and soft) and the `eps_misses` motions no value changes
/// without them.
const KINK_THRESHOLDS: [Real; 3] = [1e-3, 3e-2, 0.15];

/// Whether two structures are the same.
pub(crate) fn same(a: &[Structure], b: &[Structure]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| x.role == y.role && x.tan_kink == y.tan_kink && x.tor_kink == y.tor_kink)
}

/// The buffers of [`structures_near`], reused from one call to the next.
#[derive(Debug, Default)]
pub(super) struct Buffers {
    /// The structures, `ws.len()` entries each, one after the other.
    pub(super) structures: Vec<Structure>,
    vals: Vec<Real>,
    tan: Vec<Real>,
    tor: Vec<Real>,
    order: Vec<usize>,
    /// The role sets, `ws.len()` entries each.
    roles: Vec<Role>,
}

/// The structures plausible near `u` into `b.structures` (`ws.len()` entries each; their
/// count returned): for L1 the top `m` pieces by value active (`m = 1..=k`), for Linf the
/// pieces above `-eta h` active and those within `eta h` of zero at their kink (a few
/// `eta`); and in each, the active pieces whose tangential (torsional) part is below
/// `kappa h` at a kink, for a few `kappa`.
pub(crate) fn structures_near(
    ws: &[ContactWrenches],
    u: &V6,
    norm: Norm,
    b: &mut Buffers,
) -> usize {
    let k = ws.len();
    let h = support(ws, u, norm);
    let scale = h.abs().max(1e-300);
    let Buffers {
        structures,
        vals,
        tan,
        tor,
        order,
        roles,
    } = b;
    vals.clear();
    vals.extend(ws.iter().map(|w| piece_value(w, u)));
    tan.clear();
    tan.extend((ws.iter()).map(|w| w.mu * dot(u, &w.tangent[0]).hypot(dot(u, &w.tangent[1]))));
    tor.clear();
    tor.extend(ws.iter().map(|w| {
        if w.soft {
            w.gamma * dot(u, &w.torsion).abs()
        } else {
            Real::INFINITY
        }
    }));
    roles.clear();
    match norm {
        Norm::L1 => {
            order.clear();
            order.extend(0..k);
            order.sort_by(|&a, &b| vals[b].total_cmp(&vals[a]));
            // The pieces that are all but equal to the value first (a converged descent's
            // active set), then every other count of the highest.
            let equal = vals
                .iter()
                .filter(|&&v| v >= h - 1e-4 * scale)
                .count()
                .max(1);
            let counts = std::iter::once(equal).chain((1..=k).filter(|&m| m != equal));
            for m in counts {
                let start = roles.len();
                roles.resize(start + k, Role::Inactive);
                for &j in &order[..m] {
                    roles[start + j] = Role::Equal;
                }
            }
        }
        Norm::Linf => {
            for eta in [1e-6, 1e-3, 1e-2, 3e-2, 0.1] {
                roles.extend(vals.iter().map(|&v| {
                    if v > eta * scale {
                        Role::Positive
                    } else if v >= -eta * scale {
                        Role::Equal
                    } else {
                        Role::Inactive
                    }
                }));
            }
        }
    }
    structures.clear();
    let mut count = 0;
    for r in roles.chunks(k.max(1)) {
        for kappa in KINK_THRESHOLDS {
            let start = structures.len();
            structures.extend(r.iter().enumerate().map(|(j, &role)| Structure {
                role,
                tan_kink: role != Role::Inactive && tan[j] <= kappa * scale,
                tor_kink: role != Role::Inactive && ws[j].soft && tor[j] <= kappa * scale,
            }));
            // Newton's method would at best find a saddle there.
            if norm == Norm::L1 && !can_be_minimum(ws, &structures[start..]) {
                structures.truncate(start);
                continue;
            }
            count += 1;
        }
    }
    count
}

/// Whether an L1 structure can hold a local minimum. With `s` smooth hard pieces active and
/// none at a kink, the directions along which they stay equal to first order (`g_j . d = 0`
/// at a stationary point) span at least `6 - s` dimensions, on which the Lagrangian's
/// curvature `sum_j lambda_j mu_j / |a_t,j| q_j q_j^T - h I` must be positive semi-definite;
/// the sum has rank at most `s`, so for `s < 3` the two subspaces meet in some `d` where the
/// curvature is `-h |d|^2 < 0`: a saddle, not a minimum. (Skipping these structures changes
/// no value over the `eps_misses` motions.)
pub(super) fn can_be_minimum(ws: &[ContactWrenches], st: &[Structure]) -> bool {
    let mut active = 0;
    for (w, s) in ws.iter().zip(st) {
        if s.role == Role::Inactive {
            continue;
        }
        if w.soft || s.tan_kink || s.tor_kink {
            return true;
        }
        active += 1;
    }
    active >= 3
}

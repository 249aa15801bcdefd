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
/// and 6% of the instructions go.
const KINK_THRESHOLDS: [Real; 3] = [1e-3, 3e-2, 0.15];

/// Whether two structures are the same.
pub(crate) fn same(a: &[Structure], b: &[Structure]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| x.role == y.role && x.tan_kink == y.tan_kink && x.tor_kink == y.tor_kink)
}

/// The structures plausible near `u`: for L1 the top `m` pieces by value active
/// (`m = 1..=k`), for Linf the pieces above `-eta h` active and those within `eta h` of zero
/// at their kink (a few `eta`); and in each, the active pieces whose tangential
/// (torsional) part is below `kappa h` at a kink, for a few `kappa`.
pub(crate) fn structures_near(ws: &[ContactWrenches], u: &V6, norm: Norm) -> Vec<Vec<Structure>> {
    let h = support(ws, u, norm);
    let scale = h.abs().max(1e-300);
    let vals: Vec<Real> = ws.iter().map(|w| piece_value(w, u)).collect();
    let tan: Vec<Real> = ws
        .iter()
        .map(|w| w.mu * dot(u, &w.tangent[0]).hypot(dot(u, &w.tangent[1])))
        .collect();
    let tor: Vec<Real> = ws
        .iter()
        .map(|w| {
            if w.soft {
                w.gamma * dot(u, &w.torsion).abs()
            } else {
                Real::INFINITY
            }
        })
        .collect();
    let mut roles: Vec<Vec<Role>> = Vec::new();
    match norm {
        Norm::L1 => {
            let mut order: Vec<usize> = (0..ws.len()).collect();
            order.sort_by(|&a, &b| vals[b].total_cmp(&vals[a]));
            // The pieces that are all but equal to the value first (a converged descent's
            // active set), then every other count of the highest.
            let equal = vals
                .iter()
                .filter(|&&v| v >= h - 1e-4 * scale)
                .count()
                .max(1);
            let counts = std::iter::once(equal).chain((1..=ws.len()).filter(|&m| m != equal));
            for m in counts {
                let mut r = vec![Role::Inactive; ws.len()];
                for &j in &order[..m] {
                    r[j] = Role::Equal;
                }
                roles.push(r);
            }
        }
        Norm::Linf => {
            for eta in [1e-6, 1e-3, 1e-2, 3e-2, 0.1] {
                roles.push(
                    vals.iter()
                        .map(|&v| {
                            if v > eta * scale {
                                Role::Positive
                            } else if v >= -eta * scale {
                                Role::Equal
                            } else {
                                Role::Inactive
                            }
                        })
                        .collect(),
                );
            }
        }
    }
    let mut out = Vec::new();
    for r in roles {
        for kappa in KINK_THRESHOLDS {
            let st: Vec<Structure> = r
                .iter()
                .enumerate()
                .map(|(j, &role)| Structure {
                    role,
                    tan_kink: role != Role::Inactive && tan[j] <= kappa * scale,
                    tor_kink: role != Role::Inactive && ws[j].soft && tor[j] <= kappa * scale,
                })
                .collect();
            // Newton's method would at best find a saddle there.
            if norm == Norm::L1 && !can_be_minimum(ws, &st) {
                continue;
            }
            out.push(st);
        }
    }
    out
}

/// Whether an L1 structure can hold a local minimum. With `s` smooth hard pieces active and
/// none at a kink, the directions along which they stay equal to first order (`g_j . d = 0`
/// at a stationary point) span at least `6 - s` dimensions, on which the Lagrangian's
/// curvature `sum_j lambda_j mu_j / |a_t,j| q_j q_j^T - h I` must be positive semi-definite;
/// the sum has rank at most `s`, so for `s < 3` the two subspaces meet in some `d` where the
/// curvature is `-h |d|^2 < 0`: a saddle, not a minimum. (Skipping these structures changes
/// no value over the `eps_misses` motions and saves 5% of the instructions.)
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

//! The support function of the grasp wrench space, the quantity the epsilon search minimises
//! over unit wrench directions `u`.
//!
//! Contact `i`'s piece is `h_i(u) = a_n + mu |a_t| (+ gamma |a_tau|)`, with `a` the
//! projections of `u` on its unit wrenches ([`piece_value`]; [`piece`] with its gradient);
//! `W_L1`'s support is `max(0, max_i h_i(u))` and `W_Linf`'s `sum_i max(0, h_i(u))`
//! ([`support`]). [`support_blocks`] evaluates [`LANES`] directions at once (AVX2 where the
//! processor has it, the portable loop's bits either way).

// Fixed-size 6-vector arithmetic reads best with indices.
#![allow(clippy::needless_range_loop)]

use crate::math::Real;
use crate::quality::ContactWrenches;

pub(super) type V6 = [Real; 6];

pub(super) fn dot(a: &V6, b: &V6) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The norm used for the ball: L1 (sum of normal forces) or Linf (each normal force).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Norm {
    /// `sum f_n <= 1`.
    L1,
    /// `f_n <= 1` each.
    Linf,
}

/// One contact's support value and gradient (support point) at `u`.
pub(super) fn piece(w: &ContactWrenches, u: &V6) -> (Real, V6) {
    let an = dot(u, &w.normal);
    let a1 = dot(u, &w.tangent[0]);
    let a2 = dot(u, &w.tangent[1]);
    let at = (a1 * a1 + a2 * a2).sqrt();
    let mut h = an + w.mu * at;
    let mut g = w.normal;
    if at > 1e-300 {
        let (c1, c2) = (w.mu * a1 / at, w.mu * a2 / at);
        for k in 0..6 {
            g[k] += c1 * w.tangent[0][k] + c2 * w.tangent[1][k];
        }
    }
    if w.soft {
        let ar = dot(u, &w.torsion);
        h += w.gamma * ar.abs();
        let s = if ar >= 0.0 { 1.0 } else { -1.0 };
        for k in 0..6 {
            g[k] += w.gamma * s * w.torsion[k];
        }
    }
    (h, g)
}

/// [`piece`]'s value alone (the same operations, so the same bits), for the many support
/// evaluations that need no gradient (sampling, line searches).
#[inline]
pub(super) fn piece_value(w: &ContactWrenches, u: &V6) -> Real {
    let an = dot(u, &w.normal);
    let a1 = dot(u, &w.tangent[0]);
    let a2 = dot(u, &w.tangent[1]);
    let h = an + w.mu * (a1 * a1 + a2 * a2).sqrt();
    if w.soft {
        h + w.gamma * dot(u, &w.torsion).abs()
    } else {
        h
    }
}

/// The larger of `a` and `b` (`a` where they are equal or `b` is NaN): `Real::max` without
/// its handling of a NaN `a` (the values compared here never are), for the maxima of the
/// support functions (the NaN-aware maximum was 8% of an L1 evaluation's samples).
#[inline(always)]
pub(super) fn larger(a: Real, b: Real) -> Real {
    if b > a {
        b
    } else {
        a
    }
}

/// The support function of `W` at `u`.
pub fn support(ws: &[ContactWrenches], u: &V6, norm: Norm) -> Real {
    // Compiled for each small number of contacts (the same operations).
    match ws.len() {
        3 => support_body(&ws[..3], u, norm),
        4 => support_body(&ws[..4], u, norm),
        5 => support_body(&ws[..5], u, norm),
        6 => support_body(&ws[..6], u, norm),
        _ => support_body(ws, u, norm),
    }
}

/// [`support`]'s body, inlined into each of its sizes.
#[inline(always)]
pub(super) fn support_body(ws: &[ContactWrenches], u: &V6, norm: Norm) -> Real {
    match norm {
        Norm::L1 => ws.iter().map(|w| piece_value(w, u)).fold(0.0, larger),
        Norm::Linf => ws.iter().map(|w| piece_value(w, u).max(0.0)).sum(),
    }
}

/// Directions sampled at once, in lanes.
pub(super) const LANES: usize = 8;

/// [`LANES`] directions, coordinate by coordinate.
pub(super) type Block = [[Real; LANES]; 6];

/// [`support`] at the [`LANES`] directions of a block, in lanes the compiler vectorises: each
/// lane does [`piece_value`]'s operations in its order (no fused multiply-adds), so the values
/// are the same bits.
#[inline(always)]
pub(super) fn support_block(ws: &[ContactWrenches], c: &Block, norm: Norm) -> [Real; LANES] {
    // `dot`'s sum, from its first product (adding it to `Sum`'s -0.0 changes no bit).
    let dot_lanes = |v: &V6| -> [Real; LANES] {
        let mut s: [Real; LANES] = std::array::from_fn(|l| c[0][l] * v[0]);
        for k in 1..6 {
            for l in 0..LANES {
                s[l] += c[k][l] * v[k];
            }
        }
        s
    };
    let mut h: [Real; LANES] = [if norm == Norm::L1 { 0.0 } else { -0.0 }; LANES];
    for w in ws {
        let (an, a1, a2) = (
            dot_lanes(&w.normal),
            dot_lanes(&w.tangent[0]),
            dot_lanes(&w.tangent[1]),
        );
        let mut v: [Real; LANES] =
            std::array::from_fn(|l| an[l] + w.mu * (a1[l] * a1[l] + a2[l] * a2[l]).sqrt());
        if w.soft {
            let ar = dot_lanes(&w.torsion);
            for l in 0..LANES {
                v[l] += w.gamma * ar[l].abs();
            }
        }
        for l in 0..LANES {
            h[l] = match norm {
                Norm::L1 => larger(h[l], v[l]),
                Norm::Linf => h[l] + v[l].max(0.0),
            };
        }
    }
    h
}

/// [`support_block`] over `blocks`, appended to `out` (`LANES` values per block).
#[inline(always)]
pub(super) fn support_blocks_body(
    ws: &[ContactWrenches],
    blocks: &[Block],
    norm: Norm,
    out: &mut Vec<Real>,
) {
    for c in blocks {
        out.extend_from_slice(&support_block(ws, c, norm));
    }
}

#[cfg(target_arch = "x86_64")]
mod wide {
    use super::*;
    /// [`support_blocks_body`] in 512-bit registers.
    #[target_feature(enable = "avx512f")]
    pub(super) fn avx512(
        ws: &[ContactWrenches],
        blocks: &[Block],
        norm: Norm,
        out: &mut Vec<Real>,
    ) {
        support_blocks_body(ws, blocks, norm, out);
    }
    /// [`support_blocks_body`] in 256-bit registers.
    #[target_feature(enable = "avx2")]
    pub(super) fn avx2(ws: &[ContactWrenches], blocks: &[Block], norm: Norm, out: &mut Vec<Real>) {
        support_blocks_body(ws, blocks, norm, out);
    }
}

/// [`support`] at every direction of `blocks` (`LANES` values per block appended to `out`), in the
/// widest registers the processor has; the same bits whatever they are.
pub(super) fn support_blocks(
    ws: &[ContactWrenches],
    blocks: &[Block],
    norm: Norm,
    out: &mut Vec<Real>,
) {
    #[cfg(target_arch = "x86_64")]
    {
        use crate::math::{simd, Simd};
        if simd() == Simd::Avx512 {
            // SAFETY: the processor has AVX-512F (`simd` checked it).
            return unsafe { wide::avx512(ws, blocks, norm, out) };
        }
        if simd() == Simd::Avx2 {
            // SAFETY: the processor has AVX2 (`simd` checked it).
            return unsafe { wide::avx2(ws, blocks, norm, out) };
        }
    }
    support_blocks_body(ws, blocks, norm, out);
}

/// `dirs` in blocks of [`LANES`] (the last one padded with its first direction).
pub(super) fn blocks_of(dirs: &[V6]) -> Vec<Block> {
    dirs.chunks(LANES)
        .map(|chunk| {
            std::array::from_fn(|k| std::array::from_fn(|l| chunk[l.min(chunk.len() - 1)][k]))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::testing::{hard_and_soft_wrenches, lcg};
    use super::*;

    #[test]
    fn piece_value_is_the_value_of_piece_to_the_bit() {
        let mut rnd = lcg(3);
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
    fn support_blocks_are_support_to_the_bit() {
        if crate::math::skip_without_simd("support_blocks_are_support_to_the_bit") {
            return;
        }
        let mut rnd = lcg(11);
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
                support_blocks_body(&ws, &blocks, norm, &mut plain);
                for l in 0..u.len() {
                    assert_eq!(h[l].to_bits(), support(&ws, &u[l], norm).to_bits());
                    assert_eq!(plain[l].to_bits(), h[l].to_bits());
                }
            }
        }
    }
}

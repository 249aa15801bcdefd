//! Solutions and (constrained) Pareto dominance.
//!
//! `a` dominates `b` when it is no worse in every objective and better in one. Constrained
//! dominance (Deb 2000) first compares violations: a feasible solution dominates an
//! infeasible one, of two infeasible ones the smaller violation dominates, and two feasible
//! ones compare by Pareto dominance.
//!
//! ```
//! use graspswarm::mopso::{dominance, Dominance};
//! assert_eq!(dominance(&[1.0, 2.0], 0.0, &[2.0, 2.0], 0.0), Dominance::First);
//! assert_eq!(dominance(&[1.0, 3.0], 0.0, &[2.0, 2.0], 0.0), Dominance::Neither);
//! assert_eq!(dominance(&[9.0, 9.0], 0.0, &[0.0, 0.0], 0.5), Dominance::First);
//! ```

use crate::math::Real;
use serde::{Deserialize, Serialize};

/// A decision vector with its objectives and constraint violation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// Decision variables.
    pub x: Vec<Real>,
    /// Objectives (minimised).
    pub f: Vec<Real>,
    /// Constraint violation (0 = feasible).
    pub cv: Real,
}

impl Solution {
    /// True when feasible.
    pub fn is_feasible(&self) -> bool {
        self.cv <= 0.0
    }
}

/// Outcome of a dominance comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dominance {
    /// The first dominates the second.
    First,
    /// The second dominates the first.
    Second,
    /// Neither dominates (including equal objective vectors).
    Neither,
}

/// Pareto dominance between objective vectors.
#[inline]
pub fn pareto(a: &[Real], b: &[Real]) -> Dominance {
    let (mut better, mut worse) = (false, false);
    for (x, y) in a.iter().zip(b) {
        if x < y {
            better = true;
        } else if x > y {
            worse = true;
        }
        if better && worse {
            return Dominance::Neither;
        }
    }
    match (better, worse) {
        (true, false) => Dominance::First,
        (false, true) => Dominance::Second,
        _ => Dominance::Neither,
    }
}

/// Constrained dominance (feasibility first, then Pareto).
#[inline]
pub fn dominance(fa: &[Real], cva: Real, fb: &[Real], cvb: Real) -> Dominance {
    match (cva > 0.0, cvb > 0.0) {
        (false, true) => Dominance::First,
        (true, false) => Dominance::Second,
        (true, true) => {
            if cva < cvb {
                Dominance::First
            } else if cvb < cva {
                Dominance::Second
            } else {
                Dominance::Neither
            }
        }
        (false, false) => pareto(fa, fb),
    }
}

/// Pareto ranks by non-dominated sorting with constrained dominance (0 = the first front).
pub fn pareto_ranks(objectives: &[Vec<Real>], violations: &[Real]) -> Vec<usize> {
    let n = objectives.len();
    let mut dominated_by = vec![0usize; n];
    let mut dominates: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 0..n {
        for j in i + 1..n {
            match dominance(&objectives[i], violations[i], &objectives[j], violations[j]) {
                Dominance::First => {
                    dominates[i].push(j);
                    dominated_by[j] += 1;
                }
                Dominance::Second => {
                    dominates[j].push(i);
                    dominated_by[i] += 1;
                }
                Dominance::Neither => {}
            }
        }
    }
    let mut rank = vec![0usize; n];
    let mut current: Vec<usize> = (0..n).filter(|&i| dominated_by[i] == 0).collect();
    let mut r = 0;
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            rank[i] = r;
            for &j in &dominates[i] {
                dominated_by[j] -= 1;
                if dominated_by[j] == 0 {
                    next.push(j);
                }
            }
        }
        current = next;
        r += 1;
    }
    rank
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn dominance_is_a_strict_partial_order(a in proptest::collection::vec(0.0f64..3.0, 3),
                                               b in proptest::collection::vec(0.0f64..3.0, 3),
                                               c in proptest::collection::vec(0.0f64..3.0, 3),
                                               va in 0.0f64..1.0, vb in 0.0f64..1.0, vc in 0.0f64..1.0) {
            let (va, vb, vc) = (if va < 0.5 { 0.0 } else { va }, if vb < 0.5 { 0.0 } else { vb }, if vc < 0.5 { 0.0 } else { vc });
            // Irreflexive.
            prop_assert_eq!(dominance(&a, va, &a, va), Dominance::Neither);
            // Antisymmetric.
            let ab = dominance(&a, va, &b, vb);
            let ba = dominance(&b, vb, &a, va);
            prop_assert!(!(ab == Dominance::First && ba == Dominance::First));
            prop_assert_eq!(ab == Dominance::First, ba == Dominance::Second);
            // Transitive.
            if ab == Dominance::First && dominance(&b, vb, &c, vc) == Dominance::First {
                prop_assert_eq!(dominance(&a, va, &c, vc), Dominance::First);
            }
        }
    }

    #[test]
    fn ranks_of_a_hand_made_set() {
        // (1,3) (2,2) (3,1) front 0; (2,3) dominated by (1,3) and (2,2): rank 1;
        // (3,3) dominated by (2,3): rank 2; infeasible last.
        let f = vec![
            vec![1.0, 3.0],
            vec![2.0, 2.0],
            vec![3.0, 1.0],
            vec![2.0, 3.0],
            vec![3.0, 3.0],
            vec![0.0, 0.0],
        ];
        let cv = vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(pareto_ranks(&f, &cv), vec![0, 0, 0, 1, 2, 3]);
    }
}

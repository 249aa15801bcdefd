//! Archives of non-dominated solutions, reusable by any algorithm.
//!
//! Every archive keeps only mutually non-dominated solutions (under constrained dominance)
//! and no two with the same objective vector. They differ in how they stay bounded:
//! - [`CrowdingArchive`]: at most `capacity` members; when full, the member with the smallest
//!   crowding distance (Deb et al. 2002) is dropped, as jMetal's `CrowdingDistanceArchive`.
//! - [`GridArchive`]: the adaptive hypercube grid repository of Coello, Pulido and Lechuga
//!   (2004): objective space divided into `divisions` per objective over the members' current
//!   extent (inflated by `inflation` of the range on each side); when full, a random member of
//!   the most crowded hypercube is dropped; leaders are chosen by roulette over hypercubes
//!   with fitness `10 / count`.
//! - [`EpsilonArchive`]: additive epsilon-dominance boxes (Laumanns, Thiele, Deb and Zitzler
//!   2002): objective vectors are mapped to boxes `floor(f / eps)`; a solution enters if no
//!   member's box dominates its box, replaces members whose boxes it dominates, and within a
//!   shared box the one closer to the box's lower corner stays. Bounded by construction.
//!
//! ```
//! use graspswarm::mopso::{CrowdingArchive, Solution};
//! let mut a = CrowdingArchive::new(2);
//! let s = |f: [f64; 2]| Solution { x: vec![], f: f.to_vec(), cv: 0.0 };
//! assert!(a.insert(&s([1.0, 3.0])));
//! assert!(a.insert(&s([2.0, 2.0])));
//! assert!(!a.insert(&s([2.5, 2.5])), "dominated");
//! assert!(a.insert(&s([3.0, 1.0])));
//! assert_eq!(a.len(), 2, "bounded: the middle point has the smallest crowding distance");
//! ```

use super::solution::{dominance, Dominance, Solution};
use super::SwarmRng;
use crate::math::Real;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Objective vectors closer than this in every component are the same point (jMetal's
/// archive tolerance): an archive keeps one of them.
pub const DUPLICATE_TOLERANCE: Real = 1e-10;

/// Whether `f` (violation `cv`) may enter a list of mutually non-dominated `members`:
/// `None` when a member dominates it or is a duplicate (the same violation, objectives equal
/// within [`DUPLICATE_TOLERANCE`]); otherwise `Some(true)` when it dominates some members.
#[allow(clippy::float_cmp)]
fn admission(members: &[Solution], f: &[Real], cv: Real) -> Option<bool> {
    let mut dominates_some = false;
    for m in members {
        match dominance(f, cv, &m.f, m.cv) {
            Dominance::Second => return None,
            Dominance::First => dominates_some = true,
            Dominance::Neither => {
                if m.cv == cv
                    && m.f
                        .iter()
                        .zip(f)
                        .all(|(a, b)| (a - b).abs() <= DUPLICATE_TOLERANCE)
                {
                    return None;
                }
            }
        }
    }
    Some(dominates_some)
}

/// Insert into an unbounded non-dominated list; true when accepted. Members keep their order
/// (those the new one dominates are removed, it is appended), as in jMetal.
fn insert_nondominated(members: &mut Vec<Solution>, x: &[Real], f: &[Real], cv: Real) -> bool {
    let Some(dominates_some) = admission(members, f, cv) else {
        return false;
    };
    if dominates_some {
        members.retain(|m| dominance(f, cv, &m.f, m.cv) != Dominance::First);
    }
    // Only an accepted solution is copied.
    members.push(Solution {
        x: x.to_vec(),
        f: f.to_vec(),
        cv,
    });
    true
}

/// Per objective, the points' indices in the order of jMetal's successive stable sorts: the
/// first objective sorted stably from the points' order, each next one stably from the
/// previous objective's order (so ties keep the previous order: it decides which of tied
/// extreme points is a boundary).
fn stable_orders(points: &[Solution]) -> Vec<Vec<(Real, usize)>> {
    let m = points.first().map_or(0, |p| p.f.len());
    let mut orders: Vec<Vec<(Real, usize)>> = Vec::with_capacity(m);
    for k in 0..m {
        let mut o: Vec<(Real, usize)> = match orders.last() {
            None => points
                .iter()
                .enumerate()
                .map(|(i, p)| (p.f[k], i))
                .collect(),
            Some(prev) => prev.iter().map(|&(_, i)| (points[i].f[k], i)).collect(),
        };
        o.sort_by(|a, b| a.0.total_cmp(&b.0));
        orders.push(o);
    }
    orders
}

/// Crowding distances from [`stable_orders`]: for each objective, the normalised gap
/// between a point's two neighbours, summed; each objective's first and last point get
/// infinity; an objective with no range adds nothing.
fn crowding_from_orders(orders: &[Vec<(Real, usize)>], n: usize, out: &mut Vec<Real>) {
    out.clear();
    out.resize(n, 0.0);
    if n < 3 {
        out.iter_mut().for_each(|d| *d = Real::INFINITY);
        return;
    }
    for order in orders {
        let (lo, hi) = (order[0].0, order[n - 1].0);
        out[order[0].1] = Real::INFINITY;
        out[order[n - 1].1] = Real::INFINITY;
        let range = hi - lo;
        if range <= 0.0 {
            continue;
        }
        for w in 1..n - 1 {
            out[order[w].1] += (order[w + 1].0 - order[w - 1].0) / range;
        }
    }
}

/// Crowding distance of every point (Deb et al. 2002), as jMetal computes it: for each
/// objective, sort (stably, from the previous objective's order; see `stable_orders`) and
/// add the normalised gap between the two neighbours; boundary points get infinity. Writes
/// into `out`.
pub fn crowding_distance(points: &[Solution], out: &mut Vec<Real>) {
    crowding_from_orders(&stable_orders(points), points.len(), out);
}

/// Append the last member (index `j`) to every order, where a fresh [`stable_orders`] would
/// put it.
fn order_push(orders: &mut [Vec<(Real, usize)>], members: &[Solution], rank: &mut Vec<usize>) {
    let j = members.len() - 1;
    for k in 0..orders.len() {
        let v = members[j].f[k];
        let o = &orders[k];
        let lo = o.partition_point(|e| e.0.total_cmp(&v).is_lt());
        let hi = lo + o[lo..].partition_point(|e| e.0.total_cmp(&v).is_le());
        let at = if lo == hi || k == 0 {
            // No tie, or the first objective, where ties keep the members' order and the new
            // member is the last.
            hi
        } else {
            // Ties keep the previous objective's order.
            rank.clear();
            rank.resize(members.len(), 0);
            for (r, e) in orders[k - 1].iter().enumerate() {
                rank[e.1] = r;
            }
            lo + o[lo..hi].iter().take_while(|e| rank[e.1] < rank[j]).count()
        };
        orders[k].insert(at, (v, j));
    }
}

/// Remove the members flagged in `gone` (order kept), and them from every order.
fn remove_ordered(
    orders: &mut [Vec<(Real, usize)>],
    members: &mut Vec<Solution>,
    gone: &[bool],
    shift: &mut Vec<usize>,
) {
    shift.clear();
    let mut removed = 0;
    for g in gone {
        shift.push(removed);
        removed += usize::from(*g);
    }
    for o in orders.iter_mut() {
        o.retain(|e| !gone[e.1]);
        for e in o.iter_mut() {
            e.1 -= shift[e.1];
        }
    }
    let mut i = 0;
    members.retain(|_| {
        i += 1;
        !gone[i - 1]
    });
}

/// A bounded archive pruned by crowding distance (jMetal's `CrowdingDistanceArchive`).
///
/// As jMetal: members keep their order (removals close the gap, newcomers are appended), the
/// member to drop is the first with the smallest crowding distance, and crowding distances
/// come from successive stable sorts ([`crowding_distance`]). The archive keeps those sorted
/// orders and updates them as members come and go (a binary search and a shift each), so the
/// distances that every overflowing insertion needs cost one pass per objective instead of
/// sorts: the same distances, and so the same archive.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CrowdingArchive {
    capacity: usize,
    members: Vec<Solution>,
    #[serde(skip)]
    distance: Vec<Real>,
    /// Per objective, `(value, member index)` sorted; empty (and rebuilt) after
    /// deserialisation.
    #[serde(skip)]
    orders: Vec<Vec<(Real, usize)>>,
    /// Scratch space for the order updates.
    #[serde(skip)]
    scratch: Vec<usize>,
    #[serde(skip)]
    gone: Vec<bool>,
}

/// Archives are equal when they hold the same members in the same order (and capacity).
impl PartialEq for CrowdingArchive {
    fn eq(&self, other: &Self) -> bool {
        self.capacity == other.capacity && self.members == other.members
    }
}

impl CrowdingArchive {
    /// An empty archive holding at most `capacity` solutions.
    pub fn new(capacity: usize) -> Self {
        CrowdingArchive {
            capacity: capacity.max(1),
            members: Vec::new(),
            distance: Vec::new(),
            orders: Vec::new(),
            scratch: Vec::new(),
            gone: Vec::new(),
        }
    }
    /// Insert; true when the solution was accepted (it may be pruned right away if it is the
    /// most crowded, in which case false is returned).
    pub fn insert(&mut self, s: &Solution) -> bool {
        self.insert_parts(&s.x, &s.f, s.cv)
    }
    /// Build the per-objective orders if they are not current (after deserialisation).
    fn ensure_orders(&mut self) {
        // Kept orders hold one list per objective; none (a new or deserialised archive)
        // means they are to be built.
        if self.orders.len() != self.members.first().map_or(0, |p| p.f.len()) {
            self.orders = stable_orders(&self.members);
        }
    }
    /// Insert from slices (no copy unless accepted).
    pub fn insert_parts(&mut self, x: &[Real], f: &[Real], cv: Real) -> bool {
        let Some(dominates_some) = admission(&self.members, f, cv) else {
            return false;
        };
        self.ensure_orders();
        if self.members.is_empty() {
            self.orders = vec![Vec::new(); f.len()];
        }
        if dominates_some {
            self.gone.clear();
            self.gone.extend(
                self.members
                    .iter()
                    .map(|m| dominance(f, cv, &m.f, m.cv) == Dominance::First),
            );
            remove_ordered(
                &mut self.orders,
                &mut self.members,
                &self.gone,
                &mut self.scratch,
            );
        }
        self.members.push(Solution {
            x: x.to_vec(),
            f: f.to_vec(),
            cv,
        });
        order_push(&mut self.orders, &self.members, &mut self.scratch);
        if self.members.len() > self.capacity {
            self.update_distances();
            let mut worst = 0;
            for (i, d) in self.distance.iter().enumerate() {
                if *d < self.distance[worst] {
                    worst = i;
                }
            }
            let last = self.members.len() - 1;
            self.gone.clear();
            self.gone.resize(self.members.len(), false);
            self.gone[worst] = true;
            remove_ordered(
                &mut self.orders,
                &mut self.members,
                &self.gone,
                &mut self.scratch,
            );
            return worst != last;
        }
        true
    }
    #[cfg(test)]
    fn orders_for_test(&mut self) -> Vec<Vec<(Real, usize)>> {
        self.ensure_orders();
        self.orders.clone()
    }
    /// Recompute crowding distances (call before [`CrowdingArchive::tournament`]).
    pub fn update_distances(&mut self) {
        self.ensure_orders();
        crowding_from_orders(&self.orders, self.members.len(), &mut self.distance);
    }
    /// Crowding distances as last computed.
    pub fn distances(&self) -> &[Real] {
        &self.distance
    }
    /// Binary tournament on crowding distance (the larger wins; ties go to the first drawn),
    /// as SMPSO's and OMOPSO's leader selection.
    pub fn tournament(&self, rng: &mut SwarmRng) -> usize {
        let n = self.members.len();
        if n <= 1 {
            return 0;
        }
        let a = rng.random_range(0..n);
        let b = rng.random_range(0..n);
        let (da, db) = (
            self.distance.get(a).copied().unwrap_or(0.0),
            self.distance.get(b).copied().unwrap_or(0.0),
        );
        if da >= db {
            a
        } else {
            b
        }
    }
    /// The members.
    pub fn members(&self) -> &[Solution] {
        &self.members
    }
    /// Member count.
    pub fn len(&self) -> usize {
        self.members.len()
    }
    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }
}

/// The adaptive hypercube grid repository of Coello, Pulido and Lechuga (2004).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridArchive {
    capacity: usize,
    divisions: usize,
    inflation: Real,
    members: Vec<Solution>,
    cells: Vec<usize>,
}

impl GridArchive {
    /// An empty repository.
    pub fn new(capacity: usize, divisions: usize, inflation: Real) -> Self {
        GridArchive {
            capacity: capacity.max(1),
            divisions: divisions.max(1),
            inflation,
            members: Vec::new(),
            cells: Vec::new(),
        }
    }
    /// Recompute the grid over the members' extent and every member's hypercube.
    fn regrid(&mut self) {
        self.cells.clear();
        let n = self.members.len();
        if n == 0 {
            return;
        }
        let m = self.members[0].f.len();
        let mut lo = vec![Real::INFINITY; m];
        let mut hi = vec![Real::NEG_INFINITY; m];
        for s in &self.members {
            for k in 0..m {
                lo[k] = lo[k].min(s.f[k]);
                hi[k] = hi[k].max(s.f[k]);
            }
        }
        for k in 0..m {
            let pad = (hi[k] - lo[k]) * self.inflation;
            lo[k] -= pad;
            hi[k] += pad;
        }
        let d = self.divisions;
        for s in &self.members {
            let mut cell = 0usize;
            for k in 0..m {
                let w = hi[k] - lo[k];
                let i = if w > 0.0 {
                    (((s.f[k] - lo[k]) / w) * d as Real).floor() as usize
                } else {
                    0
                };
                cell = cell * d + i.min(d - 1);
            }
            self.cells.push(cell);
        }
    }
    /// Insert; when over capacity, drop a random member of a most crowded hypercube (chosen
    /// at random among ties).
    pub fn insert(&mut self, s: &Solution, rng: &mut SwarmRng) -> bool {
        if !insert_nondominated(&mut self.members, &s.x, &s.f, s.cv) {
            return false;
        }
        if self.members.len() > self.capacity {
            self.regrid();
            // The most crowded hypercube; ties (common: with 30 divisions most members sit
            // alone) are broken uniformly at random, since any fixed order would always
            // remove the same end of the front and drag the repository to the other end.
            let counts = self.cell_counts();
            let most = counts.iter().map(|c| c.1).max().unwrap_or(0);
            let crowded: Vec<usize> = counts.iter().filter(|c| c.1 == most).map(|c| c.0).collect();
            let cell = crowded[rng.random_range(0..crowded.len())];
            let idx: Vec<usize> = (0..self.members.len())
                .filter(|&i| self.cells[i] == cell)
                .collect();
            let victim = idx[rng.random_range(0..idx.len())];
            let last = self.members.len() - 1;
            self.members.swap_remove(victim);
            self.regrid();
            return victim != last;
        }
        self.regrid();
        true
    }
    /// Members per occupied hypercube, in order of first appearance.
    fn cell_counts(&self) -> Vec<(usize, usize)> {
        let mut counts: Vec<(usize, usize)> = Vec::new();
        for &c in &self.cells {
            match counts.iter_mut().find(|(k, _)| *k == c) {
                Some(e) => e.1 += 1,
                None => counts.push((c, 1)),
            }
        }
        counts
    }
    /// Roulette-wheel leader selection: a hypercube with `k` members has fitness `10 / k`;
    /// then a uniformly random member of the chosen hypercube.
    pub fn select_leader(&self, rng: &mut SwarmRng) -> usize {
        let n = self.members.len();
        if n <= 1 {
            return 0;
        }
        let counts = self.cell_counts();
        let total: Real = counts.iter().map(|&(_, k)| 10.0 / k as Real).sum();
        let mut r = rng.random::<Real>() * total;
        let mut chosen = counts[counts.len() - 1].0;
        for &(c, k) in &counts {
            r -= 10.0 / k as Real;
            if r <= 0.0 {
                chosen = c;
                break;
            }
        }
        let idx: Vec<usize> = (0..n).filter(|&i| self.cells[i] == chosen).collect();
        idx[rng.random_range(0..idx.len())]
    }
    /// The members.
    pub fn members(&self) -> &[Solution] {
        &self.members
    }
    /// Member count.
    pub fn len(&self) -> usize {
        self.members.len()
    }
    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }
}

/// Additive epsilon-dominance archive (Laumanns et al. 2002).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpsilonArchive {
    eps: Vec<Real>,
    members: Vec<Solution>,
}

impl EpsilonArchive {
    /// An empty archive with box size `eps` per objective (OMOPSO uses 0.0075).
    pub fn new(eps: Vec<Real>) -> Self {
        EpsilonArchive {
            eps,
            members: Vec::new(),
        }
    }
    fn boxed(&self, f: &[Real], k: usize) -> Real {
        (f[k] / self.eps[k % self.eps.len()]).floor()
    }
    /// Insert; true when accepted.
    #[allow(clippy::float_cmp)]
    pub fn insert(&mut self, s: &Solution) -> bool {
        let m = s.f.len();
        let sbox: Vec<Real> = (0..m).map(|k| self.boxed(&s.f, k)).collect();
        let mut i = 0;
        while i < self.members.len() {
            let mem = &self.members[i];
            // Infeasible solutions compare by violation, as in constrained dominance.
            if mem.cv > 0.0 || s.cv > 0.0 {
                match dominance(&s.f, s.cv, &mem.f, mem.cv) {
                    Dominance::Second => return false,
                    Dominance::First => {
                        self.members.swap_remove(i);
                        continue;
                    }
                    Dominance::Neither if mem.cv > 0.0 && s.cv > 0.0 && mem.f == s.f => {
                        return false
                    }
                    Dominance::Neither => {}
                }
                i += 1;
                continue;
            }
            let mbox: Vec<Real> = (0..m).map(|k| self.boxed(&mem.f, k)).collect();
            match super::solution::pareto(&sbox, &mbox) {
                Dominance::Second => return false,
                Dominance::First => {
                    self.members.swap_remove(i);
                    continue;
                }
                Dominance::Neither if sbox == mbox => {
                    // Same box: keep the dominating one, else the one nearer the box corner.
                    match super::solution::pareto(&s.f, &mem.f) {
                        Dominance::First => {}
                        Dominance::Second => return false,
                        Dominance::Neither => {
                            let corner = |f: &[Real]| -> Real {
                                (0..m)
                                    .map(|k| {
                                        (f[k] - sbox[k] * self.eps[k % self.eps.len()]).powi(2)
                                    })
                                    .sum()
                            };
                            if corner(&s.f) >= corner(&mem.f) {
                                return false;
                            }
                        }
                    }
                    self.members.swap_remove(i);
                    continue;
                }
                Dominance::Neither => {}
            }
            i += 1;
        }
        self.members.push(s.clone());
        true
    }
    /// The members.
    pub fn members(&self) -> &[Solution] {
        &self.members
    }
    /// Member count.
    pub fn len(&self) -> usize {
        self.members.len()
    }
    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::SeedableRng;

    #[test]
    fn a_full_grid_archive_keeps_both_ends_of_the_front() {
        // Points of the linear front f2 = 1 - f1 arrive in random order into a small
        // repository: ties between equally crowded hypercubes must not always drop the same
        // end (a fixed tie order once dragged the whole repository to one corner).
        let mut rng = SwarmRng::seed_from_u64(5);
        let mut a = GridArchive::new(20, 30, 0.1);
        for _ in 0..2000 {
            let f1: Real = rng.random();
            let s = Solution {
                x: vec![f1],
                f: vec![f1, 1.0 - f1],
                cv: 0.0,
            };
            a.insert(&s, &mut rng);
        }
        let lo = a.members().iter().map(|s| s.f[0]).fold(1.0, Real::min);
        let hi = a.members().iter().map(|s| s.f[0]).fold(0.0, Real::max);
        assert_eq!(a.len(), 20);
        assert!(lo < 0.05 && hi > 0.95, "front kept only [{lo}, {hi}]");
    }

    fn sol(f: &[f64], cv: f64) -> Solution {
        Solution {
            x: vec![],
            f: f.to_vec(),
            cv,
        }
    }

    fn check_invariants(members: &[Solution]) -> Result<(), TestCaseError> {
        for (i, a) in members.iter().enumerate() {
            for (j, b) in members.iter().enumerate() {
                if i != j {
                    prop_assert_ne!(
                        dominance(&a.f, a.cv, &b.f, b.cv),
                        Dominance::First,
                        "{:?} dominates {:?}",
                        a,
                        b
                    );
                    prop_assert!(
                        !(a.f == b.f && a.cv.to_bits() == b.cv.to_bits()),
                        "duplicate {:?}",
                        a
                    );
                }
            }
        }
        Ok(())
    }

    #[test]
    fn crowding_distance_by_hand() {
        // Points on a line: (0,4), (1,3), (2,2), (4,0). Ranges 4 and 4.
        let p: Vec<Solution> = [[0.0, 4.0], [1.0, 3.0], [2.0, 2.0], [4.0, 0.0]]
            .iter()
            .map(|f| sol(f, 0.0))
            .collect();
        let mut d = vec![];
        crowding_distance(&p, &mut d);
        assert!(d[0].is_infinite() && d[3].is_infinite());
        // (1,3): neighbours (0,4),(2,2): 2/4 + 2/4 = 1. (2,2): (1,3),(4,0): 3/4 + 3/4 = 1.5.
        assert!((d[1] - 1.0).abs() < 1e-15 && (d[2] - 1.5).abs() < 1e-15);
    }

    #[test]
    fn tied_objectives_keep_the_previous_sorts_order() {
        // (0.3,0) (0.1,0) (0.2,1) (0,1). Sorted by f1: P3 P1 P2 P0, so P3 and P0 are its
        // boundary and P1, P2 get 0.2/0.3 each. f2 ties: sorting stably from that order
        // gives P1 P0 | P3 P2, so P1 and P2 are f2's boundary: all four infinite (jMetal).
        // Breaking ties by index instead would give P0 P1 | P2 P3 and leave P1 and P2 at
        // 0.2/0.3 + 1 each.
        let p: Vec<Solution> = [[0.3, 0.0], [0.1, 0.0], [0.2, 1.0], [0.0, 1.0]]
            .iter()
            .map(|f| sol(f, 0.0))
            .collect();
        let mut d = vec![];
        crowding_distance(&p, &mut d);
        assert!(d.iter().all(|v| v.is_infinite()), "{d:?}");
        // Without ties the order of the points does not matter.
        let q: Vec<Solution> = [[0.3, 0.1], [0.1, 0.4], [0.2, 0.2], [0.0, 0.9]]
            .iter()
            .map(|f| sol(f, 0.0))
            .collect();
        let mut r = q.clone();
        r.reverse();
        let (mut dq, mut dr) = (vec![], vec![]);
        crowding_distance(&q, &mut dq);
        crowding_distance(&r, &mut dr);
        dr.reverse();
        assert_eq!(dq, dr);
    }

    #[test]
    fn members_keep_their_order_and_near_duplicates_stay_out() {
        let mut c = CrowdingArchive::new(3);
        for f in [[1.0, 5.0], [2.0, 4.0], [3.0, 3.0]] {
            assert!(c.insert(&sol(&f, 0.0)));
        }
        // Within 1e-10 of a member in every objective: a duplicate.
        assert!(!c.insert(&sol(&[2.0 + 5e-11, 4.0 - 5e-11], 0.0)));
        // Dominates the middle member: it goes, the others keep their order, the new one is
        // appended.
        assert!(c.insert(&sol(&[1.5, 3.5], 0.0)));
        let f: Vec<Vec<f64>> = c.members().iter().map(|m| m.f.clone()).collect();
        assert_eq!(f, vec![vec![1.0, 5.0], vec![3.0, 3.0], vec![1.5, 3.5]]);
        // Full: a fourth point drops the member with the smallest crowding distance.
        // With (2.9,3.05): sorted by f1 (1,5) (1.5,3.5) (2.9,3.05) (3,3), ranges 2 and 2:
        // (1.5,3.5) gets (2.9-1)/2 + (5-3.05)/2 = 1.925, (2.9,3.05) gets (3-1.5)/2 +
        // (3.5-3)/2 = 1.0: the newcomer goes at once (false) and nothing changes.
        assert!(!c.insert(&sol(&[2.9, 3.05], 0.0)));
        let f: Vec<Vec<f64>> = c.members().iter().map(|m| m.f.clone()).collect();
        assert_eq!(f, vec![vec![1.0, 5.0], vec![3.0, 3.0], vec![1.5, 3.5]]);
        // With (0.5,6), an extreme: ranges 2.5 and 3; (1,5) gets (1.5-0.5)/2.5 + (6-3.5)/3
        // = 1.233, (1.5,3.5) gets (3-1)/2.5 + (5-3)/3 = 1.467: the first member goes and the
        // rest keep their order.
        assert!(c.insert(&sol(&[0.5, 6.0], 0.0)));
        let f: Vec<Vec<f64>> = c.members().iter().map(|m| m.f.clone()).collect();
        assert_eq!(f, vec![vec![3.0, 3.0], vec![1.5, 3.5], vec![0.5, 6.0]]);
    }

    proptest! {
        #[test]
        fn kept_orders_give_the_distances_of_a_fresh_sort(
            pts in proptest::collection::vec((0u8..12, 0u8..12, 0u8..12, 0u8..4), 1..150),
            cap in 2usize..12) {
            // Three objectives on a coarse grid: many ties, dominated points, duplicates and
            // infeasible ones, so every removal path runs.
            let mut c = CrowdingArchive::new(cap);
            for (k, (a, b, d, v)) in pts.iter().enumerate() {
                let s = sol(
                    &[*a as f64, *b as f64, *d as f64],
                    if *v == 0 { 0.5 } else { 0.0 },
                );
                c.insert(&s);
                if k % 37 == 36 {
                    // A saved and resumed archive rebuilds its orders.
                    c = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
                }
                prop_assert_eq!(&c.orders_for_test(), &stable_orders(c.members()));
                c.update_distances();
                let mut fresh = vec![];
                crowding_distance(c.members(), &mut fresh);
                prop_assert_eq!(c.distances(), &fresh[..]);
            }
        }

        #[test]
        fn archives_never_hold_dominated_or_duplicate_points(
            pts in proptest::collection::vec((0u8..20, 0u8..20, 0u8..3), 1..120)) {
            let mut rng = SwarmRng::seed_from_u64(1);
            let mut c = CrowdingArchive::new(10);
            let mut g = GridArchive::new(10, 5, 0.1);
            let mut e = EpsilonArchive::new(vec![2.0]);
            let mut all = Vec::new();
            for (a, b, v) in pts {
                let s = sol(&[a as f64 / 2.0, b as f64 / 2.0], if v == 0 { 0.3 } else { 0.0 });
                c.insert(&s);
                g.insert(&s, &mut rng);
                e.insert(&s);
                all.push(s);
                check_invariants(c.members())?;
                check_invariants(g.members())?;
                check_invariants(e.members())?;
                prop_assert!(c.len() <= 10 && g.len() <= 10);
            }
            // Every archive member is non-dominated among everything inserted (crowding/grid).
            for m in c.members().iter().chain(g.members()) {
                for s in &all {
                    prop_assert_ne!(dominance(&s.f, s.cv, &m.f, m.cv), Dominance::First);
                }
            }
        }
    }

    #[test]
    fn epsilon_archive_keeps_one_per_box() {
        let mut e = EpsilonArchive::new(vec![1.0]);
        assert!(e.insert(&sol(&[0.5, 3.5], 0.0)));
        assert!(!e.insert(&sol(&[0.6, 3.6], 0.0)), "same box, dominated");
        assert!(e.insert(&sol(&[0.1, 3.1], 0.0)), "same box, dominates");
        assert_eq!(e.len(), 1);
        assert!(e.insert(&sol(&[3.5, 0.5], 0.0)));
        assert!(!e.insert(&sol(&[3.9, 0.9], 0.0)));
        assert_eq!(e.len(), 2);
    }
}

//! Lower bounds of a closed mesh's signed distance, from its exact values at the nodes of a
//! regular grid.
//!
//! The signed distance `s` to a closed surface is 1-Lipschitz, so at any point `p` and any
//! node `q`, `s(p) >= s(q) - |p - q|`; outside the mesh's bounding box, `s(p)` is also at
//! least the distance to that box. A segment's points lie within `l` of its midpoint when its
//! half-length is `l`, so splitting it into pieces no longer than the grid spacing bounds the
//! smallest signed distance along it from one node per piece. These bounds let the contact
//! queries skip the exact (BVH) query for geometry that is certainly farther than they need:
//! a bound above the distance of interest proves it; below, the exact query decides.
//!
//! ```
//! use graspswarm::object::Object;
//! use graspswarm::math::Vec3;
//! let apple = Object::from_mesh_file(
//!     concat!(env!("CARGO_MANIFEST_DIR"), "/assets/objects/013_apple.stl"), 1.0).unwrap();
//! let p = Vec3::new(0.06, 0.02, -0.01);
//! let exact = apple.signed_distance(&p);
//! let bound = apple.signed_distance_bound(&p);
//! assert!(bound <= exact && bound > exact - 0.01);
//! ```

use crate::math::{Real, Vec3};
use rayon::prelude::*;

/// Nodes along the bounding box's longest side.
const NODES_LONGEST: Real = 32.0;
/// Padding of the grid around the bounding box (m): the contact queries' distances of
/// interest are below a centimetre.
const PADDING: Real = 0.02;
/// Subtracted from every bound, far above the rounding of the exact distances.
const SAFETY: Real = 1e-9;

/// Exact signed distances at the nodes of a grid around a mesh (object frame).
#[derive(Debug, Clone)]
pub struct DistanceGrid {
    origin: Vec3,
    spacing: Real,
    dims: [usize; 3],
    values: Vec<Real>,
    lo: Vec3,
    hi: Vec3,
}

impl DistanceGrid {
    /// The grid of a surface inside the box `lo`..`hi` whose exact signed distance is
    /// `signed_distance` (a mesh's, [`super::mesh::Mesh::grid`]): spacing 1/32 of the box's
    /// longest side, 2 cm of padding; the nodes' distances computed in parallel outside rayon
    /// tasks (the same values either way).
    pub fn new(
        (lo, hi): (Vec3, Vec3),
        signed_distance: impl Fn(&Vec3) -> Real + Sync,
    ) -> DistanceGrid {
        let e = hi - lo;
        let spacing = (e.max() / NODES_LONGEST).max(1e-4);
        let origin = lo - Vec3::repeat(PADDING);
        let span = e + Vec3::repeat(2.0 * PADDING);
        let dims: [usize; 3] =
            std::array::from_fn(|k| (span[k] / spacing).ceil().max(1.0) as usize + 1);
        let (nx, ny) = (dims[0], dims[1]);
        let node = |i: usize| {
            let (x, y, z) = (i % nx, (i / nx) % ny, i / (nx * ny));
            let q = origin + Vec3::new(x as Real, y as Real, z as Real) * spacing;
            signed_distance(&q)
        };
        let count = dims[0] * dims[1] * dims[2];
        // In parallel, except inside a rayon task: the grid is made on first use, so a worker
        // waiting for parallel nodes could steal another task that needs this very grid.
        let values: Vec<Real> = if rayon::current_thread_index().is_none() {
            (0..count).into_par_iter().map(node).collect()
        } else {
            (0..count).map(node).collect()
        };
        DistanceGrid {
            origin,
            spacing,
            dims,
            values,
            lo,
            hi,
        }
    }

    /// The exact signed distance at the node nearest `p` and the distance to that node.
    fn nearest(&self, p: &Vec3) -> (Real, Real) {
        let mut idx = 0;
        let mut stride = 1;
        let mut node = Vec3::zeros();
        for k in 0..3 {
            let t = ((p[k] - self.origin[k]) / self.spacing).round();
            let i = t.clamp(0.0, (self.dims[k] - 1) as Real);
            node[k] = self.origin[k] + i * self.spacing;
            idx += i as usize * stride;
            stride *= self.dims[k];
        }
        (self.values[idx], (p - node).norm())
    }

    /// An upper bound of the signed distance at `p` (object frame): the nearest node's
    /// value plus the way to it (the signed distance is 1-Lipschitz).
    pub fn point_upper_bound(&self, p: &Vec3) -> Real {
        let (v, r) = self.nearest(p);
        v + r + SAFETY
    }

    /// A lower bound of the signed distance at `p` (object frame).
    pub fn point_bound(&self, p: &Vec3) -> Real {
        let (v, r) = self.nearest(p);
        let from_node = v - r;
        // Outside the bounding box (and so outside the mesh) the surface is at least as far
        // as the box.
        let outside = (self.lo - p).sup(&(p - self.hi)).sup(&Vec3::zeros()).norm();
        if outside > 0.0 {
            from_node.max(outside) - SAFETY
        } else {
            from_node - SAFETY
        }
    }

    /// A lower bound of the smallest signed distance along the segment `ab` (object frame).
    pub fn segment_bound(&self, a: &Vec3, b: &Vec3) -> Real {
        let ab = b - a;
        let pieces = (ab.norm() / self.spacing).ceil().max(1.0);
        let half = 0.5 * ab.norm() / pieces;
        let mut bound = Real::INFINITY;
        for i in 0..pieces as usize {
            let mid = a + ab * ((i as Real + 0.5) / pieces);
            bound = bound.min(self.point_bound(&mid) - half);
        }
        bound
    }

    /// Distance between neighbouring nodes (m).
    pub fn spacing(&self) -> Real {
        self.spacing
    }
}

#[cfg(test)]
mod tests {
    use crate::math::{Iso3, Vec3};
    use crate::object::{Object, Shape};
    use rand::{RngExt, SeedableRng};

    fn mesh(name: &str) -> Object {
        let path = format!("{}/assets/objects/{name}", env!("CARGO_MANIFEST_DIR"));
        Object::from_mesh_file(path, 1.0).unwrap()
    }

    /// The bounds never exceed the exact distances (points and segments, inside and outside,
    /// near and far, on a moved object) and are close to them near the surface.
    #[test]
    fn bounds_are_below_the_exact_distances_and_near_them() {
        let mut rng = crate::math::SwarmRng::seed_from_u64(23);
        for name in ["011_banana.stl", "013_apple.stl", "bread.stl"] {
            let o = mesh(name).with_pose(Iso3::from_parts(
                nalgebra::Translation3::new(0.1, -0.2, 0.05),
                crate::math::rpy(0.3, -0.7, 1.1),
            ));
            let Shape::Mesh(m) = o.shape() else {
                unreachable!()
            };
            let spacing = m.grid().spacing();
            let c = o.center_of_mass();
            let (mut near, mut inside) = (0, 0);
            for i in 0..1000 {
                let mut v = || {
                    Vec3::new(
                        rng.random::<f64>() - 0.5,
                        rng.random::<f64>() - 0.5,
                        rng.random::<f64>() - 0.5,
                    )
                };
                let p = c + v() * if i % 2 == 0 { 0.3 } else { 0.06 };
                let exact = o.signed_distance(&p);
                let bound = o.signed_distance_bound(&p);
                assert!(
                    bound <= exact,
                    "{name}: bound {bound} above {exact} at {p:?}"
                );
                let upper = m.grid().point_upper_bound(&o.to_local(&p));
                assert!(upper >= exact, "{name}: upper bound {upper} below {exact}");
                if exact < 0.0 {
                    inside += 1;
                }
                if exact.abs() < 0.01 {
                    near += 1;
                    assert!(
                        bound >= exact - 2.0 * spacing,
                        "{name}: bound {bound} far below {exact}"
                    );
                    assert!(
                        upper <= exact + 2.0 * spacing,
                        "{name}: upper bound {upper} far above {exact}"
                    );
                }
                assert_eq!(o.signed_distance_within(&p, 0.005) <= 0.005, exact <= 0.005);
                // A segment: below the smallest of 401 samples along it.
                let q = p + v() * 0.06;
                let (pl, ql) = (o.to_local(&p), o.to_local(&q));
                let seg = m.grid().segment_bound(&pl, &ql);
                let sampled = (0..=400)
                    .map(|i| o.signed_distance(&(p + (q - p) * (i as f64 / 400.0))))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    seg <= sampled,
                    "{name}: segment bound {seg} above {sampled}"
                );
            }
            assert!(
                near > 30 && inside > 30,
                "{name}: {near} points near the surface, {inside} inside"
            );
        }
    }
}

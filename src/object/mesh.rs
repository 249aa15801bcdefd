//! Closed triangle meshes: validation, repair, mass properties and surface queries.
//!
//! A mesh is accepted when, after repair, it is a closed (watertight), edge-manifold,
//! consistently oriented surface with outward normals, so that inside and outside are
//! defined and parry's pseudo-normal inside test (`TriMeshFlags::ORIENTED`) is exact.
//! Repairs: vertices closer than 1e-9 of the bounding-box diagonal are welded (STL stores a
//! triangle soup), degenerate triangles (repeated vertex or zero area) and exact duplicate
//! triangles are dropped, inconsistently wound triangles are flipped to agree with their
//! neighbours, and a component with negative volume is turned inside out. A mesh with
//! boundary edges (holes), edges shared by more than two triangles, or a non-orientable
//! surface is rejected with the count of offending edges.
//!
//! Volume and centre of mass come from the divergence theorem (signed tetrahedra from the
//! origin).

use super::grid::DistanceGrid;
use super::mesh_io::RawMesh;
use crate::error::{Error, Result};
use crate::math::{from_glam, to_glam, Vec3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use std::collections::HashMap;
use std::path::Path;

/// What validation found and repaired.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct MeshReport {
    /// Triangles in the file.
    pub input_triangles: usize,
    /// Vertices in the file.
    pub input_vertices: usize,
    /// Vertices merged into others.
    pub welded_vertices: usize,
    /// Degenerate triangles removed.
    pub degenerate_removed: usize,
    /// Duplicate triangles removed.
    pub duplicates_removed: usize,
    /// Triangles whose winding was flipped.
    pub flipped: usize,
    /// Connected components.
    pub components: usize,
}

/// A validated closed mesh, in the object frame (centre of mass at the origin).
#[derive(Clone)]
pub struct Mesh {
    trimesh: TriMesh,
    volume: f64,
    report: MeshReport,
    /// Translation that was added to the file's (scaled) coordinates.
    offset: Vec3,
    /// Distance bounds, made on first use.
    grid: std::sync::OnceLock<DistanceGrid>,
}

impl std::fmt::Debug for Mesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mesh")
            .field("triangles", &self.trimesh.indices().len())
            .field("volume", &self.volume)
            .field("report", &self.report)
            .finish()
    }
}

impl PartialEq for Mesh {
    fn eq(&self, other: &Self) -> bool {
        self.trimesh.vertices() == other.trimesh.vertices()
            && self.trimesh.indices() == other.trimesh.indices()
    }
}

fn merr(path: &Path, reason: String) -> Error {
    Error::Mesh {
        path: path.to_path_buf(),
        reason,
    }
}

impl Mesh {
    /// Validate, repair and centre a raw mesh scaled by `scale`.
    pub fn from_raw(raw: &RawMesh, scale: f64, path: &Path) -> Result<Mesh> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(merr(
                path,
                format!("scale {scale} must be positive and finite"),
            ));
        }
        let mut report = MeshReport {
            input_triangles: raw.triangles.len(),
            input_vertices: raw.vertices.len(),
            ..Default::default()
        };
        if let Some((i, v)) = raw
            .vertices
            .iter()
            .enumerate()
            .find(|(_, v)| !crate::math::finite3(v))
        {
            return Err(merr(
                path,
                format!("vertex {i} is not finite ({}, {}, {})", v.x, v.y, v.z),
            ));
        }
        let nv = raw.vertices.len() as u32;
        if let Some(t) = raw.triangles.iter().find(|t| t.iter().any(|&i| i >= nv)) {
            return Err(merr(
                path,
                format!("triangle {t:?} refers to a missing vertex"),
            ));
        }
        // Weld on a grid of 1e-9 of the bounding-box diagonal.
        let (mut lo, mut hi) = (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY));
        for v in &raw.vertices {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        let diag = (hi - lo).norm();
        if diag == 0.0 {
            return Err(merr(path, "all vertices coincide".into()));
        }
        let cell = diag * 1e-9;
        let mut map: HashMap<[i64; 3], u32> = HashMap::new();
        let mut verts: Vec<Vec3> = Vec::new();
        let remap: Vec<u32> = raw
            .vertices
            .iter()
            .map(|v| {
                let key = [
                    ((v.x - lo.x) / cell).round() as i64,
                    ((v.y - lo.y) / cell).round() as i64,
                    ((v.z - lo.z) / cell).round() as i64,
                ];
                *map.entry(key).or_insert_with(|| {
                    verts.push(*v * scale);
                    (verts.len() - 1) as u32
                })
            })
            .collect();
        report.welded_vertices = raw.vertices.len() - verts.len();
        let mut tris: Vec<[u32; 3]> = Vec::with_capacity(raw.triangles.len());
        let mut seen = std::collections::HashSet::new();
        let area_eps = (diag * scale * 1e-12).powi(2);
        for t in &raw.triangles {
            let t = [
                remap[t[0] as usize],
                remap[t[1] as usize],
                remap[t[2] as usize],
            ];
            let (a, b, c) = (
                verts[t[0] as usize],
                verts[t[1] as usize],
                verts[t[2] as usize],
            );
            if t[0] == t[1]
                || t[1] == t[2]
                || t[0] == t[2]
                || (b - a).cross(&(c - a)).norm_squared() <= area_eps
            {
                report.degenerate_removed += 1;
                continue;
            }
            let mut key = t;
            key.sort_unstable();
            if !seen.insert(key) {
                report.duplicates_removed += 1;
                continue;
            }
            tris.push(t);
        }
        if tris.is_empty() {
            return Err(merr(
                path,
                format!(
                    "all {} triangles are degenerate (zero area)",
                    raw.triangles.len()
                ),
            ));
        }
        orient(&mut tris, &verts, &mut report, path)?;
        // Centre of mass via signed tetrahedra.
        let (vol, com) = volume_and_centroid(&verts, &tris);
        if vol <= 0.0 {
            return Err(merr(
                path,
                format!("the closed surface encloses no volume ({vol:e} m^3)"),
            ));
        }
        for v in verts.iter_mut() {
            *v -= com;
        }
        let trimesh = TriMesh::with_flags(
            verts.iter().map(to_glam).collect(),
            tris,
            TriMeshFlags::ORIENTED | TriMeshFlags::HALF_EDGE_TOPOLOGY,
        )
        .map_err(|e| merr(path, format!("parry rejected the mesh: {e:?}")))?;
        Ok(Mesh {
            trimesh,
            volume: vol,
            report,
            offset: -com,
            grid: std::sync::OnceLock::new(),
        })
    }

    /// Lower bounds of the signed distance (see [`super::grid`]), made on first use.
    pub fn grid(&self) -> &DistanceGrid {
        self.grid
            .get_or_init(|| DistanceGrid::new(self.aabb(), |q| self.query(q).0))
    }

    /// The parry mesh.
    pub fn trimesh(&self) -> &TriMesh {
        &self.trimesh
    }
    /// Enclosed volume (m^3).
    pub fn volume(&self) -> f64 {
        self.volume
    }
    /// What validation found and repaired.
    pub fn report(&self) -> &MeshReport {
        &self.report
    }
    /// Translation added to the file's scaled coordinates to put the centre of mass at the
    /// origin.
    pub fn offset(&self) -> Vec3 {
        self.offset
    }
    /// Triangle count after repair.
    pub fn triangle_count(&self) -> usize {
        self.trimesh.indices().len()
    }
    /// Largest distance from the centre of mass to the surface (a vertex).
    pub fn max_radius(&self) -> f64 {
        self.trimesh
            .vertices()
            .iter()
            .map(|v| v.length())
            .fold(0.0, f64::max)
    }
    /// Axis-aligned extents (m).
    pub fn extents(&self) -> Vec3 {
        let (lo, hi) = self.aabb();
        hi - lo
    }
    /// Axis-aligned bounding box (min, max corners) in the object frame.
    pub fn aabb(&self) -> (Vec3, Vec3) {
        let a = self.trimesh.local_aabb();
        (from_glam(a.mins), from_glam(a.maxs))
    }

    /// Signed distance (negative inside), closest surface point and outward unit normal.
    pub fn query(&self, p: &Vec3) -> (f64, Vec3, Vec3) {
        let proj = self.trimesh.project_local_point(to_glam(p), false);
        let q = from_glam(proj.point);
        let d = (p - q).norm();
        let sign = if proj.is_inside { -1.0 } else { 1.0 };
        let normal = if d > 1e-12 {
            (p - q) * (sign / d)
        } else {
            let i = (proj.subshape as usize).min(self.trimesh.indices().len() - 1);
            let t = self.trimesh.triangle(i as u32);
            from_glam((t.b - t.a).cross(t.c - t.a).normalize())
        };
        (sign * d, q, normal)
    }
}

fn volume_and_centroid(v: &[Vec3], tris: &[[u32; 3]]) -> (f64, Vec3) {
    let mut vol = 0.0;
    let mut c = Vec3::zeros();
    for t in tris {
        let (a, b, d) = (v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]);
        let tv = a.dot(&b.cross(&d)) / 6.0;
        vol += tv;
        c += (a + b + d) * (tv / 4.0);
    }
    (vol, if vol != 0.0 { c / vol } else { Vec3::zeros() })
}

/// Make the winding consistent across shared edges, then turn each component outward.
fn orient(
    tris: &mut [[u32; 3]],
    verts: &[Vec3],
    report: &mut MeshReport,
    path: &Path,
) -> Result<()> {
    let key = |a: u32, b: u32| if a < b { (a, b) } else { (b, a) };
    let mut edges: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (i, t) in tris.iter().enumerate() {
        for k in 0..3 {
            edges.entry(key(t[k], t[(k + 1) % 3])).or_default().push(i);
        }
    }
    let boundary = edges.values().filter(|f| f.len() == 1).count();
    let nonmanifold = edges.values().filter(|f| f.len() > 2).count();
    if nonmanifold > 0 {
        return Err(merr(
            path,
            format!(
                "not a manifold surface: {nonmanifold} edges are shared by more than two triangles"
            ),
        ));
    }
    if boundary > 0 {
        return Err(merr(
            path,
            format!("not watertight: {boundary} boundary edges (the surface has holes), so inside and outside are undefined"),
        ));
    }
    let has = |t: &[u32; 3], a: u32, b: u32| (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b);
    let mut state = vec![0u8; tris.len()]; // 0 unvisited, 1 visited
    let mut component = vec![0usize; tris.len()];
    let mut ncomp = 0;
    for start in 0..tris.len() {
        if state[start] != 0 {
            continue;
        }
        state[start] = 1;
        component[start] = ncomp;
        let mut stack = vec![start];
        while let Some(i) = stack.pop() {
            let t = tris[i];
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                for &j in &edges[&key(a, b)] {
                    if j == i {
                        continue;
                    }
                    // A consistent neighbour traverses the shared edge as (b, a).
                    let consistent = has(&tris[j], b, a);
                    if state[j] == 0 {
                        if !consistent {
                            tris[j].swap(1, 2);
                            report.flipped += 1;
                        }
                        state[j] = 1;
                        component[j] = ncomp;
                        stack.push(j);
                    } else if !consistent {
                        return Err(merr(
                            path,
                            "the surface is not orientable (like a Moebius strip)".into(),
                        ));
                    }
                }
            }
        }
        ncomp += 1;
    }
    report.components = ncomp;
    // Turn each component with negative signed volume inside out.
    let mut vols = vec![0.0; ncomp];
    for (i, t) in tris.iter().enumerate() {
        let (a, b, c) = (
            verts[t[0] as usize],
            verts[t[1] as usize],
            verts[t[2] as usize],
        );
        vols[component[i]] += a.dot(&b.cross(&c));
    }
    for (i, t) in tris.iter_mut().enumerate() {
        if vols[component[i]] < 0.0 {
            t.swap(1, 2);
            report.flipped += 1;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_raw(flip_one: bool, drop_one: bool) -> RawMesh {
        // Unit cube [0,1]^3 as 12 outward triangles.
        let v: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        let mut t = vec![
            [0, 2, 1],
            [1, 2, 3], // z = 0
            [4, 5, 6],
            [5, 7, 6], // z = 1
            [0, 1, 4],
            [1, 5, 4], // y = 0
            [2, 6, 3],
            [3, 6, 7], // y = 1
            [0, 4, 2],
            [2, 4, 6], // x = 0
            [1, 3, 5],
            [3, 7, 5], // x = 1
        ];
        if flip_one {
            t[3].swap(1, 2);
        }
        if drop_one {
            t.pop();
        }
        RawMesh {
            vertices: v,
            triangles: t,
        }
    }

    #[test]
    fn cube_volume_centre_and_queries() {
        let m = Mesh::from_raw(&cube_raw(false, false), 2.0, Path::new("cube")).unwrap();
        assert!((m.volume() - 8.0).abs() < 1e-12);
        assert!((m.offset() - Vec3::new(-1.0, -1.0, -1.0)).norm() < 1e-12);
        let (d, q, n) = m.query(&Vec3::new(3.0, 0.0, 0.0));
        assert!((d - 2.0).abs() < 1e-12 && (q - Vec3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
        assert!((n - Vec3::x()).norm() < 1e-12);
        let (d, _, n) = m.query(&Vec3::new(0.0, 0.0, 0.5));
        assert!((d + 0.5).abs() < 1e-12, "inside: {d}");
        assert!((n - Vec3::z()).norm() < 1e-12);
        assert!((m.max_radius() - 3f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn repairs_winding_and_inside_out() {
        let m = Mesh::from_raw(&cube_raw(true, false), 1.0, Path::new("c")).unwrap();
        assert_eq!(m.report().flipped, 1);
        let mut inv = cube_raw(false, false);
        for t in inv.triangles.iter_mut() {
            t.swap(1, 2);
        }
        let m = Mesh::from_raw(&inv, 1.0, Path::new("c")).unwrap();
        assert_eq!(m.report().flipped, 12);
        assert!((m.volume() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn rejects_holes_nan_and_degenerate() {
        let e = Mesh::from_raw(&cube_raw(false, true), 1.0, Path::new("holey.stl"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("holey.stl")
                && e.contains("not watertight")
                && e.contains("3 boundary edges"),
            "{e}"
        );
        let mut nan = cube_raw(false, false);
        nan.vertices[3].y = f64::NAN;
        assert!(Mesh::from_raw(&nan, 1.0, Path::new("n"))
            .unwrap_err()
            .to_string()
            .contains("vertex 3 is not finite"));
        let deg = RawMesh {
            vertices: vec![Vec3::zeros(), Vec3::x(), Vec3::x() * 2.0],
            triangles: vec![[0, 1, 2], [0, 0, 1]],
        };
        let e = Mesh::from_raw(&deg, 1.0, Path::new("d"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("all 2 triangles are degenerate"), "{e}");
    }
}

//! Real meshes from `assets/objects` load, validate and answer surface queries.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use graspswarm::math::Vec3;
use graspswarm::object::{Object, Shape};

fn asset(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/objects")
        .join(name)
}

#[test]
fn ycb_meshes_load_watertight_with_sane_mass_properties() {
    for (name, tris, bbox) in [
        ("013_apple.stl", 2000, [0.075, 0.075, 0.072]),
        ("011_banana.stl", 2000, [0.109, 0.178, 0.037]),
        ("004_sugar_box.stl", 2000, [0.050, 0.094, 0.176]),
        ("040_large_marker.stl", 1000, [0.021, 0.121, 0.019]),
    ] {
        let o = Object::from_mesh_file(asset(name), 1.0).unwrap();
        let Shape::Mesh(m) = o.shape() else { panic!() };
        assert_eq!(m.triangle_count(), tris, "{name}");
        let e = m.extents();
        for k in 0..3 {
            assert!(
                (e[k] - bbox[k]).abs() < 1.5e-3,
                "{name}: extents {e} vs {bbox:?}"
            );
        }
        // Volume below the bounding box, above a fifth of it.
        let boxv = bbox[0] * bbox[1] * bbox[2];
        assert!(
            o.volume() < boxv && o.volume() > 0.2 * boxv,
            "{name}: {}",
            o.volume()
        );
        // The centre of mass is inside; far points are outside with the right distance bound.
        assert!(o.signed_distance(&Vec3::zeros()) < 0.0, "{name}");
        let far = Vec3::new(1.0, 0.0, 0.0);
        let d = o.signed_distance(&far);
        assert!(d > 1.0 - o.torque_scale() - 1e-9 && d < 1.0, "{name}: {d}");
    }
}

#[test]
fn mesh_distances_match_brute_force_over_all_triangles() {
    use parry3d_f64::query::PointQuery;
    let o = Object::from_mesh_file(asset("011_banana.stl"), 1.0).unwrap();
    let Shape::Mesh(m) = o.shape() else { panic!() };
    let tm = m.trimesh();
    let (lo, hi) = m.aabb();
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut inside = 0;
    for _ in 0..200 {
        let p = Vec3::new(
            lo.x - 0.02 + (hi.x - lo.x + 0.04) * rnd(),
            lo.y - 0.02 + (hi.y - lo.y + 0.04) * rnd(),
            lo.z - 0.02 + (hi.z - lo.z + 0.04) * rnd(),
        );
        let s = o.query(&p);
        let brute = (0..tm.indices().len() as u32)
            .map(|i| {
                let t = tm.triangle(i);
                let q = t
                    .project_local_point(glam::DVec3::new(p.x, p.y, p.z), false)
                    .point;
                ((q.x - p.x).powi(2) + (q.y - p.y).powi(2) + (q.z - p.z).powi(2)).sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            (s.distance.abs() - brute).abs() < 1e-12,
            "{p}: {} vs {brute}",
            s.distance
        );
        // The closest point is on the surface, and the normal is a unit vector.
        assert!(o.query(&s.point).distance.abs() < 1e-9);
        assert!((s.normal.norm() - 1.0).abs() < 1e-9);
        // Inside/outside against the generalised winding number (Van Oosterom and
        // Strackee solid angles): 1 inside a closed outward mesh, 0 outside.
        let w: f64 = (0..tm.indices().len() as u32)
            .map(|i| {
                let t = tm.triangle(i);
                let v = |q: glam::DVec3| Vec3::new(q.x, q.y, q.z) - p;
                let (a, b, c) = (v(t.a), v(t.b), v(t.c));
                let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
                let num = a.dot(&b.cross(&c));
                let den = la * lb * lc + a.dot(&b) * lc + b.dot(&c) * la + c.dot(&a) * lb;
                2.0 * num.atan2(den)
            })
            .sum::<f64>()
            / (4.0 * std::f64::consts::PI);
        if s.distance.abs() > 1e-6 {
            assert_eq!(
                s.distance < 0.0,
                w > 0.5,
                "{p}: distance {} winding {w}",
                s.distance
            );
        }
        if s.distance < 0.0 {
            inside += 1;
        }
    }
    assert!(inside > 0, "some random points fall inside the banana");
}

#[test]
fn robosuite_meshes_load_watertight_with_the_volume_of_their_triangles() {
    // Both robosuite meshes are closed once their duplicated vertices are welded; the volume
    // is checked against the divergence theorem over the file's own triangles (binary STL
    // read here: 80-byte header, a count, 50 bytes per triangle).
    for (name, triangles) in [("lemon.stl", 528), ("bread.stl", 104)] {
        let o = Object::from_mesh_file(asset(name), 1.0).unwrap_or_else(|e| panic!("{e}"));
        let bytes = std::fs::read(asset(name)).unwrap();
        let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
        assert_eq!(n, triangles, "{name}");
        let f = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as f64;
        let volume: f64 = (0..n)
            .map(|t| {
                let v = |k: usize| {
                    let at = 84 + 50 * t + 12 + 12 * k;
                    [f(at), f(at + 4), f(at + 8)]
                };
                let (a, b, c) = (v(0), v(1), v(2));
                let cross = [
                    b[1] * c[2] - b[2] * c[1],
                    b[2] * c[0] - b[0] * c[2],
                    b[0] * c[1] - b[1] * c[0],
                ];
                (a[0] * cross[0] + a[1] * cross[1] + a[2] * cross[2]) / 6.0
            })
            .sum();
        let rel = (o.volume() - volume.abs()).abs() / volume.abs();
        assert!(rel < 1e-9, "{name}: volume {} against {volume}", o.volume());
    }
}

//! Objects to grasp: a shape, a pose, a mass, a friction coefficient.
//!
//! The object frame has its origin at the centre of mass (meshes are re-centred on load, see
//! [`mesh`]); the object's pose maps it to the world. The default torque scale is the
//! largest centre-of-mass-to-surface distance, as GraspIt uses. The paper's objects are built
//! in by name:
//!
//! | name | shape |
//! |---|---|
//! | `sphere` | diameter 5 cm |
//! | `cube` | side 7 cm |
//! | `barrel` | height 7 cm, end diameter 4.4 cm, mid-height diameter 5.6 cm (parabolic bulge) |
//! | `cylinder` | diameter 5 cm, height 10 cm |
//!
//! Mass defaults to density x volume with 500 kg/m^3 (wood); friction to 0.5.
//!
//! ```
//! use graspswarm::object::Object;
//! use graspswarm::math::Vec3;
//! let sphere = Object::builtin("sphere").unwrap();
//! let s = sphere.query(&Vec3::new(0.05, 0.0, 0.0));
//! assert!((s.distance - 0.025).abs() < 1e-12);
//! assert!((s.normal - Vec3::x()).norm() < 1e-12);
//! ```

pub mod grid;
pub mod mesh;
pub mod mesh_io;
pub mod segment_mesh;
mod shape;

pub use shape::{Shape, SurfacePoint};

use crate::error::{Error, Result};
use crate::math::{Iso3, Real, Vec3};
use parry3d_f64::shape::SharedShape;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Default density (kg/m^3) when no mass is given.
pub const DEFAULT_DENSITY: Real = 500.0;
/// Default Coulomb friction coefficient.
pub const DEFAULT_FRICTION: Real = 0.5;
/// Names of the built-in objects.
pub const BUILTIN_OBJECTS: [&str; 4] = ["sphere", "cube", "barrel", "cylinder"];

/// An object to grasp.
#[derive(Debug, Clone)]
pub struct Object {
    name: String,
    shape: Shape,
    pose: Iso3,
    /// The pose's rotation as a matrix, for fast point transforms.
    rot: crate::math::Mat3,
    /// Whether that is the identity (queries skip the products).
    unrotated: bool,
    mass: Real,
    friction: Real,
    torque_scale: Real,
    source: Option<PathBuf>,
    /// The uniform scale it was made with: from the file's units for a mesh, from the
    /// built-in size for a scaled primitive (1 otherwise). Stored with a run.
    scale: Real,
    /// Parry's version of the shape (for link geometry queries), in the object frame.
    parry: SharedShape,
    parry_local: Iso3,
}

fn invalid(reason: String) -> Error {
    Error::InvalidObject { reason }
}

fn positive(what: &str, v: Real) -> Result<Real> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(format!(
            "{what} must be positive and finite, got {v}"
        )))
    }
}

impl Object {
    /// A built-in object by name (see the module table).
    pub fn builtin(name: &str) -> Result<Object> {
        let shape = match name {
            "sphere" => Shape::Sphere { radius: 0.025 },
            "cube" => Shape::Cuboid {
                half_extents: Vec3::repeat(0.035),
            },
            "barrel" => Shape::Barrel {
                end_radius: 0.022,
                mid_radius: 0.028,
                half_height: 0.035,
            },
            "cylinder" => Shape::Cylinder {
                radius: 0.025,
                half_height: 0.05,
            },
            _ => {
                return Err(Error::UnknownName {
                    kind: "object",
                    name: name.to_string(),
                    known: BUILTIN_OBJECTS.join(", "),
                })
            }
        };
        Object::new(name, shape)
    }

    /// An object from a shape, with the default density and friction, at the world origin.
    pub fn new(name: &str, shape: Shape) -> Result<Object> {
        match &shape {
            Shape::Sphere { radius } => {
                positive("sphere radius", *radius)?;
            }
            Shape::Cuboid { half_extents } => {
                for h in half_extents.iter() {
                    positive("cuboid half extent", *h)?;
                }
            }
            Shape::Cylinder {
                radius,
                half_height,
            } => {
                positive("cylinder radius", *radius)?;
                positive("cylinder half height", *half_height)?;
            }
            Shape::Barrel {
                end_radius,
                mid_radius,
                half_height,
            } => {
                positive("barrel end radius", *end_radius)?;
                positive("barrel mid radius", *mid_radius)?;
                positive("barrel half height", *half_height)?;
                if mid_radius < end_radius {
                    return Err(invalid(format!(
                        "barrel mid radius {mid_radius} is smaller than its end radius {end_radius} (the bulge must be outward)"
                    )));
                }
            }
            Shape::Mesh(_) => {}
        }
        let (parry, parry_local) = parry_shape(&shape)?;
        let mass = DEFAULT_DENSITY * shape.volume();
        let torque_scale = shape.max_radius();
        Ok(Object {
            name: name.to_string(),
            shape,
            pose: Iso3::identity(),
            rot: crate::math::Mat3::identity(),
            unrotated: true,
            mass,
            friction: DEFAULT_FRICTION,
            torque_scale,
            source: None,
            scale: 1.0,
            parry,
            parry_local,
        })
    }

    /// Load a mesh object from an OBJ, STL or PLY file, scaled by `scale` (file units to
    /// metres), re-centred at its centre of mass.
    pub fn from_mesh_file(path: impl AsRef<Path>, scale: Real) -> Result<Object> {
        let path = path.as_ref();
        let raw = mesh_io::read_mesh(path)?;
        let m = mesh::Mesh::from_raw(&raw, scale, path)?;
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("mesh")
            .to_string();
        let mut o = Object::new(&name, Shape::Mesh(Arc::new(m)))?;
        o.source = Some(path.to_path_buf());
        o.scale = scale;
        Ok(o)
    }

    /// A built-in name or a mesh file path.
    pub fn from_name_or_file(spec: &str, scale: Real) -> Result<Object> {
        if BUILTIN_OBJECTS.contains(&spec) {
            let o = Object::builtin(spec)?;
            // A NaN scale is not 1 and fails `scaled`'s check.
            if (scale - 1.0).abs() > 0.0 || scale.is_nan() {
                return o.scaled(scale);
            }
            return Ok(o);
        }
        let p = Path::new(spec);
        if p.extension().is_none() && !p.exists() {
            return Err(Error::UnknownName {
                kind: "object",
                name: spec.to_string(),
                known: format!("{}, or a .obj/.stl/.ply file", BUILTIN_OBJECTS.join(", ")),
            });
        }
        Object::from_mesh_file(p, scale)
    }

    /// A primitive scaled uniformly (mass follows the density).
    pub fn scaled(&self, s: Real) -> Result<Object> {
        positive("scale", s)?;
        let shape = match &self.shape {
            Shape::Sphere { radius } => Shape::Sphere { radius: radius * s },
            Shape::Cuboid { half_extents } => Shape::Cuboid {
                half_extents: half_extents * s,
            },
            Shape::Cylinder {
                radius,
                half_height,
            } => Shape::Cylinder {
                radius: radius * s,
                half_height: half_height * s,
            },
            Shape::Barrel {
                end_radius,
                mid_radius,
                half_height,
            } => Shape::Barrel {
                end_radius: end_radius * s,
                mid_radius: mid_radius * s,
                half_height: half_height * s,
            },
            Shape::Mesh(_) => {
                return Err(invalid(
                    "scale a mesh when loading it (Object::from_mesh_file)".into(),
                ))
            }
        };
        let mut o = Object::new(&self.name, shape)?.with_pose(self.pose);
        o.friction = self.friction;
        o.scale = self.scale * s;
        Ok(o)
    }

    /// Set the mass (kg).
    pub fn with_mass(mut self, mass: Real) -> Result<Object> {
        self.mass = positive("mass", mass)?;
        Ok(self)
    }
    /// Set the mass from a density (kg/m^3).
    pub fn with_density(mut self, density: Real) -> Result<Object> {
        self.mass = positive("density", density)? * self.shape.volume();
        Ok(self)
    }
    /// Set the friction coefficient (>= 0).
    pub fn with_friction(mut self, mu: Real) -> Result<Object> {
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(invalid(format!(
                "friction coefficient must be >= 0 and finite, got {mu}"
            )));
        }
        self.friction = mu;
        Ok(self)
    }
    /// Place the object (world from object frame).
    pub fn with_pose(mut self, pose: Iso3) -> Object {
        self.pose = pose;
        self.rot = pose.rotation.to_rotation_matrix().into_inner();
        self.unrotated = self.rot == crate::math::Mat3::identity();
        self
    }

    /// Name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Shape.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }
    /// Pose (world from object frame, origin at the centre of mass).
    pub fn pose(&self) -> &Iso3 {
        &self.pose
    }
    /// Mass (kg).
    pub fn mass(&self) -> Real {
        self.mass
    }
    /// Friction coefficient.
    pub fn friction(&self) -> Real {
        self.friction
    }
    /// Centre of mass in the world.
    pub fn center_of_mass(&self) -> Vec3 {
        self.pose.translation.vector
    }
    /// The uniform scale it was made with (1 for a built-in at its own size; for a mesh, the
    /// file's units to metres).
    ///
    /// ```
    /// use graspswarm::object::Object;
    /// let big = Object::from_name_or_file("sphere", 2.0).unwrap();
    /// assert_eq!((big.scale(), Object::builtin("cube").unwrap().scale()), (2.0, 1.0));
    /// ```
    pub fn scale(&self) -> Real {
        self.scale
    }

    /// Default torque scale: largest distance from the centre of mass to the surface (m).
    pub fn torque_scale(&self) -> Real {
        self.torque_scale
    }
    /// The file it was loaded from.
    pub fn source(&self) -> Option<&Path> {
        self.source.as_deref()
    }
    /// Volume (m^3).
    pub fn volume(&self) -> Real {
        self.shape.volume()
    }

    /// Surface query at a world point: signed distance, closest surface point and outward
    /// normal, in the world.
    pub fn query(&self, p: &Vec3) -> SurfacePoint {
        let t = &self.pose.translation.vector;
        if let Shape::Sphere { radius } = self.shape {
            // Rotation-invariant: no need to rotate into the object frame and back (the same
            // numbers as doing so with the identity rotation).
            let d = p - t;
            let l = d.norm();
            let n = if l > 1e-300 {
                d / l
            } else {
                self.rot * Vec3::z()
            };
            return SurfacePoint {
                distance: l - radius,
                point: n * radius + t,
                normal: n,
            };
        }
        if self.unrotated {
            // Unrotated (the built-in objects): the products with the identity skipped.
            let s = self.shape.query(&(p - t));
            return SurfacePoint {
                distance: s.distance,
                point: s.point + t,
                normal: s.normal,
            };
        }
        let local = self.rot.tr_mul(&(p - t));
        let s = self.shape.query(&local);
        SurfacePoint {
            distance: s.distance,
            point: self.rot * s.point + t,
            normal: self.rot * s.normal,
        }
    }

    /// Signed distance from a world point to the surface (negative inside).
    pub fn signed_distance(&self, p: &Vec3) -> Real {
        self.query(p).distance
    }

    /// A lower bound of [`Object::signed_distance`], cheap for meshes (from
    /// [`grid::DistanceGrid`]; within a grid spacing of the distance near the mesh); the exact
    /// distance for the other shapes, whose queries are cheap.
    pub fn signed_distance_bound(&self, p: &Vec3) -> Real {
        match &self.shape {
            Shape::Mesh(m) => m.grid().point_bound(&self.to_local(p)),
            _ => self.query(p).distance,
        }
    }

    /// [`Object::signed_distance`] where it is at most `max_gap`, else a lower bound above
    /// `max_gap` (all that conservative advancement needs).
    pub fn signed_distance_within(&self, p: &Vec3, max_gap: Real) -> Real {
        if let Shape::Mesh(m) = &self.shape {
            let bound = m.grid().point_bound(&self.to_local(p));
            if bound > max_gap {
                return bound;
            }
        }
        self.query(p).distance
    }

    /// The pose's rotation as a matrix.
    pub(crate) fn rot(&self) -> &crate::math::Mat3 {
        &self.rot
    }

    /// Parry's version of the shape, in the object frame (placed by [`Object::parry_local`]).
    pub(crate) fn parry(&self) -> &SharedShape {
        &self.parry
    }

    /// Where parry's shape sits in the object frame.
    pub(crate) fn parry_local(&self) -> &Iso3 {
        &self.parry_local
    }

    /// A world point in the object frame.
    pub(crate) fn to_local(&self, p: &Vec3) -> Vec3 {
        self.rot.tr_mul(&(p - self.pose.translation.vector))
    }
}

fn parry_shape(shape: &Shape) -> Result<(SharedShape, Iso3)> {
    let id = Iso3::identity();
    Ok(match shape {
        Shape::Sphere { radius } => (SharedShape::ball(*radius), id),
        Shape::Cuboid { half_extents } => (
            SharedShape::cuboid(half_extents.x, half_extents.y, half_extents.z),
            id,
        ),
        // parry's cylinder runs along y; turn it onto z.
        Shape::Cylinder {
            radius,
            half_height,
        } => (
            SharedShape::cylinder(*half_height, *radius),
            Iso3::rotation(Vec3::x() * std::f64::consts::FRAC_PI_2),
        ),
        Shape::Barrel { .. } => {
            // An inscribed polytope with vertices on the exact surface (64 x 33), used only
            // for box-shaped link geometry; points and capsules use the exact surface.
            let mut pts = Vec::new();
            let (n_around, n_up) = (64, 33);
            let s = shape.extents();
            for i in 0..n_up {
                let z = -s.z / 2.0 + s.z * i as Real / (n_up - 1) as Real;
                let probe = shape.query(&Vec3::new(1.0, 0.0, z));
                let r = probe.point.x.max(0.0);
                for j in 0..n_around {
                    let a = std::f64::consts::TAU * j as Real / n_around as Real;
                    pts.push(glam::DVec3::new(r * a.cos(), r * a.sin(), z));
                }
            }
            let hull = SharedShape::convex_hull(&pts)
                .ok_or_else(|| invalid("barrel hull failed".into()))?;
            (hull, id)
        }
        Shape::Mesh(_) => (SharedShape::ball(1e-3), id), // unused: meshes answer through their TriMesh
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{rpy, Point3};
    use nalgebra as na;

    #[test]
    fn builtins_and_unknown_names() {
        for n in BUILTIN_OBJECTS {
            let o = Object::builtin(n).unwrap();
            assert!(o.mass() > 0.0 && o.torque_scale() > 0.0);
        }
        let e = Object::builtin("teapot").unwrap_err().to_string();
        assert!(e.contains("teapot") && e.contains("sphere"), "{e}");
        let e = Object::from_name_or_file("teapot", 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown object 'teapot'"), "{e}");
        let s = Object::builtin("sphere").unwrap();
        assert!(
            (s.mass() - 500.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.025f64.powi(3)).abs() < 1e-12
        );
        assert!((s.torque_scale() - 0.025).abs() < 1e-15);
    }

    #[test]
    fn bad_parameters_are_errors() {
        for scale in [f64::NAN, 0.0, -2.0, f64::INFINITY] {
            let e = Object::from_name_or_file("sphere", scale)
                .unwrap_err()
                .to_string();
            assert!(e.contains("scale must be positive and finite"), "{e}");
        }
        assert!(Object::new("s", Shape::Sphere { radius: -1.0 }).is_err());
        assert!(Object::new("s", Shape::Sphere { radius: f64::NAN }).is_err());
        assert!(Object::builtin("sphere")
            .unwrap()
            .with_friction(-0.1)
            .is_err());
        assert!(Object::builtin("sphere").unwrap().with_mass(0.0).is_err());
        assert!(Object::new(
            "b",
            Shape::Barrel {
                end_radius: 0.03,
                mid_radius: 0.02,
                half_height: 0.1
            }
        )
        .is_err());
    }

    #[test]
    fn pose_moves_queries_rigidly() {
        let pose = Iso3::from_parts(na::Translation3::new(0.1, 0.2, 0.3), rpy(0.3, 0.2, 0.1));
        let c = Object::builtin("cube").unwrap().with_pose(pose);
        let local = Vec3::new(0.05, 0.01, -0.02);
        let world = pose.transform_point(&Point3::from(local)).coords;
        let s = c.query(&world);
        assert!((s.distance - 0.015).abs() < 1e-12);
        assert!((s.normal - pose.rotation * Vec3::x()).norm() < 1e-12);
    }

    /// An unrotated object's queries skip the products with the identity: the same values
    /// as making them (compared as numbers: only a zero's sign could differ), and a rotated
    /// object's are those of its frame.
    #[test]
    #[allow(clippy::float_cmp)] // the same values, exactly
    fn unrotated_queries_are_those_of_the_identity_rotation() {
        use crate::math::rpy;
        use rand::{RngExt, SeedableRng};
        let mut rng = crate::math::SwarmRng::seed_from_u64(23);
        for name in ["cube", "barrel", "cylinder"] {
            let at = Iso3::translation(0.01, -0.02, 0.03);
            let o = Object::builtin(name).unwrap().with_pose(at);
            assert!(o.unrotated);
            let turn = rpy(0.3, -0.2, 1.1);
            let r = Object::builtin(name)
                .unwrap()
                .with_pose(Iso3::from_parts(at.translation, turn));
            assert!(!r.unrotated);
            for _ in 0..500 {
                let p = Vec3::new(rng.random(), rng.random(), rng.random()) * 0.12
                    - Vec3::new(0.05, 0.08, 0.03);
                let q = o.query(&p);
                let t = at.translation.vector;
                let s = o
                    .shape
                    .query(&crate::math::Mat3::identity().tr_mul(&(p - t)));
                assert_eq!(q.distance, s.distance);
                assert_eq!(q.point, crate::math::Mat3::identity() * s.point + t);
                assert_eq!(q.normal, crate::math::Mat3::identity() * s.normal);
                // Rotated: the query of the point in the object's frame, carried back.
                let qr = r.query(&p);
                let local = turn.inverse() * (p - t);
                let sr = r.shape.query(&local);
                assert!((qr.distance - sr.distance).abs() < 1e-15);
                assert!((qr.point - (turn * sr.point + t)).norm() < 1e-15);
            }
        }
    }
}

//! Plain records the database stores and returns: hands, objects, runs, history rows, grasps.
//! They are serde types, so `db export --format json` and `plan --out` write them as they are.

use crate::error::Result;
use crate::hand::Hand;
use crate::math::{Iso3, Real};
use crate::object::{Object, Shape};
use crate::quality::input::ContactsFile;
use serde::{Deserialize, Serialize};

/// 64-bit FNV-1a over bytes: the content identity of hands and objects (stable across
/// platforms and versions, unlike `std`'s hasher).
pub fn fnv1a(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for b in *part {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        // Separate parts so ("ab", "c") and ("a", "bc") differ.
        h ^= 0xff;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// A hand, identified by the hash of its description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandRecord {
    /// FNV-1a of the TOML description, hex.
    pub hash: String,
    /// Name.
    pub name: String,
    /// File it came from (`None` for built-ins).
    pub source: Option<String>,
    /// Names of the driven variables, in configuration order.
    pub dof_names: Vec<String>,
    /// Number of fingers.
    pub fingers: usize,
    /// The full description (TOML), enough to rebuild the hand.
    pub description: String,
}

impl HandRecord {
    /// The record of a hand.
    pub fn from_hand(hand: &Hand, source: Option<&str>) -> HandRecord {
        let description = hand.to_toml();
        HandRecord {
            hash: format!("{:016x}", fnv1a(&[description.as_bytes()])),
            name: hand.name().to_string(),
            source: source.map(str::to_string),
            dof_names: hand.dofs().iter().map(|d| d.name.clone()).collect(),
            fingers: hand.fingers().len(),
            description,
        }
    }

    /// The hand again, from its stored description.
    pub fn to_hand(&self) -> Result<Hand> {
        Hand::from_toml_str(
            &self.description,
            format!("<hand {} in database>", self.name),
        )
    }
}

/// An object, identified by its geometry (the mesh file's bytes, or the primitive's
/// dimensions), its scale, and its mass and friction (which every force metric uses).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectRecord {
    /// Content hash, hex.
    pub hash: String,
    /// Name.
    pub name: String,
    /// Mesh file (`None` for primitives).
    pub source: Option<String>,
    /// `sphere`, `cuboid`, `cylinder`, `barrel` or `mesh`.
    pub kind: String,
    /// Scale applied to the file's coordinates (1 for primitives).
    pub scale: Real,
    /// Bounding-box size (m).
    pub size: [Real; 3],
    /// Volume (m^3).
    pub volume: Real,
    /// Mass (kg).
    pub mass: Real,
    /// Friction coefficient.
    pub mu: Real,
    /// Torque scale rho (m).
    pub torque_scale: Real,
}

impl ObjectRecord {
    /// The record of an object (with [`Object::scale`]); a mesh object's file is read for
    /// its hash.
    pub fn from_object(object: &Object) -> Result<ObjectRecord> {
        let scale = object.scale();
        let shape = object.shape();
        let geometry: Vec<u8> = match (object.source(), shape) {
            (Some(path), Shape::Mesh(_)) => {
                std::fs::read(path).map_err(|source| crate::Error::Io {
                    path: path.to_path_buf(),
                    source,
                })?
            }
            _ => format!("{}:{:?}", shape.kind(), shape.extents().as_slice()).into_bytes(),
        };
        let phys = format!("{scale:e} {:e} {:e}", object.mass(), object.friction());
        let e = shape.extents();
        Ok(ObjectRecord {
            hash: format!("{:016x}", fnv1a(&[&geometry, phys.as_bytes()])),
            name: object.name().to_string(),
            source: object.source().map(|p| p.display().to_string()),
            kind: shape.kind().to_string(),
            scale,
            size: [e.x, e.y, e.z],
            volume: object.volume(),
            mass: object.mass(),
            mu: object.friction(),
            torque_scale: object.torque_scale(),
        })
    }

    /// The object again: its mesh file read at its scale (an error if the file is gone), or
    /// the built-in primitive of its name; with its mass and friction.
    pub fn to_object(&self) -> Result<Object> {
        let base = match &self.source {
            Some(path) => Object::from_mesh_file(path, self.scale)?,
            None => Object::builtin(&self.name)?,
        };
        base.with_mass(self.mass)?.with_friction(self.mu)
    }
}

/// What a run is, written when it starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Tool version.
    pub version: String,
    /// The full command line.
    pub command: String,
    /// The whole configuration, as JSON text.
    pub config: String,
    /// Seed.
    pub seed: u64,
    /// Algorithm name.
    pub algorithm: String,
    /// Swarm size.
    pub particles: usize,
    /// Iterations.
    pub iterations: usize,
    /// Objective names.
    pub objectives: Vec<String>,
    /// Hypervolume reference point (objective space), if any.
    pub reference: Option<Vec<Real>>,
}

/// One observer call of a run: the convergence history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    /// Completed iterations.
    pub iteration: usize,
    /// Evaluations so far.
    pub evaluations: usize,
    /// Archive size.
    pub archive_size: usize,
    /// Feasible archive members.
    pub feasible: usize,
    /// Hypervolume of the feasible archive against the run's reference point.
    pub hypervolume: Option<Real>,
    /// Best value per objective over the feasible archive (empty when none is feasible).
    pub best: Vec<Real>,
    /// Objective vectors of the archive (feasible ones first), for later indicators.
    pub front: Vec<Vec<Real>>,
    /// The best archive member at this iteration (least violation, then first objective).
    pub snapshot: Option<GraspRecord>,
}

/// The wrist pose: translation and unit quaternion (w, x, y, z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WristRecord {
    /// Translation (m).
    pub xyz: [Real; 3],
    /// Rotation quaternion, w first.
    pub quat_wxyz: [Real; 4],
}

impl WristRecord {
    /// From an isometry.
    pub fn from_iso(iso: &Iso3) -> WristRecord {
        let q = iso.rotation.quaternion();
        let t = iso.translation.vector;
        WristRecord {
            xyz: [t.x, t.y, t.z],
            quat_wxyz: [q.w, q.i, q.j, q.k],
        }
    }

    /// Back to an isometry.
    pub fn to_iso(&self) -> Iso3 {
        let [w, x, y, z] = self.quat_wxyz;
        Iso3::from_parts(
            nalgebra::Translation3::new(self.xyz[0], self.xyz[1], self.xyz[2]),
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z)),
        )
    }
}

/// One quality metric of a grasp.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetricRecord {
    /// Metric name.
    pub metric: String,
    /// Value (`None` when undefined).
    pub value: Option<Real>,
    /// `ok`, `not_force_closure`, `infeasible`, `inaccurate` or `not_applicable`.
    pub status: String,
}

/// A grasp: configuration, contacts, feasibility, rank and every metric.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspRecord {
    /// Database id (when read back).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<i64>,
    /// Run that stored it (when read back).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run: Option<i64>,
    /// Hand name (when read back or exported).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand: Option<String>,
    /// Object name (when read back or exported).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object: Option<String>,
    /// Driven variables (rad), in the hand's order.
    pub dofs: Vec<Real>,
    /// Wrist pose (world from palm).
    pub wrist: WristRecord,
    /// Contacts with the object's centre, mass and torque scale: a file that
    /// `graspswarm quality --contacts` accepts as it is.
    pub quality_input: ContactsFile,
    /// Finger name of each contact.
    pub fingers: Vec<String>,
    /// True when every constraint holds.
    pub feasible: bool,
    /// Constraint violation (0 when feasible).
    pub violation: Real,
    /// Objective values of the run (minimised form).
    pub objectives: Vec<Real>,
    /// Pareto rank within its run (0 = non-dominated).
    pub pareto_rank: usize,
    /// Every quality metric.
    pub metrics: Vec<MetricRecord>,
}

impl GraspRecord {
    /// The value of a metric, if stored and defined.
    pub fn metric(&self, name: &str) -> Option<Real> {
        self.metrics
            .iter()
            .find(|m| m.metric == name)
            .and_then(|m| m.value)
    }

    /// The near-duplicate key: the configuration rounded to [`DOF_TOLERANCE`] rad and
    /// [`WRIST_TOLERANCE`] (m, and quaternion components), hashed. Two grasps of the same hand
    /// and object with the same key are stored once.
    pub fn config_key(&self) -> i64 {
        let mut bytes = Vec::with_capacity(8 * (self.dofs.len() + 7));
        let mut push = |v: Real, tol: Real| {
            let q = (v / tol).round() as i64;
            bytes.extend_from_slice(&q.to_le_bytes());
        };
        for d in &self.dofs {
            push(*d, DOF_TOLERANCE);
        }
        for t in self.wrist.xyz {
            push(t, WRIST_TOLERANCE);
        }
        // q and -q are the same rotation: make w (or the first non-zero component) positive.
        let q = self.wrist.quat_wxyz;
        let sign = match q.iter().find(|c| c.abs() > 1e-12) {
            Some(c) if *c < 0.0 => -1.0,
            _ => 1.0,
        };
        for c in q {
            push(sign * c, WRIST_TOLERANCE);
        }
        fnv1a(&[&bytes]) as i64
    }
}

/// Near-duplicate tolerance on driven variables (rad).
pub const DOF_TOLERANCE: Real = 1e-4;
/// Near-duplicate tolerance on the wrist (m, and unit-quaternion components).
pub const WRIST_TOLERANCE: Real = 1e-5;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_matches_the_published_test_vectors() {
        // FNV-1a 64 of "a" is 0xaf63dc4c8601ec8c; our part separator then mixes 0xff.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        h ^= u64::from(b'a');
        h = h.wrapping_mul(0x0100_0000_01b3);
        assert_eq!(h, 0xaf63_dc4c_8601_ec8c);
        assert_ne!(fnv1a(&[b"ab", b"c"]), fnv1a(&[b"a", b"bc"]));
    }

    #[test]
    fn wrist_round_trips_and_key_ignores_quaternion_sign() {
        let iso = Iso3::new(
            crate::math::Vec3::new(0.1, -0.2, 0.3),
            crate::math::Vec3::new(0.3, 0.2, -0.1),
        );
        let w = WristRecord::from_iso(&iso);
        assert!((w.to_iso().to_homogeneous() - iso.to_homogeneous()).norm() < 1e-12);
        let mk = |q: [Real; 4]| GraspRecord {
            id: None,
            run: None,
            hand: None,
            object: None,
            dofs: vec![0.1, 0.2],
            wrist: WristRecord {
                xyz: w.xyz,
                quat_wxyz: q,
            },
            quality_input: ContactsFile {
                center: None,
                torque_scale: None,
                mass: None,
                gravity: None,
                contacts: vec![],
            },
            fingers: vec![],
            feasible: true,
            violation: 0.0,
            objectives: vec![],
            pareto_rank: 0,
            metrics: vec![],
        };
        let q = w.quat_wxyz;
        let a = mk(q);
        let b = mk([-q[0], -q[1], -q[2], -q[3]]);
        assert_eq!(a.config_key(), b.config_key());
        let mut c = a.clone();
        c.dofs[0] += 3.0 * DOF_TOLERANCE;
        assert_ne!(a.config_key(), c.config_key());
        let mut d = a.clone();
        d.dofs[0] += 1e-7;
        assert_eq!(a.config_key(), d.config_key());
    }

    /// A hand and an object rebuilt from their records are the same hand and object: the
    /// same records again (hashes of the description, and of the geometry, mass and
    /// friction).
    #[test]
    fn hands_and_objects_come_back_from_their_records() {
        let hand = crate::hand::human::human_hand();
        let record = HandRecord::from_hand(&hand, None);
        let again = record.to_hand().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(HandRecord::from_hand(&again, None), record);
        assert_eq!(again.dof_count(), hand.dof_count());
        let object = (Object::builtin("cube").and_then(|o| o.with_mass(0.3)))
            .and_then(|o| o.with_friction(0.7))
            .unwrap_or_else(|e| panic!("{e}"));
        let record = ObjectRecord::from_object(&object).unwrap_or_else(|e| panic!("{e}"));
        let again = record.to_object().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(ObjectRecord::from_object(&again).ok(), Some(record.clone()));
        assert!((again.mass() - 0.3).abs() < 1e-15 && (again.friction() - 0.7).abs() < 1e-15);
        // A mesh whose file is gone is an error naming it.
        let gone = ObjectRecord {
            source: Some("/nonexistent/apple.obj".into()),
            ..record
        };
        let err = gone
            .to_object()
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(err.contains("/nonexistent/apple.obj"), "{err}");
    }
}

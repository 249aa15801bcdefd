//! The hand description file (TOML), a plain serde DTO that [`Hand`] round-trips through.
//!
//! Lengths are metres, angles are degrees and say so (`_deg`). Unknown keys are errors.
//!
//! ```toml
//! name = "two-link"
//! [palm]
//! geometry = [{ box = { center = [0.0, 0.0, -0.01], half_extents = [0.04, 0.04, 0.01] } }]
//!
//! [[finger]]
//! name = "f"
//! base = { xyz = [0.04, 0.0, 0.0], rpy_deg = [0.0, 0.0, 0.0] }
//! tip = { point = [0.0, 0.0, 0.0], normal = [0.0, 1.0, 0.0], radius = 0.008 }
//!
//! [[finger.joint]]
//! name = "f_mcp"
//! dh = { a = 0.05, alpha_deg = 0.0, d = 0.0, theta_deg = 0.0 }
//! min_deg = 0.0
//! max_deg = 90.0
//! geometry = [{ capsule = { a = [-0.05, 0.0, 0.0], b = [0.0, 0.0, 0.0], radius = 0.009 } }]
//!
//! [[finger.joint]]
//! name = "f_dip"
//! origin = { xyz = [0.03, 0.0, 0.0], rpy_deg = [0.0, 0.0, 0.0] }
//! axis = [0.0, 0.0, 1.0]
//! min_deg = 0.0
//! max_deg = 60.0
//! coupling = { dof = "f_mcp", ratio = 0.5 }
//! ```
//!
//! ```
//! # use graspswarm::hand::Hand;
//! let text = r#"
//! name = "one"
//! [[finger]]
//! name = "f"
//! tip = { point = [0.0, 0.0, 0.0], normal = [0.0, 1.0, 0.0], radius = 0.0 }
//! [[finger.joint]]
//! name = "j"
//! dh = { a = 0.05 }
//! min_deg = 0.0
//! max_deg = 90.0
//! "#;
//! let hand = Hand::from_toml_str(text, "one.toml").unwrap();
//! assert_eq!(hand.dof_count(), 1);
//! let again = Hand::from_toml_str(&hand.to_toml(), "again.toml").unwrap();
//! assert_eq!(again.dof_count(), 1);
//! ```

use super::{CloseDirection, Dof, Drive, Finger, Fingertip, Geometry, Hand, Joint, JointFrame};
use crate::error::{Error, Result};
use crate::math::{Iso3, Real, UnitVec3, Vec3};
use nalgebra as na;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A whole hand file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandDescription {
    /// Hand name.
    pub name: String,
    /// Palm geometry.
    #[serde(default)]
    pub palm: PalmDesc,
    /// Fingers.
    pub finger: Vec<FingerDesc>,
}

/// The palm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PalmDesc {
    /// Collision geometry in the palm frame.
    #[serde(default)]
    pub geometry: Vec<GeometryDesc>,
}

/// A rigid transform: translation (m) then roll, pitch, yaw (degrees, URDF convention).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct OriginDesc {
    /// Translation (m).
    #[serde(default)]
    pub xyz: [Real; 3],
    /// Roll, pitch, yaw (degrees).
    #[serde(default)]
    pub rpy_deg: [Real; 3],
}

/// A finger.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FingerDesc {
    /// Name.
    pub name: String,
    /// Palm to finger base.
    #[serde(default)]
    pub base: OriginDesc,
    /// Fingertip site in the last link's frame.
    pub tip: FingertipDesc,
    /// Joints from base to tip.
    pub joint: Vec<JointDesc>,
}

/// Fingertip site.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FingertipDesc {
    /// Pad centre (m).
    pub point: [Real; 3],
    /// Pad normal (normalised on load).
    pub normal: [Real; 3],
    /// Pad radius (m).
    #[serde(default)]
    pub radius: Real,
}

/// Denavit-Hartenberg parameters (standard convention).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct DhParams {
    /// Link length (m).
    #[serde(default)]
    pub a: Real,
    /// Twist (degrees).
    #[serde(default)]
    pub alpha_deg: Real,
    /// Offset along z (m).
    #[serde(default)]
    pub d: Real,
    /// Angle offset (degrees).
    #[serde(default)]
    pub theta_deg: Real,
}

/// A coupling: this joint's angle is `offset + ratio * dof`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveDesc {
    /// Name of the uncoupled joint whose variable drives this one.
    pub dof: String,
    /// Ratio.
    pub ratio: Real,
    /// Offset (degrees).
    #[serde(default)]
    pub offset_deg: Real,
}

/// A joint: exactly one of `dh` or `origin` + `axis`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointDesc {
    /// Unique name; an uncoupled joint's name is also its driven variable's name.
    pub name: String,
    /// DH placement.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dh: Option<DhParams>,
    /// URDF placement: fixed origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<OriginDesc>,
    /// URDF placement: axis in the origin frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[Real; 3]>,
    /// Lower limit (degrees).
    pub min_deg: Real,
    /// Upper limit (degrees).
    pub max_deg: Real,
    /// Closing direction of this joint's own variable (ignored for coupled joints).
    #[serde(default)]
    pub close: CloseDirection,
    /// Coupling to another joint's variable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coupling: Option<DriveDesc>,
    /// Collision geometry of the link after the joint.
    #[serde(default)]
    pub geometry: Vec<GeometryDesc>,
}

/// Collision geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum GeometryDesc {
    /// A capsule.
    Capsule {
        /// First end.
        a: [Real; 3],
        /// Second end.
        b: [Real; 3],
        /// Radius (m).
        radius: Real,
    },
    /// A sphere.
    Sphere {
        /// Centre.
        center: [Real; 3],
        /// Radius (m).
        radius: Real,
    },
    /// A box.
    Box {
        /// Centre.
        center: [Real; 3],
        /// Half extents (m).
        half_extents: [Real; 3],
        /// Orientation (degrees).
        #[serde(default)]
        rpy_deg: [Real; 3],
    },
}

fn v3(a: &[Real; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}
fn arr(v: &Vec3) -> [Real; 3] {
    [v.x, v.y, v.z]
}

fn iso_from(o: &OriginDesc) -> Iso3 {
    let r = o.rpy_deg;
    Iso3::from_parts(
        na::Translation3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
        crate::math::rpy(r[0].to_radians(), r[1].to_radians(), r[2].to_radians()),
    )
}

/// Radians to degrees, rounded to 1e-9 degree so that files written from a hand read back
/// to the same text (a radian/degree round trip otherwise drifts in the last digit).
fn to_deg(x: Real) -> Real {
    let d = (x.to_degrees() * 1e9).round() / 1e9;
    if d == 0.0 {
        0.0
    } else {
        d
    }
}

fn origin_from(iso: &Iso3) -> OriginDesc {
    let (r, p, y) = iso.rotation.euler_angles();
    OriginDesc {
        xyz: arr(&iso.translation.vector),
        rpy_deg: [to_deg(r), to_deg(p), to_deg(y)],
    }
}

struct Checker<'a> {
    hand: &'a str,
}

impl Checker<'_> {
    fn err(&self, reason: String) -> Error {
        Error::InvalidHand {
            hand: self.hand.to_string(),
            reason,
        }
    }
    fn finite(&self, what: &str, values: &[Real]) -> Result<()> {
        match values.iter().find(|v| !v.is_finite()) {
            Some(v) => Err(Error::NonFinite {
                what: format!("hand '{}': {what}", self.hand),
                value: *v,
            }),
            None => Ok(()),
        }
    }
    fn unit(&self, what: &str, v: &[Real; 3]) -> Result<UnitVec3> {
        self.finite(what, v)?;
        let v = v3(v);
        if v.norm() < 1e-12 {
            return Err(self.err(format!("{what} has zero length")));
        }
        Ok(UnitVec3::new_normalize(v))
    }
    fn origin(&self, what: &str, o: &OriginDesc) -> Result<Iso3> {
        self.finite(what, &o.xyz)?;
        self.finite(what, &o.rpy_deg)?;
        Ok(iso_from(o))
    }
    fn geometry(&self, what: &str, g: &GeometryDesc) -> Result<Geometry> {
        let positive = |r: Real| -> Result<()> {
            if r > 0.0 {
                Ok(())
            } else {
                Err(self.err(format!("{what}: radius/extent {r} must be positive")))
            }
        };
        Ok(match g {
            GeometryDesc::Capsule { a, b, radius } => {
                self.finite(what, a)?;
                self.finite(what, b)?;
                self.finite(what, &[*radius])?;
                positive(*radius)?;
                Geometry::Capsule {
                    a: v3(a),
                    b: v3(b),
                    radius: *radius,
                }
            }
            GeometryDesc::Sphere { center, radius } => {
                self.finite(what, center)?;
                self.finite(what, &[*radius])?;
                positive(*radius)?;
                Geometry::Sphere {
                    center: v3(center),
                    radius: *radius,
                }
            }
            GeometryDesc::Box {
                center,
                half_extents,
                rpy_deg,
            } => {
                self.finite(what, half_extents)?;
                for h in half_extents {
                    positive(*h)?;
                }
                Geometry::Box {
                    pose: self.origin(
                        what,
                        &OriginDesc {
                            xyz: *center,
                            rpy_deg: *rpy_deg,
                        },
                    )?,
                    half_extents: v3(half_extents),
                }
            }
        })
    }
}

fn geometry_desc(g: &Geometry) -> GeometryDesc {
    match g {
        Geometry::Capsule { a, b, radius } => GeometryDesc::Capsule {
            a: arr(a),
            b: arr(b),
            radius: *radius,
        },
        Geometry::Sphere { center, radius } => GeometryDesc::Sphere {
            center: arr(center),
            radius: *radius,
        },
        Geometry::Box { pose, half_extents } => {
            let o = origin_from(pose);
            GeometryDesc::Box {
                center: o.xyz,
                half_extents: arr(half_extents),
                rpy_deg: o.rpy_deg,
            }
        }
    }
}

impl Hand {
    /// Build a hand from its description, validating everything: limits (min <= max),
    /// couplings that name an existing uncoupled joint, non-zero axes, finite numbers,
    /// positive geometry, unique names.
    pub fn from_description(desc: &HandDescription) -> Result<Hand> {
        let c = Checker { hand: &desc.name };
        // Pass 1: the driven variables are the uncoupled joints, in order.
        let mut dofs = Vec::new();
        for (fi, f) in desc.finger.iter().enumerate() {
            for j in &f.joint {
                c.finite(
                    &format!("joint '{}' limits", j.name),
                    &[j.min_deg, j.max_deg],
                )?;
                if j.min_deg > j.max_deg {
                    return Err(Error::MinGreaterThanMax {
                        joint: j.name.clone(),
                        min: j.min_deg,
                        max: j.max_deg,
                    });
                }
                if j.coupling.is_none() {
                    dofs.push(Dof {
                        name: j.name.clone(),
                        min: Real::NEG_INFINITY,
                        max: Real::INFINITY,
                        close: j.close,
                        finger: fi,
                    });
                }
            }
        }
        let mut fingers = Vec::new();
        for (fi, f) in desc.finger.iter().enumerate() {
            let mut joints = Vec::new();
            for j in &f.joint {
                let what = format!("joint '{}'", j.name);
                let frame = match (&j.dh, &j.origin, &j.axis) {
                    (Some(dh), None, None) => {
                        c.finite(&what, &[dh.a, dh.alpha_deg, dh.d, dh.theta_deg])?;
                        JointFrame::Dh {
                            a: dh.a,
                            alpha: dh.alpha_deg.to_radians(),
                            d: dh.d,
                            theta: dh.theta_deg.to_radians(),
                        }
                    }
                    (None, origin, Some(axis)) => JointFrame::Axis {
                        origin: c.origin(&what, &origin.unwrap_or_default())?,
                        axis: c.unit(&format!("{what} axis"), axis)?,
                    },
                    (None, _, None) => {
                        return Err(c.err(format!(
                            "{what} needs either `dh` or `axis` (with an optional `origin`)"
                        )))
                    }
                    (Some(_), _, _) => {
                        return Err(c.err(format!(
                            "{what} has both `dh` and `origin`/`axis`; give one"
                        )))
                    }
                };
                let drive = match &j.coupling {
                    None => Drive {
                        dof: dofs.iter().position(|d| d.name == j.name).unwrap_or(0),
                        ratio: 1.0,
                        offset: 0.0,
                    },
                    Some(cp) => {
                        c.finite(&format!("{what} coupling"), &[cp.ratio, cp.offset_deg])?;
                        let dof = dofs.iter().position(|d| d.name == cp.dof).ok_or_else(|| {
                            Error::UnknownCoupling {
                                joint: j.name.clone(),
                                dof: cp.dof.clone(),
                            }
                        })?;
                        if dofs[dof].finger != fi {
                            return Err(c.err(format!(
                                "{what} is coupled to '{}' of another finger",
                                cp.dof
                            )));
                        }
                        Drive {
                            dof,
                            ratio: cp.ratio,
                            offset: cp.offset_deg.to_radians(),
                        }
                    }
                };
                let geometry = j
                    .geometry
                    .iter()
                    .map(|g| c.geometry(&format!("{what} geometry"), g))
                    .collect::<Result<Vec<_>>>()?;
                joints.push(Joint {
                    name: j.name.clone(),
                    frame,
                    min: j.min_deg.to_radians(),
                    max: j.max_deg.to_radians(),
                    drive,
                    geometry,
                });
            }
            c.finite(&format!("finger '{}' tip", f.name), &f.tip.point)?;
            c.finite(&format!("finger '{}' tip radius", f.name), &[f.tip.radius])?;
            if f.tip.radius < 0.0 {
                return Err(c.err(format!("finger '{}' tip radius is negative", f.name)));
            }
            fingers.push(Finger {
                name: f.name.clone(),
                base: c.origin(&format!("finger '{}' base", f.name), &f.base)?,
                joints,
                tip: Fingertip {
                    point: v3(&f.tip.point),
                    normal: c.unit(&format!("finger '{}' tip normal", f.name), &f.tip.normal)?,
                    radius: f.tip.radius,
                },
                first_joint: 0,
            });
        }
        let palm = desc
            .palm
            .geometry
            .iter()
            .map(|g| c.geometry("palm geometry", g))
            .collect::<Result<Vec<_>>>()?;
        Hand::assemble(desc.name.clone(), palm, fingers, dofs)
    }

    /// The description this hand round-trips through.
    pub fn to_description(&self) -> HandDescription {
        let finger = self
            .fingers
            .iter()
            .map(|f| FingerDesc {
                name: f.name.clone(),
                base: origin_from(&f.base),
                tip: FingertipDesc {
                    point: arr(&f.tip.point),
                    normal: arr(&f.tip.normal),
                    radius: f.tip.radius,
                },
                joint: f
                    .joints
                    .iter()
                    .map(|j| {
                        let own = self.dofs[j.drive.dof].name == j.name;
                        let (dh, origin, axis) = match &j.frame {
                            JointFrame::Dh { a, alpha, d, theta } => (
                                Some(DhParams {
                                    a: *a,
                                    alpha_deg: to_deg(*alpha),
                                    d: *d,
                                    theta_deg: to_deg(*theta),
                                }),
                                None,
                                None,
                            ),
                            JointFrame::Axis { origin, axis } => {
                                (None, Some(origin_from(origin)), Some(arr(axis)))
                            }
                        };
                        JointDesc {
                            name: j.name.clone(),
                            dh,
                            origin,
                            axis,
                            min_deg: to_deg(j.min),
                            max_deg: to_deg(j.max),
                            close: if own {
                                self.dofs[j.drive.dof].close
                            } else {
                                CloseDirection::Max
                            },
                            coupling: (!own).then(|| DriveDesc {
                                dof: self.dofs[j.drive.dof].name.clone(),
                                ratio: j.drive.ratio,
                                offset_deg: to_deg(j.drive.offset),
                            }),
                            geometry: j.geometry.iter().map(geometry_desc).collect(),
                        }
                    })
                    .collect(),
            })
            .collect();
        HandDescription {
            name: self.name.clone(),
            palm: PalmDesc {
                geometry: self.palm_geometry.iter().map(geometry_desc).collect(),
            },
            finger,
        }
    }

    /// Parse and validate a hand file's text; `path` names it in errors.
    pub fn from_toml_str(text: &str, path: impl AsRef<Path>) -> Result<Hand> {
        let desc: HandDescription = toml::from_str(text).map_err(|e| Error::Parse {
            path: path.as_ref().to_path_buf(),
            message: e.to_string().trim().replace('\n', " "),
        })?;
        Hand::from_description(&desc)
    }

    /// Load a hand file.
    pub fn load(path: impl AsRef<Path>) -> Result<Hand> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Hand::from_toml_str(&text, path)
    }

    /// The hand as TOML text.
    pub fn to_toml(&self) -> String {
        // Serialising plain data with finite floats cannot fail.
        toml::to_string(&self.to_description()).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::human::human_hand;

    fn close(a: &Hand, b: &Hand) {
        assert_eq!(a.name(), b.name());
        assert_eq!(a.dof_count(), b.dof_count());
        assert_eq!(a.joint_count(), b.joint_count());
        for (x, y) in a.dofs().iter().zip(b.dofs()) {
            assert_eq!(x.name, y.name);
            assert!((x.min - y.min).abs() < 1e-12 && (x.max - y.max).abs() < 1e-12);
            assert_eq!(x.close, y.close);
        }
        // Same kinematics at a non-trivial pose.
        let mut pose = a.zero_pose();
        for (v, d) in pose.dofs.iter_mut().zip(a.dofs()) {
            *v = 0.4 * d.min + 0.6 * d.max;
        }
        let fa = a.forward(&pose).unwrap();
        let fb = b.forward(&pose).unwrap();
        for (p, q) in fa.links().iter().zip(fb.links()) {
            assert!((p.to_homogeneous() - q.to_homogeneous()).norm() < 1e-12);
        }
        for (fa, fb) in a.fingers().iter().zip(b.fingers()) {
            assert_eq!(fa.joints.len(), fb.joints.len());
            for (ja, jb) in fa.joints.iter().zip(&fb.joints) {
                assert_eq!(ja.geometry.len(), jb.geometry.len());
            }
        }
    }

    #[test]
    fn human_round_trips_through_toml() {
        let h = human_hand();
        let text = h.to_toml();
        let back = Hand::from_toml_str(&text, "human.toml").unwrap();
        close(&h, &back);
        // And the description is a fixed point after one trip.
        assert_eq!(
            back.to_toml(),
            Hand::from_toml_str(&back.to_toml(), "x").unwrap().to_toml()
        );
    }

    fn one_joint(extra: &str, joint: &str) -> String {
        format!(
            r#"name = "t"
{extra}
[[finger]]
name = "f"
tip = {{ point = [0.0, 0.0, 0.0], normal = [0.0, 1.0, 0.0], radius = 0.0 }}
[[finger.joint]]
name = "j1"
dh = {{ a = 0.05 }}
min_deg = 0.0
max_deg = 90.0
[[finger.joint]]
{joint}
"#
        )
    }

    #[test]
    fn bad_files_get_precise_errors() {
        let ok = one_joint(
            "",
            "name = \"j2\"\naxis = [0.0, 0.0, 1.0]\nmin_deg = 0.0\nmax_deg = 10.0",
        );
        Hand::from_toml_str(&ok, "ok.toml").unwrap();

        let unknown = one_joint(
            "",
            "name = \"j2\"\naxis = [0.0, 0.0, 1.0]\nmin_deg = 0.0\nmax_deg = 10.0\nmaxx = 3.0",
        );
        let e = Hand::from_toml_str(&unknown, "u.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("u.toml") && e.contains("maxx"), "{e}");

        let minmax = one_joint(
            "",
            "name = \"j2\"\naxis = [0.0, 0.0, 1.0]\nmin_deg = 20.0\nmax_deg = 10.0",
        );
        let e = Hand::from_toml_str(&minmax, "m.toml").unwrap_err();
        assert!(
            matches!(e, Error::MinGreaterThanMax { ref joint, .. } if joint == "j2"),
            "{e}"
        );

        let missing = one_joint("", "name = \"j2\"\naxis = [0.0, 0.0, 1.0]\nmin_deg = 0.0\nmax_deg = 10.0\ncoupling = { dof = \"nope\", ratio = 1.5 }");
        let e = Hand::from_toml_str(&missing, "c.toml").unwrap_err();
        assert!(
            matches!(e, Error::UnknownCoupling { ref dof, .. } if dof == "nope"),
            "{e}"
        );

        let zero = one_joint(
            "",
            "name = \"j2\"\naxis = [0.0, 0.0, 0.0]\nmin_deg = 0.0\nmax_deg = 10.0",
        );
        let e = Hand::from_toml_str(&zero, "z.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("'j2' axis") && e.contains("zero length"), "{e}");

        let nan = one_joint(
            "",
            "name = \"j2\"\naxis = [0.0, 0.0, 1.0]\nmin_deg = nan\nmax_deg = 10.0",
        );
        let e = Hand::from_toml_str(&nan, "n.toml").unwrap_err();
        assert!(matches!(e, Error::NonFinite { .. }), "{e}");

        let both = one_joint("", "name = \"j2\"\ndh = { a = 0.1 }\naxis = [0.0, 0.0, 1.0]\nmin_deg = 0.0\nmax_deg = 10.0");
        assert!(Hand::from_toml_str(&both, "b.toml")
            .unwrap_err()
            .to_string()
            .contains("both"));

        let dup = one_joint(
            "",
            "name = \"j1\"\naxis = [0.0, 0.0, 1.0]\nmin_deg = 0.0\nmax_deg = 10.0",
        );
        assert!(Hand::from_toml_str(&dup, "d.toml")
            .unwrap_err()
            .to_string()
            .contains("twice"));

        // Two fingers of one name: grasps could not say which touched.
        let second = |name: &str| {
            format!(
                "{ok}[[finger]]\nname = \"{name}\"\ntip = {{ point = [0.0, 0.0, 0.0], normal = [0.0, 1.0, 0.0], radius = 0.0 }}\n[[finger.joint]]\nname = \"k1\"\ndh = {{ a = 0.05 }}\nmin_deg = 0.0\nmax_deg = 90.0\n"
            )
        };
        Hand::from_toml_str(&second("g"), "g.toml").unwrap();
        let e = Hand::from_toml_str(&second("f"), "f.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("finger name 'f' is used twice"), "{e}");

        // A coupling whose range cannot be met by both joints.
        let empty = one_joint("", "name = \"j2\"\naxis = [0.0, 0.0, 1.0]\nmin_deg = 200.0\nmax_deg = 210.0\ncoupling = { dof = \"j1\", ratio = 1.0 }");
        assert!(Hand::from_toml_str(&empty, "e.toml")
            .unwrap_err()
            .to_string()
            .contains("no value"));

        let e = Hand::load("/nonexistent/hand.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("/nonexistent/hand.toml"), "{e}");
    }

    #[test]
    fn coupled_range_is_the_intersection() {
        // j2 = 1.5 j1; j1 in [0, 90], j2 in [0, 110] -> j1 in [0, 73.33..].
        let t = one_joint("", "name = \"j2\"\naxis = [0.0, 0.0, 1.0]\nmin_deg = 0.0\nmax_deg = 110.0\ncoupling = { dof = \"j1\", ratio = 1.5 }");
        let h = Hand::from_toml_str(&t, "c.toml").unwrap();
        assert_eq!(h.dof_count(), 1);
        assert!((h.dofs()[0].max.to_degrees() - 110.0 / 1.5).abs() < 1e-9);
        assert!(h.dofs()[0].min.abs() < 1e-12);
    }
}

//! The contacts file `graspswarm quality --contacts` reads (JSON): contacts from any tool.
//!
//! ```json
//! { "center": [0, 0, 0], "torque_scale": 0.025, "mass": 0.1, "gravity": [0, 0, -9.81],
//!   "contacts": [ { "point": [0.025, 0, 0], "normal": [-1, 0, 0], "mu": 0.5, "model": "hard" },
//!                 { "point": [0, 0.025, 0], "normal": [0, -1, 0], "mu": 0.5, "model": "soft", "gamma": 0.1 } ] }
//! ```
//!
//! `center` defaults to the origin, `torque_scale` to the largest distance from `center` to a
//! contact, `mass` to 0.1 kg, `gravity` to `(0, 0, -9.81)`, `model` to `hard`. Normals point
//! into the object and are normalised. Unknown keys, a zero normal, `mu < 0`, `gamma < 0`,
//! non-finite numbers or no contacts are errors naming the contact.
//!
//! ```
//! use graspswarm::quality::input::ContactsFile;
//! let f = ContactsFile::parse(r#"{"contacts": [{"point": [0.02, 0, 0], "normal": [-2, 0, 0], "mu": 0.4}]}"#).unwrap();
//! let (contacts, ctx) = f.resolve().unwrap();
//! assert_eq!(contacts[0].normal.x, -1.0);
//! assert!((ctx.torque_scale - 0.02).abs() < 1e-15);
//! ```

use super::{GraspContext, TaskSet};
use crate::contact::{Contact, ContactModel};
use crate::error::{Error, Result};
use crate::math::{Real, Vec3};
use serde::{Deserialize, Serialize};

/// One contact as written in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactEntry {
    /// Contact point (world, m).
    pub point: [Real; 3],
    /// Normal into the object.
    pub normal: [Real; 3],
    /// Friction coefficient.
    pub mu: Real,
    /// `hard` (default) or `soft`.
    #[serde(default = "hard", skip_serializing_if = "is_hard")]
    pub model: String,
    /// Torsional friction (m), for soft contacts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<Real>,
    /// Finger index (informational).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finger: Option<usize>,
}

fn hard() -> String {
    "hard".into()
}

fn is_hard(m: &str) -> bool {
    m == "hard"
}

/// The whole file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactsFile {
    /// Object centre of mass.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[Real; 3]>,
    /// Torque scale (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_scale: Option<Real>,
    /// Object mass (kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<Real>,
    /// Gravity (m/s^2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<[Real; 3]>,
    /// The contacts.
    pub contacts: Vec<ContactEntry>,
}

fn bad(reason: String) -> Error {
    Error::InvalidContacts { reason }
}

fn finite(what: &str, v: &[Real]) -> Result<()> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(x) => Err(bad(format!("{what} is not finite ({x})"))),
        None => Ok(()),
    }
}

impl ContactsFile {
    /// Parse JSON text.
    pub fn parse(text: &str) -> Result<ContactsFile> {
        serde_json::from_str(text).map_err(|e| Error::Parse {
            path: "<contacts>".into(),
            message: e.to_string(),
        })
    }

    /// Read a file.
    pub fn load(path: &std::path::Path) -> Result<ContactsFile> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    }

    /// Validate and turn into contacts and a context (task set `gravity6`).
    pub fn resolve(&self) -> Result<(Vec<Contact>, GraspContext)> {
        self.resolve_with(&TaskSet::Gravity6)
    }

    /// Validate and turn into contacts and a context with a task set.
    pub fn resolve_with(&self, tasks: &TaskSet) -> Result<(Vec<Contact>, GraspContext)> {
        if self.contacts.is_empty() {
            return Err(bad("the file lists no contacts".into()));
        }
        let center = self
            .center
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .unwrap_or_else(Vec3::zeros);
        finite("center", center.as_slice())?;
        let mut contacts = Vec::with_capacity(self.contacts.len());
        for (i, c) in self.contacts.iter().enumerate() {
            let what = format!("contact {i}");
            finite(&format!("{what} point"), &c.point)?;
            finite(&format!("{what} normal"), &c.normal)?;
            finite(&format!("{what} mu"), &[c.mu])?;
            let n = Vec3::new(c.normal[0], c.normal[1], c.normal[2]);
            if n.norm() < 1e-12 {
                return Err(bad(format!("{what} has a zero normal")));
            }
            if c.mu < 0.0 {
                return Err(bad(format!("{what} has mu = {} < 0", c.mu)));
            }
            let model = match c.model.as_str() {
                "hard" => ContactModel::Hard,
                "soft" => {
                    let g = c
                        .gamma
                        .ok_or_else(|| bad(format!("{what} is soft but has no gamma")))?;
                    finite(&format!("{what} gamma"), &[g])?;
                    if g < 0.0 {
                        return Err(bad(format!("{what} has gamma = {g} < 0")));
                    }
                    ContactModel::Soft { gamma: g }
                }
                other => {
                    return Err(bad(format!(
                        "{what} has model '{other}' (expected hard or soft)"
                    )))
                }
            };
            contacts.push(Contact {
                point: Vec3::new(c.point[0], c.point[1], c.point[2]),
                normal: n / n.norm(),
                mu: c.mu,
                finger: c.finger.unwrap_or(i),
                model,
                gap: 0.0,
            });
        }
        let rho = match self.torque_scale {
            Some(r) => {
                finite("torque_scale", &[r])?;
                if r <= 0.0 {
                    return Err(bad(format!("torque_scale {r} must be positive")));
                }
                r
            }
            None => contacts
                .iter()
                .map(|c| (c.point - center).norm())
                .fold(0.0, Real::max),
        };
        if rho <= 0.0 {
            return Err(bad(
                "every contact sits at the centre: give a torque_scale".into()
            ));
        }
        let mass = self.mass.unwrap_or(0.1);
        finite("mass", &[mass])?;
        if mass <= 0.0 {
            return Err(bad(format!("mass {mass} must be positive")));
        }
        let mut ctx = GraspContext::new(center, rho);
        if let Some(g) = self.gravity {
            finite("gravity", &g)?;
            ctx.gravity = Vec3::new(g[0], g[1], g[2]);
        }
        let ctx = ctx.with_mass(mass, tasks);
        Ok((contacts, ctx))
    }

    /// The file for contacts and a context (the inverse of [`ContactsFile::resolve`]).
    pub fn from_contacts(contacts: &[Contact], ctx: &GraspContext) -> ContactsFile {
        ContactsFile {
            center: Some([ctx.center.x, ctx.center.y, ctx.center.z]),
            torque_scale: Some(ctx.torque_scale),
            mass: Some(ctx.mass),
            gravity: Some([ctx.gravity.x, ctx.gravity.y, ctx.gravity.z]),
            contacts: contacts
                .iter()
                .map(|c| ContactEntry {
                    point: [c.point.x, c.point.y, c.point.z],
                    normal: [c.normal.x, c.normal.y, c.normal.z],
                    mu: c.mu,
                    model: match c.model {
                        ContactModel::Hard => "hard".into(),
                        ContactModel::Soft { .. } => "soft".into(),
                    },
                    gamma: match c.model {
                        ContactModel::Soft { gamma } => Some(gamma),
                        ContactModel::Hard => None,
                    },
                    finger: Some(c.finger),
                })
                .collect(),
        }
    }
}

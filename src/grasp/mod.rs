//! Grasp planning as a swarm problem: [`GraspProblem`] implements [`crate::mopso::Problem`].
//! The only module that knows both grasps and swarms.
//!
//! **Decision vector.** The hand's driven finger variables within their limits, then the wrist:
//! - [`WristMode::Fixed`] (the paper: "the six DOF of the wrist is computed apart"): the palm's
//!   normal (+z of the palm frame) points along the approach direction at the object's centre
//!   of mass, which sits at `(reach, 0, stand-off)` in the palm frame, the placement where
//!   closing the open hand touches with the most fingertips (a grid search when the problem is
//!   built). No wrist variables.
//! - [`WristMode::Free`]: four more variables, the approach direction's azimuth and elevation,
//!   the roll about it, and the stand-off, so the planner searches the wrist too; in `close`
//!   mode one particle starts at the open hand placed from the variant's `start` approach.
//!
//! **Contacts.** [`ContactMode::Paper`]: fingertip positions come straight from the joint
//! angles; a fingertip within the contact tolerance of the surface touches; a finger that
//! penetrates makes the particle infeasible and is regenerated (Step 1 of the paper): its
//! variables are redrawn, once however many of its bodies penetrate, the fingers in order. A
//! particle with such a finger is screened ([`Problem::screen`]) rather than evaluated:
//! detection stops at each finger's first penetration and no metric is computed.
//! [`ContactMode::Close`] (default): the particle is a pre-shape and every finger closes until
//! first touch ([`crate::contact::Closer`]). With the fixed wrist, the swarm's first particle
//! starts at the open hand, whose closing the wrist's placement was chosen for
//! ([`Problem::initial_guesses`]): it gives feasible grasps on objects where random starts
//! rarely find one (the cube).
//!
//! **Objectives** (minimised): any quality metric; a higher-is-better metric is negated.
//! **Constraints:** at least `min_contacts` fingertip contacts, no penetration, no contact but
//! fingertips ([`Feasibility::Strict`]; [`Feasibility::Paper`] lets other links touch, as the
//! paper's planner does), and every objective defined. The violation is graded: the gaps of the fingertips
//! nearest to touching, the depth of every penetration, 1 mm per other touching link, and
//! 0.1 mm per undefined objective, and, when a metric finds the task wrenches cannot be
//! resisted, up to 0.1 mm more by how far the contacts are from resisting them
//! ([`crate::quality::hull_distance`]), so the swarm is led toward feasible grasps. A grasp
//! with a touching or penetrating link is infeasible whatever its metrics, so the expensive
//! ones ([`crate::quality::QualityMetric::expensive`]: mngf, epsilon, force closure) are not
//! solved for it: each counts as undefined, and the violation is graded by that distance as
//! for a grasp that cannot resist the tasks (a third of the evaluations of `plan`'s defaults
//! on the sphere skip their SOCPs so).

use crate::contact::{
    detect_contacts_into, detect_palm_into, screen_fingers_into, CloseOutcome, Closer,
    ClosingOptions, Contact, ContactOptions, ContactReport, FingerReport, LinkHit,
};
use crate::hand::{Hand, HandFrames};
use crate::math::{Iso3, Real, Rot3, UnitVec3, Vec3};
use crate::mopso::{Problem, SwarmRng};
use crate::object::Object;
use crate::quality::hull_distance::task_cone_distance;
use crate::quality::{
    Direction, GraspContext, Metric, MetricValue, QualityMetric, Status, TaskSet,
};
use nalgebra as na;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// How the wrist is placed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WristMode {
    /// Computed apart from the approach direction (world, from the hand toward the object).
    Fixed {
        /// Approach direction.
        approach: UnitVec3,
    },
    /// Searched: azimuth, elevation, roll and stand-off are decision variables.
    Free {
        /// Where the search starts (`close` mode): one particle starts at the open hand
        /// placed from this approach (world, hand toward object); `None`, the object's
        /// [`default_approach`].
        start: Option<UnitVec3>,
    },
}

/// The default approach (world, hand toward object): from above at 45 degrees. Straight down
/// (`[0, 0, -1]`, the paper's view) the proximal phalanges meet a cube's top edges before the
/// fingertips reach its sides, and no feasible cube grasp is found; from 45 degrees the
/// fingertips reach two faces.
pub const DEFAULT_APPROACH: [Real; 3] = [0.0, 1.0, -1.0];

/// The default approach for meshes and the barrel: straight down. A real object's mesh is
/// stored in its resting pose, z up (the YCB and robosuite meshes are), where a top-down grasp
/// is the usual one; from 45 degrees the hand meets a long object lying flat (a banana, a
/// marker, a loaf) along its long side and closes on nothing it can hold. The barrel (standing
/// on an end) is held from above too, where it gives more runs with feasible grasps and
/// larger fronts than 45 degrees; for the sphere, the cube and the cylinder 45 degrees does
/// as well or better (straight down, the cube rarely has a feasible grasp).
pub const TOP_APPROACH: [Real; 3] = [0.0, 0.0, -1.0];

/// The default approach for `object`: [`TOP_APPROACH`] for meshes and the barrel,
/// [`DEFAULT_APPROACH`] for the other built-in shapes.
///
/// ```
/// use graspswarm::grasp::{default_approach, DEFAULT_APPROACH};
/// use graspswarm::object::Object;
/// let a = default_approach(&Object::builtin("cube").unwrap());
/// assert!((a.y - DEFAULT_APPROACH[1] / 2f64.sqrt()).abs() < 1e-15);
/// assert_eq!(default_approach(&Object::builtin("barrel").unwrap()).z, -1.0);
/// ```
pub fn default_approach(object: &Object) -> UnitVec3 {
    use crate::object::Shape;
    let a = match object.shape() {
        Shape::Mesh(_) | Shape::Barrel { .. } => TOP_APPROACH,
        _ => DEFAULT_APPROACH,
    };
    UnitVec3::new_normalize(Vec3::from(a))
}

/// How contacts arise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactMode {
    /// Fingertips where the joint angles put them (the paper).
    Paper,
    /// Fingers close from the pre-shape until first touch.
    Close,
}

/// Which grasps are feasible, beyond "nothing penetrates the object" and "every objective is
/// defined".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Feasibility {
    /// The project's rule: at least `min_contacts` fingertip contacts, and no link but a
    /// fingertip touches the object.
    #[default]
    Strict,
    /// The paper's rule as it states it: the fingertips in contact make the polygon whose
    /// stability is the fitness (at least `min_contacts` of them for it to be defined), a
    /// finger that enters the object is regenerated, and other links touching the surface
    /// are "not a condition" (Walha et al. 2012, Section 4).
    Paper,
}

/// Settings of a grasp problem.
#[derive(Debug, Clone)]
pub struct GraspSettings {
    /// Wrist mode.
    pub wrist: WristMode,
    /// Contact mode.
    pub contacts: ContactMode,
    /// Objective metrics.
    pub objectives: Vec<Metric>,
    /// Task wrenches for force metrics.
    pub tasks: TaskSet,
    /// Minimum fingertip contacts.
    pub min_contacts: usize,
    /// Which grasps are feasible.
    pub feasibility: Feasibility,
    /// In `paper` mode, a fingertip touches only where its pad faces the object: the cosine
    /// of the largest angle between the pad's normal and the direction into the surface
    /// ([`PAD_FACING`] by default; `None`, any side of the fingertip).
    pub pad_facing: Option<Real>,
    /// Contact tolerance (m).
    pub tolerance: Real,
    /// Distal reach of the grasp centre in the palm frame (m).
    pub reach: Real,
    /// Clearance between the palm and the object (m).
    pub clearance: Real,
}

impl GraspSettings {
    /// The defaults with the wrist fixed at `object`'s default approach
    /// ([`default_approach`]), as `plan` sets it; [`GraspSettings::default`] approaches every
    /// object at 45 degrees ([`DEFAULT_APPROACH`]).
    ///
    /// ```
    /// use graspswarm::grasp::{GraspSettings, WristMode};
    /// use graspswarm::object::Object;
    /// let s = GraspSettings::for_object(&Object::builtin("barrel").unwrap());
    /// assert!(matches!(s.wrist, WristMode::Fixed { approach } if approach.z == -1.0));
    /// ```
    pub fn for_object(object: &Object) -> GraspSettings {
        GraspSettings {
            wrist: WristMode::Fixed {
                approach: default_approach(object),
            },
            ..Default::default()
        }
    }
}

impl GraspSettings {
    /// The objectives' metrics; no objective, an objective given twice, or one this build
    /// lacks (`epsilon-l1-lin` without `qhull`) is an error.
    ///
    /// ```
    /// use graspswarm::grasp::GraspSettings;
    /// use graspswarm::quality::Metric;
    /// let mut s = GraspSettings::default();
    /// assert_eq!(s.metrics().unwrap().len(), 2);
    /// s.objectives = vec![Metric::Mngf, Metric::Mngf];
    /// let e = s.metrics().err().unwrap().to_string();
    /// assert!(e.contains("'mngf' is given twice"), "{e}");
    /// ```
    pub fn metrics(&self) -> crate::Result<Vec<Box<dyn QualityMetric>>> {
        let mut metrics = Vec::new();
        for (i, m) in self.objectives.iter().enumerate() {
            if self.objectives[..i].contains(m) {
                return Err(crate::Error::InvalidSettings {
                    reason: format!("objective '{m}' is given twice"),
                });
            }
            metrics.push(m.metric().ok_or_else(|| crate::Error::UnknownName {
                kind: "objective",
                name: m.to_string(),
                known: crate::quality::metric_names().join(", "),
            })?);
        }
        if metrics.is_empty() {
            return Err(crate::Error::InvalidSettings {
                reason: "a grasp problem needs at least one objective".into(),
            });
        }
        Ok(metrics)
    }
}

impl Default for GraspSettings {
    fn default() -> Self {
        GraspSettings {
            wrist: WristMode::Fixed {
                approach: UnitVec3::new_normalize(Vec3::from(DEFAULT_APPROACH)),
            },
            contacts: ContactMode::Close,
            objectives: vec![Metric::Stability, Metric::Mngf],
            tasks: TaskSet::Gravity6,
            min_contacts: 3,
            feasibility: Feasibility::Strict,
            pad_facing: Some(PAD_FACING),
            tolerance: 1e-3,
            reach: 0.08,
            clearance: 0.02,
        }
    }
}

/// A planning problem: a hand, an object, settings.
pub struct GraspProblem {
    hand: Hand,
    object: Object,
    settings: GraspSettings,
    /// Fixed-wrist placement: (reach, stand-off) of the object centre in the palm frame.
    placement: (Real, Real),
    /// The fixed wrist pose it gives.
    fixed_wrist: Iso3,
    metrics: Vec<Box<dyn QualityMetric>>,
    ctx: GraspContext,
    name: String,
    /// The driven variables of every finger, in order.
    finger_dofs: Vec<Vec<usize>>,
    /// The driven variables each finger's joints follow (once each): a finger is posed
    /// again when one of them changed. (The hand files couple joints within a finger only,
    /// so these are `finger_dofs`; a hand built otherwise might not.)
    finger_drives: Vec<Vec<usize>>,
    /// The fingers (a bit each, as in a note) that have variables to redraw.
    redrawable: u64,
    /// The object's probe at the settings' tolerance ([`Object::probe`]).
    probe: Option<crate::hand::Probe>,
}

/// Per-thread scratch space for evaluations.
pub struct Workspace {
    frames: HandFrames,
    report: ContactReport,
    closer: Closer,
    dofs: Vec<Real>,
    outcomes: Vec<CloseOutcome>,
    hull: Vec<([Real; 6], Real)>,
    posed: Posed,
    /// What the last evaluation or screen found for regenerating `noted_x`: its penetrating
    /// fingers, a bit each with [`NOTE_VALID`] (0: nothing known, detect again).
    note: u64,
    /// The decision vector `note` is about.
    noted_x: Vec<Real>,
}

impl Workspace {
    /// Keep what an evaluation or screen of `x` found for its regeneration.
    fn remember(&mut self, x: &[Real], note: u64) {
        self.note = note;
        if note != 0 {
            self.noted_x.copy_from_slice(x);
        }
    }

    /// The note kept for `x`, if it was kept for this very vector.
    fn note_for(&self, x: &[Real]) -> u64 {
        let same = self.noted_x.len() == x.len()
            && (self.noted_x.iter().zip(x)).all(|(a, b)| a.to_bits() == b.to_bits());
        if same {
            self.note
        } else {
            0
        }
    }
}

/// What the workspace's frames hold in `paper` mode, finger by finger, so that an
/// evaluation recomputes only the fingers whose variables changed since the last one (after
/// a regeneration, the redrawn fingers). The report assembled from it is the one detection
/// of the whole hand gives.
struct Posed {
    /// The frames and the reports below are those of `dofs` and `wrist`.
    valid: bool,
    dofs: Vec<Real>,
    wrist: Iso3,
    fingers: Vec<FingerReport>,
    palm: Vec<LinkHit>,
    palm_touch: Vec<LinkHit>,
    /// Per finger: posed again by the current call (a buffer).
    changed: Vec<bool>,
    /// Per finger: its links the lanes found beyond the tolerance (a buffer).
    far: Vec<u64>,
    /// The fingers (a bit each) whose reports stopped at their first penetration.
    stale: u64,
}

/// Everything about one evaluated decision vector.
#[derive(Debug, Clone)]
pub struct Grasp {
    /// Driven variables after closing (rad).
    pub dofs: Vec<Real>,
    /// Wrist pose (world from palm).
    pub wrist: Iso3,
    /// Fingertip contacts.
    pub contacts: Vec<Contact>,
    /// Objective values (minimised form).
    pub objectives: Vec<Real>,
    /// Metric values as computed (natural sign), in objective order.
    pub metrics: Vec<MetricValue>,
    /// Constraint violation.
    pub violation: Real,
}

impl GraspProblem {
    /// A problem; settings that [`GraspSettings::metrics`] refuses are an error.
    pub fn new(hand: Hand, object: Object, settings: GraspSettings) -> crate::Result<GraspProblem> {
        let metrics = settings.metrics()?;
        let ctx = GraspContext::new(object.center_of_mass(), object.torque_scale())
            .with_mass(object.mass(), &settings.tasks);
        let name = format!("{}-{}", hand.name(), object.name());
        let finger_dofs: Vec<Vec<usize>> = (0..hand.fingers().len())
            .map(|fi| {
                let dofs = hand.dofs().iter().enumerate();
                dofs.filter(|(_, d)| d.finger == fi)
                    .map(|(i, _)| i)
                    .collect()
            })
            .collect();
        let finger_drives = (hand.fingers().iter())
            .map(|f| {
                let mut d: Vec<usize> = f.joints.iter().map(|j| j.drive.dof).collect();
                d.sort_unstable();
                d.dedup();
                d
            })
            .collect();
        let probe = object.probe(settings.tolerance);
        let mut p = GraspProblem {
            hand,
            object,
            settings,
            placement: (0.0, 0.0),
            fixed_wrist: Iso3::identity(),
            metrics,
            ctx,
            name,
            probe,
            redrawable: (finger_dofs.iter().enumerate().take(NOTE_FINGERS))
                .filter(|(_, d)| !d.is_empty())
                .fold(0u64, |m, (f, _)| m | 1 << f),
            finger_dofs,
            finger_drives,
        };
        p.placement = match (p.settings.wrist, p.settings.contacts) {
            // Only close mode's starting guess uses the free wrist's placement: paper mode
            // starts at random, so no closing is searched.
            (WristMode::Free { .. }, ContactMode::Paper) => (
                p.settings.reach,
                p.default_standoff(&p.placement_approach()),
            ),
            _ => p.best_placement(),
        };
        if let WristMode::Fixed { approach } = p.settings.wrist {
            p.fixed_wrist = p.wrist_pose_at(&approach, 0.0, p.placement.0, p.placement.1);
        }
        Ok(p)
    }
    /// The hand.
    pub fn hand(&self) -> &Hand {
        &self.hand
    }
    /// The object.
    pub fn object(&self) -> &Object {
        &self.object
    }
    /// The settings.
    pub fn settings(&self) -> &GraspSettings {
        &self.settings
    }
    /// The quality context (centre, torque scale, task wrenches).
    pub fn context(&self) -> &GraspContext {
        &self.ctx
    }
    /// Objective metrics.
    pub fn metrics(&self) -> &[Box<dyn QualityMetric>] {
        &self.metrics
    }

    fn wrist_vars(&self) -> usize {
        match self.settings.wrist {
            WristMode::Fixed { .. } => 0,
            WristMode::Free { .. } => 4,
        }
    }

    /// Distance from the centre of mass to the surface toward `-approach` (the palm side).
    fn extent_toward(&self, dir: &Vec3) -> Real {
        // March inward from outside along the ray until the surface (bisection on the signed
        // distance, which is monotone along a ray from outside for the shapes used here).
        let c = self.object.center_of_mass();
        let (mut lo, mut hi) = (0.0, self.object.torque_scale() * 1.01 + 1e-6);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.object.signed_distance(&(c + dir * mid)) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }

    /// The wrist pose for an approach direction (world, hand toward object), a roll about it and
    /// a stand-off (palm plane to object centre).
    pub fn wrist_pose(&self, approach: &UnitVec3, roll: Real, standoff: Real) -> Iso3 {
        self.wrist_pose_at(approach, roll, self.settings.reach, standoff)
    }

    /// The wrist pose with an explicit reach.
    pub fn wrist_pose_at(
        &self,
        approach: &UnitVec3,
        roll: Real,
        reach: Real,
        standoff: Real,
    ) -> Iso3 {
        // Palm z (out of the palm) looks along the approach; x (distal) is any perpendicular,
        // turned by the roll.
        let z = approach.into_inner();
        let (t1, _) = crate::quality::tangents(&z);
        let x = Rot3::from_axis_angle(approach, roll) * t1;
        let y = z.cross(&x);
        // x, y, z are orthonormal by construction.
        let rot = Rot3::from_rotation_matrix(&na::Rotation3::from_matrix_unchecked(
            na::Matrix3::from_columns(&[x, y, z]),
        ));
        let centre_in_palm = Vec3::new(reach, 0.0, standoff);
        let t = self.object.center_of_mass() - rot * centre_in_palm;
        Iso3::from_parts(na::Translation3::from(t), rot)
    }

    /// The default stand-off for an approach direction.
    pub fn default_standoff(&self, approach: &UnitVec3) -> Real {
        self.extent_toward(&(-approach.into_inner())) + self.settings.clearance
    }

    /// Contact detection at the problem's tolerance.
    /// Detection's options: in `paper` mode a fingertip counts as a contact only where its
    /// pad faces the object ([`GraspSettings::pad_facing`]).
    fn contact_options(&self) -> ContactOptions {
        ContactOptions {
            tolerance: self.settings.tolerance,
            pad_facing: self
                .settings
                .pad_facing
                .filter(|_| self.settings.contacts == ContactMode::Paper),
            ..Default::default()
        }
    }

    /// Close every finger of the pre-shape in `ws.dofs` at `wrist` until first touch (frames
    /// and outcomes left in `ws`); false when closing fails.
    fn close_fingers(&self, wrist: &Iso3, ws: &mut Workspace) -> bool {
        let opts = ClosingOptions {
            contact: self.contact_options(),
            ..Default::default()
        };
        ws.closer
            .close_all(
                &self.hand,
                &mut ws.dofs,
                wrist,
                &self.object,
                &opts,
                &mut ws.frames,
                &mut ws.outcomes,
            )
            .is_ok()
    }

    /// The fixed wrist's placement, "computed apart" as the paper says: over a grid of reaches
    /// (0.04 to 0.16 m) and stand-offs (the object's extent toward the palm plus 0 to 60 mm),
    /// the one where closing the open hand gives a force-closure grasp with the most fingertip
    /// contacts and no other touching link (else the most fingertip contacts; the first found,
    /// scanning stand-offs then reaches upward). The free wrist keeps its reach
    /// ([`GraspSettings::reach`]) and gets the best stand-off at it for the approach its swarm
    /// starts from.
    fn best_placement(&self) -> (Real, Real) {
        let approach = self.placement_approach();
        let reaches: Vec<Real> = match self.settings.wrist {
            WristMode::Fixed { .. } => (0..=12).map(|ri| 0.04 + 0.01 * ri as Real).collect(),
            WristMode::Free { .. } => vec![self.settings.reach],
        };
        let base = self.extent_toward(&(-approach.into_inner()));
        let mut ws = self.new_workspace();
        let copts = self.contact_options();
        let open = self.hand.zero_pose().dofs;
        let mut best = (
            0usize,
            (self.settings.reach, base + self.settings.clearance),
        );
        for si in 0..=12 {
            let standoff = base + 0.005 * si as Real;
            for &reach in &reaches {
                let wrist = self.wrist_pose_at(&approach, 0.0, reach, standoff);
                ws.dofs.copy_from_slice(&open);
                if !self.close_fingers(&wrist, &mut ws) {
                    continue;
                }
                detect_contacts_into(&self.hand, &ws.frames, &self.object, &copts, &mut ws.report);
                if !ws.report.is_clean() || ws.report.contacts.len() < 2 {
                    continue;
                }
                // Prefer grasps that hold the object (force closure), then more fingertips.
                let holds =
                    crate::quality::closure::is_force_closure(&ws.report.contacts, &self.ctx)
                        == Some(true);
                let score = 10 * usize::from(holds) + ws.report.contacts.len();
                if score > best.0 {
                    best = (score, (reach, standoff));
                }
            }
        }
        best.1
    }

    /// The approach the placement is searched for: the fixed wrist's, or for the free wrist
    /// the one its swarm starts from ([`WristMode::Free`]'s `start`, by default the object's
    /// default approach).
    fn placement_approach(&self) -> UnitVec3 {
        match self.settings.wrist {
            WristMode::Fixed { approach } => approach,
            WristMode::Free { start } => start.unwrap_or_else(|| default_approach(&self.object)),
        }
    }

    /// The placement (reach, stand-off) of the object centre in the palm frame: the fixed
    /// wrist's; for the free wrist, the best stand-off at its reach for the approach its swarm
    /// starts from (in `paper` mode, which starts at random, the default stand-off there).
    pub fn placement(&self) -> (Real, Real) {
        self.placement
    }

    /// The free wrist's variables (azimuth, elevation, roll, extra stand-off) of the
    /// placement's pose.
    fn free_wrist_start(&self) -> [Real; 4] {
        let a = self.placement_approach();
        let d = -a.into_inner();
        let (el, az) = (d.z.clamp(-1.0, 1.0).asin(), d.y.atan2(d.x));
        let extra = self.placement.1 - self.default_standoff(&a);
        let (lo, hi) = self.bounds(self.hand.dof_count() + 3);
        [az, el, 0.0, extra.clamp(lo, hi)]
    }

    fn decode_wrist(&self, x: &[Real]) -> Iso3 {
        match self.settings.wrist {
            WristMode::Fixed { .. } => self.fixed_wrist,
            WristMode::Free { .. } => {
                let n = self.hand.dof_count();
                let (az, el, roll, s) = (x[n], x[n + 1], x[n + 2], x[n + 3]);
                let a = UnitVec3::new_normalize(-Vec3::new(
                    el.cos() * az.cos(),
                    el.cos() * az.sin(),
                    el.sin(),
                ));
                self.wrist_pose(&a, roll, self.default_standoff(&a) + s)
            }
        }
    }

    /// Evaluate a decision vector fully (contacts, metrics, violation).
    pub fn grasp(&self, x: &[Real], ws: &mut Workspace) -> Grasp {
        let m = self.metrics.len();
        let mut f = vec![0.0; m];
        let violation = self.evaluate(x, &mut f, ws);
        let contacts = ws.report.contacts.clone();
        let metrics = self
            .metrics
            .iter()
            .map(|q| q.evaluate(&contacts, &self.ctx))
            .collect();
        Grasp {
            dofs: ws.dofs.clone(),
            wrist: *ws.frames.palm(),
            contacts,
            objectives: f,
            metrics,
            violation,
        }
    }
}

impl GraspProblem {
    /// [`Problem::evaluate`], also returning what it found for a regeneration of `x` (the
    /// penetrating fingers, a bit each with [`NOTE_VALID`]; 0 when none is known: a clamped
    /// `x`, whose regeneration poses `x` as it is, or `close` mode).
    fn evaluate_with_note(&self, x: &[Real], f: &mut [Real], ws: &mut Workspace) -> (Real, u64) {
        let clamped = self
            .hand
            .clamp_dofs_into(&x[..self.hand.dof_count()], &mut ws.dofs);
        let wrist = self.decode_wrist(x);
        let copts = self.contact_options();
        match self.settings.contacts {
            ContactMode::Paper => self.pose_paper(&wrist, ws),
            ContactMode::Close => {
                ws.posed.valid = false;
                if !self.close_fingers(&wrist, ws) {
                    f.iter_mut().for_each(|v| *v = UNDEFINED);
                    return (1.0, 0);
                }
                detect_contacts_into(&self.hand, &ws.frames, &self.object, &copts, &mut ws.report);
            }
        }
        // What `regenerate` would find for `x`: valid only when the evaluation used `x`
        // unclamped (regeneration poses the hand from `x` as it is).
        let note = if self.settings.contacts == ContactMode::Paper && !clamped {
            penetration_note(ws.report.penetrations.iter().map(|h| h.link))
        } else {
            0
        };
        let r = &ws.report;
        let mut violation = r.penetrations.iter().map(|h| -h.gap).sum::<Real>();
        let strict = self.settings.feasibility == Feasibility::Strict;
        if strict {
            violation += LINK_CONTACT * r.link_contacts.len() as Real;
        }
        let have = r.contacts.len();
        if have < self.settings.min_contacts {
            // The gaps of the fingertips nearest to touching.
            let need = self.settings.min_contacts - have;
            let sum = smallest_gaps_sum(&r.fingertip_gaps, self.settings.tolerance, need);
            violation += sum + 1e-4;
        }
        let mut unresisted = false;
        let clean = r.penetrations.is_empty() && (!strict || r.link_contacts.is_empty());
        for (k, q) in self.metrics.iter().enumerate() {
            let v = if have == 0 {
                MetricValue::none(Status::NotApplicable)
            } else if !clean && q.expensive() {
                // Infeasible already (a link touches or penetrates): not solved, graded as
                // a grasp that cannot resist the tasks (by the hull distance below).
                unresisted = true;
                MetricValue::none(Status::Infeasible)
            } else {
                q.evaluate(&r.contacts, &self.ctx)
            };
            let sign = if q.direction() == Direction::Higher {
                -1.0
            } else {
                1.0
            };
            match (v.status, v.value) {
                (Status::Ok | Status::Inaccurate | Status::NotForceClosure, Some(val)) => {
                    f[k] = sign * val
                }
                (status, _) => {
                    f[k] = UNDEFINED;
                    violation += 1e-4;
                    unresisted |= status == Status::Infeasible;
                }
            }
        }
        if unresisted && have >= 1 {
            // Graded (0 to 1e-4 more) by how far the contacts are from resisting the task
            // wrenches, so grasps that cannot resist them still show the way to some that
            // can.
            let d = task_cone_distance(&r.contacts, &self.ctx, &mut ws.hull);
            violation += 1e-4 * d;
        }
        (violation, note)
    }
}

impl Problem for GraspProblem {
    type Workspace = Workspace;
    fn name(&self) -> &str {
        &self.name
    }
    fn num_variables(&self) -> usize {
        self.hand.dof_count() + self.wrist_vars()
    }
    fn num_objectives(&self) -> usize {
        self.metrics.len()
    }
    fn bounds(&self, i: usize) -> (Real, Real) {
        let n = self.hand.dof_count();
        if i < n {
            let d = &self.hand.dofs()[i];
            return (d.min, d.max);
        }
        use std::f64::consts::{FRAC_PI_2, PI};
        match i - n {
            0 => (-PI, PI),
            1 => (-FRAC_PI_2, FRAC_PI_2),
            2 => (-PI, PI),
            _ => (-0.02, 0.04),
        }
    }
    fn new_workspace(&self) -> Workspace {
        Workspace {
            frames: self.hand.new_frames(),
            report: ContactReport::default(),
            closer: Closer::new(&self.hand),
            dofs: vec![0.0; self.hand.dof_count()],
            outcomes: vec![CloseOutcome::Fixed; self.hand.fingers().len()],
            hull: Vec::with_capacity(4 * self.hand.fingers().len()),
            note: 0,
            noted_x: vec![0.0; self.num_variables()],
            posed: Posed {
                valid: false,
                dofs: vec![0.0; self.hand.dof_count()],
                wrist: Iso3::identity(),
                fingers: vec![FingerReport::default(); self.hand.fingers().len()],
                palm: Vec::new(),
                palm_touch: Vec::new(),
                changed: vec![false; self.hand.fingers().len()],
                far: vec![0; self.hand.fingers().len()],
                stale: 0,
            },
        }
    }
    /// `close` mode: the open hand, the pre-shape whose closing the placement was chosen for
    /// (a grasp that touches with many fingertips); the searched wrist starts it at
    /// [`WristMode::Free`]'s `start` (by default the object's default approach) with the
    /// placement's stand-off (with `--wrist free` this raises the fronts' hypervolume on
    /// every built-in object over random starts alone).
    /// No guesses in `paper` mode: the paper's PSO starts from random positions (Step 1).
    fn initial_guesses(&self) -> Vec<Vec<Real>> {
        match (self.settings.contacts, self.settings.wrist) {
            (ContactMode::Close, WristMode::Fixed { .. }) => vec![self.hand.zero_pose().dofs],
            (ContactMode::Close, WristMode::Free { .. }) => {
                let mut x = self.hand.zero_pose().dofs;
                x.extend(self.free_wrist_start());
                vec![x]
            }
            _ => Vec::new(),
        }
    }
    fn evaluate(&self, x: &[Real], f: &mut [Real], ws: &mut Workspace) -> Real {
        let (violation, note) = self.evaluate_with_note(x, f, ws);
        ws.remember(x, note);
        violation
    }
    /// `paper` mode: pose `x` and detect its contacts; true when a finger with variables
    /// penetrates (the regeneration redraws that finger, so its metrics and violation are not
    /// computed), with the penetrating fingers kept for the regeneration. Most evaluations of the
    /// paper's PSO end that way (84% on the sphere).
    fn screen(&self, x: &[Real], ws: &mut Workspace) -> bool {
        ws.note = 0;
        if self.settings.contacts != ContactMode::Paper {
            return false;
        }
        // A clamped `x` gets no note (its regeneration poses `x` as it is).
        if self
            .hand
            .clamp_dofs_into(&x[..self.hand.dof_count()], &mut ws.dofs)
        {
            return false;
        }
        let wrist = self.decode_wrist(x);
        // A finger that will be redrawn needs no more detection than its first penetration.
        self.pose_paper_parts(&wrist, self.redrawable, ws);
        let fingers = &ws.posed.fingers;
        let penetrating = fingers.iter().map(|f| {
            let hit = f.tip_penetration.as_ref().or(f.penetrations.first());
            hit.map(|h| h.link)
        });
        let note = penetration_note(penetrating.flatten());
        let doomed = note & self.redrawable != 0;
        ws.remember(x, if doomed { note } else { 0 });
        doomed
    }
    fn regenerate(&self, x: &mut [Real], ws: &mut Workspace, rng: &mut SwarmRng) -> bool {
        if self.settings.contacts != ContactMode::Paper {
            return false;
        }
        // What the evaluation or screen of this `x` just found, where it was kept.
        let note = ws.note_for(x);
        if note & NOTE_VALID != 0 {
            return self.redraw_fingers(note, x, rng);
        }
        // Redraw the variables of every finger that penetrates, as the paper's Step 1 does.
        let n = self.hand.dof_count();
        ws.dofs.copy_from_slice(&x[..n]);
        let wrist = self.decode_wrist(x);
        self.pose_paper(&wrist, ws);
        let note = penetration_note(ws.report.penetrations.iter().map(|h| h.link));
        if note & NOTE_VALID != 0 {
            return self.redraw_fingers(note, x, rng);
        }
        // More fingers than a note holds: each penetrating finger once, in finger order.
        let mut fingers: Vec<usize> = ws
            .report
            .penetrations
            .iter()
            .filter_map(hit_finger)
            .collect();
        fingers.sort_unstable();
        fingers.dedup();
        fingers
            .iter()
            .fold(false, |c, &f| self.redraw_finger(f, x, rng) | c)
    }
}

/// The objective value of an infeasible grasp whose metric has no value (too few contacts,
/// a task it cannot resist, fingers that could not close); such a grasp is compared by its
/// violation only.
pub const UNDEFINED: Real = 1e3;

/// `paper` mode's bound on a fingertip contact's angle: the cosine of the largest angle
/// between the pad's normal and the direction into the object at the contact, 90 degrees (the
/// surface lies in front of the pad's plane). The back of a fingertip touching is no contact.
pub const PAD_FACING: Real = 0.0;

/// The violation a touching link other than a fingertip adds (m): more than undefined
/// objectives and the grading together.
pub const LINK_CONTACT: Real = 1e-3;

/// Set in a note (what an evaluation found for a regeneration) that lists the penetrating
/// fingers.
const NOTE_VALID: u64 = 1 << 63;
/// Fingers a note can list: bit `f` for finger `f`.
const NOTE_FINGERS: usize = 63;

/// The finger of a penetrating link (none for the palm).
fn hit_finger(hit: &crate::contact::LinkHit) -> Option<usize> {
    link_finger(hit.link)
}

/// The finger of a link (none for the palm).
fn link_finger(link: crate::contact::LinkId) -> Option<usize> {
    match link {
        crate::contact::LinkId::Fingertip { finger }
        | crate::contact::LinkId::Link { finger, .. } => Some(finger),
        crate::contact::LinkId::Palm => None,
    }
}

/// The sum, smallest first, of the `k` smallest `|gap|` above `tol` among the first 64 of
/// `gaps` (fewer when fewer are above it).
fn smallest_gaps_sum(gaps: &[Real], tol: Real, k: usize) -> Real {
    // Few wanted (a grasp needs a few more contacts): the smallest four so far, ascending,
    // each gap passed down them by min and max (no branch on the values); one not above
    // `tol` (or NaN) passes as infinity and is not counted.
    const FEW: usize = 4;
    if k <= FEW {
        let mut best = [Real::INFINITY; FEW];
        let mut valid = 0;
        for g in gaps.iter().take(64) {
            let a = g.abs();
            let counts = a > tol;
            valid += usize::from(counts);
            let mut a = if counts { a } else { Real::INFINITY };
            for b in &mut best {
                (*b, a) = (b.min(a), b.max(a));
            }
        }
        return best[..k.min(valid)].iter().fold(0.0, |s, a| s + a);
    }
    // The smallest `k` so far, ascending (a hand has few fingers: insertion).
    const K: usize = 16;
    if k > K {
        return sum_by_selection(gaps, tol, k);
    }
    let mut best = [0.0; K];
    let mut n = 0;
    for g in gaps.iter().take(64) {
        let a = g.abs();
        if a.is_nan() || a <= tol {
            continue;
        }
        if n == k {
            if k == 0 || a >= best[n - 1] {
                continue;
            }
            n -= 1;
        }
        let mut j = n;
        while j > 0 && best[j - 1] > a {
            best[j] = best[j - 1];
            j -= 1;
        }
        best[j] = a;
        n += 1;
    }
    best[..n].iter().fold(0.0, |s, a| s + a)
}

/// [`smallest_gaps_sum`] by repeatedly taking the smallest remaining one.
fn sum_by_selection(gaps: &[Real], tol: Real, k: usize) -> Real {
    let (mut taken, mut sum) = (0u64, 0.0);
    for _ in 0..k {
        let mut next: Option<(usize, Real)> = None;
        for (i, g) in gaps.iter().enumerate().take(64) {
            let a = g.abs();
            if a > tol && taken & (1 << i) == 0 && next.is_none_or(|(_, b)| a < b) {
                next = Some((i, a));
            }
        }
        let Some((i, a)) = next else { break };
        taken |= 1 << i;
        sum += a;
    }
    sum
}

/// The fingers of the penetrating links (the palm names none), as a note for
/// [`Problem::regenerate`]: a bit per finger; 0 (no note) when a finger's index
/// does not fit.
fn penetration_note(penetrating: impl Iterator<Item = crate::contact::LinkId>) -> u64 {
    let mut note = NOTE_VALID;
    for finger in penetrating.filter_map(link_finger) {
        if finger >= NOTE_FINGERS {
            return 0;
        }
        note |= 1 << finger;
    }
    note
}

impl GraspProblem {
    /// `paper` mode: the frames and the contact report of `ws.dofs` at `wrist`, recomputing
    /// only the fingers whose variables changed since the workspace last posed the hand (all
    /// of them when the wrist moved) and the palm when the wrist moved.
    fn pose_paper(&self, wrist: &Iso3, ws: &mut Workspace) {
        self.pose_paper_parts(wrist, 0, ws);
        let p = &ws.posed;
        ws.report.assemble(&p.fingers, &p.palm, &p.palm_touch);
    }

    /// [`GraspProblem::pose_paper`] without assembling the report: the frames and the
    /// finger and palm reports in `ws.posed` (`ws.report` is left as it was). A finger in
    /// `stop` (a bit each) stops its detection at its first penetration
    /// ([`screen_fingers_into`]); its report is then incomplete, and posed again next time.
    fn pose_paper_parts(&self, wrist: &Iso3, stop: u64, ws: &mut Workspace) {
        let copts = &self.contact_options();
        let p = &mut ws.posed;
        let moved = !p.valid || p.wrist != *wrist;
        if moved {
            self.hand.set_palm_unchecked(wrist, &mut ws.frames);
            p.palm.clear();
            p.palm_touch.clear();
            let (pen, touch) = (&mut p.palm, &mut p.palm_touch);
            detect_palm_into(&self.hand, &ws.frames, &self.object, copts, pen, touch);
        }
        for (f, (c, dofs)) in p.changed.iter_mut().zip(&self.finger_drives).enumerate() {
            *c = moved
                || (f < 64 && p.stale & (1 << f) != 0)
                || dofs
                    .iter()
                    .any(|&d| p.dofs[d].to_bits() != ws.dofs[d].to_bits());
        }
        // The lanes measure the links against the object's bounding sphere as they pose
        // them, so detection skips the far ones (most) without testing them.
        let probe = self.probe;
        let (changed, far) = (&p.changed, &mut p.far);
        self.hand
            .forward_fingers_probed(changed, &ws.dofs, &mut ws.frames, probe, far);
        let (hand, frames, object) = (&self.hand, &ws.frames, &self.object);
        let fingers = &mut p.fingers;
        // Every stale finger was posed again: the incomplete reports are those stopped now.
        p.stale = screen_fingers_into(hand, frames, object, copts, (changed, far), stop, fingers);
        p.dofs.copy_from_slice(&ws.dofs);
        p.wrist = *wrist;
        p.valid = true;
    }

    /// [`GraspProblem::redraw_finger`] for each finger of a valid `note`, in finger order;
    /// true when any had variables.
    fn redraw_fingers(&self, note: u64, x: &mut [Real], rng: &mut SwarmRng) -> bool {
        // The set bits, lowest first.
        let mut left = note & !NOTE_VALID;
        let mut changed = false;
        while left != 0 {
            changed |= self.redraw_finger(left.trailing_zeros() as usize, x, rng);
            left &= left - 1;
        }
        changed
    }

    /// Redraw every driven variable of `finger` uniformly within its range (the paper's
    /// Step 1 for a finger that collides); true when it has any.
    fn redraw_finger(&self, finger: usize, x: &mut [Real], rng: &mut SwarmRng) -> bool {
        let Some(dofs) = self.finger_dofs.get(finger) else {
            return false;
        };
        for &i in dofs {
            let d = &self.hand.dofs()[i];
            x[i] = d.min + (d.max - d.min) * rng.random::<Real>();
        }
        !dofs.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// The insertion of the smallest gaps sums what repeated selection does, to the bit:
    /// ties, NaNs, gaps within the tolerance, fewer above it than wanted, more than its
    /// buffer wanted.
    #[test]
    fn smallest_gaps_sum_is_the_sum_of_repeated_selection() {
        let mut rng = SwarmRng::seed_from_u64(5);
        for trial in 0..2000 {
            let n = rng.random_range(0..12);
            let gaps: Vec<Real> = (0..n)
                .map(|_| match rng.random_range(0..8) {
                    0 => Real::NAN,
                    1 => 5e-4,
                    2 => -0.002,
                    3 => 0.002,
                    _ => 0.05 * (rng.random::<Real>() - 0.3),
                })
                .collect();
            let k = if trial % 100 == 0 {
                20
            } else {
                rng.random_range(0..6)
            };
            let (a, b) = (
                smallest_gaps_sum(&gaps, 1e-3, k),
                sum_by_selection(&gaps, 1e-3, k),
            );
            assert_eq!(a.to_bits(), b.to_bits(), "{gaps:?} k {k}: {a} {b}");
        }
        // By hand: the two smallest above 1 mm of |gaps|.
        let s = smallest_gaps_sum(&[0.004, -0.002, 0.0005, 0.003], 1e-3, 2);
        assert!((s - 0.005).abs() < 1e-15, "{s}");
    }
}

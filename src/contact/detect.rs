//! Contact detection for a configured hand (see the module docs of [`super`]).

use super::{Contact, ContactModel};
use crate::hand::{Hand, HandFrames};
use crate::math::Real;
use crate::object::Object;

/// Detection settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactOptions {
    /// Contact tolerance (m): a fingertip within it of the surface touches; a link deeper
    /// than it penetrates.
    pub tolerance: Real,
    /// Contact model given to every fingertip contact.
    pub model: ContactModel,
    /// Where set, a fingertip touches with its pad only where the pad faces the object: the
    /// angle between the pad's normal and the direction from the pad's centre to the closest
    /// surface point at most `acos(pad_facing)` (0: the pad's front half). A fingertip within
    /// the tolerance whose pad faces away (its back touches) is a touching link, not a
    /// contact.
    pub pad_facing: Option<Real>,
}

impl Default for ContactOptions {
    fn default() -> Self {
        ContactOptions {
            tolerance: 1e-3,
            model: ContactModel::Hard,
            pad_facing: None,
        }
    }
}

/// Which rigid body of the hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkId {
    /// The palm.
    Palm,
    /// The link after joint `joint` (index within the finger) of finger `finger`.
    Link {
        /// Finger index.
        finger: usize,
        /// Joint index within the finger.
        joint: usize,
    },
    /// The fingertip pad of a finger.
    Fingertip {
        /// Finger index.
        finger: usize,
    },
}

impl LinkId {
    /// A readable name (`palm`, `index/index_pip`, `thumb/tip`).
    pub fn name(&self, hand: &Hand) -> String {
        match *self {
            LinkId::Palm => "palm".into(),
            LinkId::Link { finger, joint } => {
                let f = &hand.fingers()[finger];
                format!("{}/{}", f.name, f.joints[joint].name)
            }
            LinkId::Fingertip { finger } => format!("{}/tip", hand.fingers()[finger].name),
        }
    }
}

/// A link that penetrates or touches the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkHit {
    /// Which body.
    pub link: LinkId,
    /// Its signed gap (m), negative inside.
    pub gap: Real,
}

/// Everything detection found. Reuse one report across calls to avoid allocation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ContactReport {
    /// Fingertip contacts, in finger order.
    pub contacts: Vec<Contact>,
    /// Fingertip pad gap of every finger (m), in finger order.
    pub fingertip_gaps: Vec<Real>,
    /// Bodies deeper in the object than the tolerance (illegal collisions).
    pub penetrations: Vec<LinkHit>,
    /// Links (not fingertips) that touch the surface within the tolerance.
    pub link_contacts: Vec<LinkHit>,
}

impl ContactReport {
    /// True when no body penetrates and nothing but fingertips touch.
    pub fn is_clean(&self) -> bool {
        self.penetrations.is_empty() && self.link_contacts.is_empty()
    }
    /// Deepest penetration depth (m, >= 0).
    pub fn max_penetration(&self) -> Real {
        self.penetrations
            .iter()
            .map(|h| -h.gap)
            .fold(0.0, Real::max)
    }
}

/// Detect contacts; allocates a fresh report.
pub fn detect_contacts(
    hand: &Hand,
    frames: &HandFrames,
    object: &Object,
    opts: &ContactOptions,
) -> ContactReport {
    let mut r = ContactReport::default();
    detect_contacts_into(hand, frames, object, opts, &mut r);
    r
}

/// What detection finds for one finger (see [`detect_fingers_into`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct FingerReport {
    /// The fingertip pad's gap (m).
    pub tip_gap: Real,
    /// The pad's contact, when it touches.
    pub contact: Option<Contact>,
    /// The pad's penetration, when it is deeper than the tolerance.
    pub tip_penetration: Option<LinkHit>,
    /// The fingertip within the tolerance with its pad facing away
    /// ([`ContactOptions::pad_facing`]): a touch, not a contact.
    pub tip_touch: Option<LinkHit>,
    /// The finger's links (not its pad) deeper than the tolerance.
    pub penetrations: Vec<LinkHit>,
    /// The finger's links touching the surface within the tolerance.
    pub link_contacts: Vec<LinkHit>,
}

/// The pad of finger `fi`: its gap, and its contact, penetration or touch, in a report
/// without links (which allocates nothing).
fn detect_tip(
    hand: &Hand,
    frames: &HandFrames,
    object: &Object,
    opts: &ContactOptions,
    fi: usize,
) -> FingerReport {
    let mut r = FingerReport::default();
    detect_tip_into(hand, frames, object, opts, fi, &mut r);
    r
}

/// [`detect_tip`] written into `report`'s pad fields in place (most pads are free: two
/// `None`s and a gap, no copy of a whole contact).
#[inline(always)]
fn detect_tip_into(
    hand: &Hand,
    frames: &HandFrames,
    object: &Object,
    opts: &ContactOptions,
    fi: usize,
    report: &mut FingerReport,
) {
    let tol = opts.tolerance;
    let tip = frames.fingertips()[fi];
    let s = object.query(&tip.point);
    let gap = s.distance - hand.fingers()[fi].tip.radius;
    report.tip_gap = gap;
    report.contact = None;
    report.tip_penetration = None;
    report.tip_touch = None;
    let faces = |cos: Real| tip.normal.dot(&-s.normal) >= cos;
    if gap < -tol {
        report.tip_penetration = Some(LinkHit {
            link: LinkId::Fingertip { finger: fi },
            gap,
        });
    } else if gap <= tol && !opts.pad_facing.is_none_or(faces) {
        // Its back touches: a touch, not a contact.
        report.tip_touch = Some(LinkHit {
            link: LinkId::Fingertip { finger: fi },
            gap,
        });
    } else if gap <= tol {
        report.contact = Some(Contact {
            point: s.point,
            normal: -s.normal,
            mu: object.friction(),
            finger: fi,
            model: opts.model,
            gap,
        });
    }
}

/// The links of finger `fi` (whose pad has gap `gap`): penetrations and touches pushed in
/// joint order. Bit `k` of `far` set: the link after joint `k` is known to be beyond the
/// tolerance (its geometry is not tested); with [`crate::hand::MEASURED`], a clear bit of a
/// measurable link means it is within the object's bounding sphere.
fn detect_links(
    hand: &Hand,
    frames: &HandFrames,
    object: &Object,
    opts: &ContactOptions,
    (fi, gap, far): (usize, Real, u64),
    penetrations: &mut Vec<LinkHit>,
    link_contacts: &mut Vec<LinkHit>,
) {
    detect_links_until(
        hand,
        frames,
        object,
        opts,
        (fi, gap, far),
        false,
        penetrations,
        link_contacts,
    );
}

/// [`detect_links`]; with `stop`, it returns at the first penetration it pushes (true then).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn detect_links_until(
    hand: &Hand,
    frames: &HandFrames,
    object: &Object,
    opts: &ContactOptions,
    (fi, gap, far): (usize, Real, u64),
    stop: bool,
    penetrations: &mut Vec<LinkHit>,
    link_contacts: &mut Vec<LinkHit>,
) -> bool {
    let tol = opts.tolerance;
    let finger = &hand.fingers()[fi];
    let tip = frames.fingertips()[fi];
    let tip_touch = gap.abs() <= tol;
    let measured = far & crate::hand::MEASURED != 0;
    for (k, joint) in finger.joints.iter().enumerate() {
        if k < 63 && far & (1 << k) != 0 {
            continue;
        }
        let frame = &frames.links()[finger.first_joint() + k];
        // A link the lanes measured within the probe (the object's bounding sphere) needs
        // no second bounding-sphere test: only a mesh's distance grid can still rule it out.
        let near = measured && crate::hand::measurable(&joint.geometry);
        for g in &joint.geometry {
            let beyond = if near {
                object.grid_exceeds(g, frame, tol)
            } else {
                object.gap_exceeds(g, frame, tol)
            };
            if beyond {
                continue;
            }
            let c = object.clearance(g, frame, tol);
            if c.gap > tol {
                continue;
            }
            let link = LinkId::Link {
                finger: fi,
                joint: k,
            };
            // Whether the link's closest point is the pad's (only asked where it matters).
            let near_tip = || (c.on_geometry - tip.point).norm() <= finger.tip.radius + tol;
            if c.gap < -tol {
                // The pad's own penetration is already reported as the fingertip's.
                if !(gap < -tol && near_tip()) {
                    penetrations.push(LinkHit { link, gap: c.gap });
                    if stop {
                        return true;
                    }
                }
            } else if !(tip_touch && near_tip()) {
                link_contacts.push(LinkHit { link, gap: c.gap });
            }
        }
    }
    false
}

/// The palm: penetrations and touches pushed.
pub(crate) fn detect_palm_into(
    hand: &Hand,
    frames: &HandFrames,
    object: &Object,
    opts: &ContactOptions,
    penetrations: &mut Vec<LinkHit>,
    link_contacts: &mut Vec<LinkHit>,
) {
    let tol = opts.tolerance;
    for g in hand.palm_geometry() {
        if object.gap_exceeds(g, frames.palm(), tol) {
            continue;
        }
        let c = object.clearance(g, frames.palm(), tol);
        let hit = LinkHit {
            link: LinkId::Palm,
            gap: c.gap,
        };
        if c.gap < -tol {
            penetrations.push(hit);
        } else if c.gap <= tol {
            link_contacts.push(hit);
        }
    }
}

/// Every finger `fi` with `changed[fi]`: its pad and links into `out[fi]`, a reused report
/// (what [`detect_contacts_into`] finds for that finger; see [`ContactReport::assemble`]).
/// Bit `k` of `far[fi]` (where given) set: the link after the finger's joint `k` is known
/// to be beyond the tolerance, as [`Hand::forward_fingers_probed`] reports it with the
/// object's [`Object::probe`]; its geometry is not tested (the report is the same).
#[cfg(test)]
pub(crate) fn detect_fingers_into(
    hand: &Hand,
    frames: &HandFrames,
    object: &Object,
    opts: &ContactOptions,
    (changed, far): (&[bool], &[u64]),
    out: &mut [FingerReport],
) {
    screen_fingers_into(hand, frames, object, opts, (changed, far), 0, out);
}

/// [`detect_fingers_into`], except that a finger `fi` with bit `fi` of `stop` set stops at
/// its first penetration (its pad's, else its first link's): its report then lists that one
/// penetration and is otherwise incomplete. Returns the fingers that stopped so (a bit
/// each): enough to tell which fingers penetrate, as a regeneration needs, for less.
pub(crate) fn screen_fingers_into(
    hand: &Hand,
    frames: &HandFrames,
    object: &Object,
    opts: &ContactOptions,
    (changed, far): (&[bool], &[u64]),
    stop: u64,
    out: &mut [FingerReport],
) -> u64 {
    let mut stopped = 0;
    for (fi, report) in out.iter_mut().enumerate() {
        if !changed[fi] {
            continue;
        }
        detect_tip_into(hand, frames, object, opts, fi, report);
        report.penetrations.clear();
        report.link_contacts.clear();
        let stop = fi < 64 && stop & (1 << fi) != 0;
        if stop && report.tip_penetration.is_some() {
            stopped |= 1 << fi;
            continue;
        }
        if detect_links_until(
            hand,
            frames,
            object,
            opts,
            (fi, report.tip_gap, far.get(fi).copied().unwrap_or(0)),
            stop,
            &mut report.penetrations,
            &mut report.link_contacts,
        ) {
            stopped |= 1 << fi;
        }
    }
    stopped
}

impl ContactReport {
    /// The report of the whole hand from its fingers' and the palm's, in the order
    /// [`detect_contacts_into`] gives (pads' penetrations first, then the links' by finger,
    /// then the palm's).
    pub(crate) fn assemble(
        &mut self,
        fingers: &[FingerReport],
        palm: &[LinkHit],
        palm_touch: &[LinkHit],
    ) {
        self.contacts.clear();
        self.fingertip_gaps.clear();
        self.penetrations.clear();
        self.link_contacts.clear();
        for f in fingers {
            self.fingertip_gaps.push(f.tip_gap);
            if let Some(c) = f.contact {
                self.contacts.push(c);
            }
            if let Some(h) = f.tip_penetration {
                self.penetrations.push(h);
            }
            if let Some(h) = f.tip_touch {
                self.link_contacts.push(h);
            }
        }
        // Mostly empty: skip the calls (assembling was 3% of a paper PSO run).
        let add = |to: &mut Vec<LinkHit>, from: &[LinkHit]| {
            if !from.is_empty() {
                to.extend_from_slice(from);
            }
        };
        for f in fingers {
            add(&mut self.penetrations, &f.penetrations);
            add(&mut self.link_contacts, &f.link_contacts);
        }
        add(&mut self.penetrations, palm);
        add(&mut self.link_contacts, palm_touch);
    }
}

/// Fingertips only: fill `contacts`, `fingertip_gaps` and the fingertip entries of
/// `penetrations` (links are not examined). This is the paper's contact model and the fast
/// path of a swarm evaluation.
pub fn detect_fingertips_into(
    hand: &Hand,
    frames: &HandFrames,
    object: &Object,
    opts: &ContactOptions,
    out: &mut ContactReport,
) {
    out.contacts.clear();
    out.fingertip_gaps.clear();
    out.penetrations.clear();
    out.link_contacts.clear();
    for fi in 0..hand.fingers().len() {
        let r = detect_tip(hand, frames, object, opts, fi);
        out.fingertip_gaps.push(r.tip_gap);
        out.contacts.extend(r.contact);
        out.penetrations.extend(r.tip_penetration);
        out.link_contacts.extend(r.tip_touch);
    }
}

/// Detect contacts into a reused report (no allocation once its vectors have grown).
pub fn detect_contacts_into(
    hand: &Hand,
    frames: &HandFrames,
    object: &Object,
    opts: &ContactOptions,
    out: &mut ContactReport,
) {
    detect_fingertips_into(hand, frames, object, opts, out);
    for fi in 0..hand.fingers().len() {
        let gap = out.fingertip_gaps[fi];
        detect_links(
            hand,
            frames,
            object,
            opts,
            (fi, gap, 0),
            &mut out.penetrations,
            &mut out.link_contacts,
        );
    }
    detect_palm_into(
        hand,
        frames,
        object,
        opts,
        &mut out.penetrations,
        &mut out.link_contacts,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ball that touches the index fingertip on its pad, then on its back (the nail side):
    /// with `pad_facing` the first is a contact and the second a touching fingertip (a link
    /// touch, not a contact); without it both are contacts. Angles measured by hand: the pad
    /// faces +z at the zero pose, so the ball above the pad is at 0 degrees and below it at
    /// 180.
    #[test]
    fn the_back_of_a_fingertip_is_no_contact_where_pads_must_face() {
        use crate::hand::human::human_hand;
        use crate::math::Iso3;
        let hand = human_hand();
        let frames = hand
            .forward(&hand.zero_pose())
            .unwrap_or_else(|e| panic!("{e}"));
        let tip = frames.fingertips()[1];
        let r_tip = hand.fingers()[1].tip.radius;
        let ball = |side: Real| {
            // The 5 cm sphere, 0.5 mm from the pad's sphere on the given side of the pad.
            let at = tip.point + tip.normal * side * (r_tip + 0.025 + 0.0005);
            Object::builtin("sphere")
                .unwrap_or_else(|e| panic!("{e}"))
                .with_pose(Iso3::translation(at.x, at.y, at.z))
        };
        let facing = ContactOptions {
            pad_facing: Some(0.0),
            ..Default::default()
        };
        for (side, faces) in [(1.0, true), (-1.0, false)] {
            let obj = ball(side);
            let any = detect_contacts(&hand, &frames, &obj, &ContactOptions::default());
            assert!(any.contacts.iter().any(|c| c.finger == 1), "side {side}");
            let r = detect_contacts(&hand, &frames, &obj, &facing);
            let touches =
                (r.link_contacts.iter()).any(|h| h.link == LinkId::Fingertip { finger: 1 });
            assert_eq!(
                r.contacts.iter().any(|c| c.finger == 1),
                faces,
                "side {side}"
            );
            assert_eq!(touches, !faces, "side {side}: {:?}", r.link_contacts);
        }
    }

    #[test]
    fn per_finger_reports_assemble_into_the_whole_hands() {
        // Detection finger by finger (what paper mode caches) and the palm, assembled, is the
        // report of the whole hand: the same contacts, gaps, penetrations and touches in the
        // same order, over random poses that touch, penetrate and miss; so too when the lanes
        // that pose the fingers have found the links beyond the object's bounding sphere (which
        // detection then skips).
        use crate::contact::{
            detect_contacts, ContactOptions, ContactReport, FingerReport, LinkId,
        };
        use crate::hand::human::human_hand;
        use crate::math::{Iso3, SwarmRng, Vec3};
        use crate::object::Object;
        use rand::{RngExt, SeedableRng};
        let hand = human_hand();
        let opts = ContactOptions::default();
        let mut rng = SwarmRng::seed_from_u64(9);
        let mut frames = hand.new_frames();
        let mut fingers = vec![FingerReport::default(); hand.fingers().len()];
        let (mut palm, mut palm_touch) = (Vec::new(), Vec::new());
        let mut assembled = ContactReport::default();
        let mut seen = [0usize; 3];
        let (mut skipped, mut stopped_early) = (0, 0);
        for (name, at) in [
            ("sphere", Vec3::new(0.08, 0.0, 0.07)),
            ("cube", Vec3::new(0.14, 0.0, 0.07)),
            ("barrel", Vec3::new(0.08, 0.0, 0.08)),
        ] {
            for _ in 0..300 {
                // Anywhere from in front of the fingers to into the palm.
                let shift = Vec3::new(rng.random(), rng.random::<f64>() - 0.5, rng.random()) * 0.08;
                let obj = Object::builtin(name).unwrap().with_pose(Iso3::translation(
                    at.x - shift.x,
                    at.y - shift.y,
                    at.z - shift.z,
                ));
                let dofs: Vec<f64> = hand
                    .dofs()
                    .iter()
                    .map(|d| d.min + (d.max - d.min) * rng.random::<f64>())
                    .collect();
                hand.forward_unchecked(&dofs, &Iso3::identity(), &mut frames);
                let whole = detect_contacts(&hand, &frames, &obj, &opts);
                palm.clear();
                palm_touch.clear();
                detect_palm_into(&hand, &frames, &obj, &opts, &mut palm, &mut palm_touch);
                let all = vec![true; hand.fingers().len()];
                let none = vec![0u64; all.len()];
                detect_fingers_into(&hand, &frames, &obj, &opts, (&all, &none), &mut fingers);
                assembled.assemble(&fingers, &palm, &palm_touch);
                assert_eq!(assembled, whole, "{name}");
                // Posed again by the lanes with the object's probe: the same frames, and the
                // links found far skipped.
                let mut far = vec![0u64; all.len()];
                let probe = obj.probe(opts.tolerance);
                hand.forward_fingers_probed(&all, &dofs, &mut frames, probe, &mut far);
                skipped += (far.iter())
                    .map(|f| (f & !crate::hand::MEASURED).count_ones() as usize)
                    .sum::<usize>();
                detect_fingers_into(&hand, &frames, &obj, &opts, (&all, &far), &mut fingers);
                assembled.assemble(&fingers, &palm, &palm_touch);
                assert_eq!(assembled, whole, "{name}");
                // Screened (each finger may stop at its first penetration): the fingers that stop
                // are those that penetrate, each report then holds that first penetration (the
                // pad's, else its first link's), and every other finger's report is complete.
                let full = fingers.clone();
                let stop = (1u64 << all.len()) - 1;
                let mut screened = vec![FingerReport::default(); all.len()];
                let stopped = screen_fingers_into(
                    &hand,
                    &frames,
                    &obj,
                    &opts,
                    (&all, &far),
                    stop,
                    &mut screened,
                );
                for (fi, (s, f)) in screened.iter().zip(&full).enumerate() {
                    let first = f.tip_penetration.or(f.penetrations.first().copied());
                    assert_eq!(stopped & (1 << fi) != 0, first.is_some(), "{name} {fi}");
                    if first.is_some() {
                        assert_eq!(s.tip_penetration.or(s.penetrations.first().copied()), first);
                        assert!(
                            s.penetrations.len() <= 1 && s.tip_gap.to_bits() == f.tip_gap.to_bits()
                        );
                        stopped_early += usize::from(f.penetrations.len() > s.penetrations.len());
                    } else {
                        assert_eq!(s, f, "{name} {fi}");
                    }
                }
                seen[0] += usize::from(!whole.contacts.is_empty());
                // The palm's penetration after some finger's (the order is part of the report).
                let palm_pen = whole.penetrations.iter().any(|h| h.link == LinkId::Palm);
                let link_pen = whole.penetrations.iter().any(|h| h.link != LinkId::Palm);
                seen[1] += usize::from(palm_pen && link_pen);
                seen[2] += usize::from(!whole.link_contacts.is_empty());
            }
        }
        // Of the 10,800 links the lanes posed (900 poses, four fingers, three capsules), 5,933
        // were found beyond and skipped.
        assert!(skipped > 4000, "{skipped} links skipped");
        assert!(
            stopped_early > 10,
            "{stopped_early} screens stopped before a penetration"
        );
        assert!(
            seen.iter().all(|&s| s >= 5),
            "contacts, penetrations, touches seen: {seen:?}"
        );
    }
}

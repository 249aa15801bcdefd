//! The paper's human-like hand (Walha, Bezine and Alimi 2012): five fingers of four revolute
//! joints each, pivot (abduction), proximal, intermediate and distal, with the intermediate
//! joint coupled to the distal one as PIP = 3/2 DIP (eq. 1). Three driven variables per
//! finger, fifteen in all; the wrist's six DOF place the palm in the world.
//!
//! # Kinematics (Denavit-Hartenberg, standard convention)
//! Every finger, the thumb included, has the same chain from its base frame `B` (x distal
//! along the finger at rest, z the abduction axis, the direction the finger's pad faces):
//!
//! | joint | theta | d | a | alpha |
//! |---|---|---|---|---|
//! | pivot (abduction) | q1 | 0 | 0 | +90 deg |
//! | proximal | q2 | 0 | L1 | 0 |
//! | intermediate | q3 = 1.5 q4 | 0 | L2 | 0 |
//! | distal | q4 | 0 | L3 | 0 |
//!
//! so positive flexion curls a finger toward its pad side. For the thumb, `L1, L2, L3` are the
//! metacarpal, proximal and distal segments (joints CMC abduction, CMC flexion, MCP, IP); for
//! the other fingers the proximal, middle and distal phalanges (MCP abduction, MCP, PIP, DIP).
//!
//! # Segment lengths
//! Buchholz, Armstrong and Goldstein (1992), "Anthropometric data for describing the
//! kinematics of the human hand", Ergonomics 35(3):261-273, Table 1 (segment length as a
//! fraction of hand length), with hand length 0.19 m by default:
//!
//! | finger | metacarpal | proximal | middle | distal |
//! |---|---|---|---|---|
//! | thumb | 0.251 | 0.196 | - | 0.158 |
//! | index | 0.374 | 0.245 | 0.143 | 0.097 |
//! | middle | 0.373 | 0.277 | 0.170 | 0.108 |
//! | ring | 0.336 | 0.259 | 0.165 | 0.107 |
//! | little | 0.295 | 0.206 | 0.117 | 0.093 |
//!
//! # Palm layout (palm frame: origin at the wrist, x distal, z out of the palm, y = z x x,
//! the thumb on -y: a right hand)
//! The MCP joint of each long finger sits at `x = metacarpal length`, `z = 0`, with
//! `y = -0.025, -0.006, 0.012, 0.028 m` (index to little) scaled with hand length; the
//! fingers' base frames are parallel to the palm frame. The thumb's CMC joint sits at
//! `(0.105, -0.147, 0) * hand length`; its base frame is the palm frame turned by
//! roll -60, pitch -20, yaw -45 degrees (URDF rpy): pointing distally and radially, lifted out of
//! the palm plane, its pad turned to face the fingers (opposition). The palm is a box spanning
//! `x in [0, 0.316], y in [-0.21, 0.19], z in [-0.084, 0.042]` hand lengths.
//!
//! # Joint limits: the paper's Table 2 as printed (degrees)
//!
//! | finger | distal | intermediate | proximal | pivot |
//! |---|---|---|---|---|
//! | thumb | -10..30 | 0..60 | 0..90 | -10..100 |
//! | index | -30..90 | 0..110 | 0..90 | -20..10 |
//! | middle | -30..90 | 0..110 | 0..90 | -15..15 |
//! | ring | -30..90 | 0..110 | 0..90 | -10..20 |
//! | little | -30..90 | 0..110 | 0..90 | -10..40 |
//!
//! Distal, intermediate and proximal are the DIP, PIP and MCP flexions of a long finger (the
//! thumb's IP, MCP and CMC flexion); the pivot is the abduction at the MCP (the thumb's CMC),
//! positive toward the little finger's side (+y of the palm), so that each finger's larger
//! range is the way it spreads (the index toward the thumb, the ring and little fingers
//! away). With PIP = 1.5 DIP the driven DIP variable takes the range that keeps both joints
//! within their limits: [0, 73.33] for the long fingers (a negative DIP would bend the PIP
//! backwards), [0, 30] for the thumb (its MCP within [0, 45]). `graspswarm hand show human`
//! prints the result.
//!
//! # Collision geometry and fingertips
//! Each phalanx is a capsule along its segment (radii 11-7 mm, thinner distally and for the
//! little finger). The fingertip is a pad sphere of the distal radius centred one radius
//! behind the tip of the distal segment, so the pad's front reaches the anatomical fingertip;
//! its normal is the distal link's +y axis (the palmar side).
//!
//! ```
//! let hand = graspswarm::hand::human::human_hand();
//! let names: Vec<_> = hand.fingers().iter().map(|f| f.name.as_str()).collect();
//! assert_eq!(names, ["thumb", "index", "middle", "ring", "little"]);
//! ```

use super::file::{
    DhParams, DriveDesc, FingerDesc, FingertipDesc, GeometryDesc, HandDescription, JointDesc,
    OriginDesc, PalmDesc,
};
use super::{CloseDirection, Hand};
use crate::error::Result;

/// Default hand length (m), wrist crease to the tip of the middle finger.
pub const HAND_LENGTH: f64 = 0.19;

/// The paper's coupling ratio: PIP = 3/2 DIP.
pub const PIP_DIP_RATIO: f64 = 1.5;

struct FingerSpec {
    name: &'static str,
    /// Segment lengths as fractions of hand length: [L1, L2, L3].
    seg: [f64; 3],
    /// Base position as fractions of hand length.
    base: [f64; 3],
    base_rpy_deg: [f64; 3],
    /// Limits (degrees): pivot, proximal, intermediate, distal.
    limits: [[f64; 2]; 4],
    /// Capsule radii (m at hand length 0.19) for the three segments.
    radii: [f64; 3],
}

/// A long finger's limits (degrees) but its pivot's: proximal, intermediate, distal.
const FLEXION_LIMITS: [[f64; 2]; 3] = [[0.0, 90.0], [0.0, 110.0], [-30.0, 90.0]];

/// A long finger's limits: its pivot's range, then [`FLEXION_LIMITS`].
const fn finger_limits(pivot: [f64; 2]) -> [[f64; 2]; 4] {
    [
        pivot,
        FLEXION_LIMITS[0],
        FLEXION_LIMITS[1],
        FLEXION_LIMITS[2],
    ]
}

fn specs() -> [FingerSpec; 5] {
    [
        FingerSpec {
            name: "thumb",
            seg: [0.251, 0.196, 0.158],
            base: [0.105, -0.147, 0.0],
            base_rpy_deg: [-60.0, -20.0, -45.0],
            limits: [[-10.0, 100.0], [0.0, 90.0], [0.0, 60.0], [-10.0, 30.0]],
            radii: [0.011, 0.010, 0.009],
        },
        FingerSpec {
            name: "index",
            seg: [0.245, 0.143, 0.097],
            base: [0.374, -0.025 / HAND_LENGTH, 0.0],
            base_rpy_deg: [0.0; 3],
            limits: finger_limits([-20.0, 10.0]),
            radii: [0.0095, 0.0085, 0.0075],
        },
        FingerSpec {
            name: "middle",
            seg: [0.277, 0.170, 0.108],
            base: [0.373, -0.006 / HAND_LENGTH, 0.0],
            base_rpy_deg: [0.0; 3],
            limits: finger_limits([-15.0, 15.0]),
            radii: [0.0095, 0.0085, 0.0075],
        },
        FingerSpec {
            name: "ring",
            seg: [0.259, 0.165, 0.107],
            base: [0.336, 0.012 / HAND_LENGTH, 0.0],
            base_rpy_deg: [0.0; 3],
            limits: finger_limits([-10.0, 20.0]),
            radii: [0.009, 0.008, 0.007],
        },
        FingerSpec {
            name: "little",
            seg: [0.206, 0.117, 0.093],
            base: [0.295, 0.028 / HAND_LENGTH, 0.0],
            base_rpy_deg: [0.0; 3],
            limits: finger_limits([-10.0, 40.0]),
            radii: [0.008, 0.007, 0.0065],
        },
    ]
}

/// The paper's hand with the default hand length of 0.19 m.
pub fn human_hand() -> Hand {
    // The built-in description is valid by construction (tested below).
    human_hand_with_length(HAND_LENGTH).unwrap_or_else(|e| unreachable!("built-in hand: {e}"))
}

/// The description of the paper's hand for a given hand length (m), ready to be written
/// as a hand file and edited.
pub fn human_description(hand_length: f64) -> HandDescription {
    let s = hand_length / HAND_LENGTH;
    let finger = specs()
        .iter()
        .map(|f| {
            let l: Vec<f64> = f.seg.iter().map(|x| x * hand_length).collect();
            let r: Vec<f64> = f.radii.iter().map(|x| x * s).collect();
            let names = match f.name {
                "thumb" => ["thumb_pivot", "thumb_cmc", "thumb_mcp", "thumb_ip"],
                "index" => ["index_pivot", "index_mcp", "index_pip", "index_dip"],
                "middle" => ["middle_pivot", "middle_mcp", "middle_pip", "middle_dip"],
                "ring" => ["ring_pivot", "ring_mcp", "ring_pip", "ring_dip"],
                _ => ["little_pivot", "little_mcp", "little_pip", "little_dip"],
            };
            let capsule = |len: f64, radius: f64, end: f64| GeometryDesc::Capsule {
                a: [-len, 0.0, 0.0],
                b: [-end, 0.0, 0.0],
                radius,
            };
            let joint = |k: usize, a: f64, alpha: f64, geometry: Vec<GeometryDesc>| JointDesc {
                name: names[k].to_string(),
                dh: Some(DhParams {
                    a,
                    alpha_deg: alpha,
                    d: 0.0,
                    theta_deg: 0.0,
                }),
                origin: None,
                axis: None,
                min_deg: f.limits[k][0],
                max_deg: f.limits[k][1],
                close: if k == 0 {
                    CloseDirection::None
                } else {
                    CloseDirection::Max
                },
                coupling: (k == 2).then(|| DriveDesc {
                    dof: names[3].to_string(),
                    ratio: PIP_DIP_RATIO,
                    offset_deg: 0.0,
                }),
                geometry,
            };
            let tip_r = r[2];
            FingerDesc {
                name: f.name.to_string(),
                base: OriginDesc {
                    xyz: [
                        f.base[0] * hand_length,
                        f.base[1] * hand_length,
                        f.base[2] * hand_length,
                    ],
                    rpy_deg: f.base_rpy_deg,
                },
                tip: FingertipDesc {
                    point: [-tip_r, 0.0, 0.0],
                    normal: [0.0, 1.0, 0.0],
                    radius: tip_r,
                },
                joint: vec![
                    joint(0, 0.0, 90.0, vec![]),
                    joint(1, l[0], 0.0, vec![capsule(l[0], r[0], 0.0)]),
                    joint(2, l[1], 0.0, vec![capsule(l[1], r[1], 0.0)]),
                    joint(3, l[2], 0.0, vec![capsule(l[2], tip_r, tip_r)]),
                ],
            }
        })
        .collect();
    let hl = hand_length;
    HandDescription {
        name: "human".into(),
        palm: PalmDesc {
            geometry: vec![GeometryDesc::Box {
                center: [0.158 * hl, -0.01 * hl, -0.021 * hl],
                half_extents: [0.158 * hl, 0.2 * hl, 0.063 * hl],
                rpy_deg: [0.0; 3],
            }],
        },
        finger,
    }
}

/// The paper's hand scaled to a hand length (m).
pub fn human_hand_with_length(hand_length: f64) -> Result<Hand> {
    if !(hand_length.is_finite() && hand_length > 0.0) {
        return Err(crate::Error::InvalidHand {
            hand: "human".into(),
            reason: format!("hand length {hand_length} m must be positive"),
        });
    }
    Hand::from_description(&human_description(hand_length))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{deg, Vec3};

    #[test]
    fn has_fifteen_dof_and_effective_ranges() {
        let h = human_hand();
        assert_eq!(h.dof_count(), 15);
        assert_eq!(h.joint_count(), 20);
        let dip = &h.dofs()[h.dof_index("index_dip").unwrap()];
        assert!((dip.max - deg(110.0 / 1.5)).abs() < 1e-12);
        assert!(
            dip.min.abs() < 1e-12,
            "a negative DIP would bend the PIP backwards"
        );
        // The thumb's IP within its own [-10, 30] and its MCP (1.5 IP) within [0, 60].
        let ip = &h.dofs()[h.dof_index("thumb_ip").unwrap()];
        assert!((ip.max - deg(30.0)).abs() < 1e-12 && ip.min.abs() < 1e-12);
        assert!(
            h.dof_index("index_pip").is_none(),
            "PIP is coupled, not driven"
        );
    }

    /// Every joint's limits are the paper's Table 2 as printed (degrees), typed here from the
    /// paper: distal, intermediate, proximal, pivot.
    #[test]
    fn joint_limits_are_table_2_as_printed() {
        let table: [(&str, [[f64; 2]; 4]); 5] = [
            (
                "thumb",
                [[-10.0, 30.0], [0.0, 60.0], [0.0, 90.0], [-10.0, 100.0]],
            ),
            (
                "index",
                [[-30.0, 90.0], [0.0, 110.0], [0.0, 90.0], [-20.0, 10.0]],
            ),
            (
                "middle",
                [[-30.0, 90.0], [0.0, 110.0], [0.0, 90.0], [-15.0, 15.0]],
            ),
            (
                "ring",
                [[-30.0, 90.0], [0.0, 110.0], [0.0, 90.0], [-10.0, 20.0]],
            ),
            (
                "little",
                [[-30.0, 90.0], [0.0, 110.0], [0.0, 90.0], [-10.0, 40.0]],
            ),
        ];
        let h = human_hand();
        for (f, (name, rows)) in h.fingers().iter().zip(table) {
            assert_eq!(f.name, name);
            // The chain runs pivot, proximal, intermediate, distal.
            for (j, row) in f.joints.iter().zip([rows[3], rows[2], rows[1], rows[0]]) {
                assert!(
                    (j.min - deg(row[0])).abs() < 1e-12 && (j.max - deg(row[1])).abs() < 1e-12,
                    "{}: {} {} against {row:?}",
                    j.name,
                    j.min.to_degrees(),
                    j.max.to_degrees()
                );
            }
        }
    }

    #[test]
    fn zero_pose_fingertips_are_at_hand_computed_positions() {
        // All joints zero: each long finger is straight along palm x from its MCP,
        // the pad centre one pad radius short of the tip.
        let h = human_hand();
        let f = h.forward(&h.zero_pose()).unwrap();
        let hl = HAND_LENGTH;
        let idx = f.fingertips()[1].point;
        let expect = Vec3::new(
            0.374 * hl + (0.245 + 0.143 + 0.097) * hl - 0.0075,
            -0.025,
            0.0,
        );
        assert!((idx - expect).norm() < 1e-12, "{idx} vs {expect}");
        // Middle fingertip: wrist to tip = 0.373 + 0.277 + 0.170 + 0.108 = 0.928 HL.
        let mid = f.fingertips()[2].point;
        assert!((mid.x - (0.928 * hl - 0.0075)).abs() < 1e-12);
        // The pad faces out of the palm (+z) when straight.
        assert!((f.fingertips()[1].normal - Vec3::z()).norm() < 1e-12);
    }

    #[test]
    fn index_mcp_at_ninety_degrees_points_the_finger_out_of_the_palm() {
        let h = human_hand();
        let mut p = h.zero_pose();
        p.dofs[h.dof_index("index_mcp").unwrap()] = deg(90.0);
        let f = h.forward(&p).unwrap();
        let hl = HAND_LENGTH;
        let tip = f.fingertips()[1].point;
        let expect = Vec3::new(0.374 * hl, -0.025, (0.245 + 0.143 + 0.097) * hl - 0.0075);
        assert!((tip - expect).norm() < 1e-12, "{tip} vs {expect}");
        // Pivot at 90 deg is outside the limits: an error naming the joint.
        p.dofs[h.dof_index("index_pivot").unwrap()] = deg(90.0);
        assert!(h
            .forward(&p)
            .unwrap_err()
            .to_string()
            .contains("index_pivot"));
    }

    #[test]
    fn thumb_opposes_the_fingers_when_flexed() {
        let h = human_hand();
        let mut p = h.zero_pose();
        for (i, d) in h.dofs().iter().enumerate() {
            if d.close == CloseDirection::Max {
                p.dofs[i] = 0.3 * d.max;
            }
        }
        let f = h.forward(&p).unwrap();
        let thumb = f.fingertips()[0];
        let index = f.fingertips()[1];
        // The thumb pad faces the index side, out of the palm.
        let towards = (index.point - thumb.point).normalize();
        assert!(
            thumb.normal.dot(&towards) > 0.3,
            "{}",
            thumb.normal.dot(&towards)
        );
        assert!(thumb.point.z > 0.0);
    }

    #[test]
    fn scaling_scales_lengths() {
        let a = human_hand_with_length(0.19).unwrap();
        let b = human_hand_with_length(0.38).unwrap();
        let pa = a.forward(&a.zero_pose()).unwrap().fingertips()[2].point;
        let pb = b.forward(&b.zero_pose()).unwrap().fingertips()[2].point;
        assert!((pb - 2.0 * pa).norm() < 1e-12);
        assert!(human_hand_with_length(-1.0).is_err());
        assert!(human_hand_with_length(f64::NAN).is_err());
    }
}

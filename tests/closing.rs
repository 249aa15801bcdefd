//! Closing the paper's human hand onto the paper's objects.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use graspswarm::contact::{
    detect_contacts, CloseOutcome, Closer, ClosingOptions, ContactOptions, LinkId,
};
use graspswarm::hand::human::human_hand;
use graspswarm::math::{Iso3, Vec3};
use graspswarm::object::Object;

fn close(name: &str, at: Vec3) -> (Vec<CloseOutcome>, graspswarm::contact::ContactReport) {
    let obj = Object::builtin(name)
        .unwrap()
        .with_pose(Iso3::translation(at.x, at.y, at.z));
    close_onto(&obj)
}

fn close_onto(obj: &Object) -> (Vec<CloseOutcome>, graspswarm::contact::ContactReport) {
    let hand = human_hand();
    let mut closer = Closer::new(&hand);
    let mut frames = hand.new_frames();
    let mut dofs = hand.zero_pose().dofs;
    let mut out = vec![CloseOutcome::Fixed; 5];
    let opts = ClosingOptions::default();
    closer
        .close_all(
            &hand,
            &mut dofs,
            &Iso3::identity(),
            obj,
            &opts,
            &mut frames,
            &mut out,
        )
        .unwrap();
    // The closed configuration is valid and detection sees what closing reported.
    hand.check_dofs(&dofs).unwrap();
    let report = detect_contacts(&hand, &frames, obj, &ContactOptions::default());
    (out, report)
}

/// The open hand closed onto the paper's objects, placed under the palm: five fingertip
/// contacts on the cube and the barrel, four on the 5 cm sphere (with Table 2's limits no
/// placement on a 5 mm grid gives five), each at first touch, and nothing else touching.
#[test]
fn fingertip_grasps_on_the_paper_objects() {
    for (name, at, tips) in [
        ("sphere", Vec3::new(0.075, 0.01, 0.08), 4),
        ("cube", Vec3::new(0.075, 0.0, 0.095), 5),
        ("barrel", Vec3::new(0.09, 0.0, 0.09), 5),
    ] {
        let (out, report) = close(name, at);
        let touched: Vec<_> = out.iter().filter(|o| o.is_fingertip()).collect();
        assert_eq!(touched.len(), tips, "{name}: {out:?}");
        for o in touched {
            let CloseOutcome::Fingertip { gap, .. } = o else {
                unreachable!()
            };
            assert!(gap.abs() <= 1e-6, "{name}: first-touch gap {gap}");
        }
        assert_eq!(report.contacts.len(), tips, "{name}");
        assert!(report.is_clean(), "{name}: {report:?}");
        for c in &report.contacts {
            assert!((c.normal.norm() - 1.0).abs() < 1e-12);
            // The normal points into the object: toward its centre for these convex shapes.
            assert!(c.normal.dot(&(at - c.point)) > 0.0, "{name}");
            assert!((c.mu - 0.5).abs() < 1e-15);
        }
    }
}

/// Onto a mesh, closing takes lower bounds (the distance grid) for far gaps and exact ones
/// only within three tolerances: the fingers still stop at the exact first touch, which
/// detection sees, with nothing penetrating.
#[test]
fn closing_onto_a_mesh_stops_at_the_exact_first_touch() {
    let apple = Object::from_mesh_file(
        concat!(env!("CARGO_MANIFEST_DIR"), "/assets/objects/013_apple.stl"),
        1.0,
    )
    .unwrap();
    for at in [Vec3::new(0.08, 0.0, 0.07), Vec3::new(0.075, 0.01, 0.08)] {
        let obj = apple.clone().with_pose(Iso3::translation(at.x, at.y, at.z));
        let (out, report) = close_onto(&obj);
        let tips = out.iter().filter(|o| o.is_fingertip()).count();
        let touches = out
            .iter()
            .filter(|o| {
                matches!(
                    o,
                    CloseOutcome::Fingertip { .. } | CloseOutcome::Link { .. }
                )
            })
            .count();
        assert!(tips >= 2 && touches == 5, "{at:?}: {out:?}");
        for o in &out {
            match o {
                CloseOutcome::Fingertip { gap, .. } => {
                    assert!(gap.abs() <= 1e-6, "{at:?}: first-touch gap {gap}")
                }
                // A link that touched first is seen touching (its fingertip may be within the
                // tolerance too, and then counts as a contact).
                CloseOutcome::Link { link, .. } => assert!(
                    report.link_contacts.iter().any(|h| h.link == *link),
                    "{at:?}: {link:?} not seen in {report:?}"
                ),
                _ => {}
            }
        }
        assert!(report.contacts.len() >= tips, "{at:?}: {report:?}");
        assert!(report.penetrations.is_empty(), "{at:?}: {report:?}");
    }
}

#[test]
fn a_sphere_on_the_palm_side_of_the_fingers_stops_them_at_a_link() {
    let (out, report) = close("sphere", Vec3::new(0.09, -0.01, 0.05));
    assert!(
        out.iter().any(|o| matches!(o, CloseOutcome::Link { .. })),
        "{out:?}"
    );
    assert!(!report.link_contacts.is_empty());
    assert!(
        report.penetrations.is_empty(),
        "closing never ends inside: {report:?}"
    );
}

#[test]
fn penetrating_links_are_reported_by_name() {
    let hand = human_hand();
    let frames = hand.forward(&hand.zero_pose()).unwrap();
    // A sphere swallowing the middle of the straight index finger's proximal phalanx.
    let mid = (frames.links()[4].translation.vector + frames.links()[5].translation.vector) / 2.0;
    let obj = Object::builtin("sphere")
        .unwrap()
        .with_pose(Iso3::translation(mid.x, mid.y, mid.z + 0.02));
    let report = detect_contacts(&hand, &frames, &obj, &ContactOptions::default());
    let names: Vec<String> = report
        .penetrations
        .iter()
        .map(|h| h.link.name(&hand))
        .collect();
    assert!(names.iter().any(|n| n == "index/index_mcp"), "{names:?}");
    assert!(report.max_penetration() > 0.005);
    assert!(report
        .penetrations
        .iter()
        .all(|h| !matches!(h.link, LinkId::Fingertip { finger: 1 })));
}

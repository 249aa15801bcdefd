//! The hot paths allocate nothing once their buffers exist: forward kinematics into reused
//! frames, and the exact-cone epsilon (its workspace is kept per thread), counted by a global
//! allocator that counts.

#![allow(clippy::unwrap_used)]

use graspswarm::contact::{sphere_contacts, Contact, ContactModel};
use graspswarm::hand::human::human_hand;
use graspswarm::math::{rpy, Iso3, Vec3};
use graspswarm::quality::epsilon::{epsilon, Norm};
use graspswarm::quality::{GraspContext, Status};
use nalgebra as na;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting this thread's allocations.
struct Counting;

thread_local! {
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: every call is forwarded to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    let before = COUNT.with(Cell::get);
    f();
    COUNT.with(Cell::get) - before
}

#[test]
fn forward_kinematics_allocates_nothing() {
    let hand = human_hand();
    let mut frames = hand.new_frames();
    let dofs: Vec<f64> = (hand.dofs().iter())
        .map(|d| 0.3 * d.min + 0.7 * d.max)
        .collect();
    let wrist = Iso3::from_parts(na::Translation3::new(0.1, 0.0, 0.2), rpy(0.3, -0.2, 1.0));
    let n = allocations(|| {
        for _ in 0..100 {
            hand.forward_into(&dofs, &wrist, &mut frames).unwrap();
        }
    });
    assert_eq!(n, 0);
}

/// Both norms on grasps of four to six contacts, hard and soft, at rest and moved (the moved
/// five-contact grasp's descents end on a saddle, whose eigen-decomposition runs too): after
/// a first evaluation, none allocates, and each is force closure. (A polish that Newton's
/// method cannot finish runs the convex-concave procedure, whose Clarabel solver allocates:
/// the soft six-contact grasp under Linf is such a case, so Linf takes the hard one.)
#[test]
fn epsilon_allocates_nothing_after_the_first_evaluation() {
    let soft = |cs: Vec<Contact>| -> Vec<Contact> {
        (cs.into_iter())
            .map(|c| Contact {
                model: ContactModel::Soft { gamma: 0.02 },
                ..c
            })
            .collect()
    };
    let iso = Iso3::from_parts(na::Translation3::new(0.2, -0.1, 0.5), rpy(0.4, 1.1, -2.0));
    let moved = |cs: Vec<Contact>| -> Vec<Contact> { cs.iter().map(|c| c.moved(&iso)).collect() };
    let grasps = [
        (sphere_contacts(5, 0.03, 0.3, 0.5), Vec3::zeros()),
        (sphere_contacts(4, 0.03, 0.4, 0.6), Vec3::zeros()),
        (soft(sphere_contacts(6, 0.03, 0.2, 0.5)), Vec3::zeros()),
        (sphere_contacts(6, 0.03, 0.2, 0.5), Vec3::zeros()),
        (
            moved(sphere_contacts(5, 0.03, 0.3, 0.5)),
            iso.translation.vector,
        ),
    ];
    for norm in [Norm::L1, Norm::Linf] {
        for (g, (cs, centre)) in grasps.iter().enumerate() {
            if (norm, g) == (Norm::Linf, 2) {
                continue;
            }
            let ctx = GraspContext::new(*centre, 0.03);
            assert_eq!(epsilon(cs, &ctx, norm).status, Status::Ok);
            let n = allocations(|| {
                epsilon(cs, &ctx, norm);
            });
            assert_eq!(n, 0, "{norm:?}, grasp {g}");
        }
    }
}

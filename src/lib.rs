//! # graspswarm
//!
//! Multi-objective particle-swarm (MOPSO) grasp planning for multi-fingered hands.
//!
//! The crate follows the data flow
//! `hand model -> kinematics -> contacts <- object`, then quality metrics, a grasp problem
//! and a swarm engine. This release holds the foundation: the [`hand`] model with forward
//! kinematics and the paper's 5-finger human hand (Walha, Bezine and Alimi, ICINCO 2012),
//! [`object`]s (primitives and validated triangle meshes with exact surface queries), and
//! fingertip [`contact`]s including finger closing until first touch.
//!
//! ```
//! use graspswarm::hand::human;
//! let hand = human::human_hand();
//! let frames = hand.forward(&hand.zero_pose()).unwrap();
//! assert_eq!(frames.fingertips().len(), 5);
//! ```
#![deny(missing_docs)]

pub mod benchmarks;
pub mod contact;
pub mod db;
pub mod error;
pub mod grasp;
pub mod hand;
pub mod math;
pub mod mopso;
pub mod object;
pub mod plan;
pub mod plot;
pub mod quality;

pub use error::{Error, Result};

//! The built-in hands by name, and the choice between a name and a hand file.

use super::human::human_hand;
use super::Hand;
use crate::error::{Error, Result};
use std::path::Path;

/// The names of the built-in hands.
pub const BUILTIN_HANDS: [&str; 1] = ["human"];

impl Hand {
    /// A built-in hand by name (`human`, the paper's hand at [`super::human::HAND_LENGTH`]) or
    /// a hand file (`.toml`).
    ///
    /// ```
    /// use graspswarm::hand::Hand;
    /// // 15 driven variables (each PIP follows its DIP); the wrist adds 6 for the paper's 21.
    /// assert_eq!(Hand::from_name_or_file("human").unwrap().dof_count(), 15);
    /// let e = Hand::from_name_or_file("robotiq").unwrap_err().to_string();
    /// assert!(e.contains("unknown hand 'robotiq'"), "{e}");
    /// ```
    pub fn from_name_or_file(spec: &str) -> Result<Hand> {
        if spec == "human" {
            return Ok(human_hand());
        }
        let path = Path::new(spec);
        if !spec.ends_with(".toml") && !path.exists() {
            return Err(Error::UnknownName {
                kind: "hand",
                name: spec.to_string(),
                known: format!("{}, or a .toml hand file", BUILTIN_HANDS.join(", ")),
            });
        }
        Hand::load(path)
    }
}

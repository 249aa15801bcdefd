//! The library's error type: one `#[non_exhaustive]` enum with structured fields, so a caller
//! can match on what went wrong and a person reads a one-line reason.
//!
//! ```
//! use graspswarm::Error;
//! let e = Error::JointOutOfRange { joint: "index_mcp".into(), value: 2.0, min: 0.0, max: 1.5 };
//! assert!(e.to_string().contains("index_mcp"));
//! ```

use std::path::PathBuf;

/// Result alias for the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in the library.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A driven variable is outside its limits (radians).
    #[error(
        "joint '{joint}' value {:.3} deg ({value:.6} rad) is outside its limits [{:.3}, {:.3}] deg",
        value.to_degrees(), min.to_degrees(), max.to_degrees()
    )]
    JointOutOfRange {
        /// Name of the driven variable (the joint that owns it).
        joint: String,
        /// Offending value.
        value: f64,
        /// Lower limit.
        min: f64,
        /// Upper limit.
        max: f64,
    },
    /// A configuration has the wrong number of driven variables.
    #[error("configuration has {got} driven values but hand '{hand}' has {expected} DOF")]
    ConfigLength {
        /// Hand name.
        hand: String,
        /// Expected count.
        expected: usize,
        /// Given count.
        got: usize,
    },
    /// A number that must be finite is NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NonFinite {
        /// Which value.
        what: String,
        /// The value.
        value: f64,
    },
    /// A hand description is inconsistent.
    #[error("invalid hand '{hand}': {reason}")]
    InvalidHand {
        /// Hand name.
        hand: String,
        /// What is wrong, naming the joint or field.
        reason: String,
    },
    /// A joint's lower limit exceeds its upper limit.
    #[error("joint '{joint}' has min {min} > max {max}")]
    MinGreaterThanMax {
        /// Joint name.
        joint: String,
        /// Lower limit as written.
        min: f64,
        /// Upper limit as written.
        max: f64,
    },
    /// A coupling names a driven variable that no joint provides.
    #[error("joint '{joint}' is coupled to '{dof}', which is not an uncoupled joint of the hand")]
    UnknownCoupling {
        /// The coupled joint.
        joint: String,
        /// The missing driver.
        dof: String,
    },
    /// A hand or object description file failed to parse.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// Parser message (line and column where known).
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// A mesh file is malformed or unusable.
    #[error("mesh {path}: {reason}")]
    Mesh {
        /// The file (or `<memory>`).
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A file extension the loader does not know.
    #[error("{path}: unknown mesh extension '{ext}' (expected .obj, .stl or .ply)")]
    UnknownExtension {
        /// The file.
        path: PathBuf,
        /// The extension found.
        ext: String,
    },
    /// A built-in name that does not exist.
    #[error("unknown {kind} '{name}' (known: {known})")]
    UnknownName {
        /// "hand" or "object".
        kind: &'static str,
        /// The name given.
        name: String,
        /// The names that exist.
        known: String,
    },
    /// A contacts file is inconsistent (zero normal, negative friction, NaN).
    #[error("invalid contacts: {reason}")]
    InvalidContacts {
        /// What is wrong, naming the contact.
        reason: String,
    },
    /// An object parameter is invalid (non-positive size, negative friction, ...).
    #[error("invalid object: {reason}")]
    InvalidObject {
        /// What is wrong.
        reason: String,
    },
    /// Planning settings that cannot work.
    #[error("invalid settings: {reason}")]
    InvalidSettings {
        /// What is wrong.
        reason: String,
    },
    /// A grasp database could not be opened, read or written.
    #[error("database {path}: {reason}")]
    Database {
        /// The database file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// A figure could not be drawn or written.
    #[error("plot {path}: {reason}")]
    Plot {
        /// The output file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// A `--where` filter does not parse or names an unknown column.
    #[error("filter '{filter}': {reason}")]
    Filter {
        /// The filter text.
        filter: String,
        /// What is wrong, with the position.
        reason: String,
    },
}

/// Check that `value` is finite, naming it otherwise.
pub(crate) fn check_finite(what: impl FnOnce() -> String, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite {
            what: what(),
            value,
        })
    }
}

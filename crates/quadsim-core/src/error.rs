//! The core's error type. Every variant names what is wrong (body, joint, key), the offending
//! value, and what is allowed, so that a message read out of context still says what to fix.

use thiserror::Error;

/// Errors raised while validating inputs to the core.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A body's mass is not a positive finite number.
    #[error(
        "body '{body}': mass = {mass} kg is not allowed; the mass must be a positive finite number"
    )]
    NonPositiveMass {
        /// Body name.
        body: String,
        /// The value given.
        mass: f64,
    },
    /// A body's inertia tensor is not a physical rigid-body inertia.
    #[error("body '{body}': inertia tensor {inertia:?} kg m² is not physical: {reason}")]
    BadInertia {
        /// Body name.
        body: String,
        /// The tensor given, by rows.
        inertia: [[f64; 3]; 3],
        /// What is wrong with it.
        reason: String,
    },
    /// A revolute joint's axis is zero or not finite.
    #[error(
        "joint '{joint}': axis {axis:?} is not allowed; the axis must be a finite non-zero vector"
    )]
    ZeroAxis {
        /// Joint name.
        joint: String,
        /// The axis given.
        axis: [f64; 3],
    },
    /// A body names a parent that is not in the description.
    #[error(
        "joint '{joint}' of body '{body}': parent '{parent}' does not exist; known bodies: {known}"
    )]
    UnknownParent {
        /// Joint name.
        joint: String,
        /// Body name.
        body: String,
        /// The parent name given.
        parent: String,
        /// Comma-separated list of the bodies that do exist.
        known: String,
    },
    /// A free joint names a parent body.
    #[error("joint '{joint}' of body '{body}': a free joint must attach its body to the world (no parent); a free joint transmits no force, so make '{body}' a root")]
    FreeJointUnderParent {
        /// Joint name.
        joint: String,
        /// Body name.
        body: String,
    },
    /// The parent links form a loop, so the bodies are not a tree.
    #[error("bodies form a cycle: {cycle}; the parent links must form a tree rooted at the world")]
    Cycle {
        /// The bodies on the cycle, as `a -> b -> ... -> a`.
        cycle: String,
    },
    /// Two bodies or two joints share a name.
    #[error("duplicate {what} name '{name}'; names must be unique")]
    DuplicateName {
        /// "body", "joint" or "force element".
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A force element refers to a body that does not exist.
    #[error("force element '{element}': body '{body}' does not exist; known bodies: {known}")]
    UnknownBody {
        /// Element name.
        element: String,
        /// The body name given.
        body: String,
        /// Comma-separated list of known bodies.
        known: String,
    },
    /// A number is outside its allowed range.
    #[error("{key} = {value} is not allowed; {allowed}")]
    OutOfRange {
        /// Which value (a dotted key such as `joint 'flap'.spring.stiffness`).
        key: String,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: String,
    },
    /// A non-numeric value (a name, a model choice) is not allowed here.
    #[error("{key} = {value} is not allowed; {allowed}")]
    NotAllowed {
        /// Which value, as a dotted key.
        key: String,
        /// The value given, as written in a scenario.
        value: String,
        /// What is allowed, in words.
        allowed: String,
    },
    /// A state or input vector has the wrong length.
    #[error("{what} has length {got}; the model needs {expected}")]
    DimensionMismatch {
        /// Which vector.
        what: &'static str,
        /// Length given.
        got: usize,
        /// Length required.
        expected: usize,
    },
    /// A numerical method did not converge or met a singular case.
    #[error("computing {what} failed: {reason}")]
    Numerical {
        /// What was being computed.
        what: String,
        /// Why it failed.
        reason: String,
    },
    /// A name used to look something up is unknown.
    #[error("unknown {what} '{name}'; known: {known}")]
    UnknownName {
        /// What kind of thing was looked up.
        what: &'static str,
        /// The name given.
        name: String,
        /// Comma-separated list of known names.
        known: String,
    },
}

impl Error {
    /// The dotted scenario key a validation error names, if it names one.
    pub fn key(&self) -> Option<&str> {
        match self {
            Error::OutOfRange { key, .. } | Error::NotAllowed { key, .. } => Some(key),
            _ => None,
        }
    }
}

/// Shorthand for results in the core.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that `value` is finite and at least `min` (or strictly greater if `strict`).
pub(crate) fn check_min(key: impl Into<String>, value: f64, min: f64, strict: bool) -> Result<()> {
    let ok = value.is_finite() && if strict { value > min } else { value >= min };
    if ok {
        Ok(())
    } else {
        Err(Error::OutOfRange {
            key: key.into(),
            value,
            allowed: if min == f64::NEG_INFINITY {
                "it must be a finite number".to_string()
            } else {
                format!(
                    "it must be a finite number {} {min}",
                    if strict { ">" } else { ">=" }
                )
            },
        })
    }
}

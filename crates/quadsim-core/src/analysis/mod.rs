//! Layer 3, analysis of any [`crate::multibody::System`]: linear models about an operating
//! point by central differences, and their modes. Generic over the system: what the outputs are
//! and how coordinates are labelled is the caller's, so this layer knows nothing of rotors.

pub mod linearize;

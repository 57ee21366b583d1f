//! Layer 1, the multibody engine: a tree of rigid bodies described as data ([`model`]), its
//! per-run scratch ([`data`]), the algorithms on `(model, data, q, v, tau)` ([`dynamics`]: ABA,
//! RNEA, CRBA, kinematics), force elements and joint springs ([`forces`]), conserved quantities
//! ([`energy`]), and the equations of motion with external loads behind a trait ([`system`]).
//! Imports only [`crate::math`].

pub mod data;
pub mod dynamics;
pub mod energy;
pub mod forces;
pub mod model;
pub mod system;

pub use data::Data;
pub use model::Model;
pub use system::{Loads, NoLoads, System};

//! Layer 0, mathematics: spatial algebra (poses, twists, wrenches, SO(3) exponential and its
//! Jacobians), joint axes along coordinate axes and their sparse products, packed symmetric 6×6 matrices (ABA's articulated inertias) and the free root's 6×6 Cholesky factor, the lanes that carry four identical subtrees through them at once, the blade-element
//! incidence's arctangent, the joints' sine and cosine, and the project's one pseudo-random generator. Imports nothing from
//! the crate.

pub mod arctan;
pub mod axis;
pub mod cholesky6;
pub mod lanes;
pub mod rng;
pub mod spatial;
pub mod sym6;
pub mod trig;

//! quadsim-core: the physics of quadsim.
//!
//! A multibody engine for trees of rigid bodies ([`model`], [`dynamics`], [`integrate`]), the
//! builder of the paper's elastic-bladed quadrotor ([`vehicle`]) and the blade materials
//! ([`materials`]). Reference: Estelles & Tomas-Rodriguez, "Quadrotor multibody modelling by
//! VehicleSim: adaptive technique for oscillations in a PVA control system", J. Vibration and
//! Control 23(16), 2015; equation numbers such as (5) refer to it. `PHYSICS.md` in the project's
//! shared notes fixes what the paper leaves open.
//!
//! The core has no command line, no Python and no file formats; those live in the other crates.

pub mod aero;
pub mod blade;
pub mod control;
pub mod data;
pub mod dynamics;
pub mod energy;
pub mod error;
pub mod forces;
pub mod integrate;
pub mod linearize;
pub mod materials;
pub mod model;
pub mod reference;
pub mod rng;
pub mod run;
pub mod scenario;
pub mod sim;
pub mod spatial;
pub mod trim;
pub mod vehicle;

pub use data::Data;
pub use error::{Error, Result};
pub use model::Model;

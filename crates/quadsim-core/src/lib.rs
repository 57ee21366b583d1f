//! quadsim-core: the physics of quadsim.
//!
//! Reference: Estelles & Tomas-Rodriguez, "Quadrotor multibody modelling by VehicleSim: adaptive
//! technique for oscillations in a PVA control system", J. Vibration and Control 23(16), 2015;
//! equation numbers such as (5) refer to it. `docs/physics.md` in the repository states the
//! frames, sign conventions, assumed parameters and every departure from the paper.
//!
//! The crate is layered; each layer imports only from the layers above it in this list
//! (`ARCHITECTURE.md` in the repository draws the data flow of one step):
//!
//! 0. [`math`]: spatial algebra, the random generator.
//! 1. [`multibody`]: the body tree as data, its algorithms (ABA, RNEA, CRBA), force elements, and
//!    the equations of motion with external loads behind the [`multibody::Loads`] trait.
//! 2. [`integrate`]: RK4 and DOPRI5 on the configuration manifold, passive runs.
//! 3. [`analysis`]: linear models and modes of any system.
//! 4. [`rotorcraft`]: the vehicle builder and its layout, materials, blades, aerodynamics, trim.
//! 5. [`control`]: references, the PVA controller, sensor noise.
//! 6. [`scenario`]: a scenario, the closed-loop run, its metrics and the recorder trait.
//!
//! [`error`] is shared by every layer. The core has no command line, no Python and no file
//! formats; those live in the other crates.
//!
//! ```
//! use quadsim_core::scenario::{NoRecorder, Prepared, Scenario};
//!
//! // The paper's rigid quadrotor hovering for 0.2 s with the simple aerodynamics.
//! let mut s = Scenario::paper();
//! s.vehicle.blade_structure = quadsim_core::rotorcraft::vehicle::BladeStructure::Rigid;
//! s.aero.model = quadsim_core::rotorcraft::aero::AeroModelKind::Simple;
//! s.simulation.duration = 0.2;
//! let metrics = Prepared::new(&s).unwrap().run(&mut NoRecorder, &mut |_| {});
//! assert!(metrics.rms_error.iter().all(|e| *e < 1e-6));
//! // Per-rotor metrics are sized by the vehicle's layout.
//! assert_eq!(metrics.max_torque.len(), 4);
//! ```

pub mod analysis;
pub mod control;
pub mod error;
pub mod integrate;
pub mod math;
pub mod multibody;
pub mod rotorcraft;
pub mod scenario;

pub use error::{Error, Result};
pub use multibody::{Data, Model};

/// The version of quadsim's numerics: raised when a change moves what a scenario's run gives by
/// more than rounding without the scenario itself changing (an algorithm, a discretisation, a
/// default that a scenario leaves unset and so does not name), and not otherwise.
///
/// Why: a sweep finds its finished runs by an id that hashes the scenario, and a resumed sweep
/// skips them ([`NUMERICS_VERSION`] is hashed with it); without this, runs finished before
/// such a change would be reported beside runs after it as one sweep.
///
/// History: 1, BEMT's section points graded at the loss ends and its default 8 points per
/// element (2026-12-18). 2, the step chosen when `simulation.dt` is unset: the control period
/// where it is stable on the blades' flap dynamics, as before, and otherwise the largest stable
/// fraction of it, where the old fixed 1e-3 s diverged or, between 1.0 and 1.1 Ω0 of the
/// stability limit, was stable at hover only (2026-12-21). Before 1 the ids followed the
/// numerics through the scenarios' serialised defaults alone.
pub const NUMERICS_VERSION: u32 = 2;

//! The step a run takes: `simulation.dt` when it is set, and otherwise the control period or,
//! where that is unstable on the blades' flap dynamics, the largest whole fraction of it that is
//! stable.
//!
//! **Why.** Accuracy chose one ROS2 step per control period as the default
//! (docs/performance.md, "Accuracy decides the default step"), and on the paper's vehicle it is
//! stable. It is not stable everywhere: ROS2 is implicit only in the hinges' springs and
//! dampers, and with light dampers (`vehicle.flap_damper_rule = "eq6"`) a fast rotor's
//! centrifugal stiffening, in its explicit part, makes the second flap mode diverge at 1e-3 s
//! (the paper's ABS blade above about 540 rad/s, which any induced inflow gives). RK4 has no
//! implicit part at all and needs 1e-4 s on the paper's blade. A default that diverges is not a
//! default, so when `dt` is unset the step is judged by the method's own amplification matrix
//! on the blade's linearised flap dynamics ([`crate::integrate::stability`]), a test of
//! microseconds that predicts every divergence and every stable run of the measured cases
//! (docs/performance.md, "The step when simulation.dt is unset").
//!
//! The flap dynamics are taken at [`MANOEUVRE_SPEED`] × the hover speed: the centrifugal
//! stiffening grows as Ω², and the paper's manoeuvres take the rotors up to 1.05 Ω0 (the helix
//! and the rectangle).

use crate::error::{Error, Result};
use crate::integrate::stability::SecondOrder;
use crate::rotorcraft::blade::flap_dynamics;
use crate::rotorcraft::vehicle::BladeStructure;
use crate::scenario::{IntegratorKind, Scenario};

/// The rotor speed, as a multiple of the hover speed, at which a chosen step must be stable:
/// above the 1.05 Ω0 the paper's manoeuvres reach, with a margin.
pub const MANOEUVRE_SPEED: f64 = 1.1;

/// The most steps per control period the choice tries (1 µs at 1 kHz).
const MAX_STEPS_PER_PERIOD: u32 = 1000;

/// The step of a run and how it was chosen.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The step (s); DOPRI5's largest.
    pub dt: f64,
    /// How it was chosen.
    pub rule: StepRule,
}

/// How [`Step::dt`] was chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum StepRule {
    /// `simulation.dt`, as given.
    Given,
    /// One control period: DOPRI5 (which adapts its own step below it), rigid blades (no flap
    /// dynamics), or a period the flap dynamics allow.
    ControlPeriod,
    /// The control period divided by `steps_per_period`, the fewest steps whose amplification on
    /// the flap dynamics has a spectral radius of at most 1 (`radius`, at the chosen step; at
    /// one control period it was `radius_at_period`).
    Stability {
        /// Steps per control period.
        steps_per_period: u32,
        /// The spectral radius of one step at the chosen step.
        radius: f64,
        /// The spectral radius at one control period (above 1: unstable).
        radius_at_period: f64,
        /// The rotor speed the flap dynamics were taken at (rad/s): [`MANOEUVRE_SPEED`] × the
        /// hover speed (or a start state's faster rotors).
        rotor_speed: f64,
    },
}

/// The integrator's name, as the summaries and hints print it.
pub fn method_name(integrator: IntegratorKind) -> &'static str {
    match integrator {
        IntegratorKind::Rk4 => "RK4",
        IntegratorKind::Ros2 => "ROS2",
        IntegratorKind::Dopri5 => "DOPRI5",
    }
}

/// The spectral radius of one fixed step of `integrator` on a linear system, as a function of
/// the step; `None` for DOPRI5, whose step adapts.
pub fn one_step_radius(integrator: IntegratorKind) -> Option<fn(&SecondOrder, f64) -> f64> {
    match integrator {
        IntegratorKind::Dopri5 => None,
        IntegratorKind::Rk4 => Some(SecondOrder::rk4_spectral_radius),
        IntegratorKind::Ros2 => Some(SecondOrder::ros2_spectral_radius),
    }
}

impl Step {
    /// One line for a run's summary.
    pub fn describe(&self, integrator: IntegratorKind) -> String {
        let method = method_name(integrator);
        match &self.rule {
            StepRule::Given => format!("{method} at dt = {:e} s (simulation.dt)", self.dt),
            StepRule::ControlPeriod => {
                format!("{method} at dt = {:e} s (one control period)", self.dt)
            }
            StepRule::Stability {
                steps_per_period,
                radius_at_period,
                rotor_speed,
                ..
            } => format!(
                "{method} at dt = {:.4e} s, {steps_per_period} steps per control period: one period is unstable on the blades' flap dynamics at {rotor_speed:.1} rad/s ({MANOEUVRE_SPEED} x the hover or start speed; one step's spectral radius {radius_at_period:.3}); set simulation.dt to choose another",
                self.dt
            ),
        }
    }
}

/// The step of a run of `s` whose rotors are expected to spin at up to `rotor_speed` (rad/s:
/// the hover speed, or a start state's faster rotors), before the manoeuvre's margin
/// [`MANOEUVRE_SPEED`].
pub fn choose(s: &Scenario, rotor_speed: f64) -> Result<Step> {
    let period = 1.0 / s.controller.rate_hz;
    if let Some(dt) = s.simulation.dt {
        return Ok(Step {
            dt,
            rule: StepRule::Given,
        });
    }
    let whole_period = Ok(Step {
        dt: period,
        rule: StepRule::ControlPeriod,
    });
    let Some(radius) = one_step_radius(s.simulation.integrator) else {
        return whole_period;
    };
    if let BladeStructure::Rigid = s.vehicle.blade_structure {
        return whole_period;
    }
    let rotor_speed = MANOEUVRE_SPEED * rotor_speed.abs();
    let sys = flap_dynamics(&s.vehicle, rotor_speed)?;
    let radius_at_period = radius(&sys, period);
    if radius_at_period <= 1.0 {
        return whole_period;
    }
    for n in 2..=MAX_STEPS_PER_PERIOD {
        let dt = period / n as f64;
        let rho = radius(&sys, dt);
        if rho <= 1.0 {
            return Ok(Step {
                dt,
                rule: StepRule::Stability {
                    steps_per_period: n,
                    radius: rho,
                    radius_at_period,
                    rotor_speed,
                },
            });
        }
    }
    Err(Error::NotAllowed {
        key: "simulation.dt".into(),
        value: "unset".into(),
        allowed: format!(
            "no step down to 1/{MAX_STEPS_PER_PERIOD} of the control period is stable on the blades' flap dynamics at {rotor_speed:.1} rad/s with {:?}: set simulation.integrator = \"ros2\", stiffer hinge dampers, or simulation.dt yourself",
            s.simulation.integrator
        ),
    })
}

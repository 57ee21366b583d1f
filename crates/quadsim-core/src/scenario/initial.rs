//! The `[initial]` section: where a run starts. The named defaults are the trimmed hover (in
//! still air, at the reference's start; at rest without aerodynamics) and rest; `state` starts
//! from the hover trim (or rest) with any of its parts replaced, or from a full `q`, `v`.

use nalgebra::{DVector, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::rotorcraft::VehicleLayout;

/// How a run starts.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum InitialState {
    /// Trimmed in hover in still air at the reference's start, with the trim torques (at rest,
    /// torques zero, without aerodynamics). The default.
    #[default]
    Hover,
    /// At rest at the reference's start: level, rotors still, blades unflapped, torques zero.
    Rest,
    /// The hover trim (at rest without aerodynamics) with the parts given replaced: first the
    /// full `q` and `v`, then the named parts on top.
    State(Box<StateOverrides>),
}

/// The parts of a start state that `[initial] type = "state"` may set; each is optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StateOverrides {
    /// The time the run starts at (s), in [0, simulation.duration): the reference is sampled at
    /// absolute time, so a run restarted from another's state at time t continues it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
    /// Structure position, world (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 3]>,
    /// Structure attitude as Z-Y-X Euler angles roll, pitch, yaw (rad).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attitude: Option<[f64; 3]>,
    /// Structure velocity, world axes (m/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 3]>,
    /// Structure angular velocity, body axes (rad/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body_rates: Option<[f64; 3]>,
    /// Rotor speeds, signed about +Z (rad/s), one per rotor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotor_speeds: Option<Vec<f64>>,
    /// Rotor spin angles (rad, about the spin axis from the blade-1 direction at the arm's
    /// azimuth; the trim starts every rotor at 0), one per rotor.
    ///
    /// Why: a two-bladed rotor's hub loads carry 2/rev harmonics whose phase is its azimuth, so
    /// the rotors' relative azimuths set how their vibration adds up in the structure, and in a
    /// long manoeuvre any small error in Ω moves them. Varying them measures how much a
    /// vibration metric owes to those phases rather than to the model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotor_angles: Option<Vec<f64>>,
    /// Flap angles (rad, tip up), one per hinge in layout order (rotor, blade, hinge).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flap_angles: Option<Vec<f64>>,
    /// Flap rates (rad/s), one per hinge.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flap_rates: Option<Vec<f64>>,
    /// The full configuration (`quadsim model info` lists the coordinates).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub q: Option<Vec<f64>>,
    /// The full velocity.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v: Option<Vec<f64>>,
    /// The motor torques held until the first control update (N m, signed about +Z).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torques: Option<Vec<f64>>,
}

impl InitialState {
    /// Whether this is the default (so that scenarios without `[initial]` serialise, and hash
    /// into sweep run ids, as before the section existed).
    pub fn is_default(&self) -> bool {
        *self == InitialState::Hover
    }
}

fn finite(key: &str, xs: &[f64]) -> Result<()> {
    match xs.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        Some((i, x)) => Err(Error::OutOfRange {
            key: format!("initial.{key}[{i}]"),
            value: *x,
            allowed: "it must be a finite number".into(),
        }),
        None => Ok(()),
    }
}

fn length(key: &str, got: usize, expected: usize, what: &str) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::OutOfRange {
            key: format!("initial.{key}"),
            value: got as f64,
            allowed: format!("it needs {expected} values, one per {what}"),
        })
    }
}

impl StateOverrides {
    /// Applies the overrides to the start state (q, v, torques) of the vehicle with `layout`.
    pub fn apply(
        &self,
        layout: &VehicleLayout,
        q: &mut DVector<f64>,
        v: &mut DVector<f64>,
        torques: &mut [f64],
    ) -> Result<()> {
        if let Some(full) = &self.q {
            length("q", full.len(), q.len(), "configuration coordinate")?;
            finite("q", full)?;
            q.copy_from_slice(full);
        }
        if let Some(full) = &self.v {
            length("v", full.len(), v.len(), "velocity coordinate")?;
            finite("v", full)?;
            v.copy_from_slice(full);
        }
        let (iq, iv) = (layout.structure.idx_q, layout.structure.idx_v);
        if let Some(p) = &self.position {
            finite("position", p)?;
            q.rows_mut(iq, 3).copy_from_slice(p);
        }
        if let Some([roll, pitch, yaw]) = self.attitude {
            finite("attitude", &[roll, pitch, yaw])?;
            let r = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
            q.rows_mut(iq + 3, 4).copy_from_slice(&[r.w, r.i, r.j, r.k]);
        }
        // The free joint's velocity is [ω; v] in body axes.
        let rot = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            q[iq + 3],
            q[iq + 4],
            q[iq + 5],
            q[iq + 6],
        ));
        if let Some(w) = &self.body_rates {
            finite("body_rates", w)?;
            v.rows_mut(iv, 3).copy_from_slice(w);
        }
        if let Some(vel) = &self.velocity {
            finite("velocity", vel)?;
            let body = rot.inverse_transform_vector(&Vector3::from(*vel));
            v.rows_mut(iv + 3, 3).copy_from_slice(body.as_slice());
        }
        if let Some(w) = &self.rotor_speeds {
            length("rotor_speeds", w.len(), layout.rotors.len(), "rotor")?;
            finite("rotor_speeds", w)?;
            for (r, x) in layout.rotors.iter().zip(w) {
                v[r.idx_v] = *x;
            }
        }
        if let Some(a) = &self.rotor_angles {
            length("rotor_angles", a.len(), layout.rotors.len(), "rotor")?;
            finite("rotor_angles", a)?;
            for (r, x) in layout.rotors.iter().zip(a) {
                q[r.idx_q] = *x;
            }
        }
        let hinges: Vec<_> = layout.hinges().collect();
        if let Some(a) = &self.flap_angles {
            length("flap_angles", a.len(), hinges.len(), "flap hinge")?;
            finite("flap_angles", a)?;
            for (h, x) in hinges.iter().zip(a) {
                q[h.idx_q] = *x;
            }
        }
        if let Some(a) = &self.flap_rates {
            length("flap_rates", a.len(), hinges.len(), "flap hinge")?;
            finite("flap_rates", a)?;
            for (h, x) in hinges.iter().zip(a) {
                v[h.idx_v] = *x;
            }
        }
        if let Some(t) = &self.torques {
            length("torques", t.len(), torques.len(), "rotor")?;
            finite("torques", t)?;
            torques.copy_from_slice(t);
        }
        let norm = q.rows(iq + 3, 4).norm();
        if (norm - 1.0).abs() > 1e-9 {
            return Err(Error::OutOfRange {
                key: "initial.q".into(),
                value: norm,
                allowed: "the structure's quaternion (q[3..7], w x y z) must have unit norm".into(),
            });
        }
        Ok(())
    }
}

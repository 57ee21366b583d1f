//! The messages of quadsim's MCAP logs as typed, borrowed structs, serialised straight to JSON:
//! a sample's five messages are written without building a JSON value tree (no allocation per
//! field, no map of keys), which is most of what logging used to cost. The field names are the
//! Foxglove schemas' (`foxglove.FrameTransforms`, `foxglove.PoseInFrame`) and quadsim's own
//! (`/state`, `/control`, `/aero`), as the channels' JSON schemas declare. Values are written
//! to nine significant digits (see [`DIGITS`]); times exactly.

use nalgebra::{Rotation3, UnitQuaternion};
use serde::{Serialize, Serializer};

/// Significant digits of the logged floats. The MCAP log is for looking at (Foxglove's plots
/// and 3D panel); the CSV keeps every bit. Nine digits (1e-9 relative) are far below anything a
/// plot shows, and the shorter decimals compress about twice as well as the 17-digit round-trip
/// form.
const DIGITS: i32 = 9;

/// 10^k for k = 0..=22, each exact in a double (5^22 < 2^53): a table in place of `powi` on the
/// logging path.
const POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// `x` rounded to [`DIGITS`] significant digits (exact zeros, and non-finite values, as they
/// are).
pub fn rounded(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    // Scale by an exact power of ten, dividing when the exponent is negative: powers of ten
    // are exact up to 10^22, so magnitudes from about 1e-14 to 1e31 are rounded; others (not met
    // in these logs) are written as they are.
    let k = DIGITS - 1 - x.abs().log10().floor() as i32;
    if k.abs() > 22 {
        return x;
    }
    let scale = POWERS_OF_TEN[k.unsigned_abs() as usize];
    if k >= 0 {
        (x * scale).round() / scale
    } else {
        (x / scale).round() * scale
    }
}

/// Logged values, each written to [`DIGITS`] significant digits.
#[derive(Clone, Copy)]
pub struct Rounded<'a>(pub &'a [f64]);

impl Rounded<'_> {
    /// Whether there are no values (an optional field is then left out).
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl Serialize for Rounded<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|x| rounded(*x)))
    }
}

/// `foxglove.Time`.
#[derive(Clone, Copy, Serialize)]
pub struct Time {
    sec: u64,
    nsec: u64,
}

impl Time {
    /// The time `t` (s) in whole nanoseconds.
    pub fn at(t: f64) -> Self {
        let ns = (t * 1e9).round() as u64;
        Self {
            sec: ns / 1_000_000_000,
            nsec: ns % 1_000_000_000,
        }
    }
}

/// `foxglove.Vector3`, rounded when made.
#[derive(Clone, Copy, Serialize)]
pub struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}

impl From<&nalgebra::Vector3<f64>> for Vector3 {
    fn from(v: &nalgebra::Vector3<f64>) -> Self {
        Self {
            x: rounded(v.x),
            y: rounded(v.y),
            z: rounded(v.z),
        }
    }
}

/// `foxglove.Quaternion`, rounded when made.
#[derive(Clone, Copy, Serialize)]
pub struct Quaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

impl Quaternion {
    /// Of a rotation matrix.
    pub fn of_matrix(rot: &nalgebra::Matrix3<f64>) -> Self {
        Self::of(&UnitQuaternion::from_rotation_matrix(
            &Rotation3::from_matrix_unchecked(*rot),
        ))
    }

    /// Of a unit quaternion.
    pub fn of(q: &UnitQuaternion<f64>) -> Self {
        Self {
            x: rounded(q.i),
            y: rounded(q.j),
            z: rounded(q.k),
            w: rounded(q.w),
        }
    }
}

/// One `foxglove.FrameTransform`.
#[derive(Serialize)]
pub struct FrameTransform<'a> {
    pub timestamp: Time,
    pub parent_frame_id: &'static str,
    pub child_frame_id: &'a str,
    pub translation: Vector3,
    pub rotation: Quaternion,
}

/// `foxglove.FrameTransforms`: every frame of one tick.
#[derive(Serialize)]
pub struct FrameTransforms<'a> {
    pub transforms: &'a [FrameTransform<'a>],
}

/// `foxglove.Pose`.
#[derive(Serialize)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

/// `foxglove.PoseInFrame`.
#[derive(Serialize)]
pub struct PoseInFrame {
    pub timestamp: Time,
    pub frame_id: &'static str,
    pub pose: Pose,
}

/// `/state`: the structure's motion, rotor speeds, flap angles and the reference.
#[derive(Serialize)]
pub struct State<'a> {
    pub t: f64,
    pub position: Vector3,
    pub velocity: Vector3,
    pub acceleration: Vector3,
    pub euler: Vector3,
    pub euler_rates: Vector3,
    pub euler_accelerations: Vector3,
    pub body_rates: Vector3,
    pub rotor_speeds: Rounded<'a>,
    pub flap_angles: Rounded<'a>,
    pub reference: Vector3,
    pub reference_yaw: f64,
}

/// `/control`: the torques by loop.
#[derive(Serialize)]
pub struct Control<'a> {
    pub t: f64,
    pub height: Rounded<'a>,
    pub roll: Rounded<'a>,
    pub pitch: Rounded<'a>,
    pub yaw: Rounded<'a>,
    pub counter_drag: Rounded<'a>,
    pub total: Rounded<'a>,
    pub attitude_ref: Rounded<'a>,
    pub feedback_acceleration: Rounded<'a>,
    pub adaptive_weight: f64,
    /// DC motors only: each motor's current (A).
    #[serde(skip_serializing_if = "Rounded::is_empty")]
    pub motor_current: Rounded<'a>,
}

/// `/aero`: the blades' and rotors' loads.
#[derive(Serialize)]
pub struct Aero<'a> {
    pub t: f64,
    pub blade_lift: Rounded<'a>,
    pub blade_drag: Rounded<'a>,
    pub blade_pressure_centre: Rounded<'a>,
    pub blade_alpha: Rounded<'a>,
    pub rotor_thrust: Rounded<'a>,
    pub rotor_drag_moment: Rounded<'a>,
    /// Induced velocity through each disc (m/s; 0 without inflow).
    pub rotor_inflow: Rounded<'a>,
    /// Pitt-Peters only: ν₀, ν_x, ν_y per rotor (m/s).
    #[serde(skip_serializing_if = "Rounded::is_empty")]
    pub inflow_state: Rounded<'a>,
    pub stalled_points: usize,
}

#[cfg(test)]
mod tests {
    use super::rounded;

    #[test]
    fn logged_values_keep_nine_significant_digits() {
        for x in [
            1.234_567_890_123,
            -0.000_123_456_789_012_3,
            420.022_369_941_596_8,
            6.02e23,
            -3.3e-12,
        ] {
            let r = rounded(x);
            assert!((r - x).abs() <= 5e-9 * x.abs(), "{x} -> {r}");
            // Its shortest decimal has at most nine significant digits.
            let digits = format!("{r:e}")
                .split('e')
                .next()
                .unwrap()
                .replace(['-', '.'], "")
                .len();
            assert!(digits <= 9, "{x} -> {r} has {digits} digits");
        }
        assert_eq!(rounded(-1.5e-300), -1.5e-300);
        assert_eq!(rounded(0.0), 0.0);
        assert!(rounded(f64::NAN).is_nan());
        assert_eq!(rounded(f64::INFINITY), f64::INFINITY);
    }
}

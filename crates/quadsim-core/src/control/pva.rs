//! The PVA controller of Section VI, with counter-drag moments, saturation, and the adaptive
//! acceleration correction of Section VII.
//!
//! **Measurements** (from the simulation, optionally with white noise): the structure's world
//! position, velocity and acceleration; Z-Y-X Euler angles (φ, θ, ψ) and their first two
//! derivatives, from the body rates and angular acceleration by the exact kinematic relations;
//! the rotor speeds Ω_i (signed about the structure's +Z). Jerk and snap of the position, which
//! (26) and (28) can use (Table 1 sets their gains to zero), are finite differences of the
//! measured acceleration at the control rate.
//!
//! **Loops**, with every sign chosen so a positive error drives the vehicle toward the reference
//! in the frame of docs/physics.md §1 (the printed signs are for the paper's own frame; tests prove
//! these):
//! - outer (23)-(28): with x/y errors rotated into the heading frame by the measured yaw (the
//!   paper's are world errors at ψ = 0),
//!   `θ_ref = +[k1x e + k2x ė + k3x ë]`, `φ_ref = −[k1y e + k2y ė + k3y ë]` (pitching about +Y
//!   tilts the thrust toward +X; rolling about +X tilts it toward −Y), and likewise for the rate
//!   and acceleration references with the kd and kdd gains;
//! - height (16): `CM_iz = σ_i [k1z e_z + k2z ė_z + k3z ë_z]`, σ_i the rotor's spin sign (the
//!   paper's (−1)^{i+1});
//! - roll (17): `CM_2φ = σ_2 PVA_φ` on rotor 2 (+Y), pitch (19): `CM_3θ = σ_3 PVA_θ` on rotor 3
//!   (−X): more lift on the side that must rise;
//! - yaw (21): `CM_{1,3ψ} = −PVA_ψ`: spinning the CCW rotors up raises their drag, whose reaction
//!   turns the vehicle clockwise, so a positive yaw error needs a negative torque on them;
//! - lift keeping (18), (20), (22), docs/physics.md §3: the partner torque keeps the pair's lift
//!   constant, `Ω_a CM_a + Ω_b CM_b = 0` with the measured Ω, so `CM_4φ = −(Ω_2/Ω_4) CM_2φ`,
//!   `CM_1θ = −(Ω_3/Ω_1) CM_3θ`, and `CM_{2,4ψ} = −((Ω_1+Ω_3)/(Ω_2+Ω_4)) CM_{1,3ψ}` (the same sign as
//!   CM_{1,3ψ} at hover, unlike the printed (22));
//! - counter-drag (33)-(35): the opposite of the drag moment the scenario's aerodynamic model
//!   gives at the current state with every rotor at σ_i Ω0 (never the actual Ω_i): for the
//!   simple model that is (33), `σ_i CDM_0`; for the complete models it adds the translational
//!   speed and incidence, (34)-(35). `counter_drag = "hover"` forces (33) for every model;
//! - totals (29)-(32), each saturated at ±CM_max.
//!
//! **Acceleration feedback.** The angular accelerations (φ̈, θ̈, ψ̈) fed to the inner loops are
//! either measured, low-pass filtered (first order, settable cut-off), or corrected by the
//! adaptive rule (36): `θ̈_corr = θ̈_meas + w (θ̈_model − θ̈_meas)`, where θ̈_model is the rigid
//! simple model's acceleration at the same state and torques, and the weight
//! `w = w_max / (1 + (|e_p| / tolerance)²)` falls from w_max while the position error |e_p| is
//! within the tolerance toward 0 as it grows. Rationale: while the vehicle tracks, the oscillation
//! in the measured acceleration is blade-induced and the control should not chase it; when it is
//! far off, the measured acceleration is what the control must act on. The paper describes the
//! corrected value as lying between the two accelerations "depending on the amplitude of the
//! position error and an established tolerance"; this is one such rule, with its parameters
//! (tolerance, w_max) settable.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::control::noise::Gaussian;
use crate::control::reference::RefSample;
use crate::error::{check_min, Error, Result};

/// Table 1's gains, named `k1_theta` etc. Every one is settable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct Gains {
    pub k1_theta: f64,
    pub k2_theta: f64,
    pub k3_theta: f64,
    pub k1_phi: f64,
    pub k2_phi: f64,
    pub k3_phi: f64,
    pub k1_psi: f64,
    pub k2_psi: f64,
    pub k3_psi: f64,
    pub k1_z: f64,
    pub k2_z: f64,
    pub k3_z: f64,
    pub k1_x: f64,
    pub k2_x: f64,
    pub k3_x: f64,
    pub k1_y: f64,
    pub k2_y: f64,
    pub k3_y: f64,
    pub kd1_x: f64,
    pub kd2_x: f64,
    pub kd3_x: f64,
    pub kd1_y: f64,
    pub kd2_y: f64,
    pub kd3_y: f64,
    pub kdd1_x: f64,
    pub kdd2_x: f64,
    pub kdd3_x: f64,
    pub kdd1_y: f64,
    pub kdd2_y: f64,
    pub kdd3_y: f64,
}

impl Default for Gains {
    /// Table 1.
    fn default() -> Self {
        Self {
            k1_theta: 0.5,
            k2_theta: 0.3,
            k3_theta: 0.01,
            k1_phi: 0.5,
            k2_phi: 0.3,
            k3_phi: 0.01,
            k1_psi: 0.08,
            k2_psi: 0.1,
            k3_psi: 0.001,
            k1_z: 0.1,
            k2_z: 0.1,
            k3_z: 0.11,
            k1_x: 0.005,
            k2_x: 0.18,
            k3_x: 0.12,
            k1_y: 0.005,
            k2_y: 0.18,
            k3_y: 0.12,
            kd1_x: 4.0,
            kd2_x: 0.1,
            kd3_x: 0.0,
            kd1_y: 4.0,
            kd2_y: 0.1,
            kd3_y: 0.0,
            kdd1_x: 0.0,
            kdd2_x: 0.0,
            kdd3_x: 0.0,
            kdd1_y: 0.0,
            kdd2_y: 0.0,
            kdd3_y: 0.0,
        }
    }
}

impl Gains {
    /// Every gain with its key name, for validation and sweeps.
    pub fn entries(&self) -> [(&'static str, f64); 30] {
        [
            ("k1_theta", self.k1_theta),
            ("k2_theta", self.k2_theta),
            ("k3_theta", self.k3_theta),
            ("k1_phi", self.k1_phi),
            ("k2_phi", self.k2_phi),
            ("k3_phi", self.k3_phi),
            ("k1_psi", self.k1_psi),
            ("k2_psi", self.k2_psi),
            ("k3_psi", self.k3_psi),
            ("k1_z", self.k1_z),
            ("k2_z", self.k2_z),
            ("k3_z", self.k3_z),
            ("k1_x", self.k1_x),
            ("k2_x", self.k2_x),
            ("k3_x", self.k3_x),
            ("k1_y", self.k1_y),
            ("k2_y", self.k2_y),
            ("k3_y", self.k3_y),
            ("kd1_x", self.kd1_x),
            ("kd2_x", self.kd2_x),
            ("kd3_x", self.kd3_x),
            ("kd1_y", self.kd1_y),
            ("kd2_y", self.kd2_y),
            ("kd3_y", self.kd3_y),
            ("kdd1_x", self.kdd1_x),
            ("kdd2_x", self.kdd2_x),
            ("kdd3_x", self.kdd3_x),
            ("kdd1_y", self.kdd1_y),
            ("kdd2_y", self.kdd2_y),
            ("kdd3_y", self.kdd3_y),
        ]
    }
}

/// What the inner loops see as the angular acceleration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum AccelerationFeedback {
    /// The measured acceleration, as in (19).
    Measured,
    /// A first-order low-pass of the measured acceleration.
    LowPass {
        /// Cut-off frequency (Hz).
        cutoff_hz: f64,
    },
    /// The adaptive correction (36).
    Adaptive {
        /// Position-error tolerance (m).
        tolerance: f64,
        /// Largest weight on the rigid-simple model's acceleration, in [0, 1].
        max_weight: f64,
        /// Where the rigid-simple model's acceleration comes from.
        #[serde(default, skip_serializing_if = "AdaptiveSource::is_online")]
        source: AdaptiveSource,
    },
}

/// The two readings of the paper's "rigid simple simulation's acceleration" in (36).
///
/// The paper fixes only that the fed-back acceleration lies between the measured one and the
/// rigid-simple model's, with a weight that depends on the position error and a tolerance; it
/// does not say whether the model's acceleration is computed at the vehicle's current state or
/// taken from a separate simulation of the same trajectory ("for one particular choice of
/// trajectory" suggests the latter). quadsim offers both.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AdaptiveSource {
    /// The rigid-simple twin evaluated online at the vehicle's current state and held torques:
    /// a model-based estimate of what the vehicle would do without blade dynamics.
    #[default]
    Online,
    /// A time series recorded beforehand: the rigid-simple model flying the same reference with
    /// its own PVA controller (measured feedback, no sensor noise), its φ̈, θ̈, ψ̈ interpolated
    /// linearly in time. It knows nothing of the vehicle's actual state.
    Recorded,
}

impl AdaptiveSource {
    fn is_online(&self) -> bool {
        *self == AdaptiveSource::Online
    }
}

/// White measurement noise, as spectral densities (units per √Hz); the sample standard deviation
/// is density · √(control rate).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Noise {
    /// Position (m/√Hz).
    pub position: f64,
    /// Velocity (m/s/√Hz).
    pub velocity: f64,
    /// Linear acceleration (m/s²/√Hz).
    pub acceleration: f64,
    /// Euler angles (rad/√Hz).
    pub attitude: f64,
    /// Euler angle rates (rad/s/√Hz).
    pub rate: f64,
    /// Euler angle accelerations (rad/s²/√Hz).
    pub angular_acceleration: f64,
    /// Seed of the generator.
    pub seed: u64,
}

impl Default for Noise {
    fn default() -> Self {
        Self {
            position: 0.0,
            velocity: 0.0,
            acceleration: 0.0,
            attitude: 0.0,
            rate: 0.0,
            angular_acceleration: 0.0,
            seed: 1,
        }
    }
}

/// Which counter-drag moment (33)-(35).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CounterDrag {
    /// (33): σ_i CDM_0, constant.
    Hover,
    /// (33)-(35) matched to the aerodynamic model: its drag moment at Ω0 and the current state.
    Model,
}

/// Which controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The PVA controller.
    Pva,
    /// Constant motor torques (`constant_torques`, zero if absent): for engine comparisons.
    None,
}

/// Controller parameters. Every field is optional in a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerParams {
    /// PVA or none.
    pub kind: ControllerKind,
    /// Gains (Table 1).
    pub gains: Gains,
    /// Control rate (Hz), zero-order hold between updates.
    pub rate_hz: f64,
    /// Saturation CM_max (N m).
    pub max_torque: f64,
    /// Counter-drag moment.
    pub counter_drag: CounterDrag,
    /// Angular-acceleration feedback.
    pub acceleration_feedback: AccelerationFeedback,
    /// Measurement noise.
    pub noise: Noise,
    /// Motor torques for `kind = "none"` (N m, signed about +Z), one per rotor; default zero.
    pub constant_torques: Option<Vec<f64>>,
}

impl Default for ControllerParams {
    fn default() -> Self {
        Self {
            kind: ControllerKind::Pva,
            gains: Gains::default(),
            rate_hz: 1000.0,
            max_torque: 0.11,
            counter_drag: CounterDrag::Model,
            acceleration_feedback: AccelerationFeedback::Measured,
            noise: Noise::default(),
            constant_torques: None,
        }
    }
}

impl ControllerParams {
    /// Checks the values, naming keys under `prefix`.
    pub fn validate(&self, prefix: &str, rotor_count: usize) -> Result<()> {
        let key = |k: &str| format!("{prefix}.{k}");
        for (name, g) in self.gains.entries() {
            check_min(key(&format!("gains.{name}")), g, f64::NEG_INFINITY, false)?;
        }
        check_min(key("rate_hz"), self.rate_hz, 0.0, true)?;
        check_min(key("max_torque"), self.max_torque, 0.0, true)?;
        match self.acceleration_feedback {
            AccelerationFeedback::Measured => {}
            AccelerationFeedback::LowPass { cutoff_hz } => {
                check_min(key("acceleration_feedback.cutoff_hz"), cutoff_hz, 0.0, true)?
            }
            AccelerationFeedback::Adaptive {
                tolerance,
                max_weight,
                ..
            } => {
                check_min(key("acceleration_feedback.tolerance"), tolerance, 0.0, true)?;
                if !(0.0..=1.0).contains(&max_weight) {
                    return Err(Error::OutOfRange {
                        key: key("acceleration_feedback.max_weight"),
                        value: max_weight,
                        allowed: "it must lie in [0, 1]".into(),
                    });
                }
            }
        }
        let n = &self.noise;
        for (k, v) in [
            ("position", n.position),
            ("velocity", n.velocity),
            ("acceleration", n.acceleration),
            ("attitude", n.attitude),
            ("rate", n.rate),
            ("angular_acceleration", n.angular_acceleration),
        ] {
            check_min(key(&format!("noise.{k}")), v, 0.0, false)?;
        }
        if self.kind == ControllerKind::Pva && (rotor_count < 4 || !rotor_count.is_multiple_of(2)) {
            return Err(Error::OutOfRange {
                key: "vehicle.rotor_count".into(),
                value: rotor_count as f64,
                allowed: "the PVA controller needs an even number of rotors, 4 or more, in the alternating layout (opposite rotors are its lift-keeping pairs); use controller.kind = \"none\" for other vehicles".into(),
            });
        }
        if let Some(t) = &self.constant_torques {
            if t.len() != rotor_count {
                return Err(Error::OutOfRange {
                    key: key("constant_torques"),
                    value: t.len() as f64,
                    allowed: format!("it needs one torque per rotor ({rotor_count})"),
                });
            }
            for (i, x) in t.iter().enumerate() {
                check_min(
                    key(&format!("constant_torques[{i}]")),
                    *x,
                    f64::NEG_INFINITY,
                    false,
                )?;
            }
        }
        Ok(())
    }
}

/// What the controller measures at one update.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Measurement {
    /// Position, velocity, acceleration of the structure (world).
    pub pos: Vector3<f64>,
    /// Velocity (world, m/s).
    pub vel: Vector3<f64>,
    /// Acceleration (world, m/s²).
    pub acc: Vector3<f64>,
    /// Euler angles (φ, θ, ψ), rates and accelerations.
    pub euler: [Vector3<f64>; 3],
    /// Rotor speeds Ω_i signed about +Z (rad/s), one per rotor.
    pub rotor_speed: Vec<f64>,
}

impl Measurement {
    /// Copies `other` into `self`, reusing `self`'s storage: no allocation once `self` has as
    /// many rotors.
    pub fn copy_from(&mut self, other: &Measurement) {
        self.pos = other.pos;
        self.vel = other.vel;
        self.acc = other.acc;
        self.euler = other.euler;
        self.rotor_speed.clear();
        self.rotor_speed.extend_from_slice(&other.rotor_speed);
    }
}

/// Euler (Z-Y-X) angle rates and accelerations from body rates ω and body angular acceleration.
pub fn euler_derivatives(
    euler: &Vector3<f64>,
    w: &Vector3<f64>,
    dw: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let (sp, cp) = euler.x.sin_cos();
    let (st, ct) = euler.y.sin_cos();
    let tt = st / ct;
    let (p, q, r) = (w.x, w.y, w.z);
    let (dp, dq, dr) = (dw.x, dw.y, dw.z);
    let a = q * sp + r * cp;
    let phi_d = p + a * tt;
    let theta_d = q * cp - r * sp;
    let psi_d = a / ct;
    let a_d = dq * sp + dr * cp + (q * cp - r * sp) * phi_d;
    let phi_dd = dp + a_d * tt + a * theta_d / (ct * ct);
    let theta_dd = dq * cp - dr * sp - a * phi_d;
    let psi_dd = a_d / ct + a * st * theta_d / (ct * ct);
    (
        Vector3::new(phi_d, theta_d, psi_d),
        Vector3::new(phi_dd, theta_dd, psi_dd),
    )
}

/// The torques one update produces, by component (N m, signed about +Z), before saturation,
/// and the total after it; one entry per rotor.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TorqueBreakdown {
    /// Height (16).
    pub height: Vec<f64>,
    /// Roll (17)-(18).
    pub roll: Vec<f64>,
    /// Pitch (19)-(20).
    pub pitch: Vec<f64>,
    /// Yaw (21)-(22).
    pub yaw: Vec<f64>,
    /// Counter-drag (33).
    pub counter_drag: Vec<f64>,
    /// Total (29)-(32) after saturation.
    pub total: Vec<f64>,
    /// Roll and pitch references of the outer loop (rad).
    pub attitude_ref: [f64; 2],
    /// Angular accelerations fed back (φ̈, θ̈, ψ̈) after filtering or correction.
    pub feedback_acceleration: [f64; 3],
    /// Weight of the adaptive correction.
    pub adaptive_weight: f64,
}

impl TorqueBreakdown {
    /// All components zero, for `rotors` rotors.
    pub fn zeros(rotors: usize) -> Self {
        Self {
            height: vec![0.0; rotors],
            roll: vec![0.0; rotors],
            pitch: vec![0.0; rotors],
            yaw: vec![0.0; rotors],
            counter_drag: vec![0.0; rotors],
            total: vec![0.0; rotors],
            ..Default::default()
        }
    }

    /// Copies `other` into `self`, reusing `self`'s storage: no allocation once `self` has as
    /// many rotors (a derived `clone_from` would allocate every vector).
    pub fn copy_from(&mut self, other: &TorqueBreakdown) {
        for (to, from) in [
            (&mut self.height, &other.height),
            (&mut self.roll, &other.roll),
            (&mut self.pitch, &other.pitch),
            (&mut self.yaw, &other.yaw),
            (&mut self.counter_drag, &other.counter_drag),
            (&mut self.total, &other.total),
        ] {
            to.clear();
            to.extend_from_slice(from);
        }
        self.attitude_ref = other.attitude_ref;
        self.feedback_acceleration = other.feedback_acceleration;
        self.adaptive_weight = other.adaptive_weight;
    }
}

/// One lift-keeping pair of opposite rotors: the primary takes the roll and pitch command, the
/// partner the torque that keeps the pair's lift constant.
#[derive(Clone, Copy, Debug)]
struct Pair {
    primary: usize,
    partner: usize,
    /// sin and cos of the primary's arm azimuth, exact on the axes.
    sin: f64,
    cos: f64,
}

/// sin and cos of 2π·i/n, exact (0 or ±1) when the angle is a multiple of π/2, so that the
/// "+" quadrotor's roll and pitch loops stay exactly decoupled, as in the paper.
fn arm_direction(i: usize, n: usize) -> (f64, f64) {
    if (4 * i).is_multiple_of(n) {
        match (4 * i / n) % 4 {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        }
    } else {
        (std::f64::consts::TAU * i as f64 / n as f64).sin_cos()
    }
}

/// The PVA controller's state between updates.
#[derive(Clone, Debug)]
pub struct Pva {
    params: ControllerParams,
    spin_sign: Vec<f64>,
    pairs: Vec<Pair>,
    /// 4/N: an N-rotor vehicle gets the paper quadrotor's total thrust and moment per unit
    /// command.
    share: f64,
    hover_drag_moment: f64,
    rng: Gaussian,
    filtered: Vector3<f64>,
    filter_started: bool,
    acc_history: [Vector3<f64>; 3],
    updates: u64,
}

impl Pva {
    /// A controller for a vehicle whose rotors, evenly spaced in azimuth from the structure's +X
    /// with alternating spin, have spin signs `spin_sign` (an even number, 4 or more, as
    /// [`ControllerParams::validate`] checks), with hover counter-drag moment
    /// `hover_drag_moment` = CDM_0 (N m).
    ///
    /// Rotor i and rotor i + N/2 are a lift-keeping pair. The primary of a pair is the rotor whose
    /// arm azimuth ψ lies in [π/2, 3π/2): for the paper's quadrotor, rotor 2 (+Y, roll) and
    /// rotor 3 (−X, pitch), as in (17) and (19). A primary's roll and pitch torques are
    /// `σ (4/N) sin ψ PVA_φ` and `−σ (4/N) cos ψ PVA_θ`: more lift where the structure must rise.
    pub fn new(params: &ControllerParams, spin_sign: &[f64], hover_drag_moment: f64) -> Self {
        let n = spin_sign.len();
        let pairs = (0..n / 2)
            .map(|a| {
                let b = a + n / 2;
                let (sa, ca) = arm_direction(a, n);
                // ψ_a in [π/2, 3π/2) exactly when cos ψ_a < 0, or cos ψ_a = 0 and sin ψ_a > 0.
                let a_primary = ca < 0.0 || (ca == 0.0 && sa > 0.0);
                let (primary, partner) = if a_primary { (a, b) } else { (b, a) };
                let (sin, cos) = arm_direction(primary, n);
                Pair {
                    primary,
                    partner,
                    sin,
                    cos,
                }
            })
            .collect();
        Self {
            params: params.clone(),
            spin_sign: spin_sign.to_vec(),
            pairs,
            share: 4.0 / n as f64,
            hover_drag_moment,
            rng: Gaussian::new(params.noise.seed),
            filtered: Vector3::zeros(),
            filter_started: false,
            acc_history: [Vector3::zeros(); 3],
            updates: 0,
        }
    }

    /// Writes a true measurement `m` with the configured noise added into `out` (reusing its
    /// buffers).
    pub fn corrupt(&mut self, m: &Measurement, out: &mut Measurement) {
        let n = &self.params.noise;
        let s = self.params.rate_hz.sqrt();
        out.copy_from(m);
        out.pos += self.rng.vector(n.position * s);
        out.vel += self.rng.vector(n.velocity * s);
        out.acc += self.rng.vector(n.acceleration * s);
        out.euler[0] += self.rng.vector(n.attitude * s);
        out.euler[1] += self.rng.vector(n.rate * s);
        out.euler[2] += self.rng.vector(n.angular_acceleration * s);
    }

    /// Whether the adaptive rule needs the rigid-simple model's acceleration.
    pub fn needs_model_acceleration(&self) -> bool {
        matches!(
            self.params.acceleration_feedback,
            AccelerationFeedback::Adaptive { .. }
        )
    }

    /// One update: torques into `out` (sized by [`TorqueBreakdown::zeros`]) from measurement
    /// `m`, reference `r`, (for the adaptive rule) the rigid-simple model's Euler accelerations
    /// `model_acc` at the same state, and the model-matched counter-drag moments `counter_drag`
    /// (None: (33)).
    pub fn update(
        &mut self,
        m: &Measurement,
        r: &RefSample,
        model_acc: Option<Vector3<f64>>,
        counter_drag: Option<&[f64]>,
        out: &mut TorqueBreakdown,
    ) {
        let dt = 1.0 / self.params.rate_hz;
        let (fed, weight) = self.fed_acceleration(m, r, model_acc, dt);
        let g = &self.params.gains;
        // Jerk and snap of the measured position by backward differences of its acceleration.
        self.acc_history = [m.acc, self.acc_history[0], self.acc_history[1]];
        let have = self.updates.min(2);
        self.updates += 1;
        let jerk = if have >= 1 {
            (self.acc_history[0] - self.acc_history[1]) / dt
        } else {
            Vector3::zeros()
        };
        let snap = if have >= 2 {
            (self.acc_history[0] - 2.0 * self.acc_history[1] + self.acc_history[2]) / (dt * dt)
        } else {
            Vector3::zeros()
        };
        // Errors, x/y in the heading frame.
        let (sy, cy) = m.euler[0].z.sin_cos();
        let heading =
            |v: Vector3<f64>| Vector3::new(cy * v.x + sy * v.y, -sy * v.x + cy * v.y, v.z);
        let e = [
            heading(r.pos[0] - m.pos),
            heading(r.pos[1] - m.vel),
            heading(r.pos[2] - m.acc),
            heading(r.pos[3] - jerk),
            heading(r.pos[4] - snap),
        ];
        let theta_ref = [
            g.k1_x * e[0].x + g.k2_x * e[1].x + g.k3_x * e[2].x,
            g.kd1_x * e[1].x + g.kd2_x * e[2].x + g.kd3_x * e[3].x,
            g.kdd1_x * e[2].x + g.kdd2_x * e[3].x + g.kdd3_x * e[4].x,
        ];
        let phi_ref = [
            -(g.k1_y * e[0].y + g.k2_y * e[1].y + g.k3_y * e[2].y),
            -(g.kd1_y * e[1].y + g.kd2_y * e[2].y + g.kd3_y * e[3].y),
            -(g.kdd1_y * e[2].y + g.kdd2_y * e[3].y + g.kdd3_y * e[4].y),
        ];
        let wrap = |a: f64| {
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        };
        let pva = |k: [f64; 3], e: [f64; 3]| k[0] * e[0] + k[1] * e[1] + k[2] * e[2];
        let u_phi = pva(
            [g.k1_phi, g.k2_phi, g.k3_phi],
            [
                phi_ref[0] - m.euler[0].x,
                phi_ref[1] - m.euler[1].x,
                phi_ref[2] - fed.x,
            ],
        );
        let u_theta = pva(
            [g.k1_theta, g.k2_theta, g.k3_theta],
            [
                theta_ref[0] - m.euler[0].y,
                theta_ref[1] - m.euler[1].y,
                theta_ref[2] - fed.y,
            ],
        );
        let u_psi = pva(
            [g.k1_psi, g.k2_psi, g.k3_psi],
            [
                wrap(r.yaw[0] - m.euler[0].z),
                r.yaw[1] - m.euler[1].z,
                r.yaw[2] - fed.z,
            ],
        );
        let u_z = g.k1_z * e[0].z + g.k2_z * e[1].z + g.k3_z * e[2].z;
        out.attitude_ref = [phi_ref[0], theta_ref[0]];
        out.feedback_acceleration = [fed.x, fed.y, fed.z];
        out.adaptive_weight = weight;
        self.distribute(m, [u_phi, u_theta, u_psi, u_z], counter_drag, out);
    }

    /// The angular accelerations (φ̈, θ̈, ψ̈) fed back, measured, low-passed or corrected by
    /// the adaptive rule (36), with the rule's weight (0 when it is not used).
    fn fed_acceleration(
        &mut self,
        m: &Measurement,
        r: &RefSample,
        model_acc: Option<Vector3<f64>>,
        dt: f64,
    ) -> (Vector3<f64>, f64) {
        let measured = m.euler[2];
        let mut weight = 0.0;
        let fed = match self.params.acceleration_feedback {
            AccelerationFeedback::Measured => measured,
            AccelerationFeedback::LowPass { cutoff_hz } => {
                let a = 1.0 - (-std::f64::consts::TAU * cutoff_hz * dt).exp();
                if !self.filter_started {
                    self.filtered = measured;
                    self.filter_started = true;
                } else {
                    self.filtered += (measured - self.filtered) * a;
                }
                self.filtered
            }
            AccelerationFeedback::Adaptive {
                tolerance,
                max_weight,
                ..
            } => {
                let ep = (r.pos[0] - m.pos).norm();
                weight = max_weight / (1.0 + (ep / tolerance).powi(2));
                match model_acc {
                    Some(model) => measured + (model - measured) * weight,
                    None => measured,
                }
            }
        };
        (fed, weight)
    }

    /// Turns the loop outputs `u = [PVA_φ, PVA_θ, PVA_ψ, height]` into rotor torques: pairs,
    /// lift keeping, counter-drag, saturation.
    fn distribute(
        &self,
        m: &Measurement,
        u: [f64; 4],
        counter_drag: Option<&[f64]>,
        out: &mut TorqueBreakdown,
    ) {
        let [u_phi, u_theta, u_psi, u_z] = u;
        let s = &self.spin_sign;
        let om = &m.rotor_speed;
        let k = self.share;
        // Ω_a CM_a + Ω_b CM_b = 0 for the partner b of a primary torque on a.
        let partner = |om_a: f64, om_b: f64, cm_a: f64| {
            if om_b.abs() > 1e-6 {
                -om_a / om_b * cm_a
            } else {
                -cm_a
            }
        };
        for (h, si) in out.height.iter_mut().zip(s) {
            *h = si * (k * u_z);
        }
        match counter_drag {
            Some(c) => out.counter_drag.copy_from_slice(c),
            None => {
                for (c, si) in out.counter_drag.iter_mut().zip(s) {
                    *c = si * self.hover_drag_moment;
                }
            }
        }
        for p in &self.pairs {
            let (a, b) = (p.primary, p.partner);
            out.roll[a] = s[a] * (k * p.sin * u_phi);
            out.roll[b] = partner(om[a], om[b], out.roll[a]);
            out.pitch[a] = s[a] * (k * -p.cos * u_theta);
            out.pitch[b] = partner(om[a], om[b], out.pitch[a]);
        }
        // Yaw (21)-(22): the rotors of rotor 1's sense take −PVA_ψ, the others the torque that
        // keeps the total lift constant.
        let yaw_a = -(k * u_psi);
        let (mut om_a, mut om_b) = (0.0, 0.0);
        for (i, w) in om.iter().enumerate() {
            if i % 2 == 0 {
                om_a += w;
            } else {
                om_b += w;
            }
        }
        let yaw_b = partner(om_a, om_b, yaw_a);
        for (i, y) in out.yaw.iter_mut().enumerate() {
            *y = if i % 2 == 0 { yaw_a } else { yaw_b };
        }
        let cm = self.params.max_torque;
        for i in 0..out.total.len() {
            let t = out.height[i] + out.roll[i] + out.pitch[i] + out.yaw[i] + out.counter_drag[i];
            out.total[i] = t.clamp(-cm, cm);
        }
    }
}

//! Time integration on the configuration manifold.
//!
//! The configuration space is a product of R (revolute angles), R³ (free-joint positions) and
//! SO(3) (free-joint attitudes, stored as unit quaternions). Every explicit Runge-Kutta method
//! here is applied in its Runge-Kutta–Munthe-Kaas form (Munthe-Kaas 1998; Iserles et al., Acta
//! Numerica 2000, §5): each stage is taken in the tangent space at the step's initial
//! configuration, `q = q₀ ⊕ Θ`, and the attitude increment's derivative is
//! `Θ̇ = dexp⁻¹(Θ) ω_body` ([`crate::math::spatial::dexp_inv`], exact, not truncated). The method then
//! keeps its classical order on SO(3), the quaternion stays unit to rounding (it is renormalised
//! after each `⊕`), and no constraint drift needs correcting.
//!
//! Three methods share this machinery, chosen per scenario by [`IntegratorConfig`]:
//! - classical fixed-step RK4 (order 4);
//! - Dormand-Prince 5(4) with embedded error estimate, FSAL, and step-size control
//!   (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4-5);
//! - ROS2, fixed-step, linearly implicit in the joint spring-dampers (order 2, L-stable;
//!   [`rosenbrock`]), for stiff flap hinges.

use nalgebra::{DVector, Quaternion, UnitQuaternion, Vector3};

pub mod passive;
pub mod rosenbrock;
pub mod stability;

use crate::math::spatial::{dexp_inv, quat_exp};
use crate::multibody::data::Data;
use crate::multibody::dynamics::joint_pose;
use crate::multibody::model::Model;
use crate::multibody::system::{Loads, System};

/// Which integrator a run uses, and its settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntegratorConfig {
    /// Classical fixed-step RK4.
    Rk4 {
        /// Step (s).
        dt: f64,
    },
    /// Adaptive Dormand-Prince 5(4).
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance (units of each coordinate: m, rad, m/s, rad/s).
        atol: f64,
        /// Largest step allowed (s).
        dt_max: f64,
        /// Smallest step allowed before the run is declared failed (s).
        dt_min: f64,
    },
    /// Fixed-step ROS2, implicit in the joint spring-dampers ([`rosenbrock`]).
    Ros2 {
        /// Step (s).
        dt: f64,
    },
}

/// The accelerations of a system, `q̈ = f(t, q, q̇, z)`, and the rates of its first-order
/// states z, `ż = g(t, q, q̇, z)` (none by default; a rotor's dynamic inflow, for example).
pub trait Dynamics {
    /// Writes the generalised accelerations at `(t, q, v)` and the first-order states last
    /// given to [`Dynamics::set_aux`] into `qdd`.
    fn acceleration(&mut self, t: f64, q: &DVector<f64>, v: &DVector<f64>, qdd: &mut DVector<f64>);

    /// [`Dynamics::acceleration`] at a state that is likely to be evaluated again next: an
    /// FSAL method's last stage, at the new state that a run then measures. A system that
    /// reuses an evaluation of the same state keeps this one for it; by default the same as
    /// [`Dynamics::acceleration`].
    fn acceleration_kept(
        &mut self,
        t: f64,
        q: &DVector<f64>,
        v: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) {
        self.acceleration(t, q, v, qdd);
    }

    /// Sets the first-order states for the next [`Dynamics::acceleration`].
    fn set_aux(&mut self, _z: &DVector<f64>) {}

    /// Writes the first-order states' rates at the last [`Dynamics::acceleration`] into `zdot`.
    fn aux_rate(&self, _zdot: &mut DVector<f64>) {}

    /// The tree's data after the last [`Dynamics::acceleration`], when that call ran the
    /// articulated-body algorithm at its q (its root-axes poses are then at q): ROS2 factors
    /// its matrix from them ([`crate::multibody::dynamics::factor_articulated_placed`]) instead
    /// of making the kinematics again. None by default.
    fn articulated(&self) -> Option<&Data> {
        None
    }
}

/// Why integration stopped early.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    /// The state became NaN or infinite.
    #[error("state became non-finite at t = {t} s")]
    NonFinite {
        /// Time of the failing step (s).
        t: f64,
    },
    /// The implicit step's matrix M + γhC + γ²h²K lost positive definiteness (a non-physical
    /// mass matrix or negative spring).
    #[error("the implicit step's iteration matrix is not positive definite at t = {t} s")]
    NotPositiveDefinite {
        /// Time of the failing step (s).
        t: f64,
    },
    /// The adaptive step shrank below its minimum.
    #[error("adaptive step fell below dt_min = {dt_min} s at t = {t} s (stiff or diverging)")]
    StepTooSmall {
        /// Time (s).
        t: f64,
        /// The configured minimum (s).
        dt_min: f64,
    },
}

/// Counters of one integrator's work.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IntegratorStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive only).
    pub rejected: u64,
    /// Dynamics evaluations.
    pub evaluations: u64,
}

/// A Butcher tableau of an explicit method.
struct Tableau {
    c: &'static [f64],
    a: &'static [&'static [f64]],
    b: &'static [f64],
    /// Weights of the error estimate, `b − b̂`; empty for fixed-step methods.
    e: &'static [f64],
    /// Order of the embedded (lower-order) solution, for step-size control.
    error_order: f64,
    /// First-same-as-last: the last stage is evaluated at the new state.
    fsal: bool,
}

const RK4: Tableau = Tableau {
    c: &[0.0, 0.5, 0.5, 1.0],
    a: &[&[], &[0.5], &[0.0, 0.5], &[0.0, 0.0, 1.0]],
    b: &[1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    e: &[],
    error_order: 4.0,
    fsal: false,
};

const DOPRI5: Tableau = Tableau {
    c: &[0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0],
    a: &[
        &[],
        &[1.0 / 5.0],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ],
    b: &[
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ],
    e: &[
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ],
    error_order: 4.0,
    fsal: true,
};

/// `q = q₀ ⊕ Θ`: moves a configuration along a tangent vector (length `nv`).
pub fn integrate_configuration(
    model: &Model,
    q0: &DVector<f64>,
    theta: &DVector<f64>,
    q: &mut DVector<f64>,
) {
    // On slices: nalgebra's checked (row, column) indexing was a third of these loops.
    let (q0, theta, q) = (q0.as_slice(), theta.as_slice(), q.as_mut_slice());
    for r in &model.coordinates.revolute {
        let (q0, theta) = (&q0[r.idx_q..][..r.len], &theta[r.idx_v..][..r.len]);
        for ((q, q0), theta) in q[r.idx_q..][..r.len].iter_mut().zip(q0).zip(theta) {
            *q = q0 + theta;
        }
    }
    for &i in &model.coordinates.free {
        let (iq, iv) = (model.bodies[i].idx_q, model.bodies[i].idx_v);
        for k in 0..3 {
            q[iq + k] = q0[iq + k] + theta[iv + 3 + k];
        }
        let quat0 = UnitQuaternion::from_quaternion(Quaternion::new(
            q0[iq + 3],
            q0[iq + 4],
            q0[iq + 5],
            q0[iq + 6],
        ));
        let rot = Vector3::new(theta[iv], theta[iv + 1], theta[iv + 2]);
        let quat = quat0 * quat_exp(&rot);
        q[iq + 3] = quat.w;
        q[iq + 4] = quat.i;
        q[iq + 5] = quat.j;
        q[iq + 6] = quat.k;
    }
}

/// The derivative of the tangent coordinates `Θ` at `q = q₀ ⊕ Θ` for velocity `v` (into `out`,
/// length nv): identity for
/// angles, `R v_lin` for free-joint positions, `dexp⁻¹(Θ) ω` for attitudes.
pub fn tangent_rate(
    model: &Model,
    q: &DVector<f64>,
    theta: &DVector<f64>,
    v: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    let (theta, v, out) = (theta.as_slice(), v.as_slice(), out.as_mut_slice());
    for r in &model.coordinates.revolute {
        out[r.idx_v..][..r.len].copy_from_slice(&v[r.idx_v..][..r.len]);
    }
    for &i in &model.coordinates.free {
        let b = &model.bodies[i];
        let iv = b.idx_v;
        let rot = joint_pose(&b.joint, &q.as_slice()[b.idx_q..]).rot;
        let w = Vector3::new(v[iv], v[iv + 1], v[iv + 2]);
        let th = Vector3::new(theta[iv], theta[iv + 1], theta[iv + 2]);
        let dth = dexp_inv(&th, &w);
        let dp = rot * Vector3::new(v[iv + 3], v[iv + 4], v[iv + 5]);
        for k in 0..3 {
            out[iv + k] = dth[k];
            out[iv + 3 + k] = dp[k];
        }
    }
}

/// The next fixed step from `t` toward `t_end`: `dt`, or the shortened last step that lands on
/// `t_end`; `None` once `t_end` is reached (remainders below `eps·dt` are rounding and are
/// absorbed).
fn fixed_step(t: f64, t_end: f64, dt: f64, eps: f64) -> Option<f64> {
    if t >= t_end - eps * dt {
        None
    } else if t + dt > t_end - eps * dt {
        Some(t_end - t)
    } else {
        Some(dt)
    }
}

/// `out = base + Σⱼ (h cⱼ) kⱼ` over the nonzero coefficients `cⱼ` in order, `base` zero where
/// `None`: a stage's or a step's combination of the stage rates, one pass per nonzero term.
/// The same bits as a fill or copy followed by nalgebra's `axpy` per term
/// (`y = (h cⱼ) x · 1 + 1 · y`, whose products by one are exact); the first term is added to
/// the base in its own pass, which is the fill or copy saved (an explicit `+ 0.0` keeps the
/// zero base's sign rule).
fn combine(
    out: &mut DVector<f64>,
    base: Option<&DVector<f64>>,
    h: f64,
    coefficients: &[f64],
    k: &[DVector<f64>],
) {
    let out = out.as_mut_slice();
    let mut terms = coefficients
        .iter()
        .zip(k)
        .filter(|(c, _)| **c != 0.0)
        .map(|(c, k)| (h * c, k.as_slice()));
    match (terms.next(), base) {
        (Some((a, x)), Some(b)) => {
            for ((y, x), b) in out.iter_mut().zip(x).zip(b.as_slice()) {
                *y = a * x + b;
            }
        }
        (Some((a, x)), None) => {
            for (y, x) in out.iter_mut().zip(x) {
                *y = a * x + 0.0;
            }
        }
        (None, Some(b)) => out.copy_from_slice(b.as_slice()),
        (None, None) => out.fill(0.0),
    }
    for (a, x) in terms {
        for (y, x) in out.iter_mut().zip(x) {
            *y += a * x;
        }
    }
}

/// An integrator with its preallocated stage storage. One per run; reused for every step.
///
/// First-order states z beside (q, v) ([`Dynamics::set_aux`]) are integrated by the same
/// tableau; ROS2 treats them explicitly (W = I on them: they are not stiff, a dynamic inflow's
/// time constant being milliseconds), which keeps its order 2 since it is a W-method.
pub struct Integrator {
    config: IntegratorConfig,
    /// The explicit method's tableau; `None` for ROS2.
    tableau: Option<&'static Tableau>,
    /// ROS2's scratch.
    ros2: Option<rosenbrock::Ros2>,
    k_q: Vec<DVector<f64>>,
    k_v: Vec<DVector<f64>>,
    theta: DVector<f64>,
    q_stage: DVector<f64>,
    v_stage: DVector<f64>,
    q_new: DVector<f64>,
    v_new: DVector<f64>,
    /// Stage rates, stage value and new value of the first-order states (length 0 without).
    k_z: Vec<DVector<f64>>,
    z_stage: DVector<f64>,
    z_new: DVector<f64>,
    /// Next adaptive step proposal (s).
    h_next: f64,
    /// Whether `k_v[0]` already holds the acceleration at the current state: after an accepted
    /// FSAL step (copied from the last stage) or after a rejected step (unchanged).
    k0_valid: bool,
    /// Work counters.
    pub stats: IntegratorStats,
}

impl Integrator {
    /// Allocates an integrator for `model`.
    pub fn new(model: &Model, config: IntegratorConfig) -> Self {
        Self::with_aux(model, config, 0)
    }

    /// Allocates an integrator for `model` with `n_aux` first-order states beside (q, v).
    pub fn with_aux(model: &Model, config: IntegratorConfig, n_aux: usize) -> Self {
        let tableau = match config {
            IntegratorConfig::Rk4 { .. } => Some(&RK4),
            IntegratorConfig::Dopri5 { .. } => Some(&DOPRI5),
            IntegratorConfig::Ros2 { .. } => None,
        };
        let s = tableau.map_or(0, |t| t.c.len());
        let (nq, nv) = (model.nq, model.nv);
        let h_next = match config {
            IntegratorConfig::Rk4 { dt } | IntegratorConfig::Ros2 { dt } => dt,
            IntegratorConfig::Dopri5 { dt_max, .. } => (1e-4f64).min(dt_max),
        };
        Self {
            config,
            tableau,
            ros2: matches!(config, IntegratorConfig::Ros2 { .. })
                .then(|| rosenbrock::Ros2::new(model)),
            k_q: vec![DVector::zeros(nv); s],
            k_v: vec![DVector::zeros(nv); s],
            theta: DVector::zeros(nv),
            q_stage: DVector::zeros(nq),
            v_stage: DVector::zeros(nv),
            q_new: DVector::zeros(nq),
            v_new: DVector::zeros(nv),
            k_z: vec![DVector::zeros(n_aux); s.max(2)],
            z_stage: DVector::zeros(n_aux),
            z_new: DVector::zeros(n_aux),
            h_next,
            k0_valid: false,
            stats: IntegratorStats::default(),
        }
    }

    /// The configuration this integrator was built with.
    pub fn config(&self) -> IntegratorConfig {
        self.config
    }

    /// Advances `(q, v)` from `t` to `t_end`, returning `t_end`: [`Self::advance_with_aux`]
    /// for a system without first-order states.
    pub fn advance_to(
        &mut self,
        model: &Model,
        dynamics: &mut impl Dynamics,
        t: f64,
        q: &mut DVector<f64>,
        v: &mut DVector<f64>,
        t_end: f64,
    ) -> Result<f64, IntegrationError> {
        // A vector of length 0 holds no heap memory: nothing is allocated here.
        let mut none = DVector::zeros(0);
        self.advance_with_aux(model, dynamics, t, q, v, &mut none, t_end)
    }

    /// Advances `(q, v)` and the first-order states `z` (length given to
    /// [`Self::with_aux`]) from `t` to `t_end`, returning `t_end`.
    ///
    /// RK4 and ROS2 take steps of `dt`, the last one shortened to land on `t_end`. DOPRI5 adapts its step
    /// and never steps past `t_end`. Callers that hold inputs constant over an interval (a
    /// zero-order-hold controller) call this once per interval; the FSAL cache is dropped at each
    /// call because the dynamics may have changed.
    #[allow(clippy::too_many_arguments)]
    pub fn advance_with_aux(
        &mut self,
        model: &Model,
        dynamics: &mut impl Dynamics,
        t: f64,
        q: &mut DVector<f64>,
        v: &mut DVector<f64>,
        z: &mut DVector<f64>,
        t_end: f64,
    ) -> Result<f64, IntegrationError> {
        self.k0_valid = false;
        if let Some(r) = self.ros2.as_mut() {
            r.refresh();
        }
        let mut t = t;
        // Steps shorter than this fraction of the nominal are rounding remainders: absorb them.
        let eps = 1e-9;
        match self.config {
            IntegratorConfig::Rk4 { dt } => {
                while let Some(h) = fixed_step(t, t_end, dt, eps) {
                    self.attempt(model, dynamics, t, q, v, z, h);
                    self.accept(q, v, z, t + h)?;
                    t += h;
                }
            }
            IntegratorConfig::Ros2 { dt } => {
                while let Some(h) = fixed_step(t, t_end, dt, eps) {
                    let ros2 = self.ros2.as_mut().expect("built for ROS2");
                    let (k1z, k2z) = self.k_z.split_at_mut(1);
                    let aux = rosenbrock::AuxStages {
                        z,
                        k1: &mut k1z[0],
                        k2: &mut k2z[0],
                        stage: &mut self.z_stage,
                        new: &mut self.z_new,
                    };
                    self.stats.evaluations += ros2
                        .step(
                            model,
                            dynamics,
                            t,
                            q,
                            v,
                            h,
                            &mut self.q_new,
                            &mut self.v_new,
                            aux,
                        )
                        .map_err(|_| IntegrationError::NotPositiveDefinite { t })?;
                    self.accept(q, v, z, t + h)?;
                    t += h;
                }
            }
            IntegratorConfig::Dopri5 {
                rtol,
                atol,
                dt_max,
                dt_min,
            } => {
                while t < t_end - eps * dt_min {
                    let mut h = self.h_next.min(dt_max);
                    let last = t + h >= t_end - eps * dt_min;
                    if last {
                        h = t_end - t;
                    }
                    self.attempt(model, dynamics, t, q, v, z, h);
                    let err = self.error_norm(v, z, rtol, atol);
                    let order = self.tableau.expect("explicit method").error_order;
                    let factor = if err.is_finite() {
                        (0.9 * err.powf(-1.0 / (order + 1.0))).clamp(0.2, 5.0)
                    } else {
                        0.2
                    };
                    if err <= 1.0 {
                        self.accept(q, v, z, t + h)?;
                        t = if last { t_end } else { t + h };
                        let fsal = self.tableau.expect("explicit method").fsal;
                        if fsal {
                            let (first, rest) = self.k_v.split_at_mut(1);
                            first[0].copy_from(rest.last().expect("FSAL tableau has stages"));
                            let (first, rest) = self.k_z.split_at_mut(1);
                            first[0].copy_from(rest.last().expect("FSAL tableau has stages"));
                        }
                        self.k0_valid = fsal;
                        // Keep the proposal from a shortened final step from shrinking the next.
                        self.h_next = if last {
                            self.h_next.max(h * factor)
                        } else {
                            h * factor
                        };
                    } else {
                        // Stage 0 is unchanged by a rejected trial: keep it.
                        self.k0_valid = true;
                        self.stats.rejected += 1;
                        self.h_next = h * factor;
                        if self.h_next < dt_min {
                            return Err(IntegrationError::StepTooSmall { t, dt_min });
                        }
                    }
                }
            }
        }
        Ok(t_end)
    }

    /// Computes one trial step of size `h` into `q_new`, `v_new`, `z_new`; for embedded methods
    /// leaves the error estimate in `theta` (configuration part), `v_stage` (velocity part) and
    /// `z_stage` (first-order states).
    #[allow(clippy::too_many_arguments)]
    fn attempt(
        &mut self,
        model: &Model,
        dynamics: &mut impl Dynamics,
        t: f64,
        q: &DVector<f64>,
        v: &DVector<f64>,
        z: &DVector<f64>,
        h: f64,
    ) {
        let aux = !z.is_empty();
        let tab = self.tableau.expect("explicit method");
        let stages = tab.c.len();
        for s in 0..stages {
            if s == 0 && self.k0_valid {
                self.theta.fill(0.0);
                tangent_rate(model, q, &self.theta, v, &mut self.k_q[0]);
                continue;
            }
            combine(&mut self.theta, None, h, tab.a[s], &self.k_q);
            combine(&mut self.v_stage, Some(v), h, tab.a[s], &self.k_v);
            if aux {
                combine(&mut self.z_stage, Some(z), h, tab.a[s], &self.k_z);
                dynamics.set_aux(&self.z_stage);
            }
            integrate_configuration(model, q, &self.theta, &mut self.q_stage);
            let (ts, k) = (t + tab.c[s] * h, &mut self.k_v[s]);
            if tab.fsal && s + 1 == stages {
                dynamics.acceleration_kept(ts, &self.q_stage, &self.v_stage, k);
            } else {
                dynamics.acceleration(ts, &self.q_stage, &self.v_stage, k);
            }
            self.stats.evaluations += 1;
            if aux {
                dynamics.aux_rate(&mut self.k_z[s]);
            }
            tangent_rate(
                model,
                &self.q_stage,
                &self.theta,
                &self.v_stage,
                &mut self.k_q[s],
            );
        }
        combine(&mut self.theta, None, h, tab.b, &self.k_q);
        combine(&mut self.v_new, Some(v), h, tab.b, &self.k_v);
        integrate_configuration(model, q, &self.theta, &mut self.q_new);
        if aux {
            combine(&mut self.z_new, Some(z), h, tab.b, &self.k_z);
        }
        if tab.e.is_empty() {
            return;
        }
        // Reuse theta / v_stage / z_stage as the error estimate.
        combine(&mut self.theta, None, h, tab.e, &self.k_q);
        combine(&mut self.v_stage, None, h, tab.e, &self.k_v);
        if aux {
            combine(&mut self.z_stage, None, h, tab.e, &self.k_z);
        }
    }

    /// RMS of the error estimate scaled by `atol + rtol·|y|` (Hairer et al. II.4.11). Angles and
    /// attitudes are scaled as if |y| = 1 rad: a spinning rotor's angle grows without bound, and
    /// its phase error should stay bounded in absolute terms.
    /// Free-joint positions are scaled the same way (|y| = 1 m), which keeps the estimate
    /// independent of where the world origin is.
    /// First-order states are scaled by `atol + rtol·|z|`, as velocities.
    fn error_norm(&self, v: &DVector<f64>, z: &DVector<f64>, rtol: f64, atol: f64) -> f64 {
        let mut sum = 0.0;
        let n = (self.theta.len() + v.len() + z.len()) as f64;
        for i in 0..z.len() {
            let s = atol + rtol * z[i].abs().max(self.z_new[i].abs());
            sum += (self.z_stage[i] / s).powi(2);
        }
        let sq = atol + rtol;
        for e in self.theta.iter() {
            sum += (e / sq).powi(2);
        }
        for i in 0..v.len() {
            let s = atol + rtol * v[i].abs().max(self.v_new[i].abs());
            sum += (self.v_stage[i] / s).powi(2);
        }
        (sum / n).sqrt()
    }

    fn accept(
        &mut self,
        q: &mut DVector<f64>,
        v: &mut DVector<f64>,
        z: &mut DVector<f64>,
        t: f64,
    ) -> Result<(), IntegrationError> {
        let finite = |x: &DVector<f64>| x.as_slice().iter().all(|x| x.is_finite());
        if !(finite(&self.q_new) && finite(&self.v_new) && finite(&self.z_new)) {
            return Err(IntegrationError::NonFinite { t });
        }
        // Exchanged, not copied: the next step writes every entry of the new values.
        std::mem::swap(q, &mut self.q_new);
        std::mem::swap(v, &mut self.v_new);
        if !z.is_empty() {
            std::mem::swap(z, &mut self.z_new);
        }
        self.stats.steps += 1;
        Ok(())
    }
}

/// The multibody equations of motion are the integrators' right-hand side.
impl<L: Loads> Dynamics for System<'_, L> {
    fn acceleration(
        &mut self,
        _t: f64,
        q: &DVector<f64>,
        v: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) {
        self.evaluate_stage(q, v);
        qdd.copy_from(&self.data.qdd);
    }

    fn acceleration_kept(
        &mut self,
        _t: f64,
        q: &DVector<f64>,
        v: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) {
        self.evaluate_stage_kept(q, v);
        qdd.copy_from(&self.data.qdd);
    }

    fn set_aux(&mut self, z: &DVector<f64>) {
        self.aux.copy_from(z);
    }

    fn aux_rate(&self, zdot: &mut DVector<f64>) {
        zdot.copy_from_slice(self.loads().aux_rate(&self.loads_out));
    }

    /// [`System::evaluate`] ends with ABA at the state it was given (a full one, or one at the
    /// state of the last full one, whose poses are still in `data`).
    fn articulated(&self) -> Option<&Data> {
        Some(&self.data)
    }
}

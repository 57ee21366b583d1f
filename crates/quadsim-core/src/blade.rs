//! The discretised elastic blade against the continuous one (paper Section IV, PHYSICS.md §4).
//!
//! Every number here comes from the blade's own multibody model
//! ([`VehicleParams::blade_chain`]: one blade on a hub, vacuum, no gravity) with the hub's motion
//! prescribed, i.e. the blade clamped at its root to a hub that spins at a constant Ω. The flap
//! hinges' equations are then `H_ff q̈_f = τ_f − b_f(q, q̇)` with the hub acceleration held at zero:
//! `H_ff` from CRBA, `b_f` from RNEA with q̈ = 0, `τ_f` the hinge springs and dampers.
//!
//! - **Statics**: the tip deflection under a small tip load P and under a uniform load w,
//!   against Euler-Bernoulli's `P L³ / (3EI)` and `w L⁴ / (8EI)`.
//! - **Modes**: central-difference linearisation of the clamped flap dynamics about β = 0 at
//!   hub speed Ω ([`flap_modes`]): natural frequencies and modal damping ratios, against
//!   `ω_n = (β_n L)² √(EI / (m' L⁴))`.
//! - **Centrifugal stiffening**: the first flap frequency against Ω, fitted to Southwell's
//!   `ω² = ω₀² + K Ω²`.

use nalgebra::{DMatrix, DVector, Vector3};

use crate::data::Data;
use crate::dynamics::{crba, forward_kinematics, rnea};
use crate::error::Result;
use crate::forces::apply_force_elements;
use crate::materials::{cantilever_frequency, BETA1_L, BETA2_L};
use crate::model::Model;
use crate::spatial::Force;
use crate::vehicle::VehicleParams;

/// One flap mode of the clamped blade.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlapMode {
    /// Undamped natural frequency (rad/s).
    pub frequency: f64,
    /// Modal damping ratio (above 1: overdamped).
    pub damping_ratio: f64,
}

/// The clamped blade: its model and the velocity indices of its flap hinges.
struct ClampedBlade {
    model: Model,
    data: Data,
    flaps: Vec<usize>,
}

impl ClampedBlade {
    fn new(vehicle: &VehicleParams) -> Result<Self> {
        let model = vehicle.blade_chain()?.compile()?;
        let flaps = (1..model.nv).collect();
        let data = Data::new(&model);
        Ok(Self { model, data, flaps })
    }

    /// Flap accelerations with the hub spinning at `omega` and not accelerating, under the
    /// extra wrenches `loads` (body index, wrench in body axes).
    fn flap_accelerations(
        &mut self,
        beta: &[f64],
        beta_dot: &[f64],
        omega: f64,
        loads: &[(usize, Force)],
    ) -> DVector<f64> {
        let m = &self.model;
        let mut q = DVector::zeros(m.nq);
        let mut v = DVector::zeros(m.nv);
        v[0] = omega;
        for (k, &i) in self.flaps.iter().enumerate() {
            q[i] = beta[k];
            v[i] = beta_dot[k];
        }
        forward_kinematics(m, &mut self.data, &q, &v);
        apply_force_elements(m, &mut self.data, &q, &v, &DVector::zeros(m.nv), &[]);
        for (b, f) in loads {
            self.data.f_ext[*b] += *f;
        }
        let tau = self.data.tau.clone();
        rnea(m, &mut self.data, &DVector::zeros(m.nv));
        crba(m, &mut self.data);
        let n = self.flaps.len();
        let h = DMatrix::from_fn(n, n, |r, c| {
            self.data.mass_matrix[(self.flaps[r], self.flaps[c])]
        });
        let rhs = DVector::from_fn(n, |r, _| {
            tau[self.flaps[r]] - self.data.rnea_tau[self.flaps[r]]
        });
        h.cholesky()
            .expect("blade mass matrix is positive definite")
            .solve(&rhs)
    }

    /// Static hinge angles under `loads`, small enough for the response to be linear: the
    /// springs balance the generalised load, `k β = Jᵀ F` (gravity is off).
    fn static_angles(&mut self, loads: &[(usize, Force)]) -> Vec<f64> {
        let m = &self.model;
        let q = DVector::zeros(m.nq);
        let v = DVector::zeros(m.nv);
        forward_kinematics(m, &mut self.data, &q, &v);
        apply_force_elements(m, &mut self.data, &q, &v, &DVector::zeros(m.nv), &[]);
        for (b, f) in loads {
            self.data.f_ext[*b] += *f;
        }
        rnea(m, &mut self.data, &DVector::zeros(m.nv));
        self.flaps
            .iter()
            .map(|&i| {
                let k = m.bodies[i].spring.map(|s| s.stiffness).unwrap_or(f64::NAN);
                -self.data.rnea_tau[i] / k
            })
            .collect()
    }

    /// Height of the blade tip above the hub plane for hinge angles `beta`.
    fn tip_height(&mut self, beta: &[f64], tip_offset: f64) -> f64 {
        let m = &self.model;
        let mut q = DVector::zeros(m.nq);
        for (k, &i) in self.flaps.iter().enumerate() {
            q[i] = beta[k];
        }
        forward_kinematics(m, &mut self.data, &q, &DVector::zeros(m.nv));
        let last = *self.flaps.last().expect("elastic blade has hinges");
        self.data.world_from_body[last]
            .transform_point(&Vector3::new(tip_offset, 0.0, 0.0))
            .z
    }
}

/// The flap modes of the clamped blade at hub speed `omega` (rad/s), lowest first.
///
/// The clamped flap dynamics are linearised about β = 0 by central differences into
/// `M β̈ + C β̇ + K β = 0` (M = H_ff, K = −M ∂q̈/∂β with the centrifugal stiffening, C = −M ∂q̈/∂β̇).
/// Frequencies are those of the undamped problem (M, K); each mode's damping ratio is the modal
/// one, `ζ_r = φᵣᵀ C φᵣ / (2 ω_r φᵣᵀ M φᵣ)`: exact here, since identical hinges make C
/// proportional to the spring matrix, and meaningful beyond ζ = 1, where the damped eigenvalues
/// turn real and no longer show a frequency.
pub fn flap_modes(vehicle: &VehicleParams, omega: f64) -> Result<Vec<FlapMode>> {
    let mut blade = ClampedBlade::new(vehicle)?;
    let n = blade.flaps.len();
    let zero = vec![0.0; n];
    blade.flap_accelerations(&zero, &zero, omega, &[]);
    let m = DMatrix::from_fn(n, n, |r, c| {
        blade.data.mass_matrix[(blade.flaps[r], blade.flaps[c])]
    });
    // Central differences; the flap dynamics are smooth and O(1) in β, so h = 1e-6 rad leaves a
    // truncation error ~h² and a rounding error ~1e-16/h, both below 1e-9 relative.
    let h = 1e-6;
    let mut jq = DMatrix::zeros(n, n);
    let mut jv = DMatrix::zeros(n, n);
    for c in 0..n {
        let mut e = zero.clone();
        e[c] = h;
        let me: Vec<f64> = e.iter().map(|x| -x).collect();
        let dq = (blade.flap_accelerations(&e, &zero, omega, &[])
            - blade.flap_accelerations(&me, &zero, omega, &[]))
            / (2.0 * h);
        let dv = (blade.flap_accelerations(&zero, &e, omega, &[])
            - blade.flap_accelerations(&zero, &me, omega, &[]))
            / (2.0 * h);
        jq.set_column(c, &dq);
        jv.set_column(c, &dv);
    }
    let k = -(&m * jq);
    let k = 0.5 * (&k + k.transpose());
    let c = -(&m * jv);
    let l = m
        .cholesky()
        .expect("blade mass matrix is positive definite")
        .l();
    let l_inv = l
        .clone()
        .try_inverse()
        .expect("Cholesky factor is invertible");
    let ks = &l_inv * k * l_inv.transpose();
    let cs = &l_inv * c * l_inv.transpose();
    let eig = (0.5 * (&ks + ks.transpose())).symmetric_eigen();
    let mut modes: Vec<FlapMode> = (0..n)
        .map(|r| {
            let w = eig.eigenvalues[r].max(0.0).sqrt();
            let y = eig.eigenvectors.column(r);
            FlapMode {
                frequency: w,
                damping_ratio: (y.transpose() * &cs * y)[(0, 0)] / (2.0 * w),
            }
        })
        .collect();
    modes.sort_by(|x, y| x.frequency.total_cmp(&y.frequency));
    Ok(modes)
}

/// The discretised blade against the Euler-Bernoulli cantilever, non-rotating.
#[derive(Clone, Debug, PartialEq)]
pub struct CantileverComparison {
    /// Discrete / continuous tip deflection under a tip load.
    pub tip_load_ratio: f64,
    /// Discrete / continuous tip deflection under a uniform load.
    pub uniform_load_ratio: f64,
    /// Discrete flap frequencies (rad/s), lowest first.
    pub discrete_frequencies: Vec<f64>,
    /// Continuous first two frequencies (rad/s).
    pub continuous_frequencies: [f64; 2],
    /// Damping ratio of each discrete mode with the vehicle's hinge dampers.
    pub discrete_damping_ratios: Vec<f64>,
}

impl CantileverComparison {
    /// Discrete / continuous frequency of mode `n` (0-based, n < 2).
    pub fn frequency_ratio(&self, n: usize) -> f64 {
        self.discrete_frequencies[n] / self.continuous_frequencies[n]
    }
}

/// Compares the vehicle's discretised blade with the continuous cantilever of the same material
/// and section (PHYSICS.md §4).
pub fn compare_with_cantilever(vehicle: &VehicleParams) -> Result<CantileverComparison> {
    let mut blade = ClampedBlade::new(vehicle)?;
    let l = vehicle.blade_length;
    let ei = vehicle.material.youngs_modulus * vehicle.section_second_moment();
    let fractions = match &vehicle.blade_structure {
        crate::vehicle::BladeStructure::Elastic { segments } => segments.clone(),
        crate::vehicle::BladeStructure::Rigid => vec![1.0],
    };
    let last = *blade.flaps.last().expect("elastic blade has hinges");
    let last_len = fractions.last().copied().unwrap_or(1.0) * l;
    // A load small enough that β ~ 1e-6 rad: the geometric nonlinearity is ~β² ≈ 1e-12.
    let p = 1e-6 * ei / (l * l);
    let beta = blade.static_angles(&[(
        last,
        Force::at_point(Vector3::new(0.0, 0.0, p), &Vector3::new(last_len, 0.0, 0.0)),
    )]);
    let tip = blade.tip_height(&beta, last_len);
    let tip_load_ratio = tip / (p * l.powi(3) / (3.0 * ei));
    // Uniform load w on the hinged segments, as its resultant at each segment's middle (exact
    // for rigid segments); the fixed root's share goes into the hub.
    let w = p / l;
    let loads: Vec<(usize, Force)> = blade
        .flaps
        .iter()
        .zip(fractions.iter().skip(1))
        .map(|(&b, f)| {
            let len = f * l;
            (
                b,
                Force::at_point(
                    Vector3::new(0.0, 0.0, w * len),
                    &Vector3::new(0.5 * len, 0.0, 0.0),
                ),
            )
        })
        .collect();
    let beta = blade.static_angles(&loads);
    let tip = blade.tip_height(&beta, last_len);
    let uniform_load_ratio = tip / (w * l.powi(4) / (8.0 * ei));
    let modes = flap_modes(vehicle, 0.0)?;
    let m_per_l = vehicle.blade_mass_per_length();
    Ok(CantileverComparison {
        tip_load_ratio,
        uniform_load_ratio,
        discrete_frequencies: modes.iter().map(|m| m.frequency).collect(),
        continuous_frequencies: [
            cantilever_frequency(BETA1_L, ei, m_per_l, l),
            cantilever_frequency(BETA2_L, ei, m_per_l, l),
        ],
        discrete_damping_ratios: modes.iter().map(|m| m.damping_ratio).collect(),
    })
}

/// Southwell's `ω² = ω₀² + K Ω²` fitted by least squares to the first flap frequency at the hub
/// speeds `omegas` (rad/s). Returns (ω₀, K, largest relative misfit of ω).
pub fn southwell_fit(vehicle: &VehicleParams, omegas: &[f64]) -> Result<(f64, f64, f64)> {
    let undamped = VehicleParams {
        hinge_damping: Some(0.0),
        ..vehicle.clone()
    };
    let mut pts = Vec::with_capacity(omegas.len());
    for &om in omegas {
        pts.push((om * om, flap_modes(&undamped, om)?[0].frequency.powi(2)));
    }
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / n, sy / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let k = sxy / sxx;
    let w0sq = my - k * mx;
    let misfit = pts
        .iter()
        .map(|p| ((w0sq + k * p.0).sqrt() - p.1.sqrt()).abs() / p.1.sqrt())
        .fold(0.0, f64::max);
    Ok((w0sq.sqrt(), k, misfit))
}

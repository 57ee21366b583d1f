//! The discretised elastic blade against the continuous one (paper Section IV, docs/physics.md §4).
//!
//! Every number here comes from the blade's own multibody model
//! ([`bodies::blade_chain`]: one blade on a hub, vacuum, no gravity) with the hub's motion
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

//!
//! The hinge spring and damper rules ([`VehicleParams::hinge_spring`],
//! [`VehicleParams::hinge_damper`]) live here too, since one of them matches a frequency of this
//! model.

pub mod bodies;
mod clamped;

use nalgebra::{DMatrix, Vector3};

use crate::error::Result;
use crate::integrate::stability::SecondOrder;
use crate::math::spatial::Force;
use crate::multibody::model::SpringDamper;
use crate::rotorcraft::materials::{cantilever_frequency, flap_damper, BETA1_L, BETA2_L};
use crate::rotorcraft::vehicle::{
    FlapDamperRule, FlapSpringRule, VehicleParams, PAPER_FLAP_DAMPER,
};
use clamped::ClampedBlade;

/// One flap mode of the clamped blade.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlapMode {
    /// Undamped natural frequency (rad/s).
    pub frequency: f64,
    /// Modal damping ratio (above 1: overdamped).
    pub damping_ratio: f64,
}

impl VehicleParams {
    /// The flap hinge spring b_n (N m/rad): the override, or the rule.
    pub fn hinge_spring(&self) -> f64 {
        if let Some(k) = self.hinge_stiffness {
            return k;
        }
        let ei = self.material.youngs_modulus * self.section_second_moment();
        match self.flap_spring_rule {
            FlapSpringRule::Eq5 => self.eq5_spring(),
            FlapSpringRule::TipDeflection => {
                let l = self.blade_length;
                let mut x = 0.0;
                let mut sum = 0.0;
                for (k, f) in self.segment_fractions().iter().enumerate() {
                    if k > 0 {
                        sum += (l - x) * (l - x);
                    }
                    x += f * l;
                }
                3.0 * ei * sum / l.powi(3)
            }
            FlapSpringRule::FirstFrequency => {
                let eq5 = Self {
                    flap_spring_rule: FlapSpringRule::Eq5,
                    ..self.clone()
                };
                // The frequency comes from the undamped (M, K) problem, so the damper's value
                // does not enter it.
                let spring = SpringDamper {
                    stiffness: eq5.eq5_spring(),
                    damping: 0.0,
                    rest_angle: 0.0,
                };
                let discrete = ClampedBlade::new(&eq5, spring)
                    .expect("a validated blade has a flap model")
                    .modes(0.0)
                    .first()
                    .map(|m| m.0.frequency)
                    .unwrap_or(f64::NAN);
                self.eq5_spring() * (self.continuous_flap_frequency() / discrete).powi(2)
            }
        }
    }

    /// The flap hinge damper c_n (N m s/rad): the override, or the rule.
    pub fn hinge_damper(&self) -> f64 {
        self.hinge_damping
            .unwrap_or_else(|| match self.flap_damper_rule {
                FlapDamperRule::Paper => PAPER_FLAP_DAMPER,
                FlapDamperRule::Eq6 => flap_damper(
                    self.material.damping_ratio,
                    self.hinge_spring(),
                    self.continuous_flap_frequency(),
                ),
            })
    }

    /// The spring-damper of every flap hinge.
    pub fn hinge_spring_damper(&self) -> SpringDamper {
        SpringDamper {
            stiffness: self.hinge_spring(),
            damping: self.hinge_damper(),
            rest_angle: 0.0,
        }
    }
}

/// The flap modes of the clamped blade at hub speed `omega` (rad/s), lowest first, with the
/// vehicle's hinge springs and dampers (the `clamped` module has the method).
pub fn flap_modes(vehicle: &VehicleParams, omega: f64) -> Result<Vec<FlapMode>> {
    Ok(ClampedBlade::new(vehicle, vehicle.hinge_spring_damper())?
        .modes(omega)
        .into_iter()
        .map(|(m, _)| m)
        .collect())
}

/// The clamped blade's flap dynamics at hub speed `omega` (rad/s), linearised about β = 0, with
/// the parts split as ROS2 splits them ([`crate::integrate::stability`]): the hinge springs and
/// dampers (ROS2's J) and the rest of the stiffness, the rotor's centrifugal stiffening (its
/// explicit part). The velocity terms of the flap equations beyond the dampers (Coriolis) vanish
/// at β = 0, so the dampers are all of C.
pub fn flap_dynamics(vehicle: &VehicleParams, omega: f64) -> Result<SecondOrder> {
    let hinge = vehicle.hinge_spring_damper();
    let (mass, k, _) = ClampedBlade::new(vehicle, hinge)?.linearised(omega);
    let n = mass.nrows();
    let k_implicit = DMatrix::identity(n, n) * hinge.stiffness;
    Ok(SecondOrder {
        damping: DMatrix::identity(n, n) * hinge.damping,
        k_explicit: k - &k_implicit,
        k_implicit,
        mass,
    })
}

/// One flap mode of the clamped blade with its shape: the flap deflection at the end of the
/// fixed root part and of every hinged segment, for small angles (each segment rigid and
/// straight, its slope the sum of the hinge angles inboard of it), scaled to +1 at the tip.
#[derive(Clone, Debug, PartialEq)]
pub struct FlapModeShape {
    /// Frequency and damping ratio.
    pub mode: FlapMode,
    /// Span stations from the hub axis (m): the root part's end, then each segment's end.
    pub station: Vec<f64>,
    /// Deflection at each station, tip = 1.
    pub deflection: Vec<f64>,
}

/// The flap modes of the clamped blade at hub speed `omega` (rad/s), lowest first, with their
/// shapes (for comparison with the cantilever's, [`cantilever_mode_shape`]).
pub fn flap_mode_shapes(vehicle: &VehicleParams, omega: f64) -> Result<Vec<FlapModeShape>> {
    let fractions = vehicle.segment_fractions();
    let l = vehicle.blade_length;
    let root = vehicle.blade_root_radius + fractions[0] * l;
    Ok(ClampedBlade::new(vehicle, vehicle.hinge_spring_damper())?
        .modes(omega)
        .into_iter()
        .map(|(mode, phi)| {
            let mut station = vec![root];
            let mut deflection = vec![0.0];
            let (mut slope, mut w) = (0.0, 0.0);
            for (beta, f) in phi.iter().zip(&fractions[1..]) {
                slope += beta;
                w += slope * f * l;
                station.push(station.last().copied().unwrap_or(root) + f * l);
                deflection.push(w);
            }
            let tip = w;
            for d in &mut deflection {
                *d /= tip;
            }
            FlapModeShape {
                mode,
                station,
                deflection,
            }
        })
        .collect())
}

/// The Euler-Bernoulli cantilever's mode shape for the root `beta_l` = βₙL of
/// `cos βL cosh βL = −1`, at span fractions `x` (0 at the clamp, 1 at the tip), scaled to +1 at
/// the tip: `φ(ξ) = cosh βLξ − cos βLξ − σ (sinh βLξ − sin βLξ)`,
/// `σ = (cosh βL + cos βL) / (sinh βL + sin βL)`.
pub fn cantilever_mode_shape(beta_l: f64, x: &[f64]) -> Vec<f64> {
    let b = beta_l;
    let sigma = (b.cosh() + b.cos()) / (b.sinh() + b.sin());
    let phi = |xi: f64| {
        let z = b * xi;
        z.cosh() - z.cos() - sigma * (z.sinh() - z.sin())
    };
    let tip = phi(1.0);
    x.iter().map(|&xi| phi(xi) / tip).collect()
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
/// and section (docs/physics.md §4).
pub fn compare_with_cantilever(vehicle: &VehicleParams) -> Result<CantileverComparison> {
    let mut blade = ClampedBlade::new(vehicle, vehicle.hinge_spring_damper())?;
    let l = vehicle.blade_length;
    let ei = vehicle.material.youngs_modulus * vehicle.section_second_moment();
    let fractions = vehicle.segment_fractions();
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

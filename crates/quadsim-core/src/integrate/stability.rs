//! Linear stability of the fixed-step integrators on a second-order system, for choosing a step
//! that runs before a run diverges.
//!
//! **Why.** ROS2 is implicit only in the sprung joints' springs and dampers (its J, see
//! [`super::rosenbrock`]); the rest of the flap dynamics, the rotor's centrifugal stiffening of
//! the blades above all (∝ Ω²), is in its explicit part. A bound in radians per step on the
//! fastest lightly damped flap mode (stop 25's rule of thumb, 2.7 rad) holds for one blade
//! material and fails for another: the paper's ABS blade with the eq. (6) dampers diverged at
//! 1e-3 s once its second flap mode passed 2730 rad/s, while the CFRP blade's, at 8700 rad/s,
//! runs at that step, because its stiffness is nearly all hinge spring, which ROS2 treats
//! implicitly. What decides is the split of the stiffness between the two parts, so the step is
//! judged here by the method itself: the amplification matrix of one step on
//!
//! ```text
//! M q̈ + C q̇ + (K_s + K_x) q = 0,     x = (q, q̇),   x' = A x,
//! A_i = [0, 1; −M⁻¹K_s, −M⁻¹C]  (ROS2's J),   A_x = [0, 0; −M⁻¹K_x, 0],   A = A_i + A_x,
//! ```
//!
//! and its spectral radius ρ: a step is stable when ρ ≤ 1. For ROS2 with W = 1 − γhA_i, the
//! stages `W k₁ = A x`, `W k₂ = A (x + c₂h k₁) − 2c₂ k₁` and `x⁺ = x + h (b₁k₁ + b₂k₂)` give
//!
//! ```text
//! R = 1 + h W⁻¹ (b₁ A + b₂ (A + c₂h A W⁻¹A − 2c₂ W⁻¹A)),
//! ```
//!
//! and for RK4 `R = Σ₀⁴ (hA)ᵏ/k!`. This is exact for the linear system, with W refactored at
//! every step, as it is at one step per control period.

use nalgebra::DMatrix;

use super::rosenbrock::{B1, B2, C2, GAMMA};

/// The linear second-order system `M q̈ + C q̇ + (K_s + K_x) q = 0` of a few coordinates, its
/// stiffness split into the part ROS2 treats implicitly (`k_implicit`: the joint springs) and
/// the rest (`k_explicit`: the centrifugal stiffening, for a blade).
#[derive(Clone, Debug)]
pub struct SecondOrder {
    /// Mass matrix.
    pub mass: DMatrix<f64>,
    /// Damping matrix (the joint dampers: implicit in ROS2).
    pub damping: DMatrix<f64>,
    /// Stiffness ROS2 treats implicitly (the joint springs).
    pub k_implicit: DMatrix<f64>,
    /// The rest of the stiffness.
    pub k_explicit: DMatrix<f64>,
}

impl SecondOrder {
    /// The first-order matrices (A_i, A_x) of the module docs; `None` if M is not positive
    /// definite.
    fn first_order(&self) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        let n = self.mass.nrows();
        let chol = self.mass.clone().cholesky()?;
        let block = |lower_left: DMatrix<f64>, lower_right: DMatrix<f64>, identity: bool| {
            let mut a = DMatrix::zeros(2 * n, 2 * n);
            if identity {
                a.view_mut((0, n), (n, n)).fill_with_identity();
            }
            a.view_mut((n, 0), (n, n)).copy_from(&lower_left);
            a.view_mut((n, n), (n, n)).copy_from(&lower_right);
            a
        };
        let implicit = block(
            -chol.solve(&self.k_implicit),
            -chol.solve(&self.damping),
            true,
        );
        let explicit = block(-chol.solve(&self.k_explicit), DMatrix::zeros(n, n), false);
        Some((implicit, explicit))
    }

    /// The spectral radius of one ROS2 step of size `h`; infinite if W is singular or M is not
    /// positive definite.
    pub fn ros2_spectral_radius(&self, h: f64) -> f64 {
        let Some((ai, ax)) = self.first_order() else {
            return f64::INFINITY;
        };
        let a = &ai + &ax;
        let m = a.nrows();
        let w = DMatrix::identity(m, m) - &ai * (GAMMA * h);
        let Some(w_lu) = w.lu().try_inverse() else {
            return f64::INFINITY;
        };
        let wa = &w_lu * &a;
        let stage2 = &a + &a * &wa * (C2 * h) - &wa * (2.0 * C2);
        let r = DMatrix::identity(m, m) + (&w_lu * (&a * B1 + stage2 * B2)) * h;
        spectral_radius(&r)
    }

    /// The spectral radius of one RK4 step of size `h`.
    pub fn rk4_spectral_radius(&self, h: f64) -> f64 {
        let Some((ai, ax)) = self.first_order() else {
            return f64::INFINITY;
        };
        let ha = (&ai + &ax) * h;
        let m = ha.nrows();
        let mut term = DMatrix::identity(m, m);
        let mut r = term.clone();
        for k in 1..=4 {
            term = &term * &ha / k as f64;
            r += &term;
        }
        spectral_radius(&r)
    }
}

/// The largest |eigenvalue| of a real square matrix.
fn spectral_radius(r: &DMatrix<f64>) -> f64 {
    r.complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One degree of freedom: mass 1, `k_s`, `k_x`, `c`.
    fn oscillator(k_s: f64, k_x: f64, c: f64) -> SecondOrder {
        let m = |x: f64| DMatrix::from_element(1, 1, x);
        SecondOrder {
            mass: m(1.0),
            damping: m(c),
            k_implicit: m(k_s),
            k_explicit: m(k_x),
        }
    }

    #[test]
    fn rk4_on_an_undamped_oscillator_is_stable_up_to_its_imaginary_axis_bound() {
        // RK4's stability region meets the imaginary axis at |hλ| = 2√2 (Hairer & Wanner I,
        // §IV.2): just inside it is stable (|R| < 1, RK4 damps there), just outside it is not.
        let w: f64 = 1000.0;
        let o = oscillator(0.0, w * w, 0.0);
        let bound = 2.0 * 2.0_f64.sqrt() / w;
        assert!(o.rk4_spectral_radius(0.999 * bound) <= 1.0);
        assert!(o.rk4_spectral_radius(1.001 * bound) > 1.0);
    }

    #[test]
    fn ros2_with_the_exact_jacobian_is_its_stability_function() {
        // With no explicit stiffness J is the exact Jacobian, and each eigenvalue λ of A steps
        // by R(hλ) = (1 + (1−2γ)z + (γ²−2γ+½)z²) / (1−γz)² (rosenbrock's module docs), whatever
        // c₂: an independent form of the same step.
        let r = |z: nalgebra::Complex<f64>| {
            let one = nalgebra::Complex::new(1.0, 0.0);
            (one + z * (1.0 - 2.0 * GAMMA) + z * z * (GAMMA * GAMMA - 2.0 * GAMMA + 0.5))
                / ((one - z * GAMMA) * (one - z * GAMMA))
        };
        for (k, c) in [(1e6, 10.0), (1e6, 0.0), (4e4, 1e3)] {
            let o = oscillator(k, 0.0, c);
            let (ai, _) = o.first_order().unwrap();
            for h in [1e-4, 1e-3, 1e-2] {
                let expected = ai
                    .complex_eigenvalues()
                    .iter()
                    .map(|l| r(l * h).norm())
                    .fold(0.0, f64::max);
                let rho = o.ros2_spectral_radius(h);
                assert!(
                    (rho - expected).abs() < 1e-12,
                    "k {k} c {c} h {h}: {rho} vs {expected}"
                );
            }
        }
        // L-stable: a step far beyond the mode's period damps it almost entirely.
        assert!(oscillator(1e6, 0.0, 10.0).ros2_spectral_radius(10.0) < 1e-3);
    }

    #[test]
    fn ros2_with_explicit_stiffness_has_a_stability_bound() {
        // The same mode (ω = 1000 rad/s, ζ = 0.05) with its stiffness in J is stable at any
        // step; with three quarters of it explicit it is not, above some step.
        let (w, zeta) = (1000.0_f64, 0.05);
        let implicit = oscillator(w * w, 0.0, 2.0 * zeta * w);
        let split = oscillator(0.25 * w * w, 0.75 * w * w, 2.0 * zeta * w);
        for theta in [0.5, 1.0, 2.0, 4.0, 8.0] {
            assert!(implicit.ros2_spectral_radius(theta / w) <= 1.0, "{theta}");
        }
        assert!(split.ros2_spectral_radius(0.1 / w) <= 1.0);
        assert!(split.ros2_spectral_radius(8.0 / w) > 1.0);
    }
}

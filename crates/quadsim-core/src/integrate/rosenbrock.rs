//! ROS2, a linearly implicit (Rosenbrock-W) method that is stable under stiff joint
//! spring-dampers, in the same Runge-Kutta–Munthe-Kaas form as the explicit methods.
//!
//! **Why.** The paper's flap damper makes the second flap mode of the elastic blade overdamped,
//! with a real eigenvalue near −2.5·10⁴ /s. Explicit RK4 is then bound to dt ≈ 1e-4 s by stability,
//! while the motion of interest is below 1 kHz. Treating the hinge springs and dampers implicitly
//! removes that bound; the rest of the dynamics (rotor spin, aerodynamics, the rigid body) stays
//! explicit.
//!
//! **Method.** The two-stage Rosenbrock-W methods of order 2 (Hairer & Wanner, *Solving ODEs
//! II*, §IV.7; Verwer, Spee, Blom & Hundsdorfer, SIAM J. Sci. Comput. 20, 1999), for `x' = F(x)`
//! with x the tangent coordinates Θ and the velocities v, W = I − γhJ and a node c₂:
//!
//! ```text
//! W k₁ = F(xₙ)
//! W k₂ = F(xₙ + c₂ h k₁) − 2c₂ k₁
//! xₙ₊₁ = xₙ + h (b₁ k₁ + b₂ k₂),      b₂ = 1/(2c₂),  b₁ = 2 − b₂,  γ = 1 − 1/√2
//! ```
//!
//! In Hairer & Wanner's form (`W K₂ = h F(xₙ + α₂₁ K₁) + γ₂₁ hJ K₁`, `xₙ₊₁ = xₙ + β₁K₁ + β₂K₂`)
//! the W-method order-2 conditions, which hold for *any* matrix J, are β₁ + β₂ = 1, β₂ α₂₁ = ½
//! and β₂ γ₂₁ = −γ; eliminating `hJ K₁ = (K₁ − hF(xₙ))/γ` and writing `K₂ = h k₂ + 2c₂ h k₁`
//! (c₂ = α₂₁) gives the lines above, with no product with J. Verwer et al.'s ROS2 is c₂ = 1.
//! With J the exact Jacobian of a linear problem the step is
//! `R(z) = (1 + (1−2γ)z + (γ²−2γ+½)z²) / (1−γz)²` whatever c₂ (expanding the stages, c₂
//! cancels): both roots γ = 1 ± 1/√2 of γ²−2γ+½ = 0 make it L-stable (R(∞) = 0), and γ ≥ ¼
//! makes it A-stable. So c₂ and γ trade accuracy only, and quadsim chose both by the accuracy
//! study of docs/performance.md:
//!
//! - γ = 1 − 1/√2, the smaller root (Verwer et al. take the larger for positivity in PDE work):
//!   on the paper's 1 m X case at dt = 1e-3 s the error of the torque-oscillation metric falls
//!   from 17 % to 1.2 %;
//! - **c₂ = ½** (b₁ = b₂ = 1): against c₂ = 1 at dt = 1e-3 s it cuts the helix's oscillation
//!   error from 2.8 % to 0.8 % and its largest position error from 2.9e-4 m to 7.2e-5 m, with
//!   the other cases within the same bounds, which lets the default step be one control period.
//!   With no sprung joint (rigid blades) W = I and the method is the explicit midpoint rule.
//!
//! quadsim takes J as the Jacobian of the joint
//! spring-dampers alone, with the mass matrix frozen at the step's start:
//! `∂Θ̇ₕ/∂vₕ = 1`, `∂v̇/∂Θₕ = −M⁻¹ kₕ eₕ`, `∂v̇/∂vₕ = −M⁻¹ cₕ eₕ` for every sprung joint h (the flap
//! hinges). Eliminating Θ from `W [dΘ; dv] = [rΘ; rv]` leaves one symmetric positive-definite
//! system per solve,
//!
//! ```text
//! (M + γh C + γ²h² K) dv = M rv − γh K rΘ,      dΘ = rΘ + γh P dv
//! ```
//!
//! (K, C diagonal on the sprung joints, P the selector of their coordinates). Written as
//! `dv = rv − (M + A)⁻¹ (A rv + γh K rΘ)` with `A = γh C + γ²h² K`, it needs no product with M:
//! `M + A` is the mass matrix with a diagonal armature on the sprung joints, which the
//! articulated-body algorithm factors and solves in O(n)
//! ([`crate::multibody::dynamics::factor_articulated`]) without forming M. (The first version
//! formed M by CRBA and factored `M + A` densely: O(n³), and 15 % of the elastic run.) Since any
//! W keeps the order, the factors are made once per call of [`super::Integrator::advance_to`]
//! (one control interval: the mass matrix changes little over a millisecond) and again only if
//! the step changes; a step then costs two evaluations of the dynamics and two articulated
//! solves, and allocates nothing.
//!
//! The configuration is updated as `q₀ ⊕ Θ` exactly as in the explicit methods
//! ([`super::integrate_configuration`]), so the attitude stays on SO(3).

use nalgebra::DVector;

use super::{integrate_configuration, tangent_rate, Dynamics};
use crate::multibody::data::Data;
use crate::multibody::dynamics::{
    factor_articulated, factor_articulated_placed, forward_kinematics, solve_articulated,
};
use crate::multibody::model::Model;

/// ROS2's γ = 1 − 1/√2 (L-stable, the smaller error constant of the two roots).
pub(super) const GAMMA: f64 = 1.0 - std::f64::consts::FRAC_1_SQRT_2;

/// The second stage's node c₂ (½: the accuracy study's choice, see the module docs).
pub(super) const C2: f64 = 0.5;

/// The weights b₂ = 1/(2c₂) and b₁ = 2 − b₂ (order 2 for any J with the stage's −2c₂ k₁).
pub(super) const B2: f64 = 1.0 / (2.0 * C2);
pub(super) const B1: f64 = 2.0 - B2;

/// ROS2's scratch, allocated once per run.
pub(super) struct Ros2 {
    /// Sprung joints: (velocity index, stiffness, damping).
    springs: Vec<(usize, f64, f64)>,
    /// The articulated factors of `M + A` (in its ABA scratch).
    data: Data,
    /// `A = γh C + γ²h² K` on the sprung joints' velocity coordinates, zero elsewhere.
    armature: DVector<f64>,
    /// The step the factors are made for; NaN when they must be remade.
    w_step: f64,
    k1_theta: DVector<f64>,
    k1_v: DVector<f64>,
    k2_theta: DVector<f64>,
    k2_v: DVector<f64>,
    theta: DVector<f64>,
    q_stage: DVector<f64>,
    v_stage: DVector<f64>,
    rhs: DVector<f64>,
}

/// The first-order states of one ROS2 step and their scratch: explicit stages (W = I on them),
/// `k₁ = g(xₙ)`, `k₂ = g(xₙ + c₂h k₁) − 2c₂ k₁`, `zₙ₊₁ = zₙ + h (b₁ k₁ + b₂ k₂)` (the explicit
/// midpoint rule for z). All of length 0 without such states.
pub(super) struct AuxStages<'s> {
    pub(super) z: &'s DVector<f64>,
    pub(super) k1: &'s mut DVector<f64>,
    pub(super) k2: &'s mut DVector<f64>,
    pub(super) stage: &'s mut DVector<f64>,
    pub(super) new: &'s mut DVector<f64>,
}

/// Why a ROS2 step could not be taken.
pub(super) struct NotPositiveDefinite;

impl Ros2 {
    pub(super) fn new(model: &Model) -> Self {
        let nv = model.nv;
        let springs = model
            .coordinates
            .springs
            .iter()
            .map(|j| (j.idx_v, j.spring.stiffness, j.spring.damping))
            .collect();
        let z = || DVector::zeros(nv);
        Self {
            springs,
            data: Data::new(model),
            armature: z(),
            w_step: f64::NAN,
            k1_theta: z(),
            k1_v: z(),
            k2_theta: z(),
            k2_v: z(),
            theta: z(),
            q_stage: DVector::zeros(model.nq),
            v_stage: z(),
            rhs: z(),
        }
    }

    /// Marks the iteration matrix for refactoring at the next step (at a new control interval).
    pub(super) fn refresh(&mut self) {
        self.w_step = f64::NAN;
    }

    /// One step of size `h` from `(q, v)` into `(q_new, v_new)`; returns the number of
    /// dynamics evaluations (2).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn step(
        &mut self,
        model: &Model,
        dynamics: &mut impl Dynamics,
        t: f64,
        q: &DVector<f64>,
        v: &DVector<f64>,
        h: f64,
        q_new: &mut DVector<f64>,
        v_new: &mut DVector<f64>,
        aux: AuxStages<'_>,
    ) -> Result<u64, NotPositiveDefinite> {
        let with_aux = !aux.z.is_empty();
        // A step that differs from the factored one only by the rounding of the interval's end
        // keeps W: any W keeps the order, and this one is within 1e-6 of its own.
        // (w_step is NaN when a refresh is due, and NaN compares unequal.)
        let reuse = (h - self.w_step).abs() <= 1e-6 * h;
        // Stage 1: W k₁ = F(xₙ).
        self.theta.fill(0.0);
        tangent_rate(model, q, &self.theta, v, &mut self.k1_theta);
        if with_aux {
            dynamics.set_aux(aux.z);
        }
        dynamics.acceleration(t, q, v, &mut self.k1_v);
        if with_aux {
            dynamics.aux_rate(aux.k1);
            aux.stage.copy_from(aux.z);
            aux.stage.axpy(C2 * h, aux.k1, 1.0);
            dynamics.set_aux(aux.stage);
        }
        // With no sprung joint W = I exactly (J = 0): no mass matrix, no solves.
        if !reuse && !self.springs.is_empty() {
            let gh = GAMMA * h;
            // W at this step's start: M(q) + γh C + (γh)² K on the sprung joints, from the
            // poses stage 1 has just evaluated when the dynamics keep them.
            for &(i, k, c) in &self.springs {
                self.armature[i] = gh * c + gh * gh * k;
            }
            let positive = match dynamics.articulated() {
                Some(placed) => {
                    factor_articulated_placed(model, &mut self.data, placed, &self.armature)
                }
                None => {
                    forward_kinematics(model, &mut self.data, q, v);
                    factor_articulated(model, &mut self.data, &self.armature)
                }
            };
            if !positive {
                return Err(NotPositiveDefinite);
            }
            self.w_step = h;
        }
        // The solves use the γh that W was factored with.
        let gh = GAMMA * self.w_step;
        self.solve(model, gh, Stage::One);
        // Stage 2: W k₂ = F(xₙ + c₂h k₁) − 2c₂ k₁.
        self.theta.copy_from(&self.k1_theta);
        self.theta *= C2 * h;
        self.v_stage.copy_from(v);
        self.v_stage.axpy(C2 * h, &self.k1_v, 1.0);
        integrate_configuration(model, q, &self.theta, &mut self.q_stage);
        dynamics.acceleration(t + C2 * h, &self.q_stage, &self.v_stage, &mut self.k2_v);
        if with_aux {
            dynamics.aux_rate(aux.k2);
            aux.k2.axpy(-2.0 * C2, aux.k1, 1.0);
            aux.new.copy_from(aux.z);
            aux.new.axpy(B1 * h, aux.k1, 1.0);
            aux.new.axpy(B2 * h, aux.k2, 1.0);
        }
        tangent_rate(
            model,
            &self.q_stage,
            &self.theta,
            &self.v_stage,
            &mut self.k2_theta,
        );
        self.k2_theta.axpy(-2.0 * C2, &self.k1_theta, 1.0);
        self.k2_v.axpy(-2.0 * C2, &self.k1_v, 1.0);
        self.solve(model, gh, Stage::Two);
        // xₙ₊₁ = xₙ + h (b₁ k₁ + b₂ k₂).
        self.theta.copy_from(&self.k1_theta);
        self.theta *= B1 * h;
        self.theta.axpy(B2 * h, &self.k2_theta, 1.0);
        v_new.copy_from(v);
        v_new.axpy(B1 * h, &self.k1_v, 1.0);
        v_new.axpy(B2 * h, &self.k2_v, 1.0);
        integrate_configuration(model, q, &self.theta, q_new);
        Ok(2)
    }

    /// Replaces the stage's right-hand side (rΘ, rv) by W⁻¹ (rΘ, rv).
    fn solve(&mut self, model: &Model, gh: f64, stage: Stage) {
        if self.springs.is_empty() {
            return;
        }
        let (r_theta, r_v) = match stage {
            Stage::One => (&mut self.k1_theta, &mut self.k1_v),
            Stage::Two => (&mut self.k2_theta, &mut self.k2_v),
        };
        // (M + A) dv = M rv − γh K rΘ  ⇔  dv = rv − (M + A)⁻¹ (A rv + γh K rΘ).
        self.rhs.fill(0.0);
        let (rhs, armature) = (self.rhs.as_mut_slice(), self.armature.as_slice());
        for &(i, k, _) in &self.springs {
            rhs[i] = armature[i] * r_v[i] + gh * k * r_theta[i];
        }
        solve_articulated(model, &mut self.data, &mut self.rhs);
        *r_v -= &self.rhs;
        let (r_theta, r_v) = (r_theta.as_mut_slice(), r_v.as_slice());
        for &(i, _, _) in &self.springs {
            r_theta[i] += gh * r_v[i];
        }
    }
}

#[derive(Clone, Copy)]
enum Stage {
    One,
    Two,
}

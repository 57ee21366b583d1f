//! The articulated-body algorithm (Featherstone 2008, Table 7.1), O(n) forward dynamics.
//!
//! **Coordinates.** The textbook algorithm works in each body's own axes and must carry every
//! articulated inertia to its parent's axes, a 6×6 congruence per body that costs more than the
//! rest of the algorithm. Here all spatial quantities of a subtree are expressed instead in the
//! axes of its **root body** (the structure, for a vehicle): articulated inertias then
//! accumulate by plain addition, and only the rigid inertias (10 numbers each) are transformed,
//! once per body. Pinocchio makes the same move with world axes (Carpentier et al., "The
//! Pinocchio C++ library", SII 2019); root axes keep its speed without its loss of precision far
//! from the world origin (a vehicle 50 m out would carry m·(50 m)² terms beside blade inertias
//! of 1e-7 kg m²). Spatial algebra is the same in any fixed set of axes, so the equations are
//! unchanged; the bias acceleration is `cᵢ = vᵢ ×ₘ Sᵢ q̇ᵢ` in the common axes (Featherstone
//! eq. 7.31 with Ṡᵢ = vᵢ ×ₘ Sᵢ).
//!
//! RNEA and CRBA stay in body axes, so the ABA-versus-CRBA test compares two different
//! algorithms in two different coordinate systems.

use nalgebra::{Vector3, Vector6};

use super::{remove_gravity, world_acceleration, write6};
use crate::math::spatial::{add_rank1_downdate, mat6_mul_vec6, Force, Motion};
use crate::multibody::data::Data;
use crate::multibody::model::{JointType, Model};

/// Forward dynamics: fills [`Data::qdd`] and [`Data::acc`] from the state set by
/// [`super::forward_kinematics`], the generalised forces [`Data::tau`] and the external wrenches
/// [`Data::f_ext`].
///
/// Solves `H(q) q̈ = τ + Jᵀ f_ext − C(q, q̇)` without forming H. A free (root) joint takes the
/// 6×6 articulated inertia's Cholesky factorisation (positive definite for positive masses);
/// revolute joints take the scalar `D = sᵀ Iᴬ s`. No heap allocation, and no panic: a
/// non-finite state gives non-finite accelerations.
pub fn aba(model: &Model, data: &mut Data) {
    articulate(model, data, Reuse::No);
}

/// [`aba`] again at the state of the last [`aba`] on `data`, under new [`Data::tau`] and
/// [`Data::f_ext`]: the articulated inertias, their factors and the velocity terms depend on
/// (q, q̇) alone and are taken as that call left them; only the force sweeps are redone, with
/// the same operations in the same order, so the accelerations are the same to the bit as a
/// full [`aba`]'s.
///
/// Why: a run evaluates each control instant's state twice, to measure it under the torques
/// held until then and as the integrator's first stage under the new ones
/// ([`crate::multibody::system::System::evaluate`]); the articulated inertias are most of ABA's
/// cost. The caller guarantees that the kinematics and the last full [`aba`] on `data` were at
/// this state.
pub fn aba_at_same_state(model: &Model, data: &mut Data) {
    articulate(model, data, Reuse::Inertias);
}

/// Whether [`articulate`] recomputes the state-only quantities.
#[derive(Clone, Copy, PartialEq)]
enum Reuse {
    No,
    Inertias,
}

fn articulate(model: &Model, data: &mut Data, reuse: Reuse) {
    let fresh = reuse == Reuse::No;
    // Pass 1: root-axes poses, velocities, bias accelerations, rigid inertias and bias forces.
    for (i, b) in model.bodies.iter().enumerate() {
        if fresh {
            let x = match b.parent {
                Some(p) => data.root_from_body[p].compose(&data.parent_from_body[i]),
                None => crate::math::spatial::Pose::IDENTITY,
            };
            data.root_from_body[i] = x;
            let v = x.act_motion(&data.vel[i]);
            data.vel_root[i] = v;
            data.bias_root[i] = x.act_motion(&data.bias[i]);
            if let JointType::Revolute { axis } = b.joint {
                data.s_root[i] = x.act_motion(&Motion::new(axis.into_inner(), Vector3::zeros()));
            }
            let inertia = b.inertia.transformed(&x);
            data.ia[i] = inertia.to_matrix();
            data.pa_velocity[i] = v.cross_force(&inertia.mul_motion(&v));
        }
        data.pa[i] = data.pa_velocity[i] - data.root_from_body[i].act_force(&data.f_ext[i]);
    }
    // Pass 2: articulated inertias, leaves to root; all in the same axes, so they just add.
    for (i, b) in model.bodies.iter().enumerate().rev() {
        let pa = data.pa[i];
        match b.joint {
            JointType::Revolute { .. } => {
                let s = data.s_root[i].to_vector();
                if fresh {
                    let ia = data.ia[i];
                    let u = mat6_mul_vec6(&ia, &s);
                    let d_inv = 1.0 / s.dot(&u);
                    data.u_col[i] = u;
                    data.d_inv[i] = d_inv;
                    if let Some(p) = b.parent {
                        let c = data.bias_root[i].to_vector();
                        data.ia_bias[i] = mat6_mul_vec6(&ia, &c);
                        data.u_bias[i] = u.dot(&c);
                        // Iᵃ = Iᴬ − U Uᵀ/D, added to the parent without forming Iᵃ: a rank-1
                        // update in place.
                        add_rank1_downdate(&mut data.ia[p], &ia, d_inv, &u);
                    }
                }
                let (u, d_inv) = (data.u_col[i], data.d_inv[i]);
                let u_scalar = data.tau[b.idx_v] - s.dot(&pa.to_vector());
                data.u_scalar[i] = u_scalar;
                if let Some(p) = b.parent {
                    // pᵃ = pᴬ + Iᵃ c + U u/D, with Iᵃ c = Iᴬ c − U (Uᵀc)/D.
                    let pa_a = pa.to_vector()
                        + data.ia_bias[i]
                        + u * ((u_scalar - data.u_bias[i]) * d_inv);
                    data.pa[p] += Force::from_vector(&pa_a);
                }
            }
            JointType::Free => {
                let tau6 = Vector6::from_column_slice(&data.tau.as_slice()[b.idx_v..b.idx_v + 6]);
                if fresh {
                    data.free_factor[i] = data.ia[i].cholesky();
                }
                // Positive definite for positive masses and a finite state; a non-finite state
                // (a run already diverging) is the only way to lose that, and it gets NaN
                // accelerations, which the caller reports as a non-finite state, not a panic.
                data.free_acc[i] = match &data.free_factor[i] {
                    Some(chol) => chol.solve(&(tau6 - pa.to_vector())),
                    None => Vector6::repeat(f64::NAN),
                };
                debug_assert!(
                    b.parent.is_none(),
                    "free joints are roots (checked on compile)"
                );
            }
        }
    }
    // Pass 3: accelerations, root to leaves.
    let a0 = world_acceleration(model);
    for (i, b) in model.bodies.iter().enumerate() {
        let a_prime = match b.parent {
            Some(p) => data.acc_root[p] + data.bias_root[i],
            // A root's axes are its own; the world's fictitious acceleration in them.
            None => data.world_from_body[i].inv_act_motion(&a0),
        };
        let a = match b.joint {
            JointType::Revolute { .. } => {
                let qdd =
                    (data.u_scalar[i] - data.u_col[i].dot(&a_prime.to_vector())) * data.d_inv[i];
                data.qdd[b.idx_v] = qdd;
                a_prime + data.s_root[i] * qdd
            }
            JointType::Free => {
                let a = data.free_acc[i];
                write6(
                    &mut data.qdd.as_mut_slice()[b.idx_v..],
                    &(a - a_prime.to_vector()),
                );
                Motion::from_vector(&a)
            }
        };
        data.acc_root[i] = a;
        data.acc[i] = data.root_from_body[i].inv_act_motion(&a);
    }
    remove_gravity(model, data);
}

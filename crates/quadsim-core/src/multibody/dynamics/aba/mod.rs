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
//! **Lanes.** The bodies of identical sibling subtrees (a vehicle's four rotors) are carried four
//! at a time in the lanes of one value ([`crate::multibody::model::lanes`], [`lanes`]): the
//! per-body steps below are generic over the number type, and each lane takes the scalar
//! path's operations in its order, so the results are the same to the bit. A scalar parent of
//! lanes (the structure) takes their contributions in body order, as the scalar sweep would.
//!
//! RNEA and CRBA stay in body axes, so the ABA-versus-CRBA test compares two different
//! algorithms in two different coordinate systems.

mod lanes;

use nalgebra::{DVector, Vector6};

use super::{kept_joint_motion, world_acceleration, write6};
use crate::math::cholesky6::Cholesky6;
use crate::math::lanes::Real;
use crate::math::spatial::{Force, Motion, Pose, RigidInertia};
use crate::math::sym6::Sym6;
use crate::multibody::data::Data;
use crate::multibody::model::lanes::Backward;
use crate::multibody::model::{JointType, Model};

/// Forward dynamics: fills [`Data::qdd`], and the body accelerations that
/// [`super::body_acceleration`] reads, from the state set by [`super::forward_kinematics`], the
/// generalised forces [`Data::tau`] and the external wrenches [`Data::f_ext`].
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

/// Factors `H(q) + A` in articulated form for [`solve_articulated`], at the kinematics set by
/// [`super::forward_kinematics`] (its poses; the velocities are not read). `armature` has one
/// entry per velocity coordinate: a joint-space inertia added on the diagonal of H (zero for
/// none). Returns false, with `data` partly overwritten, if `H + A` is not positive definite.
///
/// Why: a linearly implicit integrator solves `(H + A) x = b` with A the stiff joint
/// spring-dampers' `γh C + γ²h² K`, for one configuration and many right-hand sides. The
/// articulated-body factorisation is ABA's inertia pass with `A` added to each joint's
/// `D = sᵀ Iᴬ s` (a joint-space inertia such as a motor's rotor, MuJoCo's "armature", enters
/// ABA there), O(n) and exact, where the dense route
/// (CRBA, then Cholesky) is O(n³) and forms H. It overwrites ABA's state-only scratch, so
/// [`aba_at_same_state`] on the same `data` needs a full [`aba`] first.
pub fn factor_articulated(model: &Model, data: &mut Data, armature: &DVector<f64>) -> bool {
    for &i in &model.lanes.scalar {
        place_body(model, data, i);
    }
    lanes::place(model, data);
    articulate_with(model, data, armature)
}

/// [`factor_articulated`] at the configuration of the last [`aba`] (or [`aba_at_same_state`])
/// on `placed`, whose root-axes poses and joint axes are taken instead of being made again
/// from the kinematics: the same factors, to the bit.
///
/// Why: a linearly implicit step factors its matrix at the step's start, the state its first
/// stage has just evaluated; the poses are already in that evaluation's data, and making them
/// again (the kinematics and each body's pose in root axes) was two thirds of the
/// factorisation.
pub fn factor_articulated_placed(
    model: &Model,
    data: &mut Data,
    placed: &Data,
    armature: &DVector<f64>,
) -> bool {
    data.root_from_body.copy_from_slice(&placed.root_from_body);
    data.s_root.copy_from_slice(&placed.s_root);
    for &i in &model.lanes.scalar {
        data.ia[i] = root_axes_inertia(model, data, i).to_sym6();
    }
    lanes::place_from(model, data, placed);
    articulate_with(model, data, armature)
}

/// The articulated inertias and factors of `H + A`, leaves to root, from the rigid inertias
/// placed in [`Data::ia`]; whether every pivot is positive.
fn articulate_with(model: &Model, data: &mut Data, armature: &DVector<f64>) -> bool {
    let mut positive = lanes::articulate(model, data, Some(armature), false);
    for &step in &model.lanes.backward {
        positive &= match step {
            Backward::Hand {
                group,
                lane,
                parent,
            } => {
                lanes::hand_inertia(data, group, lane, parent);
                true
            }
            Backward::Body(i) => articulate_body(model, data, i, Some(armature)),
        };
    }
    positive
}

/// Replaces `rhs` by `(H(q) + A)⁻¹ rhs`, with the factors of the last [`factor_articulated`] on
/// `data`: ABA's force and acceleration sweeps with no velocity, gravity or external wrench,
/// O(n).
pub fn solve_articulated(model: &Model, data: &mut Data, rhs: &mut DVector<f64>) {
    // The laned bodies' forces are in their groups' scratch: the per-body ones are the scalar
    // bodies' alone (clearing all 21 of the vehicle's took a tenth of the solve).
    for &i in &model.lanes.scalar {
        data.pa[i] = Force::ZERO;
    }
    lanes::clear_forces(data);
    sweep_forces(model, data, rhs.as_slice(), Bias::None);
    sweep_accelerations(model, data, rhs.as_mut_slice(), Bias::None);
}

/// Whether the sweeps carry the velocity-product bias and gravity (forward dynamics) or not (a
/// linear solve with the articulated factors).
#[derive(Clone, Copy, PartialEq)]
enum Bias {
    Included,
    None,
}

fn articulate(model: &Model, data: &mut Data, reuse: Reuse) {
    if reuse == Reuse::No {
        // Pass 1: root-axes poses, rigid inertias, velocities, bias accelerations and forces.
        // The velocities by their recursion in the common axes, `vᵢ = v_p + sᵢ q̇ᵢ` and
        // `cᵢ = vᵢ ×ₘ sᵢ q̇ᵢ`, rather than by carrying each body's own-axes velocity and bias
        // over: the same quantities (a root's axes are its own), a scaled axis, a sum and a
        // cross product instead of two spatial transforms per body. The scalar bodies first:
        // none of them hangs from a lane.
        for &i in &model.lanes.scalar {
            let b = &model.bodies[i];
            let inertia = place_body(model, data, i);
            let (v, c, pv) = match (b.parent, b.joint) {
                (Some(p), JointType::Revolute { .. }) => revolute_velocity(
                    &data.vel_root[p],
                    &data.s_root[i],
                    data.joint_rate[i],
                    &inertia,
                ),
                // A root: its velocity is its joint's, `c = v ×ₘ v`.
                _ => {
                    let v = data.vel[i];
                    let c = v.cross_motion(&kept_joint_motion(model, data, i));
                    (v, c, v.cross_force(&inertia.mul_motion(&v)))
                }
            };
            data.vel_root[i] = v;
            data.bias_root[i] = c;
            data.pa_velocity[i] = pv;
        }
        lanes::place_and_move(model, data);
        // Pass 2, its state-only part: articulated inertias, leaves to root, and each revolute
        // joint's `Iᴬ c` and `Uᵀ c` (c its bias acceleration). The lanes first (their subtrees
        // hang from scalar bodies), then the scalar bodies, each taking its laned children's
        // inertias in their turn.
        lanes::articulate(model, data, None, true);
        for &step in &model.lanes.backward {
            let i = match step {
                Backward::Hand {
                    group,
                    lane,
                    parent,
                } => {
                    lanes::hand_inertia(data, group, lane, parent);
                    continue;
                }
                Backward::Body(i) => i,
            };
            let b = &model.bodies[i];
            let child = b.parent.is_some() && matches!(b.joint, JointType::Revolute { .. });
            if child {
                data.ia_bias[i] = data.ia[i].mul_vec(&data.bias_root[i].to_vector());
            }
            // A non-finite state gives NaN factors and NaN accelerations, which the caller
            // reports as a non-finite state, not a panic: no check here.
            articulate_body(model, data, i, None);
            if child {
                data.u_bias[i] = data.u_col[i].dot(&data.bias_root[i].to_vector());
            }
        }
    }
    for &i in &model.lanes.scalar {
        data.pa[i] = bias_force(
            &data.pa_velocity[i],
            &data.root_from_body[i],
            &data.f_ext[i],
        );
    }
    lanes::bias_forces(model, data);
    // Pass 2, the forces; pass 3, the accelerations (moved out of `data` and back: no copy).
    let tau = std::mem::take(&mut data.tau);
    sweep_forces(model, data, tau.as_slice(), Bias::Included);
    data.tau = tau;
    let mut qdd = std::mem::take(&mut data.qdd);
    sweep_accelerations(model, data, qdd.as_mut_slice(), Bias::Included);
    data.qdd = qdd;
    // The bodies' accelerations stay in root axes: turning every one to its own axes was a
    // twentieth of a forward dynamics, and a run reads one body's (the structure's).
}

/// Body `i`'s pose in its root's axes, its joint axis there, and its rigid inertia there as the
/// start of its articulated inertia (parents first). Returns the rigid inertia.
fn place_body(model: &Model, data: &mut Data, i: usize) -> RigidInertia {
    let b = &model.bodies[i];
    let x = match b.parent {
        // A root's child: the root's axes are its own, so its pose there is its pose in its
        // parent (composing with the identity would give the same numbers, but for the sign of
        // an exact zero, at the cost of a 3×3 product per child).
        Some(p) if model.bodies[p].parent.is_none() => data.parent_from_body[i],
        Some(p) => data.root_from_body[p].compose(&data.parent_from_body[i]),
        None => Pose::IDENTITY,
    };
    data.root_from_body[i] = x;
    if let JointType::Revolute { axis, along } = b.joint {
        data.s_root[i] = match along {
            Some(k) => k.in_parent(&x),
            None => x.act_axis(&axis),
        };
    }
    let inertia = root_axes_inertia(model, data, i);
    data.ia[i] = inertia.to_sym6();
    inertia
}

/// Body `i`'s rigid inertia in its root's axes, from its pose there in
/// [`Data::root_from_body`]: a root's own is already in them.
#[inline(always)]
fn root_axes_inertia(model: &Model, data: &Data, i: usize) -> RigidInertia {
    let b = &model.bodies[i];
    match b.parent {
        Some(_) => b.inertia.transformed(&data.root_from_body[i]),
        None => b.inertia,
    }
}

/// A revolute body's velocity `v = v_p + s q̇`, its bias acceleration `c = v ×ₘ s q̇` and its
/// velocity bias force `v ×* I v` (root axes), from its parent's velocity, its joint axis, its
/// rate and its rigid inertia.
#[inline(always)]
fn revolute_velocity<T: Real>(
    v_parent: &Motion<T>,
    s: &Motion<T>,
    rate: T,
    inertia: &RigidInertia<T>,
) -> (Motion<T>, Motion<T>, Force<T>) {
    let vj = *s * rate;
    let v = *v_parent + vj;
    (
        v,
        v.cross_motion(&vj),
        v.cross_force(&inertia.mul_motion(&v)),
    )
}

/// A body's bias force before the sweeps: `v ×* I v` less the external wrench `f` (body axes)
/// turned to root axes by the body's pose there.
#[inline(always)]
fn bias_force<T: Real>(pa_velocity: &Force<T>, x: &Pose<T>, f: &Force<T>) -> Force<T> {
    *pa_velocity - x.act_force(f)
}

/// A revolute joint's pivot against its body's articulated inertia `Iᴬ`: `U = Iᴬ s`, `D = sᵀU`
/// plus the joint's armature, and `1/D`.
#[inline(always)]
fn revolute_pivot<T: Real>(ia: &Sym6<T>, s: &Motion<T>, armature: Option<T>) -> (Vector6<T>, T, T) {
    let s = s.to_vector();
    let u = ia.mul_vec(&s);
    let d = match armature {
        Some(a) => s.dot(&u) + a,
        None => s.dot(&u),
    };
    (u, d, T::one() / d)
}

/// Body `i`'s joint against its articulated inertia (its children done): a revolute joint's
/// `U = Iᴬ s` and `1/D`, `D = sᵀU` plus its armature, and `Iᴬ − U Uᵀ/D` added to its parent's
/// (a rank-1 update in place, without forming it); a free root's Cholesky factor of `Iᴬ` plus
/// its armature. Returns whether the pivot is positive (false for NaN).
fn articulate_body(
    model: &Model,
    data: &mut Data,
    i: usize,
    armature: Option<&DVector<f64>>,
) -> bool {
    let b = &model.bodies[i];
    match b.joint {
        JointType::Revolute { .. } => {
            let (u, d, d_inv) =
                revolute_pivot(&data.ia[i], &data.s_root[i], armature.map(|a| a[b.idx_v]));
            data.u_col[i] = u;
            data.d_inv[i] = d_inv;
            if let Some(p) = b.parent {
                let ia = data.ia[i];
                data.ia[p].add_rank1_downdate(&ia, d_inv, &u);
            }
            d > 0.0
        }
        JointType::Free => {
            let ia = match armature {
                Some(a) => data.ia[i].plus_diagonal(&a.as_slice()[b.idx_v..b.idx_v + 6]),
                None => data.ia[i],
            };
            debug_assert!(
                b.parent.is_none(),
                "free joints are roots (checked on compile)"
            );
            data.free_factor[i] = Cholesky6::new(ia.to_matrix());
            data.free_factor[i].is_some()
        }
    }
}

/// A revolute joint's `u = τ − sᵀ pᴬ` and the articulated bias force it hands its parent,
/// `pᵃ = pᴬ + Iᵃ c + U u/D` (with `Iᵃ c = Iᴬ c − U (Uᵀc)/D`, from `bias` = (Iᴬ c, Uᵀ c)), or
/// `pᴬ + U u/D` with no bias.
#[inline(always)]
fn revolute_force<T: Real>(
    tau: T,
    s: &Motion<T>,
    pa: &Force<T>,
    (u, d_inv): (&Vector6<T>, T),
    bias: Option<(&Vector6<T>, T)>,
) -> (T, Vector6<T>) {
    let u_scalar = tau - s.to_vector().dot(&pa.to_vector());
    let pa_a = match bias {
        Some((ia_bias, u_bias)) => pa.to_vector() + ia_bias + u * ((u_scalar - u_bias) * d_inv),
        None => pa.to_vector() + u * (u_scalar * d_inv),
    };
    (u_scalar, pa_a)
}

/// A revolute joint's acceleration `q̈ = (u − Uᵀa′)/D` and its body's `a = a′ + s q̈`, from its
/// parent's acceleration plus its bias, `a′`.
#[inline(always)]
fn revolute_acceleration<T: Real>(
    a_prime: &Motion<T>,
    u_scalar: T,
    (u, d_inv): (&Vector6<T>, T),
    s: &Motion<T>,
) -> (T, Motion<T>) {
    let a = (u_scalar - u.dot(&a_prime.to_vector())) * d_inv;
    (a, *a_prime + *s * a)
}

/// Pass 2's force sweep, leaves to root: each revolute joint's `u` and articulated bias force
/// ([`revolute_force`]) added to its parent's; a free root's acceleration from its factor.
/// Starts from the bias forces in [`Data::pa`]. The lanes first, then the scalar bodies, each
/// taking its laned children's forces in their turn.
fn sweep_forces(model: &Model, data: &mut Data, tau: &[f64], bias: Bias) {
    lanes::sweep_forces(model, data, tau, bias);
    // The per-body buffers borrowed apart, for the loop to write some while reading others.
    let pa = &mut data.pa;
    let (s_root, u_col, d_inv) = (&data.s_root, &data.u_col, &data.d_inv);
    let (ia_bias, u_bias) = (&data.ia_bias, &data.u_bias);
    let (u_scalars, free_factor) = (&mut data.u_scalar, &data.free_factor);
    let free_acc = &mut data.free_acc;
    for &step in &model.lanes.backward {
        let i = match step {
            Backward::Hand {
                group,
                lane,
                parent,
            } => {
                pa[parent] += Force::from_vector(&data.lanes[group].pa_parent[lane]);
                continue;
            }
            Backward::Body(i) => i,
        };
        let b = &model.bodies[i];
        let pa_i = pa[i];
        match b.joint {
            JointType::Revolute { .. } => {
                let joint_bias = match bias {
                    Bias::Included => Some((&ia_bias[i], u_bias[i])),
                    Bias::None => None,
                };
                let (u_scalar, pa_a) = revolute_force(
                    tau[b.idx_v],
                    &s_root[i],
                    &pa_i,
                    (&u_col[i], d_inv[i]),
                    joint_bias,
                );
                u_scalars[i] = u_scalar;
                if let Some(p) = b.parent {
                    pa[p] += Force::from_vector(&pa_a);
                }
            }
            JointType::Free => {
                let tau6 = Vector6::from_column_slice(&tau[b.idx_v..b.idx_v + 6]);
                // Positive definite for positive masses and a finite state; a non-finite state
                // (a run already diverging) is the only way to lose that, and it gets NaN
                // accelerations, which the caller reports as a non-finite state, not a panic.
                free_acc[i] = match &free_factor[i] {
                    Some(chol) => chol.solve(&(tau6 - pa_i.to_vector())),
                    None => Vector6::repeat(f64::NAN),
                };
            }
        }
    }
}

/// Pass 3, root to leaves: the joint accelerations into `qdd` and the bodies' accelerations
/// (root axes) into [`Data::acc_root`]. The scalar bodies first (none hangs from a lane), then
/// the lanes.
fn sweep_accelerations(model: &Model, data: &mut Data, qdd: &mut [f64], bias: Bias) {
    let a0 = world_acceleration(model);
    // Borrowed apart, as in `sweep_forces`.
    let acc_root = &mut data.acc_root;
    let (bias_root, world_from_body) = (&data.bias_root, &data.world_from_body);
    let (u_scalar, u_col, d_inv) = (&data.u_scalar, &data.u_col, &data.d_inv);
    let (s_root, free_acc) = (&data.s_root, &data.free_acc);
    for &i in &model.lanes.scalar {
        let b = &model.bodies[i];
        let a_prime = match (b.parent, bias) {
            (Some(p), Bias::Included) => acc_root[p] + bias_root[i],
            (Some(p), Bias::None) => acc_root[p],
            // A root's axes are its own; the world's fictitious acceleration in them.
            (None, Bias::Included) => world_from_body[i].inv_act_motion(&a0),
            (None, Bias::None) => Motion::ZERO,
        };
        acc_root[i] = match b.joint {
            JointType::Revolute { .. } => {
                let (a, acc) =
                    revolute_acceleration(&a_prime, u_scalar[i], (&u_col[i], d_inv[i]), &s_root[i]);
                qdd[b.idx_v] = a;
                acc
            }
            JointType::Free => {
                let a = free_acc[i];
                write6(&mut qdd[b.idx_v..], &(a - a_prime.to_vector()));
                Motion::from_vector(&a)
            }
        };
    }
    lanes::sweep_accelerations(model, data, qdd, bias);
}

//! Spatial (6D) algebra in Featherstone's notation, written out in 3×3 blocks.
//!
//! Conventions (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2):
//! - A motion vector is `[ω; v]`: angular velocity, then the linear velocity of the body-fixed
//!   point that coincides with the origin of the coordinate frame it is expressed in.
//! - A force vector is `[n; f]`: moment about that origin, then force.
//! - A [`Pose`] `parent_from_child` maps child coordinates into parent coordinates:
//!   `x_parent = rot · x_child + pos`. `act_*` carries a quantity from child to parent
//!   coordinates, `inv_act_*` from parent to child (Pinocchio's naming).
//!
//! Everything is written with `Vector3`/`Matrix3` rather than generic 6×6 products because the
//! blocks are sparse (a transform is a rotation and a skew matrix); the block forms cost about a
//! third of the dense products and keep the step loop free of heap allocation.

use nalgebra::{Matrix3, Matrix6, Scalar, Unit, UnitQuaternion, Vector3, Vector6};

use super::lanes::{gather, lanes, F64x4, Real, LANES};
use super::sym6::Sym6;
use super::trig::sin_cos;

/// The skew-symmetric matrix `[a]×` with `[a]× b = a × b`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// A spatial motion vector (velocity or acceleration), `[ang; lin]`; `T` is `f64`, or
/// [`crate::math::lanes::F64x4`] for four bodies' at once.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion<T: Scalar = f64> {
    /// Angular part ω (rad/s, or rad/s² for an acceleration).
    pub ang: Vector3<T>,
    /// Linear part: velocity of the point at the frame origin (m/s, or m/s²).
    pub lin: Vector3<T>,
}

/// A spatial force vector (wrench or momentum), `[ang; lin]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force<T: Scalar = f64> {
    /// Moment about the frame origin (N m).
    pub ang: Vector3<T>,
    /// Force (N).
    pub lin: Vector3<T>,
}

impl Motion {
    /// The zero motion.
    pub const ZERO: Motion = Motion {
        ang: Vector3::new(0.0, 0.0, 0.0),
        lin: Vector3::new(0.0, 0.0, 0.0),
    };
}

impl<T: Real> Motion<T> {
    /// Builds a motion from its angular and linear parts.
    #[inline]
    pub fn new(ang: Vector3<T>, lin: Vector3<T>) -> Self {
        Self { ang, lin }
    }

    /// The motion cross product `self ×ₘ m`.
    #[inline]
    pub fn cross_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion {
            ang: self.ang.cross(&m.ang),
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
        }
    }

    /// The force cross product `self ×* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force {
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            lin: self.ang.cross(&f.lin),
        }
    }

    /// The pairing `self · f` (power, in W).
    #[inline]
    pub fn dot(&self, f: &Force<T>) -> T {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }

    /// As a 6-vector `[ang; lin]`.
    #[inline]
    pub fn to_vector(&self) -> Vector6<T> {
        Vector6::new(
            self.ang.x, self.ang.y, self.ang.z, self.lin.x, self.lin.y, self.lin.z,
        )
    }

    /// From a 6-vector `[ang; lin]`.
    #[inline]
    pub fn from_vector(v: &Vector6<T>) -> Self {
        Self {
            ang: Vector3::new(v[0], v[1], v[2]),
            lin: Vector3::new(v[3], v[4], v[5]),
        }
    }
}

impl<T: Real> std::ops::Add for Motion<T> {
    type Output = Motion<T>;
    #[inline]
    fn add(self, o: Motion<T>) -> Motion<T> {
        Motion::new(self.ang + o.ang, self.lin + o.lin)
    }
}

impl<T: Real> std::ops::Sub for Motion<T> {
    type Output = Motion<T>;
    #[inline]
    fn sub(self, o: Motion<T>) -> Motion<T> {
        Motion::new(self.ang - o.ang, self.lin - o.lin)
    }
}

impl<T: Real> std::ops::Mul<T> for Motion<T> {
    type Output = Motion<T>;
    #[inline]
    fn mul(self, s: T) -> Motion<T> {
        Motion::new(self.ang * s, self.lin * s)
    }
}

impl Force {
    /// The zero force.
    pub const ZERO: Force = Force {
        ang: Vector3::new(0.0, 0.0, 0.0),
        lin: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Sets every force of `forces` to zero.
    ///
    /// Why not `forces.fill(Force::ZERO)`: `fill` clones, and the derived `Clone` of a generic
    /// struct copied each zero through the stack, where a 32-byte load of two smaller stores
    /// stalled store forwarding once per body (seven tenths of a bare tree's loads-and-cache
    /// step in the profile). A plain assignment stores the zeros directly.
    #[inline]
    pub fn zero_all(forces: &mut [Force]) {
        for f in forces {
            *f = Force::ZERO;
        }
    }
}

impl<T: Real> Force<T> {
    /// Builds a force from moment and force.
    #[inline]
    pub fn new(ang: Vector3<T>, lin: Vector3<T>) -> Self {
        Self { ang, lin }
    }

    /// The wrench of a force `f` applied at point `r` (both in the same frame).
    #[inline]
    pub fn at_point(f: Vector3<T>, r: &Vector3<T>) -> Self {
        Self {
            ang: r.cross(&f),
            lin: f,
        }
    }

    /// As a 6-vector `[ang; lin]`.
    #[inline]
    pub fn to_vector(&self) -> Vector6<T> {
        Vector6::new(
            self.ang.x, self.ang.y, self.ang.z, self.lin.x, self.lin.y, self.lin.z,
        )
    }

    /// From a 6-vector `[ang; lin]`.
    #[inline]
    pub fn from_vector(v: &Vector6<T>) -> Self {
        Self {
            ang: Vector3::new(v[0], v[1], v[2]),
            lin: Vector3::new(v[3], v[4], v[5]),
        }
    }
}

impl<T: Real> std::ops::Add for Force<T> {
    type Output = Force<T>;
    #[inline]
    fn add(self, o: Force<T>) -> Force<T> {
        Force::new(self.ang + o.ang, self.lin + o.lin)
    }
}

impl<T: Real> std::ops::Mul<T> for Force<T> {
    type Output = Force<T>;
    #[inline]
    fn mul(self, s: T) -> Force<T> {
        Force::new(self.ang * s, self.lin * s)
    }
}

impl<T: Real> std::ops::AddAssign for Force<T> {
    #[inline]
    fn add_assign(&mut self, o: Force<T>) {
        self.ang += o.ang;
        self.lin += o.lin;
    }
}

impl<T: Real> std::ops::Sub for Force<T> {
    type Output = Force<T>;
    #[inline]
    fn sub(self, o: Force<T>) -> Force<T> {
        Force::new(self.ang - o.ang, self.lin - o.lin)
    }
}

impl<T: Real> std::ops::Neg for Force<T> {
    type Output = Force<T>;
    #[inline]
    fn neg(self) -> Force<T> {
        Force::new(-self.ang, -self.lin)
    }
}

/// A rigid transform `parent_from_child`: `x_parent = rot · x_child + pos`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose<T: Scalar = f64> {
    /// Rotation taking child coordinates to parent coordinates.
    pub rot: Matrix3<T>,
    /// Origin of the child frame in parent coordinates (m).
    pub pos: Vector3<T>,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Pose = Pose {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Builds a pose from rotation and translation.
    #[inline]
    pub fn new(rot: Matrix3<f64>, pos: Vector3<f64>) -> Self {
        Self { rot, pos }
    }

    /// A pure translation.
    #[inline]
    pub fn from_translation(pos: Vector3<f64>) -> Self {
        Self {
            rot: Matrix3::identity(),
            pos,
        }
    }

    /// A rotation by `angle` (rad) about the unit `axis`, with no translation.
    #[inline]
    pub fn from_axis_angle(axis: &Unit<Vector3<f64>>, angle: f64) -> Self {
        Self {
            rot: rotation_about(axis, angle),
            pos: Vector3::zeros(),
        }
    }

    /// `self ∘ (rot, 0)`: the pose followed by a pure rotation, as [`Pose::compose`] with a
    /// zero translation without its product by zero (a revolute joint's pose on its frame).
    #[inline]
    pub fn then_rotation(&self, rot: &Matrix3<f64>) -> Pose {
        Pose {
            rot: self.rot * rot,
            pos: self.pos,
        }
    }

    /// The unit-rate motion `[a; 0]` about the axis `a` through this frame's origin (a revolute
    /// joint's motion subspace), expressed in parent coordinates: [`Pose::act_motion`] without
    /// its product of the zero linear part.
    #[inline]
    pub fn act_axis(&self, axis: &Vector3<f64>) -> Motion {
        let ang = self.rot * axis;
        Motion {
            ang,
            lin: self.pos.cross(&ang),
        }
    }

    /// The inverse transform (`child_from_parent`).
    #[inline]
    pub fn inverse(&self) -> Pose {
        let rt = self.rot.transpose();
        Pose {
            rot: rt,
            pos: -(rt * self.pos),
        }
    }

    /// Expresses a child-frame motion in parent coordinates.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let ang = self.rot * m.ang;
        Motion {
            ang,
            lin: self.rot * m.lin + self.pos.cross(&ang),
        }
    }

    /// Expresses a parent-frame force in child coordinates.
    #[inline]
    pub fn inv_act_force(&self, f: &Force) -> Force {
        let rt = self.rot.transpose();
        Force {
            ang: rt * (f.ang - self.pos.cross(&f.lin)),
            lin: rt * f.lin,
        }
    }
}

impl<T: Real> Pose<T> {
    /// `self ∘ other`: if `self` is `a_from_b` and `other` is `b_from_c`, the result is `a_from_c`.
    #[inline]
    pub fn compose(&self, other: &Pose<T>) -> Pose<T> {
        Pose {
            rot: self.rot * other.rot,
            pos: self.rot * other.pos + self.pos,
        }
    }

    /// Expresses a parent-frame motion in child coordinates.
    #[inline]
    pub fn inv_act_motion(&self, m: &Motion<T>) -> Motion<T> {
        let rt = self.rot.transpose();
        Motion {
            ang: rt * m.ang,
            lin: rt * (m.lin - self.pos.cross(&m.ang)),
        }
    }

    /// Maps a point from child to parent coordinates.
    #[inline]
    pub fn transform_point(&self, p: &Vector3<T>) -> Vector3<T> {
        self.rot * p + self.pos
    }

    /// Expresses a child-frame force in parent coordinates.
    #[inline]
    pub fn act_force(&self, f: &Force<T>) -> Force<T> {
        let lin = self.rot * f.lin;
        Force {
            ang: self.rot * f.ang + self.pos.cross(&lin),
            lin,
        }
    }
}

/// Four bodies' poses, motions, forces and inertias as lanes ([`crate::math::lanes`]), and back.
impl Pose<F64x4> {
    /// The poses `p` as lanes.
    #[inline(always)]
    pub fn gather(p: [&Pose; LANES]) -> Self {
        Pose {
            rot: gather(p.map(|x| &x.rot)),
            pos: gather(p.map(|x| &x.pos)),
        }
    }

    /// Each lane.
    #[inline(always)]
    pub fn lanes(&self) -> [Pose; LANES] {
        let (rot, pos) = (lanes(&self.rot), lanes(&self.pos));
        std::array::from_fn(|l| Pose::new(rot[l], pos[l]))
    }
}

impl Motion<F64x4> {
    /// The motions `m` as lanes.
    #[inline(always)]
    pub fn gather(m: [&Motion; LANES]) -> Self {
        Motion::new(gather(m.map(|x| &x.ang)), gather(m.map(|x| &x.lin)))
    }

    /// Each lane.
    #[inline(always)]
    pub fn lanes(&self) -> [Motion; LANES] {
        let (ang, lin) = (lanes(&self.ang), lanes(&self.lin));
        std::array::from_fn(|l| Motion::new(ang[l], lin[l]))
    }
}

impl Force<F64x4> {
    /// The forces `f` as lanes.
    #[inline(always)]
    pub fn gather(f: [&Force; LANES]) -> Self {
        Force::new(gather(f.map(|x| &x.ang)), gather(f.map(|x| &x.lin)))
    }
}

impl RigidInertia<F64x4> {
    /// The inertias `i` as lanes.
    #[inline(always)]
    pub fn gather(i: [&RigidInertia; LANES]) -> Self {
        RigidInertia {
            mass: F64x4::from_fn(|l| i[l].mass),
            com: gather(i.map(|x| &x.com)),
            inertia_com: gather(i.map(|x| &x.inertia_com)),
        }
    }
}

/// Rotation matrix of `angle` (rad) about the unit `axis` (Rodrigues),
/// `R = 1 + s [k]× + (1 − c) [k]×²` with `[k]×² = k kᵀ − 1`, entry by entry.
///
/// Written out rather than as the matrix products (this is every revolute joint's pose in the
/// kinematics, the hot path): the diagonal as `1 − (1 − c)(1 − kᵢ²)`, so that a coordinate
/// axis (the rotors' and flap hinges') gives exactly 1 on its own entry and the same bits as
/// the products elsewhere.
#[inline]
pub fn rotation_about(axis: &Unit<Vector3<f64>>, angle: f64) -> Matrix3<f64> {
    let (s, c) = sin_cos(angle);
    rotation_about_sin_cos(axis, s, c)
}

/// [`rotation_about`] from the angle's sine `s` and cosine `c`, for callers that take the
/// sines of many angles at once ([`crate::math::trig::sin_cos_each`]).
#[inline]
pub fn rotation_about_sin_cos(axis: &Unit<Vector3<f64>>, s: f64, c: f64) -> Matrix3<f64> {
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    let (txy, txz, tyz) = (t * x * y, t * x * z, t * y * z);
    Matrix3::new(
        1.0 - t * (1.0 - x * x),
        txy - s * z,
        txz + s * y,
        txy + s * z,
        1.0 - t * (1.0 - y * y),
        tyz - s * x,
        txz - s * y,
        tyz + s * x,
        1.0 - t * (1.0 - z * z),
    )
}

/// The inertia of one rigid body: mass, centre of mass and rotational inertia about the centre
/// of mass, all in the body's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInertia<T: Scalar = f64> {
    /// Mass (kg).
    pub mass: T,
    /// Centre of mass in body coordinates (m).
    pub com: Vector3<T>,
    /// Inertia tensor about the centre of mass, in body axes (kg m²).
    pub inertia_com: Matrix3<T>,
}

impl RigidInertia {
    /// A body with no mass.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::zeros(),
        }
    }
}

impl<T: Real> RigidInertia<T> {
    /// The spatial momentum `I v` of this body moving with spatial velocity `v`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion<T>) -> Force<T> {
        let lin = (v.lin + v.ang.cross(&self.com)) * self.mass;
        Force {
            ang: self.inertia_com * v.ang + self.com.cross(&lin),
            lin,
        }
    }

    /// The same inertia expressed in the parent frame of `parent_from_child`.
    ///
    /// `R I Rᵀ` with `R I` formed without the products by I's zeros when the body's x axis is
    /// a principal axis (every body the builder makes: blades pitched about their span, hubs
    /// and the structure diagonal): the same numbers as the full product (each skipped term
    /// adds a zero), and a quarter fewer operations in ABA's per-body inertia placement.
    #[inline]
    pub fn transformed(&self, parent_from_child: &Pose<T>) -> RigidInertia<T> {
        let r = parent_from_child.rot;
        let i = &self.inertia_com;
        let zero = T::zero();
        let x_principal =
            i[(0, 1)] == zero && i[(0, 2)] == zero && i[(1, 0)] == zero && i[(2, 0)] == zero;
        let ri = if x_principal {
            let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
            Matrix3::from_columns(&[
                c0 * i[(0, 0)],
                c1 * i[(1, 1)] + c2 * i[(2, 1)],
                c1 * i[(1, 2)] + c2 * i[(2, 2)],
            ])
        } else {
            r * i
        };
        RigidInertia {
            mass: self.mass,
            com: parent_from_child.transform_point(&self.com),
            inertia_com: ri * r.transpose(),
        }
    }

    /// The spatial inertia about the frame origin as a packed symmetric matrix (ABA's start of
    /// each articulated inertia).
    #[inline]
    pub fn to_sym6(&self) -> Sym6<T> {
        // Written out entry by entry: A = I_c − m [c]×², H = m [c]×, M = m 1. This is on the
        // ABA's per-body path, where block copies cost more than the arithmetic.
        let m = self.mass;
        let (x, y, z) = (self.com.x, self.com.y, self.com.z);
        let i = &self.inertia_com;
        let (mx, my, mz) = (m * x, m * y, m * z);
        let a00 = i[(0, 0)] + my * y + mz * z;
        let a11 = i[(1, 1)] + mx * x + mz * z;
        let a22 = i[(2, 2)] + mx * x + my * y;
        let a01 = i[(0, 1)] - mx * y;
        let a02 = i[(0, 2)] - mx * z;
        let a12 = i[(1, 2)] - my * z;
        let o = T::zero();
        #[rustfmt::skip]
        let upper = [
            a00, a01, a02,   o, -mz,  my,
                 a11, a12,  mz,   o, -mx,
                      a22, -my,  mx,   o,
                              m,   o,   o,
                                   m,   o,
                                        m,
        ];
        Sym6::from_upper(upper)
    }
}

impl RigidInertia {
    /// The union of two rigid bodies expressed in the same frame (parallel-axis theorem).
    pub fn combined(&self, other: &RigidInertia) -> RigidInertia {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return RigidInertia::zero();
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |b: &RigidInertia| {
            let d = b.com - com;
            b.inertia_com + b.mass * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
        };
        RigidInertia {
            mass,
            com,
            inertia_com: shift(self) + shift(other),
        }
    }

    /// The 6×6 spatial inertia matrix about the frame origin, ordered `[ang; lin]`.
    pub fn to_matrix(&self) -> Matrix6<f64> {
        self.to_sym6().to_matrix()
    }

    /// Kinetic energy ½ vᵀ I v (J).
    #[inline]
    pub fn kinetic_energy(&self, v: &Motion) -> f64 {
        0.5 * v.dot(&self.mul_motion(v))
    }
}

/// `m · v` for a 6×6 matrix, on the raw column-major storage: nalgebra's generic product costs
/// about twice as much at this size because its loops keep their bounds checks.
#[inline]
pub fn mat6_mul_vec6(m: &Matrix6<f64>, v: &Vector6<f64>) -> Vector6<f64> {
    let a: &[f64; 36] = m.as_slice().try_into().expect("6×6 storage");
    let mut out = [0.0; 6];
    for (c, &vc) in v.iter().enumerate() {
        let col = &a[6 * c..6 * c + 6];
        for r in 0..6 {
            out[r] += col[r] * vc;
        }
    }
    Vector6::from(out)
}

/// Applies a 6×6 inertia-like matrix (motion → force) to a motion.
#[inline]
pub fn mat_mul_motion(m: &Matrix6<f64>, v: &Motion) -> Force {
    Force::from_vector(&mat6_mul_vec6(m, &v.to_vector()))
}

/// Transforms an articulated inertia (motion → force, child coordinates) to parent coordinates:
/// `I_parent = X* I X⁻¹`, done in 3×3 blocks (see the module docs for the block layout).
pub fn transform_inertia_to_parent(parent_from_child: &Pose, ia: &Matrix6<f64>) -> Matrix6<f64> {
    let r = parent_from_child.rot;
    let rt = r.transpose();
    let a: Matrix3<f64> = ia.fixed_view::<3, 3>(0, 0).into_owned();
    let h: Matrix3<f64> = ia.fixed_view::<3, 3>(0, 3).into_owned();
    let m: Matrix3<f64> = ia.fixed_view::<3, 3>(3, 3).into_owned();
    // Rotate the blocks into parent axes.
    let a = r * a * rt;
    let h = r * h * rt;
    let m = r * m * rt;
    // Shift the reference point from the child origin to the parent origin.
    let p = skew(&parent_from_child.pos);
    let hp = h * p;
    let mp = m * p;
    // P Hᵀ = −(H P)ᵀ since Pᵀ = −P.
    let a2 = a - hp - hp.transpose() - p * mp;
    let h2 = h + p * m;
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&a2);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&h2);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&h2.transpose());
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&m);
    out
}

/// The SO(3) exponential as a unit quaternion: rotation by |θ| about θ/|θ|.
#[inline]
pub fn quat_exp(theta: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(*theta)
}

/// The inverse right Jacobian of the SO(3) exponential, applied to a body angular velocity `w`.
///
/// If `R(t) = R₀ exp(Θ(t))` and the body angular velocity is `ω` (`Ṙ = R [ω]×`), then
/// `Θ̇ = J_r⁻¹(Θ) ω = ω + ½ Θ × ω + (1/θ²)(1 − (θ/2) cot(θ/2)) Θ × (Θ × ω)`
/// (Chirikjian, *Stochastic Models, Information Theory and Lie Groups* vol. 2, 2012, §10.2;
/// the body-velocity form of Iserles et al.'s `dexp⁻¹`, Acta Numerica 2000, §2.3).
/// Runge-Kutta–Munthe-Kaas integration needs it to keep its order on the rotation group.
#[inline]
pub fn dexp_inv(theta: &Vector3<f64>, w: &Vector3<f64>) -> Vector3<f64> {
    let t2 = theta.norm_squared();
    let c = theta.cross(w);
    let cc = theta.cross(&c);
    // coefficient (1 - (t/2) cot(t/2)) / t², with its Taylor series near zero.
    let k = if t2 < 1e-8 {
        1.0 / 12.0 + t2 / 720.0
    } else {
        let t = t2.sqrt();
        (1.0 - 0.5 * t / (0.5 * t).tan()) / t2
    };
    w + 0.5 * c + k * cc
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `transformed`'s product without an x-principal inertia's zeros against the full
    /// product: equal to the bit, on random rotations and inertias.
    #[test]
    fn an_x_principal_inertia_transforms_as_the_full_product() {
        let mut rng = crate::math::rng::SplitMix64::new(3);
        for _ in 0..200 {
            let axis = Unit::new_normalize(Vector3::from_fn(|_, _| rng.uniform(-1.0, 1.0)));
            let x = Pose::new(
                rotation_about(&axis, rng.uniform(-3.0, 3.0)),
                Vector3::from_fn(|_, _| rng.uniform(-1.0, 1.0)),
            );
            let yz = rng.uniform(-0.5, 0.5);
            let inertia_com = Matrix3::new(
                rng.uniform(1.0, 2.0),
                0.0,
                0.0,
                0.0,
                rng.uniform(1.0, 2.0),
                yz,
                0.0,
                yz,
                rng.uniform(1.0, 2.0),
            );
            let body = RigidInertia {
                mass: rng.uniform(0.1, 1.0),
                com: Vector3::from_fn(|_, _| rng.uniform(-0.1, 0.1)),
                inertia_com,
            };
            let r = x.rot;
            assert_eq!(
                body.transformed(&x).inertia_com,
                r * inertia_com * r.transpose()
            );
        }
    }

    fn sample_pose() -> Pose {
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        Pose::new(rotation_about(&axis, 0.7), Vector3::new(0.2, -0.1, 0.4))
    }

    #[test]
    fn rotation_about_is_the_axis_angle_rotation_and_exact_on_coordinate_axes() {
        let axes = [
            Vector3::new(0.3, -0.5, 0.8),
            Vector3::new(-0.9, 0.1, 0.2),
            Vector3::x(),
            -Vector3::y(),
            Vector3::z(),
        ];
        for a in axes {
            let axis = Unit::new_normalize(a);
            for angle in [-3.0, -0.4, 0.0, 1e-9, 0.7, 2.5, 40.0] {
                let r = rotation_about(&axis, angle);
                let reference = nalgebra::Rotation3::from_axis_angle(&axis, angle);
                // Both are a few roundings of the same closed form: each entry within a few
                // ulps (ε = 2.2e-16), so the Frobenius norms of 9 entries stay below ~5ε.
                let tol = 1e-15;
                assert!((r - reference.matrix()).norm() < tol, "{a:?} {angle}");
                assert!((r.transpose() * r - Matrix3::identity()).norm() < tol);
                assert!((r * axis.into_inner() - axis.into_inner()).norm() < tol);
            }
        }
        // A coordinate axis: exactly 1 on its own entry, exactly 0 off its plane.
        let r = rotation_about(&Vector3::z_axis(), 2.3);
        assert_eq!(
            (r[(2, 2)], r[(0, 2)], r[(2, 0)], r[(1, 2)], r[(2, 1)]),
            (1.0, 0.0, 0.0, 0.0, 0.0)
        );
        assert_eq!(r[(0, 1)], -(2.3f64.sin()));
    }

    #[test]
    fn motion_and_force_transforms_preserve_power() {
        let x = sample_pose();
        let v = Motion::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(1.0, -2.0, 0.5));
        let f = Force::new(Vector3::new(-0.4, 0.3, 0.9), Vector3::new(2.0, 1.0, -1.0));
        let p_child = v.dot(&f);
        let p_parent = x.act_motion(&v).dot(&x.act_force(&f));
        assert!((p_child - p_parent).abs() < 1e-14);
        let back = x.inv_act_motion(&x.act_motion(&v));
        assert!((back.to_vector() - v.to_vector()).norm() < 1e-14);
        let fb = x.inv_act_force(&x.act_force(&f));
        assert!((fb.to_vector() - f.to_vector()).norm() < 1e-14);
    }

    #[test]
    fn block_inertia_transform_matches_dense_product() {
        let x = sample_pose();
        let body = RigidInertia {
            mass: 0.3,
            com: Vector3::new(0.05, 0.01, -0.02),
            inertia_com: Matrix3::new(2e-3, 1e-4, 0.0, 1e-4, 3e-3, -2e-4, 0.0, -2e-4, 1e-3),
        };
        let blocked = transform_inertia_to_parent(&x, &body.to_matrix());
        let direct = body.transformed(&x).to_matrix();
        assert!((blocked - direct).norm() < 1e-14);
    }

    #[test]
    fn spatial_inertia_matrix_matches_its_momentum_map() {
        let body = RigidInertia {
            mass: 0.3,
            com: Vector3::new(0.05, 0.01, -0.02),
            inertia_com: Matrix3::new(2e-3, 1e-4, 3e-5, 1e-4, 3e-3, -2e-4, 3e-5, -2e-4, 1e-3),
        };
        let v = Motion::new(Vector3::new(0.3, -1.2, 0.7), Vector3::new(0.4, 0.1, -2.0));
        let a = mat_mul_motion(&body.to_matrix(), &v).to_vector();
        let b = body.mul_motion(&v).to_vector();
        assert!((a - b).norm() < 1e-15 * b.norm());
    }

    #[test]
    fn dexp_inv_inverts_the_exponential_differential() {
        // d/dε exp(Θ + ε dexp⁻¹(Θ) w) ≈ exp(Θ) exp(ε w) to first order.
        let theta = Vector3::new(0.4, -0.9, 0.3);
        let w = Vector3::new(0.2, 0.5, -0.7);
        let eps = 1e-6;
        let lhs = quat_exp(&(theta + dexp_inv(&theta, &w) * eps));
        let rhs = quat_exp(&theta) * quat_exp(&(w * eps));
        assert!(lhs.angle_to(&rhs) < 1e-11);
    }
}

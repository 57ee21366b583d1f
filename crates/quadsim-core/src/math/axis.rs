//! Joint axes that are coordinate axes of their joint frame, and the products that skip the
//! axis's zeros.
//!
//! **Why.** Every joint of the vehicles quadsim builds turns about a coordinate axis of its
//! frame: the rotors about z, the flap hinges about −y. A revolute joint's pose
//! `parent_from_joint ∘ R(a, θ)` is then a product with a rotation that has four zeros and a
//! one, and its motion subspace in another frame `X a` is a column of that frame's rotation:
//! taken as general products they were a fifth of the kinematics' and a twentieth of ABA's
//! arithmetic. Pinocchio makes the same move with its typed joints (`JointModelRX`, `RY`, `RZ`
//! beside `JointModelRevoluteUnaligned`); here the axis is classified once, when the model is
//! compiled, and the general products remain for any other axis.
//!
//! The specialised products are the general ones with the terms multiplied by an exact zero or
//! one left out, in the same order, so they give the same numbers (a term `x · 0` adds a zero;
//! only the sign of an entry that is itself zero may differ), which the tests check to the bit.

use nalgebra::{Matrix3, Unit, Vector3};

use super::lanes::Real;
use super::spatial::{rotation_about_sin_cos, Motion, Pose};

/// The coordinate axis `sign · e_index` of a frame, `index` 0, 1 or 2 for x, y, z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoordinateAxis {
    index: usize,
    sign: f64,
}

impl CoordinateAxis {
    /// The coordinate axis that `axis` is exactly (one component ±1, the others zero), if any.
    pub fn of(axis: &Vector3<f64>) -> Option<Self> {
        let index = axis.iter().position(|x| x.abs() == 1.0)?;
        let others_zero = (0..3).all(|k| k == index || axis[k] == 0.0);
        others_zero.then(|| CoordinateAxis {
            index,
            sign: axis[index],
        })
    }

    /// `pose ∘ (R(±e_k, θ), 0)` for θ's sine `s` and cosine `c`: the numbers of
    /// `pose.then_rotation(&rotation_about_sin_cos(axis, s, c))`.
    ///
    /// Generic over the lanes: ABA's lane groups turn four bodies' frames at once, each lane by
    /// the operations of the `f64` product.
    #[inline]
    pub fn then_rotation<T: Real>(&self, pose: &Pose<T>, s: T, c: T) -> Pose<T> {
        let p = &pose.rot;
        // rotation_about_sin_cos's entries on a coordinate axis: the axis's own diagonal entry
        // 1 − t·0 = 1, the other two 1 − t·1 with t = 1 − c, and ±s off the diagonal.
        let one = T::one();
        let cd = one - (one - c);
        let ss = s * T::splat(self.sign);
        let (a, b, e) = (p.column(0), p.column(1), p.column(2));
        let rot = match self.index {
            // R = [1 0 0; 0 cd −ss; 0 ss cd]
            0 => Matrix3::from_columns(&[a.into(), b * cd + e * ss, b * (-ss) + e * cd]),
            // R = [cd 0 ss; 0 1 0; −ss 0 cd]
            1 => Matrix3::from_columns(&[a * cd + e * (-ss), b.into(), a * ss + e * cd]),
            // R = [cd −ss 0; ss cd 0; 0 0 1]
            _ => Matrix3::from_columns(&[a * cd + b * ss, a * (-ss) + b * cd, e.into()]),
        };
        Pose { rot, pos: pose.pos }
    }

    /// The unit motion about this axis through `pose`'s origin, in its parent's coordinates:
    /// the numbers of [`Pose::act_axis`] (a signed column of the rotation).
    #[inline]
    pub fn in_parent<T: Real>(&self, pose: &Pose<T>) -> Motion<T> {
        let ang = pose.rot.column(self.index) * T::splat(self.sign);
        Motion {
            ang,
            lin: pose.pos.cross(&ang),
        }
    }

    /// The axis times `rate` (a joint's angular velocity in its own axes).
    #[inline]
    pub fn times<T: Real>(&self, rate: T) -> Vector3<T> {
        // Each vector made whole in registers: one entry stored at a run-time index into a
        // zeroed vector on the stack, then read back as a vector, stalled store forwarding (a
        // fifth of the body velocities' time in the profile).
        let (r, o) = (T::splat(self.sign) * rate, T::zero());
        match self.index {
            0 => Vector3::new(r, o, o),
            1 => Vector3::new(o, r, o),
            _ => Vector3::new(o, o, r),
        }
    }
}

/// `pose ∘ (R(axis, θ), 0)` for θ's sine `s` and cosine `c`, by the coordinate axis's
/// products where `along` says the axis is one.
#[inline]
pub fn then_revolute(
    pose: &Pose,
    axis: &Unit<Vector3<f64>>,
    along: Option<CoordinateAxis>,
    s: f64,
    c: f64,
) -> Pose {
    match along {
        Some(k) => k.then_rotation(pose, s, c),
        None => pose.then_rotation(&rotation_about_sin_cos(axis, s, c)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::rng::SplitMix64;
    use crate::math::spatial::rotation_about;

    fn axes() -> Vec<Vector3<f64>> {
        let mut v = Vec::new();
        for k in 0..3 {
            for sign in [1.0, -1.0] {
                let mut a = Vector3::zeros();
                a[k] = sign;
                v.push(a);
            }
        }
        v
    }

    #[test]
    fn only_exact_coordinate_axes_are_classified() {
        for a in axes() {
            let k = CoordinateAxis::of(&a).unwrap();
            assert_eq!(k.times(1.0), a);
        }
        assert_eq!(CoordinateAxis::of(&Vector3::new(0.0, 0.6, 0.8)), None);
        assert_eq!(CoordinateAxis::of(&Vector3::new(1e-17, 1.0, 0.0)), None);
    }

    /// The specialised products against the general ones on random frames and angles: equal
    /// to the bit (as `==`, which does not see the sign of a zero).
    #[test]
    fn the_coordinate_axis_products_are_the_general_ones() {
        let mut rng = SplitMix64::new(11);
        for _ in 0..200 {
            let tilt = Unit::new_normalize(Vector3::from_fn(|_, _| rng.uniform(-1.0, 1.0)));
            let pose = Pose::new(
                rotation_about(&tilt, rng.uniform(-3.0, 3.0)),
                Vector3::from_fn(|_, _| rng.uniform(-1.0, 1.0)),
            );
            let theta: f64 = rng.uniform(-7.0, 7.0);
            let (s, c) = theta.sin_cos();
            for a in axes() {
                let axis = Unit::new_unchecked(a);
                let k = CoordinateAxis::of(&a).unwrap();
                let general = pose.then_rotation(&rotation_about_sin_cos(&axis, s, c));
                assert_eq!(k.then_rotation(&pose, s, c), general, "axis {a:?}");
                assert_eq!(then_revolute(&pose, &axis, Some(k), s, c), general);
                assert_eq!(k.in_parent(&pose), pose.act_axis(&a), "axis {a:?}");
                assert_eq!(k.times(theta), a * theta);
            }
        }
    }
}

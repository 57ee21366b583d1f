//! The scalar types the spatial algebra is written over: `f64`, and [`F64x4`], four `f64` lanes
//! that carry four bodies through the same operations at once.
//!
//! **Why.** A vehicle's rotors are identical subtrees: the same joints about the same axes,
//! differing only in their poses, inertias and states. ABA does the same arithmetic on each, one
//! after the other, in dependent chains of scalar operations that leave most of the core's
//! vector width idle. With the four rotors' bodies in the four lanes of one value, each
//! operation is issued once for all four (two SSE2 instructions, or one AVX one), and the chains
//! of the four subtrees run side by side. MuJoCo and Pinocchio do not do this; it is what
//! batched simulators do across environments, applied here within one vehicle.
//!
//! Each lane is computed by exactly the operations the `f64` code applies, in the same order
//! (the algebra is generic over [`Real`], and Rust never fuses or reorders floating-point
//! operations), so a lane gives the same bits as the scalar code on that body. The tests hold
//! the two to that.

use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use nalgebra::{SMatrix, Scalar};
use num_traits::{One, Zero};

/// A real number type for the spatial algebra: `f64`, or [`F64x4`] lanes.
pub trait Real:
    Scalar
    + Copy
    + Zero
    + One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// `x` in every lane.
    fn splat(x: f64) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
}

/// The number of lanes of [`F64x4`].
pub const LANES: usize = 4;

/// Four `f64` lanes, operated on lane by lane: one AVX register where the build targets AVX,
/// two SSE2 registers otherwise (the `wide` crate's `f64x4`, already in the tree through
/// nalgebra's `simba`). A value of one vector type rather than an array lets the compiler keep
/// the lanes of a matrix of them in registers.
#[derive(Clone, Copy, Debug)]
pub struct F64x4(wide::f64x4);

impl F64x4 {
    /// The lanes as an array.
    #[inline(always)]
    pub fn to_array(self) -> [f64; LANES] {
        self.0.to_array()
    }

    /// Whether every lane is positive (false for a NaN lane).
    #[inline(always)]
    pub fn all_positive(self) -> bool {
        self.to_array().iter().all(|&x| x > 0.0)
    }

    /// The lanes `f(0) … f(3)`.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        F64x4(wide::f64x4::new(std::array::from_fn(f)))
    }
}

/// Lane by lane, as `[f64; 4]`'s `==`.
impl PartialEq for F64x4 {
    #[inline(always)]
    fn eq(&self, o: &F64x4) -> bool {
        self.to_array() == o.to_array()
    }
}

impl Real for F64x4 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x4(wide::f64x4::splat(x))
    }
}

macro_rules! lanewise {
    ($op:ident, $f:ident, $assign:ident, $fa:ident) => {
        impl $op for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $f(self, o: F64x4) -> F64x4 {
                F64x4($op::$f(self.0, o.0))
            }
        }
        impl $assign for F64x4 {
            #[inline(always)]
            fn $fa(&mut self, o: F64x4) {
                self.0 = $op::$f(self.0, o.0);
            }
        }
    };
}

lanewise!(Add, add, AddAssign, add_assign);
lanewise!(Sub, sub, SubAssign, sub_assign);
lanewise!(Mul, mul, MulAssign, mul_assign);
lanewise!(Div, div, DivAssign, div_assign);

/// `x · (−1)` in each lane: the sign flipped exactly, zeros included, as `f64`'s `−x`. wide's own
/// negation is `0 − x`, which gives +0 for +0 where `−(+0)` is −0.
impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        F64x4(self.0 * wide::f64x4::splat(-1.0))
    }
}

impl Zero for F64x4 {
    #[inline(always)]
    fn zero() -> Self {
        F64x4::splat(0.0)
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.to_array().iter().all(|x| *x == 0.0)
    }
}

impl One for F64x4 {
    #[inline(always)]
    fn one() -> Self {
        F64x4::splat(1.0)
    }
}

/// Four matrices as the lanes of one.
#[inline(always)]
pub fn gather<const R: usize, const C: usize>(
    m: [&SMatrix<f64, R, C>; LANES],
) -> SMatrix<F64x4, R, C> {
    SMatrix::from_fn(|r, c| F64x4::from_fn(|l| m[l][(r, c)]))
}

/// Each lane of a matrix of lanes, entry by entry with constant lane indices (a lane taken at
/// a run-time index goes through the stack: a store of all four lanes for each entry read).
#[inline(always)]
pub fn lanes<const R: usize, const C: usize>(
    m: &SMatrix<F64x4, R, C>,
) -> [SMatrix<f64, R, C>; LANES] {
    let mut out = [SMatrix::<f64, R, C>::zeros(); LANES];
    for (k, e) in m.iter().enumerate() {
        for (o, x) in out.iter_mut().zip(e.to_array()) {
            o.as_mut_slice()[k] = x;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_are_the_scalar_operations() {
        let a = F64x4::from_fn(|l| [1.5, -2.0, 0.0, -0.0][l]);
        let b = F64x4::from_fn(|l| [0.1, 7.0, -0.3, 1e-10][l]);
        let (x, y) = (a.to_array(), b.to_array());
        for l in 0..LANES {
            assert_eq!((a + b).to_array()[l], x[l] + y[l]);
            assert_eq!((a - b).to_array()[l], x[l] - y[l]);
            assert_eq!((a * b).to_array()[l], x[l] * y[l]);
            assert_eq!((a / b).to_array()[l], x[l] / y[l]);
            assert_eq!((-a).to_array()[l].to_bits(), (-x[l]).to_bits());
        }
        let mut c = a;
        c += b;
        c -= a;
        c *= b;
        c /= a;
        assert_eq!(c, F64x4::from_fn(|l| (x[l] + y[l] - x[l]) * y[l] / x[l]));
        assert!(F64x4::one().all_positive());
        assert!(!F64x4::from_fn(|l| [1.0, 1.0, f64::NAN, 1.0][l]).all_positive());
        assert!(F64x4::zero().is_zero());
    }
}

//! The sine and cosine of the revolute joints' angles, without libm on the common range.
//!
//! **Why.** Every evaluation of the kinematics takes a sine and cosine per revolute joint (20 for
//! the paper's elastic vehicle, 4 for the rigid one), and libm's `sin_cos` is a call per angle
//! with a branchy argument reduction: 6 % of a rigid simple run. The same method written
//! branch-free runs a loop of angles side by side in the processor's vector lanes
//! ([`sin_cos_each`]).
//!
//! **Method** (fdlibm's, Sun Microsystems 1993, as in glibc's and musl's `sin`/`cos`):
//! - *reduction* to `r = x − k π/2`, `k` the nearest integer to `2x/π`, with π/2 in three parts
//!   (Cody & Waite 1980): the first two hold 33 bits each, so `k · part` is exact for
//!   |k| < 2²⁰ and the reduction is exact to about `k · 8.5e-32`;
//! - *kernels* on |r| ≤ π/4: fdlibm's `__kernel_sin` (degree 13) and `__kernel_cos` (degree 14)
//!   minimax polynomials, errors below an ulp;
//! - *quadrant* from `k mod 4`: (sin, cos) of x is (s, c), (c, −s), (−s, −c) or (−c, s).
//!
//! `k` is rounded with the 1.5·2⁵² shift (`(v + S) − S` is v rounded to the nearest integer for
//! |v| < 2⁵¹), which needs no rounding instruction beyond SSE2. Beyond |x| = [`FAST_LIMIT`]
//! (10⁶ rad, 40 minutes of a rotor at 420 rad/s) the reduction would lose bits, and libm's
//! `sin_cos` is taken instead. The agreement with libm is measured in this module's tests.

/// Up to this |x| (rad) the three-part reduction is exact to far below an ulp of the result.
pub const FAST_LIMIT: f64 = 1.0e6;

/// 1.5·2⁵²: adding and subtracting it rounds a double below 2⁵¹ to the nearest integer.
const ROUND_SHIFT: f64 = 6_755_399_441_055_744.0;
/// 2/π.
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// π/2 = PIO2_1 + PIO2_2 + PIO2_3 (fdlibm's `pio2_1`, `pio2_2`, `pio2_2t`): 33, 33 and 53 bits.
const PIO2_1: f64 = 1.570_796_326_734_125_6e0;
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
const PIO2_3: f64 = 2.022_266_248_795_950_6e-21;

/// sin r on |r| ≤ π/4: `r + r³ (S1 + r² (S2 + … S6 r⁸))` (fdlibm's `__kernel_sin`, y = 0).
#[inline]
fn kernel_sin(r: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_2e-1;
    const S2: f64 = 8.333_333_333_322_49e-3;
    const S3: f64 = -1.984_126_982_985_795e-4;
    const S4: f64 = 2.755_731_370_707_006_8e-6;
    const S5: f64 = -2.505_076_025_340_686_3e-8;
    const S6: f64 = 1.589_690_995_211_55e-10;
    let z = r * r;
    let p = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    r + z * r * (S1 + z * p)
}

/// cos r on |r| ≤ π/4 (fdlibm's `__kernel_cos`, y = 0): `w + ((1 − w) − z/2 + z² C(z))` with
/// `w = 1 − z/2`, which keeps the error below an ulp where z/2 is not small beside 1.
#[inline]
fn kernel_cos(r: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_66e-2;
    const C2: f64 = -1.388_888_888_887_411e-3;
    const C3: f64 = 2.480_158_728_947_673e-5;
    const C4: f64 = -2.755_731_435_139_066_3e-7;
    const C5: f64 = 2.087_572_321_298_175e-9;
    const C6: f64 = -1.135_964_755_778_819_5e-11;
    let z = r * r;
    let c = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * c)
}

/// `(sin x, cos x)` by the reduction and kernels above, for |x| ≤ [`FAST_LIMIT`]; a NaN or
/// infinite x gives NaN.
#[inline]
fn sin_cos_reduced(x: f64) -> (f64, f64) {
    let shifted = x * TWO_OVER_PI + ROUND_SHIFT;
    let k = shifted - ROUND_SHIFT;
    // k mod 4 in the low bits of the shifted sum's significand (two's complement wraps right
    // for negative k).
    let quadrant = shifted.to_bits() & 3;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    let (s, c) = if quadrant & 1 == 1 { (c, -s) } else { (s, c) };
    if quadrant & 2 == 2 {
        (-s, -c)
    } else {
        (s, c)
    }
}

/// `(sin x, cos x)`, within an ulp of libm's (the same bits as [`sin_cos_each`] of one angle).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= FAST_LIMIT {
        sin_cos_reduced(x)
    } else {
        x.sin_cos()
    }
}

/// [`sin_cos`] of each `x[i]` into `s[i]`, `c[i]`, over the shortest of the three slices: the
/// same bits as one call per angle, with the angles side by side in vector lanes (any angle
/// beyond [`FAST_LIMIT`] is redone by libm after the loop).
#[inline]
pub fn sin_cos_each(x: &[f64], s: &mut [f64], c: &mut [f64]) {
    let mut far = false;
    for ((&x, s), c) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
        (*s, *c) = sin_cos_reduced(x);
        far |= x.abs() > FAST_LIMIT;
    }
    if far {
        for ((&x, s), c) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
            if x.abs() > FAST_LIMIT {
                (*s, *c) = x.sin_cos();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::rng::SplitMix64;

    /// The largest difference from libm's sine and cosine over `angles`, in units of 2⁻⁵³ (half
    /// an ulp of 1, the spacing of doubles just below 1).
    fn worst_error(angles: impl Iterator<Item = f64>) -> f64 {
        let mut worst: f64 = 0.0;
        for x in angles {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs().max((c - c0).abs()));
        }
        worst / f64::EPSILON * 2.0
    }

    #[test]
    fn agrees_with_libm_to_an_ulp_of_one_over_the_joints_range() {
        let mut rng = SplitMix64::new(11);
        // Flap angles, rotor angles over a long run, and the fast path's whole range.
        let small = worst_error((0..1_000_000).map(|_| rng.uniform(-1.0, 1.0)));
        let spin = worst_error((0..1_000_000).map(|_| rng.uniform(-3.0e4, 3.0e4)));
        let wide = worst_error((0..1_000_000).map(|_| rng.uniform(-FAST_LIMIT, FAST_LIMIT)));
        // The kernels' own bound is below an ulp of the result, libm's half an ulp.
        for (range, worst) in [("1 rad", small), ("3e4 rad", spin), ("1e6 rad", wide)] {
            assert!(worst <= 2.0, "{range}: worst {worst} half-ulps of 1");
        }
    }

    #[test]
    fn is_exact_at_zero_and_odd_and_even_like_libm() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let mut rng = SplitMix64::new(3);
        for _ in 0..10_000 {
            let x = rng.uniform(-100.0, 100.0);
            let ((s, c), (sn, cn)) = (sin_cos(x), sin_cos(-x));
            assert_eq!((sn, cn), (-s, c), "{x}");
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn a_loop_of_angles_is_the_single_calls_to_the_bit() {
        let mut rng = SplitMix64::new(9);
        // Every quadrant, both sides of the fast limit, at a length that leaves a remainder
        // after any vector width.
        let mut x: Vec<f64> = (0..997).map(|_| rng.uniform(-50.0, 50.0)).collect();
        x[10] = 3.0 * FAST_LIMIT;
        x[11] = -FAST_LIMIT;
        x[12] = f64::NAN;
        let (mut s, mut c) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        sin_cos_each(&x, &mut s, &mut c);
        for i in 0..x.len() {
            let (si, ci) = sin_cos(x[i]);
            assert_eq!(si.to_bits(), s[i].to_bits(), "{}", x[i]);
            assert_eq!(ci.to_bits(), c[i].to_bits(), "{}", x[i]);
        }
    }
}

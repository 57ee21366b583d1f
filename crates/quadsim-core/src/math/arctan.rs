//! The two-argument arctangent of the blade-element incidence, `α_i = atan2(U_P, U_T)` (docs/physics.md,
//! the paper's (12)), without libm.
//!
//! **Why.** The incidence is taken at every Gauss point of every blade element at every
//! integrator stage (96 times per evaluation for the paper's elastic vehicle), and libm's `atan2`
//! was a tenth of a run's instructions: it is correctly rounded, which costs a multi-stage
//! algorithm with slow paths. The incidence needs a few ulps, not correct rounding.
//!
//! **Method.** Cephes' `atan` (S. L. Moshier, *Methods and Programs for Mathematical Functions*,
//! 1989; the same coefficients as Go's `math.Atan`): the argument is reduced to t = n/d, n and d
//! the smaller and the larger of the two magnitudes, in [0, 1], then to [0, 0.66] by
//! `atan t = π/4 + atan((t − 1)/(t + 1))`, where a (4, 5) rational function in t² gives atan to
//! a documented peak relative error of 2.2e-16; the octant and quadrant are restored with π/2 and
//! π split in two parts (`MOREBITS`), so the constants add no rounding of their own. The error
//! against libm is measured in this module's tests (within one ulp of π over every octant).
//!
//! **Branch-free, with one division before the rational function.** The reduced argument above
//! 0.66 is taken as `(n − d)/(n + d)`, which equals `(t − 1)/(t + 1)` without forming t, and
//! n − d is exact there (Sterbenz: d/2 ≤ n ≤ d), so it has one rounding fewer than Cephes' form.
//! Which reduction applies is decided on the magnitudes, `n ≤ 0.66 d`, so only the chosen
//! quotient is divided out (a division is the slowest step of the function; deciding on `n/d`
//! took both). The two tests differ only where `n/d` rounds across 0.66, where either reduction
//! is accurate. The other cases are computed and the right one selected, with no branch, so a
//! loop of arctangents ([`atan2_each`]) runs in the processor's vector lanes; a single call
//! gives the same bits as the loop.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// π/2 − FRAC_PI_2: the part of π/2 a double cannot hold.
const MOREBITS: f64 = 6.123_233_995_736_766e-17;

/// atan t for t in [−0.66, 0.66]: `t + t·t²·P(t²)/Q(t²)`.
#[inline]
fn atan_reduced(t: f64) -> f64 {
    const P: [f64; 5] = [
        -8.750_608_600_031_904e-1,
        -1.615_753_718_733_365e1,
        -7.500_855_792_314_705e1,
        -1.228_866_684_490_136e2,
        -6.485_021_904_942_025e1,
    ];
    const Q: [f64; 5] = [
        2.485_846_490_142_306e1,
        1.650_270_098_316_988e2,
        4.328_810_604_912_903e2,
        4.853_903_996_359_137e2,
        1.945_506_571_482_614e2,
    ];
    let z = t * t;
    let p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
    let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
    t + t * (z * p / q)
}

/// `atan2(y, x)` in (−π, π], the angle of the point (x, y), for finite arguments (0 at the
/// origin, as libm's `atan2(±0, +0)`); a NaN argument gives NaN.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let steep = ay > ax;
    let (num, den) = if steep { (ax, ay) } else { (ay, ax) };
    // num/den is the tan of the angle to the nearer axis, in [0, 1]; at most 0.66 it is the
    // reduced argument itself (0 at the origin, where num = den = 0).
    let near = num <= 0.66 * den;
    let (n, d) = if near {
        (num, den)
    } else {
        (num - den, num + den)
    };
    let reduced = atan_reduced(if d == 0.0 { n } else { n / d });
    let a = if near {
        reduced
    } else {
        FRAC_PI_4 + reduced + 0.5 * MOREBITS
    };
    let a = if steep { (FRAC_PI_2 - a) + MOREBITS } else { a };
    let a = if x.is_sign_negative() {
        (PI - a) + 2.0 * MOREBITS
    } else {
        a
    };
    a.copysign(y)
}

/// [`atan2`] of each pair `(y[i], x[i])` into `out[i]`, over the shortest of the three slices:
/// the same bits as one call per pair, with the pairs side by side in vector lanes.
#[inline]
pub fn atan2_each(y: &[f64], x: &[f64], out: &mut [f64]) {
    for ((out, &y), &x) in out.iter_mut().zip(y).zip(x) {
        *out = atan2(y, x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::rng::SplitMix64;

    /// Error in units of the spacing of doubles near π (4.4e-16): every result lies in [−π, π].
    fn error_in_pi_ulps(y: f64, x: f64) -> f64 {
        (atan2(y, x) - y.atan2(x)).abs() / (PI * f64::EPSILON)
    }

    #[test]
    fn agrees_with_libm_to_one_ulp_of_pi_over_every_octant() {
        let mut rng = SplitMix64::new(17);
        let mut worst: f64 = 0.0;
        for _ in 0..1_000_000 {
            let angle = rng.uniform(-PI, PI);
            let r = 10f64.powf(rng.uniform(-6.0, 3.0));
            worst = worst.max(error_in_pi_ulps(r * angle.sin(), r * angle.cos()));
        }
        // The blade's range: inflow angles within ±0.3 rad of the plane, either flow direction.
        for _ in 0..1_000_000 {
            let u_t = rng.uniform(-200.0, 200.0);
            let u_p = u_t.abs() * rng.uniform(-0.3, 0.3);
            worst = worst.max(error_in_pi_ulps(u_p, u_t));
        }
        assert!(worst <= 1.0, "worst error {worst} ulps of pi");
    }

    #[test]
    fn a_loop_of_arctangents_is_the_single_calls_to_the_bit() {
        // Every octant and both reductions (t on either side of 0.66), zeros of both signs, the
        // axes and NaN, at lengths that leave a remainder after any vector width.
        let mut rng = SplitMix64::new(5);
        let mut y: Vec<f64> = (0..997).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let mut x: Vec<f64> = (0..997).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let special = [0.0, -0.0, 1.0, -1.0, f64::NAN];
        for (k, (&a, &b)) in special
            .iter()
            .flat_map(|a| special.iter().map(move |b| (a, b)))
            .enumerate()
        {
            (y[k], x[k]) = (a, b);
        }
        for n in [0, 1, 3, 4, 5, 16, 997] {
            let mut out = vec![0.0; n];
            atan2_each(&y[..n], &x[..n], &mut out);
            for i in 0..n {
                assert_eq!(
                    out[i].to_bits(),
                    atan2(y[i], x[i]).to_bits(),
                    "atan2({}, {})",
                    y[i],
                    x[i]
                );
            }
        }
    }

    #[test]
    fn small_angles_keep_their_relative_precision() {
        // Near the plane of rotation the angle is small: its error must be relative to it.
        for k in 1..300 {
            let eps = 10f64.powi(-k / 10);
            let (a, b) = (atan2(eps, 1.0), eps.atan2(1.0));
            assert!((a - b).abs() <= 2.0 * f64::EPSILON * b, "{eps}: {a} vs {b}");
        }
    }

    #[test]
    fn axes_origin_and_signed_zeros_are_libms() {
        for (y, x) in [
            (0.0, 1.0),
            (-0.0, 1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 1.0),
            (-1.0, -1.0),
            (0.0, 0.0),
            (-0.0, 0.0),
        ] {
            let (a, b) = (atan2(y, x), f64::atan2(y, x));
            assert!(
                (a - b).abs() <= f64::EPSILON && a.is_sign_negative() == b.is_sign_negative(),
                "atan2({y}, {x}) = {a}, libm {b}"
            );
        }
        assert!(atan2(f64::NAN, 1.0).is_nan() && atan2(1.0, f64::NAN).is_nan());
    }
}

//! Gauss-Legendre quadrature on [0, 1].

/// Nodes and weights of the `n`-point Gauss-Legendre rule mapped to [0, 1] (weights sum to 1).
/// Exact for polynomials of degree 2n − 1. Nodes are the roots of Pₙ found by Newton's method
/// from Tricomi's initial guesses (Abramowitz & Stegun 22.16.6), to machine precision.
pub fn gauss_legendre_unit(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            // P_n(x) and P_n'(x) by the three-term recurrence.
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 {
                1.0
            } else if n == 1 {
                x
            } else {
                p1
            };
            let pm = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (x * pn - pm) / (x * x - 1.0);
            let dx = pn / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out.push((0.5 * (1.0 - x), 0.5 * w));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Which ends of a blade element the integrand vanishes at like a square root, `√(distance)`:
/// Prandtl's loss factor does so at the blade's tip (F_tip) and at its root cut-out (F_root),
/// and BEMT's annulus thrust with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EndGrading {
    /// Neither end: the Gauss-Legendre rule as it is.
    None,
    /// The element's outer end (x = 1).
    Outer,
    /// Its inner end (x = 0).
    Inner,
    /// Both ends.
    Both,
}

/// `rule` (on [0, 1]) after the change of variable that makes `√x`, `√(1 − x)` or both smooth
/// at the ends `grading` names, nodes and weights: `x = 1 − (1 − u)²` (dx = 2(1 − u) du) for
/// the outer end, `x = u²` (2u du) for the inner, `x = 3u² − 2u³` (6u(1 − u) du) for both.
///
/// Why: Gauss-Legendre converges like n^(−3) on an integrand with a square-root end, where it
/// converges exponentially on a smooth one; after the change of variable `√(1 − x)` becomes
/// `1 − u` (and `√x` becomes `u`), smooth in u, and the same n points converge fast again (BEMT's
/// hover speed on the paper's elastic blade at 4 points: 1.9e-3 from its converged value on
/// the plain rule, 4.9e-5 graded; docs/performance.md, "The quadrature"). A polynomial of degree d in x becomes one
/// of degree 2d + 1 (3d + 2 for both ends) in u, so the graded rule is exact to lower degree:
/// it is for the loss ends alone.
pub fn graded(rule: &[(f64, f64)], grading: EndGrading) -> Vec<(f64, f64)> {
    rule.iter()
        .map(|&(u, w)| match grading {
            EndGrading::None => (u, w),
            EndGrading::Outer => (1.0 - (1.0 - u) * (1.0 - u), 2.0 * (1.0 - u) * w),
            EndGrading::Inner => (u * u, 2.0 * u * w),
            EndGrading::Both => (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) * w),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn graded_rules_integrate_square_root_ends_far_better() {
        // ∫₀¹ √(1 − x) dx = 2/3, ∫₀¹ √x dx = 2/3, ∫₀¹ √(x(1 − x)) dx = π/8.
        type Case = (EndGrading, fn(f64) -> f64, f64);
        let cases: [Case; 3] = [
            (EndGrading::Outer, |x| (1.0 - x).sqrt(), 2.0 / 3.0),
            (EndGrading::Inner, |x| x.sqrt(), 2.0 / 3.0),
            (
                EndGrading::Both,
                |x| (x * (1.0 - x)).sqrt(),
                std::f64::consts::PI / 8.0,
            ),
        ];
        for (grading, f, exact) in cases {
            // Both ends' map is a cubic: its integrand needs 4 points before it gains.
            let counts: &[usize] = match grading {
                EndGrading::Both => &[4, 6, 8],
                _ => &[2, 4, 8],
            };
            for &n in counts {
                let rule = gauss_legendre_unit(n);
                let err = |r: &[(f64, f64)]| {
                    (r.iter().map(|&(x, w)| w * f(x)).sum::<f64>() - exact).abs()
                };
                let (plain, smooth) = (err(&rule), err(&graded(&rule, grading)));
                // The substituted integrand is a polynomial in u for the one-ended cases
                // ((1 − u)·(1 − u)·2 and u·u·2: degree 2, exact from n = 2), and smooth for
                // both ends (6u²(1 − u)² √((3 − 2u)(1 + 2u)): 3.5e-5 at 4 points, 1.4e-10 at 8,
                // against 2.4e-3 and 3.4e-4); the plain rule errs by about n^(−3).
                assert!(
                    smooth <= 2e-2 * plain,
                    "{grading:?}, n = {n}: {smooth:e} vs {plain:e}"
                );
                assert!(
                    plain > 1e-4 / (n * n * n) as f64,
                    "{grading:?}, n = {n}: {plain:e}"
                );
            }
        }
        // Weights still sum to the interval's length.
        for grading in [EndGrading::Outer, EndGrading::Inner, EndGrading::Both] {
            let sum: f64 = graded(&gauss_legendre_unit(4), grading)
                .iter()
                .map(|p| p.1)
                .sum();
            assert!((sum - 1.0).abs() < 1e-14, "{grading:?}: {sum}");
        }
    }

    #[test]
    fn rule_integrates_polynomials_of_degree_2n_minus_1_exactly() {
        for n in 1..=8 {
            let rule = gauss_legendre_unit(n);
            for d in 0..(2 * n) {
                let integral: f64 = rule.iter().map(|(x, w)| w * x.powi(d as i32)).sum();
                assert!(
                    (integral - 1.0 / (d as f64 + 1.0)).abs() < 1e-14,
                    "n={n} d={d}"
                );
            }
        }
    }
}

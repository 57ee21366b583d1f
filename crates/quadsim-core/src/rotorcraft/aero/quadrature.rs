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

#[cfg(test)]
mod tests {
    use super::*;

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

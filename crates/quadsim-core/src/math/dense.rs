//! Dense symmetric positive-definite solves in place, for the step loop: nalgebra's
//! decompositions return new matrices, and the stiff integrator factors one matrix per step.

use nalgebra::{DMatrix, DVector};

/// Overwrites the lower triangle of the symmetric positive-definite `a` with its Cholesky factor
/// L (`a = L Lᵀ`); the strict upper triangle is left as it was. Returns false, with `a` partly
/// overwritten, if `a` is not positive definite.
pub fn cholesky_in_place(a: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        // Written so that NaN, too, is "not positive definite".
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place in `b`, with L the lower triangle left by [`cholesky_in_place`].
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut DVector<f64>) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_random_spd_system_to_rounding() {
        let mut rng = crate::math::rng::SplitMix64::new(9);
        let n = 12;
        let g = DMatrix::from_fn(n, n, |_, _| rng.uniform(-1.0, 1.0));
        let a = &g * g.transpose() + DMatrix::identity(n, n);
        let x = DVector::from_fn(n, |_, _| rng.uniform(-1.0, 1.0));
        let mut b = &a * &x;
        let mut l = a.clone();
        assert!(cholesky_in_place(&mut l));
        cholesky_solve_in_place(&l, &mut b);
        assert!((b - x).amax() < 1e-12);
    }

    #[test]
    fn refuses_an_indefinite_matrix() {
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(!cholesky_in_place(&mut a));
    }
}

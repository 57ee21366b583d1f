//! Dense symmetric positive-definite solves in place, for the step loop: nalgebra's
//! decompositions return new matrices, and the stiff integrator factors one matrix per step.

use nalgebra::{DMatrix, DVector};

/// Overwrites the lower triangle of the symmetric positive-definite `a` with its Cholesky factor
/// L (`a = L Lᵀ`); the strict upper triangle is left as it was. Returns false, with `a` partly
/// overwritten, if `a` is not positive definite.
///
/// By columns ("right-looking"): once column k of L is known, its outer product is subtracted
/// from the columns to its right. nalgebra stores by columns, so every update runs down a
/// contiguous column, and updates of different entries do not wait on each other. Each entry
/// still takes its subtractions in the order k = 0, 1, ..., as in the row-by-row textbook form,
/// so the factor is the same to the bit.
pub fn cholesky_in_place(a: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
    let m = a.as_mut_slice();
    for k in 0..n {
        let (left, right) = m.split_at_mut((k + 1) * n);
        let col_k = &mut left[k * n..];
        let d = col_k[k];
        // Written so that NaN, too, is "not positive definite".
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        col_k[k] = d;
        for l in &mut col_k[k + 1..] {
            *l /= d;
        }
        for j in k + 1..n {
            let col_j = &mut right[(j - k - 1) * n..(j - k) * n];
            let ljk = col_k[j];
            for (aij, &lik) in col_j[j..].iter_mut().zip(&col_k[j..]) {
                *aij -= lik * ljk;
            }
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place in `b`, with L the lower triangle left by [`cholesky_in_place`].
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut DVector<f64>) {
    let n = l.nrows();
    let m = l.as_slice();
    let b = b.as_mut_slice();
    // L y = b, by columns: once y_i is known, y_i L[k, i] is subtracted from every later b_k
    // (column i of the lower triangle, contiguous). Each b_k still takes its subtractions in
    // the order i = 0, 1, ..., as the row-by-row form does, so the bits are the same; but the
    // updates of different k are independent, where the row form chains every sum to the last.
    for i in 0..n {
        let col = &m[i * n..i * n + n];
        let y = b[i] / col[i];
        b[i] = y;
        for (bk, &l) in b[i + 1..].iter_mut().zip(&col[i + 1..]) {
            *bk -= l * y;
        }
    }
    // Lᵀ x = y, row by row: row i of Lᵀ is column i of the lower triangle (contiguous); the
    // sums run in the textbook order.
    for i in (0..n).rev() {
        let col = &m[i * n..i * n + n];
        let s = col[i + 1..]
            .iter()
            .zip(&b[i + 1..])
            .fold(b[i], |s, (&l, &x)| s - l * x);
        b[i] = s / col[i];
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

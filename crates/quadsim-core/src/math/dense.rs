//! Dense symmetric positive-definite solves in place, for the step loop: nalgebra's
//! decompositions return new matrices, and the stiff integrator factors one matrix per step.

use nalgebra::{DMatrix, DVector};

/// Overwrites `a`, symmetric positive definite, with its Cholesky factor L (`a = L Lᵀ`) in the
/// lower triangle and Lᵀ in the upper. Returns false, with `a` partly overwritten, if `a` is not
/// positive definite.
///
/// Why both triangles: nalgebra stores by columns, and the factorisation and the forward solve
/// read *rows* of L; a row of L is a column of Lᵀ, contiguous in memory. Every sum runs in the
/// textbook order (k ascending), so the factor is the same to the bit as the row-by-row form.
pub fn cholesky_in_place(a: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
    let m = a.as_mut_slice();
    for j in 0..n {
        // Column j of the upper triangle holds row j of L (entries 0..j, already final).
        let rest = &mut m[j * n..];
        let col_j = &mut rest[..n];
        let d = col_j[..j].iter().fold(col_j[j], |d, &l| d - l * l);
        // Written so that NaN, too, is "not positive definite".
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        col_j[j] = d;
        // Rows i > j of L, each from a[i, j] (lower triangle, still the input's) and rows i and
        // j of L; written to both triangles.
        for i in j + 1..n {
            let col_i = &rest[(i - j) * n..(i - j) * n + j];
            let s = col_i
                .iter()
                .zip(&rest[..j])
                .fold(rest[i], |s, (&li, &lj)| s - li * lj);
            let l = s / d;
            rest[(i - j) * n + j] = l;
            rest[i] = l;
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place in `b`, with the factor left by [`cholesky_in_place`].
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut DVector<f64>) {
    let n = l.nrows();
    let m = l.as_slice();
    let b = b.as_mut_slice();
    // L y = b: row i of L is column i of the upper triangle.
    for i in 0..n {
        let col = &m[i * n..i * n + n];
        let s = col[..i]
            .iter()
            .zip(&b[..i])
            .fold(b[i], |s, (&l, &x)| s - l * x);
        b[i] = s / col[i];
    }
    // Lᵀ x = y: row i of Lᵀ is column i of the lower triangle.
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

//! The Cholesky factorisation of a 6×6 symmetric positive definite matrix and its solve, written
//! out for the free root of ABA (a vehicle's structure, its articulated inertia factored at every
//! evaluation).
//!
//! **Why.** nalgebra's `Cholesky` is generic over the dimension: its factorisation and its two
//! triangular solves walk dynamically sized column views with an `axpy` or a dot product per
//! column, and on the paper's vehicle they were about a twentieth of a bare tree's RK4 step.
//! Here the loops have constant bounds, which the compiler unrolls. The operations are nalgebra's
//! own (0.33), in its order: `L` column by column, each column less `L[j, k]` times the columns
//! before it, then its square root and division; the forward solve by columns, the back solve by
//! dot products that start from zero. So the factors and solutions are the same bits, which the
//! tests below check against nalgebra itself.

use nalgebra::{Matrix6, Vector6};

/// The lower-triangular Cholesky factor `L` (`A = L Lᵀ`) of a 6×6 matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cholesky6 {
    /// `L` in the lower triangle and diagonal; the strict upper triangle holds what the input had
    /// there (never read), as nalgebra leaves it.
    l: Matrix6<f64>,
}

impl Cholesky6 {
    /// The factor of the symmetric `a` (its lower triangle is read), or `None` where a pivot is
    /// zero, negative or NaN: `a` is not positive definite.
    #[inline]
    pub fn new(a: Matrix6<f64>) -> Option<Self> {
        let mut l = a;
        for j in 0..6 {
            for k in 0..j {
                // nalgebra's `col_j.axpy(−L[j, k], col_k, 1)`: y = (−L[j, k]) x · 1 + 1 · y,
                // whose products by one are exact.
                let factor = -l[(j, k)];
                for r in j..6 {
                    l[(r, j)] += factor * l[(r, k)];
                }
            }
            let diag = l[(j, j)];
            // nalgebra refuses a zero pivot, and `try_sqrt` a negative or NaN one.
            if diag <= 0.0 || diag.is_nan() {
                return None;
            }
            let denom = diag.sqrt();
            l[(j, j)] = denom;
            for r in j + 1..6 {
                l[(r, j)] /= denom;
            }
        }
        Some(Cholesky6 { l })
    }

    /// `A⁻¹ b`: `L y = b` forward, then `Lᵀ x = y` back.
    #[inline]
    pub fn solve(&self, b: &Vector6<f64>) -> Vector6<f64> {
        let l = &self.l;
        let mut x = *b;
        for i in 0..6 {
            let coeff = x[i] / l[(i, i)];
            x[i] = coeff;
            // nalgebra's `axpy(−coeff, L[i+1.., i], 1)`.
            for r in i + 1..6 {
                x[r] += -coeff * l[(r, i)];
            }
        }
        for i in (0..6).rev() {
            // nalgebra's dot product over dynamically sized views: from zero, in row order.
            let mut dot = 0.0;
            for k in i + 1..6 {
                dot += l[(k, i)] * x[k];
            }
            x[i] = (x[i] - dot) / l[(i, i)];
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::rng::SplitMix64;

    /// Bit equality of two matrices' lower triangles, the sign of a zero included.
    fn same_lower(a: &Matrix6<f64>, b: &Matrix6<f64>) -> bool {
        (0..6).all(|c| (c..6).all(|r| a[(r, c)].to_bits() == b[(r, c)].to_bits()))
    }

    /// Against nalgebra's factor and solve on random positive definite matrices (a random
    /// matrix times its transpose, plus a spread diagonal as articulated inertias have: masses
    /// of a kilogram beside moments of 1e-3 kg m²): the same bits.
    #[test]
    fn the_factor_and_solve_are_nalgebras_to_the_bit() {
        let mut rng = SplitMix64::new(5);
        for _ in 0..2000 {
            let m = Matrix6::from_fn(|_, _| rng.uniform(-1.0, 1.0));
            let scale = Matrix6::from_diagonal(&Vector6::from_fn(|i, _| {
                [1e-3, 2e-3, 5e-3, 1.0, 1.0, 1.0][i] * rng.uniform(0.5, 2.0)
            }));
            let a = scale * (m * m.transpose() + Matrix6::identity() * 1e-3) * scale;
            let b = Vector6::from_fn(|_, _| rng.uniform(-10.0, 10.0));
            let ours = Cholesky6::new(a).expect("positive definite");
            let theirs = a.cholesky().expect("positive definite");
            assert!(same_lower(&ours.l, &theirs.l()));
            let (x, y) = (ours.solve(&b), theirs.solve(&b));
            assert!(x
                .iter()
                .zip(y.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits()));
        }
    }

    /// A matrix that is not positive definite (a zero, a negative or a NaN pivot) has no
    /// factor, as with nalgebra.
    #[test]
    fn a_matrix_that_is_not_positive_definite_has_no_factor() {
        let mut a = Matrix6::<f64>::identity();
        for bad in [0.0, -1.0, f64::NAN] {
            a[(3, 3)] = bad;
            assert_eq!(Cholesky6::new(a), None, "pivot {bad}");
            assert!(a.cholesky().is_none(), "pivot {bad}");
        }
        // Positive pivots but indefinite: the fourth pivot 1 − 2² < 0.
        let mut b = Matrix6::<f64>::identity();
        b[(3, 2)] = 2.0;
        b[(2, 3)] = 2.0;
        assert_eq!(Cholesky6::new(b), None);
        assert!(b.cholesky().is_none());
    }
}

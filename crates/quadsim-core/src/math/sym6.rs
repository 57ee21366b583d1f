//! Symmetric 6×6 matrices stored as their upper triangle, 21 numbers: the articulated inertias
//! of the articulated-body algorithm.
//!
//! **Why.** An articulated inertia `Iᴬ` is symmetric (Featherstone 2008, §7.2), and ABA's
//! per-body work on it is three operations: start it from a rigid inertia, multiply it by a
//! motion (`U = Iᴬ s`, `Iᴬ c`), and fold a child's `Iᴬ − U Uᵀ/D` into the parent's. Dense
//! storage moves 36 numbers where 21 suffice and updates 36 entries where 21 are distinct;
//! keeping only the triangle also makes the matrix symmetric by construction, where the dense
//! rank-1 update left its two triangles differing in the last bit (`uᵣ (d u_c)` against
//! `u_c (d uᵣ)`).
//!
//! Entry (r, c) with r ≤ c is stored at `r (11 − r)/2 + c`: row 0 holds 6 entries, row 1 five,
//! and so on.

use nalgebra::{Matrix6, Vector6};

use super::lanes::{F64x4, Real, LANES};

/// The storage index of entry (r, c), for any r and c (the matrix is symmetric).
const INDEX: [[usize; 6]; 6] = {
    let mut table = [[0; 6]; 6];
    let mut r = 0;
    while r < 6 {
        let mut c = 0;
        while c < 6 {
            let (lo, hi) = if r <= c { (r, c) } else { (c, r) };
            table[r][c] = lo * (11 - lo) / 2 + hi;
            c += 1;
        }
        r += 1;
    }
    table
};

/// A symmetric 6×6 matrix, its upper triangle row by row; `T` is `f64`, or
/// [`crate::math::lanes::F64x4`] for four bodies' at once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sym6<T = f64>([T; 21]);

impl Sym6 {
    /// The zero matrix.
    pub const ZERO: Sym6 = Sym6([0.0; 21]);

    /// Entry (r, c).
    #[inline]
    pub fn get(&self, r: usize, c: usize) -> f64 {
        self.0[INDEX[r][c]]
    }

    /// `self + diag(a)`.
    #[inline]
    pub fn plus_diagonal(&self, a: &[f64]) -> Sym6 {
        let mut out = *self;
        for (r, &ar) in a.iter().enumerate().take(6) {
            out.0[INDEX[r][r]] += ar;
        }
        out
    }

    /// The dense matrix.
    pub fn to_matrix(&self) -> Matrix6<f64> {
        Matrix6::from_fn(|r, c| self.get(r, c))
    }
}

impl<T: Real> Sym6<T> {
    /// The matrix with upper triangle `rows` (row r listing columns r..6).
    #[inline]
    pub fn from_upper(rows: [T; 21]) -> Self {
        Sym6(rows)
    }

    /// `self · v`, each entry summed over the columns in order (as a dense column-major product).
    #[inline]
    pub fn mul_vec(&self, v: &Vector6<T>) -> Vector6<T> {
        let mut out = [T::zero(); 6];
        for (c, &vc) in v.iter().enumerate() {
            for (r, o) in out.iter_mut().enumerate() {
                *o += self.0[INDEX[r][c]] * vc;
            }
        }
        Vector6::from(out)
    }

    /// `self += m − d u uᵀ` (ABA's articulated-inertia update of a parent by its child).
    #[inline]
    pub fn add_rank1_downdate(&mut self, m: &Sym6<T>, d: T, u: &Vector6<T>) {
        self.add(&m.rank1_downdated(d, u));
    }

    /// `self − d u uᵀ`, entry by entry `self_rc − u_c (d u_r)` (the term a child hands its
    /// parent in [`Sym6::add_rank1_downdate`]).
    #[inline]
    pub fn rank1_downdated(&self, d: T, u: &Vector6<T>) -> Sym6<T> {
        let mut out = *self;
        let mut k = 0;
        for r in 0..6 {
            let dur = d * u[r];
            for c in r..6 {
                out.0[k] -= u[c] * dur;
                k += 1;
            }
        }
        out
    }

    /// `self += m`.
    #[inline]
    pub fn add(&mut self, m: &Sym6<T>) {
        for (a, &b) in self.0.iter_mut().zip(&m.0) {
            *a += b;
        }
    }
}

impl Sym6<F64x4> {
    /// Each lane, entry by entry with constant lane indices (as [`crate::math::lanes::lanes`]).
    #[inline(always)]
    pub fn lanes(&self) -> [Sym6; LANES] {
        let mut out = [Sym6::ZERO; LANES];
        for (k, e) in self.0.iter().enumerate() {
            for (o, x) in out.iter_mut().zip(e.to_array()) {
                o.0[k] = x;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::rng::SplitMix64;
    use crate::math::spatial::mat6_mul_vec6;

    fn random_sym(rng: &mut SplitMix64) -> (Sym6, Matrix6<f64>) {
        let mut upper = [0.0; 21];
        for x in &mut upper {
            *x = rng.uniform(-1.0, 1.0);
        }
        let s = Sym6::from_upper(upper);
        (s, s.to_matrix())
    }

    #[test]
    fn the_packed_operations_are_the_dense_ones() {
        let mut rng = SplitMix64::new(5);
        for _ in 0..20 {
            let (s, dense) = random_sym(&mut rng);
            assert_eq!(dense, dense.transpose());
            let v = Vector6::from_fn(|_, _| rng.uniform(-2.0, 2.0));
            // The same products summed in the same order as the dense product: equal to the bit.
            assert_eq!(s.mul_vec(&v), mat6_mul_vec6(&dense, &v));
            let (m, m_dense) = random_sym(&mut rng);
            let d = rng.uniform(0.1, 3.0);
            let mut updated = s;
            updated.add_rank1_downdate(&m, d, &v);
            let expected = dense + m_dense - v * v.transpose() * d;
            assert!((updated.to_matrix() - expected).norm() <= 1e-14 * expected.norm());
            let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
            let with_diagonal = dense + Matrix6::from_diagonal(&Vector6::from(a));
            assert_eq!(s.plus_diagonal(&a).to_matrix(), with_diagonal);
        }
    }

    #[test]
    fn the_index_table_covers_the_triangle_once() {
        let mut seen = [0; 21];
        for r in 0..6 {
            for c in r..6 {
                seen[INDEX[r][c]] += 1;
                assert_eq!(INDEX[r][c], INDEX[c][r]);
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
    }
}

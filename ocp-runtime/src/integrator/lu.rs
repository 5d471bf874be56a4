//! A dense LU factorisation with partial pivoting of a fixed-size matrix, in place, for the
//! Newton systems of the implicit integrators (`NX * s` unknowns): no allocation.

use nalgebra::{SMatrix, SVector};

/// `P M = L U` of a square matrix, `L` unit lower triangular below the diagonal of `lu`, `U`
/// on and above it; `perm[i]` is the row of `M` that is row `i` of `P M`.
pub struct Lu<const N: usize> {
    lu: SMatrix<f64, N, N>,
    perm: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factors `m`; `None` when a pivot is zero or not finite (the matrix is singular to
    /// working precision, or holds a NaN).
    pub fn new(mut lu: SMatrix<f64, N, N>) -> Option<Self> {
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..N {
            let mut best = k;
            let mut size = lu[(k, k)].abs();
            for i in k + 1..N {
                let v = lu[(i, k)].abs();
                if v > size {
                    best = i;
                    size = v;
                }
            }
            if !(size > 0.0 && size.is_finite()) {
                return None;
            }
            if best != k {
                lu.swap_rows(k, best);
                perm.swap(k, best);
            }
            let pivot = lu[(k, k)];
            for i in k + 1..N {
                let l = lu[(i, k)] / pivot;
                lu[(i, k)] = l;
                if l != 0.0 {
                    for j in k + 1..N {
                        lu[(i, j)] -= l * lu[(k, j)];
                    }
                }
            }
        }
        Some(Self { lu, perm })
    }

    /// Overwrites `b` with `M^-1 b`.
    pub fn solve(&self, b: &mut SVector<f64, N>) {
        let mut y = SVector::<f64, N>::zeros();
        for i in 0..N {
            let mut s = b[self.perm[i]];
            for j in 0..i {
                s -= self.lu[(i, j)] * y[j];
            }
            y[i] = s;
        }
        for i in (0..N).rev() {
            let mut s = y[i];
            for j in i + 1..N {
                s -= self.lu[(i, j)] * y[j];
            }
            y[i] = s / self.lu[(i, i)];
        }
        *b = y;
    }

    /// Overwrites `b` with `M^-T b` (`M' = U' L' P`).
    pub fn solve_transpose(&self, b: &mut SVector<f64, N>) {
        let mut z = SVector::<f64, N>::zeros();
        for i in 0..N {
            let mut s = b[i];
            for j in 0..i {
                s -= self.lu[(j, i)] * z[j];
            }
            z[i] = s / self.lu[(i, i)];
        }
        for i in (0..N).rev() {
            let mut s = z[i];
            for j in i + 1..N {
                s -= self.lu[(j, i)] * z[j];
            }
            z[i] = s;
        }
        for i in 0..N {
            b[self.perm[i]] = z[i];
        }
    }

    /// Overwrites every column of `b` with `M^-1` times it.
    pub fn solve_columns<const C: usize>(&self, b: &mut SMatrix<f64, N, C>) {
        for c in 0..C {
            let mut col: SVector<f64, N> = b.column(c).into_owned();
            self.solve(&mut col);
            b.set_column(c, &col);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Solves reconstruct the right-hand side at seeded random matrices, some of which need
    /// pivoting (a zero leading entry).
    #[test]
    fn solves_reconstruct_the_right_hand_side() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(25);
        for trial in 0..50 {
            let mut m = SMatrix::<f64, 7, 7>::from_fn(|_, _| rng.gen_range(-1.0..1.0));
            if trial % 2 == 0 {
                m[(0, 0)] = 0.0;
            }
            let b = SVector::<f64, 7>::from_fn(|_, _| rng.gen_range(-1.0..1.0));
            let lu = Lu::new(m).expect("a random matrix is regular");
            let mut x = b;
            lu.solve(&mut x);
            let r = (m * x - b).amax();
            assert!(r < 1e-12, "trial {trial}: residual {r}");
            let mut y = b;
            lu.solve_transpose(&mut y);
            let r = (m.transpose() * y - b).amax();
            assert!(r < 1e-12, "trial {trial}: transposed residual {r}");
        }
    }

    #[test]
    fn a_singular_matrix_is_refused() {
        let m =
            SMatrix::<f64, 3, 3>::from_row_slice(&[1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0]);
        assert!(Lu::new(m).is_none());
        let mut n = SMatrix::<f64, 2, 2>::identity();
        n[(1, 1)] = f64::NAN;
        assert!(Lu::new(n).is_none());
    }
}

//! Products of small matrices whose sparsity is known when the solver is made: only the terms
//! that can be nonzero are computed. The patterns come from the generated structural sparsity,
//! so robots whose dynamics do not couple give block-diagonal sensitivities and the condensing
//! skips every zero block.

/// A boolean sparsity pattern of an `r x c` matrix, column-major like nalgebra.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Pattern {
    pub rows: usize,
    pub cols: usize,
    nz: Vec<bool>,
}

impl Pattern {
    /// The all-zero pattern.
    pub fn empty(rows: usize, cols: usize) -> Self {
        Self {
            rows,
            cols,
            nz: vec![false; rows * cols],
        }
    }

    /// The full pattern.
    pub fn full(rows: usize, cols: usize) -> Self {
        Self {
            rows,
            cols,
            nz: vec![true; rows * cols],
        }
    }

    /// From row-major rows of flags, as the generated constants give them.
    pub fn from_rows<const C: usize>(rows: &[[bool; C]]) -> Self {
        let mut p = Self::empty(rows.len(), C);
        for (i, r) in rows.iter().enumerate() {
            for (j, &b) in r.iter().enumerate() {
                p.set(i, j, b);
            }
        }
        p
    }

    /// From the nonzero entries of a column-major slice.
    pub fn from_values(rows: usize, cols: usize, v: &[f64]) -> Self {
        Self {
            rows,
            cols,
            nz: v.iter().map(|x| *x != 0.0).collect(),
        }
    }

    pub fn get(&self, i: usize, j: usize) -> bool {
        self.nz[i + j * self.rows]
    }

    pub fn set(&mut self, i: usize, j: usize, b: bool) {
        self.nz[i + j * self.rows] = b;
    }

    /// `self | other`.
    pub fn union(&self, other: &Self) -> Self {
        let nz = self
            .nz
            .iter()
            .zip(&other.nz)
            .map(|(a, b)| *a || *b)
            .collect();
        Self {
            rows: self.rows,
            cols: self.cols,
            nz,
        }
    }

    /// The transposed pattern.
    pub fn transpose(&self) -> Self {
        let mut t = Self::empty(self.cols, self.rows);
        for i in 0..self.rows {
            for j in 0..self.cols {
                t.set(j, i, self.get(i, j));
            }
        }
        t
    }

    /// The pattern of the product `self * other`.
    pub fn times(&self, other: &Self) -> Self {
        let mut p = Self::empty(self.rows, other.cols);
        for i in 0..self.rows {
            for j in 0..other.cols {
                p.set(
                    i,
                    j,
                    (0..self.cols).any(|l| self.get(i, l) && other.get(l, j)),
                );
            }
        }
        p
    }
}

/// `C = op(X) Y` (or `C += op(X) Y`) on flat column-major storage, one term per structural
/// nonzero, with `op(X)` either `X` or `X'`. A product `X Y` with at least half the terms of
/// the dense product (the sensitivities of a chain of masses, say) is computed densely instead,
/// a column of `X` at a time: indexing every term costs more than the zeros it skips. Both
/// add the nonzero terms in the same order, so for finite values the results are the same.
#[derive(Clone, Debug, Default)]
pub(crate) struct Product {
    /// Output entries the product writes.
    out: Vec<u32>,
    /// `(output, x, y)` flat indices of every term.
    terms: Vec<(u32, u32, u32)>,
    /// `(rows, inner, cols)` of a product computed densely.
    dense: Option<(usize, usize, usize)>,
}

impl Product {
    /// The product of `op(X)` (pattern `x`, transposed if `tx`) and `Y` (pattern `y`).
    pub fn new(x: &Pattern, tx: bool, y: &Pattern) -> Self {
        let (r, inner) = if tx {
            (x.cols, x.rows)
        } else {
            (x.rows, x.cols)
        };
        let xr = x.rows;
        let mut out = Vec::new();
        let mut terms = Vec::new();
        for j in 0..y.cols {
            for i in 0..r {
                let mut any = false;
                for l in 0..inner {
                    let (xi, xj) = if tx { (l, i) } else { (i, l) };
                    if x.get(xi, xj) && y.get(l, j) {
                        terms.push((
                            (i + j * r) as u32,
                            (xi + xj * xr) as u32,
                            (l + j * y.rows) as u32,
                        ));
                        any = true;
                    }
                }
                if any {
                    out.push((i + j * r) as u32);
                }
            }
        }
        let dense = (!tx && 2 * terms.len() >= r * inner * y.cols).then_some((r, inner, y.cols));
        Self { out, terms, dense }
    }

    /// `C = op(X) Y` on the product's pattern; other entries of `C` are left alone (a product
    /// computed densely writes them too, with the zeros that the patterns give them).
    #[inline]
    pub fn assign(&self, c: &mut [f64], x: &[f64], y: &[f64]) {
        if let Some((r, _, cols)) = self.dense {
            c[..r * cols].fill(0.0);
        } else {
            for &o in &self.out {
                c[o as usize] = 0.0;
            }
        }
        self.add(c, x, y);
    }

    /// `C += op(X) Y`.
    #[inline]
    pub fn add(&self, c: &mut [f64], x: &[f64], y: &[f64]) {
        if let Some((r, inner, cols)) = self.dense {
            for (cj, yj) in c[..r * cols].chunks_exact_mut(r).zip(y.chunks_exact(inner)) {
                for (xl, &b) in x[..r * inner].chunks_exact(r).zip(yj) {
                    // A zero of `Y` adds nothing (the sparse terms skip the structural ones).
                    if b != 0.0 {
                        for (ci, &a) in cj.iter_mut().zip(xl) {
                            *ci += a * b;
                        }
                    }
                }
            }
            return;
        }
        for &(o, i, j) in &self.terms {
            c[o as usize] += x[i as usize] * y[j as usize];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    #[test]
    fn products_match_dense_on_their_pattern() {
        let mut a = SMatrix::<f64, 4, 4>::from_fn(|i, j| (1 + i + 2 * j) as f64);
        a[(0, 3)] = 0.0;
        a[(2, 1)] = 0.0;
        let b = SMatrix::<f64, 4, 3>::from_fn(|i, j| {
            if (i + j) % 2 == 0 {
                (i * 3 + j) as f64 - 2.5
            } else {
                0.0
            }
        });
        let pa = Pattern::from_values(4, 4, a.as_slice());
        let pb = Pattern::from_values(4, 3, b.as_slice());
        let mut c = SMatrix::<f64, 4, 3>::zeros();
        Product::new(&pa, false, &pb).assign(c.as_mut_slice(), a.as_slice(), b.as_slice());
        assert_eq!(c, a * b);
        let mut ct = SMatrix::<f64, 4, 3>::zeros();
        Product::new(&pa, true, &pb).assign(ct.as_mut_slice(), a.as_slice(), b.as_slice());
        assert_eq!(ct, a.transpose() * b);
        assert_eq!(
            pa.times(&pb),
            Pattern::from_values(4, 3, (a * b).as_slice()).union(&pa.times(&pb))
        );
    }

    #[test]
    fn dense_and_sparse_products_give_the_same_values() {
        // `X` with every second entry (dense product) or every fifth (sparse terms) nonzero.
        for (every, dense) in [(2, true), (5, false)] {
            let x = SMatrix::<f64, 6, 6>::from_fn(|i, j| {
                if (i + 6 * j) % every == 0 {
                    0.3 * i as f64 - 0.7 * j as f64 + 0.1
                } else {
                    0.0
                }
            });
            let y = SMatrix::<f64, 6, 3>::from_fn(|i, j| 2.0 + (i as f64 - 1.5 * j as f64).sin());
            let p = Product::new(
                &Pattern::from_values(6, 6, x.as_slice()),
                false,
                &Pattern::from_values(6, 3, y.as_slice()),
            );
            assert_eq!(p.dense.is_some(), dense);
            let mut c = SMatrix::<f64, 6, 3>::zeros();
            p.assign(c.as_mut_slice(), x.as_slice(), y.as_slice());
            assert!(
                (c - x * y).amax() < 1e-14,
                "every {every}: {c} against {}",
                x * y
            );
            p.add(c.as_mut_slice(), x.as_slice(), y.as_slice());
            assert!((c - 2.0 * x * y).amax() < 1e-14, "every {every}");
        }
    }
}

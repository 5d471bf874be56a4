//! Gauss-Jordan elimination with complete pivoting on a few rows of stage equality constraints:
//! the rank-revealing step of the generalised Riccati recursion.
//!
//! The rows `[M_u | M_x]` (row-major in a flat buffer) are transformed by an invertible `E` so
//! that the first `rank` rows have the identity in their pivot columns of `M_u` (and zeros in
//! the other rows' pivot columns), and the remaining rows have `M_u = 0`: those are constraints
//! on `x` alone, handed to the previous stage. `E` is accumulated, so that the multipliers of
//! the transformed rows map back to those of the rows as given (`omega = E' omega~`).

/// Size below which a pivot counts as zero, relative to the largest entry when that is above 1
/// (FATROP's threshold).
pub(super) const PIVOT_TOL: f64 = 1e-5;

/// Work memory of one elimination: `rows x cols` entries of `[M_u | M_x]`, `rows x rows` of
/// `E`, the pivot column of each of the first `rank` rows.
#[derive(Clone)]
pub(super) struct Elimination {
    pub cap: usize,
    pub cols: usize,
    pub rows: usize,
    pub rank: usize,
    pub m: Vec<f64>,
    pub e: Vec<f64>,
    pub pivots: Vec<usize>,
    used: Vec<bool>,
    /// The largest entry the last run set to zero in the rows past the rank.
    pub dropped: f64,
}

impl Elimination {
    /// Room for up to `cap` rows of `cols` columns.
    pub fn new(cap: usize, cols: usize) -> Self {
        Self {
            cap,
            cols,
            rows: 0,
            rank: 0,
            m: vec![0.0; cap * cols],
            e: vec![0.0; cap * cap],
            pivots: vec![0; cols],
            used: vec![false; cols],
            dropped: 0.0,
        }
    }

    /// Row `i` of `[M_u | M_x]`.
    #[inline]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.m[i * self.cols..(i + 1) * self.cols]
    }

    /// Row `i`, to be filled before [`run`](Self::run).
    #[inline]
    pub fn row_mut(&mut self, i: usize) -> &mut [f64] {
        &mut self.m[i * self.cols..(i + 1) * self.cols]
    }

    /// Eliminates the first `ucols` columns of the `rows` rows filled in; returns the rank.
    /// The rows past the rank have their first `ucols` entries set to exactly zero.
    pub fn run(&mut self, rows: usize, ucols: usize) -> usize {
        debug_assert!(rows <= self.cap && ucols <= self.cols);
        let (c, cap) = (self.cols, self.cap);
        self.rows = rows;
        for i in 0..rows {
            for j in 0..rows {
                self.e[i * cap + j] = if i == j { 1.0 } else { 0.0 };
            }
        }
        let scale = self.m[..rows * c]
            .iter()
            .fold(1.0_f64, |a, v| a.max(v.abs()));
        let tol = PIVOT_TOL * scale;
        self.used[..ucols].fill(false);
        let mut rank = 0;
        while rank < rows.min(ucols) {
            let (mut best, mut at) = (0.0, (0, 0));
            for a in rank..rows {
                for b in (0..ucols).filter(|&b| !self.used[b]) {
                    let v = self.m[a * c + b].abs();
                    if v > best {
                        best = v;
                        at = (a, b);
                    }
                }
            }
            if best <= tol {
                break;
            }
            let (a, b) = at;
            if a != rank {
                for j in 0..c {
                    self.m.swap(a * c + j, rank * c + j);
                }
                for j in 0..rows {
                    self.e.swap(a * cap + j, rank * cap + j);
                }
            }
            let inv = 1.0 / self.m[rank * c + b];
            for j in 0..c {
                self.m[rank * c + j] *= inv;
            }
            for j in 0..rows {
                self.e[rank * cap + j] *= inv;
            }
            self.m[rank * c + b] = 1.0;
            for r in (0..rows).filter(|&r| r != rank) {
                let f = self.m[r * c + b];
                if f == 0.0 {
                    continue;
                }
                for j in 0..c {
                    self.m[r * c + j] -= f * self.m[rank * c + j];
                }
                for j in 0..rows {
                    self.e[r * cap + j] -= f * self.e[rank * cap + j];
                }
                self.m[r * c + b] = 0.0;
            }
            self.used[b] = true;
            self.pivots[rank] = b;
            rank += 1;
        }
        self.dropped = 0.0;
        for r in rank..rows {
            let row = &mut self.m[r * c..r * c + ucols];
            self.dropped = row.iter().fold(self.dropped, |a, v| a.max(v.abs()));
            row.fill(0.0);
        }
        self.rank = rank;
        rank
    }

    /// `out = E v` for a vector `v` of the rows as given.
    pub fn apply(&self, v: &[f64], out: &mut [f64]) {
        let cap = self.cap;
        for i in 0..self.rows {
            out[i] = (0..self.rows).map(|j| self.e[i * cap + j] * v[j]).sum();
        }
    }

    /// `out = E' w` for a vector `w` of the transformed rows.
    pub fn apply_transpose(&self, w: &[f64], out: &mut [f64]) {
        let cap = self.cap;
        for j in 0..self.rows {
            out[j] = (0..self.rows).map(|i| self.e[i * cap + j] * w[i]).sum();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `E M` reproduces the transformed rows, and their pivot columns are the identity.
    #[test]
    fn the_transformation_reproduces_the_rows_and_reveals_the_rank() {
        // Three rows in two u columns and two x columns; row 2 = row 0 + row 1 in u, so the
        // rank in u is 2 and one row is left on x alone.
        let rows = [
            [1.0, 2.0, 0.5, -1.0],
            [0.0, 1.0, 1.0, 2.0],
            [1.0, 3.0, 0.0, 4.0],
        ];
        let mut el = Elimination::new(4, 4);
        for (i, r) in rows.iter().enumerate() {
            el.row_mut(i).copy_from_slice(r);
        }
        assert_eq!(el.run(3, 2), 2);
        for i in 0..3 {
            for j in 0..4 {
                let em: f64 = (0..3).map(|l| el.e[i * 4 + l] * rows[l][j]).sum();
                assert!((em - el.row(i)[j]).abs() < 1e-12, "({i}, {j})");
            }
        }
        for i in 0..2 {
            for k in 0..2 {
                let want = if i == k { 1.0 } else { 0.0 };
                assert_eq!(el.row(k)[el.pivots[i]], want);
            }
            assert_eq!(el.row(2)[el.pivots[i]], 0.0);
        }
        // The row left on x: a multiple of (row 2 - row 0 - row 1) in x, (-1.5, 3).
        let x = &el.row(2)[2..];
        assert!(
            x[0].abs() > 0.1 && (x[1] / x[0] + 2.0).abs() < 1e-12,
            "{x:?}"
        );
        // E' maps back: (E' w)' M = w' (E M).
        let w = [0.3, -0.7, 1.1];
        let mut v = [0.0; 3];
        el.apply_transpose(&w, &mut v);
        for j in 0..4 {
            let lhs: f64 = (0..3).map(|l| v[l] * rows[l][j]).sum();
            let rhs: f64 = (0..3).map(|i| w[i] * el.row(i)[j]).sum();
            assert!((lhs - rhs).abs() < 1e-12);
        }
    }
}

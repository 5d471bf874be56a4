//! Convexification of a stage Hessian `H = [Q S'; S R]` by eigenvalue clipping: a convex block
//! is left as it is; otherwise every eigenvalue below `reg` is raised to `reg` (the eigenvectors
//! kept), one structurally coupled group of variables at a time, so that the block keeps its
//! sparsity and a direction of strong negative curvature costs `reg`, not a shift of the whole
//! diagonal (which would make the condensed Hessian ill-conditioned).
#![allow(non_snake_case)]

use crate::pattern::Pattern;
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{
    ComputeEigenvectors, SelfAdjointEvdParams, self_adjoint_evd, self_adjoint_evd_scratch,
};
use faer::{Mat, Par, Spec};
use nalgebra::SMatrix;

/// Row-major structural patterns of `Q`, `S` and `R`.
pub(crate) type Patterns<'a, const NX: usize, const NU: usize> = (
    &'a [[bool; NX]; NX],
    &'a [[bool; NX]; NU],
    &'a [[bool; NU]; NU],
);

/// Work memory of the clipping, allocated once for blocks of `NX + NU` variables.
pub(crate) struct Clipper<const NX: usize, const NU: usize> {
    /// Group of each variable (states first, then controls): variables that share a structural
    /// entry of the block, transitively. Empty until the first clipping.
    group: Vec<usize>,
    /// Members of the group being clipped.
    members: Vec<usize>,
    h: Mat<f64>,
    u: Mat<f64>,
    s: Diag<f64>,
    buf: MemBuffer,
}

impl<const NX: usize, const NU: usize> Clipper<NX, NU> {
    pub fn new() -> Self {
        let n = NX + NU;
        let params: Spec<SelfAdjointEvdParams, f64> = Default::default();
        Self {
            group: Vec::with_capacity(n),
            members: Vec::with_capacity(n),
            h: Mat::zeros(n, n),
            u: Mat::zeros(n, n),
            s: Diag::zeros(n),
            buf: MemBuffer::new(self_adjoint_evd_scratch::<f64>(
                n,
                ComputeEigenvectors::Yes,
                Par::Seq,
                params,
            )),
        }
    }

    /// `[Q S'; S R]` (symmetrised) with every eigenvalue below `reg` raised to `reg`, in place,
    /// unless it is convex already (`R >= reg I` and `Q - S' R^-1 S >= -reg I`, the test being a
    /// Cholesky factorisation). `false` if the block is not finite or its eigenvalues could not
    /// be computed.
    pub fn convexify(
        &mut self,
        patterns: Patterns<NX, NU>,
        Q: &mut SMatrix<f64, NX, NX>,
        S: &mut SMatrix<f64, NU, NX>,
        R: &mut SMatrix<f64, NU, NU>,
        reg: f64,
    ) -> bool {
        if !Q
            .iter()
            .chain(S.iter())
            .chain(R.iter())
            .all(|v| v.is_finite())
        {
            return false;
        }
        *Q = (*Q + Q.transpose()) * 0.5;
        *R = (*R + R.transpose()) * 0.5;
        if is_convex(Q, S, R, reg) {
            return true;
        }
        if self.group.is_empty() {
            group(patterns, &mut self.group);
        }
        let n = NX + NU;
        for g in 0..n {
            self.members.clear();
            self.members.extend((0..n).filter(|&i| self.group[i] == g));
            let m = self.members.len();
            if m == 0 {
                continue;
            }
            for (a, &i) in self.members.iter().enumerate() {
                for (b, &j) in self.members.iter().enumerate() {
                    self.h[(a, b)] = *entry(Q, S, R, i, j);
                }
            }
            let params: Spec<SelfAdjointEvdParams, f64> = Default::default();
            let stack = MemStack::new(&mut self.buf);
            let done = self_adjoint_evd(
                self.h.as_ref().submatrix(0, 0, m, m),
                self.s
                    .as_mut()
                    .column_vector_mut()
                    .subrows_mut(0, m)
                    .as_diagonal_mut(),
                Some(self.u.as_mut().submatrix_mut(0, 0, m, m)),
                Par::Seq,
                stack,
                params,
            );
            if done.is_err() {
                return false;
            }
            if (0..m).all(|a| self.s[a] >= reg) {
                continue;
            }
            for a in 0..m {
                self.s[a] = self.s[a].max(reg);
            }
            for (a, &i) in self.members.iter().enumerate() {
                for (b, &j) in self.members.iter().enumerate() {
                    let v: f64 = (0..m)
                        .map(|c| self.u[(a, c)] * self.s[c] * self.u[(b, c)])
                        .sum();
                    *entry(Q, S, R, i, j) = v;
                }
            }
        }
        true
    }
}

/// Entry `(i, j)` of the block `[Q S'; S R]` (states first, then controls); `S` holds both
/// off-diagonal parts.
fn entry<'a, const NX: usize, const NU: usize>(
    Q: &'a mut SMatrix<f64, NX, NX>,
    S: &'a mut SMatrix<f64, NU, NX>,
    R: &'a mut SMatrix<f64, NU, NU>,
    i: usize,
    j: usize,
) -> &'a mut f64 {
    match (i < NX, j < NX) {
        (true, true) => &mut Q[(i, j)],
        (true, false) => &mut S[(j - NX, i)],
        (false, true) => &mut S[(i - NX, j)],
        (false, false) => &mut R[(i - NX, j - NX)],
    }
}

/// The group of each variable (states first, then controls) into `out`: variables that share
/// a structural entry of `Q`, `S`, `R`, transitively, carry the smallest index among them.
fn group<const NX: usize, const NU: usize>(patterns: Patterns<NX, NU>, out: &mut Vec<usize>) {
    let (Q, S, R) = patterns;
    let n = NX + NU;
    out.clear();
    out.extend(0..n);
    let coupled = |i: usize, j: usize| match (i < NX, j < NX) {
        (true, true) => Q[i][j] || Q[j][i],
        (true, false) => S[j - NX][i],
        (false, true) => S[i - NX][j],
        (false, false) => R[i - NX][j - NX] || R[j - NX][i - NX],
    };
    // Label propagation to a fixed point: n is small and this runs once.
    let mut changed = true;
    while changed {
        changed = false;
        for i in 0..n {
            for j in 0..n {
                if i != j && coupled(i, j) && out[j] < out[i] {
                    out[i] = out[j];
                    changed = true;
                }
            }
        }
    }
}

/// The patterns of `Q`, `S`, `R` once clipped: every pair of variables of one coupled group,
/// diagonals included.
pub(crate) fn closure<const NX: usize, const NU: usize>(
    Q: &[[bool; NX]; NX],
    S: &[[bool; NX]; NU],
    R: &[[bool; NU]; NU],
) -> (Pattern, Pattern, Pattern) {
    let mut g = Vec::with_capacity(NX + NU);
    group::<NX, NU>((Q, S, R), &mut g);
    let (mut q, mut s, mut r) = (
        Pattern::empty(NX, NX),
        Pattern::empty(NU, NX),
        Pattern::empty(NU, NU),
    );
    for i in 0..NX + NU {
        for j in 0..NX + NU {
            if g[i] == g[j] {
                match (i < NX, j < NX) {
                    (true, true) => q.set(i, j, true),
                    (false, true) => s.set(i - NX, j, true),
                    (true, false) => {}
                    (false, false) => r.set(i - NX, j - NX, true),
                }
            }
        }
    }
    (q, s, r)
}

/// Whether `R >= reg I` and the Schur complement `Q - S' R^-1 S >= -reg I`.
fn is_convex<const NX: usize, const NU: usize>(
    Q: &SMatrix<f64, NX, NX>,
    S: &SMatrix<f64, NU, NX>,
    R: &SMatrix<f64, NU, NU>,
    reg: f64,
) -> bool {
    let shifted = R - SMatrix::<f64, NU, NU>::identity() * reg;
    if NU > 0 && shifted.cholesky().is_none() {
        return false;
    }
    let schur = match R.cholesky() {
        Some(chol) => Q - S.transpose() * chol.solve(S),
        None if NU == 0 => *Q,
        None => return false,
    };
    (schur + SMatrix::<f64, NX, NX>::identity() * reg)
        .cholesky()
        .is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Smallest eigenvalue of the full block.
    fn min_eig<const NX: usize, const NU: usize>(
        Q: &SMatrix<f64, NX, NX>,
        S: &SMatrix<f64, NU, NX>,
        R: &SMatrix<f64, NU, NU>,
    ) -> f64 {
        let n = NX + NU;
        let h = nalgebra::DMatrix::from_fn(n, n, |i, j| match (i < NX, j < NX) {
            (true, true) => Q[(i, j)],
            (true, false) => S[(j - NX, i)],
            (false, true) => S[(i - NX, j)],
            (false, false) => R[(i - NX, j - NX)],
        });
        h.symmetric_eigenvalues().min()
    }

    #[test]
    fn convex_block_is_untouched() {
        let mut c = Clipper::<2, 1>::new();
        let full = ([[true; 2]; 2], [[true; 2]; 1], [[true; 1]; 1]);
        let (mut Q, mut S, mut R) = (
            SMatrix::<f64, 2, 2>::new(2.0, 0.5, 0.5, 1.0),
            SMatrix::<f64, 1, 2>::new(0.1, 0.2),
            SMatrix::<f64, 1, 1>::new(3.0),
        );
        let before = (Q, S, R);
        assert!(c.convexify((&full.0, &full.1, &full.2), &mut Q, &mut S, &mut R, 1e-8));
        assert_eq!((Q, S, R), before);
    }

    #[test]
    fn negative_curvature_is_clipped_to_reg_and_nothing_else_moves() {
        // x0 has curvature -1e17 (sqrt near 0), x1 and the control are convex and decoupled.
        let mut c = Clipper::<2, 1>::new();
        let pat = (
            [[true, false], [false, true]],
            [[false; 2]; 1],
            [[true; 1]; 1],
        );
        let (mut Q, mut S, mut R) = (
            SMatrix::<f64, 2, 2>::new(-1e17, 0.0, 0.0, 4.0),
            SMatrix::<f64, 1, 2>::zeros(),
            SMatrix::<f64, 1, 1>::new(0.02),
        );
        assert!(c.convexify((&pat.0, &pat.1, &pat.2), &mut Q, &mut S, &mut R, 1e-8));
        assert_eq!(Q[(0, 0)], 1e-8);
        assert_eq!((Q[(0, 1)], Q[(1, 0)], Q[(1, 1)]), (0.0, 0.0, 4.0));
        assert_eq!(R[(0, 0)], 0.02);
        assert_eq!(S, SMatrix::<f64, 1, 2>::zeros());
    }

    #[test]
    fn coupled_indefinite_block_keeps_its_convex_part() {
        // Eigenvalues of [[1, 2], [2, 1]] are 3 and -1: the clipped block is 3 v v' + reg w w'.
        let mut c = Clipper::<2, 0>::new();
        let pat = ([[true; 2]; 2], [[false; 2]; 0], [[false; 0]; 0]);
        let mut Q = SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0);
        let (mut S, mut R) = (SMatrix::<f64, 0, 2>::zeros(), SMatrix::<f64, 0, 0>::zeros());
        let reg = 1e-6;
        assert!(c.convexify((&pat.0, &pat.1, &pat.2), &mut Q, &mut S, &mut R, reg));
        let want = (3.0 + reg) / 2.0;
        let off = (3.0 - reg) / 2.0;
        assert!((Q[(0, 0)] - want).abs() < 1e-12 && (Q[(1, 1)] - want).abs() < 1e-12);
        assert!((Q[(0, 1)] - off).abs() < 1e-12 && (Q[(1, 0)] - off).abs() < 1e-12);
        assert!((min_eig(&Q, &S, &R) - reg).abs() < 1e-12);
    }

    #[test]
    fn state_control_coupling_is_clipped_jointly() {
        let mut c = Clipper::<1, 1>::new();
        let pat = ([[true]], [[true]], [[true]]);
        // [[1, 3], [3, 1]]: R and the Schur complement 1 - 9 < 0.
        let (mut Q, mut S, mut R) = (
            SMatrix::<f64, 1, 1>::new(1.0),
            SMatrix::<f64, 1, 1>::new(3.0),
            SMatrix::<f64, 1, 1>::new(1.0),
        );
        assert!(c.convexify((&pat.0, &pat.1, &pat.2), &mut Q, &mut S, &mut R, 1e-4));
        assert!((min_eig(&Q, &S, &R) - 1e-4).abs() < 1e-12);
        assert!(
            (Q[(0, 0)] + S[(0, 0)] - 4.0).abs() < 1e-12,
            "eigenvalue 4 kept"
        );
    }

    #[test]
    fn non_finite_block_is_refused() {
        let mut c = Clipper::<1, 1>::new();
        let pat = ([[true]], [[true]], [[true]]);
        let (mut Q, mut S, mut R) = (
            SMatrix::<f64, 1, 1>::new(f64::NAN),
            SMatrix::<f64, 1, 1>::zeros(),
            SMatrix::<f64, 1, 1>::new(1.0),
        );
        assert!(!c.convexify((&pat.0, &pat.1, &pat.2), &mut Q, &mut S, &mut R, 1e-8));
    }
}

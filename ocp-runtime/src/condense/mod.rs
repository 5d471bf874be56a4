//! Condensing: the state steps are eliminated with the linearised dynamics, defects included,
//!
//! ```text
//! dx_0 given,   dx_{k+1} = A_k dx_k + B_k du_k + c_k
//! dx_k = sum_{j<k} G_{k,j} du_j + xi_k,   G_{k+1,j} = A_k G_{k,j},  G_{k+1,k} = B_k,
//!                                          xi_{k+1} = A_k xi_k + c_k,  xi_0 = dx_0
//! ```
//!
//! leaving a dense QP in the control steps only, its variables stage `N - 1` first. The
//! Hessian, or for the dense solver directly its Cholesky factor (the Riccati recursion on the
//! same pass, which saves the solver the `(N NU)^3 / 3` flops of factorising it), comes from one
//! backward pass ([`hessian`]): with `W_N = Q_N`, `W_k = Q_k + A_k' W_{k+1} A_k` and
//! `F_k = B_k' W_{k+1} A_k + S_k`, `H_{j,j} = R_j + B_j' W_{j+1} B_j` and, for `i > j`,
//! `H_{i,j} = F_i A_{i-1} .. A_{j+1} B_j`, the rows `F_i A_{i-1} .. A_{j+1}` of all `i > j`
//! stacked and multiplied by `[A_j B_j]` once per stage. Each group of states and controls that
//! neither the dynamics nor the cost couple (one robot each, say) has its own pass, so the
//! zero blocks between groups cost nothing. It needs no `G`; the sensitivities are formed (on
//! their sparsity pattern) only when some constraint row depends on the states.
//! Everything that depends on `dx_0` (gradient and constraint bounds) is split off, so the
//! real-time iteration prepares the matrices before the state is known. Only the constraint rows
//! the solver selects are condensed, in its order; rows it adds later are appended.
//!
//! Work, in multiply-adds per group (`NX`, `NU` its sizes, `NXU = NX + NU`): the backward
//! pass `N (NX^2 NXU + NXU^2 NX)` for `W`, `F` and the diagonal blocks, and about
//! `N^2 / 2 NU NX NXU` for the stacked rows and the blocks below the diagonal, divided by up to
//! `p NXU / (NX + p NU)` when the stages go in blocks of `p` ([`hessian`]); `G`, when needed,
//! one sparse `A_k G_{k,j}` per block. On the chain of masses with `M = 5`, `N = 80`
//! (`NX = 33`, `NU = 3`, no state rows) that is 6.6 M multiply-adds for the backward pass and
//! 5.8 M for the rows (blocks of 8 stages; 11.3 M stage by stage), 25 Mflop in all. The sparse
//! sensitivity form this replaced (`G` for every block, then
//! `P_{k,j} = Q_k G_{k,j} + A_k' P_{k+1,j}`) did 6.1 M multiply-adds for `G` in 39 ms and about
//! 7 M for the Hessian in 46 ms (0.3 Gflop/s); the backward pass stage by stage did 36 Mflop in
//! 2.6-3.4 ms on one core, 10-14 Gflop/s, a third of the core's AVX2 peak (2.45 GHz x 16 flop
//! per cycle = 39 Gflop/s). The gradient for `dx_0`, `O(N NX^2)`, is part of the feedback.
//!
//! The factor costs the pass `N (NU^3 / 6 + NU^2 NX / 2 + NU NX^2)` multiply-adds more (0.3 M
//! on the chain above) and saves the dense solver its Cholesky factorisation of `H`,
//! `(N NU)^3 / 6` = 2.3 M multiply-adds there, in every QP of the feedback or of a full SQP
//! iteration. Measured per real-time iteration (CPU time, best of four on a shared machine):
//! 1.49 to 1.41 ms at `M = 5`, `N = 80`, 0.80 to 0.70 ms at `M = 3`, `N = 80`, unchanged at
//! `N = 20` (0.15 and 0.29 ms), where the factorisation was small; the instructions executed
//! fell by 7 % and 15 % at `N = 80` and rose by 0.1-1.2 % at `N = 20`.

mod hessian;
mod numeric;
mod symbolic;
#[cfg(test)]
mod tests;

pub(crate) use numeric::{Condenser, gemv};
pub(crate) use symbolic::Patterns;

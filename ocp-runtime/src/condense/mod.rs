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
//! one sparse `A_k G_{k,j}` per block. The gradient for `dx_0`, `O(N NX^2)`, is part of the
//! feedback. The factor costs the pass `N (NU^3 / 6 + NU^2 NX / 2 + NU NX^2)` multiply-adds more
//! and saves the dense solver its Cholesky factorisation of `H`, `(N NU)^3 / 6`, in every QP of
//! the feedback or of a full SQP iteration. The counts on the chain of masses and the timings
//! are in the repository's [`docs/performance.md`](../docs/performance.md#condensing).

mod hessian;
mod numeric;
mod symbolic;
#[cfg(test)]
mod tests;

pub(crate) use numeric::{Condenser, gemv, gemv_t};
pub(crate) use symbolic::{Patterns, components};

//! Condensing: the state steps are eliminated with the linearised dynamics, defects included,
//!
//! ```text
//! dx_0 given,   dx_{k+1} = A_k dx_k + B_k du_k + c_k
//! dx_k = sum_{j<k} G_{k,j} du_j + xi_k,   G_{k+1,j} = A_k G_{k,j},  G_{k+1,k} = B_k,
//!                                          xi_{k+1} = A_k xi_k + c_k,  xi_0 = dx_0
//! ```
//!
//! leaving a dense QP in the control steps only. The Hessian blocks come from a backward
//! recursion, `O(N^2)` block products: with `P_{N,j} = Q_N G_{N,j}` and
//! `P_{k,j} = Q_k G_{k,j} + A_k' P_{k+1,j}`,
//! `H_{k,j} = B_k' P_{k+1,j} + S_k G_{k,j}` for `k > j` and `H_{j,j} = R_j + B_j' P_{j+1,j}`.
//! Everything that depends on `dx_0` (gradient and constraint bounds) is split off, so the
//! real-time iteration prepares the matrices before the state is known. Only the constraint rows
//! the solver selects are condensed, in its order; rows it adds later are appended.

mod numeric;
mod symbolic;

pub(crate) use numeric::Condenser;
pub(crate) use symbolic::Patterns;

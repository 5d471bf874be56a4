//! The solver's integration tests, in one binary: linear-quadratic problems against the
//! Riccati recursion, nonlinear problems with both backends, the real-time iteration, the
//! exact Hessian, every error path, and the allocation-free solves. The paper's three-robot
//! problem is tested in `ocp-tests` with the `formation` crate's declaration.
#![allow(non_snake_case)]

mod counting;
mod models;

mod alloc;
mod errors;
mod exact_hessian;
mod lq;
mod nonlinear;
mod qp_alloc;
mod rti;

//! The solver's integration tests, in one binary: linear-quadratic problems against the
//! Riccati recursion, nonlinear problems with both backends, the real-time iteration, the
//! exact Hessian, every error path, the allocation-free solves, the Riccati interior point as
//! the SQP's QP backend, soft rows with every backend, the dense QP on nearly parallel rows,
//! the convex part of the rows' curvature, the `Mpc` trait over two problems, and the array
//! forms and `try_solver_with`. The paper's three-robot problem is tested in `ocp-tests` with
//! the `formation` crate's declaration.
#![allow(non_snake_case)]

mod counting;
mod models;

mod alloc;
mod dense_parallel_rows;
mod errors;
mod exact_hessian;
mod interior_point;
mod lq;
mod mpc;
mod nonlinear;
mod qp_alloc;
mod riccati;
mod row_curvature;
mod rti;
mod soft_backends;
mod typed;

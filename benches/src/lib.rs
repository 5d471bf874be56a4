//! Problems and set-ups shared by the benchmarks.

pub mod central;
pub mod chain;
pub mod grid;
pub mod quadrotor;

//! Runtime of the `ocp!` optimal-control toolchain.
#![allow(missing_docs)]

mod condense;
pub mod error;
pub mod options;
pub mod problem;
pub mod qp;
pub mod solver;
mod sparse;
mod stage;

pub use error::Error;
pub use nalgebra;
pub use ocp_macros::ocp;
pub use options::{QpBackend, SqpOptions};
pub use problem::{ConstraintKind, Problem, SimpleBound};
pub use solver::{Kkt, SolveReport, SolveStatus, Solver};

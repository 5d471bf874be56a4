//! Integration tests of generated models: every derivative against finite differences, every
//! value against a hand-written model, the integrators against hand-written ones, and the
//! structural constants against the numbers. One file per model class.
// Index loops mirror the math (`a[i][j]`, row `r` of robot `i`), as in the generated code.
#![allow(clippy::needless_range_loop)]

mod oracle;

mod all_functions;
mod between;
mod centralized;
mod chain;
mod constants;
mod convex_qp;
mod design_example;
mod failures;
mod fleet;
mod grid;
mod implicit;
mod infeasible;
mod integrators;
mod lets;
mod lints;
mod long;
mod lsq;
mod mhe;
mod non_finite;
mod param_bounds;
mod primal_dual;
mod random_models;
mod repeated;
mod soft;
mod trajectory;
mod unicycle;
mod warm_start;

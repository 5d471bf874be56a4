//! Hygiene: the user's crate denies every warning and missing docs, and shadows the prelude and
//! the names the generated code uses internally; `ocp!` must still expand to clean code.
#![deny(warnings)]
#![deny(missing_docs)]
#![allow(non_camel_case_types, non_upper_case_globals, dead_code)]

use ocp_runtime::ocp;

/// Shadows the prelude's `Result`.
pub type Result = ();
/// Shadows `Ok`.
pub struct Ok;
/// Shadows `Err`.
pub struct Err;
/// Shadows `Vec`.
pub struct Vec;
/// Shadows `Option`.
pub struct Option;
/// Shadows `Some`.
pub struct Some;
/// Shadows `None`.
pub struct None;
/// Shadows `Box`.
pub struct Box;
/// Shadows `String`.
pub struct String;
/// Shadows `Default`.
pub trait Default {}
/// Shadows `Clone`.
pub trait Clone {}
/// Shadows `Copy`.
pub trait Copy {}
/// Shadows `Debug`.
pub trait Debug {}
/// Shadows `Into`.
pub trait Into {}
/// Shadows `Drop`.
pub trait Drop {}
/// Shadows the primitive `f64` in the type namespace.
pub mod f64 {}
/// Shadows the primitive `usize`.
pub struct usize;
/// Shadows the primitive `bool`.
pub struct bool;
/// Shadows the primitive `str`.
pub struct str;
/// A local module named like the `core` crate.
pub mod core {}
/// A local module named like the runtime's re-export.
pub mod nalgebra {}
/// Named like the runtime's items.
pub struct Problem;
/// Named like the runtime's solver.
pub struct Solver;
/// Named like the runtime's options.
pub struct SqpOptions;
/// Shadows `unreachable!`.
#[macro_export]
macro_rules! unreachable {
    () => {
        compile_error!("the user's `unreachable!` was used")
    };
}
/// Shadows `f64::sin` as a free function.
pub fn sin() {}
/// Shadows `f64::cos` as a free function.
pub fn cos() {}
/// Shadows `f64::sqrt` as a free function.
pub fn sqrt() {}
/// Shadows `f64::powi` as a free function.
pub fn powi() {}
/// Shadows `f64::powf` as a free function.
pub fn powf() {}
/// Shadows `f64::exp` as a free function.
pub fn exp() {}
/// Shadows `f64::atan2` as a free function.
pub fn atan2() {}
/// Shadows `f64::hypot` as a free function.
pub fn hypot() {}
/// A free function named like the DSL's `sq`.
pub fn sq() {}
/// Constants named like the generated arguments: as patterns they would break a binding.
pub const x: i32 = 1;
/// Named like the controls argument.
pub const u: i32 = 2;
/// Named like the params argument.
pub const p: i32 = 3;
/// Named like a generated temporary.
pub const t0: i32 = 4;
/// Named like a generated temporary.
pub const t5: i32 = 5;
/// Named like a generated temporary.
pub const t10: i32 = 6;
/// Named like the Jacobian locals.
pub const a: i32 = 7;
/// Named like the Jacobian locals.
pub const b: i32 = 8;
/// Named like the constraint argument.
pub const g: i32 = 9;
/// Named like the gradient arguments.
pub const gx: i32 = 10;
/// Named like the gradient arguments.
pub const gu: i32 = 11;
/// Named like the bound arguments.
pub const lo: i32 = 12;
/// Named like the bound arguments.
pub const hi: i32 = 13;
/// Named like the next-state argument.
pub const next: i32 = 14;
/// Named like the options argument.
pub const options: i32 = 15;
/// Unit structs named like the matrix arguments: as patterns they would break a binding.
pub struct A;
/// Named like `B`.
pub struct B;
/// Named like `Q`.
pub struct Q;
/// Named like `S`.
pub struct S;
/// Named like `R`.
pub struct R;
/// Named like `Cx`.
pub struct Cx;
/// Named like `Cu`.
pub struct Cu;

ocp! {
    /// A problem that uses every section and a function of every kind.
    pub problem Hygienic {
        const K = 2;
        const RC = 0.25;
        states   [px, py, theta; K];
        controls [v, omega; K];
        params   [xr, yr];
        horizon  5;
        dt       0.1;
        integrator rk4(steps = 2);
        dynamics {
            for i in 0..K {
                dot(px[i])    = v[i] * cos(theta[i]);
                dot(py[i])    = v[i] * theta[i].sin();
                dot(theta[i]) = omega[i] + 0.1 * sqrt(1.0 + sq(px[i])) - 0.1 * exp(0.0 * py[i]);
            }
        }
        minimize {
            for i in 0..K {
                stage += sq(px[i] - xr) + powi(py[i] - yr, 2) + sq(v[i]) + sq(omega[i]);
                terminal += sq(px[i] - xr) + hypot(py[i], 1.0) + atan2(theta[i], 2.0)
                          + px[i].powf(2.0);
            }
        }
        subject_to {
            for i in 0..K {
                v[i] in -1.0..=1.0;
                omega[i] in -xr..=xr;
                px[i] >= 0.0;
            }
            for i in 0..K, j in (i + 1)..K {
                sq(px[i] - px[j]) + sq(py[i] - py[j]) >= sq(2.0 * RC);
            }
        }
        terminal_constraints {
            px[0] <= 10.0;
        }
    }

    /// A private problem that the crate never uses must not warn either.
    problem Unused {
        states [s];
        controls [c];
        horizon 2;
        dt 1.0;
        dynamics { dot(s) = c; }
        minimize { stage += sq(c); }
    }
}

fn main() {
    let f = Hygienic::ode(&[0.0; 6], &[0.0; 4], &[0.0; 2]);
    let stepped = Hygienic::discrete_dynamics(&[0.0; 6], &[0.0; 4], &[0.0; 2]);
    let (ja, jb) = Hygienic::discrete_dynamics_jacobian(&[0.0; 6], &[0.0; 4], &[0.0; 2]);
    let _solver: HygienicSolver = Hygienic::solver();
    let _ = (f, stepped, ja, jb);
}

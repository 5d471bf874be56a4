//! The `ocp!` macro: a nonlinear optimal control problem written symbolically, compiled to
//! straight-line Rust with exact derivatives. Use it through `ocp-runtime`, which re-exports it,
//! documents the language and provides the solver the generated code plugs into.
//!
//! ```
//! use ocp_runtime::ocp;
//!
//! ocp! {
//!     /// A pendulum on a cart, swung by the cart's force.
//!     pub problem Pendulum {
//!         states [phi, w];
//!         controls [f];
//!         horizon 20;
//!         dt 0.05;
//!         integrator rk4(steps = 2);
//!         dynamics {
//!             dot(phi) = w;
//!             dot(w) = -9.81 * sin(phi) + f * phi.cos();
//!         }
//!         minimize {
//!             stage += sq(phi) + 0.1 * sq(w) + 0.01 * sq(f);
//!         }
//!         subject_to {
//!             f in -2.0..=2.0;
//!         }
//!     }
//! }
//!
//! // The exact Jacobian of one integrator step, generated at compile time, against a central
//! // difference of the step itself.
//! let (x, u) = ([0.3, -0.2], [0.5]);
//! let (a, _b) = Pendulum::discrete_dynamics_jacobian(&x, &u, &[]);
//! let h = 1e-6;
//! let plus = Pendulum::discrete_dynamics(&[x[0] + h, x[1]], &u, &[]);
//! let minus = Pendulum::discrete_dynamics(&[x[0] - h, x[1]], &u, &[]);
//! for i in 0..2 {
//!     assert!((a[i][0] - (plus[i] - minus[i]) / (2.0 * h)).abs() < 1e-8);
//! }
//! ```

mod ast;
mod between;
mod builtins;
mod check;
mod ctxt;
mod differentiate;
mod discretize;
mod emit;
mod expand;
#[cfg(test)]
mod fuzz;
mod graph;
mod kw;
mod lower;

/// Declares one or more optimal control problems; see the `ocp-runtime` crate for the language.
///
/// `let name = e;` names an expression (at problem level, visible in every block, or in a
/// block or loop body, visible in the rest of it; `let name[i] = e;` inside `for i in a..b`
/// defines the family `name[a..b]`): names are substituted, never variables of the
/// optimisation. `stage += lsq(r1, r2, …);` (and `terminal +=`) adds `1/2 sum r_i^2` with the
/// Gauss-Newton Hessian `J'J`, also under `hessian exact;`.
///
/// A problem's `const`s become associated constants of its type (`Name::RC`, as `f64`), except
/// those named like a generated item (`N`, `DT`, `NX`, `solver`, …). A problem without
/// `minimize` (or with an empty one) is a feasibility problem: the solver looks for any
/// trajectory that satisfies the dynamics and constraints. Generated code names the runtime
/// `::ocp_runtime`; a crate that re-exports `ocp!` from a macro of its own names its path with
/// `#[ocp(crate = path)]` on the problem (`$crate::ocp_runtime`, `::my_crate::ocp_runtime`,
/// `crate::…`, or relative to the invocation's module; also as a string, as serde's
/// `#[serde(crate = "…")]`). Problems that are certainly wrong are compile errors, among them
/// constant bounds with no value between them, contradictory constraints on one expression,
/// a division by zero, a constant outside a function's domain (`sqrt(-1.0)`, `ln(0.0)`), and a
/// horizon whose solver would need more than 4 GiB.
#[proc_macro]
pub fn ocp(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    expand::expand(input.into()).into()
}

//! The oracles every model is checked against: central finite differences of the generated
//! values for every generated derivative, hand-written evaluations for the values, hand-written
//! integrators for the discrete map, and the written entries for the sparsity patterns.
//!
//! Tolerances are relative with a unit floor: `|exact - oracle| <= tol * (1 + |exact|)`.
//!
//! Here the shared tolerances, types and comparisons and the `oracle_tests!` battery; the
//! checks of the derivatives are in `derivatives`, those of the values, the integrator and the
//! declared structure in `model`.
#![allow(non_snake_case)]

use ocp_runtime::nalgebra::{SMatrix, SVector};
use rand::SeedableRng;
use rand::rngs::StdRng;

/// Tolerance of derivatives against central finite differences.
pub const FD_TOL: f64 = 1e-6;
/// Tolerance of generated values against hand-written ones (the operations may be reordered).
pub const VALUE_TOL: f64 = 1e-12;
/// Tolerance of the generated integrator map against a hand-written one of the same `ode`.
pub const MAP_TOL: f64 = 1e-14;
/// Random points per check.
pub const POINTS: usize = 200;

/// A function of a stage point, as generated on plain arrays.
pub type StageFn<const NX: usize, const NU: usize, const NP: usize, Out> =
    fn(&[f64; NX], &[f64; NU], &[f64; NP]) -> Out;

/// A function of the params giving the lower and upper bounds of `N` rows.
pub type BoundsFn<const NP: usize, const N: usize> = fn(&[f64; NP]) -> ([f64; N], [f64; N]);

/// The row-major Jacobians `(a, b)` of the discrete dynamics.
pub type Jacobians<const NX: usize, const NU: usize> = ([[f64; NX]; NX], [[f64; NU]; NX]);

/// A point `(x, u, p)`.
pub type Point<const NX: usize, const NU: usize, const NP: usize> =
    ([f64; NX], [f64; NU], [f64; NP]);

/// Draws a random point in the model's domain.
pub type Sampler<const NX: usize, const NU: usize, const NP: usize> =
    fn(&mut StdRng) -> Point<NX, NU, NP>;

/// The inherent functions `ocp!` generates on plain arrays.
pub struct Inherent<const NX: usize, const NU: usize, const NP: usize> {
    pub ode: StageFn<NX, NU, NP, [f64; NX]>,
    pub discrete_dynamics: StageFn<NX, NU, NP, [f64; NX]>,
    pub discrete_dynamics_jacobian: StageFn<NX, NU, NP, Jacobians<NX, NU>>,
}

/// The same model written by hand, the oracle of the values.
pub struct Hand<const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
{
    pub ode: StageFn<NX, NU, NP, [f64; NX]>,
    pub stage: StageFn<NX, NU, NP, f64>,
    pub terminal: fn(&[f64; NX], &[f64; NP]) -> f64,
    pub constraints: StageFn<NX, NU, NP, [f64; NC]>,
    pub bounds: BoundsFn<NP, NC>,
    pub terminal_constraints: fn(&[f64; NX], &[f64; NP]) -> [f64; NT],
    pub terminal_bounds: BoundsFn<NP, NT>,
}

/// The declared integrator.
#[derive(Clone, Copy, Debug)]
pub enum Method {
    Rk4,
    Euler,
}

pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// Asserts `|exact - oracle| <= tol * (1 + |exact|)`, naming what is compared.
#[track_caller]
pub fn assert_close(label: &str, exact: f64, oracle: f64, tol: f64) {
    let err = (exact - oracle).abs();
    assert!(
        exact.is_finite() && oracle.is_finite() && err <= tol * (1.0 + exact.abs()),
        "{label}: generated {exact:e}, oracle {oracle:e}, error {err:e} above {tol:e}"
    );
}

fn step(v: f64) -> f64 {
    1e-5 * (1.0 + v.abs())
}

/// Central differences `J[i][j] = d f_i / d z_j` of `f` at `z`.
pub fn fd<const N: usize, const M: usize>(
    f: impl Fn(&[f64; N]) -> [f64; M],
    z: &[f64; N],
) -> [[f64; N]; M] {
    let mut J = [[0.0; N]; M];
    for j in 0..N {
        let h = step(z[j]);
        let (mut zp, mut zm) = (*z, *z);
        zp[j] += h;
        zm[j] -= h;
        let (fp, fm) = (f(&zp), f(&zm));
        for i in 0..M {
            J[i][j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    J
}

fn sv<const N: usize>(a: &[f64; N]) -> SVector<f64, N> {
    SVector::from(*a)
}

fn arr<const N: usize>(v: &SVector<f64, N>) -> [f64; N] {
    v.clone_owned().into()
}

fn nan_matrix<const R: usize, const C: usize>() -> SMatrix<f64, R, C> {
    SMatrix::from_element(f64::NAN)
}

/// Compares a generated matrix entry by entry with an oracle `[[f64; C]; R]`.
#[track_caller]
fn assert_matrix<const R: usize, const C: usize>(
    label: &str,
    exact: &SMatrix<f64, R, C>,
    oracle: &[[f64; C]; R],
    tol: f64,
) {
    for i in 0..R {
        for j in 0..C {
            assert_close(
                &format!("{label}[{i}][{j}]"),
                exact[(i, j)],
                oracle[i][j],
                tol,
            );
        }
    }
}

/// A model's `discrete_dynamics`: `(x, u, p) -> x+`.
pub type Map<const NX: usize, const NU: usize, const NP: usize> =
    fn(&[f64; NX], &[f64; NU], &[f64; NP]) -> [f64; NX];

/// Checks `discrete_dynamics_jacobian` (`jac`) against central differences of
/// `discrete_dynamics` (`map`) at [`POINTS`] random points of `sample`.
pub fn check_map_jacobians<const NX: usize, const NU: usize, const NP: usize>(
    label: &str,
    map: Map<NX, NU, NP>,
    jac: fn(&[f64; NX], &[f64; NU], &[f64; NP]) -> Jacobians<NX, NU>,
    sample: impl Fn(&mut StdRng) -> Point<NX, NU, NP>,
    seed: u64,
) {
    let mut rng = rng(seed);
    for _ in 0..POINTS {
        let (x, u, p) = sample(&mut rng);
        let (a, b) = jac(&x, &u, &p);
        let fa = fd(|x| map(x, &u, &p), &x);
        let fb = fd(|u| map(&x, u, &p), &u);
        for i in 0..NX {
            for j in 0..NX {
                assert_close(&format!("{label} a[{i}][{j}]"), a[i][j], fa[i][j], FD_TOL);
            }
            for j in 0..NU {
                assert_close(&format!("{label} b[{i}][{j}]"), b[i][j], fb[i][j], FD_TOL);
            }
        }
    }
}

mod derivatives;
mod model;

pub use derivatives::{
    check_constraint_derivatives, check_dynamics_derivatives, check_stage_cost_derivatives,
    check_terminal_cost_derivatives,
};
pub use model::{check_integrator, check_kinds, check_sparsity, check_values, integrate};

/// The standard battery of oracle tests for one model, as `#[test]` functions.
#[macro_export]
macro_rules! oracle_tests {
    (
        model: $P:ident,
        sample: $sample:expr,
        hand: $hand:expr,
        integrator: $method:expr, $steps:expr,
        seed: $seed:expr $(,)?
    ) => {
        fn inherent() -> $crate::oracle::Inherent<{ $P::NX }, { $P::NU }, { $P::NP }> {
            $crate::oracle::Inherent {
                ode: $P::ode,
                discrete_dynamics: $P::discrete_dynamics,
                discrete_dynamics_jacobian: $P::discrete_dynamics_jacobian,
            }
        }

        #[test]
        fn dynamics_jacobians_match_finite_differences() {
            $crate::oracle::check_dynamics_derivatives::<$P, _, _, _, _, _>(
                stringify!($P),
                &inherent(),
                $sample,
                $seed,
            );
        }

        #[test]
        fn stage_cost_derivatives_match_finite_differences() {
            $crate::oracle::check_stage_cost_derivatives::<$P, _, _, _, _, _>(
                stringify!($P),
                $sample,
                $seed + 1,
            );
        }

        #[test]
        fn terminal_cost_derivatives_match_finite_differences() {
            $crate::oracle::check_terminal_cost_derivatives::<$P, _, _, _, _, _>(
                stringify!($P),
                $sample,
                $seed + 2,
            );
        }

        #[test]
        fn constraint_jacobians_match_finite_differences() {
            $crate::oracle::check_constraint_derivatives::<$P, _, _, _, _, _>(
                stringify!($P),
                $sample,
                $seed + 3,
            );
        }

        #[test]
        fn values_match_the_hand_written_model() {
            $crate::oracle::check_values::<$P, _, _, _, _, _>(
                stringify!($P),
                &inherent(),
                &$hand,
                $sample,
                $seed + 4,
            );
        }

        #[test]
        fn integrator_matches_a_hand_written_one() {
            $crate::oracle::check_integrator(
                stringify!($P),
                &inherent(),
                $hand.ode,
                ($method, $steps, $P::DT),
                $sample,
                $seed + 5,
            );
        }

        #[test]
        fn sparsity_patterns_are_the_nonzero_entries() {
            $crate::oracle::check_sparsity::<$P, _, _, _, _, _>(
                stringify!($P),
                &inherent(),
                $sample,
                $seed + 6,
            );
        }
    };
}

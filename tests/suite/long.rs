//! Models whose generated functions are longer than one chunk of straight-line code (the macro
//! cuts such a body into nested functions that pass values through an array): `Long`, with a
//! 40-step RK4 map and costs of 600 terms, against finite differences and the same model
//! written by hand; `LongExact`, with `hessian exact;`, whose Lagrangian Hessians (which read
//! the multipliers in every chunk) match finite differences of its exact gradients; and a
//! solve of each.

use crate::oracle::{FD_TOL, Hand, Method, Point, assert_close, rng};
use ocp_runtime::nalgebra::{SMatrix, SVector};
use ocp_runtime::{ConstraintKind, HessianApprox, Problem, SolveStatus, SqpOptions, ocp};
use rand::Rng;
use rand::rngs::StdRng;

const INF: f64 = f64::INFINITY;

/// Terms of each cost loop.
const K: usize = 600;

ocp! {
    /// Functions longer than one chunk: the RK4 map of 40 steps, its sensitivities, and costs
    /// of 600 terms with their derivatives.
    problem Long {
        const K = 600;
        states [a, b, c];
        controls [u];
        params [k];
        horizon 5;
        dt 0.1;
        integrator rk4(steps = 40);
        dynamics {
            dot(a) = b;
            dot(b) = k * sin(a) * cos(c) - 0.1 * b + u;
            dot(c) = cos(a + b) * u - sin(c);
        }
        minimize {
            for i in 0..K {
                stage += 0.001 * sq(a - i * 0.001) * (1.0 + sq(b)) + 0.0001 * cos(c + i * 0.01) * u;
                terminal += 0.001 * sq(a - i * 0.002) * exp(0.1 * b);
            }
            stage += sq(u);
        }
        subject_to {
            u in -1.0..=1.0;
            sin(a) * b + c * u <= 2.0;
        }
    }
}

fn sample(rng: &mut StdRng) -> Point<3, 1, 1> {
    let mut r = || rng.gen_range(-1.0..1.0);
    let x = [r(), r(), r()];
    let u = [r()];
    (x, u, [rng.gen_range(0.5..1.5)])
}

fn ode(x: &[f64; 3], u: &[f64; 1], p: &[f64; 1]) -> [f64; 3] {
    let ([a, b, c], [u], [k]) = (*x, *u, *p);
    [
        b,
        k * a.sin() * c.cos() - 0.1 * b + u,
        (a + b).cos() * u - c.sin(),
    ]
}

fn stage(x: &[f64; 3], u: &[f64; 1], _: &[f64; 1]) -> f64 {
    let ([a, b, c], [u]) = (*x, *u);
    let terms: f64 = (0..K)
        .map(|i| {
            let i = i as f64;
            0.001 * (a - i * 0.001).powi(2) * (1.0 + b * b) + 0.0001 * (c + i * 0.01).cos() * u
        })
        .sum();
    terms + u * u
}

fn terminal(x: &[f64; 3], _: &[f64; 1]) -> f64 {
    let [a, b, _] = *x;
    (0..K)
        .map(|i| 0.001 * (a - i as f64 * 0.002).powi(2) * (0.1 * b).exp())
        .sum()
}

const HAND: Hand<3, 1, 1, 2, 0> = Hand {
    ode,
    stage,
    terminal,
    constraints: |x, u, _| [u[0], x[0].sin() * x[1] + x[2] * u[0]],
    bounds: |_| ([-1.0, -INF], [1.0, 2.0]),
    terminal_constraints: |_, _| [],
    terminal_bounds: |_| ([], []),
};

crate::oracle_tests! {
    model: Long,
    sample: sample,
    hand: HAND,
    integrator: Method::Rk4, 40,
    seed: 1700,
}

ocp! {
    /// The Lagrangian Hessians longer than one chunk: costs of 1500 terms, a nonlinear path
    /// row and a terminal row, under `hessian exact;`.
    problem LongExact {
        const K = 1500;
        states [a, b];
        controls [u];
        horizon 5;
        dt 0.1;
        integrator euler;
        hessian exact;
        dynamics {
            dot(a) = b * cos(a);
            dot(b) = u - sin(a) * b;
        }
        minimize {
            for i in 0..K {
                stage += 0.001 * sq(a - i * 0.001) * sin(b + u);
                terminal += 0.001 * sq(a - i * 0.002) * cos(b);
            }
            stage += sq(u);
        }
        subject_to {
            u in -1.0..=1.0;
            sin(a) * u + sq(b) <= 1.0;
        }
        terminal_constraints {
            a * b <= 5.0;
        }
    }
}

type P = LongExact;
type V<const N: usize> = SVector<f64, N>;

/// The gradient in `(x, u)` of the stage Lagrangian `l + lam' F + mu' g`, from the generated
/// exact first derivatives.
fn stage_gradient(z: &[f64; 3], lam: &V<2>, mu: &V<2>) -> [f64; 3] {
    let (x, u, p) = (V::<2>::new(z[0], z[1]), V::<1>::new(z[2]), V::<0>::zeros());
    let (mut gx, mut gu) = (V::<2>::zeros(), V::<1>::zeros());
    <P as Problem<2, 1, 0, 2, 1>>::stage_cost_grad(&x, &u, &p, &mut gx, &mut gu);
    let (mut next, mut a, mut b) = (V::<2>::zeros(), SMatrix::zeros(), SMatrix::zeros());
    <P as Problem<2, 1, 0, 2, 1>>::dynamics_sens(&x, &u, &p, &mut next, &mut a, &mut b);
    let (mut g, mut cx, mut cu) = (V::<2>::zeros(), SMatrix::zeros(), SMatrix::zeros());
    <P as Problem<2, 1, 0, 2, 1>>::constraints_jac(&x, &u, &p, &mut g, &mut cx, &mut cu);
    let gx = gx + a.transpose() * lam + cx.transpose() * mu;
    let gu = gu + b.transpose() * lam + cu.transpose() * mu;
    [gx[0], gx[1], gu[0]]
}

/// The gradient in `x` of the terminal Lagrangian `m + mu' g(x, 0) + mu_t' g_N`, where only
/// the path rows on states hold at `N` (here none: the rows read the control).
fn terminal_gradient(z: &[f64; 2], mu: &V<2>, mu_t: &V<1>) -> [f64; 2] {
    let kinds = <P as Problem<2, 1, 0, 2, 1>>::CONSTRAINT_KINDS;
    let mu = V::<2>::from_fn(|i, _| {
        if kinds[i] == ConstraintKind::State {
            mu[i]
        } else {
            0.0
        }
    });
    let (x, u, p) = (V::<2>::new(z[0], z[1]), V::<1>::zeros(), V::<0>::zeros());
    let mut gx = V::<2>::zeros();
    <P as Problem<2, 1, 0, 2, 1>>::terminal_cost_grad(&x, &p, &mut gx);
    let (mut g, mut cx, mut cu) = (V::<2>::zeros(), SMatrix::zeros(), SMatrix::zeros());
    <P as Problem<2, 1, 0, 2, 1>>::constraints_jac(&x, &u, &p, &mut g, &mut cx, &mut cu);
    let (mut gt, mut tx) = (V::<1>::zeros(), SMatrix::zeros());
    <P as Problem<2, 1, 0, 2, 1>>::terminal_constraints_jac(&x, &p, &mut gt, &mut tx);
    let gx = gx + cx.transpose() * mu + tx.transpose() * mu_t;
    [gx[0], gx[1]]
}

/// Column `j` of the Jacobian of `f` at `z` by central differences.
fn fd_column<const N: usize>(
    f: impl Fn(&[f64; N]) -> [f64; N],
    z: &[f64; N],
    j: usize,
) -> [f64; N] {
    let h = 1e-6 * (1.0 + z[j].abs());
    let (mut zp, mut zm) = (*z, *z);
    zp[j] += h;
    zm[j] -= h;
    let (fp, fm) = (f(&zp), f(&zm));
    core::array::from_fn(|i| (fp[i] - fm[i]) / (2.0 * h))
}

#[test]
fn long_lagrangian_hessians_match_finite_differences_of_the_exact_gradients() {
    let mut rng = rng(1710);
    let mut r = |lo: f64, hi: f64| rng.gen_range(lo..hi);
    for point in 0..20 {
        let z = [r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)];
        let lam = V::<2>::new(r(-2.0, 2.0), r(-2.0, 2.0));
        let mu = V::<2>::new(r(0.0, 2.0), r(0.0, 2.0));
        let mu_t = V::<1>::new(r(0.0, 2.0));
        let (x, u, p) = (V::<2>::new(z[0], z[1]), V::<1>::new(z[2]), V::<0>::zeros());
        let (mut q, mut s, mut rr) = (SMatrix::zeros(), SMatrix::zeros(), SMatrix::zeros());
        <P as Problem<2, 1, 0, 2, 1>>::stage_lagrangian_hess(
            &x, &u, &p, &lam, &mu, &mut q, &mut s, &mut rr,
        );
        // The Hessian of z = (x, u): Q, S' below and S, R to the right.
        let exact = |i: usize, j: usize| match (i < 2, j < 2) {
            (true, true) => q[(i, j)],
            (false, true) => s[(0, j)],
            (true, false) => s[(0, i)],
            (false, false) => rr[(0, 0)],
        };
        for j in 0..3 {
            let col = fd_column(|z| stage_gradient(z, &lam, &mu), &z, j);
            for i in 0..3 {
                let label = format!("point {point}: stage Lagrangian Hessian ({i}, {j})");
                assert_close(&label, exact(i, j), col[i], FD_TOL);
            }
        }
        let xn = [z[0], z[1]];
        let mut qn = SMatrix::zeros();
        <P as Problem<2, 1, 0, 2, 1>>::terminal_lagrangian_hess(
            &V::<2>::new(xn[0], xn[1]),
            &p,
            &mu,
            &mu_t,
            &mut qn,
        );
        for j in 0..2 {
            let col = fd_column(|z| terminal_gradient(z, &mu, &mu_t), &xn, j);
            for i in 0..2 {
                let label = format!("point {point}: terminal Lagrangian Hessian ({i}, {j})");
                assert_close(&label, qn[(i, j)], col[i], FD_TOL);
            }
        }
    }
}

/// Both models solve to their tolerance, the exact-Hessian one with both Hessian choices, and
/// the two choices end at the same optimum.
#[test]
fn long_models_solve() {
    let mut solver = Long::solver();
    solver.set_initial_state(&[0.5, -0.2, 0.3]).expect("x0");
    solver.set_params(&[1.0]).expect("params");
    let report = solver.solve().expect("Long solves");
    assert_eq!(report.status, SolveStatus::Converged, "{report:?}");
    let u0 = solver.control(0)[0];
    assert!(u0.is_finite() && (-1.0..=1.0).contains(&u0), "u0 = {u0}");

    let mut objectives = Vec::new();
    for hessian in [HessianApprox::Exact, HessianApprox::GaussNewton] {
        let mut solver = LongExact::solver_with(SqpOptions {
            hessian,
            ..SqpOptions::default()
        });
        solver.set_initial_state(&[0.5, -0.2]).expect("x0");
        let report = solver.solve().expect("LongExact solves");
        assert_eq!(
            report.status,
            SolveStatus::Converged,
            "{hessian:?}: {report:?}"
        );
        objectives.push(report.objective);
    }
    assert_close("objectives", objectives[0], objectives[1], 1e-6);
}

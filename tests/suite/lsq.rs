//! `lsq(…)` terms: the cost is half the sum of the squared residuals, its gradient exact, its
//! Hessian Gauss-Newton's `J'J` even under `hessian exact;` (in the cost Hessian and in the
//! Lagrangian Hessian). A residual whose exact Hessian is indefinite near `x = 0` keeps every
//! QP convex, and the exact-Hessian SQP converges to the optimum the Gauss-Newton SQP finds.

use crate::oracle::{FD_TOL, VALUE_TOL, assert_close, fd, rng};
use ocp_runtime::nalgebra::{SMatrix, SVector};
use ocp_runtime::{HessianApprox, Problem, SolveStatus, SqpOptions, ocp};
use rand::Rng;

ocp! {
    /// A residual `x^2 - 1` (and `sin(x) u`) whose exact Hessian is indefinite near `x = 0`.
    problem Wobble {
        states [x];
        controls [u];
        horizon 20;
        dt 0.1;
        hessian exact;
        dynamics {
            dot(x) = u;
        }
        minimize {
            stage += lsq(sin(x) * u, sq(x) - 1.0, 0.1 * u);
            terminal += lsq(2.0 * (sq(x) - 1.0));
        }
        subject_to {
            u in -1.0..=1.0;
        }
    }
}

ocp! {
    /// The same cost written out: its Hessian is the exact one.
    problem WobblePlain {
        states [x];
        controls [u];
        horizon 20;
        dt 0.1;
        hessian exact;
        dynamics {
            dot(x) = u;
        }
        minimize {
            stage += 0.5 * (sq(sin(x) * u) + sq(sq(x) - 1.0) + sq(0.1 * u));
            terminal += 0.5 * sq(2.0 * (sq(x) - 1.0));
        }
        subject_to {
            u in -1.0..=1.0;
        }
    }
}

type P1 = SVector<f64, 1>;
type M1 = SMatrix<f64, 1, 1>;

fn v(a: f64) -> P1 {
    P1::new(a)
}

/// `(l, lx, lu, Q, S, R)` of a stage point, and `(m, mx, QN)` of a terminal one.
fn stage<P: Problem<1, 1, 0, 1, 0>>(x: f64, u: f64) -> (f64, f64, f64, f64, f64, f64) {
    let (mut gx, mut gu) = (P1::zeros(), P1::zeros());
    let l = P::stage_cost_grad(&v(x), &v(u), &SVector::zeros(), &mut gx, &mut gu);
    let (mut q, mut s, mut r) = (M1::zeros(), M1::zeros(), M1::zeros());
    P::stage_cost_hess(&v(x), &v(u), &SVector::zeros(), &mut q, &mut s, &mut r);
    (l, gx[0], gu[0], q[0], s[0], r[0])
}

/// The stage Lagrangian Hessian `(Q, S, R)` with multipliers `lam`, `mu`.
fn lagrangian<P: Problem<1, 1, 0, 1, 0>>(x: f64, u: f64, lam: f64, mu: f64) -> (f64, f64, f64) {
    let (mut q, mut s, mut r) = (M1::zeros(), M1::zeros(), M1::zeros());
    P::stage_lagrangian_hess(
        &v(x),
        &v(u),
        &SVector::zeros(),
        &v(lam),
        &v(mu),
        &mut q,
        &mut s,
        &mut r,
    );
    (q[0], s[0], r[0])
}

/// Smallest eigenvalue of the symmetric 2 x 2 matrix `[[q, s], [s, r]]`.
fn min_eig(q: f64, s: f64, r: f64) -> f64 {
    0.5 * (q + r) - (0.25 * (q - r).powi(2) + s * s).sqrt()
}

#[test]
fn the_gradient_is_exact_and_the_value_is_half_the_squares() {
    let mut rng = rng(31);
    for k in 0..200 {
        let (x, u): (f64, f64) = (rng.gen_range(-2.0..2.0), rng.gen_range(-1.0..1.0));
        let (l, lx, lu, ..) = stage::<Wobble>(x, u);
        let (lp, lxp, lup, ..) = stage::<WobblePlain>(x, u);
        assert_close(&format!("point {k}: l"), l, lp, VALUE_TOL);
        assert_close(&format!("point {k}: lx"), lx, lxp, VALUE_TOL);
        assert_close(&format!("point {k}: lu"), lu, lup, VALUE_TOL);
        let none = SVector::<f64, 0>::zeros();
        let fx = fd(
            |z: &[f64; 1]| [Wobble::stage_cost(&v(z[0]), &v(u), &none)],
            &[x],
        );
        let fu = fd(
            |z: &[f64; 1]| [Wobble::stage_cost(&v(x), &v(z[0]), &none)],
            &[u],
        );
        assert_close(
            &format!("point {k}: lx against differences"),
            lx,
            fx[0][0],
            FD_TOL,
        );
        assert_close(
            &format!("point {k}: lu against differences"),
            lu,
            fu[0][0],
            FD_TOL,
        );
        let mut mx = P1::zeros();
        let m = Wobble::terminal_cost_grad(&v(x), &none, &mut mx);
        assert_close(
            &format!("point {k}: m"),
            m,
            2.0 * (x * x - 1.0).powi(2),
            VALUE_TOL,
        );
        assert_close(
            &format!("point {k}: mx"),
            mx[0],
            8.0 * (x * x - 1.0) * x,
            VALUE_TOL,
        );
    }
}

#[test]
fn the_hessian_is_j_transpose_j_in_both_paths() {
    let mut rng = rng(32);
    let none = SVector::<f64, 0>::zeros();
    for k in 0..200 {
        let (x, u): (f64, f64) = (rng.gen_range(-2.0..2.0), rng.gen_range(-1.0..1.0));
        let (lam, mu) = (rng.gen_range(-5.0..5.0), rng.gen_range(-5.0..5.0));
        // Residual Jacobian rows: [cos(x) u, sin(x)], [2 x, 0], [0, 0.1].
        let want_q = (x.cos() * u).powi(2) + 4.0 * x * x;
        let want_s = x.cos() * u * x.sin();
        let want_r = x.sin().powi(2) + 0.01;
        let (.., q, s, r) = stage::<Wobble>(x, u);
        let (lq, ls, lr) = lagrangian::<Wobble>(x, u, lam, mu);
        for (what, got, want) in [
            ("Q", q, want_q),
            ("S", s, want_s),
            ("R", r, want_r),
            // The dynamics and the bound are linear: the Lagrangian adds no curvature.
            ("Lagrangian Q", lq, want_q),
            ("Lagrangian S", ls, want_s),
            ("Lagrangian R", lr, want_r),
        ] {
            assert_close(&format!("point {k}: {what}"), got, want, VALUE_TOL);
        }
        let mut qn = M1::zeros();
        Wobble::terminal_cost_hess(&v(x), &none, &mut qn);
        assert_close(&format!("point {k}: QN"), qn[0], 16.0 * x * x, VALUE_TOL);
        let mut ln = M1::zeros();
        Wobble::terminal_lagrangian_hess(&v(x), &none, &v(mu), &SVector::zeros(), &mut ln);
        assert_close(
            &format!("point {k}: terminal Lagrangian"),
            ln[0],
            16.0 * x * x,
            VALUE_TOL,
        );
        assert!(
            min_eig(lq, ls, lr) >= -1e-12,
            "point {k}: J'J is positive semidefinite"
        );
    }
    const { assert!(!<Wobble as Problem<1, 1, 0, 1, 0>>::CONSTANT_COST_HESSIAN) };
}

#[test]
fn the_exact_hessian_of_the_same_cost_is_indefinite_near_zero() {
    let (x, u) = (0.05, 0.5);
    let (q, s, r) = lagrangian::<WobblePlain>(x, u, 0.0, 0.0);
    // d2/dx2 of 1/2 (sin(x) u)^2 + 1/2 (x^2 - 1)^2 = u^2 cos(2x) + 6 x^2 - 2.
    assert_close(
        "plain Q",
        q,
        u * u * (2.0 * x).cos() + 6.0 * x * x - 2.0,
        VALUE_TOL,
    );
    assert!(min_eig(q, s, r) < -0.5, "indefinite: {q} {s} {r}");
    let (q, s, r) = lagrangian::<Wobble>(x, u, 0.0, 0.0);
    assert!(min_eig(q, s, r) >= 0.0, "{q} {s} {r}");
}

#[test]
fn exact_hessian_sqp_with_lsq_converges_to_the_gauss_newton_optimum() {
    let solve = |hessian| {
        let mut s = Wobble::solver_with(SqpOptions {
            tol: 1e-9,
            hessian,
            ..Default::default()
        });
        s.set_initial_state(&[0.05]).expect("x0");
        let rep = s.solve().expect("solves");
        (rep, s)
    };
    let (exact, se) = solve(HessianApprox::Exact);
    let (gn, sg) = solve(HessianApprox::GaussNewton);
    assert_eq!(exact.status, SolveStatus::Converged, "{exact:?}");
    assert_eq!(gn.status, SolveStatus::Converged, "{gn:?}");
    assert_close("objective", exact.objective, gn.objective, 1e-9);
    for k in 0..=Wobble::N {
        assert_close(&format!("x[{k}]"), se.state(k)[0], sg.state(k)[0], 1e-6);
    }
    // The chain is driven from near 0 towards x = 1, where the residual vanishes.
    assert!(se.state(Wobble::N)[0] > 0.9, "{}", se.state(Wobble::N)[0]);
    // Every stage's Hessian at the optimum, with its multipliers, is positive semidefinite.
    for k in 0..Wobble::N {
        let mu = se.constraint_multipliers(k)[0];
        let (q, s, r) = lagrangian::<Wobble>(se.state(k)[0], se.control(k)[0], 1.0, mu);
        assert!(min_eig(q, s, r) >= -1e-12, "stage {k}: {q} {s} {r}");
    }
}

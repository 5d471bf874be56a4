//! The generated derivatives against central finite differences of the generated values.
#![allow(non_snake_case)]

use super::{FD_TOL, Inherent, POINTS, Sampler, arr, assert_close, assert_matrix, fd, rng, sv};
use ocp_runtime::Problem;
use ocp_runtime::nalgebra::{SMatrix, SVector};

/// `discrete_dynamics_jacobian` (row-major arrays) and the trait's `dynamics_sens` against
/// central differences of `discrete_dynamics`, and their values against each other.
pub fn check_dynamics_derivatives<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    model: &str,
    inherent: &Inherent<NX, NU, NP>,
    sample: Sampler<NX, NU, NP>,
    seed: u64,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let mut rng = rng(seed);
    for k in 0..POINTS {
        let (x, u, p) = sample(&mut rng);
        let F = inherent.discrete_dynamics;
        let fd_a = fd(|z| F(z, &u, &p), &x);
        let fd_b = fd(|z| F(&x, z, &p), &u);
        let (a, b) = (inherent.discrete_dynamics_jacobian)(&x, &u, &p);
        for i in 0..NX {
            for j in 0..NX {
                assert_close(
                    &format!("{model} point {k}: discrete_dynamics_jacobian a[{i}][{j}]"),
                    a[i][j],
                    fd_a[i][j],
                    FD_TOL,
                );
            }
            for j in 0..NU {
                assert_close(
                    &format!("{model} point {k}: discrete_dynamics_jacobian b[{i}][{j}]"),
                    b[i][j],
                    fd_b[i][j],
                    FD_TOL,
                );
            }
        }

        let mut next = SVector::<f64, NX>::zeros();
        let mut A = SMatrix::<f64, NX, NX>::zeros();
        let mut B = SMatrix::<f64, NX, NU>::zeros();
        P::dynamics_sens(&sv(&x), &sv(&u), &sv(&p), &mut next, &mut A, &mut B);
        assert_matrix(
            &format!("{model} point {k}: dynamics_sens A"),
            &A,
            &fd_a,
            FD_TOL,
        );
        assert_matrix(
            &format!("{model} point {k}: dynamics_sens B"),
            &B,
            &fd_b,
            FD_TOL,
        );
        let f = F(&x, &u, &p);
        let dynamics = P::dynamics(&sv(&x), &sv(&u), &sv(&p));
        for i in 0..NX {
            assert_eq!(
                next[i], f[i],
                "{model} point {k}: dynamics_sens next[{i}] vs discrete_dynamics"
            );
            assert_eq!(
                dynamics[i], f[i],
                "{model} point {k}: Problem::dynamics[{i}] vs discrete_dynamics"
            );
            for j in 0..NX {
                assert_eq!(
                    A[(i, j)],
                    a[i][j],
                    "{model} point {k}: dynamics_sens A[{i}][{j}] vs discrete_dynamics_jacobian"
                );
            }
            for j in 0..NU {
                assert_eq!(
                    B[(i, j)],
                    b[i][j],
                    "{model} point {k}: dynamics_sens B[{i}][{j}] vs discrete_dynamics_jacobian"
                );
            }
        }
    }
}

/// Stage cost gradient against central differences of the cost, Hessian blocks against central
/// differences of the gradient, and the returned value against `stage_cost`.
pub fn check_stage_cost_derivatives<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    model: &str,
    sample: Sampler<NX, NU, NP>,
    seed: u64,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let grad = |x: &[f64; NX], u: &[f64; NU], p: &[f64; NP]| {
        let mut gx = SVector::<f64, NX>::zeros();
        let mut gu = SVector::<f64, NU>::zeros();
        let l = P::stage_cost_grad(&sv(x), &sv(u), &sv(p), &mut gx, &mut gu);
        (l, arr(&gx), arr(&gu))
    };
    let mut rng = rng(seed);
    for k in 0..POINTS {
        let (x, u, p) = sample(&mut rng);
        let (l, gx, gu) = grad(&x, &u, &p);
        assert_eq!(
            l,
            P::stage_cost(&sv(&x), &sv(&u), &sv(&p)),
            "{model} point {k}: stage_cost_grad returns the cost"
        );
        let fd_gx = fd(|z| [P::stage_cost(&sv(z), &sv(&u), &sv(&p))], &x);
        let fd_gu = fd(|z| [P::stage_cost(&sv(&x), &sv(z), &sv(&p))], &u);
        for j in 0..NX {
            assert_close(
                &format!("{model} point {k}: stage_cost_grad gx[{j}]"),
                gx[j],
                fd_gx[0][j],
                FD_TOL,
            );
        }
        for j in 0..NU {
            assert_close(
                &format!("{model} point {k}: stage_cost_grad gu[{j}]"),
                gu[j],
                fd_gu[0][j],
                FD_TOL,
            );
        }

        let mut Q = SMatrix::<f64, NX, NX>::zeros();
        let mut S = SMatrix::<f64, NU, NX>::zeros();
        let mut R = SMatrix::<f64, NU, NU>::zeros();
        P::stage_cost_hess(&sv(&x), &sv(&u), &sv(&p), &mut Q, &mut S, &mut R);
        let fd_q = fd(|z| grad(z, &u, &p).1, &x);
        let fd_s = fd(|z| grad(z, &u, &p).2, &x);
        let fd_r = fd(|z| grad(&x, z, &p).2, &u);
        assert_matrix(
            &format!("{model} point {k}: stage_cost_hess Q"),
            &Q,
            &fd_q,
            FD_TOL,
        );
        assert_matrix(
            &format!("{model} point {k}: stage_cost_hess S"),
            &S,
            &fd_s,
            FD_TOL,
        );
        assert_matrix(
            &format!("{model} point {k}: stage_cost_hess R"),
            &R,
            &fd_r,
            FD_TOL,
        );
        assert_eq!(
            Q,
            Q.transpose(),
            "{model} point {k}: stage_cost_hess Q is symmetric"
        );
        assert_eq!(
            R,
            R.transpose(),
            "{model} point {k}: stage_cost_hess R is symmetric"
        );
    }
}

/// Terminal cost gradient and Hessian against central differences.
pub fn check_terminal_cost_derivatives<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    model: &str,
    sample: Sampler<NX, NU, NP>,
    seed: u64,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let grad = |x: &[f64; NX], p: &[f64; NP]| {
        let mut gx = SVector::<f64, NX>::zeros();
        let m = P::terminal_cost_grad(&sv(x), &sv(p), &mut gx);
        (m, arr(&gx))
    };
    let mut rng = rng(seed);
    for k in 0..POINTS {
        let (x, _, p) = sample(&mut rng);
        let (m, gx) = grad(&x, &p);
        assert_eq!(
            m,
            P::terminal_cost(&sv(&x), &sv(&p)),
            "{model} point {k}: terminal_cost_grad returns the cost"
        );
        let fd_gx = fd(|z| [P::terminal_cost(&sv(z), &sv(&p))], &x);
        for j in 0..NX {
            assert_close(
                &format!("{model} point {k}: terminal_cost_grad gx[{j}]"),
                gx[j],
                fd_gx[0][j],
                FD_TOL,
            );
        }
        let mut Q = SMatrix::<f64, NX, NX>::zeros();
        P::terminal_cost_hess(&sv(&x), &sv(&p), &mut Q);
        let fd_q = fd(|z| grad(z, &p).1, &x);
        assert_matrix(
            &format!("{model} point {k}: terminal_cost_hess Q"),
            &Q,
            &fd_q,
            FD_TOL,
        );
        assert_eq!(
            Q,
            Q.transpose(),
            "{model} point {k}: terminal_cost_hess Q is symmetric"
        );
    }
}

/// Path and terminal constraint Jacobians against central differences of the values, and the
/// values they return against `constraints` / `terminal_constraints`.
pub fn check_constraint_derivatives<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    model: &str,
    sample: Sampler<NX, NU, NP>,
    seed: u64,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let g = |x: &[f64; NX], u: &[f64; NU], p: &[f64; NP]| {
        let mut g = SVector::<f64, NC>::zeros();
        P::constraints(&sv(x), &sv(u), &sv(p), &mut g);
        arr(&g)
    };
    let gn = |x: &[f64; NX], p: &[f64; NP]| {
        let mut g = SVector::<f64, NT>::zeros();
        P::terminal_constraints(&sv(x), &sv(p), &mut g);
        arr(&g)
    };
    let mut rng = rng(seed);
    for k in 0..POINTS {
        let (x, u, p) = sample(&mut rng);
        let mut gv = SVector::<f64, NC>::zeros();
        let mut Cx = SMatrix::<f64, NC, NX>::zeros();
        let mut Cu = SMatrix::<f64, NC, NU>::zeros();
        P::constraints_jac(&sv(&x), &sv(&u), &sv(&p), &mut gv, &mut Cx, &mut Cu);
        let values = g(&x, &u, &p);
        for i in 0..NC {
            assert_eq!(
                gv[i], values[i],
                "{model} point {k}: constraints_jac g[{i}] vs constraints"
            );
        }
        assert_matrix(
            &format!("{model} point {k}: constraints_jac Cx"),
            &Cx,
            &fd(|z| g(z, &u, &p), &x),
            FD_TOL,
        );
        assert_matrix(
            &format!("{model} point {k}: constraints_jac Cu"),
            &Cu,
            &fd(|z| g(&x, z, &p), &u),
            FD_TOL,
        );

        let mut tv = SVector::<f64, NT>::zeros();
        let mut Tx = SMatrix::<f64, NT, NX>::zeros();
        P::terminal_constraints_jac(&sv(&x), &sv(&p), &mut tv, &mut Tx);
        let values = gn(&x, &p);
        for i in 0..NT {
            assert_eq!(
                tv[i], values[i],
                "{model} point {k}: terminal_constraints_jac g[{i}] vs terminal_constraints"
            );
        }
        assert_matrix(
            &format!("{model} point {k}: terminal_constraints_jac Cx"),
            &Tx,
            &fd(|z| gn(z, &p), &x),
            FD_TOL,
        );
    }
}

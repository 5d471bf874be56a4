//! The exact Hessian of the Lagrangian (`hessian exact;`): generated Hessians against central
//! differences of the Lagrangian's gradient built from the generated first derivatives.

use crate::models::{UnicycleExact, UnicycleObs};
use nalgebra::{SMatrix, SVector};
use ocp_runtime::Problem;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

type P = UnicycleExact;
const NX: usize = 3;
const NU: usize = 2;
const NP: usize = 3;
const NC: usize = 6;
const NT: usize = 2;

/// Gradient of the stage Lagrangian from the generated first derivatives.
fn stage_grad(
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    p: &SVector<f64, NP>,
    lam: &SVector<f64, NX>,
    mu: &SVector<f64, NC>,
) -> (SVector<f64, NX>, SVector<f64, NU>) {
    let (mut gx, mut gu) = (SVector::zeros(), SVector::zeros());
    <P as Problem<NX, NU, NP, NC, NT>>::stage_cost_grad(x, u, p, &mut gx, &mut gu);
    let (mut next, mut A, mut B) = (SVector::zeros(), SMatrix::zeros(), SMatrix::zeros());
    <P as Problem<NX, NU, NP, NC, NT>>::dynamics_sens(x, u, p, &mut next, &mut A, &mut B);
    let (mut g, mut Cx, mut Cu) = (SVector::zeros(), SMatrix::zeros(), SMatrix::zeros());
    <P as Problem<NX, NU, NP, NC, NT>>::constraints_jac(x, u, p, &mut g, &mut Cx, &mut Cu);
    (
        gx + A.tr_mul(lam) + Cx.tr_mul(mu),
        gu + B.tr_mul(lam) + Cu.tr_mul(mu),
    )
}

#[test]
fn lagrangian_hessians_match_finite_differences() {
    let flags = [
        <P as Problem<NX, NU, NP, NC, NT>>::EXACT_HESSIAN,
        <UnicycleObs as Problem<3, 2, 3, 6, 0>>::EXACT_HESSIAN,
    ];
    assert_eq!(
        flags,
        [true, false],
        "only `hessian exact;` sets EXACT_HESSIAN"
    );
    let mut rng = StdRng::seed_from_u64(7);
    for trial in 0..20 {
        let x = SVector::<f64, NX>::from_fn(|_, _| rng.gen_range(-2.0..8.0));
        let u = SVector::<f64, NU>::from_fn(|_, _| rng.gen_range(-0.7..0.7));
        let p = SVector::<f64, NP>::from_fn(|_, _| rng.gen_range(0.0..6.0));
        let lam = SVector::<f64, NX>::from_fn(|_, _| rng.gen_range(-5.0..5.0));
        let mu = SVector::<f64, NC>::from_fn(|_, _| rng.gen_range(-5.0..5.0));
        let (mut Q, mut S, mut R) = (SMatrix::zeros(), SMatrix::zeros(), SMatrix::zeros());
        <P as Problem<NX, NU, NP, NC, NT>>::stage_lagrangian_hess(
            &x, &u, &p, &lam, &mu, &mut Q, &mut S, &mut R,
        );
        let d = differenced(&x, &u, |x, u| stage_grad(x, u, &p, &lam, &mu));
        assert_blocks(&format!("trial {trial}: d2L"), (&Q, &S, &R), &d);
        // Terminal: m + mu' g (state rows) + mu_t' g_N.
        let mu_t = SVector::<f64, NT>::from_fn(|_, _| rng.gen_range(-5.0..5.0));
        let mut QN = SMatrix::zeros();
        <P as Problem<NX, NU, NP, NC, NT>>::terminal_lagrangian_hess(&x, &p, &mu, &mu_t, &mut QN);
        let tgrad = |x: &SVector<f64, NX>| {
            let mut gx = SVector::zeros();
            <P as Problem<NX, NU, NP, NC, NT>>::terminal_cost_grad(x, &p, &mut gx);
            let (mut g, mut Cx, mut Cu) = (SVector::zeros(), SMatrix::zeros(), SMatrix::zeros());
            <P as Problem<NX, NU, NP, NC, NT>>::constraints_jac(
                x,
                &SVector::zeros(),
                &p,
                &mut g,
                &mut Cx,
                &mut Cu,
            );
            let mut state_mu = mu;
            for r in 0..NC {
                if <P as Problem<NX, NU, NP, NC, NT>>::CONSTRAINT_KINDS[r]
                    != ocp_runtime::ConstraintKind::State
                {
                    state_mu[r] = 0.0;
                }
            }
            let (mut gt, mut Ct) = (SVector::zeros(), SMatrix::zeros());
            <P as Problem<NX, NU, NP, NC, NT>>::terminal_constraints_jac(x, &p, &mut gt, &mut Ct);
            gx + Cx.tr_mul(&state_mu) + Ct.tr_mul(&mu_t)
        };
        let d = differenced(&x, &SVector::zeros(), |x, _| (tgrad(x), SVector::zeros()));
        let zero = (SMatrix::zeros(), SMatrix::zeros());
        assert_blocks(
            &format!("trial {trial}: terminal"),
            (&QN, &zero.0, &zero.1),
            &d,
        );
    }
}

/// `d grad / dz` by central differences, `z = (x, u)`, as the columns of `[Q; S]` (state
/// rows) and `[S'; R]` (control rows): `grad(x, u)` returns the gradient's two parts.
fn differenced(
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    grad: impl Fn(&SVector<f64, NX>, &SVector<f64, NU>) -> (SVector<f64, NX>, SVector<f64, NU>),
) -> SMatrix<f64, 5, 5> {
    let h = 1e-6;
    let mut out = SMatrix::<f64, 5, 5>::zeros();
    for j in 0..NX + NU {
        let (mut xp, mut xm, mut up, mut um) = (*x, *x, *u, *u);
        if j < NX {
            xp[j] += h;
            xm[j] -= h;
        } else {
            up[j - NX] += h;
            um[j - NX] -= h;
        }
        let ((gxp, gup), (gxm, gum)) = (grad(&xp, &up), grad(&xm, &um));
        for i in 0..NX {
            out[(i, j)] = (gxp[i] - gxm[i]) / (2.0 * h);
        }
        for i in 0..NU {
            out[(NX + i, j)] = (gup[i] - gum[i]) / (2.0 * h);
        }
    }
    out
}

/// `[Q S'; S R]` equals `d` to `1e-6` relative.
fn assert_blocks(
    what: &str,
    (Q, S, R): (
        &SMatrix<f64, NX, NX>,
        &SMatrix<f64, NU, NX>,
        &SMatrix<f64, NU, NU>,
    ),
    d: &SMatrix<f64, 5, 5>,
) {
    for i in 0..NX + NU {
        for j in 0..NX + NU {
            let exact = match (i < NX, j < NX) {
                (true, true) => Q[(i, j)],
                (true, false) => S[(j - NX, i)],
                (false, true) => S[(i - NX, j)],
                (false, false) => R[(i - NX, j - NX)],
            };
            assert!(
                (exact - d[(i, j)]).abs() <= 1e-6 * exact.abs().max(1.0),
                "{what} ({i}, {j}): {exact} vs {}",
                d[(i, j)]
            );
        }
    }
}

/// The rows' Hessians (`mu' g''`, for the convex part of their curvature in the Gauss-Newton
/// Hessian) against central differences of `Cx' mu`, `Cu' mu`; generated only for curved rows.
#[test]
fn rows_hessians_match_finite_differences() {
    let flags = [
        <P as Problem<NX, NU, NP, NC, NT>>::ROW_CURVATURE,
        <crate::models::LqBox as Problem<4, 2, 0, 5, 1>>::ROW_CURVATURE,
    ];
    assert_eq!(flags, [true, false], "only curved rows set ROW_CURVATURE");
    let mut rng = StdRng::seed_from_u64(11);
    for trial in 0..20 {
        let x = SVector::<f64, NX>::from_fn(|_, _| rng.gen_range(-2.0..8.0));
        let u = SVector::<f64, NU>::from_fn(|_, _| rng.gen_range(-0.7..0.7));
        let p = SVector::<f64, NP>::from_fn(|_, _| rng.gen_range(0.0..6.0));
        let mu = SVector::<f64, NC>::from_fn(|_, _| rng.gen_range(-5.0..5.0));
        let mu_t = SVector::<f64, NT>::from_fn(|_, _| rng.gen_range(-5.0..5.0));
        let (mut Q, mut S, mut R) = (SMatrix::zeros(), SMatrix::zeros(), SMatrix::zeros());
        <P as Problem<NX, NU, NP, NC, NT>>::stage_rows_hess(
            &x, &u, &p, &mu, &mut Q, &mut S, &mut R,
        );
        let d = differenced(&x, &u, |x, u| {
            let (mut g, mut Cx, mut Cu) = (SVector::zeros(), SMatrix::zeros(), SMatrix::zeros());
            <P as Problem<NX, NU, NP, NC, NT>>::constraints_jac(x, u, &p, &mut g, &mut Cx, &mut Cu);
            (Cx.tr_mul(&mu), Cu.tr_mul(&mu))
        });
        assert_blocks(&format!("trial {trial}: rows"), (&Q, &S, &R), &d);
        // The last node: the state rows and the terminal rows.
        let mut QN = SMatrix::zeros();
        <P as Problem<NX, NU, NP, NC, NT>>::terminal_rows_hess(&x, &p, &mu, &mu_t, &mut QN);
        let zero = SVector::<f64, NU>::zeros();
        let d = differenced(&x, &zero, |x, _| {
            let (mut g, mut Cx, mut Cu) = (SVector::zeros(), SMatrix::zeros(), SMatrix::zeros());
            <P as Problem<NX, NU, NP, NC, NT>>::constraints_jac(
                x, &zero, &p, &mut g, &mut Cx, &mut Cu,
            );
            let state_mu = SVector::<f64, NC>::from_fn(|r, _| {
                let kind = <P as Problem<NX, NU, NP, NC, NT>>::CONSTRAINT_KINDS[r];
                if kind == ocp_runtime::ConstraintKind::State {
                    mu[r]
                } else {
                    0.0
                }
            });
            let (mut gt, mut Ct) = (SVector::zeros(), SMatrix::zeros());
            <P as Problem<NX, NU, NP, NC, NT>>::terminal_constraints_jac(x, &p, &mut gt, &mut Ct);
            (Cx.tr_mul(&state_mu) + Ct.tr_mul(&mu_t), SVector::zeros())
        });
        let zero = (SMatrix::zeros(), SMatrix::zeros());
        assert_blocks(
            &format!("trial {trial}: terminal rows"),
            (&QN, &zero.0, &zero.1),
            &d,
        );
    }
}

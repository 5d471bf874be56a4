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
        let h = 1e-6;
        for j in 0..NX + NU {
            let (mut xp, mut xm, mut up, mut um) = (x, x, u, u);
            if j < NX {
                xp[j] += h;
                xm[j] -= h;
            } else {
                up[j - NX] += h;
                um[j - NX] -= h;
            }
            let (gxp, gup) = stage_grad(&xp, &up, &p, &lam, &mu);
            let (gxm, gum) = stage_grad(&xm, &um, &p, &lam, &mu);
            let dgx = (gxp - gxm) / (2.0 * h);
            let dgu = (gup - gum) / (2.0 * h);
            for i in 0..NX {
                let exact = if j < NX { Q[(i, j)] } else { S[(j - NX, i)] };
                assert!(
                    (exact - dgx[i]).abs() <= 1e-6 * exact.abs().max(1.0),
                    "trial {trial}: d2L/dz{i}dz{j}: {exact} vs {}",
                    dgx[i]
                );
            }
            for i in 0..NU {
                let exact = if j < NX { S[(i, j)] } else { R[(i, j - NX)] };
                assert!(
                    (exact - dgu[i]).abs() <= 1e-6 * exact.abs().max(1.0),
                    "trial {trial}: d2L/du{i}dz{j}: {exact} vs {}",
                    dgu[i]
                );
            }
        }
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
        for j in 0..NX {
            let (mut xp, mut xm) = (x, x);
            xp[j] += h;
            xm[j] -= h;
            let d = (tgrad(&xp) - tgrad(&xm)) / (2.0 * h);
            for i in 0..NX {
                assert!(
                    (QN[(i, j)] - d[i]).abs() <= 1e-6 * d[i].abs().max(1.0),
                    "terminal ({i}, {j})"
                );
            }
        }
    }
}

//! The second derivatives of an implicit step, for the exact Lagrangian Hessian: the Hessian of
//! `lam' F(x, u)` over the `M` steps of one interval, from the implicit function theorem.
//!
//! For one step `Phi(z)`, `z = (x, u)`, with the weight `l` of its result, let
//! `mu = (dG/dK)^-T (h b_i l)_i` be the adjoint of the collocation equations; then
//!
//! ```text
//! grad_x (l' Phi) = l + sum_i f_x(X_i)' mu_i,
//! hess_z (l' Phi) = sum_i D_i' hess_(X, u) (mu_i' f)(X_i, u) D_i,   D_i = d(X_i, u)/dz,
//! ```
//!
//! with `dX_i/dz = [I, 0] + h sum_j a_ij dK_j/dz` (the first-order conditions of `K` make the
//! collocation equations' curvature, weighted by `mu`, the whole second derivative). Over the
//! steps, `hess (lam' F) = sum_m J_m' hess_z (l_(m+1)' Phi_m) J_m`, `J_m = d(x_m, u)/d(x_0, u)`,
//! with the adjoints `l_M = lam`, `l_m = grad_x (l_(m+1)' Phi_m)`. A forward pass solves the
//! steps and keeps each step's start and slopes, a backward pass takes the adjoints, and a second
//! forward pass the sensitivities and the sum: `3 M` evaluations of `f` and its Jacobians at
//! the stage points and `2 M` factorisations, on the stack.
#![allow(non_snake_case)]

use super::{Lu, StepFailure, Tableau, Work, jacobian, newton, stages};
use nalgebra::{SMatrix, SVector};

/// The Hessian blocks `(d2/dx2, d2/du dx, d2/du2)` of `lam' F(x, u)`, `F` the `M` steps of
/// `tab` over an interval of length `interval` from `x`, written into `Q`, `S`, `R`
/// (overwritten). `ode` is as for [`collocation`](super::collocation); `ode_hess(x, w, Hxx,
/// Hux, Huu)` writes the nonzero entries of the Hessian blocks of `w' f(x, u)` (the same
/// entries at every call; the buffers start at zero). `NS` is `NX * S`.
#[allow(clippy::too_many_arguments)]
pub fn collocation_hessian<
    const NX: usize,
    const NU: usize,
    const S: usize,
    const NS: usize,
    const M: usize,
    F,
    H,
>(
    tab: &Tableau<S>,
    interval: f64,
    x: &SVector<f64, NX>,
    mut ode: F,
    mut ode_hess: H,
    lam: &SVector<f64, NX>,
    Q: &mut SMatrix<f64, NX, NX>,
    S_: &mut SMatrix<f64, NU, NX>,
    R: &mut SMatrix<f64, NU, NU>,
) -> Result<(), StepFailure>
where
    F: FnMut(
        &SVector<f64, NX>,
        &mut SVector<f64, NX>,
        &mut SMatrix<f64, NX, NX>,
        &mut SMatrix<f64, NX, NU>,
    ),
    H: FnMut(
        &SVector<f64, NX>,
        &SVector<f64, NX>,
        &mut SMatrix<f64, NX, NX>,
        &mut SMatrix<f64, NU, NX>,
        &mut SMatrix<f64, NU, NU>,
    ),
{
    const { assert!(NS == NX * S, "NS is NX * S") };
    const { assert!(M >= 1, "at least one step") };
    let h = interval / M as f64;
    let mut w = Work::<NX, NU, S> {
        f: [SVector::zeros(); S],
        fx: [SMatrix::zeros(); S],
        fu: [SMatrix::zeros(); S],
    };
    // Forward: each step's start and converged slopes.
    let mut xs = [SVector::<f64, NX>::zeros(); M];
    let mut ks = [SVector::<f64, NS>::zeros(); M];
    let mut xk = *x;
    for m in 0..M {
        let K = newton::<NX, NU, S, NS, F>(tab, h, &xk, &mut ode, &mut w, m)?;
        xs[m] = xk;
        ks[m] = K;
        for i in 0..S {
            xk += (h * tab.b[i]) * K.fixed_rows::<NX>(i * NX);
        }
    }
    let singular = |step| StepFailure {
        step,
        residual: f64::NAN,
        singular: true,
    };
    // Backward: the adjoint of each step's result, `ls[m]` weighting `x_(m+1)`.
    let mut ls = [SVector::<f64, NX>::zeros(); M];
    let mut l = *lam;
    for m in (0..M).rev() {
        ls[m] = l;
        stages::<NX, NU, S, NS, F>(tab, h, &xs[m], &ks[m], &mut ode, &mut w);
        let lu = Lu::new(jacobian::<NX, NU, S, NS>(tab, h, &w)).ok_or(singular(m))?;
        let mu = adjoint::<NX, S, NS>(tab, h, &l, &lu);
        for i in 0..S {
            l += w.fx[i].transpose() * mu.fixed_rows::<NX>(i * NX);
        }
    }
    // Forward again: `J_m` and the sum.
    Q.fill(0.0);
    S_.fill(0.0);
    R.fill(0.0);
    let mut Sx = SMatrix::<f64, NX, NX>::identity();
    let mut Su = SMatrix::<f64, NX, NU>::zeros();
    let (mut hxx, mut hux, mut huu) = (
        SMatrix::<f64, NX, NX>::zeros(),
        SMatrix::<f64, NU, NX>::zeros(),
        SMatrix::<f64, NU, NU>::zeros(),
    );
    for m in 0..M {
        stages::<NX, NU, S, NS, F>(tab, h, &xs[m], &ks[m], &mut ode, &mut w);
        let lu = Lu::new(jacobian::<NX, NU, S, NS>(tab, h, &w)).ok_or(singular(m))?;
        let mu = adjoint::<NX, S, NS>(tab, h, &ls[m], &lu);
        let mut dx = SMatrix::<f64, NS, NX>::zeros();
        let mut du = SMatrix::<f64, NS, NU>::zeros();
        for i in 0..S {
            dx.fixed_view_mut::<NX, NX>(i * NX, 0).copy_from(&w.fx[i]);
            du.fixed_view_mut::<NX, NU>(i * NX, 0).copy_from(&w.fu[i]);
        }
        lu.solve_columns(&mut dx);
        lu.solve_columns(&mut du);
        let K = &ks[m];
        for i in 0..S {
            // The stage point and its derivatives with respect to (x_m, u), then (x_0, u).
            let mut xi = xs[m];
            let mut Xx = SMatrix::<f64, NX, NX>::identity();
            let mut Xu = SMatrix::<f64, NX, NU>::zeros();
            for j in 0..S {
                let ha = h * tab.a[i][j];
                xi += ha * K.fixed_rows::<NX>(j * NX);
                Xx += ha * dx.fixed_view::<NX, NX>(j * NX, 0);
                Xu += ha * du.fixed_view::<NX, NU>(j * NX, 0);
            }
            let P = Xx * Sx;
            let Rm = Xx * Su + Xu;
            hxx.fill(0.0);
            hux.fill(0.0);
            huu.fill(0.0);
            let mu_i: SVector<f64, NX> = mu.fixed_rows::<NX>(i * NX).into_owned();
            ode_hess(&xi, &mu_i, &mut hxx, &mut hux, &mut huu);
            let hP = hxx * P;
            *Q += P.transpose() * hP;
            *S_ += Rm.transpose() * hP + hux * P;
            let huxR = hux * Rm;
            *R += Rm.transpose() * (hxx * Rm) + huxR + huxR.transpose() + huu;
        }
        let mut a = SMatrix::<f64, NX, NX>::identity();
        let mut b = SMatrix::<f64, NX, NU>::zeros();
        for i in 0..S {
            let hb = h * tab.b[i];
            a += hb * dx.fixed_view::<NX, NX>(i * NX, 0);
            b += hb * du.fixed_view::<NX, NU>(i * NX, 0);
        }
        Sx = a * Sx;
        Su = a * Su + b;
    }
    Ok(())
}

/// `mu = (dG/dK)^-T (h b_i l)_i`.
fn adjoint<const NX: usize, const S: usize, const NS: usize>(
    tab: &Tableau<S>,
    h: f64,
    l: &SVector<f64, NX>,
    lu: &Lu<NS>,
) -> SVector<f64, NS> {
    let mut c = SVector::<f64, NS>::zeros();
    for i in 0..S {
        c.fixed_rows_mut::<NX>(i * NX)
            .copy_from(&((h * tab.b[i]) * l));
    }
    lu.solve_transpose(&mut c);
    c
}

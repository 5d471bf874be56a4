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
    let (xs, ks) = forward::<NX, NU, S, NS, M, F>(tab, h, x, &mut ode, &mut w)?;
    let ls = adjoints::<NX, NU, S, NS, M, F>(tab, h, &xs, &ks, lam, &mut ode, &mut w)?;
    // Forward again: `J_m` and the sum.
    Q.fill(0.0);
    S_.fill(0.0);
    R.fill(0.0);
    let mut sum = Sum {
        Q,
        S: S_,
        R,
        Sx: SMatrix::identity(),
        Su: SMatrix::zeros(),
    };
    for m in 0..M {
        stages::<NX, NU, S, NS, F>(tab, h, &xs[m], &ks[m], &mut ode, &mut w);
        let lu = Lu::new(jacobian::<NX, NU, S, NS>(tab, h, &w)).ok_or(singular(m))?;
        let mu = adjoint::<NX, S, NS>(tab, h, &ls[m], &lu);
        let (dx, du) = slope_sensitivities(&lu, &w);
        for i in 0..S {
            // The stage point and its derivatives with respect to (x_m, u), then (x_0, u).
            let (xi, Xx, Xu) = stage_point(tab, h, i, &xs[m], &ks[m], &dx, &du);
            let mu_i: SVector<f64, NX> = mu.fixed_rows::<NX>(i * NX).into_owned();
            sum.add(&xi, &mu_i, &Xx, &Xu, &mut ode_hess);
        }
        sum.advance(tab, h, &dx, &du);
    }
    Ok(())
}

/// The failure of a step whose collocation Jacobian is singular.
fn singular(step: usize) -> StepFailure {
    StepFailure {
        step,
        residual: f64::NAN,
        singular: true,
    }
}

/// Forward: each step's start and converged slopes, from `x`.
#[allow(clippy::type_complexity)]
fn forward<const NX: usize, const NU: usize, const S: usize, const NS: usize, const M: usize, F>(
    tab: &Tableau<S>,
    h: f64,
    x: &SVector<f64, NX>,
    ode: &mut F,
    w: &mut Work<NX, NU, S>,
) -> Result<([SVector<f64, NX>; M], [SVector<f64, NS>; M]), StepFailure>
where
    F: FnMut(
        &SVector<f64, NX>,
        &mut SVector<f64, NX>,
        &mut SMatrix<f64, NX, NX>,
        &mut SMatrix<f64, NX, NU>,
    ),
{
    let mut xs = [SVector::<f64, NX>::zeros(); M];
    let mut ks = [SVector::<f64, NS>::zeros(); M];
    let mut xk = *x;
    for m in 0..M {
        let K = newton::<NX, NU, S, NS, F>(tab, h, &xk, ode, w, m)?;
        xs[m] = xk;
        ks[m] = K;
        for i in 0..S {
            xk += (h * tab.b[i]) * K.fixed_rows::<NX>(i * NX);
        }
    }
    Ok((xs, ks))
}

/// Backward: the adjoint of each step's result, `ls[m]` weighting `x_(m+1)`, from the steps'
/// starts `xs` and slopes `ks` and the weight `lam` of the interval's result.
fn adjoints<const NX: usize, const NU: usize, const S: usize, const NS: usize, const M: usize, F>(
    tab: &Tableau<S>,
    h: f64,
    xs: &[SVector<f64, NX>; M],
    ks: &[SVector<f64, NS>; M],
    lam: &SVector<f64, NX>,
    ode: &mut F,
    w: &mut Work<NX, NU, S>,
) -> Result<[SVector<f64, NX>; M], StepFailure>
where
    F: FnMut(
        &SVector<f64, NX>,
        &mut SVector<f64, NX>,
        &mut SMatrix<f64, NX, NX>,
        &mut SMatrix<f64, NX, NU>,
    ),
{
    let mut ls = [SVector::<f64, NX>::zeros(); M];
    let mut l = *lam;
    for m in (0..M).rev() {
        ls[m] = l;
        stages::<NX, NU, S, NS, F>(tab, h, &xs[m], &ks[m], ode, w);
        let lu = Lu::new(jacobian::<NX, NU, S, NS>(tab, h, w)).ok_or(singular(m))?;
        let mu = adjoint::<NX, S, NS>(tab, h, &l, &lu);
        for i in 0..S {
            l += w.fx[i].transpose() * mu.fixed_rows::<NX>(i * NX);
        }
    }
    Ok(ls)
}

/// The derivatives of one step's slopes with respect to its start and `u`, `dK/dx_m` and
/// `dK/du`, from the factored `dG/dK` and `f`'s Jacobians at the stage points in `w`.
#[inline]
fn slope_sensitivities<const NX: usize, const NU: usize, const S: usize, const NS: usize>(
    lu: &Lu<NS>,
    w: &Work<NX, NU, S>,
) -> (SMatrix<f64, NS, NX>, SMatrix<f64, NS, NU>) {
    let mut dx = SMatrix::<f64, NS, NX>::zeros();
    let mut du = SMatrix::<f64, NS, NU>::zeros();
    for i in 0..S {
        dx.fixed_view_mut::<NX, NX>(i * NX, 0).copy_from(&w.fx[i]);
        du.fixed_view_mut::<NX, NU>(i * NX, 0).copy_from(&w.fu[i]);
    }
    lu.solve_columns(&mut dx);
    lu.solve_columns(&mut du);
    (dx, du)
}

/// Stage point `i` of the step from `xm` with slopes `K`, and its derivatives with respect to
/// `(x_m, u)` from the slopes' derivatives `dx`, `du`.
#[inline]
fn stage_point<const NX: usize, const NU: usize, const S: usize, const NS: usize>(
    tab: &Tableau<S>,
    h: f64,
    i: usize,
    xm: &SVector<f64, NX>,
    K: &SVector<f64, NS>,
    dx: &SMatrix<f64, NS, NX>,
    du: &SMatrix<f64, NS, NU>,
) -> (SVector<f64, NX>, SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
    let mut xi = *xm;
    let mut Xx = SMatrix::<f64, NX, NX>::identity();
    let mut Xu = SMatrix::<f64, NX, NU>::zeros();
    for j in 0..S {
        let ha = h * tab.a[i][j];
        xi += ha * K.fixed_rows::<NX>(j * NX);
        Xx += ha * dx.fixed_view::<NX, NX>(j * NX, 0);
        Xu += ha * du.fixed_view::<NX, NU>(j * NX, 0);
    }
    (xi, Xx, Xu)
}

/// The Hessian blocks summed over the steps, and `J_m = d(x_m, u)/d(x_0, u)` as `[Sx Su]`.
struct Sum<'a, const NX: usize, const NU: usize> {
    Q: &'a mut SMatrix<f64, NX, NX>,
    S: &'a mut SMatrix<f64, NU, NX>,
    R: &'a mut SMatrix<f64, NU, NU>,
    Sx: SMatrix<f64, NX, NX>,
    Su: SMatrix<f64, NX, NU>,
}

impl<const NX: usize, const NU: usize> Sum<'_, NX, NU> {
    /// Adds the term of the stage point `xi` with adjoint `mu_i`, whose derivatives with
    /// respect to `(x_m, u)` are `Xx`, `Xu`.
    #[inline]
    fn add<H>(
        &mut self,
        xi: &SVector<f64, NX>,
        mu_i: &SVector<f64, NX>,
        Xx: &SMatrix<f64, NX, NX>,
        Xu: &SMatrix<f64, NX, NU>,
        ode_hess: &mut H,
    ) where
        H: FnMut(
            &SVector<f64, NX>,
            &SVector<f64, NX>,
            &mut SMatrix<f64, NX, NX>,
            &mut SMatrix<f64, NU, NX>,
            &mut SMatrix<f64, NU, NU>,
        ),
    {
        let P = Xx * self.Sx;
        let Rm = Xx * self.Su + Xu;
        let mut hxx = SMatrix::<f64, NX, NX>::zeros();
        let mut hux = SMatrix::<f64, NU, NX>::zeros();
        let mut huu = SMatrix::<f64, NU, NU>::zeros();
        ode_hess(xi, mu_i, &mut hxx, &mut hux, &mut huu);
        let hP = hxx * P;
        *self.Q += P.transpose() * hP;
        *self.S += Rm.transpose() * hP + hux * P;
        let huxR = hux * Rm;
        *self.R += Rm.transpose() * (hxx * Rm) + huxR + huxR.transpose() + huu;
    }

    /// Advances `J_m` over one step, whose slopes' derivatives are `dx`, `du`.
    #[inline]
    fn advance<const S: usize, const NS: usize>(
        &mut self,
        tab: &Tableau<S>,
        h: f64,
        dx: &SMatrix<f64, NS, NX>,
        du: &SMatrix<f64, NS, NU>,
    ) {
        let mut a = SMatrix::<f64, NX, NX>::identity();
        let mut b = SMatrix::<f64, NX, NU>::zeros();
        for i in 0..S {
            let hb = h * tab.b[i];
            a += hb * dx.fixed_view::<NX, NX>(i * NX, 0);
            b += hb * du.fixed_view::<NX, NU>(i * NX, 0);
        }
        self.Sx = a * self.Sx;
        self.Su = a * self.Su + b;
    }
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

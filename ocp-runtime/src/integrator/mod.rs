//! Implicit Runge-Kutta steps (Gauss-Legendre and Radau IIA collocation) for the problems that
//! declare `integrator gauss(stages = s)` or `integrator radau(stages = s)`.
//!
//! The generated code passes the ODE `f(x, u, p)` and its exact Jacobians `f_x`, `f_u` (for
//! its `u` and `p`) as a closure; each of the `M` steps of length `h` solves the collocation
//! equations
//!
//! ```text
//! G_i(K, x) = K_i - f(x + h sum_j a_ij K_j, u) = 0,   i = 1..s,      x+ = x + h sum_i b_i K_i
//! ```
//!
//! by Newton's method from `K_i = f(x, u)`, with the exact Jacobian
//! `dG/dK = I - h (a_ij f_x(X_i))` factored by a dense LU with partial pivoting. The
//! sensitivities come from the implicit function theorem at the converged `K`, not from
//! differentiating the iterations:
//!
//! ```text
//! dK/dx = (dG/dK)^-1 [f_x(X_i)],  dK/du = (dG/dK)^-1 [f_u(X_i)],
//! dK/dh = (dG/dK)^-1 [f_x(X_i) sum_j a_ij K_j],
//! dx+/dx = I + h sum_i b_i dK_i/dx,  dx+/du = h sum_i b_i dK_i/du,
//! dx+/dh = sum_i b_i K_i + h sum_i b_i dK_i/dh,
//! ```
//!
//! chained over the `M` steps. Everything lives on the stack: no allocation per call.
//!
//! In the language: `integrator gauss(stages = s)` (order `2s`, A-stable, for smooth
//! non-stiff or oscillatory models) or `integrator radau(stages = s)` (order `2s - 1`,
//! L-stable: stiff models, time constants far below `dt`), `s = 1..=3`, with `steps = M` as
//! the explicit methods. A step whose Newton iteration fails makes the dynamics NaN; the solver
//! then reports [`Error::IntegratorFailed`](crate::Error::IntegratorFailed) with the stage, from
//! [`Problem::dynamics_failure`](crate::Problem::dynamics_failure). With `hessian exact;` the
//! Lagrangian Hessian of the step comes from [`collocation_hessian`], exactly. With free final
//! time the generated code integrates `(T / N) f` over a unit interval, so the derivatives in
//! `T` are those of its ODE. `between(…)` rows need an explicit method.
#![allow(non_snake_case)]

mod hessian;
mod lu;
mod tableau;

pub use hessian::collocation_hessian;
pub use lu::Lu;
pub use tableau::{GAUSS_1, GAUSS_2, GAUSS_3, RADAU_1, RADAU_2, RADAU_3, Tableau};

use nalgebra::{SMatrix, SVector};

/// Newton iterations per step, at most.
pub const MAX_NEWTON: usize = 30;

/// Newton stops when its step is below `NEWTON_TOL (1 + |K|)` in the max norm.
pub const NEWTON_TOL: f64 = 1e-10;

/// Why an implicit step failed: the Newton iteration of step `step` (of the `M` of one
/// interval) did not converge, or its Jacobian was singular or not finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepFailure {
    /// The step of the interval, `0..M`.
    pub step: usize,
    /// The last Newton step's size (max norm), NaN if a value was not finite.
    pub residual: f64,
    /// Whether `dG/dK` was singular (or held a NaN) rather than the iteration slow.
    pub singular: bool,
}

/// The sensitivities of one interval: `A = dx+/dx`, `B = dx+/du`, and `dh = dx+/dh` for the
/// interval's length `H` (the `M` steps have length `H / M`).
pub struct Sensitivities<'a, const NX: usize, const NU: usize> {
    /// `dx+/dx`.
    pub A: &'a mut SMatrix<f64, NX, NX>,
    /// `dx+/du`.
    pub B: &'a mut SMatrix<f64, NX, NU>,
    /// `dx+/dH`.
    pub dh: &'a mut SVector<f64, NX>,
}

/// The state after `steps` steps of the method `tab` over an interval of length `interval`,
/// from `x`; with `sens`, its exact sensitivities too. `ode(x, f, fx, fu)` writes `f(x)` and
/// the nonzero entries of `f_x(x)`, `f_u(x)` (the same entries at every call; the buffers
/// start at zero). `NS` is `NX * S`.
pub fn collocation<const NX: usize, const NU: usize, const S: usize, const NS: usize, F>(
    tab: &Tableau<S>,
    interval: f64,
    steps: usize,
    x: &SVector<f64, NX>,
    mut ode: F,
    mut sens: Option<Sensitivities<'_, NX, NU>>,
) -> Result<SVector<f64, NX>, StepFailure>
where
    F: FnMut(
        &SVector<f64, NX>,
        &mut SVector<f64, NX>,
        &mut SMatrix<f64, NX, NX>,
        &mut SMatrix<f64, NX, NU>,
    ),
{
    const { assert!(NS == NX * S, "NS is NX * S") };
    let m = steps.max(1);
    let h = interval / m as f64;
    let mut w = Work::<NX, NU, S> {
        f: [SVector::zeros(); S],
        fx: [SMatrix::zeros(); S],
        fu: [SMatrix::zeros(); S],
    };
    if let Some(s) = sens.as_mut() {
        s.A.fill_with_identity();
        s.B.fill(0.0);
        s.dh.fill(0.0);
    }
    let mut xk = *x;
    for step in 0..m {
        let K = newton::<NX, NU, S, NS, F>(tab, h, &xk, &mut ode, &mut w, step)?;
        let mut next = xk;
        for i in 0..S {
            next += (h * tab.b[i]) * K.fixed_rows::<NX>(i * NX);
        }
        if let Some(s) = sens.as_mut() {
            // `w` holds f and its Jacobians at the converged stage points.
            let Some(lu) = Lu::new(jacobian::<NX, NU, S, NS>(tab, h, &w)) else {
                return Err(StepFailure {
                    step,
                    residual: f64::NAN,
                    singular: true,
                });
            };
            let mut dx = SMatrix::<f64, NS, NX>::zeros();
            let mut du = SMatrix::<f64, NS, NU>::zeros();
            let mut dk = SVector::<f64, NS>::zeros();
            for i in 0..S {
                dx.fixed_view_mut::<NX, NX>(i * NX, 0).copy_from(&w.fx[i]);
                du.fixed_view_mut::<NX, NU>(i * NX, 0).copy_from(&w.fu[i]);
                let mut sum = SVector::<f64, NX>::zeros();
                for j in 0..S {
                    sum += tab.a[i][j] * K.fixed_rows::<NX>(j * NX);
                }
                dk.fixed_rows_mut::<NX>(i * NX).copy_from(&(w.fx[i] * sum));
            }
            lu.solve_columns(&mut dx);
            lu.solve_columns(&mut du);
            lu.solve(&mut dk);
            let mut a = SMatrix::<f64, NX, NX>::identity();
            let mut b = SMatrix::<f64, NX, NU>::zeros();
            let mut d = SVector::<f64, NX>::zeros();
            for i in 0..S {
                let hb = h * tab.b[i];
                a += hb * dx.fixed_view::<NX, NX>(i * NX, 0);
                b += hb * du.fixed_view::<NX, NU>(i * NX, 0);
                d += tab.b[i] * K.fixed_rows::<NX>(i * NX) + hb * dk.fixed_rows::<NX>(i * NX);
            }
            // Chain: x_{k+1} = Phi(x_k, u, h), h = H / M.
            *s.A = a * *s.A;
            *s.B = a * *s.B + b;
            *s.dh = a * *s.dh + d / m as f64;
        }
        xk = next;
    }
    Ok(xk)
}

/// `f` and its Jacobians at the stage points of the last evaluation.
struct Work<const NX: usize, const NU: usize, const S: usize> {
    f: [SVector<f64, NX>; S],
    fx: [SMatrix<f64, NX, NX>; S],
    fu: [SMatrix<f64, NX, NU>; S],
}

/// Evaluates `f` and its Jacobians at the stage points `x + h sum_j a_ij K_j` into `w`.
fn stages<const NX: usize, const NU: usize, const S: usize, const NS: usize, F>(
    tab: &Tableau<S>,
    h: f64,
    x: &SVector<f64, NX>,
    K: &SVector<f64, NS>,
    ode: &mut F,
    w: &mut Work<NX, NU, S>,
) where
    F: FnMut(
        &SVector<f64, NX>,
        &mut SVector<f64, NX>,
        &mut SMatrix<f64, NX, NX>,
        &mut SMatrix<f64, NX, NU>,
    ),
{
    for i in 0..S {
        let mut xi = *x;
        for j in 0..S {
            xi += (h * tab.a[i][j]) * K.fixed_rows::<NX>(j * NX);
        }
        ode(&xi, &mut w.f[i], &mut w.fx[i], &mut w.fu[i]);
    }
}

/// `dG/dK`: block `(i, j)` is `delta_ij I - h a_ij f_x(X_i)`.
fn jacobian<const NX: usize, const NU: usize, const S: usize, const NS: usize>(
    tab: &Tableau<S>,
    h: f64,
    w: &Work<NX, NU, S>,
) -> SMatrix<f64, NS, NS> {
    let mut J = SMatrix::<f64, NS, NS>::identity();
    for i in 0..S {
        for j in 0..S {
            let mut block = J.fixed_view_mut::<NX, NX>(i * NX, j * NX);
            block -= (h * tab.a[i][j]) * w.fx[i];
        }
    }
    J
}

/// Newton's method on the collocation equations of one step from `x`; on success `w` holds
/// `f` and its Jacobians at the returned `K`'s stage points.
fn newton<const NX: usize, const NU: usize, const S: usize, const NS: usize, F>(
    tab: &Tableau<S>,
    h: f64,
    x: &SVector<f64, NX>,
    ode: &mut F,
    w: &mut Work<NX, NU, S>,
    step: usize,
) -> Result<SVector<f64, NS>, StepFailure>
where
    F: FnMut(
        &SVector<f64, NX>,
        &mut SVector<f64, NX>,
        &mut SMatrix<f64, NX, NX>,
        &mut SMatrix<f64, NX, NU>,
    ),
{
    // The start: every stage at the slope of `x`.
    ode(x, &mut w.f[0], &mut w.fx[0], &mut w.fu[0]);
    let mut K = SVector::<f64, NS>::zeros();
    for i in 0..S {
        K.fixed_rows_mut::<NX>(i * NX).copy_from(&w.f[0]);
    }
    let mut last = f64::NAN;
    for _ in 0..MAX_NEWTON {
        stages::<NX, NU, S, NS, F>(tab, h, x, &K, ode, w);
        let mut G = K;
        for i in 0..S {
            let mut r = G.fixed_rows_mut::<NX>(i * NX);
            r -= w.f[i];
        }
        let Some(lu) = Lu::new(jacobian::<NX, NU, S, NS>(tab, h, w)) else {
            return Err(StepFailure {
                step,
                residual: last,
                singular: true,
            });
        };
        lu.solve(&mut G);
        K -= G;
        last = G.amax();
        if !(last.is_finite() && K.iter().all(|v| v.is_finite())) {
            break;
        }
        if last <= NEWTON_TOL * (1.0 + K.amax()) {
            stages::<NX, NU, S, NS, F>(tab, h, x, &K, ode, w);
            return Ok(K);
        }
    }
    Err(StepFailure {
        step,
        residual: last,
        singular: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `dot(x) = lambda x`: one Gauss step is the diagonal Padé approximant of `exp(lambda h)`
    /// (`(1 + z/2) / (1 - z/2)` for the midpoint rule), one Radau IIA step the subdiagonal one
    /// (`1 / (1 - z)` for implicit Euler, a (2, 3) one for three stages).
    #[test]
    fn linear_steps_are_the_pade_approximants() {
        let lambda = -1000.0;
        let ode = |x: &SVector<f64, 1>,
                   f: &mut SVector<f64, 1>,
                   fx: &mut SMatrix<f64, 1, 1>,
                   _: &mut SMatrix<f64, 1, 0>| {
            f[0] = lambda * x[0];
            fx[(0, 0)] = lambda;
        };
        let x = SVector::<f64, 1>::new(1.0);
        let mid = collocation::<1, 0, 1, 1, _>(&GAUSS_1, 1.0, 1, &x, ode, None).expect("step");
        let z = lambda;
        assert!((mid[0] - (1.0 + z / 2.0) / (1.0 - z / 2.0)).abs() < 1e-12);
        let euler = collocation::<1, 0, 1, 1, _>(&RADAU_1, 1.0, 1, &x, ode, None).expect("step");
        assert!((euler[0] - 1.0 / (1.0 - z)).abs() < 1e-15);
        let r3 = collocation::<1, 0, 3, 3, _>(&RADAU_3, 1.0, 1, &x, ode, None).expect("step");
        let pade = (1.0 + 2.0 * z / 5.0 + z * z / 20.0)
            / (1.0 - 3.0 * z / 5.0 + 3.0 * z * z / 20.0 - z * z * z / 60.0);
        assert!((r3[0] - pade).abs() < 1e-12, "{} vs {pade}", r3[0]);
    }

    /// `dx+/dH`, `dx+/dx` and `dx+/du` against central differences, on a nonlinear scalar
    /// model with a control, over two Radau IIA steps.
    #[test]
    fn sensitivities_match_finite_differences() {
        let ode = |x: &SVector<f64, 1>,
                   f: &mut SVector<f64, 1>,
                   fx: &mut SMatrix<f64, 1, 1>,
                   fu: &mut SMatrix<f64, 1, 1>,
                   u: f64| {
            f[0] = -x[0] * x[0] * x[0] + u * x[0].cos();
            fx[(0, 0)] = -3.0 * x[0] * x[0] - u * x[0].sin();
            fu[(0, 0)] = x[0].cos();
        };
        let (x, u, h) = (0.7, 0.4, 0.8);
        let (mut A, mut B, mut dh) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
        let sens = Sensitivities {
            A: &mut A,
            B: &mut B,
            dh: &mut dh,
        };
        collocation::<1, 1, 3, 3, _>(
            &RADAU_3,
            h,
            2,
            &SVector::<f64, 1>::new(x),
            |x: &SVector<f64, 1>, f: &mut _, fx: &mut _, fu: &mut _| ode(x, f, fx, fu, u),
            Some(sens),
        )
        .expect("a step");
        let step = |x: f64, u: f64, h: f64| {
            let x = SVector::<f64, 1>::new(x);
            collocation::<1, 1, 3, 3, _>(
                &RADAU_3,
                h,
                2,
                &x,
                |x: &SVector<f64, 1>, f: &mut _, fx: &mut _, fu: &mut _| ode(x, f, fx, fu, u),
                None,
            )
            .expect("a step")[0]
        };
        let e = 1e-6;
        let fd = |f: &dyn Fn(f64) -> f64| (f(e) - f(-e)) / (2.0 * e);
        let checks = [
            (A[(0, 0)], fd(&|d| step(x + d, u, h))),
            (B[(0, 0)], fd(&|d| step(x, u + d, h))),
            (dh[0], fd(&|d| step(x, u, h + d))),
        ];
        for (exact, fd) in checks {
            assert!((exact - fd).abs() < 1e-8, "{exact} vs {fd}");
        }
    }

    /// A map without a solution of its collocation equations (`dot(x) = 1 + x^2` blows up at
    /// `t = pi/2`) fails with a report, not a NaN.
    #[test]
    fn a_step_past_a_blow_up_fails() {
        let ode = |x: &SVector<f64, 1>,
                   f: &mut SVector<f64, 1>,
                   fx: &mut SMatrix<f64, 1, 1>,
                   _: &mut SMatrix<f64, 1, 0>| {
            f[0] = 1.0 + x[0] * x[0];
            fx[(0, 0)] = 2.0 * x[0];
        };
        let x = SVector::<f64, 1>::new(0.0);
        let r = collocation::<1, 0, 1, 1, _>(&RADAU_1, 10.0, 1, &x, ode, None);
        let e = r.expect_err("implicit Euler has no real solution at h = 10");
        assert_eq!(e.step, 0);
    }
}

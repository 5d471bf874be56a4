//! Evaluation of the model at a point: the linearisation (values and exact derivatives), the
//! objective and the l1 infeasibility.
#![allow(non_snake_case)]

use super::Solver;
use super::kkt::worse;
use crate::error::Error;
use crate::problem::{Problem, dynamics_error};
use crate::stage::{Linearization, Point};
use nalgebra::SVector;

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// Evaluates the model and its derivatives at the current point.
    pub(super) fn linearize(&mut self) -> Result<(), Error> {
        let n = P::N;
        let mut cost = 0.0;
        let mut next = SVector::<f64, NX>::zeros();
        for k in 0..n {
            let (pt, lin) = (&self.pt, &mut self.lin);
            P::dynamics_sens_at(
                k,
                &pt.x[k],
                &pt.u[k],
                &pt.p[k],
                &mut next,
                &mut lin.A[k],
                &mut lin.B[k],
            );
            lin.c[k] = next - pt.x[k + 1];
            cost += P::stage_cost_grad_at(
                k,
                &pt.x[k],
                &pt.u[k],
                &pt.p[k],
                &mut lin.q[k],
                &mut lin.r[k],
            );
            P::constraints_jac(
                &pt.x[k],
                &pt.u[k],
                &pt.p[k],
                &mut lin.g[k],
                &mut lin.Cx[k],
                &mut lin.Cu[k],
            );
            P::constraint_bounds(&pt.p[k], &mut lin.lo[k], &mut lin.hi[k]);
            if k == 0 {
                clear_rows_not_held::<P, NX, NU, NP, NC, NT>(lin, 0);
            }
            if self.layout.any_soft {
                cost += self.linearize_soft(k)?;
            }
            let lin = &self.lin;
            // Values first, then the derivatives, one branch-free pass per block.
            let checks = [
                (finite(lin.c[k].as_slice()), "dynamics"),
                (
                    finite(lin.q[k].as_slice()) & finite(lin.r[k].as_slice()),
                    "stage cost gradient",
                ),
                (finite(lin.g[k].as_slice()), "constraints"),
                (
                    finite(lin.A[k].as_slice()) & finite(lin.B[k].as_slice()),
                    "dynamics Jacobian",
                ),
                (
                    finite(lin.Cx[k].as_slice()) & finite(lin.Cu[k].as_slice()),
                    "constraint Jacobian",
                ),
            ];
            if let Some(&(_, what)) = checks.iter().find(|(ok, _)| !ok) {
                let pt = &self.pt;
                return Err(dynamics_error::<P, NX, NU, NP, NC, NT>(
                    &pt.x[k], &pt.u[k], &pt.p[k], what, k,
                ));
            }
        }
        let (pt, lin) = (&self.pt, &mut self.lin);
        let zero_u = SVector::<f64, NU>::zeros();
        cost += P::terminal_cost_grad(&pt.x[n], &pt.p[n], &mut lin.q[n]);
        P::constraints_jac(
            &pt.x[n],
            &zero_u,
            &pt.p[n],
            &mut lin.g[n],
            &mut lin.Cx[n],
            &mut lin.Cu[n],
        );
        P::constraint_bounds(&pt.p[n], &mut lin.lo[n], &mut lin.hi[n]);
        clear_rows_not_held::<P, NX, NU, NP, NC, NT>(lin, n);
        P::terminal_constraints_jac(&pt.x[n], &pt.p[n], &mut lin.gt, &mut lin.Ct);
        P::terminal_constraint_bounds(&pt.p[n], &mut lin.lot, &mut lin.hit);
        if self.layout.any_soft {
            cost += self.linearize_soft(n)?;
        }
        let lin = &mut self.lin;
        if !(finite(lin.q[n].as_slice()) & finite(lin.gt.as_slice()) & finite(lin.g[n].as_slice()))
        {
            return Err(Error::ModelNonFinite {
                what: "terminal functions",
                stage: n,
            });
        }
        if !(finite(lin.Ct.as_slice())
            & finite(lin.Cx[n].as_slice())
            & finite(lin.Cu[n].as_slice()))
        {
            return Err(Error::ModelNonFinite {
                what: "terminal constraint Jacobian",
                stage: n,
            });
        }
        if !cost.is_finite() {
            return Err(Error::ModelNonFinite {
                what: "objective",
                stage: n,
            });
        }
        self.lin.cost = cost;
        self.hessian()
    }

    pub(super) fn objective_of(&self, pt: &Point<NX, NU, NP, NC, NT>) -> f64 {
        let n = P::N;
        let mut f = P::terminal_cost(&pt.x[n], &pt.p[n]);
        for k in 0..n {
            f += P::stage_cost_at(k, &pt.x[k], &pt.u[k], &pt.p[k]);
        }
        let arrival = self.arrival.as_ref().map_or(0.0, |a| a.cost(&pt.x[0]));
        f + arrival + self.soft_penalty_of(pt)
    }

    /// The violation of the dynamics and the hard rows at `pt`, in one evaluation of the
    /// model: `(l1, max)`, the sum (the infeasibility of the merit function) and the largest
    /// (the feasibility part of the KKT residual, NaN if a value is).
    pub(super) fn violations(&self, pt: &Point<NX, NU, NP, NC, NT>) -> (f64, f64) {
        let n = P::N;
        let (mut l1, mut max) = (0.0, 0.0);
        let mut add = |v: f64| {
            l1 += v;
            max = worse(max, v);
        };
        let mut g = SVector::<f64, NC>::zeros();
        let mut lo = SVector::<f64, NC>::zeros();
        let mut hi = SVector::<f64, NC>::zeros();
        let zero_u = SVector::<f64, NU>::zeros();
        for k in 0..=n {
            if k < n {
                let next = P::dynamics_at(k, &pt.x[k], &pt.u[k], &pt.p[k]);
                for d in (next - pt.x[k + 1]).iter() {
                    add(d.abs());
                }
            }
            let u = if k < n { &pt.u[k] } else { &zero_u };
            P::constraints(&pt.x[k], u, &pt.p[k], &mut g);
            P::constraint_bounds(&pt.p[k], &mut lo, &mut hi);
            for r in 0..NC {
                if P::CONSTRAINT_KINDS[r].holds_at(k, n) && !P::SOFT[r] {
                    add(hard_violation(g[r], lo[r], hi[r]));
                }
            }
        }
        if NT > 0 {
            let mut gt = SVector::<f64, NT>::zeros();
            let mut lot = SVector::<f64, NT>::zeros();
            let mut hit = SVector::<f64, NT>::zeros();
            P::terminal_constraints(&pt.x[n], &pt.p[n], &mut gt);
            P::terminal_constraint_bounds(&pt.p[n], &mut lot, &mut hit);
            for r in (0..NT).filter(|&r| !P::TERMINAL_SOFT[r]) {
                add(hard_violation(gt[r], lot[r], hit[r]));
            }
        }
        (l1, max)
    }
}

/// Violation of `lo <= g <= hi`, NaN if `g` is.
fn hard_violation(g: f64, lo: f64, hi: f64) -> f64 {
    if g.is_nan() {
        f64::NAN
    } else {
        (lo - g).max(0.0) + (g - hi).max(0.0)
    }
}

/// Projects the controls `u` onto their simple bounds (`lo`, `hi` of the path rows that are
/// simple control bounds, per stage): no control outside its bounds is ever handed back.
/// Returns whether any moved.
pub(super) fn project_controls<const NU: usize, const NC: usize>(
    u: &mut [SVector<f64, NU>],
    lo: &[SVector<f64, NC>],
    hi: &[SVector<f64, NC>],
    layout: &crate::stage::Layout,
) -> bool {
    let mut moved = false;
    for (k, uk) in u.iter_mut().enumerate() {
        for c in 0..NU {
            if let Some(r) = layout.control_bound[c] {
                let v = uk[c].max(lo[k][r]).min(hi[k][r]);
                moved |= v != uk[c];
                uk[c] = v;
            }
        }
    }
    moved
}

/// Zeroes the value and the Jacobian rows of the path rows that do not hold at stage `k` (the
/// state rows at stage 0, where `x_0` is fixed; the control rows at stage `N`): they are not
/// part of the problem there, so a derivative that is not finite there is no fault.
fn clear_rows_not_held<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    lin: &mut Linearization<NX, NU, NC, NT>,
    k: usize,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    for r in 0..NC {
        if !P::CONSTRAINT_KINDS[r].holds_at(k, P::N) {
            lin.g[k][r] = 0.0;
            lin.Cx[k].row_mut(r).fill(0.0);
            lin.Cu[k].row_mut(r).fill(0.0);
        }
    }
}

/// Whether every entry is finite: a fold without early exit, which the compiler vectorises.
#[inline]
pub(super) fn finite(v: &[f64]) -> bool {
    v.iter().fold(true, |ok, x| ok & x.is_finite())
}

//! Where a point is least feasible: the worst hard row, named by its source text, and the
//! worst dynamics defect, named by its state, each with its stage, for the report of a solve
//! that did not converge.

use super::report::{Violation, Where};
use crate::problem::{Problem, row_holds};
use crate::stage::Point;
use nalgebra::SVector;

/// Violations at or below this are rounding, not reported.
const REPORTED: f64 = 1e-12;

/// The worst hard row and the worst defect of `pt` (`None` where nothing is violated by more
/// than rounding).
pub(crate) fn locate<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    pt: &Point<NX, NU, NP, NC, NT>,
) -> (Option<Violation>, Option<Violation>)
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let n = P::N;
    let mut row: Option<Violation> = None;
    let mut defect: Option<Violation> = None;
    let worse = |slot: &mut Option<Violation>, v: Violation| {
        let counts = v.amount > REPORTED || v.amount.is_nan();
        if counts && slot.is_none_or(|w| v.amount > w.amount || v.amount.is_nan()) {
            *slot = Some(v);
        }
    };
    let (mut g, mut lo, mut hi) = (
        SVector::<f64, NC>::zeros(),
        SVector::<f64, NC>::zeros(),
        SVector::<f64, NC>::zeros(),
    );
    let zero = SVector::<f64, NU>::zeros();
    for k in 0..=n {
        let u = if k < n { &pt.u[k] } else { &zero };
        if k < n {
            let next = P::dynamics_at(k, &pt.x[k], u, &pt.p[k]);
            for i in 0..NX {
                let what = P::STATE_NAMES[i];
                let amount = (next[i] - pt.x[k + 1][i]).abs();
                worse(
                    &mut defect,
                    Violation {
                        what,
                        at: Where::Dynamics,
                        stage: k,
                        amount,
                    },
                );
            }
        }
        P::constraints(&pt.x[k], u, &pt.p[k], &mut g);
        P::constraint_bounds(&pt.p[k], &mut lo, &mut hi);
        for r in (0..NC).filter(|&r| !P::SOFT[r] && row_holds::<P, NX, NU, NP, NC, NT>(r, k)) {
            let amount = excess(g[r], lo[r], hi[r]);
            let what = P::CONSTRAINT_TEXT[r];
            worse(
                &mut row,
                Violation {
                    what,
                    at: Where::Path,
                    stage: k,
                    amount,
                },
            );
        }
    }
    if NT > 0 {
        let (mut gt, mut lot, mut hit) = (
            SVector::<f64, NT>::zeros(),
            SVector::<f64, NT>::zeros(),
            SVector::<f64, NT>::zeros(),
        );
        P::terminal_constraints(&pt.x[n], &pt.p[n], &mut gt);
        P::terminal_constraint_bounds(&pt.p[n], &mut lot, &mut hit);
        for r in (0..NT).filter(|&r| !P::TERMINAL_SOFT[r]) {
            let amount = excess(gt[r], lot[r], hit[r]);
            let what = P::TERMINAL_CONSTRAINT_TEXT[r];
            worse(
                &mut row,
                Violation {
                    what,
                    at: Where::Terminal,
                    stage: n,
                    amount,
                },
            );
        }
    }
    (row, defect)
}

/// How far `g` lies outside `[lo, hi]` (NaN if `g` is).
fn excess(g: f64, lo: f64, hi: f64) -> f64 {
    if g.is_nan() {
        f64::NAN
    } else {
        (lo - g).max(g - hi).max(0.0)
    }
}

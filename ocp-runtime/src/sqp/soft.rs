//! Soft constraints at the level of the NLP. A soft row `lo <= g <= hi` with weights `l1`,
//! `l2` is `lo - s <= g <= hi + s`, `s >= 0`, with `l1 s + l2/2 s^2` in its stage's cost. The
//! optimal slack of a point is the row's violation, so the slacks are not stored as variables of
//! the point: the objective holds the penalty of the violations, the infeasibility and the
//! merit function ignore the soft rows, and the QP (see the backends) holds one slack per soft
//! row it keeps.
#![allow(non_snake_case)]

use super::Solver;
use crate::error::Error;
use crate::problem::Problem;
use crate::stage::Point;
use nalgebra::SVector;

/// Violation of `lo <= g <= hi`: the optimal slack of the row (0 if `g` is NaN).
#[inline]
pub(super) fn violation(g: f64, lo: f64, hi: f64) -> f64 {
    (lo - g).max(g - hi).max(0.0)
}

/// Penalty `l1 s + l2/2 s^2` of a slack `s`.
#[inline]
pub(super) fn penalty(s: f64, l1: f64, l2: f64) -> f64 {
    s * (l1 + 0.5 * l2 * s)
}

/// Whether the weights of a soft row are usable: finite, non-negative, not both zero.
fn valid(l1: f64, l2: f64) -> bool {
    l1.is_finite() && l2.is_finite() && l1 >= 0.0 && l2 >= 0.0 && l1 + l2 > 0.0
}

/// The complementarity residual of a soft row with value `g` and multiplier `mu`: the row
/// relaxed by its slack `s` is complementary to `mu` (the residual of a hard row, `hard`, on
/// the relaxed bounds), `|mu| <= l1 + l2 s` (the slack's multiplier `nu = l1 + l2 s - |mu|` is
/// non-negative) and `nu` is complementary to `s`, measured as `min(s, nu)` (a product would
/// scale with the weight, which may be large).
pub(super) fn soft_complementarity(
    g: f64,
    lo: f64,
    hi: f64,
    mu: f64,
    l1: f64,
    l2: f64,
    hard: impl Fn(f64, f64, f64, f64) -> (f64, f64),
) -> f64 {
    let s = violation(g, lo, hi);
    let (_, relaxed) = hard(g, lo - s, hi + s, mu);
    let nu = l1 + l2 * s - mu.abs();
    relaxed.max((-nu).max(0.0)).max(s.min(nu.max(0.0)))
}

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// The weights and slacks of the soft rows at stage `k` (and of the terminal rows at
    /// `N`), from the linearisation's values and bounds; returns their penalty.
    pub(super) fn linearize_soft(&mut self, k: usize) -> Result<f64, Error> {
        let n = P::N;
        let lin = &mut self.lin;
        let p = &self.pt.p[k];
        P::soft_weights(p, &mut lin.l1[k], &mut lin.l2[k]);
        let mut cost = 0.0;
        for r in 0..NC {
            lin.s[k][r] = 0.0;
            if !(P::SOFT[r] && P::CONSTRAINT_KINDS[r].holds_at(k, n)) {
                continue;
            }
            let (l1, l2) = (lin.l1[k][r], lin.l2[k][r]);
            if !valid(l1, l2) {
                return Err(Error::InvalidSoftWeights {
                    stage: k,
                    row: r,
                    terminal: false,
                });
            }
            let s = violation(lin.g[k][r], lin.lo[k][r], lin.hi[k][r]);
            lin.s[k][r] = s;
            cost += penalty(s, l1, l2);
        }
        if k == n {
            P::terminal_soft_weights(p, &mut lin.l1t, &mut lin.l2t);
            for r in 0..NT {
                lin.st[r] = 0.0;
                if !P::TERMINAL_SOFT[r] {
                    continue;
                }
                let (l1, l2) = (lin.l1t[r], lin.l2t[r]);
                if !valid(l1, l2) {
                    return Err(Error::InvalidSoftWeights {
                        stage: n,
                        row: r,
                        terminal: true,
                    });
                }
                let s = violation(lin.gt[r], lin.lot[r], lin.hit[r]);
                lin.st[r] = s;
                cost += penalty(s, l1, l2);
            }
        }
        Ok(cost)
    }

    /// Penalty of the soft rows' violations at `pt` (weights that are not usable count as
    /// zero here: the linearisation reports them).
    pub(super) fn soft_penalty_of(&self, pt: &Point<NX, NU, NP, NC, NT>) -> f64 {
        if !self.layout.any_soft {
            return 0.0;
        }
        let mut total = 0.0;
        visit::<P, NX, NU, NP, NC, NT>(pt, &mut |_, _, s, l1, l2| {
            if valid(l1, l2) {
                total += penalty(s, l1, l2);
            }
        });
        total
    }

    /// Keeps the slacks of the current point for [`slack`](Self::slack); returns the largest.
    pub(super) fn update_slacks(&mut self) -> f64 {
        if self.layout.any_soft {
            let (slack, slack_t) = (&mut self.slack, &mut self.slack_t);
            visit::<P, NX, NU, NP, NC, NT>(&self.pt, &mut |k, r, s, _, _| match k {
                Some(k) => slack[k][r] = s,
                None => slack_t[r] = s,
            });
        }
        self.max_slack()
    }

    /// The largest slack of the current point.
    fn max_slack(&self) -> f64 {
        self.slack
            .iter()
            .map(|s| s.amax())
            .fold(self.slack_t.amax(), f64::max)
    }

    /// The QP's slacks: the violation of each soft row linearised along the step, into
    /// `step.s` and `step.st`.
    pub(super) fn step_slacks(&mut self) {
        if !self.layout.any_soft {
            return;
        }
        let n = P::N;
        let (lin, step) = (&self.lin, &mut self.step);
        for k in 0..=n {
            for r in 0..NC {
                step.s[k][r] = 0.0;
                if !(P::SOFT[r] && P::CONSTRAINT_KINDS[r].holds_at(k, n)) {
                    continue;
                }
                let mut v = lin.g[k][r] + (lin.Cx[k].row(r) * step.dx[k])[0];
                if k < n {
                    v += (lin.Cu[k].row(r) * step.du[k])[0];
                }
                step.s[k][r] = violation(v, lin.lo[k][r], lin.hi[k][r]);
            }
        }
        for r in 0..NT {
            step.st[r] = 0.0;
            if P::TERMINAL_SOFT[r] {
                let v = lin.gt[r] + (lin.Ct.row(r) * step.dx[n])[0];
                step.st[r] = violation(v, lin.lot[r], lin.hit[r]);
            }
        }
    }

    /// Change of the soft rows' penalty from the point's slacks to the QP's: an upper bound
    /// of the penalty's directional derivative along the step (the penalty of the linearised
    /// violation is convex in the step length).
    pub(super) fn soft_slope(&self) -> f64 {
        if !self.layout.any_soft {
            return 0.0;
        }
        let (lin, step) = (&self.lin, &self.step);
        let mut d = 0.0;
        for k in 0..lin.s.len() {
            for r in 0..NC {
                let (l1, l2) = (lin.l1[k][r], lin.l2[k][r]);
                d += penalty(step.s[k][r], l1, l2) - penalty(lin.s[k][r], l1, l2);
            }
        }
        for r in 0..NT {
            let (l1, l2) = (lin.l1t[r], lin.l2t[r]);
            d += penalty(step.st[r], l1, l2) - penalty(lin.st[r], l1, l2);
        }
        d
    }

    /// Slacks of the soft rows of stage `k` at the current point, one per row: the amount by
    /// which the point violates the row, which the objective prices with `l1 s + l2/2 s^2`
    /// (zero for hard rows and rows that do not hold at `k`). Path rows (length `NC`) for
    /// `k < N`; the terminal rows (length `NT`) for `k = N`. Kept consistent by `solve`,
    /// `rti_feedback` and `shift`. Its length and rows change at `k = N`: for the same rows at
    /// every stage see [`path_slack`](Self::path_slack) and
    /// [`terminal_slack`](Self::terminal_slack).
    ///
    /// # Panics
    /// If `k > N`.
    pub fn slack(&self, k: usize) -> &[f64] {
        if k == P::N {
            self.slack_t.as_slice()
        } else {
            self.slack[k].as_slice()
        }
    }

    /// Slacks of the path rows at the last stage `N` (the state rows hold there), length
    /// `NC`; [`slack`](Self::slack)`(N)` gives the terminal rows'.
    #[deprecated(note = "use `path_slack(N)`, which takes every stage `0..=N` alike")]
    pub fn path_slack_at_end(&self) -> &[f64] {
        self.slack[P::N].as_slice()
    }

    /// Slacks of the soft path rows at stage `k` (`0..=N`), length `NC`, one per path row: the
    /// amount by which the current point violates the row (zero for hard rows and rows that do
    /// not hold at `k`). Unlike [`slack`](Self::slack), the same rows at every stage, `N`
    /// included; the terminal rows' are [`terminal_slack`](Self::terminal_slack).
    ///
    /// # Panics
    /// If `k > N`.
    pub fn path_slack(&self, k: usize) -> &[f64] {
        self.slack[k].as_slice()
    }

    /// Slacks of the soft terminal rows at the current point, length `NT`, one per terminal row
    /// (zero for hard rows).
    pub fn terminal_slack(&self) -> &[f64] {
        self.slack_t.as_slice()
    }
}

/// Calls `f(stage, row, slack, l1, l2)` for every soft row of `pt` (stage `None` for the
/// terminal rows) with the row's violation and weights.
fn visit<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>(
    pt: &Point<NX, NU, NP, NC, NT>,
    f: &mut dyn FnMut(Option<usize>, usize, f64, f64, f64),
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let n = P::N;
    let (mut g, mut lo, mut hi) = (SVector::zeros(), SVector::zeros(), SVector::zeros());
    let (mut l1, mut l2) = (SVector::zeros(), SVector::zeros());
    let zero_u = SVector::<f64, NU>::zeros();
    for k in 0..=n {
        let u = if k < n { &pt.u[k] } else { &zero_u };
        P::constraints(&pt.x[k], u, &pt.p[k], &mut g);
        P::constraint_bounds(&pt.p[k], &mut lo, &mut hi);
        P::soft_weights(&pt.p[k], &mut l1, &mut l2);
        for r in 0..NC {
            if P::SOFT[r] && P::CONSTRAINT_KINDS[r].holds_at(k, n) {
                f(Some(k), r, violation(g[r], lo[r], hi[r]), l1[r], l2[r]);
            }
        }
    }
    if NT > 0 {
        let (mut g, mut lo, mut hi) = (SVector::zeros(), SVector::zeros(), SVector::zeros());
        let (mut l1, mut l2) = (SVector::zeros(), SVector::zeros());
        P::terminal_constraints(&pt.x[n], &pt.p[n], &mut g);
        P::terminal_constraint_bounds(&pt.p[n], &mut lo, &mut hi);
        P::terminal_soft_weights(&pt.p[n], &mut l1, &mut l2);
        for r in 0..NT {
            if P::TERMINAL_SOFT[r] {
                f(None, r, violation(g[r], lo[r], hi[r]), l1[r], l2[r]);
            }
        }
    }
}

//! The time grid: `dt 0.05;` (uniform), `dt [0.05, 0.1, …];` and `dt geometric(first, ratio);`
//! (nonuniform, fixed at compile time), or `dt h;` with `h` a param (each stage's interval set
//! at run time).
//!
//! On a fixed nonuniform grid the interval is the graph variable [`Var::Dt`], read from the
//! grid by stage, and the stage cost is weighted by `dt_k / dt_0`, so that its sum approximates
//! the same integral as on a uniform grid of step `dt_0` (the least-squares residuals by the
//! square root of the weight, which keeps their Hessian Gauss-Newton's); the terminal cost and
//! the soft rows' penalties are not weighted. With a param interval
//! the cost is as written: the user weights it with the param where they want to.

use super::{Cost, Lower};
use crate::ast::expr::{Kind, Spans};
use crate::ast::{DtValue, Expr};
use crate::discretize::Interval;
use crate::graph::{F1, Graph, Var};

/// How `dt` was given, as read.
pub(super) enum Step {
    Uniform(f64),
    List(Vec<f64>, proc_macro2::Span),
    Geometric { first: f64, ratio: f64, at: Spans },
    Param(usize),
}

/// The grid a problem is solved on.
pub(super) struct Grid {
    /// The first interval (`DT`); NaN with a param interval.
    pub dt: f64,
    /// The intervals of a fixed nonuniform grid; empty otherwise.
    pub intervals: Vec<f64>,
    /// The param that holds each stage's interval.
    pub param: Option<usize>,
}

/// The largest ratio of two intervals of one grid, beyond which a grid is surely a mistake
/// (and the interpolating shift loses its meaning).
const MAX_SPREAD: f64 = 1e6;

impl Lower<'_> {
    /// Reads the value of `dt`, recording what is wrong with it.
    pub(super) fn step(&mut self, value: &DtValue) -> Option<Step> {
        let value = match value {
            DtValue::List(values, span) => {
                if values.is_empty() {
                    self.cx
                        .error_at(*span, "expected at least one interval in `dt [..]`");
                    return None;
                }
                let mut out = Vec::with_capacity(values.len());
                for v in values {
                    out.push(self.positive(v)?);
                }
                return Some(Step::List(out, *span));
            }
            DtValue::Expr(e) => e,
        };
        match &value.unparen().top().kind {
            Kind::Name(name) => {
                if let Some(j) = self.params.iter().position(|p| name == p) {
                    return Some(Step::Param(j));
                }
                let what = if self.states.iter().any(|x| name == x) {
                    Some("a state")
                } else if self.controls.iter().any(|u| name == u) {
                    Some("a control")
                } else {
                    None
                };
                if let Some(what) = what {
                    self.cx.push(value.error(format!(
                        "`dt` takes seconds, a grid `[..]`, `geometric(first, ratio)` or a param; `{name}` is {what}"
                    )));
                    return None;
                }
            }
            Kind::Call {
                func,
                args,
                method: false,
                ..
            } if func == "geometric" => {
                let [first, ratio] = args[..] else {
                    self.cx.push(value.error(
                        "expected `geometric(first, ratio)`: the first interval and the ratio of each to the one before",
                    ));
                    return None;
                };
                let (e1, e2) = (value.at(first), value.at(ratio));
                let (first, ratio) = (self.positive(&e1)?, self.positive(&e2)?);
                return Some(Step::Geometric {
                    first,
                    ratio,
                    at: value.spans(),
                });
            }
            _ => {}
        }
        self.positive(value).map(Step::Uniform)
    }

    /// A positive finite compile-time number.
    fn positive(&mut self, e: &Expr) -> Option<f64> {
        let v = self.constant(e)?;
        if v > 0.0 && v.is_finite() {
            Some(v)
        } else {
            self.cx
                .push(e.error(format!("`dt` must be positive, found {v}")));
            None
        }
    }

    /// The grid of a horizon of `n` intervals, and the interval the integrator covers
    /// (`Interval::Fixed` on a uniform grid). A fixed grid of the wrong length is reported.
    pub(super) fn grid(&mut self, step: Option<Step>, n: usize) -> (Grid, Interval) {
        let uniform = |dt: f64| {
            let grid = Grid {
                dt,
                intervals: Vec::new(),
                param: None,
            };
            (grid, Interval::Fixed(dt))
        };
        let intervals = match step {
            None => return uniform(1.0),
            Some(Step::Uniform(dt)) => return uniform(dt),
            Some(Step::Param(j)) => {
                let grid = Grid {
                    dt: f64::NAN,
                    intervals: Vec::new(),
                    param: Some(j),
                };
                return (grid, Interval::Free(self.g.var(Var::P(j))));
            }
            Some(Step::List(values, span)) => {
                if values.len() != n {
                    self.cx.error_at(
                        span,
                        format!(
                            "the horizon has {n} intervals but `dt [..]` gives {}",
                            values.len()
                        ),
                    );
                    return uniform(values[0]);
                }
                values
            }
            Some(Step::Geometric { first, ratio, at }) => {
                let values: Vec<f64> = (0..n).map(|k| first * ratio.powi(k as i32)).collect();
                let (lo, hi) = values.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
                if hi / lo > MAX_SPREAD {
                    self.cx.push(at.error(format!(
                        "over {n} intervals this grid spans {lo:e} to {hi:e} s; keep the ratio of the longest to the shortest interval below {MAX_SPREAD:e}"
                    )));
                    return uniform(first);
                }
                values
            }
        };
        if intervals.iter().all(|&v| v == intervals[0]) {
            return uniform(intervals[0]);
        }
        let grid = Grid {
            dt: intervals[0],
            intervals,
            param: None,
        };
        (grid, Interval::Free(self.g.var(Var::Dt)))
    }
}

/// Weights the stage cost by `dt_k / dt_0` on a fixed nonuniform grid.
pub(super) fn weight(g: &mut Graph, cost: &mut Cost, grid: &Grid) {
    if grid.intervals.is_empty() {
        return;
    }
    let dt = g.var(Var::Dt);
    let inv = g.constant(1.0 / grid.dt);
    let w = g.mul(dt, inv);
    cost.plain = g.mul(w, cost.plain);
    let root = g.f1(F1::Sqrt, w);
    for r in &mut cost.lsq {
        *r = g.mul(root, *r);
    }
}

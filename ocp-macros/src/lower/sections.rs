//! The statements of each block: `dot(s) = e;` in `dynamics`, `stage += e;` and
//! `terminal += e;` in `minimize` (a whole term may be `lsq(r1, r2, …)`), constraints in `subject_to`
//! and `terminal_constraints` (where a trailing `, soft(…)` belongs).

use super::expr::{
    BOUND, FREE, INITIAL_CONSTRAINT, SOFT_WEIGHT, TERMINAL_CONSTRAINT, TERMINAL_COST,
};
use super::{Block, Constraint, Cost, Kind, Lower};
use crate::ast::expr::{BinOp, Kind as E};
use crate::ast::{Expr, Soft, Stmt};
use crate::graph::{Graph, Id, Node, Var};
use proc_macro2::Span;

/// Most sub-intervals of `between(M)`.
const MAX_BETWEEN: i64 = 64;

impl Lower<'_> {
    /// `dot(s) = e;`, or `next(s) = e;` in `dynamics discrete`.
    pub(super) fn dynamics_stmt(&mut self, stmt: &Stmt, ode: &mut [Option<Id>], discrete: bool) {
        let stmt = self.misplaced_soft(stmt);
        let (eq, other) = if discrete {
            ("next", "dot")
        } else {
            ("dot", "next")
        };
        let Stmt::Assign { lhs, rhs, .. } = stmt else {
            self.cx.push(
                stmt.spans()
                    .error(format!("expected `{eq}(state) = expression;`")),
            );
            return;
        };
        let target = match &lhs.top().kind {
            E::Call {
                func,
                args,
                method: false,
                ..
            } if func == eq && args.len() == 1 => lhs.at(args[0]),
            E::Call {
                func,
                method: false,
                ..
            } if func == other => {
                self.skipped += 1;
                let why = if discrete {
                    "`dynamics discrete` gives the next state: write `next(state) = …;`, or drop `discrete` for a continuous model"
                } else {
                    "`next(state) = …` belongs to a discrete map: write `dynamics discrete { … }`, or give `dot(state) = …;`"
                };
                self.cx.push(lhs.error(why));
                return;
            }
            _ => {
                self.skipped += 1;
                self.cx
                    .push(lhs.error(format!("expected `{eq}(state)` on the left of `=`")));
                return;
            }
        };
        let rhs = self.expr(rhs, FREE);
        let slot = match self.try_expr(&target, FREE) {
            Ok(id) => match self.g.node(id) {
                Node::Var(Var::X(i)) if self.constant_slots.contains(&i) => {
                    let what = if self.states[i] == "T" {
                        "the final time of `time free`"
                    } else {
                        "a global"
                    };
                    self.cx.push(target.error(format!(
                        "`{}` is {what}, one value for the whole horizon: it has no dynamics",
                        target.text()
                    )));
                    return;
                }
                Node::Var(Var::X(i)) => i,
                Node::Var(v) => {
                    let noun = match v {
                        Var::U(_) => "control",
                        _ => "param",
                    };
                    self.cx.push(target.error(format!(
                        "`{eq}(…)` takes a state, but `{}` is a {noun}",
                        target.text()
                    )));
                    return;
                }
                _ => {
                    self.cx
                        .push(target.error(format!("`{eq}(…)` takes a state")));
                    return;
                }
            },
            Err(errors) => {
                self.skipped += 1;
                for e in errors {
                    self.cx.push(e);
                }
                return;
            }
        };
        if ode[slot].is_some() {
            self.cx.push(lhs.error(format!(
                "state `{}` has two `{eq}` equations; give each state exactly one",
                self.states[slot]
            )));
            return;
        }
        ode[slot] = Some(rhs);
    }

    pub(super) fn cost_stmt(&mut self, stmt: &Stmt, stage: &mut Cost, terminal: &mut Cost) {
        let stmt = self.misplaced_soft(stmt);
        let target = |e: &Expr| match &e.top().kind {
            E::Name(id) if id == "stage" => Some(0),
            E::Name(id) if id == "terminal" => Some(1),
            _ => None,
        };
        let (which, rhs) = match stmt {
            Stmt::Assign { lhs, eq, .. } if target(lhs).is_some() => {
                let which = ["stage", "terminal"][target(lhs).unwrap_or(0)];
                self.cx
                    .error_at(*eq, format!("cost terms are summed: write `{which} += …;`"));
                return;
            }
            Stmt::AddAssign { lhs, rhs, .. } if target(lhs).is_some() => {
                (target(lhs).unwrap_or(0), rhs)
            }
            _ => {
                self.cx.push(
                    stmt.spans()
                        .error("expected `stage += expression;` or `terminal += expression;`"),
                );
                return;
            }
        };
        let (role, cost) = match which {
            0 => (FREE, stage),
            _ => (TERMINAL_COST, terminal),
        };
        let term = rhs.unparen();
        if let E::Call {
            func,
            args,
            method: false,
            paren,
        } = &term.top().kind
            && func == "lsq"
        {
            if args.is_empty() {
                self.cx.error_at(
                    *paren,
                    "`lsq` needs at least one residual, as in `lsq(w1 * r1, w2 * r2)`",
                );
            }
            for &a in args {
                let r = self.expr(&term.at(a), role);
                cost.lsq.push(r);
            }
            return;
        }
        let e = self.expr(rhs, role);
        cost.plain = self.g.add(cost.plain, e);
    }

    /// A `, soft(…)` or `, between(…)` outside the constraint blocks: an error at the keyword,
    /// and the statement it follows, lowered as if it were not there (so that the mistake
    /// leaves no follow-on error, such as a state without dynamics).
    fn misplaced_soft<'s>(&mut self, stmt: &'s Stmt) -> &'s Stmt {
        match stmt {
            Stmt::Soft { stmt, soft } => {
                self.cx.error_at(
                    soft.kw,
                    "`soft(…)` belongs after a constraint of `subject_to` or `terminal_constraints`",
                );
                self.misplaced_soft(stmt)
            }
            Stmt::Between { stmt, kw, .. } => {
                self.cx.error_at(
                    *kw,
                    "`between(…)` belongs after a constraint of `subject_to`",
                );
                self.misplaced_soft(stmt)
            }
            _ => stmt,
        }
    }

    /// `stmt, between(M)`: the constraint, lowered with `tau` in scope, and the number of
    /// sub-intervals, an integer constant in 2..=64. Errors at `between` on a terminal or
    /// control-only row.
    fn between_stmt(
        &mut self,
        (stmt, kw, m): (&Stmt, Span, &Expr),
        block: Block,
    ) -> Option<Constraint> {
        let before = self.cx.count();
        let n = match self.int(m) {
            Some(n) if (2..=MAX_BETWEEN).contains(&n) => Some(n as usize),
            Some(n) => {
                self.cx.push(m.error(format!(
                    "`between` takes a number of sub-intervals from 2 to {MAX_BETWEEN}, found {n}"
                )));
                None
            }
            None => None,
        };
        match block {
            Block::Terminal => self.cx.error_at(
                kw,
                "`between(…)` belongs to a path constraint: a terminal constraint holds at x_N only, after the last interval",
            ),
            Block::Initial => self.cx.error_at(
                kw,
                "`between(…)` belongs to a path constraint: an initial constraint holds at x_0 only",
            ),
            Block::Path if self.discrete => self.cx.error_at(
                kw,
                "`between(…)` needs a continuous model: with `dynamics discrete` there is nothing between the samples",
            ),
            Block::Path => {}
        }
        let outer = std::mem::replace(&mut self.tau_ok, true);
        let c = self.constraint_stmt(stmt, block);
        self.tau_ok = outer;
        let c = c?;
        if c.kind == Kind::Control {
            self.cx.error_at(
                kw,
                "`between(…)` on a constraint of controls only would repeat the same row: controls are held over the interval",
            );
            return None;
        }
        if self.cx.count() > before {
            return None;
        }
        Some(Constraint { between: n, ..c })
    }

    /// The weights `(l1, l2)` of `soft(…)`, each a positive constant or an expression of
    /// constants and params (an omitted weight is 0).
    fn soft_weights(&mut self, soft: &Soft) -> (Id, Id) {
        let outer = std::mem::replace(&mut self.tau_ok, false);
        let mut weight = |e: &Option<Expr>| match e {
            None => self.g.constant(0.0),
            Some(e) => {
                let before = self.cx.count();
                let id = self.expr(e, SOFT_WEIGHT);
                if self.cx.count() == before
                    && let Some(v) = self.g.as_const(id)
                    && !(v > 0.0 && v.is_finite())
                {
                    self.cx.push(e.error(format!(
                        "a soft-constraint weight must be positive and finite, found {v}"
                    )));
                }
                id
            }
        };
        let w = (weight(&soft.l1), weight(&soft.l2));
        self.tau_ok = outer;
        w
    }

    pub(super) fn constraint_stmt(&mut self, stmt: &Stmt, block: Block) -> Option<Constraint> {
        if let Stmt::Between { stmt, kw, m } = stmt {
            return self.between_stmt((stmt, *kw, m), block);
        }
        if let Stmt::Soft { stmt, soft } = stmt {
            let w = self.soft_weights(soft);
            let c = self.constraint_stmt(stmt, block)?;
            return Some(Constraint { soft: Some(w), ..c });
        }
        let role = match block {
            Block::Path => FREE,
            Block::Initial => INITIAL_CONSTRAINT,
            Block::Terminal => TERMINAL_CONSTRAINT,
        };
        let inf = self.g.constant(f64::INFINITY);
        let ninf = self.g.constant(f64::NEG_INFINITY);
        let before = self.cx.count();
        let (g, lo, hi, bound_spans) = match stmt {
            Stmt::In { expr, range } => {
                let g = self.expr(expr, role);
                let r = range.unparen();
                let E::Range { closed, op, lo, hi } = r.top().kind else {
                    self.cx
                        .push(range.error("expected an inclusive range `lo..=hi`"));
                    return None;
                };
                if !closed && hi.is_some() {
                    self.cx.push(op.error(
                        "a constraint range must include its upper end: write `lo..=hi` instead of `lo..hi`",
                    ));
                    return None;
                }
                let lo = lo.map_or(ninf, |e| self.expr(&r.at(e), BOUND));
                let hi = hi.map_or(inf, |e| self.expr(&r.at(e), BOUND));
                (g, lo, hi, range.spans())
            }
            Stmt::Expr(e) => match e.top().kind {
                E::Binary {
                    op: op @ (BinOp::Ge | BinOp::Le | BinOp::Eq),
                    l,
                    r,
                    ..
                } => {
                    let (le, re) = (e.at(l), e.at(r));
                    let l = self.expr(&le, role);
                    let r = self.expr(&re, role);
                    // The side that uses no variable of the optimisation is the bound.
                    let decision = |g: &Graph, id: Id| g.uses(id).decision();
                    let (g, b, flip, spans) = if !decision(&self.g, r) {
                        (l, r, false, re.spans())
                    } else if !decision(&self.g, l) {
                        (r, l, true, le.spans())
                    } else {
                        let zero = self.g.constant(0.0);
                        (self.g.sub(l, r), zero, false, e.spans())
                    };
                    let (lo, hi) = match (op, flip) {
                        (BinOp::Eq, _) => (b, b),
                        (BinOp::Ge, false) | (BinOp::Le, true) => (b, inf),
                        _ => (ninf, b),
                    };
                    (g, lo, hi, spans)
                }
                E::Binary {
                    op: BinOp::Gt | BinOp::Lt,
                    op_span,
                    ..
                } => {
                    self.cx.push(
                        op_span.error("strict inequalities are not supported; use `>=` or `<=`"),
                    );
                    return None;
                }
                _ => return self.not_a_constraint(stmt),
            },
            _ => return self.not_a_constraint(stmt),
        };
        if self.cx.count() > before {
            // The row is broken; what it depends on is unknown, so say nothing more about it.
            return None;
        }
        let uses = self.g.uses(g);
        let kind = match (uses.states, uses.controls) {
            (true, _) if block == Block::Initial => Kind::Initial,
            (true, true) => Kind::Mixed,
            (true, false) => Kind::State,
            (false, true) => Kind::Control,
            (false, false) => {
                self.cx.push(stmt.spans().error(
                    "this constraint depends on no state and no control, so it constrains nothing",
                ));
                return None;
            }
        };
        Some(Constraint {
            g,
            lo,
            hi,
            kind,
            spans: stmt.spans(),
            bound_spans,
            soft: None,
            between: None,
            text: self.source_text(stmt),
        })
    }

    /// The row `T in lo..=hi` of `time free in lo..=hi` for the state slot `t` of `T`, and the
    /// first guess of `T`: the middle of constant bounds, else a finite bound (twice the
    /// lower one), else 1.
    pub(super) fn time_row(&mut self, range: &Expr, t: usize) -> Option<(Constraint, f64)> {
        let r = range.unparen();
        let E::Range { closed, lo, hi, .. } = r.top().kind else {
            self.cx
                .push(range.error(
                    "expected the range of the final time, as in `time free in 0.5..=20.0`",
                ));
            return None;
        };
        if !closed && hi.is_some() {
            self.cx.push(
                range.error(
                    "the range of the final time must include its upper end: write `lo..=hi`",
                ),
            );
            return None;
        }
        let before = self.cx.count();
        let inf = self.g.constant(f64::INFINITY);
        let lo_id = lo.map_or(self.g.constant(0.0), |e| self.expr(&r.at(e), BOUND));
        let hi_id = hi.map_or(inf, |e| self.expr(&r.at(e), BOUND));
        if self.cx.count() > before {
            return None;
        }
        let (clo, chi) = (self.g.as_const(lo_id), self.g.as_const(hi_id));
        if let Some(v) = clo
            && (v < 0.0 || v.is_nan())
        {
            self.cx.push(range.error(format!(
                "the final time cannot be negative: its lower bound is {v}"
            )));
            return None;
        }
        if let Some(v) = chi
            && (v <= 0.0 || v.is_nan())
        {
            self.cx.push(range.error(format!(
                "the final time must be allowed above 0: its upper bound is {v}"
            )));
            return None;
        }
        let guess = match (clo, chi) {
            (Some(a), Some(b)) if b.is_finite() => 0.5 * (a + b),
            (Some(a), _) if a > 0.0 => 2.0 * a,
            (_, Some(b)) if b.is_finite() => 0.5 * b,
            _ => 1.0,
        };
        let g = self.g.var(Var::X(t));
        let row = Constraint {
            g,
            lo: lo_id,
            hi: hi_id,
            kind: Kind::State,
            spans: range.spans(),
            bound_spans: range.spans(),
            soft: None,
            between: None,
            text: format!("T in {}", range.text()),
        };
        Some((row, guess))
    }

    /// The source text of a constraint, for reports: the statement as written, with the values
    /// of the loop variables it is unrolled at.
    fn source_text(&self, stmt: &Stmt) -> String {
        let text = match stmt {
            Stmt::In { expr, range } => format!("{} in {}", expr.full_text(), range.full_text()),
            Stmt::Expr(e) => e.full_text(),
            Stmt::Soft { stmt, .. } | Stmt::Between { stmt, .. } => return self.source_text(stmt),
            _ => String::new(),
        };
        if self.scope.loops.is_empty() {
            return text;
        }
        let at: Vec<String> = self
            .scope
            .loops
            .iter()
            .map(|(name, v)| format!("{name} = {v}"))
            .collect();
        format!("{text} ({})", at.join(", "))
    }

    fn not_a_constraint(&mut self, stmt: &Stmt) -> Option<Constraint> {
        self.cx
            .push(stmt.spans().error(
                "expected a constraint: `e in lo..=hi;`, `e >= b;`, `e <= b;` or `e == b;`",
            ));
        None
    }
}

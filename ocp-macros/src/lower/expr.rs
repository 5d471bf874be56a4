//! Expressions into the graph: one forward pass over the expression's nodes (children come
//! first), checking on the way what the expression may use (its [`Role`]), that functions exist
//! and are called right, and that no constant part is certainly wrong (a division by zero,
//! `sqrt` of a negative number, a value that overflows).

use super::Lower;
use super::consts::IntError;
use super::names::Sym;
use crate::ast::expr::{BinOp, Kind, Spans};
use crate::ast::{Expr, VarKind};
use crate::builtins::{self, Build};
use crate::graph::{Id, Var};

/// Which variables an expression may use, and how to say so when it uses another:
/// "{what} cannot {verb} the {kind} `{name}`{why}".
#[derive(Clone, Copy)]
pub struct Role {
    pub states: bool,
    pub controls: bool,
    pub params: bool,
    pub what: &'static str,
    pub verb: &'static str,
    pub why: &'static str,
}

pub const FREE: Role = Role {
    states: true,
    controls: true,
    params: true,
    what: "",
    verb: "use",
    why: "",
};
pub const CONST: Role = Role {
    states: false,
    controls: false,
    params: false,
    what: "a compile-time constant",
    verb: "use",
    why: "",
};
pub const BOUND: Role = Role {
    states: false,
    controls: false,
    params: true,
    what: "a bound",
    verb: "depend on",
    why: ": bounds may use constants and params only",
};
pub const SOFT_WEIGHT: Role = Role {
    states: false,
    controls: false,
    params: true,
    what: "a soft-constraint weight",
    verb: "depend on",
    why: ": weights may use constants and params only",
};
pub const TERMINAL_COST: Role = Role {
    states: true,
    controls: false,
    params: true,
    what: "the terminal cost",
    verb: "use",
    why: ": it is evaluated at the last state x_N, where there is no control",
};
pub const INITIAL_CONSTRAINT: Role = Role {
    states: true,
    controls: false,
    params: true,
    what: "an initial constraint",
    verb: "use",
    why: ": it holds at the initial state x_0; constrain u_0 in `subject_to`",
};
pub const TERMINAL_CONSTRAINT: Role = Role {
    states: true,
    controls: false,
    params: true,
    what: "a terminal constraint",
    verb: "use",
    why: ": it holds at the last state x_N, where there is no control",
};

/// Largest magnitude of a `powi` exponent (its derivatives lower it, and must not overflow).
const MAX_POWI: i64 = 1 << 20;

/// The errors of an expression that could not be lowered (none when they were reported
/// already, at a broken constant).
pub type Errors = Vec<syn::Error>;

/// A name used in an expression: `name` alone, or `name[index]`.
#[derive(Clone, Copy)]
pub struct Ref<'a> {
    pub name: &'a str,
    /// The name's own spans.
    pub at: Spans,
    /// The index's value and spans, for `name[index]`.
    pub index: Option<(i64, Spans)>,
    /// The whole reference.
    pub whole: Spans,
}

impl Lower<'_> {
    /// Lowers an expression into the graph. Errors are recorded and yield a zero node.
    pub(super) fn expr(&mut self, e: &Expr, role: Role) -> Id {
        match self.try_expr(e, role) {
            Ok(id) => id,
            Err(errors) => {
                for err in errors {
                    self.cx.push(err);
                }
                self.g.constant(0.0)
            }
        }
    }

    /// Lowers an expression, or returns every error in it.
    pub(super) fn try_expr(&mut self, e: &Expr, role: Role) -> Result<Id, Errors> {
        let range = e.range();
        let base = *range.start();
        let len = range.clone().count();
        // Index expressions and `powi` exponents are integers, evaluated where they are used:
        // their nodes are not lowered as numbers. Each is the run of nodes just before its
        // parent, so one backward pass marks them.
        let mut int_only = vec![false; len];
        let mut skip_from = u32::MAX;
        for i in range.clone().rev() {
            if i >= skip_from {
                int_only[(i - base) as usize] = true;
                continue;
            }
            let int_child = match &e.node(i).kind {
                Kind::Index { index, .. } => Some(*index),
                Kind::Call { func, args, .. }
                    if args.len() == 2
                        && builtins::function(&func.to_string())
                            .is_some_and(|f| matches!(f.build, Build::Powi)) =>
                {
                    Some(args[1])
                }
                _ => None,
            };
            if let Some(c) = int_child {
                skip_from = e.node(c).first;
            }
        }
        let mut vals: Vec<Option<Id>> = vec![None; len];
        let mut errors = Errors::new();
        let mut failed = false;
        for i in range {
            let k = (i - base) as usize;
            if int_only[k] {
                continue;
            }
            let children: Vec<u32> = children(&e.node(i).kind);
            if children.iter().any(|&c| {
                let c = (c - base) as usize;
                !int_only[c] && vals[c].is_none()
            }) {
                continue;
            }
            let val = |j: u32| vals[(j - base) as usize].expect("lowered child");
            match self.node(e, i, role, &val) {
                Ok(id) => vals[k] = Some(id),
                Err(Some(err)) => errors.push(err),
                Err(None) => failed = true,
            }
        }
        match vals[len - 1] {
            Some(id) => Ok(id),
            None => {
                debug_assert!(failed || !errors.is_empty());
                Err(errors)
            }
        }
    }

    /// Lowers node `i` of `e`, its children being lowered (`val`). `Err(None)`: the error is
    /// already reported.
    fn node(
        &mut self,
        e: &Expr,
        i: u32,
        role: Role,
        val: &dyn Fn(u32) -> Id,
    ) -> Result<Id, Option<syn::Error>> {
        let here = e.at(i);
        Ok(match &e.node(i).kind {
            Kind::Num(n) => match n.value {
                Some(v) => self.g.constant(v),
                None if is_number(&n.lit) => {
                    return Err(Some(here.error("this number is too large for an `f64`")));
                }
                _ => return Err(Some(here.error("expected a number"))),
            },
            Kind::Paren(a) => val(*a),
            Kind::Neg(a) => self.g.neg(val(*a)),
            Kind::Binary {
                op, op_span, l, r, ..
            } => {
                let (a, b) = (val(*l), val(*r));
                let id = match op {
                    BinOp::Add => self.g.add(a, b),
                    BinOp::Sub => self.g.sub(a, b),
                    BinOp::Mul => self.g.mul(a, b),
                    BinOp::Div => {
                        if self.g.is_const(b, 0.0) {
                            return Err(Some(
                                e.at(*r)
                                    .error("division by zero: this divisor is the constant 0"),
                            ));
                        }
                        self.g.div(a, b)
                    }
                    op if op.is_comparison() => {
                        return Err(Some(op_span.error(
                            "a comparison is only allowed as a whole constraint in `subject_to`",
                        )));
                    }
                    op => {
                        return Err(Some(op_span.error(format!(
                            "unsupported operator `{}`; expected `+`, `-`, `*` or `/`",
                            op.as_str()
                        ))));
                    }
                };
                self.finite(&here, id, &[a, b])?
            }
            Kind::Range { .. } => {
                return Err(Some(here.error(
                    "a range is only allowed after `in`, in a loop or a constraint",
                )));
            }
            Kind::Name(ident) => {
                let name = ident.to_string();
                let r = Ref {
                    name: &name,
                    at: Spans::one(ident.span()),
                    index: None,
                    whole: here.spans(),
                };
                self.name(r, role)?
            }
            Kind::Index { name, index } => {
                let ix = e.at(*index);
                let n = match self.int_eval(&ix) {
                    Ok(n) => n,
                    Err(IntError::Reported) => return Err(None),
                    Err(IntError::Overflow(err) | IntError::Other(err)) => return Err(Some(err)),
                };
                let key = name.to_string();
                let r = Ref {
                    name: &key,
                    at: Spans::one(name.span()),
                    index: Some((n, ix.spans())),
                    whole: here.spans(),
                };
                self.name(r, role)?
            }
            Kind::Call {
                func, args, paren, ..
            } => self.call(e, i, func, args, *paren, val)?,
        })
    }

    /// A node whose inputs are all constants must fold to a finite constant; otherwise the
    /// expression is certainly wrong (NaN or infinite whatever the variables).
    fn finite(&mut self, here: &Expr, id: Id, inputs: &[Id]) -> Result<Id, Option<syn::Error>> {
        if self.g.as_const(id).is_none() && inputs.iter().all(|&c| self.g.as_const(c).is_some()) {
            return Err(Some(here.error(
                "this constant expression has no finite value (it overflows, or is undefined)",
            )));
        }
        Ok(id)
    }

    fn call(
        &mut self,
        e: &Expr,
        i: u32,
        func: &syn::Ident,
        args: &[u32],
        paren: proc_macro2::Span,
        val: &dyn Fn(u32) -> Id,
    ) -> Result<Id, Option<syn::Error>> {
        let name = func.to_string();
        let at_func = || Spans::one(func.span());
        if let Some(hint) = builtins::non_smooth(&name) {
            return Err(Some(at_func().error(format!(
                "`{name}` is not smooth, and the solver needs exact derivatives; {hint}"
            ))));
        }
        if name == "lsq" {
            return Err(Some(at_func().error(
                "`lsq(…)` is a whole cost term: write `stage += lsq(r1, r2, …);` or `terminal += lsq(…);`",
            )));
        }
        let Some(f) = builtins::function(&name) else {
            return Err(Some(at_func().error(self.scope.unknown_function(&name))));
        };
        if args.len() != f.arity {
            let s = if f.arity == 1 { "" } else { "s" };
            return Err(Some(syn::Error::new(
                paren,
                format!(
                    "`{name}` takes {} argument{s}, found {}",
                    f.arity,
                    args.len()
                ),
            )));
        }
        let here = e.at(i);
        let mut n = 0;
        if let Build::Powi = f.build {
            let ex = e.at(args[1]);
            n = match self.int_eval(&ex) {
                Ok(n) if n.unsigned_abs() > MAX_POWI.unsigned_abs() => {
                    return Err(Some(ex.error(format!(
                        "the exponent of `powi` must be between -{MAX_POWI} and {MAX_POWI}, found {n}"
                    ))));
                }
                Ok(n) => n as i32,
                Err(IntError::Reported) => return Err(None),
                Err(IntError::Other(err) | IntError::Overflow(err)) => {
                    // A real exponent is a common slip: say what to write instead.
                    let real = self.try_expr(&ex, CONST).ok();
                    if real.is_some_and(|id| self.g.as_const(id).is_some()) {
                        return Err(Some(ex.error(format!(
                            "the exponent of `powi` must be a compile-time integer, found `{}`; use `powf` for a real exponent",
                            ex.text()
                        ))));
                    }
                    return Err(Some(err));
                }
            };
        }
        let ids: Vec<Id> = match f.build {
            Build::Powi => vec![val(args[0])],
            _ => args.iter().map(|&a| val(a)).collect(),
        };
        if let [a] = ids[..]
            && let Some(c) = self.g.as_const(a)
            && let Some(why) = (f.domain)(c)
        {
            return Err(Some(
                here.error(format!("`{name}` of the constant {c}: {why}")),
            ));
        }
        let id = f.build.apply(&mut self.g, &ids, n);
        self.finite(&here, id, &ids)
    }

    /// The node of a variable, constant or `let` reference.
    fn name(&mut self, r: Ref, role: Role) -> Result<Id, Option<syn::Error>> {
        let (name, at, index, whole) = (r.name, r.at, r.index, r.whole);
        if let Some(v) = self.scope.loop_var(name) {
            if index.is_some() {
                return Err(Some(
                    whole.error(format!("loop variable `{name}` cannot be indexed")),
                ));
            }
            return Ok(self.g.constant(v as f64));
        }
        if self.scope.lets.get(name).is_some() {
            return self.let_use(r, role);
        }
        let sym = match self.scope.syms.get(name) {
            Some(s) => *s,
            None if name == "tau" => {
                if index.is_some() {
                    return Err(Some(whole.error("`tau` cannot be indexed")));
                }
                if !(self.tau_ok || self.in_let) {
                    return Err(Some(at.error(
                        "`tau`, the fraction of the interval, exists only in a constraint with `, between(M)`",
                    )));
                }
                return Ok(self.g.var(Var::Tau));
            }
            None => return Err(Some(at.error(self.scope.unknown(name)))),
        };
        let (kind, first, stride, family) = match sym {
            Sym::Const { broken: true, .. } => return Err(None),
            Sym::Const { value, .. } => {
                if index.is_some() {
                    return Err(Some(
                        whole.error(format!("constant `{name}` cannot be indexed")),
                    ));
                }
                return Ok(self.g.constant(value));
            }
            Sym::Var {
                kind,
                first,
                stride,
                family,
            } => (kind, first, stride, family),
        };
        let slot = match (family, index) {
            (None, None) => first,
            (None, Some(_)) => {
                return Err(Some(whole.error(format!(
                    "`{name}` is a single {}, not a family; it cannot be indexed",
                    kind.noun()
                ))));
            }
            (Some(k), None) => {
                return Err(Some(at.error(format!(
                    "`{name}` is a family of {k} {}s; index it, as in `{name}[i]`",
                    kind.noun()
                ))));
            }
            (Some(k), Some((i, ix))) => {
                if i < 0 || i as usize >= k {
                    return Err(Some(ix.error(format!(
                        "index {i} is out of range for `{name}`, a family of {k} {}s (indices 0..{k})",
                        kind.noun()
                    ))));
                }
                first + i as usize * stride
            }
        };
        let allowed = match kind {
            VarKind::State | VarKind::Global => role.states,
            VarKind::Control => role.controls,
            VarKind::Param => role.params,
        };
        if !allowed {
            let Role {
                what, verb, why, ..
            } = role;
            return Err(Some(whole.error(format!(
                "{what} cannot {verb} the {} `{}`{why}",
                kind.noun(),
                self.var_names(kind)[slot]
            ))));
        }
        let var = match kind {
            VarKind::State | VarKind::Global => Var::X(slot),
            VarKind::Control => Var::U(slot),
            VarKind::Param => Var::P(slot),
        };
        Ok(self.g.var(var))
    }
}

/// The children of a node, in order.
fn children(kind: &Kind) -> Vec<u32> {
    match kind {
        Kind::Num(_) | Kind::Name(_) => Vec::new(),
        Kind::Index { index, .. } => vec![*index],
        Kind::Neg(a) | Kind::Paren(a) => vec![*a],
        Kind::Binary { l, r, .. } => vec![*l, *r],
        Kind::Range { lo, hi, .. } => lo.iter().chain(hi).copied().collect(),
        Kind::Call { args, .. } => args.clone(),
    }
}

fn is_number(lit: &proc_macro2::Literal) -> bool {
    matches!(
        syn::Lit::new(lit.clone()),
        syn::Lit::Int(_) | syn::Lit::Float(_)
    )
}

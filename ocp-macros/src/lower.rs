//! Lowering: resolves names, unrolls `for` loops, evaluates compile-time constants and builds the
//! expression graph of the model. Every mistake is recorded in the context with the span of the
//! offending tokens; lowering goes on after an error so that all of them are reported at once.

use crate::ast::{Body, ForVar, Item, ProblemDef, Stmt, VarDecl, VarKind};
use crate::ctxt::Ctxt;
use crate::graph::{F1, F2, Graph, Id, Var};
use proc_macro2::Span;
use quote::ToTokens;
use std::collections::HashMap;
use syn::{BinOp, Expr, ExprLit, Ident, Lit, RangeLimits, UnOp, Visibility};

/// The numerical integrator of the dynamics over one interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Rk4,
    Euler,
}

/// Where a path constraint holds (mirrors the runtime's `ConstraintKind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Control,
    State,
    Mixed,
}

/// One constraint row `lo <= g <= hi`.
#[derive(Clone, Copy, Debug)]
pub struct Constraint {
    pub g: Id,
    pub lo: Id,
    pub hi: Id,
    pub kind: Kind,
}

/// The lowered problem: everything emission needs.
pub struct Model {
    pub docs: Vec<syn::Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    pub graph: Graph,
    pub states: Vec<String>,
    pub controls: Vec<String>,
    pub params: Vec<String>,
    pub horizon: usize,
    pub dt: f64,
    pub method: Method,
    pub steps: usize,
    /// Whether to generate the exact Hessians of the Lagrangian (`hessian exact;`).
    pub exact_hessian: bool,
    /// `dx/dt`, one node per state.
    pub ode: Vec<Id>,
    pub stage_cost: Id,
    pub terminal_cost: Id,
    pub constraints: Vec<Constraint>,
    pub terminal_constraints: Vec<Constraint>,
}

/// What a name stands for.
#[derive(Clone, Copy)]
enum Sym {
    Const {
        value: f64,
        int: Option<i64>,
    },
    Var {
        kind: VarKind,
        first: usize,
        stride: usize,
        family: Option<usize>,
    },
}

/// Which variables an expression may use, and how to say so when it uses another:
/// "{what} cannot {verb} the {kind} `{name}`{why}".
#[derive(Clone, Copy)]
struct Role {
    states: bool,
    controls: bool,
    params: bool,
    what: &'static str,
    verb: &'static str,
    why: &'static str,
}

const FREE: Role = Role {
    states: true,
    controls: true,
    params: true,
    what: "",
    verb: "use",
    why: "",
};
const CONST: Role = Role {
    states: false,
    controls: false,
    params: false,
    what: "a compile-time constant",
    verb: "use",
    why: "",
};
const BOUND: Role = Role {
    states: false,
    controls: false,
    params: true,
    what: "a bound",
    verb: "depend on",
    why: ": bounds may use constants and params only",
};
const TERMINAL_COST: Role = Role {
    states: true,
    controls: false,
    params: true,
    what: "the terminal cost",
    verb: "use",
    why: ": it is evaluated at the last state x_N, where there is no control",
};
const TERMINAL_CONSTRAINT: Role = Role {
    states: true,
    controls: false,
    params: true,
    what: "a terminal constraint",
    verb: "use",
    why: ": it holds at the last state x_N, where there is no control",
};

/// The smooth functions, with their arity.
const FUNCTIONS: &[(&str, usize)] = &[
    ("sin", 1),
    ("cos", 1),
    ("tan", 1),
    ("asin", 1),
    ("acos", 1),
    ("atan", 1),
    ("atan2", 2),
    ("sinh", 1),
    ("cosh", 1),
    ("tanh", 1),
    ("exp", 1),
    ("ln", 1),
    ("sqrt", 1),
    ("sq", 1),
    ("powi", 2),
    ("powf", 2),
    ("hypot", 2),
];

/// Functions that are rejected because they are not smooth, with what to write instead.
const NON_SMOOTH: &[(&str, &str)] = &[
    (
        "abs",
        "for a smooth approximation of `abs(e)` write `sqrt(sq(e) + eps)` with a small `eps`",
    ),
    (
        "min",
        "for a smooth approximation of `min(a, b)` write `0.5 * (a + b - sqrt(sq(a - b) + eps))`; in a constraint `min(a, b) >= c`, write `a >= c` and `b >= c` instead",
    ),
    (
        "max",
        "for a smooth approximation of `max(a, b)` write `0.5 * (a + b + sqrt(sq(a - b) + eps))`; in a constraint `max(a, b) <= c`, write `a <= c` and `b <= c` instead",
    ),
    (
        "floor",
        "it is piecewise constant, so its derivative carries no information",
    ),
    (
        "ceil",
        "it is piecewise constant, so its derivative carries no information",
    ),
    (
        "round",
        "it is piecewise constant, so its derivative carries no information",
    ),
    (
        "trunc",
        "it is piecewise constant, so its derivative carries no information",
    ),
    ("fract", "it jumps at every integer"),
    (
        "signum",
        "it is piecewise constant, so its derivative carries no information",
    ),
    (
        "clamp",
        "write the limits as constraints in `subject_to` instead",
    ),
];

/// Names from other libraries that users reach for, with the DSL's spelling.
const ALIASES: &[(&str, &str)] = &[
    ("log", "ln"),
    ("pow", "powi` or `powf"),
    ("square", "sq"),
    ("sqr", "sq"),
    ("arctan", "atan"),
    ("arctan2", "atan2"),
    ("arcsin", "asin"),
    ("arccos", "acos"),
];

struct Lower<'a> {
    cx: &'a Ctxt,
    g: Graph,
    syms: HashMap<String, Sym>,
    /// Loop variables in scope, innermost last.
    scope: Vec<(String, i64)>,
    states: Vec<String>,
    controls: Vec<String>,
    params: Vec<String>,
    state_spans: Vec<Span>,
    /// Loop iterations unrolled so far, against [`MAX_UNROLL`].
    unrolled: i64,
    unroll_reported: bool,
}

/// Most loop iterations one problem may unroll, over all its loops.
const MAX_UNROLL: i64 = 100_000;

/// Largest magnitude of a `powi` exponent (its derivatives lower it, and must not overflow).
const MAX_POWI: i64 = 1 << 20;

/// Lowers one problem. Errors are recorded in `cx`; the model is then still sized as declared,
/// so that stubs with the right dimensions can be emitted.
pub fn lower(def: &ProblemDef, cx: &Ctxt) -> Model {
    let mut l = Lower {
        cx,
        g: Graph::new(),
        syms: HashMap::new(),
        scope: Vec::new(),
        states: Vec::new(),
        controls: Vec::new(),
        params: Vec::new(),
        state_spans: Vec::new(),
        unrolled: 0,
        unroll_reported: false,
    };
    // Declarations first, so that sections may come in any order.
    for item in &def.items {
        match item {
            Item::Const { name, value } => l.declare_const(name, value),
            Item::Vars(decl) => l.declare_vars(decl),
            _ => {}
        }
    }
    if l.states.is_empty() {
        cx.error(
            &def.name,
            format!(
                "problem `{}` declares no states: add `states [ … ];`",
                def.name
            ),
        );
    }
    if l.controls.is_empty() {
        cx.error(
            &def.name,
            format!(
                "problem `{}` declares no controls: add `controls [ … ];`",
                def.name
            ),
        );
    }

    let mut horizon = None;
    let mut dt = None;
    let mut integrator: Option<(Method, usize)> = None;
    let mut hessian: Option<bool> = None;
    let mut ode: Vec<Option<Id>> = vec![None; l.states.len()];
    let mut seen_dynamics = false;
    let zero = l.g.constant(0.0);
    let mut stage_cost = zero;
    let mut terminal_cost = zero;
    let mut constraints = Vec::new();
    let mut terminal_constraints = Vec::new();
    for item in &def.items {
        match item {
            Item::Const { .. } | Item::Vars(_) => {}
            Item::Horizon { kw, value } => {
                if horizon.is_some() {
                    cx.error_at(*kw, "`horizon` is given twice");
                }
                if let Some(n) = l.int(value) {
                    if n < 1 {
                        cx.error(value, format!("the horizon must be at least 1, found {n}"));
                    } else if n > 100_000 {
                        cx.error(value, format!("a horizon of {n} steps is not supported"));
                    } else {
                        horizon = Some(n as usize);
                    }
                }
            }
            Item::Dt { kw, value } => {
                if dt.is_some() {
                    cx.error_at(*kw, "`dt` is given twice");
                }
                if let Some(v) = l.constant(value) {
                    if v > 0.0 && v.is_finite() {
                        dt = Some(v);
                    } else {
                        cx.error(value, format!("`dt` must be positive, found {v}"));
                    }
                }
            }
            Item::Hessian { kw, method } => {
                if hessian.is_some() {
                    cx.error_at(*kw, "`hessian` is given twice");
                }
                match method.to_string().as_str() {
                    "exact" => hessian = Some(true),
                    "gauss_newton" => hessian = Some(false),
                    other => cx.error(
                        method,
                        format!("unknown Hessian `{other}`; expected `exact` or `gauss_newton`"),
                    ),
                }
            }
            Item::Integrator { kw, method, steps } => {
                if integrator.is_some() {
                    cx.error_at(*kw, "`integrator` is given twice");
                }
                let m = match method.to_string().as_str() {
                    "rk4" => Some(Method::Rk4),
                    "euler" => Some(Method::Euler),
                    other => {
                        cx.error(
                            method,
                            format!("unknown integrator `{other}`; expected `rk4` or `euler`"),
                        );
                        None
                    }
                };
                let s = match steps {
                    None => Some(1),
                    Some(e) => match l.int(e) {
                        Some(s) if (1..=1000).contains(&s) => Some(s as usize),
                        Some(s) => {
                            cx.error(e, format!("`steps` must be between 1 and 1000, found {s}"));
                            None
                        }
                        None => None,
                    },
                };
                if let (Some(m), Some(s)) = (m, s) {
                    integrator = Some((m, s));
                }
            }
            Item::Dynamics { kw, body } => {
                if seen_dynamics {
                    cx.error_at(
                        *kw,
                        "`dynamics` is given twice; put every equation in one block",
                    );
                }
                seen_dynamics = true;
                l.walk(body, &mut |l, stmt| l.dynamics_stmt(stmt, &mut ode));
            }
            Item::Minimize { body, .. } => {
                l.walk(body, &mut |l, stmt| {
                    l.cost_stmt(stmt, &mut stage_cost, &mut terminal_cost)
                });
            }
            Item::SubjectTo { body, .. } => {
                l.walk(body, &mut |l, stmt| {
                    if let Some(c) = l.constraint_stmt(stmt, false) {
                        constraints.push(c);
                    }
                });
            }
            Item::TerminalConstraints { body, .. } => {
                l.walk(body, &mut |l, stmt| {
                    if let Some(c) = l.constraint_stmt(stmt, true) {
                        terminal_constraints.push(c);
                    }
                });
            }
        }
    }
    if horizon.is_none() && !def.items.iter().any(|i| matches!(i, Item::Horizon { .. })) {
        cx.error(
            &def.name,
            format!("problem `{}` has no `horizon N;`", def.name),
        );
    }
    if dt.is_none() && !def.items.iter().any(|i| matches!(i, Item::Dt { .. })) {
        cx.error(
            &def.name,
            format!("problem `{}` has no `dt seconds;`", def.name),
        );
    }
    if !seen_dynamics {
        cx.error(
            &def.name,
            format!("problem `{}` has no `dynamics {{ … }}` block", def.name),
        );
    } else {
        for (i, d) in ode.iter().enumerate() {
            if d.is_none() {
                let name = &l.states[i];
                cx.error_at(
                    l.state_spans[i],
                    format!("state `{name}` has no dynamics: add `dot({name}) = …;` to `dynamics`"),
                );
            }
        }
    }
    let (method, steps) = integrator.unwrap_or((Method::Rk4, 1));
    Model {
        docs: def.docs.clone(),
        vis: def.vis.clone(),
        name: def.name.clone(),
        ode: ode.into_iter().map(|d| d.unwrap_or(zero)).collect(),
        graph: l.g,
        states: l.states,
        controls: l.controls,
        params: l.params,
        horizon: horizon.unwrap_or(1),
        dt: dt.unwrap_or(1.0),
        method,
        steps,
        exact_hessian: hessian.unwrap_or(false),
        stage_cost,
        terminal_cost,
        constraints,
        terminal_constraints,
    }
}

impl Lower<'_> {
    fn known(&self, name: &str) -> bool {
        self.syms.contains_key(name) || self.scope.iter().any(|(n, _)| n == name)
    }

    /// "`x` is declared twice: it is already a state"; `noun` is for a repeat in one list.
    fn declared_twice(&self, key: &str, noun: &str) -> String {
        let what = match self.syms.get(key) {
            Some(Sym::Var { kind, .. }) => kind.noun(),
            Some(Sym::Const { .. }) => "constant",
            None => noun,
        };
        format!("`{key}` is declared twice: it is already a {what}")
    }

    fn declare_const(&mut self, name: &Ident, value: &Expr) {
        let key = name.to_string();
        if self.known(&key) {
            self.cx.error(name, self.declared_twice(&key, "constant"));
            return;
        }
        // An integer expression is also evaluated as a real one, as it would be inside an
        // expression (`3 / 2` is 1.5 there): it makes an integer constant only if both agree.
        let int = self.int_quiet(value);
        let real = match int {
            Some(_) => self.constant_quiet(value),
            None => self.constant(value),
        };
        let sym = match (int, real) {
            (Some(i), Some(v)) if v == i as f64 => Sym::Const {
                value: v,
                int: Some(i),
            },
            (Some(i), None) => Sym::Const {
                value: i as f64,
                int: Some(i),
            },
            (_, Some(v)) => Sym::Const {
                value: v,
                int: None,
            },
            // The error is recorded; declare the name anyway, so that its uses do not add
            // "unknown name" errors.
            (None, None) => Sym::Const {
                value: 1.0,
                int: Some(1),
            },
        };
        self.syms.insert(key, sym);
    }

    fn declare_vars(&mut self, decl: &VarDecl) {
        let family = match &decl.count {
            None => None,
            Some(e) => match self.int(e) {
                Some(k) if (1..=10_000).contains(&k) => Some(k as usize),
                Some(k) => {
                    self.cx
                        .error(e, format!("a family needs at least one member, found {k}"));
                    Some(1)
                }
                None => Some(1),
            },
        };
        let list = match decl.kind {
            VarKind::State => &self.states,
            VarKind::Control => &self.controls,
            VarKind::Param => &self.params,
        };
        let base = list.len();
        // A rejected name gets no slot, so that it adds no "has no dynamics" errors.
        let mut fresh: Vec<&Ident> = Vec::new();
        for name in &decl.names {
            let key = name.to_string();
            if self.known(&key) || fresh.contains(&name) {
                self.cx
                    .error(name, self.declared_twice(&key, decl.kind.noun()));
                continue;
            }
            if key == "dot" || key == "stage" || key == "terminal" {
                self.cx.error(
                    name,
                    format!("`{key}` is a keyword of `ocp!` and cannot name a variable"),
                );
                continue;
            }
            fresh.push(name);
        }
        let stride = fresh.len();
        for (j, name) in fresh.iter().enumerate() {
            self.syms.insert(
                name.to_string(),
                Sym::Var {
                    kind: decl.kind,
                    first: base + j,
                    stride,
                    family,
                },
            );
        }
        let members = family.unwrap_or(1);
        for i in 0..members {
            for name in &fresh {
                let label = match family {
                    Some(_) => format!("{name}[{i}]"),
                    None => name.to_string(),
                };
                match decl.kind {
                    VarKind::State => {
                        self.states.push(label);
                        self.state_spans.push(name.span());
                    }
                    VarKind::Control => self.controls.push(label),
                    VarKind::Param => self.params.push(label),
                }
            }
        }
    }

    /// Unrolls `for` loops and hands every plain statement to `f`.
    fn walk(&mut self, body: &Body, f: &mut dyn FnMut(&mut Self, &Stmt)) {
        for stmt in &body.stmts {
            match stmt {
                Stmt::For { vars, body } => self.unroll(vars, body, f),
                _ => f(self, stmt),
            }
        }
    }

    fn unroll(&mut self, vars: &[ForVar], body: &Body, f: &mut dyn FnMut(&mut Self, &Stmt)) {
        let Some((first, rest)) = vars.split_first() else {
            self.walk(body, f);
            return;
        };
        let key = first.name.to_string();
        if self.syms.contains_key(&key) {
            self.cx.error(
                &first.name,
                format!("loop variable `{key}` shadows a declared name; pick another"),
            );
            return;
        }
        let Some((lo, hi)) = self.int_range(&first.range) else {
            return;
        };
        for i in lo..hi {
            if self.unrolled >= MAX_UNROLL {
                if !self.unroll_reported {
                    self.unroll_reported = true;
                    self.cx.error(
                        &first.range,
                        format!("the loops of this problem unroll to more than {MAX_UNROLL} iterations, too many to unroll"),
                    );
                }
                return;
            }
            self.unrolled += 1;
            self.scope.push((key.clone(), i));
            self.unroll(rest, body, f);
            self.scope.pop();
        }
    }

    /// `lo..hi` or `lo..=hi` as a half-open integer range.
    fn int_range(&mut self, e: &Expr) -> Option<(i64, i64)> {
        let Expr::Range(r) = e else {
            self.cx
                .error(e, "expected a range such as `0..K` or `(i + 1)..K`");
            return None;
        };
        let (Some(start), Some(end)) = (&r.start, &r.end) else {
            self.cx
                .error(e, "a loop range needs both ends, such as `0..K`");
            return None;
        };
        let lo = self.int(start);
        let hi = self.int(end);
        let (lo, hi) = (lo?, hi?);
        let hi = match r.limits {
            RangeLimits::HalfOpen(_) => Some(hi),
            RangeLimits::Closed(_) => hi.checked_add(1),
        };
        match hi {
            Some(hi) if hi.saturating_sub(lo) > MAX_UNROLL => {
                self.cx.error(
                    e,
                    format!("this loop has more than {MAX_UNROLL} iterations, too many to unroll"),
                );
                None
            }
            Some(hi) => Some((lo, hi.max(lo))),
            None => {
                self.cx.error(end, "integer overflow");
                None
            }
        }
    }

    /// Evaluates a compile-time integer, recording an error if it is not one.
    fn int(&mut self, e: &Expr) -> Option<i64> {
        match self.int_expr(e) {
            Ok(v) => Some(v),
            Err(err) => {
                self.cx.push(err);
                None
            }
        }
    }

    fn int_quiet(&mut self, e: &Expr) -> Option<i64> {
        self.int_expr(e).ok()
    }

    fn int_expr(&self, e: &Expr) -> syn::Result<i64> {
        let err = |msg: String| Err(syn::Error::new_spanned(e, msg));
        match e {
            Expr::Lit(ExprLit {
                lit: Lit::Int(i), ..
            }) => i
                .base10_parse::<i64>()
                .or_else(|_| err("integer literal out of range".into())),
            Expr::Paren(p) => self.int_expr(&p.expr),
            Expr::Group(g) => self.int_expr(&g.expr),
            Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => {
                let v = self.int_expr(&u.expr)?;
                v.checked_neg()
                    .map_or_else(|| err("integer overflow".into()), Ok)
            }
            Expr::Binary(b) => {
                let x = self.int_expr(&b.left)?;
                let y = self.int_expr(&b.right)?;
                let v = match b.op {
                    BinOp::Add(_) => x.checked_add(y),
                    BinOp::Sub(_) => x.checked_sub(y),
                    BinOp::Mul(_) => x.checked_mul(y),
                    BinOp::Div(_) => x.checked_div(y),
                    BinOp::Rem(_) => x.checked_rem(y),
                    _ => return err("expected integer arithmetic (`+ - * / %`)".into()),
                };
                v.map_or_else(|| err("integer overflow or division by zero".into()), Ok)
            }
            Expr::Path(p) => {
                let Some(id) = p.path.get_ident() else {
                    return err("expected an integer".into());
                };
                let name = id.to_string();
                if let Some((_, v)) = self.scope.iter().rev().find(|(n, _)| *n == name) {
                    return Ok(*v);
                }
                match self.syms.get(&name) {
                    Some(Sym::Const { int: Some(v), .. }) => Ok(*v),
                    Some(Sym::Const { .. }) => err(format!("`{name}` is not an integer constant")),
                    Some(Sym::Var { kind, .. }) => err(format!(
                        "expected a compile-time integer, found the {} `{name}`",
                        kind.noun()
                    )),
                    None => err(self.unknown(&name)),
                }
            }
            _ => err(
                "expected a compile-time integer: a literal, an integer `const` or a loop variable"
                    .into(),
            ),
        }
    }

    fn unknown(&self, name: &str) -> String {
        if FUNCTIONS.iter().any(|(f, _)| *f == name) {
            return format!("`{name}` is a function; call it, as in `{name}(x)`");
        }
        let candidates = self
            .syms
            .keys()
            .map(String::as_str)
            .chain(self.scope.iter().map(|(n, _)| n.as_str()));
        let best = candidates
            .map(|c| (strsim::levenshtein(c, name), c))
            .filter(|(d, c)| *d <= 2.max(name.len() / 3) && *d < c.len().max(name.len()))
            .min();
        match best {
            Some((_, c)) => format!("unknown name `{name}`; did you mean `{c}`?"),
            None => format!("unknown name `{name}`"),
        }
    }

    fn unknown_function(&self, name: &str) -> String {
        if let Some((_, to)) = ALIASES.iter().find(|(from, _)| *from == name) {
            return format!("unknown function `{name}`; did you mean `{to}`?");
        }
        if let Some(Sym::Var { kind, .. }) = self.syms.get(name) {
            return format!("`{name}` is a {}, not a function", kind.noun());
        }
        let best = FUNCTIONS
            .iter()
            .map(|(c, _)| (strsim::levenshtein(c, name), *c))
            .filter(|(d, c)| *d <= 2.max(name.len() / 3) && *d < c.len().max(name.len()))
            .min();
        match best {
            Some((_, c)) => format!("unknown function `{name}`; did you mean `{c}`?"),
            None => {
                let list: Vec<&str> = FUNCTIONS.iter().map(|(n, _)| *n).collect();
                format!(
                    "unknown function `{name}`; the supported functions are {}",
                    list.join(", ")
                )
            }
        }
    }

    /// A compile-time float constant, or `None` without recording an error.
    fn constant_quiet(&mut self, e: &Expr) -> Option<f64> {
        let id = self.try_expr(e, CONST).ok()?;
        self.g.as_const(id)
    }

    /// A compile-time float constant.
    fn constant(&mut self, e: &Expr) -> Option<f64> {
        let before = self.cx.count();
        let id = self.expr(e, CONST);
        if self.cx.count() != before {
            return None;
        }
        match self.g.as_const(id) {
            Some(v) => Some(v),
            None => {
                self.cx
                    .error(e, "expected a compile-time constant with a finite value");
                None
            }
        }
    }

    /// Lowers an expression into the graph. Errors are recorded and yield a zero node.
    fn expr(&mut self, e: &Expr, role: Role) -> Id {
        match self.try_expr(e, role) {
            Ok(id) => id,
            Err(err) => {
                self.cx.push(err);
                self.g.constant(0.0)
            }
        }
    }

    fn try_expr(&mut self, e: &Expr, role: Role) -> syn::Result<Id> {
        match e {
            Expr::Lit(ExprLit { lit, .. }) => {
                let v = match lit {
                    Lit::Float(f) => f.base10_parse::<f64>()?,
                    Lit::Int(i) => i.base10_parse::<f64>()?,
                    _ => return Err(syn::Error::new_spanned(lit, "expected a number")),
                };
                if !v.is_finite() {
                    return Err(syn::Error::new_spanned(
                        lit,
                        "this number is too large for an `f64`",
                    ));
                }
                Ok(self.g.constant(v))
            }
            Expr::Paren(p) => self.try_expr(&p.expr, role),
            Expr::Group(g) => self.try_expr(&g.expr, role),
            Expr::Unary(u) => match u.op {
                UnOp::Neg(_) => {
                    let a = self.try_expr(&u.expr, role)?;
                    Ok(self.g.neg(a))
                }
                _ => Err(syn::Error::new_spanned(u.op, "only unary `-` is supported")),
            },
            Expr::Binary(b) => {
                let op = match b.op {
                    BinOp::Add(_) | BinOp::Sub(_) | BinOp::Mul(_) | BinOp::Div(_) => b.op,
                    BinOp::Ge(_) | BinOp::Le(_) | BinOp::Gt(_) | BinOp::Lt(_) | BinOp::Eq(_) => {
                        return Err(syn::Error::new_spanned(
                            b.op,
                            "a comparison is only allowed as a whole constraint in `subject_to`",
                        ));
                    }
                    _ => {
                        return Err(syn::Error::new_spanned(
                            b.op,
                            format!(
                                "unsupported operator `{}`; expected `+`, `-`, `*` or `/`",
                                b.op.to_token_stream()
                            ),
                        ));
                    }
                };
                // Record errors on both sides before giving up.
                let l = self.try_expr(&b.left, role);
                let r = self.try_expr(&b.right, role);
                let (l, r) = match (l, r) {
                    (Ok(l), Ok(r)) => (l, r),
                    (Err(mut a), Err(b)) => {
                        a.combine(b);
                        return Err(a);
                    }
                    (Err(a), _) | (_, Err(a)) => return Err(a),
                };
                Ok(match op {
                    BinOp::Add(_) => self.g.add(l, r),
                    BinOp::Sub(_) => self.g.sub(l, r),
                    BinOp::Mul(_) => self.g.mul(l, r),
                    _ => self.g.div(l, r),
                })
            }
            Expr::Path(p) => {
                let Some(ident) = p.path.get_ident() else {
                    return Err(syn::Error::new_spanned(p, "expected a name"));
                };
                self.name(ident, None, role, e)
            }
            Expr::Index(ix) => {
                let Expr::Path(p) = &*ix.expr else {
                    return Err(syn::Error::new_spanned(
                        &ix.expr,
                        "only declared families can be indexed",
                    ));
                };
                let Some(ident) = p.path.get_ident() else {
                    return Err(syn::Error::new_spanned(p, "expected a name"));
                };
                let i = self.int_expr(&ix.index)?;
                self.name(ident, Some((i, &ix.index)), role, e)
            }
            Expr::Call(c) => {
                let Expr::Path(p) = &*c.func else {
                    return Err(syn::Error::new_spanned(&c.func, "expected a function name"));
                };
                let Some(ident) = p.path.get_ident() else {
                    return Err(syn::Error::new_spanned(p, "expected a function name"));
                };
                let args: Vec<&Expr> = c.args.iter().collect();
                self.call(ident, &args, role, c.paren_token.span.join())
            }
            Expr::MethodCall(m) => {
                if let Some(t) = &m.turbofish {
                    return Err(syn::Error::new_spanned(
                        t,
                        "type arguments are not supported",
                    ));
                }
                let mut args: Vec<&Expr> = vec![&m.receiver];
                args.extend(m.args.iter());
                self.call(&m.method, &args, role, m.paren_token.span.join())
            }
            _ => Err(syn::Error::new_spanned(
                e,
                "unsupported expression in `ocp!`: expected a number, a name, `+ - * /` or a function call",
            )),
        }
    }

    fn name(
        &mut self,
        ident: &Ident,
        index: Option<(i64, &Expr)>,
        role: Role,
        whole: &Expr,
    ) -> syn::Result<Id> {
        let name = ident.to_string();
        if let Some((_, v)) = self.scope.iter().rev().find(|(n, _)| *n == name) {
            if index.is_some() {
                return Err(syn::Error::new_spanned(
                    whole,
                    format!("loop variable `{name}` cannot be indexed"),
                ));
            }
            return Ok(self.g.constant(*v as f64));
        }
        let sym = match self.syms.get(&name) {
            Some(s) => *s,
            None => return Err(syn::Error::new_spanned(ident, self.unknown(&name))),
        };
        match sym {
            Sym::Const { value, .. } => {
                if index.is_some() {
                    return Err(syn::Error::new_spanned(
                        whole,
                        format!("constant `{name}` cannot be indexed"),
                    ));
                }
                Ok(self.g.constant(value))
            }
            Sym::Var {
                kind,
                first,
                stride,
                family,
            } => {
                let slot = match (family, index) {
                    (None, None) => first,
                    (None, Some(_)) => {
                        return Err(syn::Error::new_spanned(
                            whole,
                            format!(
                                "`{name}` is a single {}, not a family; it cannot be indexed",
                                kind.noun()
                            ),
                        ));
                    }
                    (Some(k), None) => {
                        return Err(syn::Error::new_spanned(
                            ident,
                            format!(
                                "`{name}` is a family of {k} {}s; index it, as in `{name}[i]`",
                                kind.noun()
                            ),
                        ));
                    }
                    (Some(k), Some((i, ix))) => {
                        if i < 0 || i as usize >= k {
                            return Err(syn::Error::new_spanned(
                                ix,
                                format!(
                                    "index {i} is out of range for `{name}`, a family of {k} {}s (indices 0..{k})",
                                    kind.noun()
                                ),
                            ));
                        }
                        first + i as usize * stride
                    }
                };
                let allowed = match kind {
                    VarKind::State => role.states,
                    VarKind::Control => role.controls,
                    VarKind::Param => role.params,
                };
                if !allowed {
                    let list = match kind {
                        VarKind::State => &self.states,
                        VarKind::Control => &self.controls,
                        VarKind::Param => &self.params,
                    };
                    let Role {
                        what, verb, why, ..
                    } = role;
                    return Err(syn::Error::new_spanned(
                        whole,
                        format!(
                            "{what} cannot {verb} the {} `{}`{why}",
                            kind.noun(),
                            list[slot]
                        ),
                    ));
                }
                let var = match kind {
                    VarKind::State => Var::X(slot),
                    VarKind::Control => Var::U(slot),
                    VarKind::Param => Var::P(slot),
                };
                Ok(self.g.var(var))
            }
        }
    }

    fn call(&mut self, ident: &Ident, args: &[&Expr], role: Role, paren: Span) -> syn::Result<Id> {
        let name = ident.to_string();
        if let Some(&(_, hint)) = NON_SMOOTH.iter().find(|(n, _)| *n == name) {
            return Err(syn::Error::new_spanned(
                ident,
                format!("`{name}` is not smooth, and the solver needs exact derivatives; {hint}"),
            ));
        }
        let Some(&(_, arity)) = FUNCTIONS.iter().find(|(n, _)| *n == name) else {
            return Err(syn::Error::new_spanned(ident, self.unknown_function(&name)));
        };
        if args.len() != arity {
            let s = if arity == 1 { "" } else { "s" };
            return Err(syn::Error::new(
                paren,
                format!("`{name}` takes {arity} argument{s}, found {}", args.len()),
            ));
        }
        if name == "powi" {
            let a = self.try_expr(args[0], role);
            let n = self.int_expr(args[1]).map_err(|e| {
                // A real exponent is a common slip: say what to write instead.
                if self.constant_quiet(args[1]).is_some() {
                    syn::Error::new_spanned(
                        args[1],
                        format!(
                            "the exponent of `powi` must be a compile-time integer, found `{}`; use `powf` for a real exponent",
                            args[1].to_token_stream()
                        ),
                    )
                } else {
                    e
                }
            });
            let n = n.and_then(|n| {
                if n.unsigned_abs() > MAX_POWI.unsigned_abs() {
                    Err(syn::Error::new_spanned(
                        args[1],
                        format!("the exponent of `powi` must be between -{MAX_POWI} and {MAX_POWI}, found {n}"),
                    ))
                } else {
                    Ok(n as i32)
                }
            });
            return match (a, n) {
                (Ok(a), Ok(n)) => Ok(self.g.powi(a, n)),
                (Err(mut a), Err(n)) => {
                    a.combine(n);
                    Err(a)
                }
                (Err(e), _) | (_, Err(e)) => Err(e),
            };
        }
        let mut ids = Vec::with_capacity(args.len());
        let mut err: Option<syn::Error> = None;
        for a in args {
            match self.try_expr(a, role) {
                Ok(id) => ids.push(id),
                Err(e) => match &mut err {
                    Some(first) => first.combine(e),
                    None => err = Some(e),
                },
            }
        }
        if let Some(e) = err {
            return Err(e);
        }
        Ok(match name.as_str() {
            "sq" => self.g.powi(ids[0], 2),
            "powf" => self.g.powf(ids[0], ids[1]),
            "atan2" => self.g.f2(F2::Atan2, ids[0], ids[1]),
            "hypot" => self.g.f2(F2::Hypot, ids[0], ids[1]),
            other => {
                let f = match other {
                    "sin" => F1::Sin,
                    "cos" => F1::Cos,
                    "tan" => F1::Tan,
                    "asin" => F1::Asin,
                    "acos" => F1::Acos,
                    "atan" => F1::Atan,
                    "sinh" => F1::Sinh,
                    "cosh" => F1::Cosh,
                    "tanh" => F1::Tanh,
                    "exp" => F1::Exp,
                    "ln" => F1::Ln,
                    _ => F1::Sqrt,
                };
                self.g.f1(f, ids[0])
            }
        })
    }

    fn dynamics_stmt(&mut self, stmt: &Stmt, ode: &mut [Option<Id>]) {
        let Stmt::Expr(Expr::Assign(a)) = stmt else {
            self.cx
                .error(stmt_tokens(stmt), "expected `dot(state) = expression;`");
            return;
        };
        let Expr::Call(call) = &*a.left else {
            self.cx
                .error(&a.left, "expected `dot(state)` on the left of `=`");
            return;
        };
        let is_dot = matches!(&*call.func, Expr::Path(p) if p.path.is_ident("dot"));
        if !is_dot || call.args.len() != 1 {
            self.cx
                .error(&a.left, "expected `dot(state)` on the left of `=`");
            return;
        }
        let target = &call.args[0];
        let rhs = self.expr(&a.right, FREE);
        let slot = match self.try_expr(target, FREE) {
            Ok(id) => match self.g.node(id) {
                crate::graph::Node::Var(Var::X(i)) => i,
                crate::graph::Node::Var(v) => {
                    let noun = match v {
                        Var::U(_) => "control",
                        _ => "param",
                    };
                    self.cx.error(
                        target,
                        format!(
                            "`dot(…)` takes a state, but `{}` is a {noun}",
                            target.to_token_stream()
                        ),
                    );
                    return;
                }
                _ => {
                    self.cx.error(target, "`dot(…)` takes a state");
                    return;
                }
            },
            Err(e) => {
                self.cx.push(e);
                return;
            }
        };
        if ode[slot].is_some() {
            self.cx.error(
                &a.left,
                format!(
                    "state `{}` has two `dot` equations; give each state exactly one",
                    self.states[slot]
                ),
            );
            return;
        }
        ode[slot] = Some(rhs);
    }

    fn cost_stmt(&mut self, stmt: &Stmt, stage: &mut Id, terminal: &mut Id) {
        if let Stmt::Expr(Expr::Assign(a)) = stmt
            && let Expr::Path(p) = &*a.left
            && let Some(which) = ["stage", "terminal"]
                .into_iter()
                .find(|w| p.path.is_ident(w))
        {
            self.cx.error(
                a.eq_token,
                format!("cost terms are summed: write `{which} += …;`"),
            );
            return;
        }
        let Stmt::Expr(Expr::Binary(b)) = stmt else {
            self.cx.error(
                stmt_tokens(stmt),
                "expected `stage += expression;` or `terminal += expression;`",
            );
            return;
        };
        let target = match (&b.op, &*b.left) {
            (BinOp::AddAssign(_), Expr::Path(p)) if p.path.is_ident("stage") => 0,
            (BinOp::AddAssign(_), Expr::Path(p)) if p.path.is_ident("terminal") => 1,
            _ => {
                self.cx.error(
                    stmt_tokens(stmt),
                    "expected `stage += expression;` or `terminal += expression;`",
                );
                return;
            }
        };
        if target == 0 {
            let e = self.expr(&b.right, FREE);
            *stage = self.g.add(*stage, e);
        } else {
            let e = self.expr(&b.right, TERMINAL_COST);
            *terminal = self.g.add(*terminal, e);
        }
    }

    fn constraint_stmt(&mut self, stmt: &Stmt, terminal: bool) -> Option<Constraint> {
        let role = if terminal { TERMINAL_CONSTRAINT } else { FREE };
        let inf = self.g.constant(f64::INFINITY);
        let ninf = self.g.constant(f64::NEG_INFINITY);
        let before = self.cx.count();
        let (g, lo, hi) = match stmt {
            Stmt::In { expr, range } => {
                let g = self.expr(expr, role);
                let Expr::Range(r) = range else {
                    self.cx
                        .error(range, "expected an inclusive range `lo..=hi`");
                    return None;
                };
                if let (RangeLimits::HalfOpen(dots), Some(_)) = (&r.limits, &r.end) {
                    self.cx.error(
                        dots,
                        "a constraint range must include its upper end: write `lo..=hi` instead of `lo..hi`",
                    );
                    return None;
                }
                let lo = r.start.as_ref().map_or(ninf, |e| self.expr(e, BOUND));
                let hi = r.end.as_ref().map_or(inf, |e| self.expr(e, BOUND));
                (g, lo, hi)
            }
            Stmt::Expr(Expr::Binary(b))
                if matches!(b.op, BinOp::Ge(_) | BinOp::Le(_) | BinOp::Eq(_)) =>
            {
                let l = self.expr(&b.left, role);
                let r = self.expr(&b.right, role);
                let decision = |g: &Graph, id: Id| g.depends_on(id, &|v| !matches!(v, Var::P(_)));
                let (g, b_id, flip) = if !decision(&self.g, r) {
                    (l, r, false)
                } else if !decision(&self.g, l) {
                    (r, l, true)
                } else {
                    let zero = self.g.constant(0.0);
                    (self.g.sub(l, r), zero, false)
                };
                let (lo, hi) = match (&b.op, flip) {
                    (BinOp::Eq(_), _) => (b_id, b_id),
                    (BinOp::Ge(_), false) | (BinOp::Le(_), true) => (b_id, inf),
                    _ => (ninf, b_id),
                };
                (g, lo, hi)
            }
            Stmt::Expr(Expr::Binary(b)) if matches!(b.op, BinOp::Gt(_) | BinOp::Lt(_)) => {
                self.cx.error(
                    b.op,
                    "strict inequalities are not supported; use `>=` or `<=`",
                );
                return None;
            }
            _ => {
                self.cx.error(
                    stmt_tokens(stmt),
                    "expected a constraint: `e in lo..=hi;`, `e >= b;`, `e <= b;` or `e == b;`",
                );
                return None;
            }
        };
        if self.cx.count() > before {
            // The row is broken; what it depends on is unknown, so say nothing more about it.
            return None;
        }
        let has_x = self.g.depends_on(g, &|v| matches!(v, Var::X(_)));
        let has_u = self.g.depends_on(g, &|v| matches!(v, Var::U(_)));
        let kind = match (has_x, has_u) {
            (true, true) => Kind::Mixed,
            (true, false) => Kind::State,
            (false, true) => Kind::Control,
            (false, false) => {
                self.cx.error(
                    stmt_tokens(stmt),
                    "this constraint depends on no state and no control, so it constrains nothing",
                );
                return None;
            }
        };
        Some(Constraint { g, lo, hi, kind })
    }
}

fn stmt_tokens(stmt: &Stmt) -> proc_macro2::TokenStream {
    match stmt {
        Stmt::Expr(e) => e.to_token_stream(),
        Stmt::In { expr, range } => {
            let mut t = expr.to_token_stream();
            range.to_tokens(&mut t);
            t
        }
        Stmt::For { vars, .. } => vars
            .first()
            .map(|v| v.name.to_token_stream())
            .unwrap_or_default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ast::Input;
    use crate::graph::eval::eval;
    use syn::parse::Parser;

    /// Lowers the first problem of `src`; returns the model and the error messages.
    fn lower_src(src: &str) -> (Model, Vec<String>) {
        let cx = Ctxt::new();
        let input = (|s: syn::parse::ParseStream| Input::parse(s, &cx))
            .parse2(src.parse().expect("tokens"))
            .expect("parses");
        let model = lower(&input.problems[0], &cx);
        let errors = match cx.check() {
            Ok(()) => Vec::new(),
            Err(e) => e.into_iter().map(|e| e.to_string()).collect(),
        };
        (model, errors)
    }

    fn problem(items: &str) -> String {
        format!(
            "problem P {{ states [s]; controls [c]; horizon 2; dt 1.0; {items} \
             minimize {{ stage += sq(c); }} }}"
        )
    }

    #[test]
    fn an_integer_division_in_a_const_keeps_its_real_value() {
        // Inside an expression `3 / 2` is 1.5; a constant with that value must be 1.5 too.
        let (m, errors) = lower_src(&problem("const H = 3 / 2; dynamics { dot(s) = H * c; }"));
        assert!(errors.is_empty(), "{errors:?}");
        assert_eq!(eval(&m.graph, m.ode[0], &[0.0], &[2.0], &[]), 3.0);
        let (_, errors) = lower_src(&problem(
            "const H = 3 / 2; states [q; H]; dynamics { dot(s) = c; }",
        ));
        assert!(
            errors.iter().any(|e| e.contains("not an integer constant")),
            "{errors:?}"
        );
    }

    #[test]
    fn integer_constants_size_families_and_index_them() {
        let (m, errors) = lower_src(&problem(
            "const K = 7 % 4; states [q; K]; dynamics { dot(s) = c; for i in 0..K { dot(q[i]) = q[K - 1 - i] * (i + 1); } }",
        ));
        assert!(errors.is_empty(), "{errors:?}");
        assert_eq!(m.states, ["s", "q[0]", "q[1]", "q[2]"]);
        // dot(q[0]) = q[2] * 1, dot(q[2]) = q[0] * 3.
        let x = [0.0, 1.0, 2.0, 4.0];
        assert_eq!(eval(&m.graph, m.ode[1], &x, &[0.0], &[]), 4.0);
        assert_eq!(eval(&m.graph, m.ode[3], &x, &[0.0], &[]), 3.0);
    }

    #[test]
    fn a_broken_const_adds_no_unknown_name_errors() {
        let (_, errors) = lower_src(&problem("const K = foo; dynamics { dot(s) = K * c; }"));
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert!(errors[0].contains("unknown name `foo`"), "{errors:?}");
    }

    #[test]
    fn a_rejected_duplicate_gets_no_slot() {
        let (m, errors) = lower_src(&problem(
            "states [s, q]; dynamics { dot(s) = c; dot(q) = c; }",
        ));
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert!(
            errors[0].contains("`s` is declared twice: it is already a state"),
            "{errors:?}"
        );
        assert_eq!(m.states, ["s", "q"]);
    }

    #[test]
    fn loops_and_exponents_are_bounded() {
        for (dynamics, want) in [
            (
                "for i in 0..=9223372036854775807 { dot(s) = c; }",
                "integer overflow",
            ),
            ("for i in 0..200000 { dot(s) = c; }", "too many to unroll"),
            (
                "for i in 0..1000, j in 0..1000 { dot(s) = c; }",
                "too many to unroll",
            ),
            ("dot(s) = powi(c, 2147483647);", "between"),
            (
                "dot(s) = c * s[-(0 - 9223372036854775807 - 1)];",
                "integer overflow",
            ),
        ] {
            let (_, errors) = lower_src(&problem(&format!("dynamics {{ {dynamics} }}")));
            assert!(
                errors.iter().any(|e| e.contains(want)),
                "{dynamics}: {errors:?}"
            );
        }
    }

    #[test]
    fn constraints_are_classified_by_what_they_use() {
        let (m, errors) = lower_src(&problem(
            "params [w]; dynamics { dot(s) = c; } subject_to { c in -w..=w; s >= 1.0; s * c <= w; 2.0 <= s; } \
             terminal_constraints { s == w; }",
        ));
        assert!(errors.is_empty(), "{errors:?}");
        let kinds: Vec<Kind> = m.constraints.iter().map(|c| c.kind).collect();
        assert_eq!(
            kinds,
            [Kind::Control, Kind::State, Kind::Mixed, Kind::State]
        );
        // `2.0 <= s` is flipped to `s >= 2.0`.
        let flipped = m.constraints[3];
        assert_eq!(m.graph.as_const(flipped.lo), Some(2.0));
        assert_eq!(m.graph.as_const(flipped.hi), Some(f64::INFINITY));
        let t = m.terminal_constraints[0];
        assert_eq!(t.lo, t.hi, "an equality has one bound node");
    }

    #[test]
    fn messages_name_what_was_found() {
        for (body, want) in [
            ("dynamics { dot(s) = sin; }", "`sin` is a function; call it"),
            (
                "dynamics { dot(s) = c(1.0); }",
                "`c` is a control, not a function",
            ),
            ("dynamics { dot(s) = log(c); }", "did you mean `ln`?"),
            ("dynamics { dot(s) = powi(c, 1.5); }", "use `powf`"),
            (
                "dynamics { dot(s) = c; } minimize { terminal += c; }",
                "the terminal cost cannot use the control `c`",
            ),
            (
                "params [w]; dynamics { dot(s) = c; } subject_to { c in s..=w; }",
                "a bound cannot depend on the state `s`",
            ),
        ] {
            let (_, errors) = lower_src(&problem(body));
            assert!(
                errors.iter().any(|e| e.contains(want)),
                "{body}: {errors:?}"
            );
        }
    }
}

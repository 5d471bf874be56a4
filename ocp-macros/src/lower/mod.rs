//! Lowering: resolves names, unrolls `for` loops, evaluates compile-time constants and builds the
//! expression graph of the model. Every mistake is recorded in the context with the span of the
//! offending tokens; lowering goes on after an error so that all of them are reported at once.
//!
//! The passes, one file each: `names` (declarations, scopes, loops), `lets` (`let` bindings),
//! `consts` (compile-time integers and numbers), `expr` (expressions into the graph),
//! `sections` (the statements of `dynamics`, `minimize`, `subject_to` and
//! `terminal_constraints`). This file holds the model
//! they produce and the order they run in.

mod consts;
mod expr;
mod integrator;
mod lets;
mod names;
mod sections;

use crate::ast::expr::Spans;
use crate::ast::{Item, ProblemDef};
use crate::ctxt::Ctxt;
use crate::discretize::Interval;
use crate::graph::{Graph, Id, Var};
use names::Scope;
use proc_macro2::TokenStream;
use syn::{Ident, Visibility};

/// The numerical integrator of the dynamics over one interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Rk4,
    Euler,
    /// Gauss-Legendre collocation with this many stages (1..=3), order `2s`.
    Gauss(usize),
    /// Radau IIA collocation with this many stages (1..=3), order `2s - 1`.
    Radau(usize),
    /// `dynamics discrete { next(s) = …; }`: the model is the map itself.
    Discrete,
}

impl Method {
    /// The number of stages of an implicit method (`gauss`, `radau`), whose steps solve
    /// collocation equations at run time; `None` for the explicit ones and maps.
    pub fn implicit_stages(self) -> Option<usize> {
        match self {
            Method::Gauss(s) | Method::Radau(s) => Some(s),
            _ => None,
        }
    }
}

/// Where a path constraint holds (mirrors the runtime's `ConstraintKind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Control,
    State,
    Mixed,
    /// A row of `initial_constraints`: holds at k = 0 only.
    Initial,
}

/// One constraint row `lo <= g <= hi`.
#[derive(Clone)]
pub struct Constraint {
    pub g: Id,
    pub lo: Id,
    pub hi: Id,
    pub kind: Kind,
    /// The statement, and its bounds (the range, or the side that is the bound).
    pub spans: Spans,
    pub bound_spans: Spans,
    /// The weights `(l1, l2)` of a soft row (an omitted weight is the constant 0).
    pub soft: Option<(Id, Id)>,
    /// `between(M)`: M sub-intervals, the row also holding at the M - 1 points inside each
    /// interval (`g`, `lo` and `hi` may then use `tau`).
    pub between: Option<usize>,
    /// The statement as written (with the loop variables' values), for failure reports.
    pub text: String,
}

/// A cost, `plain + 1/2 sum lsq_i^2`: the terms as written and the residuals of the
/// `lsq(…)` terms, whose Hessian is Gauss-Newton's.
#[derive(Clone)]
pub struct Cost {
    pub plain: Id,
    pub lsq: Vec<Id>,
}

impl Cost {
    /// The cost's value: `plain` alone when there are no residuals (no node is added).
    fn total(&self, g: &mut Graph) -> Id {
        if self.lsq.is_empty() {
            return self.plain;
        }
        let mut sum = g.constant(0.0);
        for &r in &self.lsq {
            let sq = g.powi(r, 2);
            sum = g.add(sum, sq);
        }
        let half = g.constant(0.5);
        let ls = g.mul(half, sum);
        g.add(self.plain, ls)
    }
}

/// A `const` of the problem, for its associated constant.
pub struct ConstItem {
    pub name: Ident,
    pub value: f64,
}

/// The lowered problem: everything emission needs.
pub struct Model {
    pub docs: Vec<syn::Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    /// The path of the runtime crate, as seen from the generated impls, and from the module
    /// that holds the problem's type.
    pub runtime: TokenStream,
    pub runtime_outer: TokenStream,
    pub graph: Graph,
    pub consts: Vec<ConstItem>,
    pub states: Vec<String>,
    pub controls: Vec<String>,
    pub params: Vec<String>,
    pub horizon: usize,
    /// The value of `horizon`, for errors about the problem's size.
    pub horizon_spans: Option<Spans>,
    /// The interval length: `dt`, or with free final time that of the first guess of `T`.
    pub dt: f64,
    /// What the integrator covers per interval: `dt`, or the node `T / N`.
    pub interval: Interval,
    pub method: Method,
    pub steps: usize,
    /// The states that are globals (`globals [..]`), and the state that is the free final
    /// time `T`: states constant along the horizon, after the declared states.
    pub globals: Vec<usize>,
    pub time: Option<usize>,
    /// Which components of `x_0` are variables of the optimisation: all of them with
    /// `initial_constraints`, else the globals and `T`.
    pub free_initial: Vec<bool>,
    /// Whether to generate the exact Hessians of the Lagrangian (`hessian exact;`).
    pub exact_hessian: bool,
    /// `dx/dt`, one node per state.
    pub ode: Vec<Id>,
    /// The costs' values (with the least-squares terms), and their parts.
    pub stage_cost: Id,
    pub terminal_cost: Id,
    pub stage: Cost,
    pub terminal: Cost,
    pub constraints: Vec<Constraint>,
    /// The rows of `initial_constraints` (moved to the end of `constraints` after the checks).
    pub initial_constraints: Vec<Constraint>,
    pub terminal_constraints: Vec<Constraint>,
}

impl Model {
    /// Moves the initial constraints behind the path rows: they are path rows of kind
    /// [`Kind::Initial`] for the solver.
    pub fn merge_initial(&mut self) {
        let initial = std::mem::take(&mut self.initial_constraints);
        self.constraints.extend(initial);
    }

    /// Whether any path or terminal row is soft.
    pub fn has_soft(&self) -> bool {
        let soft = |c: &Constraint| c.soft.is_some();
        self.constraints.iter().any(soft) || self.terminal_constraints.iter().any(soft)
    }
}

/// The state of lowering one problem; the passes add their methods in their own files.
struct Lower<'a> {
    cx: &'a Ctxt,
    g: Graph,
    scope: Scope,
    states: Vec<String>,
    controls: Vec<String>,
    params: Vec<String>,
    state_spans: Vec<proc_macro2::Span>,
    /// The state slots that are globals or `T`.
    constant_slots: Vec<usize>,
    /// Whether the dynamics are a discrete map (`dynamics discrete`).
    discrete: bool,
    /// Loop iterations unrolled so far, against [`names::MAX_UNROLL`].
    unrolled: i64,
    unroll_reported: bool,
    /// Whether `tau` may be used: inside a `between(…)` constraint, or in a `let` (checked
    /// where the `let` is used).
    tau_ok: bool,
    in_let: bool,
    /// Statements that could not be lowered because of an earlier error (a loop whose range
    /// failed, an equation whose target failed): what they define is unknown.
    skipped: usize,
}

/// Lowers one problem. Errors are recorded in `cx`; the model is then still sized as declared,
/// so that stubs with the right dimensions can be emitted.
pub fn lower(def: &ProblemDef, cx: &Ctxt) -> Model {
    let mut l = Lower {
        cx,
        g: Graph::new(),
        scope: Scope {
            lets: lets::names_of(&def.items),
            ..Scope::default()
        },
        states: Vec::new(),
        controls: Vec::new(),
        params: Vec::new(),
        state_spans: Vec::new(),
        constant_slots: Vec::new(),
        discrete: def.items.iter().any(|i| {
            matches!(
                i,
                Item::Dynamics {
                    discrete: Some(_),
                    ..
                }
            )
        }),
        unrolled: 0,
        unroll_reported: false,
        tau_ok: false,
        in_let: false,
        skipped: 0,
    };
    // Declarations first, so that sections may come in any order. Globals and `T` are states
    // of the solver, constant along the horizon, in the order they are declared.
    let mut consts = Vec::new();
    let mut time = None;
    let mut time_slot = None;
    for item in &def.items {
        match item {
            Item::Const { name, value } => {
                if let Some(c) = l.declare_const(name, value) {
                    consts.push(c);
                }
            }
            Item::Vars(decl) => l.declare_vars(decl),
            Item::Let(stmt) => l.problem_let(stmt),
            Item::Time { kw, range } => {
                if time.is_some() {
                    cx.error_at(*kw, "`time` is given twice");
                    continue;
                }
                time = Some((*kw, range));
                time_slot = l.declare_time(*kw);
            }
            _ => {}
        }
    }
    for (list, what) in [(&l.states, "states"), (&l.controls, "controls")] {
        if list.is_empty() {
            cx.error(
                &def.name,
                format!(
                    "problem `{}` declares no {what}: add `{what} [ … ];`",
                    def.name
                ),
            );
        }
    }

    let mut s = Settings::default();
    let mut ode: Vec<Option<Id>> = vec![None; l.states.len()];
    let mut dynamics: Option<(proc_macro2::Span, Option<proc_macro2::Span>)> = None;
    let mut dynamics_skipped = false;
    let zero = l.g.constant(0.0);
    let mut stage = Cost {
        plain: zero,
        lsq: Vec::new(),
    };
    let mut terminal = stage.clone();
    let mut constraints = Vec::new();
    let mut initial_constraints = Vec::new();
    let mut terminal_constraints = Vec::new();
    let mut has_initial = false;
    for item in &def.items {
        match item {
            Item::Const { .. } | Item::Vars(_) | Item::Let(_) | Item::Time { .. } => {}
            Item::Horizon { .. } | Item::Dt { .. } | Item::Hessian { .. } => {
                l.setting(item, &mut s);
            }
            Item::Integrator { .. } => l.setting(item, &mut s),
            Item::Dynamics { kw, discrete, body } => {
                if dynamics.is_some() {
                    cx.error_at(
                        *kw,
                        "`dynamics` is given twice; put every equation in one block",
                    );
                }
                dynamics = Some((*kw, *discrete));
                let before = l.skipped;
                let discrete = discrete.is_some();
                l.walk(body, &mut |l, stmt| {
                    l.dynamics_stmt(stmt, &mut ode, discrete)
                });
                dynamics_skipped |= l.skipped > before;
            }
            Item::Minimize { body, .. } => {
                l.walk(body, &mut |l, stmt| {
                    l.cost_stmt(stmt, &mut stage, &mut terminal)
                });
            }
            Item::SubjectTo { body, .. } => {
                l.walk(body, &mut |l, stmt| {
                    if let Some(c) = l.constraint_stmt(stmt, Block::Path) {
                        constraints.push(c);
                    }
                });
            }
            Item::InitialConstraints { body } => {
                has_initial = true;
                l.walk(body, &mut |l, stmt| {
                    if let Some(c) = l.constraint_stmt(stmt, Block::Initial) {
                        initial_constraints.push(c);
                    }
                });
            }
            Item::TerminalConstraints { body, .. } => {
                l.walk(body, &mut |l, stmt| {
                    if let Some(c) = l.constraint_stmt(stmt, Block::Terminal) {
                        terminal_constraints.push(c);
                    }
                });
            }
        }
    }
    let discrete = dynamics.and_then(|(_, d)| d);
    let given = |f: fn(&Item) -> bool| def.items.iter().any(f);
    if s.horizon.is_none() && !given(|i| matches!(i, Item::Horizon { .. })) {
        cx.error(
            &def.name,
            format!("problem `{}` has no `horizon N;`", def.name),
        );
    }
    let has_dt = s.dt.is_some() || given(|i| matches!(i, Item::Dt { .. }));
    if !has_dt && discrete.is_none() && time.is_none() {
        cx.error(
            &def.name,
            format!("problem `{}` has no `dt seconds;`", def.name),
        );
    }
    if time.is_some()
        && let Some(dt) = def.items.iter().find_map(dt_keyword)
    {
        cx.error_at(dt, "with `time free` the interval is `T / N`: remove `dt`");
    }
    if discrete.is_some()
        && let Some(kw) = def.items.iter().find_map(integrator_keyword)
    {
        cx.error_at(
            kw,
            "a discrete map is not integrated: remove `integrator` (or write `dot(…)` equations in a `dynamics` block without `discrete`)",
        );
    }
    if dynamics.is_none() {
        cx.error(
            &def.name,
            format!("problem `{}` has no `dynamics {{ … }}` block", def.name),
        );
    } else if !dynamics_skipped {
        let eq = if discrete.is_some() { "next" } else { "dot" };
        for (i, d) in ode.iter().enumerate() {
            if d.is_none() && !l.constant_slots.contains(&i) {
                let name = &l.states[i];
                cx.error_at(
                    l.state_spans[i],
                    format!(
                        "state `{name}` has no dynamics: add `{eq}({name}) = …;` to `dynamics`"
                    ),
                );
            }
        }
    }
    // Globals and `T` stay what they are over an interval.
    for &i in &l.constant_slots {
        ode[i] = Some(if discrete.is_some() {
            l.g.var(Var::X(i))
        } else {
            zero
        });
    }
    let (method, steps) = match discrete {
        Some(_) => (Method::Discrete, 1),
        None => s.integrator.unwrap_or((Method::Rk4, 1)),
    };
    if method.implicit_stages().is_some() {
        l.implicit_limits(&constraints);
    }
    let horizon = s.horizon.map_or(1, |(n, _)| n);
    let mut dt = s.dt.unwrap_or(1.0);
    let mut interval = Interval::Fixed(dt);
    if let (Some((_, range)), Some(t)) = (time, time_slot) {
        if let Some((row, guess)) = l.time_row(range, t) {
            constraints.push(row);
            dt = guess / horizon as f64;
        }
        let tv = l.g.var(Var::X(t));
        let n = l.g.constant(horizon as f64);
        interval = Interval::Free(l.g.div(tv, n));
    }
    let nx = l.states.len();
    let globals: Vec<usize> = (0..nx)
        .filter(|i| l.constant_slots.contains(i) && Some(*i) != time_slot)
        .collect();
    let free_initial = (0..nx)
        .map(|i| has_initial || l.constant_slots.contains(&i))
        .collect();
    let stage_cost = stage.total(&mut l.g);
    let terminal_cost = terminal.total(&mut l.g);
    Model {
        docs: def.attrs.docs.clone(),
        vis: def.vis.clone(),
        name: def.name.clone(),
        runtime: def.attrs.runtime(2),
        runtime_outer: def.attrs.runtime(1),
        consts,
        ode: ode.into_iter().map(|d| d.unwrap_or(zero)).collect(),
        graph: l.g,
        states: l.states,
        controls: l.controls,
        params: l.params,
        horizon,
        horizon_spans: s.horizon.map(|(_, sp)| sp),
        dt,
        interval,
        method,
        steps,
        globals,
        time: time_slot,
        free_initial,
        exact_hessian: s.hessian.unwrap_or(false),
        stage_cost,
        terminal_cost,
        stage,
        terminal,
        constraints,
        initial_constraints,
        terminal_constraints,
    }
}

/// Which block a constraint is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Block {
    Path,
    Initial,
    Terminal,
}

fn dt_keyword(item: &Item) -> Option<proc_macro2::Span> {
    match item {
        Item::Dt { kw, .. } => Some(*kw),
        _ => None,
    }
}

fn integrator_keyword(item: &Item) -> Option<proc_macro2::Span> {
    match item {
        Item::Integrator { kw, .. } => Some(*kw),
        _ => None,
    }
}

/// The settings of a problem, as they are read.
#[derive(Default)]
struct Settings {
    horizon: Option<(usize, Spans)>,
    dt: Option<f64>,
    integrator: Option<(Method, usize)>,
    hessian: Option<bool>,
}

/// Largest horizon accepted before the size check (`check.rs`) looks at the solver's memory.
const MAX_HORIZON: i64 = 1_000_000;

impl Lower<'_> {
    fn setting(&mut self, item: &Item, s: &mut Settings) {
        let cx = self.cx;
        match item {
            Item::Horizon { kw, value } => {
                if s.horizon.is_some() {
                    cx.error_at(*kw, "`horizon` is given twice");
                }
                if let Some(n) = self.int(value) {
                    if n < 1 {
                        cx.push(value.error(format!("the horizon must be at least 1, found {n}")));
                    } else if n > MAX_HORIZON {
                        cx.push(value.error(format!("a horizon of {n} steps is not supported")));
                    } else {
                        s.horizon = Some((n as usize, value.spans()));
                    }
                }
            }
            Item::Dt { kw, value } => {
                if s.dt.is_some() {
                    cx.error_at(*kw, "`dt` is given twice");
                }
                if let Some(v) = self.constant(value) {
                    if v > 0.0 && v.is_finite() {
                        s.dt = Some(v);
                    } else {
                        cx.push(value.error(format!("`dt` must be positive, found {v}")));
                    }
                }
            }
            Item::Hessian { kw, method } => {
                if s.hessian.is_some() {
                    cx.error_at(*kw, "`hessian` is given twice");
                }
                match method.to_string().as_str() {
                    "exact" => s.hessian = Some(true),
                    "gauss_newton" => s.hessian = Some(false),
                    other => cx.error(
                        method,
                        format!("unknown Hessian `{other}`; expected `exact` or `gauss_newton`"),
                    ),
                }
            }
            Item::Integrator {
                kw,
                method,
                settings,
            } => {
                if s.integrator.is_some() {
                    cx.error_at(*kw, "`integrator` is given twice");
                }
                if let Some(v) = self.integrator(method, settings) {
                    s.integrator = Some(v);
                }
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests;

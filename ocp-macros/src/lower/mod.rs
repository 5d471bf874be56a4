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
mod grid;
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
    /// What the integrator covers per interval: `dt`, the node `T / N`, the param of
    /// `dt h;` or the grid's [`Var::Dt`].
    pub interval: Interval,
    /// The intervals of a fixed nonuniform grid (`dt [..];`, `dt geometric(..);`); empty on
    /// a uniform one.
    pub grid: Vec<f64>,
    /// The param that holds each stage's interval (`dt h;`).
    pub dt_param: Option<usize>,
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
    let mut l = Lower::new(def, cx);
    let Declared {
        consts,
        time,
        time_slot,
    } = l.declarations(def);
    let mut s = Settings::default();
    let Sections {
        mut ode,
        dynamics,
        dynamics_skipped,
        mut stage,
        terminal,
        mut constraints,
        initial_constraints,
        terminal_constraints,
        has_initial,
    } = l.sections(def, &mut s);
    let zero = l.g.constant(0.0);
    let discrete = dynamics.and_then(|(_, d)| d);
    l.check_sections(
        def,
        &s,
        (dynamics.is_some(), dynamics_skipped),
        &ode,
        time.is_some(),
    );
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
    let step = s.dt.take();
    let nonuniform = matches!(
        step,
        Some((
            grid::Step::List(..) | grid::Step::Geometric { .. } | grid::Step::Param(_),
            _
        ))
    );
    if let Some((_, kw)) = step.as_ref().filter(|_| nonuniform) {
        l.grid_limits(*kw, discrete.is_some(), &constraints);
    }
    let (grid, mut interval) = l.grid(step.map(|(st, _)| st), horizon);
    let mut dt = grid.dt;
    if let (Some((_, range)), Some(t)) = (time, time_slot) {
        if let Some((row, guess)) = l.time_row(range, t) {
            constraints.push(row);
            dt = guess / horizon as f64;
        }
        let tv = l.g.var(Var::X(t));
        let n = l.g.constant(horizon as f64);
        interval = Interval::Free(l.g.div(tv, n));
    }
    grid::weight(&mut l.g, &mut stage, &grid);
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
        grid: grid.intervals,
        dt_param: grid.param,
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

/// What the declarations give: the problem's constants and its free final time (its
/// `time` item and the state slot of `T`).
struct Declared<'d> {
    consts: Vec<ConstItem>,
    time: Option<(proc_macro2::Span, &'d crate::ast::Expr)>,
    time_slot: Option<usize>,
}

/// What the sections give, as read.
struct Sections {
    ode: Vec<Option<Id>>,
    /// The `dynamics` keyword and its `discrete`.
    dynamics: Option<(proc_macro2::Span, Option<proc_macro2::Span>)>,
    dynamics_skipped: bool,
    stage: Cost,
    terminal: Cost,
    constraints: Vec<Constraint>,
    initial_constraints: Vec<Constraint>,
    terminal_constraints: Vec<Constraint>,
    has_initial: bool,
}

impl<'a> Lower<'a> {
    fn new(def: &ProblemDef, cx: &'a Ctxt) -> Self {
        Lower {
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
        }
    }

    /// Declarations first, so that sections may come in any order. Globals and `T` are
    /// states of the solver, constant along the horizon, in the order they are declared.
    fn declarations<'d>(&mut self, def: &'d ProblemDef) -> Declared<'d> {
        let cx = self.cx;
        let mut out = Declared {
            consts: Vec::new(),
            time: None,
            time_slot: None,
        };
        for item in &def.items {
            match item {
                Item::Const { name, value } => {
                    if let Some(c) = self.declare_const(name, value) {
                        out.consts.push(c);
                    }
                }
                Item::Vars(decl) => self.declare_vars(decl),
                Item::Let(stmt) => self.problem_let(stmt),
                Item::Time { kw, range } => {
                    if out.time.is_some() {
                        cx.error_at(*kw, "`time` is given twice");
                        continue;
                    }
                    out.time = Some((*kw, range));
                    out.time_slot = self.declare_time(*kw);
                }
                _ => {}
            }
        }
        for (list, what) in [(&self.states, "states"), (&self.controls, "controls")] {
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
        out
    }

    /// The settings, into `s`, and the dynamics, costs and constraints.
    fn sections(&mut self, def: &ProblemDef, s: &mut Settings) -> Sections {
        let cx = self.cx;
        let zero = self.g.constant(0.0);
        let cost = Cost {
            plain: zero,
            lsq: Vec::new(),
        };
        let mut out = Sections {
            ode: vec![None; self.states.len()],
            dynamics: None,
            dynamics_skipped: false,
            stage: cost.clone(),
            terminal: cost,
            constraints: Vec::new(),
            initial_constraints: Vec::new(),
            terminal_constraints: Vec::new(),
            has_initial: false,
        };
        let o = &mut out;
        for item in &def.items {
            match item {
                Item::Const { .. } | Item::Vars(_) | Item::Let(_) | Item::Time { .. } => {}
                Item::Horizon { .. }
                | Item::Dt { .. }
                | Item::Hessian { .. }
                | Item::Integrator { .. } => self.setting(item, s),
                Item::Dynamics { kw, discrete, body } => {
                    if o.dynamics.is_some() {
                        cx.error_at(
                            *kw,
                            "`dynamics` is given twice; put every equation in one block",
                        );
                    }
                    o.dynamics = Some((*kw, *discrete));
                    let before = self.skipped;
                    let discrete = discrete.is_some();
                    let ode = &mut o.ode;
                    self.walk(body, &mut |l, stmt| l.dynamics_stmt(stmt, ode, discrete));
                    o.dynamics_skipped |= self.skipped > before;
                }
                Item::Minimize { body, .. } => {
                    let (stage, terminal) = (&mut o.stage, &mut o.terminal);
                    self.walk(body, &mut |l, stmt| l.cost_stmt(stmt, stage, terminal));
                }
                Item::SubjectTo { body, .. } => {
                    self.rows(body, Block::Path, &mut o.constraints);
                }
                Item::InitialConstraints { body } => {
                    o.has_initial = true;
                    self.rows(body, Block::Initial, &mut o.initial_constraints);
                }
                Item::TerminalConstraints { body, .. } => {
                    self.rows(body, Block::Terminal, &mut o.terminal_constraints);
                }
            }
        }
        out
    }

    /// The constraint rows of one block.
    fn rows(&mut self, body: &crate::ast::Body, block: Block, out: &mut Vec<Constraint>) {
        self.walk(body, &mut |l, stmt| {
            if let Some(c) = l.constraint_stmt(stmt, block) {
                out.push(c);
            }
        });
    }
    /// The checks of what a problem must have and what its sections allow together.
    fn check_sections(
        &self,
        def: &ProblemDef,
        s: &Settings,
        (has_dynamics, dynamics_skipped): (bool, bool),
        ode: &[Option<Id>],
        time: bool,
    ) {
        let cx = self.cx;
        let discrete = def.items.iter().find_map(|i| match i {
            Item::Dynamics { discrete, .. } => *discrete,
            _ => None,
        });
        let given = |f: fn(&Item) -> bool| def.items.iter().any(f);
        if s.horizon.is_none() && !given(|i| matches!(i, Item::Horizon { .. })) {
            cx.error(
                &def.name,
                format!("problem `{}` has no `horizon N;`", def.name),
            );
        }
        let has_dt = s.dt.is_some() || given(|i| matches!(i, Item::Dt { .. }));
        if !has_dt && discrete.is_none() && !time {
            cx.error(
                &def.name,
                format!("problem `{}` has no `dt seconds;`", def.name),
            );
        }
        if time && let Some(dt) = def.items.iter().find_map(dt_keyword) {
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
        if !has_dynamics {
            cx.error(
                &def.name,
                format!("problem `{}` has no `dynamics {{ … }}` block", def.name),
            );
        } else if !dynamics_skipped {
            let eq = if discrete.is_some() { "next" } else { "dot" };
            for (i, d) in ode.iter().enumerate() {
                if d.is_none() && !self.constant_slots.contains(&i) {
                    let name = &self.states[i];
                    cx.error_at(
                        self.state_spans[i],
                        format!(
                            "state `{name}` has no dynamics: add `{eq}({name}) = …;` to `dynamics`"
                        ),
                    );
                }
            }
        }
    }

    /// What a nonuniform grid does not go with: a discrete map (which has no interval) and
    /// rows `between` the samples (whose partial steps are stage functions of one interval).
    fn grid_limits(&self, kw: proc_macro2::Span, discrete: bool, constraints: &[Constraint]) {
        if discrete {
            self.cx.error_at(
                kw,
                "a discrete map has no interval to vary: give `dt` as one number, or write `dot(…)` equations",
            );
        }
        for c in constraints.iter().filter(|c| c.between.is_some()) {
            self.cx.push(
                c.spans
                    .error("`between(…)` needs a uniform grid: give `dt` as one number"),
            );
        }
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
    dt: Option<(grid::Step, proc_macro2::Span)>,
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
                if let Some(step) = self.step(value) {
                    s.dt = Some((step, *kw));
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

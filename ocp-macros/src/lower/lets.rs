//! `let` bindings: named expressions, scalars (`let f = e;`) and families (`let r[i] = e;`
//! inside `for i in a..b`, defining `r[a..b]`). A binding is the graph node of its expression,
//! lowered once where it is defined: a use is that node (hash-consing makes reuse free), never a
//! variable of the optimisation. Bindings live in frames: the problem's (frame 0, visible in
//! every block) and one per block or loop body, dropped at its end; a family lives in the frame
//! of the loop whose variable indexes it, so it is visible after that loop.

use super::Lower;
use super::expr::{FREE, Ref, Role};
use crate::ast::{Expr, Item, Stmt, VarKind};
use crate::graph::{Graph, Id, Node, Var};
use crate::kw;
use std::collections::{HashMap, HashSet};

/// What one `let` defines; `None` values are broken (their error is reported, their uses add
/// none).
pub enum Binding {
    Scalar(Option<Id>),
    Family {
        lo: i64,
        hi: i64,
        /// Per index: not yet defined, or the (possibly broken) value.
        members: Vec<Option<Option<Id>>>,
        /// The statement that defines the family (its address), told from another `let` of the
        /// same name.
        stmt: usize,
    },
}

/// The bindings of one block, body or the problem.
#[derive(Default)]
pub struct Frame {
    names: HashMap<String, Binding>,
}

impl Frame {
    /// The names this frame binds.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.names.keys().map(String::as_str)
    }
}

/// The `let` frames in scope and what lowering needs to explain a name that is not (yet) there.
#[derive(Default)]
pub struct Lets {
    pub frames: Vec<Frame>,
    /// Every name some `let` of the problem defines.
    pub all: HashSet<String>,
    /// Every constant and variable the problem declares.
    pub declared: HashSet<String>,
}

impl Lets {
    /// The binding of `name` in scope, innermost first.
    pub fn get(&self, name: &str) -> Option<&Binding> {
        self.frames.iter().rev().find_map(|f| f.names.get(name))
    }

    /// Why `name`, not in scope, is unknown, when a `let` or a declaration of the problem
    /// defines it elsewhere.
    pub fn not_here(&self, name: &str) -> Option<String> {
        if self.all.contains(name) {
            Some(format!(
                "`{name}` is used before its definition: a `let` is visible after it, in the rest of its block (at problem level, in every block)"
            ))
        } else if self.declared.contains(name) {
            Some(format!(
                "`{name}` is declared after this `let`; move the `let` below its declaration"
            ))
        } else {
            None
        }
    }
}

/// Collects the names the `let`s of `body` define, nested loops included.
fn collect(body: &[Stmt], out: &mut HashSet<String>) {
    for s in body {
        match s {
            Stmt::Let { name, .. } => {
                out.insert(name.to_string());
            }
            Stmt::For { body, .. } => collect(&body.stmts, out),
            _ => {}
        }
    }
}

/// The `let` names and the declared names of a problem, for messages.
pub fn names_of(items: &[Item]) -> Lets {
    let mut lets = Lets {
        frames: vec![Frame::default()],
        ..Lets::default()
    };
    for item in items {
        match item {
            Item::Let(s) => collect(std::slice::from_ref(s), &mut lets.all),
            Item::Dynamics { body, .. }
            | Item::Minimize { body }
            | Item::SubjectTo { body }
            | Item::TerminalConstraints { body } => collect(&body.stmts, &mut lets.all),
            Item::Const { name, .. } => {
                lets.declared.insert(name.to_string());
            }
            Item::Vars(d) => lets.declared.extend(d.names.iter().map(|n| n.to_string())),
            _ => {}
        }
    }
    lets
}

/// The first variable of the optimisation or param in `id`'s expression that `bad` rejects.
fn first_var(g: &Graph, id: Id, bad: impl Fn(Var) -> bool) -> Option<Var> {
    let top = id.0 as usize;
    let mut reach = vec![false; top + 1];
    reach[top] = true;
    let mut found = None;
    for i in (0..=top).rev() {
        if !reach[i] {
            continue;
        }
        let node = g.node(Id(i as u32));
        if let Node::Var(v) = node
            && bad(v)
        {
            found = Some(v);
        }
        for c in node.children() {
            reach[c.0 as usize] = true;
        }
    }
    found
}

impl Lower<'_> {
    /// A problem-level item made of `let`s and `for` loops of them.
    pub(super) fn problem_let(&mut self, stmt: &Stmt) {
        match stmt {
            Stmt::Let { .. } => self.define_let(stmt),
            Stmt::For { vars, body } => self.unroll(vars, body, &mut |l, s| {
                l.cx.push(s.spans().error(
                    "only `let` bindings may stand outside the blocks; put this statement in `dynamics`, `minimize`, `subject_to` or `terminal_constraints`",
                ));
            }),
            _ => unreachable!("the parser reads only `let` and `for` at problem level"),
        }
    }

    /// Defines `let name = value;` or a member `let name[i] = value;` in the current scope.
    pub(super) fn define_let(&mut self, stmt: &Stmt) {
        let Stmt::Let {
            name, index, value, ..
        } = stmt
        else {
            return;
        };
        let key = name.to_string();
        // The family's frame and index, from the loop variable that indexes it.
        let member = match index {
            None => None,
            Some(ix) => match self.family_index(&key, ix) {
                Some(m) => Some(m),
                None => return,
            },
        };
        let addr = stmt as *const Stmt as usize;
        let same_family =
            |b: Option<&Binding>| matches!(b, Some(Binding::Family { stmt, .. }) if *stmt == addr);
        let existing = match member {
            Some((frame, ..)) => self.scope.lets.frames[frame].names.get(&key),
            None => None,
        };
        if !same_family(existing)
            && let Some(msg) = self.redefines(&key)
        {
            self.cx.error(name, msg);
            return;
        }
        let before = self.cx.count();
        let outer = std::mem::replace(&mut self.in_let, true);
        let id = self.expr(value, FREE);
        self.in_let = outer;
        let id = (self.cx.count() == before).then_some(id);
        match member {
            None => {
                let frame = self.scope.lets.frames.last_mut().expect("a frame");
                frame.names.insert(key, Binding::Scalar(id));
            }
            Some((frame, i, lo, hi)) => {
                let names = &mut self.scope.lets.frames[frame].names;
                let b = names.entry(key.clone()).or_insert_with(|| Binding::Family {
                    lo,
                    hi,
                    members: vec![None; (hi - lo).max(0) as usize],
                    stmt: addr,
                });
                if let Binding::Family { lo, members, .. } = b {
                    let slot = &mut members[(i - *lo) as usize];
                    if slot.is_some() {
                        self.cx
                            .error(name, format!("`{key}[{i}]` is defined twice by this `let`"));
                    } else {
                        *slot = Some(id);
                    }
                }
            }
        }
    }

    /// `(frame, value, lo, hi)` of the loop variable `ix` names, for `let name[ix]`.
    fn family_index(&mut self, key: &str, ix: &Expr) -> Option<(usize, i64, i64, i64)> {
        use crate::ast::expr::Kind;
        let var = match &ix.unparen().top().kind {
            Kind::Name(id) => self.scope.loop_index(&id.to_string()),
            _ => None,
        };
        if var.is_none() {
            self.cx.push(ix.error(format!(
                "the index of a family must be the variable of an enclosing `for` loop, as in `for i in 0..K {{ let {key}[i] = …; }}`"
            )));
        }
        var
    }

    /// Why a new `let key` would redefine a name in scope, if it would.
    fn redefines(&self, key: &str) -> Option<String> {
        if kw::RESERVED.contains(&key) {
            return Some(format!(
                "`{key}` is a keyword of `ocp!` and cannot name a `let`"
            ));
        }
        if let Some(sym) = self.scope.syms.get(key) {
            let what = match sym {
                super::names::Sym::Var { kind, .. } => kind.noun(),
                super::names::Sym::Const { .. } => "constant",
            };
            return Some(format!(
                "`{key}` is already a {what}; a `let` cannot redefine it, pick another name"
            ));
        }
        if self.scope.loop_var(key).is_some() {
            return Some(format!(
                "`{key}` is already a loop variable; a `let` cannot redefine it, pick another name"
            ));
        }
        self.scope.lets.get(key).map(|_| {
            format!("`{key}` is already defined by a `let` in scope; a `let` cannot redefine it, pick another name")
        })
    }

    /// The node of a use of the binding of `r.name`, checked against the family's range and
    /// against what the expression may use (`role`).
    pub(super) fn let_use(&mut self, r: Ref, role: Role) -> Result<Id, Option<syn::Error>> {
        let (name, at, index, whole) = (r.name, r.at, r.index, r.whole);
        let b = self.scope.lets.get(name).expect("a binding in scope");
        let id = match (b, index) {
            (Binding::Scalar(id), None) => *id,
            (Binding::Scalar(_), Some(_)) => {
                return Err(Some(whole.error(format!(
                    "`{name}` is a single `let`, not a family; it cannot be indexed"
                ))));
            }
            (Binding::Family { lo, hi, .. }, None) => {
                return Err(Some(at.error(format!(
                    "`{name}` is a family defined for indices {lo}..{hi}; index it, as in `{name}[i]`"
                ))));
            }
            (
                Binding::Family {
                    lo, hi, members, ..
                },
                Some((i, ix)),
            ) => {
                if i < *lo || i >= *hi {
                    return Err(Some(ix.error(format!(
                        "index {i} is out of range for `{name}`, a family defined for indices {lo}..{hi}"
                    ))));
                }
                match members[(i - lo) as usize] {
                    Some(id) => id,
                    None => {
                        return Err(Some(
                            whole.error(format!("`{name}[{i}]` is used before its definition")),
                        ));
                    }
                }
            }
        };
        let Some(id) = id else {
            return Err(None);
        };
        let uses = self.g.uses(id);
        let banned = |v: Var| match v {
            Var::X(_) => !role.states,
            Var::U(_) => !role.controls,
            Var::P(_) => !role.params,
            _ => false,
        };
        if (uses.states && !role.states)
            || (uses.controls && !role.controls)
            || (uses.params && !role.params)
        {
            let (kind, slot) = match first_var(&self.g, id, banned) {
                Some(Var::X(i)) => (VarKind::State, i),
                Some(Var::U(i)) => (VarKind::Control, i),
                Some(Var::P(i)) => (VarKind::Param, i),
                _ => unreachable!("a banned variable is in the expression"),
            };
            let Role {
                what, verb, why, ..
            } = role;
            let text = match index {
                Some((i, _)) => format!("{name}[{i}]"),
                None => name.to_string(),
            };
            return Err(Some(whole.error(format!(
                "{what} cannot {verb} `{text}`, which depends on the {} `{}`{why}",
                kind.noun(),
                self.var_names(kind)[slot]
            ))));
        }
        if uses.tau && !self.tau_ok && !self.in_let {
            return Err(Some(whole.error(format!(
                "`{name}` uses `tau`, which exists only in a constraint with `, between(M)`"
            ))));
        }
        Ok(id)
    }
}

//! Names: the declarations of a problem (constants and variables), the loop variables in scope,
//! and `for` loops, unrolled here. Problem-level and block-level `let` bindings belong in
//! [`Scope`] beside the loop variables: a name is looked up innermost first.

use super::lets::Lets;
use super::{ConstItem, Lower};
use crate::ast::{Body, Expr, ForVar, Stmt, VarDecl, VarKind};
use crate::builtins;
use crate::kw;
use std::collections::HashMap;
use syn::Ident;

/// Most loop iterations one problem may unroll, over all its loops.
pub const MAX_UNROLL: i64 = 100_000;

/// What a declared name stands for.
#[derive(Clone, Copy)]
pub enum Sym {
    /// A `const`; `broken` when its value could not be computed (the error is reported, and
    /// its uses add none).
    Const {
        value: f64,
        int: Option<i64>,
        broken: bool,
    },
    Var {
        kind: VarKind,
        first: usize,
        stride: usize,
        family: Option<usize>,
    },
}

/// The names visible at a point of the problem.
#[derive(Default)]
pub struct Scope {
    pub syms: HashMap<String, Sym>,
    /// Loop variables with their current value, innermost last.
    pub loops: Vec<(String, i64)>,
    /// Beside each loop variable: the `let` frame its loop sits in, and its range.
    pub loop_info: Vec<(usize, i64, i64)>,
    /// The `let` bindings in scope.
    pub lets: Lets,
}

impl Scope {
    /// The value of loop variable `name`, if one is in scope.
    pub fn loop_var(&self, name: &str) -> Option<i64> {
        self.loops
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }

    /// `(frame, value, lo, hi)` of loop variable `name`, if one is in scope.
    pub fn loop_index(&self, name: &str) -> Option<(usize, i64, i64, i64)> {
        let k = self.loops.iter().rposition(|(n, _)| n == name)?;
        let (frame, lo, hi) = self.loop_info[k];
        Some((frame, self.loops[k].1, lo, hi))
    }

    fn known(&self, name: &str) -> bool {
        self.syms.contains_key(name)
            || self.loop_var(name).is_some()
            || self.lets.get(name).is_some()
    }

    /// "unknown name `x`", with a suggestion when a known name is spelt alike.
    pub fn unknown(&self, name: &str) -> String {
        if builtins::function(name).is_some() {
            return format!("`{name}` is a function; call it, as in `{name}(x)`");
        }
        if let Some(why) = self.lets.not_here(name) {
            return why;
        }
        let lets = self.lets.frames.iter().flat_map(|f| f.names());
        let candidates = self
            .syms
            .keys()
            .map(|k| ((), k.as_str()))
            .chain(self.loops.iter().map(|(n, _)| ((), n.as_str())))
            .chain(lets.map(|n| ((), n)));
        match crate::ast::closest(name, candidates) {
            Some((_, c)) => format!("unknown name `{name}`; did you mean `{c}`?"),
            None => format!("unknown name `{name}`"),
        }
    }

    /// "unknown function `f`", with the DSL's spelling or the closest function.
    pub fn unknown_function(&self, name: &str) -> String {
        if let Some(to) = builtins::alias(name) {
            return format!("unknown function `{name}`; did you mean `{to}`?");
        }
        if let Some(Sym::Var { kind, .. }) = self.syms.get(name) {
            return format!("`{name}` is a {}, not a function", kind.noun());
        }
        let names = builtins::FUNCTIONS.iter().map(|f| ((), f.name));
        match crate::ast::closest(name, names) {
            Some((_, c)) => format!("unknown function `{name}`; did you mean `{c}`?"),
            None => {
                let list: Vec<&str> = builtins::FUNCTIONS.iter().map(|f| f.name).collect();
                format!(
                    "unknown function `{name}`; the supported functions are {}",
                    list.join(", ")
                )
            }
        }
    }
}

impl Lower<'_> {
    /// "`x` is declared twice: it is already a state"; `noun` is for a repeat in one list.
    fn declared_twice(&self, key: &str, noun: &str) -> String {
        let what = match self.scope.syms.get(key) {
            Some(Sym::Var { kind, .. }) => kind.noun(),
            Some(Sym::Const { .. }) => "constant",
            None if self.scope.lets.get(key).is_some() => "`let` binding",
            None => noun,
        };
        format!("`{key}` is declared twice: it is already a {what}")
    }

    /// Declares `const name = value;`; returns it unless it is broken or a duplicate.
    pub(super) fn declare_const(&mut self, name: &Ident, value: &Expr) -> Option<ConstItem> {
        let key = name.to_string();
        if self.scope.known(&key) {
            self.cx.error(name, self.declared_twice(&key, "constant"));
            return None;
        }
        let sym = self.const_value(value);
        self.scope.syms.insert(key, sym);
        match sym {
            Sym::Const {
                value,
                broken: false,
                ..
            } => Some(ConstItem {
                name: name.clone(),
                value,
            }),
            _ => None,
        }
    }

    pub(super) fn declare_vars(&mut self, decl: &VarDecl) {
        let family = match &decl.count {
            None => None,
            Some(e) => match self.int(e) {
                Some(k) if (1..=10_000).contains(&k) => Some(k as usize),
                Some(k) => {
                    self.cx.push(e.error(format!(
                        "a family needs between 1 and 10000 members, found {k}"
                    )));
                    Some(1)
                }
                None => Some(1),
            },
        };
        let list = match decl.kind {
            VarKind::State | VarKind::Global => &self.states,
            VarKind::Control => &self.controls,
            VarKind::Param => &self.params,
        };
        let base = list.len();
        // A rejected name gets no slot, so that it adds no "has no dynamics" errors.
        let mut fresh: Vec<&Ident> = Vec::new();
        for name in &decl.names {
            let key = name.to_string();
            if self.scope.known(&key) || fresh.contains(&name) {
                self.cx
                    .error(name, self.declared_twice(&key, decl.kind.noun()));
                continue;
            }
            if kw::RESERVED.contains(&key.as_str()) {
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
            self.scope.syms.insert(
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
                    VarKind::Global => {
                        self.constant_slots.push(self.states.len());
                        self.states.push(label);
                        self.state_spans.push(name.span());
                    }
                }
            }
        }
    }

    /// Declares the final time `T` of `time free` (at `time`), a state constant along the
    /// horizon; returns its slot.
    pub(super) fn declare_time(&mut self, time: proc_macro2::Span) -> Option<usize> {
        if self.scope.known("T") {
            let what = match self.scope.syms.get("T") {
                Some(Sym::Var { kind, .. }) => kind.noun(),
                Some(Sym::Const { .. }) => "constant",
                None => "`let` binding",
            };
            self.cx.error_at(
                time,
                format!("`time free` names the final time `T`, but `T` is already a {what}"),
            );
            return None;
        }
        let slot = self.states.len();
        self.scope.syms.insert(
            "T".to_string(),
            Sym::Var {
                kind: VarKind::Global,
                first: slot,
                stride: 1,
                family: None,
            },
        );
        self.states.push("T".to_string());
        self.state_spans.push(time);
        self.constant_slots.push(slot);
        Some(slot)
    }

    /// The names of the variables of `kind`, in layout order.
    pub(super) fn var_names(&self, kind: VarKind) -> &[String] {
        match kind {
            VarKind::State | VarKind::Global => &self.states,
            VarKind::Control => &self.controls,
            VarKind::Param => &self.params,
        }
    }

    /// Unrolls `for` loops, defines the `let`s (visible in the rest of `body`) and hands every
    /// other statement to `f`.
    pub(super) fn walk(&mut self, body: &Body, f: &mut dyn FnMut(&mut Self, &Stmt)) {
        self.scope.lets.frames.push(Default::default());
        for stmt in &body.stmts {
            match stmt {
                Stmt::For { vars, body } => self.unroll(vars, body, f),
                Stmt::Let { .. } => self.define_let(stmt),
                _ => f(self, stmt),
            }
        }
        self.scope.lets.frames.pop();
    }

    pub(super) fn unroll(
        &mut self,
        vars: &[ForVar],
        body: &Body,
        f: &mut dyn FnMut(&mut Self, &Stmt),
    ) {
        let Some((first, rest)) = vars.split_first() else {
            self.walk(body, f);
            return;
        };
        let key = first.name.to_string();
        if self.scope.syms.contains_key(&key) || self.scope.lets.get(&key).is_some() {
            self.skipped += 1;
            self.cx.error(
                &first.name,
                format!("loop variable `{key}` shadows a declared name; pick another"),
            );
            return;
        }
        if self.scope.loop_var(&key).is_some() {
            self.skipped += 1;
            self.cx.error(
                &first.name,
                format!(
                    "loop variable `{key}` is already the variable of an enclosing loop, which it would hide; pick another name"
                ),
            );
            return;
        }
        let Some((lo, hi)) = self.int_range(&first.range) else {
            self.skipped += 1;
            return;
        };
        for i in lo..hi {
            if self.unrolled >= MAX_UNROLL {
                if !self.unroll_reported {
                    self.unroll_reported = true;
                    self.cx.push(first.range.error(format!(
                        "the loops of this problem unroll to more than {MAX_UNROLL} iterations, too many to unroll"
                    )));
                }
                self.skipped += 1;
                return;
            }
            self.unrolled += 1;
            let frame = self.scope.lets.frames.len().saturating_sub(1);
            self.scope.loops.push((key.clone(), i));
            self.scope.loop_info.push((frame, lo, hi));
            self.unroll(rest, body, f);
            self.scope.loops.pop();
            self.scope.loop_info.pop();
        }
    }

    /// `lo..hi` or `lo..=hi` as a half-open integer range.
    fn int_range(&mut self, e: &Expr) -> Option<(i64, i64)> {
        use crate::ast::expr::Kind;
        let r = e.unparen();
        let Kind::Range { closed, lo, hi, .. } = r.top().kind else {
            self.cx
                .push(e.error("expected a range such as `0..K` or `(i + 1)..K`"));
            return None;
        };
        let (Some(start), Some(end)) = (lo, hi) else {
            self.cx
                .push(e.error("a loop range needs both ends, such as `0..K`"));
            return None;
        };
        let lo = self.int(&r.at(start));
        let hi = self.int(&r.at(end));
        let (lo, hi) = (lo?, hi?);
        let hi = if closed { hi.checked_add(1) } else { Some(hi) };
        match hi {
            Some(hi) if hi.saturating_sub(lo) > MAX_UNROLL => {
                self.cx.push(e.error(format!(
                    "this loop has more than {MAX_UNROLL} iterations, too many to unroll"
                )));
                None
            }
            Some(hi) => Some((lo, hi.max(lo))),
            None => {
                self.cx.push(r.at(end).error("integer overflow"));
                None
            }
        }
    }
}

//! The `integrator` setting: the method, its `steps = M` and, for the implicit methods,
//! `stages = s`; and what an implicit method cannot be combined with.

use super::{Constraint, Lower, Method};
use crate::ast::Expr;
use syn::Ident;

/// Most steps per interval.
const MAX_STEPS: i64 = 1000;

/// Most stages of an implicit method.
const MAX_STAGES: i64 = 3;

impl Lower<'_> {
    /// The method and the number of steps of `integrator method(settings)`; `None` after an
    /// error (recorded in the context).
    pub(super) fn integrator(
        &mut self,
        method: &Ident,
        settings: &[(Ident, Expr)],
    ) -> Option<(Method, usize)> {
        let cx = self.cx;
        let name = method.to_string();
        let implicit = matches!(name.as_str(), "gauss" | "radau");
        let known = implicit || matches!(name.as_str(), "rk4" | "euler");
        if !known {
            cx.error(
                method,
                format!(
                    "unknown integrator `{name}`; expected `rk4`, `euler`, `gauss(stages = s)` or `radau(stages = s)`"
                ),
            );
        }
        let mut ok = known;
        let mut steps = None;
        let mut stages = None;
        for (key, value) in settings {
            let (slot, what, max) = match key.to_string().as_str() {
                "steps" => (&mut steps, "steps", MAX_STEPS),
                "stages" if known && !implicit => {
                    cx.error(
                        key,
                        format!(
                            "`{name}` has no `stages`: they belong to the implicit integrators `gauss` and `radau`"
                        ),
                    );
                    ok = false;
                    continue;
                }
                "stages" => (&mut stages, "stages", MAX_STAGES),
                other => {
                    cx.error(
                        key,
                        format!(
                            "unknown integrator setting `{other}`; expected `steps` or `stages`"
                        ),
                    );
                    ok = false;
                    continue;
                }
            };
            if slot.is_some() {
                cx.error(key, format!("`{what}` is given twice"));
                ok = false;
                continue;
            }
            match self.int(value) {
                Some(n) if (1..=max).contains(&n) => *slot = Some(n as usize),
                Some(n) => {
                    let range = if what == "stages" {
                        format!("1, 2 or 3 (order {}), found {n}", orders(&name))
                    } else {
                        format!("between 1 and {max}, found {n}")
                    };
                    cx.push(value.error(format!("`{what}` must be {range}")));
                    ok = false;
                }
                None => ok = false,
            }
        }
        if implicit && stages.is_none() && ok {
            cx.error(
                method,
                format!(
                    "`{name}` needs its number of stages: write `{name}(stages = s)` with s = 1, 2 or 3 (order {})",
                    orders(&name)
                ),
            );
            ok = false;
        }
        if !ok {
            return None;
        }
        let m = match (name.as_str(), stages) {
            ("rk4", _) => Method::Rk4,
            ("euler", _) => Method::Euler,
            ("gauss", Some(s)) => Method::Gauss(s),
            ("radau", Some(s)) => Method::Radau(s),
            _ => return None,
        };
        Some((m, steps.unwrap_or(1)))
    }

    /// What an implicit integrator does not support: rows `between` the samples.
    pub(super) fn implicit_limits(&self, constraints: &[Constraint]) {
        for c in constraints.iter().filter(|c| c.between.is_some()) {
            self.cx.push(c.spans.error(
                "`between(…)` needs an explicit integrator (`rk4` or `euler`): the states inside a `gauss` or `radau` step are not generated",
            ));
        }
    }
}

/// The orders of `gauss` (2s) or `radau` (2s - 1) for s = 1, 2, 3.
fn orders(name: &str) -> &'static str {
    if name == "gauss" {
        "2, 4 or 6"
    } else {
        "1, 3 or 5"
    }
}

//! Compile-time values: integers (family sizes, loop ranges, indices, `powi` exponents, the
//! horizon) evaluated with overflow checks, and numbers (`dt`, constants) folded in the graph.

use super::Lower;
use super::expr::CONST;
use super::names::Sym;
use crate::ast::Expr;
use crate::ast::expr::{BinOp, Kind};

/// Why an expression is not a compile-time integer.
pub enum IntError {
    /// It is one, but its value does not fit an `i64` (or divides by zero).
    Overflow(syn::Error),
    /// It is something else (a float, a variable, a function call…).
    Other(syn::Error),
    /// It uses a constant whose error is already reported.
    Reported,
}

impl Lower<'_> {
    /// Evaluates a compile-time integer, recording an error if it is not one.
    pub(super) fn int(&mut self, e: &Expr) -> Option<i64> {
        match self.int_eval(e) {
            Ok(v) => Some(v),
            Err(IntError::Overflow(err) | IntError::Other(err)) => {
                self.cx.push(err);
                None
            }
            Err(IntError::Reported) => None,
        }
    }

    /// Evaluates `e` as an integer: one forward pass over its nodes.
    pub(super) fn int_eval(&self, e: &Expr) -> Result<i64, IntError> {
        let range = e.range();
        let base = *range.start();
        let mut v: Vec<i64> = Vec::with_capacity(range.clone().count());
        for i in range {
            let node = e.node(i);
            let val = |j: u32| v[(j - base) as usize];
            let here = || e.at(i);
            let other = |msg: String| Err(IntError::Other(here().error(msg)));
            let x = match &node.kind {
                Kind::Num(n) => match n.int {
                    Some(Ok(x)) => x,
                    Some(Err(())) => {
                        return Err(IntError::Overflow(
                            here().error("integer literal out of range for an `i64`"),
                        ));
                    }
                    None => return other(expected_int()),
                },
                Kind::Paren(a) => val(*a),
                Kind::Neg(a) => match val(*a).checked_neg() {
                    Some(x) => x,
                    None => return Err(IntError::Overflow(here().error(overflow()))),
                },
                Kind::Binary { op, l, r, .. } => {
                    let (x, y) = (val(*l), val(*r));
                    let v = match op {
                        BinOp::Add => x.checked_add(y),
                        BinOp::Sub => x.checked_sub(y),
                        BinOp::Mul => x.checked_mul(y),
                        BinOp::Div | BinOp::Rem if y == 0 => {
                            return Err(IntError::Overflow(e.at(*r).error("division by zero")));
                        }
                        BinOp::Div => x.checked_div(y),
                        BinOp::Rem => x.checked_rem(y),
                        _ => return other("expected integer arithmetic (`+ - * / %`)".into()),
                    };
                    match v {
                        Some(x) => x,
                        None => return Err(IntError::Overflow(here().error(overflow()))),
                    }
                }
                Kind::Name(id) => {
                    let name = id.to_string();
                    if let Some(x) = self.scope.loop_var(&name) {
                        x
                    } else if self.scope.lets.get(&name).is_some() {
                        return other(format!(
                            "`{name}` is a `let` binding, not a compile-time integer; use a `const`"
                        ));
                    } else {
                        match self.scope.syms.get(&name) {
                            Some(Sym::Const { broken: true, .. }) => {
                                return Err(IntError::Reported);
                            }
                            Some(Sym::Const { int: Some(x), .. }) => *x,
                            Some(Sym::Const { .. }) => {
                                return other(format!("`{name}` is not an integer constant"));
                            }
                            Some(Sym::Var { kind, .. }) => {
                                return other(format!(
                                    "expected a compile-time integer, found the {} `{name}`",
                                    kind.noun()
                                ));
                            }
                            None => return other(self.scope.unknown(&name)),
                        }
                    }
                }
                _ => return other(expected_int()),
            };
            v.push(x);
        }
        Ok(v.pop().expect("an expression has a root"))
    }

    /// The value of `const NAME = e;`. An integer expression is also evaluated as a real one,
    /// as it would be inside an expression (`3 / 2` is 1.5 there): it makes an integer
    /// constant only if both agree. Errors are reported once; a broken constant adds none at
    /// its uses.
    pub(super) fn const_value(&mut self, e: &Expr) -> Sym {
        let broken = Sym::Const {
            value: 1.0,
            int: Some(1),
            broken: true,
        };
        match self.int_eval(e) {
            Ok(i) => {
                let real = self
                    .try_expr(e, CONST)
                    .ok()
                    .and_then(|id| self.g.as_const(id));
                Sym::Const {
                    value: real.unwrap_or(i as f64),
                    int: (real.is_none() || real == Some(i as f64)).then_some(i),
                    broken: false,
                }
            }
            Err(IntError::Overflow(err)) => {
                self.cx.push(err);
                broken
            }
            Err(IntError::Reported) => broken,
            Err(IntError::Other(_)) => match self.constant(e) {
                Some(value) => Sym::Const {
                    value,
                    int: None,
                    broken: false,
                },
                None => broken,
            },
        }
    }

    /// A compile-time number, or `None` after recording why it is not one.
    pub(super) fn constant(&mut self, e: &Expr) -> Option<f64> {
        let before = self.cx.count();
        let id = self.expr(e, CONST);
        if self.cx.count() != before {
            return None;
        }
        match self.g.as_const(id) {
            Some(v) => Some(v),
            None => {
                self.cx
                    .push(e.error("expected a compile-time constant with a finite value"));
                None
            }
        }
    }
}

fn expected_int() -> String {
    "expected a compile-time integer: a literal, an integer `const` or a loop variable".into()
}

fn overflow() -> String {
    "integer overflow: the value does not fit an `i64`".into()
}

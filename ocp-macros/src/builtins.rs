//! The functions of the language, in one table: each smooth function with its arity, how it is
//! built in the graph (its derivative is the graph's, `graph/diff.rs`, by the node it builds)
//! and where a constant argument is outside its domain; the non-smooth functions users reach
//! for, with what to write instead; and other libraries' names, with the DSL's spelling.

use crate::graph::{F1, F2, Graph, Id};

/// How a function is built from its lowered arguments.
#[derive(Clone, Copy)]
pub enum Build {
    F1(F1),
    F2(F2),
    /// `sq(a)`, `a.powi(2)`.
    Square,
    /// `powi(a, n)`: the exponent is a compile-time integer, not a node.
    Powi,
    /// `powf(a, b)`.
    Powf,
}

/// One smooth function.
pub struct Function {
    pub name: &'static str,
    pub arity: usize,
    pub build: Build,
    /// For a constant argument, why it is outside the function's domain (the real result would
    /// be NaN or infinite), if it is.
    pub domain: fn(f64) -> Option<&'static str>,
}

fn anywhere(_: f64) -> Option<&'static str> {
    None
}

fn unit(a: f64) -> Option<&'static str> {
    (a.abs() > 1.0).then_some("its argument must lie in -1..=1")
}

fn non_negative(a: f64) -> Option<&'static str> {
    (a < 0.0).then_some("its argument must not be negative")
}

fn positive(a: f64) -> Option<&'static str> {
    (a <= 0.0).then_some("its argument must be positive")
}

const fn one(f: F1) -> Function {
    let domain = match f {
        F1::Asin | F1::Acos => unit,
        F1::Ln => positive,
        F1::Sqrt => non_negative,
        _ => anywhere,
    };
    Function {
        name: f.name(),
        arity: 1,
        build: Build::F1(f),
        domain,
    }
}

const fn two(name: &'static str, arity: usize, build: Build) -> Function {
    Function {
        name,
        arity,
        build,
        domain: anywhere,
    }
}

/// The smooth functions, in the order messages list them. The name of a function of the graph
/// is the `f64` method the generated code calls.
#[rustfmt::skip]
pub const FUNCTIONS: &[Function] = &[
    one(F1::Sin), one(F1::Cos), one(F1::Tan), one(F1::Asin), one(F1::Acos), one(F1::Atan),
    two("atan2", 2, Build::F2(F2::Atan2)),
    one(F1::Sinh), one(F1::Cosh), one(F1::Tanh), one(F1::Exp), one(F1::Ln), one(F1::Sqrt),
    two("sq", 1, Build::Square), two("powi", 2, Build::Powi), two("powf", 2, Build::Powf),
    two("hypot", 2, Build::F2(F2::Hypot)),
];

/// Functions that are rejected because they are not smooth, with what to write instead.
pub const NON_SMOOTH: &[(&str, &str)] = &[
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
    ("floor", PIECEWISE_CONSTANT),
    ("ceil", PIECEWISE_CONSTANT),
    ("round", PIECEWISE_CONSTANT),
    ("trunc", PIECEWISE_CONSTANT),
    ("fract", "it jumps at every integer"),
    ("signum", PIECEWISE_CONSTANT),
    (
        "clamp",
        "write the limits as constraints in `subject_to` instead",
    ),
];

const PIECEWISE_CONSTANT: &str =
    "it is piecewise constant, so its derivative carries no information";

/// Names from other libraries that users reach for, with the DSL's spelling.
pub const ALIASES: &[(&str, &str)] = &[
    ("log", "ln"),
    ("pow", "powi` or `powf"),
    ("square", "sq"),
    ("sqr", "sq"),
    ("arctan", "atan"),
    ("arctan2", "atan2"),
    ("arcsin", "asin"),
    ("arccos", "acos"),
];

/// The smooth function called `name`.
pub fn function(name: &str) -> Option<&'static Function> {
    FUNCTIONS.iter().find(|f| f.name == name)
}

/// What to write instead of the non-smooth function `name`, if it is one.
pub fn non_smooth(name: &str) -> Option<&'static str> {
    NON_SMOOTH.iter().find(|(n, _)| *n == name).map(|(_, h)| *h)
}

/// The DSL's spelling of another library's `name`, if it is one.
pub fn alias(name: &str) -> Option<&'static str> {
    ALIASES.iter().find(|(n, _)| *n == name).map(|(_, to)| *to)
}

impl Build {
    /// The node of the function applied to `args` (for `Powi`, `n` is the exponent).
    pub fn apply(self, g: &mut Graph, args: &[Id], n: i32) -> Id {
        match self {
            Build::F1(f) => g.f1(f, args[0]),
            Build::F2(f) => g.f2(f, args[0], args[1]),
            Build::Square => g.powi(args[0], 2),
            Build::Powi => g.powi(args[0], n),
            Build::Powf => g.powf(args[0], args[1]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every function of the table is distinct, and none is also rejected or an alias.
    #[test]
    fn the_tables_do_not_overlap() {
        for (i, f) in FUNCTIONS.iter().enumerate() {
            assert!(
                FUNCTIONS[..i].iter().all(|g| g.name != f.name),
                "{}",
                f.name
            );
            assert!(non_smooth(f.name).is_none(), "{}", f.name);
            assert!(alias(f.name).is_none(), "{}", f.name);
        }
    }

    /// The table's name of each function of the graph is the `f64` method the code calls.
    #[test]
    fn names_match_the_graph() {
        for f in FUNCTIONS {
            if let Build::F2(g) = f.build {
                assert_eq!(g.name(), f.name);
            }
        }
    }

    #[test]
    fn domains() {
        let d = |n: &str, a: f64| (function(n).expect("known").domain)(a).is_some();
        assert!(d("sqrt", -1.0) && !d("sqrt", 0.0));
        assert!(d("ln", 0.0) && d("ln", -2.0) && !d("ln", 1e-300));
        assert!(d("asin", 1.5) && !d("acos", -1.0));
        assert!(!d("sin", -1e300));
    }
}

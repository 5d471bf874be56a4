//! Unit tests of lowering: names, constants, loops, constraint classification, messages.
use super::*;
use crate::ast::Input;
use crate::ctxt::Ctxt;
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
    let flipped = &m.constraints[3];
    assert_eq!(m.graph.as_const(flipped.lo), Some(2.0));
    assert_eq!(m.graph.as_const(flipped.hi), Some(f64::INFINITY));
    let t = &m.terminal_constraints[0];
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

#[test]
fn lets_are_substituted_at_every_level() {
    let (m, errors) = lower_src(&problem(
        "states [q; 3]; let two = 2.0 * c; for i in 0..3 { let r[i] = q[i] * two; } \
         dynamics { let f = s + r[2]; dot(s) = f * f; for i in 0..3 { let g = r[i] + i; dot(q[i]) = g; } }",
    ));
    assert!(errors.is_empty(), "{errors:?}");
    let (x, u) = ([1.0, 2.0, 3.0, 4.0], [0.5]);
    // f = s + q[2] * 2c = 1 + 4 = 5.
    assert_eq!(eval(&m.graph, m.ode[0], &x, &u, &[]), 25.0);
    for i in 0..3 {
        assert_eq!(
            eval(&m.graph, m.ode[1 + i], &x, &u, &[]),
            x[1 + i] + i as f64
        );
    }
    // The same expressions spelt out: the same values, and no node more with the `let`s.
    let (n, _) = lower_src(&problem(
        "states [q; 3]; dynamics { dot(s) = (s + q[2] * (2.0 * c)) * (s + q[2] * (2.0 * c)); \
         for i in 0..3 { dot(q[i]) = q[i] * (2.0 * c) + i; } }",
    ));
    for i in 0..4 {
        assert_eq!(
            eval(&n.graph, n.ode[i], &x, &u, &[]),
            eval(&m.graph, m.ode[i], &x, &u, &[])
        );
    }
    assert!(
        m.graph.len() <= n.graph.len(),
        "{} > {}",
        m.graph.len(),
        n.graph.len()
    );
}

#[test]
fn let_mistakes_are_reported_at_the_use() {
    for (body, want) in [
        (
            "dynamics { dot(s) = f; let f = c; }",
            "`f` is used before its definition",
        ),
        (
            "dynamics { let f = c; dot(s) = f; } minimize { stage += f; }",
            "`f` is used before its definition",
        ),
        (
            "let g = x; states [x]; dynamics { dot(s) = c; dot(x) = c; }",
            "declared after this `let`",
        ),
        (
            "let s = c; dynamics { dot(s) = c; }",
            "`s` is already a state",
        ),
        (
            "const K = 1.0; let K = c; dynamics { dot(s) = c; }",
            "`K` is already a constant",
        ),
        (
            "let f = c; dynamics { let f = s; dot(s) = f; }",
            "already defined by a `let`",
        ),
        (
            "dynamics { for i in 0..2 { let i = s; } dot(s) = c; }",
            "already a loop variable",
        ),
        (
            "let f = c; dynamics { dot(s) = c; } minimize { terminal += sq(f); }",
            "the terminal cost cannot use `f`, which depends on the control `c`",
        ),
        (
            "let f = s; params [w]; dynamics { dot(s) = c; } subject_to { c <= f + 0.0 * s; c in f..=w; }",
            "a bound cannot depend on `f`, which depends on the state `s`",
        ),
        (
            "for i in 0..2 { let r[i] = s * i; } dynamics { dot(s) = r[2]; }",
            "index 2 is out of range for `r`, a family defined for indices 0..2",
        ),
        (
            "for i in 0..2 { let r[i] = s * i; } dynamics { dot(s) = r; }",
            "index it, as in `r[i]`",
        ),
        (
            "let f = s; dynamics { dot(s) = f[0]; }",
            "not a family; it cannot be indexed",
        ),
        (
            "for i in 0..2 { let r[i] = s * r[1]; } dynamics { dot(s) = c; }",
            "`r[1]` is used before its definition",
        ),
        (
            "for i in 0..2 { let r[i + 1] = s; } dynamics { dot(s) = c; }",
            "variable of an enclosing `for` loop",
        ),
        (
            "for i in 0..2 { let r[i] = s; } for j in 0..2 { let r[j] = c; } dynamics { dot(s) = c; }",
            "already defined by a `let`",
        ),
        (
            "let k = 1.0; states [q; 2]; dynamics { dot(s) = q[k]; dot(q[0]) = c; dot(q[1]) = c; }",
            "is a `let` binding, not a compile-time integer",
        ),
        (
            "for i in 0..2 { dot(s) = c; } dynamics { dot(s) = c; }",
            "only `let` bindings may stand outside the blocks",
        ),
        (
            "let stage = c; dynamics { dot(s) = c; }",
            "keyword of `ocp!`",
        ),
    ] {
        let (_, errors) = lower_src(&problem(body));
        assert!(
            errors.iter().any(|e| e.contains(want)),
            "{body}: {errors:?}"
        );
    }
}

#[test]
fn a_broken_let_adds_no_errors_at_its_uses() {
    let (_, errors) = lower_src(&problem("let f = foo(c); dynamics { dot(s) = f + f; }"));
    assert_eq!(errors.len(), 1, "{errors:?}");
}

#[test]
fn lsq_terms_add_half_their_squares() {
    let (m, errors) = lower_src(&problem(
        "dynamics { dot(s) = c; } minimize { stage += lsq(s - 1.0, 2.0 * c); terminal += lsq(3.0 * s); }",
    ));
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(m.stage.lsq.len(), 2);
    // 0.5 c^2 from the frame's `sq(c)`, then 0.5 ((s - 1)^2 + 4 c^2).
    let (x, u) = ([3.0], [0.5]);
    assert_eq!(
        eval(&m.graph, m.stage_cost, &x, &u, &[]),
        0.25 + 0.5 * (4.0 + 1.0)
    );
    assert_eq!(eval(&m.graph, m.terminal_cost, &x, &u, &[]), 0.5 * 81.0);
    for (body, want) in [
        (
            "dynamics { dot(s) = c; } minimize { stage += 2.0 * lsq(s); }",
            "`lsq(…)` is a whole cost term",
        ),
        (
            "dynamics { dot(s) = c; } minimize { stage += lsq(); }",
            "at least one residual",
        ),
        (
            "dynamics { dot(s) = c; } minimize { terminal += lsq(c); }",
            "the terminal cost cannot use the control `c`",
        ),
    ] {
        let (_, errors) = lower_src(&problem(body));
        assert!(
            errors.iter().any(|e| e.contains(want)),
            "{body}: {errors:?}"
        );
    }
}

#[test]
fn a_family_of_a_block_is_visible_after_its_loop_in_that_block() {
    let (m, errors) = lower_src(&problem(
        "states [q; 2]; dynamics { for i in 0..2 { let w[i] = q[i] * (i + 1); } \
         dot(s) = w[0] + w[1]; for i in 0..2 { dot(q[i]) = w[i] * c; } }",
    ));
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(eval(&m.graph, m.ode[0], &[0.0, 1.0, 2.0], &[1.0], &[]), 5.0);
    let (_, errors) = lower_src(&problem(
        "dynamics { for i in 0..2, j in 0..2 { let d[j] = s * i; } dot(s) = c; }",
    ));
    assert!(
        errors.iter().any(|e| e.contains("`d[0]` is defined twice")),
        "{errors:?}"
    );
    let (_, errors) = lower_src(&problem(
        "dynamics { for i in 0..2 { let w[i] = s; } dot(s) = c; } minimize { stage += w[0]; }",
    ));
    assert!(
        errors
            .iter()
            .any(|e| e.contains("used before its definition")),
        "{errors:?}"
    );
}

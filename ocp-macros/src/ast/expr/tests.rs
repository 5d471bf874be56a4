//! Unit tests of the expression parser: precedence, where expressions end, errors, depth.

use super::*;
use proc_macro2::TokenStream;
use syn::parse::ParseStream;
use syn::parse::Parser;

fn parse_str(src: &str) -> syn::Result<Expr> {
    (|input: ParseStream| {
        let e = parse(input)?;
        // The rest, if any, is left for the statement parser.
        let _ = input.parse::<TokenStream>();
        Ok(e)
    })
    .parse2(src.parse().expect("tokens"))
}

fn text(src: &str) -> String {
    let e = parse_str(src).unwrap_or_else(|err| panic!("{src}: {err}"));
    // Parenthesise every binary node to show the tree.
    let range = e.range();
    let base = *range.start();
    let mut out: Vec<String> = Vec::new();
    for i in range {
        let s = |j: u32| out[(j - base) as usize].clone();
        let t = match &e.node(i).kind {
            Kind::Binary { op, l, r, .. } => format!("({} {} {})", s(*l), op.as_str(), s(*r)),
            Kind::Neg(a) => format!("(-{})", s(*a)),
            _ => e.at(i).text(),
        };
        out.push(t);
    }
    out.pop().expect("root")
}

#[test]
fn precedence_and_associativity_are_rusts() {
    assert_eq!(text("a + b * c - d"), "((a + (b * c)) - d)");
    assert_eq!(text("-a * b"), "((-a) * b)");
    assert_eq!(text("-a.sin()"), "(-a.sin())");
    assert_eq!(text("a - b - c"), "((a - b) - c)");
    assert_eq!(text("a / b / c"), "((a / b) / c)");
    assert_eq!(text("a + b >= c * 2"), "((a + b) >= (c * 2))");
    assert_eq!(text("x[i + 1] * f(a, b + 1)"), "(x[i + 1] * f(a, b + 1))");
    assert_eq!(text("(a + b).powi(2)"), "(a + b).powi(2)");
    assert_eq!(text("0..K"), "0..K");
    assert_eq!(text("(i + 1)..=K"), "(i + 1)..=K");
    assert_eq!(text("-1.0..=1.0"), "-1.0..=1.0");
    assert_eq!(text("..=w"), "..=w");
    assert_eq!(text("f()"), "f()");
    assert_eq!(text("f(a,)"), "f(a)");
}

#[test]
fn expressions_stop_where_a_statement_goes_on() {
    for (src, root) in [
        ("a + b; c", "a + b"),
        ("stage += a", "stage"),
        ("dot(x) = a", "dot(x)"),
        ("x in 0.0..=1.0", "x"),
        ("0..K { }", "0..K"),
        ("a, soft(l1 = 1.0)", "a"),
    ] {
        assert_eq!(parse_str(src).expect("parses").text(), root, "{src}");
    }
}

#[test]
fn mistakes_are_errors_not_panics() {
    for (src, want) in [
        ("a + ", "expected an expression"),
        ("a >= b >= c", "cannot be chained"),
        ("!a", "only unary `-`"),
        ("a.b", "expected a method call"),
        ("(a)[0]", "only declared families can be indexed"),
        ("f(a b)", "expected `,` or `)`"),
        ("a 2", "expected an operator"),
        ("x.powi::<2>()", "type arguments are not supported"),
        ("()", "expected an expression"),
    ] {
        let err = parse_str(src)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(err.contains(want), "{src}: {err}");
    }
}

/// Deep and long input is parsed without recursion, here on a thread with a small stack
/// (a compiler thread has megabytes; syn's token buffer recurses once per group level).
#[test]
fn deep_and_long_input_needs_no_stack() {
    let deep = 2_000;
    let cases = [
        format!("{}x{}", "(".repeat(deep), ")".repeat(deep)),
        format!("{}x{}", "sin(".repeat(deep), ")".repeat(deep)),
        format!("{}x", "- ".repeat(deep)),
        (0..100_000)
            .map(|i| format!("{i} * x"))
            .collect::<Vec<_>>()
            .join(" + "),
        format!("x{}", ".sin()".repeat(deep)),
    ];
    for src in cases {
        let ok = std::thread::Builder::new()
            .stack_size(1 << 20)
            .spawn(move || {
                let tokens: TokenStream = src.parse().expect("tokens");
                let e = (|input: ParseStream| parse(input)).parse2(tokens);
                e.expect("parses").range().count()
            })
            .expect("thread")
            .join();
        assert!(ok.is_ok_and(|n| n > 1000));
    }
}

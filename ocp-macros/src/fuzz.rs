//! Property tests of the whole pipeline: whatever tokens it is given, `expand` never panics and
//! returns items (the problem's, or `compile_error!` invocations beside stubs); for the same input
//! it returns byte-identical output.

use crate::expand::expand;
use proc_macro2::{Delimiter, Group, Ident, Literal, Punct, Spacing, Span, TokenStream, TokenTree};
use proptest::prelude::*;

/// Valid programs, the seeds of the mutations. Together they use every section and feature.
const PROGRAMS: &[&str] = &[
    r#"
    /// Differential-drive robot driven to a reference pose.
    pub problem Unicycle {
        const RC = 0.25;
        states   [px, py, theta];
        controls [v, omega];
        params   [xr, yr, thr];
        horizon  30;
        dt       0.3;
        integrator rk4;
        dynamics {
            dot(px)    = v * cos(theta);
            dot(py)    = v * theta.sin();
            dot(theta) = omega;
        }
        minimize {
            stage    += 0.5 * sq(px - xr) + 2.0 * sq(py - yr) + 0.5 * sq(theta - thr)
                      + 20.0 * sq(v) + 60.0 * sq(omega);
            terminal += 0.25 * sq(px - xr) + 1.0 * sq(py - yr) + 0.25 * sq(theta - thr);
        }
        subject_to {
            v in -0.25..=0.6;
            omega in -0.7..=0.7;
            px in 0.0..=8.0;
            sq(px - 3.0) / sq(1.5) + sq(py - 1.5) / sq(0.5) >= 1.0;
        }
    }
    "#,
    r#"
    problem Chain {
        const K = 3;
        const RC = 0.25;
        states [x, y; K];
        controls [f; K];
        params [w];
        horizon 4;
        dt 0.1;
        integrator euler(steps = 2);
        dynamics {
            for i in 0..K - 1 {
                dot(x[i]) = y[i] + 0.1 * (x[i + 1] - x[i]);
            }
            dot(x[K - 1]) = y[K - 1];
            for i in 0..K { dot(y[i]) = f[i] - w * y[i].tanh(); }
        }
        minimize {
            for i in 0..K { stage += sq(x[i]) + powi(f[i], 2); }
            terminal += hypot(x[0], y[0]) + atan2(y[1], 2.0) + exp(0.1 * x[2]).ln();
        }
        subject_to {
            for i in 0..K, j in (i + 1)..K {
                sq(x[i] - x[j]) >= sq(2.0 * RC);
            }
            for i in 0..K { f[i] in -w..=w; }
            x[0] * f[0] <= 1.0;
        }
        terminal_constraints {
            x[0] == 0.0;
            y[1] >= -1.0;
        }
    }
    "#,
    r#"
    pub(crate) problem Funcs {
        states [a];
        states [b, c];
        controls [u];
        controls [w];
        horizon 2;
        dt 0.5;
        integrator rk4(steps = 3);
        dynamics {
            dot(a) = sin(a) + cos(b) + tan(0.1 * c) + asin(0.1 * u) + acos(0.1 * w);
            dot(b) = a.atan() + a.atan2(b) + b.sinh() + c.cosh() + u.tanh();
            dot(c) = sqrt(1.0 + sq(a)) + (2.0 + b).ln() + c.exp() + a.powi(3) + (1.0 + sq(b)).powf(0.5) + hypot(a, c);
        }
        minimize { stage += sq(a) + sq(u) + sq(w); }
    }
    "#,
    r#"
    /// A stiff relaxation in minimum time under Radau IIA steps, with the exact Hessian.
    problem Stiff {
        states [y, z];
        controls [u];
        time free in 0.5..=10.0;
        horizon 4;
        integrator radau(stages = 3, steps = 2);
        hessian exact;
        dynamics {
            dot(y) = -1000.0 * (y - cos(z));
            dot(z) = u;
        }
        minimize { stage += sq(y - 0.5) + sq(u); terminal += T; }
        subject_to { u in -1.0..=1.0; }
    }
    problem Mid {
        states [q];
        controls [v];
        horizon 3;
        dt 0.1;
        integrator gauss(stages = 2);
        dynamics { dot(q) = v - sq(q); }
        minimize { stage += sq(q) + sq(v); }
    }
    "#,
];

/// A token tree flattened into a sequence, so that mutations can break the nesting too.
#[derive(Clone, Debug)]
enum Tok {
    Leaf(TokenTree),
    Open(Delimiter),
    Close(Delimiter),
}

fn flatten(ts: TokenStream, out: &mut Vec<Tok>) {
    for tt in ts {
        match tt {
            TokenTree::Group(g) => {
                out.push(Tok::Open(g.delimiter()));
                flatten(g.stream(), out);
                out.push(Tok::Close(g.delimiter()));
            }
            leaf => out.push(Tok::Leaf(leaf)),
        }
    }
}

/// Rebuilds a token stream; a close that does not match the innermost open is dropped, an open
/// without its close is closed at the end.
fn rebuild(toks: &[Tok]) -> TokenStream {
    let mut stack: Vec<(Delimiter, Vec<TokenTree>)> = vec![(Delimiter::None, Vec::new())];
    for t in toks {
        match t {
            Tok::Leaf(tt) => stack.last_mut().expect("root").1.push(tt.clone()),
            Tok::Open(d) => stack.push((*d, Vec::new())),
            Tok::Close(d) => {
                if stack.len() > 1 && stack.last().is_some_and(|(open, _)| open == d) {
                    let (d, inner) = stack.pop().expect("group");
                    let g = Group::new(d, inner.into_iter().collect());
                    stack.last_mut().expect("root").1.push(TokenTree::Group(g));
                }
            }
        }
    }
    while stack.len() > 1 {
        let (d, inner) = stack.pop().expect("group");
        let g = Group::new(d, inner.into_iter().collect());
        stack.last_mut().expect("root").1.push(TokenTree::Group(g));
    }
    stack.pop().expect("root").1.into_iter().collect()
}

/// Words worth inserting: the DSL's keywords, declared names, functions and Rust keywords.
const WORDS: &[&str] = &[
    "problem",
    "states",
    "controls",
    "params",
    "horizon",
    "dt",
    "integrator",
    "steps",
    "stages",
    "rk4",
    "euler",
    "gauss",
    "radau",
    "dynamics",
    "minimize",
    "subject_to",
    "terminal_constraints",
    "stage",
    "terminal",
    "dot",
    "for",
    "in",
    "const",
    "pub",
    "crate",
    "self",
    "super",
    "K",
    "i",
    "j",
    "px",
    "py",
    "theta",
    "v",
    "omega",
    "xr",
    "x",
    "y",
    "f",
    "w",
    "a",
    "b",
    "u",
    "sin",
    "cos",
    "sq",
    "powi",
    "powf",
    "atan2",
    "hypot",
    "abs",
    "min",
    "max",
    "ln",
    "exp",
    "sqrt",
    "foo",
    "_",
    "r#type",
    "fn",
    "let",
    "as",
    "match",
    "doc",
];

const PUNCTS: &[&str] = &[
    "+", "-", "*", "/", "%", "=", "==", ">=", "<=", ">", "<", "+=", "-=", "..", "..=", ",", ";",
    ":", "::", ".", "!", "&", "|", "^", "#", "?", "@", "'", "$", "~",
];

/// One random token: a leaf, or a delimiter that may open or close a group.
#[derive(Clone, Debug)]
enum Gen {
    Word(usize),
    Fresh(String),
    Int(u64),
    Float(f64),
    Str,
    Punct(usize),
    Open(u8),
    Close(u8),
}

fn delimiter(d: u8) -> Delimiter {
    match d % 3 {
        0 => Delimiter::Brace,
        1 => Delimiter::Parenthesis,
        _ => Delimiter::Bracket,
    }
}

fn gen_tokens(g: &Gen) -> Vec<Tok> {
    let span = Span::call_site();
    let leaf = |tt: TokenTree| vec![Tok::Leaf(tt)];
    match g {
        Gen::Word(i) => {
            let w = WORDS[i % WORDS.len()];
            let ident = match w.strip_prefix("r#") {
                Some(raw) => Ident::new_raw(raw, span),
                None => Ident::new(w, span),
            };
            leaf(TokenTree::Ident(ident))
        }
        Gen::Fresh(s) => leaf(TokenTree::Ident(Ident::new(s, span))),
        Gen::Int(v) => leaf(TokenTree::Literal(Literal::u64_unsuffixed(*v))),
        Gen::Float(v) => leaf(TokenTree::Literal(Literal::f64_unsuffixed(*v))),
        Gen::Str => leaf(TokenTree::Literal(Literal::string("text"))),
        Gen::Punct(i) => {
            let p = PUNCTS[i % PUNCTS.len()];
            let chars: Vec<char> = p.chars().collect();
            chars
                .iter()
                .enumerate()
                .map(|(k, &c)| {
                    let spacing = if k + 1 < chars.len() {
                        Spacing::Joint
                    } else {
                        Spacing::Alone
                    };
                    Tok::Leaf(TokenTree::Punct(Punct::new(c, spacing)))
                })
                .collect()
        }
        Gen::Open(d) => vec![Tok::Open(delimiter(*d))],
        Gen::Close(d) => vec![Tok::Close(delimiter(*d))],
    }
}

fn gen_strategy() -> impl Strategy<Value = Gen> {
    prop_oneof![
        4 => (0..WORDS.len()).prop_map(Gen::Word),
        1 => "[a-z][a-z0-9_]{0,6}".prop_map(Gen::Fresh),
        2 => prop_oneof![
            Just(0u64),
            Just(1),
            Just(3),
            Just(100_001),
            Just(u64::from(u32::MAX)),
            Just(i64::MAX as u64),
            Just(u64::MAX),
            any::<u64>()
        ]
        .prop_map(Gen::Int),
        1 => prop_oneof![Just(0.0), Just(0.5), Just(-1.5), Just(1e300), any::<f64>()]
            .prop_filter("finite", |v| v.is_finite())
            .prop_map(|v| Gen::Float(v.abs())),
        1 => Just(Gen::Str),
        3 => (0..PUNCTS.len()).prop_map(Gen::Punct),
        1 => any::<u8>().prop_map(Gen::Open),
        1 => any::<u8>().prop_map(Gen::Close),
    ]
}

/// One edit of a flattened program; positions are taken modulo its length.
#[derive(Clone, Debug)]
enum Mutation {
    Delete(usize),
    Duplicate(usize),
    Swap(usize, usize),
    Insert(usize, Gen),
    Replace(usize, Gen),
    /// Deletes a run of tokens.
    Cut(usize, usize),
}

fn mutation_strategy() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => any::<usize>().prop_map(Mutation::Delete),
        2 => any::<usize>().prop_map(Mutation::Duplicate),
        2 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::Swap(a, b)),
        3 => (any::<usize>(), gen_strategy()).prop_map(|(a, g)| Mutation::Insert(a, g)),
        3 => (any::<usize>(), gen_strategy()).prop_map(|(a, g)| Mutation::Replace(a, g)),
        1 => (any::<usize>(), 1..12usize).prop_map(|(a, n)| Mutation::Cut(a, n)),
    ]
}

fn apply(toks: &mut Vec<Tok>, m: &Mutation) {
    if toks.is_empty() {
        if let Mutation::Insert(_, g) | Mutation::Replace(_, g) = m {
            toks.extend(gen_tokens(g));
        }
        return;
    }
    let n = toks.len();
    match m {
        Mutation::Delete(i) => {
            toks.remove(i % n);
        }
        Mutation::Duplicate(i) => {
            let t = toks[i % n].clone();
            toks.insert(i % n, t);
        }
        Mutation::Swap(i, j) => toks.swap(i % n, j % n),
        Mutation::Insert(i, g) => {
            let at = i % (n + 1);
            toks.splice(at..at, gen_tokens(g));
        }
        Mutation::Replace(i, g) => {
            let at = i % n;
            toks.splice(at..=at, gen_tokens(g));
        }
        Mutation::Cut(i, len) => {
            let at = i % n;
            toks.drain(at..(at + len).min(n));
        }
    }
}

fn program(i: usize) -> TokenStream {
    PROGRAMS[i].parse().expect("the seed programs tokenize")
}

/// The property every expansion must have: it is a sequence of items, and it either reports an
/// error or defines the problem's items.
fn check_output(out: &TokenStream) -> Result<(), TestCaseError> {
    let file = syn::parse2::<syn::File>(out.clone());
    prop_assert!(
        file.is_ok(),
        "the expansion is not a sequence of items: {out}"
    );
    let text = out.to_string();
    let has_error = text.contains("compile_error");
    prop_assert!(
        has_error || text.contains("impl :: ocp_runtime :: Problem"),
        "the expansion neither reports an error nor implements `Problem`: {text}"
    );
    Ok(())
}

#[test]
fn seed_programs_expand_without_errors() {
    for i in 0..PROGRAMS.len() {
        let out = expand(program(i));
        let text = out.to_string();
        assert!(
            !text.contains("compile_error"),
            "seed program {i} has errors: {text}"
        );
        assert!(
            syn::parse2::<syn::File>(out).is_ok(),
            "seed program {i} does not expand to items"
        );
    }
}

#[test]
fn expansion_is_deterministic() {
    for i in 0..PROGRAMS.len() {
        let first = expand(program(i)).to_string();
        for _ in 0..3 {
            assert_eq!(expand(program(i)).to_string(), first, "seed program {i}");
        }
    }
}

#[test]
fn errors_are_deterministic() {
    let broken = "problem P { states [x, x]; controls [u]; horizon 0; dt -1.0; integrator rk5; \
                  dynamics { dot(x) = foo(u) + abs(y); } minimize { terminal += u; } \
                  subject_to { x > 1.0; u in 0.0..1.0; } }";
    let first = expand(broken.parse().expect("tokens")).to_string();
    assert!(first.contains("compile_error"));
    for _ in 0..3 {
        assert_eq!(expand(broken.parse().expect("tokens")).to_string(), first);
    }
}

#[test]
fn empty_and_trivial_inputs_report_errors() {
    for src in [
        "",
        ";",
        "problem",
        "problem P",
        "problem P {}",
        "pub problem P { states [] ; }",
    ] {
        let out = expand(src.parse().expect("tokens"));
        assert!(
            out.to_string().contains("compile_error"),
            "{src:?} gave {out}"
        );
        assert!(syn::parse2::<syn::File>(out).is_ok(), "{src:?}");
    }
}

/// Inputs that overflowed, or unrolled without end, before they were checked.
#[test]
fn extreme_numbers_are_errors_not_panics() {
    let cases = [
        "for i in 0..=9223372036854775807 { dot(s) = c; }",
        "for i in -9223372036854775807..9223372036854775807 { dot(s) = c; }",
        "for i in 0..100000, j in 0..100000 { dot(s) = c; }",
        "dot(s) = c * powi(s, -(0 - 9223372036854775807 - 1));",
        "dot(s) = powi(c, -2147483648);",
        "dot(s) = c * 1e999;",
        "dot(s) = c * s[-(0 - 9223372036854775807 - 1)];",
    ];
    for body in cases {
        let src = format!(
            "problem P {{ states [s]; controls [c]; horizon 2; dt 1.0; dynamics {{ {body} }} minimize {{ stage += sq(c); }} }}"
        );
        let out = expand(src.parse().expect("tokens"));
        assert!(out.to_string().contains("compile_error"), "{body}: {out}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_programs_never_panic(
        which in 0..PROGRAMS.len(),
        mutations in prop::collection::vec(mutation_strategy(), 1..6),
    ) {
        let mut toks = Vec::new();
        flatten(program(which), &mut toks);
        for m in &mutations {
            apply(&mut toks, m);
        }
        let input = rebuild(&toks);
        let out = expand(input.clone());
        check_output(&out)?;
        prop_assert_eq!(expand(input).to_string(), out.to_string(), "not deterministic");
    }

    #[test]
    fn random_token_streams_never_panic(gens in prop::collection::vec(gen_strategy(), 0..40)) {
        let toks: Vec<Tok> = gens.iter().flat_map(gen_tokens).collect();
        let out = expand(rebuild(&toks));
        check_output(&out)?;
    }

    #[test]
    fn random_bodies_in_a_valid_frame_never_panic(
        section in 0..4usize,
        gens in prop::collection::vec(gen_strategy(), 0..30),
    ) {
        // Random statements inside an otherwise valid problem reach the later passes.
        let toks: Vec<Tok> = gens.iter().flat_map(gen_tokens).collect();
        let body = rebuild(&toks);
        let sections = ["dynamics", "minimize", "subject_to", "terminal_constraints"];
        let mut items: TokenStream = "const K = 2; states [x, y; K]; controls [u]; params [q]; horizon 3; \
             dt 0.5; dynamics { for i in 0..K { dot(x[i]) = y[i]; dot(y[i]) = u; } } \
             minimize { stage += sq(u); }"
            .parse()
            .expect("tokens");
        items.extend([
            TokenTree::Ident(Ident::new(sections[section], Span::call_site())),
            TokenTree::Group(Group::new(Delimiter::Brace, body)),
        ]);
        let mut src: TokenStream = "problem P".parse().expect("tokens");
        src.extend([TokenTree::Group(Group::new(Delimiter::Brace, items))]);
        let out = expand(src);
        check_output(&out)?;
    }
}

//! Every keyword of the DSL, in one table: the section keywords, which open the items of a
//! problem and are matched by the parser's dispatch (`ast::Item::parse`), and the words that
//! have a meaning inside a section.

syn::custom_keyword!(states);
syn::custom_keyword!(controls);
syn::custom_keyword!(params);
syn::custom_keyword!(horizon);
syn::custom_keyword!(dt);
syn::custom_keyword!(integrator);
syn::custom_keyword!(hessian);
syn::custom_keyword!(dynamics);
syn::custom_keyword!(minimize);
syn::custom_keyword!(subject_to);
syn::custom_keyword!(terminal_constraints);
syn::custom_keyword!(problem);
syn::custom_keyword!(ocp);
syn::custom_keyword!(soft);
syn::custom_keyword!(between);
syn::custom_keyword!(discrete);
syn::custom_keyword!(globals);
syn::custom_keyword!(time);
syn::custom_keyword!(free);
syn::custom_keyword!(initial_constraints);

/// Names with a meaning inside a section, which no variable may take.
pub const RESERVED: &[&str] = &["dot", "stage", "terminal"];

/// The section keywords, for messages: "`const`, `states`, … or `terminal_constraints`".
pub fn sections() -> String {
    let quoted: Vec<String> = SECTIONS.iter().map(|(_, s, _)| format!("`{s}`")).collect();
    let (last, rest) = quoted.split_last().expect("there are sections");
    format!("{} or {last}", rest.join(", "))
}

/// The items a problem is made of, one per section keyword.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Section {
    Const,
    States,
    Controls,
    Params,
    Globals,
    Horizon,
    Time,
    Dt,
    Integrator,
    Hessian,
    Dynamics,
    Minimize,
    SubjectTo,
    InitialConstraints,
    TerminalConstraints,
}

type Peek = fn(syn::parse::ParseStream) -> bool;

/// Each section with its keyword and how to recognise it.
pub const SECTIONS: &[(Section, &str, Peek)] = &[
    (Section::Const, "const", |i| i.peek(syn::Token![const])),
    (Section::States, "states", |i| i.peek(states)),
    (Section::Controls, "controls", |i| i.peek(controls)),
    (Section::Params, "params", |i| i.peek(params)),
    (Section::Globals, "globals", |i| i.peek(globals)),
    (Section::Horizon, "horizon", |i| i.peek(horizon)),
    (Section::Time, "time", |i| i.peek(time)),
    (Section::Dt, "dt", |i| i.peek(dt)),
    (Section::Integrator, "integrator", |i| i.peek(integrator)),
    (Section::Hessian, "hessian", |i| i.peek(hessian)),
    (Section::Dynamics, "dynamics", |i| i.peek(dynamics)),
    (Section::Minimize, "minimize", |i| i.peek(minimize)),
    (Section::SubjectTo, "subject_to", |i| i.peek(subject_to)),
    (Section::InitialConstraints, "initial_constraints", |i| {
        i.peek(initial_constraints)
    }),
    (Section::TerminalConstraints, "terminal_constraints", |i| {
        i.peek(terminal_constraints)
    }),
];

//! Every keyword of the DSL, in one table.

syn::custom_keyword!(problem);
syn::custom_keyword!(states);
syn::custom_keyword!(controls);
syn::custom_keyword!(params);
syn::custom_keyword!(horizon);
syn::custom_keyword!(dt);
syn::custom_keyword!(integrator);
syn::custom_keyword!(steps);
syn::custom_keyword!(dynamics);
syn::custom_keyword!(minimize);
syn::custom_keyword!(subject_to);
syn::custom_keyword!(terminal_constraints);

/// The section keywords, for suggestions.
pub const SECTION_NAMES: &[&str] = &[
    "const",
    "states",
    "controls",
    "params",
    "horizon",
    "dt",
    "integrator",
    "hessian",
    "dynamics",
    "minimize",
    "subject_to",
    "terminal_constraints",
];

/// The section keywords, for messages.
pub const SECTIONS: &str = "`const`, `states`, `controls`, `params`, `horizon`, `dt`, `integrator`, `hessian`, `dynamics`, `minimize`, `subject_to` or `terminal_constraints`";

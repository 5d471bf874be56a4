//! The pipeline, in one screen: parse -> lower (names, loops, constants) -> check ->
//! discretize -> differentiate -> emit. Errors from every stage are collected and reported together; a problem
//! with errors still expands to stub items, so the user sees the macro's errors and no others.

use crate::ast::Input;
use crate::ctxt::Ctxt;
use crate::{between, check, differentiate, discretize, emit, lower};
use proc_macro2::TokenStream;
use syn::parse::Parser;

/// Expands the body of one `ocp! { … }` invocation.
pub fn expand(input: TokenStream) -> TokenStream {
    let cx = Ctxt::new();
    let mut parsed = None;
    let status = (|stream: syn::parse::ParseStream| {
        parsed = Some(Input::parse(stream, &cx)?);
        Ok(())
    })
    .parse2(input);
    // `parse2` also fails when a nested group was left half-read, which happens only after an
    // error that the parser has recorded and recovered from: the parsed input is then kept, so
    // that its problems still expand (to stubs) and every error is reported once.
    let input = match (parsed, status) {
        (Some(input), Ok(())) => input,
        (Some(input), Err(err)) => {
            if cx.count() == 0 {
                cx.push(err);
            }
            input
        }
        (None, status) => {
            if let Err(err) = status {
                cx.push(err);
            }
            return cx
                .check()
                .err()
                .map(|e| e.to_compile_error())
                .unwrap_or_default();
        }
    };
    let mut out = TokenStream::new();
    let mut names: Vec<String> = Vec::new();
    for def in &input.problems {
        let name = def.name.to_string();
        if names.contains(&name) {
            cx.error(
                &def.name,
                format!("problem `{name}` is declared twice in this `ocp!`"),
            );
            continue;
        }
        names.push(name);
        let before = cx.count();
        let mut model = lower::lower(def, &cx);
        if cx.count() == before {
            check::check(&model, &cx);
        }
        if cx.count() > before {
            out.extend(emit::emit(&model, None));
            continue;
        }
        model.merge_initial();
        between::expand(&mut model);
        let nu_np = (model.controls.len(), model.params.len());
        let f = discretize::discretize(
            &mut model.graph,
            &model.ode,
            nu_np,
            model.method,
            model.steps,
            model.interval,
        );
        let derived = differentiate::differentiate(&mut model, f);
        out.extend(emit::emit(&model, Some(&derived)));
    }
    if let Err(err) = cx.check() {
        out.extend(err.to_compile_error());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::expand;

    fn expand_str(src: &str) -> String {
        expand(src.parse().expect("tokens")).to_string()
    }

    fn frame(body: &str) -> String {
        format!(
            "problem P {{ states [s]; controls [c]; horizon 2; dt 1.0; {body} \
             dynamics {{ dot(s) = c; }} minimize {{ stage += sq(c); }} }}"
        )
    }

    /// An error inside a bracket or parenthesis leaves the group half-read; the problem must
    /// still expand to stubs, with the one error and no "unexpected token" after it.
    #[test]
    fn errors_in_nested_groups_keep_the_stubs() {
        for body in [
            "states [q r];",
            "params [a b c];",
            "integrator rk4(steps = 2 3);",
            "const K = (1 2);",
        ] {
            let out = expand_str(&frame(body));
            assert_eq!(out.matches("compile_error").count(), 1, "{body}: {out}");
            assert!(!out.contains("unexpected token"), "{body}: {out}");
            assert!(out.contains("struct P"), "{body}: no stubs in {out}");
        }
    }

    #[test]
    fn a_problem_declared_twice_is_one_error_and_one_set_of_items() {
        let one = frame("");
        let out = expand_str(&format!("{one} {one}"));
        assert_eq!(out.matches("compile_error").count(), 1, "{out}");
        assert!(out.contains("declared twice"), "{out}");
        assert_eq!(out.matches("struct P ;").count(), 1, "{out}");
    }

    /// A value that is a structural zero (here `F(s) = s + 1 * (-s)`) is still written, so a
    /// reused buffer never keeps a stale entry; a zero derivative is not written.
    #[test]
    fn structurally_zero_values_are_written_and_zero_derivatives_are_not() {
        let out = expand_str(
            "problem P { states [s]; controls [c]; horizon 2; dt 1.0; integrator euler; \
             dynamics { dot(s) = -s; } minimize { stage += sq(c); } subject_to { c in -1.0..=1.0; } }",
        );
        let sens = &out[out.find("fn dynamics_sens").expect("dynamics_sens")..];
        let sens = &sens[..sens.find("fn stage_cost").expect("next fn")];
        assert!(sens.contains("next [0usize] = 0f64"), "{sens}");
        assert!(!sens.contains("A [(0usize , 0usize)]"), "{sens}");
        assert!(!sens.contains("B [(0usize , 0usize)]"), "{sens}");
    }

    #[test]
    fn raw_identifiers_are_valid_names() {
        let out = expand_str(
            "problem r#match { states [r#in]; controls [r#fn]; horizon 2; dt 1.0; \
             dynamics { dot(r#in) = r#fn; } minimize { stage += sq(r#fn); } }",
        );
        assert!(!out.contains("compile_error"), "{out}");
        assert!(out.contains("struct r#match"), "{out}");
    }

    #[test]
    fn a_valid_problem_has_no_errors() {
        let out = expand_str(&frame(""));
        assert!(!out.contains("compile_error"), "{out}");
        assert!(out.contains(":: ocp_runtime :: Problem <"), "{out}");
    }

    #[test]
    fn every_error_of_an_invocation_is_reported() {
        let out = expand_str(
            "problem P { states [s, s]; controls [c]; horizon 2; dt 1.0; \
             dynamics { dot(s) = foo(c); } minimize { terminal += c; } subject_to { s > 0.0; } }",
        );
        assert_eq!(out.matches("compile_error").count(), 4, "{out}");
    }

    /// Deep and long input expands, on a thread with less stack than a compiler thread has.
    #[test]
    fn deep_and_long_models_expand() {
        let parens = format!("{}v{}", "(".repeat(1000), ")".repeat(1000));
        let sins = format!("{}p{}", "sin(".repeat(1000), ")".repeat(1000));
        let sum: Vec<String> = (1..=4000).map(|i| format!("{i} * p")).collect();
        let src = format!(
            "problem Deep {{ states [p, v]; controls [f]; horizon 5; dt 0.1; \
             dynamics {{ dot(p) = {parens}; dot(v) = f + {sins}; }} \
             minimize {{ stage += {}; }} }}",
            sum.join(" + ")
        );
        let out = std::thread::Builder::new()
            .stack_size(4 << 20)
            .spawn(move || expand_str(&src))
            .expect("thread")
            .join()
            .expect("no stack overflow");
        assert!(
            !out.contains("compile_error"),
            "{}",
            &out[..out.len().min(2000)]
        );
    }

    /// Ten times the loop terms take well under a hundred times as long to expand.
    #[test]
    fn long_loops_expand_in_linear_time() {
        let src = |k: usize| {
            format!(
                "problem Long {{ const K = {k}; states [a, b]; controls [u]; horizon 5; dt 0.1; \
                 dynamics {{ dot(a) = b; dot(b) = u; }} \
                 minimize {{ for i in 0..K {{ stage += 0.001 * sq(a - i * 0.001) * b; }} }} }}"
            )
        };
        let time = |k: usize| {
            let s = src(k);
            let t = std::time::Instant::now();
            let out = expand_str(&s);
            assert!(!out.contains("compile_error"), "{k}");
            t.elapsed().as_secs_f64()
        };
        let small = time(5_000);
        let large = time(50_000);
        eprintln!("expansion of 5k terms: {small:.2} s, of 50k terms: {large:.2} s");
        // Ten times the terms: well under a hundred times the time.
        assert!(large < 30.0 * small.max(0.01), "{small} s, {large} s");
    }

    /// A body longer than one chunk is cut into nested functions of at most `CHUNK`
    /// assignments each, which pass on through `w` what later chunks and the outputs read; a
    /// short body stays one function.
    #[test]
    fn long_bodies_are_cut_into_chunks_of_bounded_size() {
        use crate::emit::CHUNK;
        let out = expand_str(
            "problem P { const K = 1500; states [a, b]; controls [u]; horizon 2; dt 0.1; \
             dynamics { dot(a) = b; dot(b) = u; } \
             minimize { for i in 0..K { stage += 0.001 * sq(a - i * 0.001) * b; } stage += sq(u); } }",
        );
        let f = |name: &str| {
            let body = &out[out.find(&format!("fn {name} (")).expect(name)..];
            body[..body[1..].find("# [inline]").map_or(body.len(), |e| e + 1)].to_string()
        };
        let cost = f("stage_cost");
        let chunks = cost.matches("# [inline (never)] fn chunk").count();
        assert!(chunks >= 3, "{chunks} chunks");
        for part in cost.split("fn chunk").skip(1) {
            let part = &part[..part.find("chunk").unwrap_or(part.len())];
            let assignments = part.matches("; t").count();
            assert!(
                assignments <= CHUNK + 1,
                "{assignments} assignments in a chunk"
            );
        }
        assert!(cost.contains("let mut w = [0.0 ;"), "{cost}");
        // The dynamics are short: one function, no `w`.
        let dynamics = f("dynamics");
        assert!(!dynamics.contains("fn chunk"), "{dynamics}");
        assert!(!dynamics.contains("w ["), "{dynamics}");
    }

    /// The expansion of one small model, formatted by rustfmt, is `tests/golden/cart.rs`:
    /// a change of the generated code shows as a diff. `OCP_BLESS=1 cargo test -p ocp-macros
    /// golden` rewrites the file after a deliberate change.
    #[test]
    fn golden_expansion() {
        let src = "
            /// A cart pushed to the origin.
            pub problem Cart {
                const W = 0.1;
                states [p, v];
                controls [f];
                params [target];
                horizon 10;
                dt 0.1;
                integrator euler;
                dynamics {
                    dot(p) = v;
                    dot(v) = f - W * v;
                }
                minimize {
                    stage += sq(p - target) + W * sq(f);
                    terminal += 10.0 * sq(p - target) + sq(v);
                }
                subject_to {
                    f in -1.0..=1.0;
                    p * v <= 2.0;
                }
                terminal_constraints {
                    v == 0.0;
                }
            }";
        let out = expand_str(src);
        let mut fmt = std::process::Command::new("rustfmt")
            .args(["--edition", "2024", "--emit", "stdout"])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .expect("rustfmt (the toolchain's) is on PATH");
        use std::io::Write;
        fmt.stdin
            .take()
            .expect("stdin")
            .write_all(out.as_bytes())
            .expect("write");
        let done = fmt.wait_with_output().expect("rustfmt runs");
        assert!(done.status.success(), "rustfmt failed on {out}");
        let got = String::from_utf8(done.stdout).expect("utf-8");
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/cart.rs");
        if std::env::var_os("OCP_BLESS").is_some() {
            std::fs::write(path, &got).expect("write the golden file");
            return;
        }
        let want = std::fs::read_to_string(path).unwrap_or_default();
        if got != want {
            let line = got
                .lines()
                .zip(want.lines())
                .position(|(a, b)| a != b)
                .unwrap_or(got.lines().count().min(want.lines().count()));
            panic!(
                "the expansion differs from {path} from line {}; rerun with OCP_BLESS=1 if the change is intended\n--- got:\n{}",
                line + 1,
                got.lines()
                    .skip(line)
                    .take(10)
                    .collect::<Vec<_>>()
                    .join("\n")
            );
        }
    }

    /// With `#[ocp(crate = …)]` the expansion names the runtime only by that path; a relative
    /// path gets the `super::` of the modules the items sit in.
    #[test]
    fn the_runtime_path_is_the_one_given() {
        for (attr, want) in [
            ("#[ocp(crate = ::facade::rt)]", ":: facade :: rt :: Solver"),
            (
                "#[ocp(crate = \"self::facade::rt\")]",
                "super :: super :: facade :: rt :: Problem",
            ),
            (
                "#[ocp(crate = super::rt)]",
                "super :: super :: super :: rt :: Problem",
            ),
        ] {
            let out = expand_str(&format!("{attr} {}", frame("")));
            assert!(!out.contains("ocp_runtime"), "{attr}: {out}");
            assert!(out.contains(want), "{attr}: {out}");
        }
        let out = expand_str(&format!("#[ocp(crate = 1)] {}", frame("")));
        assert_eq!(out.matches("compile_error").count(), 1, "{out}");
    }

    /// The inherent functions' names, which the problem's constants cannot take, are those of
    /// the signature list.
    #[test]
    fn constants_named_like_generated_items_stay_internal() {
        let out = expand_str(&frame("const N = 3; const solver = 1.0; const W = 2.0;"));
        assert!(!out.contains("compile_error"), "{out}");
        assert_eq!(out.matches("pub const N :").count(), 1, "{out}");
        assert!(out.contains("pub const W :"), "{out}");
        assert!(!out.contains("pub const solver"), "{out}");
    }

    /// Loops nested too deep are one spanned error.
    #[test]
    fn deeply_nested_loops_are_an_error() {
        let open: String = (0..200).map(|i| format!("for i{i} in 0..1 {{ ")).collect();
        let body = format!("{open} stage += sq(c); {}", "}".repeat(200));
        let out = expand_str(&frame("").replace("stage += sq(c);", &body));
        assert_eq!(out.matches("compile_error").count(), 1, "{out}");
        assert!(out.contains("nest more than"), "{out}");
    }
}

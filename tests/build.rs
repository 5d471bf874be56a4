//! Writes the random models of the property suite (`suite/random_models.rs`): well-formed `ocp!`
//! problems drawn from a fixed seed (`OCP_RANDOM_SEED` overrides it), with random expressions
//! over states, controls and params, `sqrt`, `hypot` and `powf` near 0, and long sums.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::fmt::Write;

/// How many models, and the seed they are drawn from by default.
const MODELS: usize = 6;
const SEED: u64 = 2026;

/// Names of one model's variables.
struct Vars {
    x: Vec<String>,
    u: Vec<String>,
    p: Vec<String>,
}

/// A random smooth expression of depth at most `depth` over `vars`; controls only if `controls`.
fn expr(rng: &mut StdRng, v: &Vars, depth: u32, controls: bool) -> String {
    let leaf = |rng: &mut StdRng| -> String {
        match rng.gen_range(0..4) {
            0 if controls => v.u[rng.gen_range(0..v.u.len())].clone(),
            1 if !v.p.is_empty() => v.p[rng.gen_range(0..v.p.len())].clone(),
            2 => format!("{:.3}", rng.gen_range(-2.0..2.0)),
            _ => v.x[rng.gen_range(0..v.x.len())].clone(),
        }
    };
    if depth == 0 {
        return leaf(rng);
    }
    let sub = |rng: &mut StdRng| expr(rng, v, depth - 1, controls);
    match rng.gen_range(0..12) {
        0 => format!("({} + {})", sub(rng), sub(rng)),
        1 => format!("({} - {})", sub(rng), sub(rng)),
        2 => format!("({} * {})", sub(rng), sub(rng)),
        3 => format!("sin({})", sub(rng)),
        4 => format!("cos({})", sub(rng)),
        5 => format!("tanh({})", sub(rng)),
        6 => format!("sq({})", sub(rng)),
        // Infinite derivatives at 0: the solver must say so, never converge falsely.
        7 => format!("sqrt(sq({}) + sq({}))", sub(rng), sub(rng)),
        8 => format!("hypot({}, {})", sub(rng), sub(rng)),
        9 => format!("powf(sq({}) + 1e-12, 0.75)", sub(rng)),
        10 => format!("({} / (1.0 + sq({})))", sub(rng), sub(rng)),
        _ => leaf(rng),
    }
}

/// A sum of `n` small random terms.
fn long_sum(rng: &mut StdRng, v: &Vars, n: usize, controls: bool) -> String {
    (0..n)
        .map(|_| {
            format!(
                "{:.3} * {}",
                rng.gen_range(-0.01..0.01),
                expr(rng, v, 1, controls)
            )
        })
        .collect::<Vec<_>>()
        .join(" + ")
}

fn model(rng: &mut StdRng, name: &str) -> String {
    let (nx, nu, np) = (
        rng.gen_range(1..=4),
        rng.gen_range(1..=2),
        rng.gen_range(0..=2),
    );
    let v = Vars {
        x: (0..nx).map(|i| format!("x{i}")).collect(),
        u: (0..nu).map(|i| format!("u{i}")).collect(),
        p: (0..np).map(|i| format!("p{i}")).collect(),
    };
    let mut s = String::new();
    let _ = writeln!(s, "ocp! {{\n    pub problem {name} {{");
    let _ = writeln!(s, "        states [{}];", v.x.join(", "));
    let _ = writeln!(s, "        controls [{}];", v.u.join(", "));
    if np > 0 {
        let _ = writeln!(s, "        params [{}];", v.p.join(", "));
    }
    let integrator = ["rk4", "euler", "rk4(steps = 2)"][rng.gen_range(0..3)];
    let _ = writeln!(
        s,
        "        horizon {};\n        dt 0.1;\n        integrator {integrator};",
        [5, 10, 15][rng.gen_range(0..3)]
    );
    let _ = writeln!(s, "        dynamics {{");
    for (i, x) in v.x.iter().enumerate() {
        // A stable linear part driven by a control, plus a small random nonlinearity.
        let u = &v.u[i % nu];
        let term = expr(rng, &v, 2, true);
        let _ = writeln!(
            s,
            "            dot({x}) = -0.5 * {x} + {u} + 0.1 * tanh({term});"
        );
    }
    let _ = writeln!(s, "        }}\n        minimize {{");
    let track: Vec<String> = v.x.iter().map(|x| format!("sq({x} - 1.0)")).collect();
    let effort: Vec<String> = v.u.iter().map(|u| format!("0.1 * sq({u})")).collect();
    let _ = writeln!(
        s,
        "            stage += {} + {};",
        track.join(" + "),
        effort.join(" + ")
    );
    if rng.gen_bool(0.5) {
        let _ = writeln!(s, "            stage += {};", long_sum(rng, &v, 40, true));
    }
    if rng.gen_bool(0.5) {
        let _ = writeln!(s, "            stage += 0.1 * {};", expr(rng, &v, 2, true));
    }
    let _ = writeln!(s, "            terminal += {};", track.join(" + "));
    if rng.gen_bool(0.5) {
        let _ = writeln!(
            s,
            "            terminal += 0.01 * sq({});",
            expr(rng, &v, 2, false)
        );
    }
    let _ = writeln!(s, "        }}\n        subject_to {{");
    for u in &v.u {
        let _ = writeln!(s, "            {u} in -1.0..=1.0;");
    }
    if rng.gen_bool(0.6) {
        // Through a state, so that it constrains something.
        let (controls, x) = (rng.gen_bool(0.5), &v.x[rng.gen_range(0..nx)]);
        let e = expr(rng, &v, 2, controls);
        let _ = writeln!(s, "            {x} + 0.5 * {e} <= 4.0;");
    }
    if rng.gen_bool(0.4) {
        let x = &v.x[rng.gen_range(0..nx)];
        let _ = writeln!(s, "            {x} in -3.0..=3.0;");
    }
    let _ = writeln!(s, "        }}\n    }}\n}}\n");
    s
}

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=OCP_RANDOM_SEED");
    let seed = std::env::var("OCP_RANDOM_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(SEED);
    let mut rng = StdRng::seed_from_u64(seed);
    let mut out = format!("// Drawn from seed {seed}.\n\n");
    for m in 0..MODELS {
        out += &model(&mut rng, &format!("Random{m}"));
    }
    let _ = writeln!(
        out,
        "/// Runs `$check` on every random model (its type and a name for its test)."
    );
    let _ = writeln!(
        out,
        "macro_rules! each_random_model {{ ($check:ident) => {{"
    );
    for m in 0..MODELS {
        let _ = writeln!(out, "    $check!(Random{m}, random{m});");
    }
    let _ = writeln!(out, "}}; }}");
    let dir = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    std::fs::write(format!("{dir}/random_models.rs"), out).expect("OUT_DIR is writable");
}

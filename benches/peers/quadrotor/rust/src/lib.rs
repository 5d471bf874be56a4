//! The quadrotor NMPC benchmark (the quadrotor past a sphere of the project's
//! `benches/src/quadrotor.rs`) declared with `ocp_runtime::ocp!`, and the closed loop that
//! times it.
//!
//! The discrete problem is the one of `../quadrotor.py` (see its docstring): 12 states
//! (position, velocity, ZYX Euler angles, body rates), 4 rotor thrusts in `[0, 2.5]`, one RK4
//! step of 0.1 s, the tracking cost `l = e(x) + 0.1 sum (f_i - FH)^2`, `m = 10 e(x)`, and the
//! sphere `|p - o|^2 >= r^2` (hard), which as a state row holds at the stages 1..N (the
//! terminal stage included, not stage 0). The closed loop starts at rest at the origin, with
//! the cold guess of `benches/src/quadrotor.rs`' `cold_quadrotor`: x0 held over the horizon,
//! the hover thrusts.

pub use ocp_runtime;
use ocp_runtime::{
    ConstraintKind, HessianApprox, Problem, QpBackend, SimpleBound, SolveReport, Solver, SqpOptions,
};
use serde_json::{Value, json};
use std::time::Instant;

/// Declares the quadrotor problem `$name` with horizon `$n`. The text of the project's own
/// `benches/src/quadrotor.rs` (`quadrotor_problem!` there).
#[macro_export]
macro_rules! quadrotor_problem {
    ($(#[$doc:meta])* $name:ident, $n:tt) => {
        $crate::ocp_runtime::ocp! {
            $(#[$doc])*
            pub problem $name {
                const MASS = 0.5;          // kg
                const G = 9.81;
                const ARM = 0.17;          // m
                const KT = 0.016;          // yaw torque per thrust, m
                const IXX = 0.0023;        // kg m^2
                const IYY = 0.0023;
                const IZZ = 0.004;
                const FMAX = 2.5;          // N per rotor (about twice the hover thrust)
                const FH = 1.22625;        // the hover thrust per rotor, MASS G / 4
                const OX = 1.5;            // the sphere's centre and radius
                const OY = 0.05;
                const OZ = 0.0;
                const RO = 0.6;
                states   [px, py, pz, vx, vy, vz, phi, theta, psi, wx, wy, wz];
                controls [f1, f2, f3, f4];
                horizon  $n;
                dt       0.1;
                integrator rk4;

                let thrust = (f1 + f2 + f3 + f4) / MASS;
                dynamics {
                    dot(px) = vx;
                    dot(py) = vy;
                    dot(pz) = vz;
                    dot(vx) = (cos(phi) * sin(theta) * cos(psi) + sin(phi) * sin(psi)) * thrust;
                    dot(vy) = (cos(phi) * sin(theta) * sin(psi) - sin(phi) * cos(psi)) * thrust;
                    dot(vz) = cos(phi) * cos(theta) * thrust - G;
                    dot(phi) = wx + (sin(phi) * wy + cos(phi) * wz) * tan(theta);
                    dot(theta) = cos(phi) * wy - sin(phi) * wz;
                    dot(psi) = (sin(phi) * wy + cos(phi) * wz) / cos(theta);
                    dot(wx) = (ARM * (f2 - f4) + (IYY - IZZ) * wy * wz) / IXX;
                    dot(wy) = (ARM * (f3 - f1) + (IZZ - IXX) * wx * wz) / IYY;
                    dot(wz) = (KT * (f1 - f2 + f3 - f4) + (IXX - IYY) * wx * wy) / IZZ;
                }

                minimize {
                    let e = 10.0 * (sq(px - 4.0) + sq(py) + sq(pz))
                        + sq(vx) + sq(vy) + sq(vz)
                        + sq(phi) + sq(theta) + sq(psi)
                        + 0.1 * (sq(wx) + sq(wy) + sq(wz));
                    stage += e + 0.1 * (sq(f1 - FH) + sq(f2 - FH) + sq(f3 - FH) + sq(f4 - FH));
                    terminal += 10.0 * e;
                }

                subject_to {
                    f1 in 0.0..=FMAX;
                    f2 in 0.0..=FMAX;
                    f3 in 0.0..=FMAX;
                    f4 in 0.0..=FMAX;
                    sq(px - OX) + sq(py - OY) + sq(pz - OZ) >= sq(RO);
                }
            }
        }
    };
}

/// Closed-loop updates unless `$QUADROTOR_STEPS` says otherwise.
pub const STEPS: usize = 50;
/// The hover thrust per rotor, the cold start's control guess (as `benches/src/quadrotor.rs`).
pub const HOVER: f64 = 0.5 * 9.81 / 4.0;
/// The model's hover thrust, the reference of the control cost.
pub const FH: f64 = 1.22625;
/// The sphere's centre.
pub const OBST: [f64; 3] = [1.5, 0.05, 0.0];
/// The sphere's radius.
pub const RO: f64 = 0.6;
/// The goal position.
pub const GOAL: [f64; 3] = [4.0, 0.0, 0.0];
/// The row counts as active in an update if the closest distance is `RO` to this.
pub const ACTIVE_TOL: f64 = 1e-5;
/// The row counts as active in an update's QP if its largest multiplier is above this.
pub const MULTIPLIER_ON: f64 = 1e-4;

/// The index of the sphere's row among the path rows of `P`: the one row that is no simple
/// bound.
pub fn sphere_row<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>() -> usize
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let rows: Vec<usize> = (0..NC)
        .filter(|&r| P::SIMPLE_BOUNDS[r] == SimpleBound::No)
        .collect();
    assert_eq!(rows.len(), 1, "one general row expected");
    rows[0]
}

/// What `quadrotor.py --setup` wrote.
pub struct Setup {
    /// Initial state of the closed loop.
    pub x0: Vec<f64>,
    /// A point (x, u), CasADi's RK4 step from it and acados' ERK step from it.
    pub check: (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>),
}

fn vec_of(v: &Value, what: &str) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("setup: {what} is not an array"))
        .iter()
        .map(|x| x.as_f64().expect("setup: not a number"))
        .collect()
}

/// Folder of the setup file and results: `$QUADROTOR_WORK`, else the crate's parent folder.
pub fn base_dir() -> std::path::PathBuf {
    match std::env::var_os("QUADROTOR_WORK") {
        Some(d) => d.into(),
        None => std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .parent()
            .unwrap()
            .to_path_buf(),
    }
}

/// Reads `build/setup.json`.
pub fn load_setup() -> Setup {
    let path = base_dir().join("build").join("setup.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "cannot read {} ({e}): run `.venv/bin/python quadrotor.py --setup` first",
            path.display()
        )
    });
    let j: Value = serde_json::from_str(&text).expect("setup JSON");
    Setup {
        x0: vec_of(&j["x0"], "x0"),
        check: (
            vec_of(&j["check"]["x"], "check.x"),
            vec_of(&j["check"]["u"], "check.u"),
            vec_of(&j["check"]["next"], "check.next"),
            vec_of(&j["check"]["next_acados"], "check.next_acados"),
        ),
    }
}

/// Full SQP (`solve`, warm-started by `shift`) or the real-time iteration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// `shift(); set_initial_state(x); solve()`.
    Sqp,
    /// `shift(); rti_prepare(); rti_feedback(x)`.
    Rti,
}

fn stats(a: &[f64]) -> Value {
    let mut s = a.to_vec();
    s.sort_by(|x, y| x.partial_cmp(y).unwrap());
    let n = s.len();
    let median = if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    };
    let mean = a.iter().sum::<f64>() / n as f64;
    let rest = if n > 1 { &a[1..] } else { a };
    json!({
        "mean": mean, "median": median, "max": s[n - 1], "min": s[0],
        "mean_excl_first": rest.iter().sum::<f64>() / rest.len() as f64,
        "max_excl_first": rest.iter().cloned().fold(f64::MIN, f64::max),
    })
}

/// `e(x)`, the state part of the stage cost.
fn e_of(x: &[f64]) -> f64 {
    let q = [
        10.0, 10.0, 10.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.1, 0.1, 0.1,
    ];
    (0..12)
        .map(|i| {
            let d = x[i] - if i < 3 { GOAL[i] } else { 0.0 };
            q[i] * d * d
        })
        .sum()
}

/// J = sum_{k<N} l + m straight from the definition, as `quadrotor.py` computes it.
pub fn objective_of(xs: &[Vec<f64>], us: &[Vec<f64>]) -> f64 {
    let mut j = 0.0;
    for (x, u) in xs.iter().zip(us) {
        j += e_of(x) + 0.1 * u.iter().map(|f| (f - FH) * (f - FH)).sum::<f64>();
    }
    j + 10.0 * e_of(&xs[us.len()])
}

fn distance(x: &[f64]) -> f64 {
    ((x[0] - OBST[0]).powi(2) + (x[1] - OBST[1]).powi(2) + (x[2] - OBST[2]).powi(2)).sqrt()
}

/// The closest distance of the states `xs[1..]` (the stages where the row holds) to the
/// sphere's centre.
pub fn closest(xs: &[Vec<f64>]) -> f64 {
    xs[1..]
        .iter()
        .map(|x| distance(x))
        .fold(f64::INFINITY, f64::min)
}

/// What `QpBackend::Auto` resolves to for problem `P` (the rows counted as the runtime counts
/// them for its rule: every path row where it holds, less the hard control bounds, which are
/// simple bounds of the QP, plus the terminal rows).
pub fn auto_backend<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>() -> QpBackend
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let rows = (0..=P::N)
        .map(|k| {
            (0..NC)
                .filter(|&r| {
                    let kind = P::CONSTRAINT_KINDS[r];
                    let bound = matches!(P::SIMPLE_BOUNDS[r], SimpleBound::Control(_))
                        && !P::SOFT[r]
                        && kind == ConstraintKind::Control;
                    kind.holds_at(k, P::N) && !bound
                })
                .count()
        })
        .sum::<usize>()
        + NT;
    let soft = P::SOFT.iter().any(|&s| s);
    QpBackend::Auto.resolve_for(P::N, NX, NU, rows, HessianApprox::GaussNewton, soft)
}

/// Runs the closed loop of `steps` updates with the QP backend `qp` and returns its record.
///
/// `make` is the generated `Name::solver_with`, `plant` the generated
/// `Name::discrete_dynamics` (the same RK4 step the solver uses).
pub fn closed_loop<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    make: fn(SqpOptions) -> Solver<P, NX, NU, NP, NC, NT>,
    plant: fn(&[f64; NX], &[f64; NU], &[f64; NP]) -> [f64; NX],
    setup: &Setup,
    mode: Mode,
    qp: QpBackend,
    steps: usize,
) -> Value
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let n = P::N;
    let options = SqpOptions {
        tol: 1e-6,
        max_iter: 100,
        qp,
        ..Default::default()
    };
    let mut s = make(options);
    let p = [0.0; NP];
    let mut x: [f64; NX] = setup.x0.as_slice().try_into().expect("x0 length");
    s.set_initial_state(&x).expect("set_initial_state");
    // The cold start of `cold_quadrotor` (x0 held over the horizon, the hover thrusts), the
    // states given explicitly so that a later `set_initial_state` keeps the shifted states.
    for k in 0..=n {
        s.set_state_guess(k, &x).expect("set_state_guess");
    }
    for k in 0..n {
        s.set_control_guess(k, &[HOVER; NU])
            .expect("set_control_guess");
    }
    let mut times = Vec::new();
    let mut t_prep = Vec::new();
    let mut t_fb = Vec::new();
    let mut iters = Vec::new();
    let mut qp_iters = Vec::new();
    let mut status = Vec::new();
    let mut objs = Vec::new();
    let mut kkts = Vec::new();
    let mut errors = Vec::new();
    let mut dist = Vec::new();
    let mut mult = Vec::new();
    let row = sphere_row::<P, NX, NU, NP, NC, NT>();
    let mut xs = vec![x.to_vec()];
    let mut us = Vec::new();
    let mut first = Value::Null;
    for t in 0..steps {
        let start = Instant::now();
        let rep: Result<SolveReport, _> = match mode {
            Mode::Sqp => {
                if t > 0 {
                    s.shift();
                    s.set_initial_state(&x).expect("set_initial_state");
                }
                s.solve()
            }
            Mode::Rti => {
                if t > 0 {
                    s.shift();
                }
                s.rti_prepare();
                let mid = Instant::now();
                t_prep.push((mid - start).as_secs_f64() * 1e3);
                let r = s.rti_feedback(&x);
                t_fb.push(mid.elapsed().as_secs_f64() * 1e3);
                r
            }
        };
        times.push(start.elapsed().as_secs_f64() * 1e3);
        match &rep {
            Ok(r) => {
                iters.push(r.iterations);
                qp_iters.push(r.qp_iterations);
                status.push(format!("{:?}", r.status));
                kkts.push(r.kkt.max());
            }
            Err(e) => {
                iters.push(0);
                qp_iters.push(0);
                status.push("Error".to_string());
                kkts.push(f64::NAN);
                errors.push(format!("update {t}: {e}"));
            }
        }
        let pred_x: Vec<Vec<f64>> = (0..=n).map(|k| s.state(k).to_vec()).collect();
        let pred_u: Vec<Vec<f64>> = (0..n).map(|k| s.control(k).to_vec()).collect();
        dist.push(closest(&pred_x));
        // the row's largest multiplier over the stages 1..N (<= 0 at the active lower bound)
        mult.push(
            (1..=n)
                .map(|k| s.constraint_multipliers(k)[row].abs())
                .fold(0.0, f64::max),
        );
        let j = objective_of(&pred_x, &pred_u);
        objs.push(j);
        if t == 0 {
            first = json!({
                "objective": j,
                "solver_objective": s.objective(),
                "report_objective": rep.as_ref().map(|r| r.objective).unwrap_or(f64::NAN),
                "kkt": rep.as_ref().map(|r| r.kkt.max()).unwrap_or(f64::NAN),
                "closest": dist[0],
                "row_multiplier": mult[0],
                "u0": s.control(0).to_vec(),
                "states": pred_x,
                "controls": pred_u,
            });
        }
        let u: [f64; NU] = s.control(0).try_into().unwrap();
        us.push(u.to_vec());
        x = plant(&x, &u, &p);
        xs.push(x.to_vec());
    }
    let to_goal = (0..3).map(|i| (x[i] - GOAL[i]).powi(2)).sum::<f64>().sqrt();
    let plant_closest = xs.iter().map(|x| distance(x)).fold(f64::INFINITY, f64::min);
    let mode_name = match mode {
        Mode::Sqp => "sqp",
        Mode::Rti => "rti",
    };
    let backend = format!("{qp:?}").to_lowercase();
    json!({
        "side": "ocp", "N": n, "nx": NX,
        "label": mode_name, "mode": mode_name, "backend": backend,
        "auto_resolves_to": format!("{:?}", auto_backend::<P, NX, NU, NP, NC, NT>()),
        "steps": steps,
        "time_ms": times, "time_stats_ms": stats(&times),
        "rti_prepare_ms": if t_prep.is_empty() { Value::Null } else { stats(&t_prep) },
        "rti_feedback_ms": if t_fb.is_empty() { Value::Null } else { stats(&t_fb) },
        "iterations": iters, "qp_iterations": qp_iters, "status": status, "kkt": kkts,
        "errors": errors, "objective": objs, "first": first, "closest": dist,
        "active_updates": dist.iter().filter(|&&d| (d - RO).abs() < ACTIVE_TOL).count(),
        "row_multiplier": mult,
        "multiplier_updates": mult.iter().filter(|&&m| m > MULTIPLIER_ON).count(),
        "plant_closest": plant_closest,
        "closed_loop_states": xs, "closed_loop_controls": us,
        "final_distance_to_goal": to_goal,
    })
}

/// The whole run of one horizon: both modes with the QP backend named by the first argument
/// (`auto`, default, `riccati` or `dense`), written to `results/ocp_{tag}_n{N}_{backend}.json`
/// (tag from `$QUADROTOR_TAG`, default `run1`; updates from `$QUADROTOR_STEPS`, default
/// [`STEPS`]).
pub fn main_for<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    make: fn(SqpOptions) -> Solver<P, NX, NU, NP, NC, NT>,
    plant: fn(&[f64; NX], &[f64; NU], &[f64; NP]) -> [f64; NX],
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let which = std::env::args().nth(1).unwrap_or_else(|| "auto".into());
    let qp = match which.as_str() {
        "auto" => QpBackend::Auto,
        "riccati" => QpBackend::Riccati,
        "dense" => QpBackend::Dense,
        other => panic!("unknown backend {other:?}: auto, riccati or dense"),
    };
    let steps: usize = std::env::var("QUADROTOR_STEPS")
        .ok()
        .map(|v| v.parse().expect("QUADROTOR_STEPS: a number"))
        .unwrap_or(STEPS);
    let setup = load_setup();
    assert_eq!((NX, NU, NP), (12, 4, 0));
    let tag = std::env::var("QUADROTOR_TAG").unwrap_or_else(|_| "run1".into());
    // The generated RK4 step against CasADi's and acados' ERK (quadrotor.py) at one point.
    let (cx, cu, cnext, anext) = &setup.check;
    let next = plant(
        &cx.as_slice().try_into().unwrap(),
        &cu.as_slice().try_into().unwrap(),
        &[0.0; NP],
    );
    let diff = |other: &[f64]| {
        next.iter()
            .zip(other)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (model_diff, acados_diff) = (diff(cnext), diff(anext));
    println!(
        "ocp    N={} {which}: generated RK4 step vs CasADi's: max |diff| {model_diff:.1e}, vs acados' ERK: {acados_diff:.1e}; Auto resolves to {:?}",
        P::N,
        auto_backend::<P, NX, NU, NP, NC, NT>()
    );
    let mut runs = Vec::new();
    for mode in [Mode::Sqp, Mode::Rti] {
        let mut r = closed_loop(make, plant, &setup, mode, qp, steps);
        r["model_check_max_diff"] = json!(model_diff);
        r["model_check_acados_max_diff"] = json!(acados_diff);
        let ts = &r["time_stats_ms"];
        let it: Vec<f64> = r["iterations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let dmin = r["closest"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .fold(f64::INFINITY, f64::min);
        let mut codes: Vec<String> = r["status"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect();
        codes.sort();
        codes.dedup();
        println!(
            "ocp    N={:3} {:4} {:8} mean {:.3} median {:.3} max {:.3} ms  iters {:.2} (max {}) status {:?}  J0 {:.10} (solver {:.10})  closest {:.7}, active in {}/{}, multiplier in {}  errors {}",
            P::N,
            r["mode"].as_str().unwrap(),
            which,
            ts["mean"].as_f64().unwrap(),
            ts["median"].as_f64().unwrap(),
            ts["max"].as_f64().unwrap(),
            it.iter().sum::<f64>() / it.len() as f64,
            it.iter().cloned().fold(0.0, f64::max),
            codes,
            r["first"]["objective"].as_f64().unwrap(),
            r["first"]["solver_objective"].as_f64().unwrap(),
            dmin,
            r["active_updates"],
            steps,
            r["multiplier_updates"],
            r["errors"].as_array().unwrap().len(),
        );
        runs.push(r);
    }
    let dir = base_dir().join("results");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("ocp_{tag}_n{}_{which}.json", P::N));
    std::fs::write(
        &path,
        serde_json::to_string(&json!({ "runs": runs })).unwrap(),
    )
    .unwrap();
}

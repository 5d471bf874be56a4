//! The soft chain-of-masses NMPC benchmark (Wirsching, Schlöder & Bock; the acados
//! `chain_mass` example with its soft wall) declared with `ocp_runtime::ocp!`, and the closed
//! loop that times it.
//!
//! The discrete problem is the one of `../soft_chain.py` (see its docstring): M free masses
//! with position and velocity, an end mass whose velocity is the control, springs
//! D (1 - L/|d|) d, gravity in -z, one RK4 step of 0.2 s, the quadratic tracking cost
//! l = sum q_i (x_i - xr_i)^2 + 0.01 |u|^2, m = 5 sum q_i (x_i - xr_i)^2 (q = M + 1 on the end
//! position, 1 elsewhere), |u_i| <= 1, and the soft wall py_i >= -0.05 on every free mass,
//! priced by 100 s + 10/2 s^2, which as a state row holds at the stages 1..N (the terminal
//! stage included, not stage 0). The rest state xr and the initial state come from
//! `build/setup_M{M}_{disturbance}.json` (written by `soft_chain.py --setup`): the rest
//! positions are the params.

pub use ocp_runtime;
use ocp_runtime::{
    ConstraintKind, HessianApprox, Problem, QpBackend, SimpleBound, SolveReport, Solver, SqpOptions,
};
use serde_json::{Value, json};
use std::time::Instant;

/// Declares the chain problem `$name` with `$m` free masses (at least 2) and horizon `$n`,
/// with the soft wall `py_i >= y0` on every free mass (acados' chain example has one),
/// `soft(l1 = a, l2 = b)`. The text of the project's own `benches/src/chain.rs`
/// (`chain_problem!` there, without its optional soft boxes).
#[macro_export]
macro_rules! chain_problem {
    ($(#[$doc:meta])* $name:ident, $m:tt, $n:tt,
     wall = [$($wall:tt)+], soft(l1 = $l1:tt, l2 = $l2:tt)) => {
        $crate::ocp_runtime::ocp! {
            $(#[$doc])*
            pub problem $name {
                const NF = $m;             // free masses
                const LAST = NF - 1;       // the last free mass
                const D = 1.0;             // spring constant, N/m
                const L = 0.033;           // rest length, m
                const MASS = 0.033;        // kg
                const G = 9.81;
                const UMAX = 1.0;
                const QE = NF + 1;         // weight of the end's position
                const QN = 5.0;            // terminal factor, 1 / dt
                const R = 0.01;            // control weight
                states   [px, py, pz; NF];   // the free masses' positions
                states   [ex, ey, ez];       // the end's position
                states   [vx, vy, vz; NF];   // the free masses' velocities
                controls [ux, uy, uz];       // the end's velocity
                params   [rx, ry, rz; NF];   // the rest positions of the free masses
                params   [rex, rey, rez];    // and of the end
                horizon  $n;
                dt       0.2;
                integrator rk4;

                // Spring forces D (1 - L / |d|) d, each written once.
                let k0 = D * (1.0 - L / sqrt(sq(px[0]) + sq(py[0]) + sq(pz[0])));
                let f0x = k0 * px[0];
                let f0y = k0 * py[0];
                let f0z = k0 * pz[0];
                for j in 1..NF {
                    let dx[j] = px[j] - px[j - 1];
                    let dy[j] = py[j] - py[j - 1];
                    let dz[j] = pz[j] - pz[j - 1];
                    let k[j] = D * (1.0 - L / sqrt(sq(dx[j]) + sq(dy[j]) + sq(dz[j])));
                    let fx[j] = k[j] * dx[j];
                    let fy[j] = k[j] * dy[j];
                    let fz[j] = k[j] * dz[j];
                }
                let gx = ex - px[LAST];
                let gy = ey - py[LAST];
                let gz = ez - pz[LAST];
                let ke = D * (1.0 - L / sqrt(sq(gx) + sq(gy) + sq(gz)));

                dynamics {
                    for i in 0..NF {
                        dot(px[i]) = vx[i];
                        dot(py[i]) = vy[i];
                        dot(pz[i]) = vz[i];
                    }
                    dot(ex) = ux;
                    dot(ey) = uy;
                    dot(ez) = uz;
                    // Each free mass is pulled by the spring on its right, less the one on its
                    // left.
                    dot(vx[0]) = (fx[1] - f0x) / MASS;
                    dot(vy[0]) = (fy[1] - f0y) / MASS;
                    dot(vz[0]) = (fz[1] - f0z) / MASS - G;
                    for i in 1..LAST {
                        dot(vx[i]) = (fx[i + 1] - fx[i]) / MASS;
                        dot(vy[i]) = (fy[i + 1] - fy[i]) / MASS;
                        dot(vz[i]) = (fz[i + 1] - fz[i]) / MASS - G;
                    }
                    dot(vx[LAST]) = (ke * gx - fx[LAST]) / MASS;
                    dot(vy[LAST]) = (ke * gy - fy[LAST]) / MASS;
                    dot(vz[LAST]) = (ke * gz - fz[LAST]) / MASS - G;
                }

                minimize {
                    for i in 0..NF {
                        let e = sq(px[i] - rx[i]) + sq(py[i] - ry[i]) + sq(pz[i] - rz[i])
                            + sq(vx[i]) + sq(vy[i]) + sq(vz[i]);
                        stage += e;
                        terminal += QN * e;
                    }
                    let end = sq(ex - rex) + sq(ey - rey) + sq(ez - rez);
                    stage += QE * end + R * (sq(ux) + sq(uy) + sq(uz));
                    terminal += QN * QE * end;
                }

                subject_to {
                    ux in -UMAX..=UMAX;
                    uy in -UMAX..=UMAX;
                    uz in -UMAX..=UMAX;
                    for i in 0..NF {
                        py[i] >= $($wall)+, soft(l1 = $l1, l2 = $l2);
                    }
                }
            }
        }
    };
}

/// Closed-loop updates unless `$SOFT_CHAIN_STEPS` says otherwise.
pub const STEPS: usize = 50;
/// The wall, `py_i >= WALL`, and its weights `L1 s + L2/2 s^2`, as in the problems.
pub const WALL: f64 = -0.05;
/// Linear weight of the wall's slack.
pub const L1: f64 = 100.0;
/// Quadratic weight of the wall's slack.
pub const L2: f64 = 10.0;
/// A slack above this counts as used.
pub const SLACK_ON: f64 = 1e-6;

/// What `soft_chain.py --setup` computed for one chain size.
pub struct Setup {
    /// Free masses.
    pub m: usize,
    /// The disturbance that made the initial state (`wall` or `shared`).
    pub disturbance: String,
    /// Rest state (the reference).
    pub x_rest: Vec<f64>,
    /// Initial state of the closed loop.
    pub x0: Vec<f64>,
    /// Params: rest positions of the free masses, then the end's.
    pub params: Vec<f64>,
    /// A point (x, u) and CasADi's RK4 step from it, to check the generated one.
    pub check: (Vec<f64>, Vec<f64>, Vec<f64>),
}

fn vec_of(v: &Value, what: &str) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("setup: {what} is not an array"))
        .iter()
        .map(|x| x.as_f64().expect("setup: not a number"))
        .collect()
}

/// Folder of the setup files and results: `$SOFT_CHAIN_WORK`, else the crate's parent folder.
pub fn base_dir() -> std::path::PathBuf {
    match std::env::var_os("SOFT_CHAIN_WORK") {
        Some(d) => d.into(),
        None => std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .parent()
            .unwrap()
            .to_path_buf(),
    }
}

/// The initial state's disturbance: `$SOFT_CHAIN_DISTURBANCE`, default `wall`.
pub fn disturbance() -> String {
    std::env::var("SOFT_CHAIN_DISTURBANCE").unwrap_or_else(|_| "wall".into())
}

/// Reads `build/setup_M{m}_{disturbance}.json`.
pub fn load_setup(m: usize) -> Setup {
    let dist = disturbance();
    let path = base_dir()
        .join("build")
        .join(format!("setup_M{m}_{dist}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "cannot read {} ({e}): run `.venv/bin/python soft_chain.py --setup` first",
            path.display()
        )
    });
    let j: Value = serde_json::from_str(&text).expect("setup JSON");
    Setup {
        m,
        disturbance: dist,
        x_rest: vec_of(&j["x_rest"], "x_rest"),
        x0: vec_of(&j["x0"], "x0"),
        params: vec_of(&j["params"], "params"),
        check: (
            vec_of(&j["check"]["x"], "check.x"),
            vec_of(&j["check"]["u"], "check.u"),
            vec_of(&j["check"]["next"], "check.next"),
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

/// The wall's violations at state `x` of a chain of `m` free masses: the optimal slacks.
fn violations(m: usize, x: &[f64]) -> impl Iterator<Item = f64> + '_ {
    (0..m).map(move |i| (WALL - x[3 * i + 1]).max(0.0))
}

/// J = sum_{k<N} l + m + the wall's penalties at the stages 1..N, straight from the
/// definition (the slacks taken as the wall's violations), as `soft_chain.py` computes it.
pub fn objective_of(m: usize, xr: &[f64], xs: &[Vec<f64>], us: &[Vec<f64>]) -> f64 {
    let nx = xr.len();
    let q = |i: usize| {
        if (3 * m..3 * m + 3).contains(&i) {
            (m + 1) as f64
        } else {
            1.0
        }
    };
    let track = |x: &[f64]| (0..nx).map(|i| q(i) * (x[i] - xr[i]).powi(2)).sum::<f64>();
    let mut j = 0.0;
    for (x, u) in xs.iter().zip(us) {
        j += track(x) + 0.01 * u.iter().map(|v| v * v).sum::<f64>();
    }
    j += 5.0 * track(&xs[us.len()]);
    for x in &xs[1..] {
        j += violations(m, x)
            .map(|s| L1 * s + 0.5 * L2 * s * s)
            .sum::<f64>();
    }
    j
}

/// What `QpBackend::Auto` resolves to for problem `P` (the rows counted as the runtime counts
/// them for its rule: every path row where it holds, less the hard control bounds, which are
/// simple bounds of the QP).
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
    QpBackend::Auto.resolve_for(P::N, NX, NU, rows, HessianApprox::GaussNewton, true)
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
    let m = setup.m;
    let options = SqpOptions {
        tol: 1e-6,
        max_iter: 100,
        qp,
        ..Default::default()
    };
    let mut s = make(options);
    let p: [f64; NP] = setup.params.as_slice().try_into().expect("params length");
    let mut x: [f64; NX] = setup.x0.as_slice().try_into().expect("x0 length");
    s.set_params(&p).expect("set_params");
    s.set_initial_state(&x).expect("set_initial_state");
    // The cold start (x0 held over the horizon, u = 0), the states given explicitly so that a
    // later `set_initial_state` keeps the shifted states.
    for k in 0..=n {
        s.set_state_guess(k, &x).expect("set_state_guess");
    }
    for k in 0..n {
        s.set_control_guess(k, &[0.0; NU])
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
    let mut slack_max = Vec::new();
    let mut viol_max = Vec::new();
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
        let sl = (1..=n)
            .flat_map(|k| s.path_slack(k).iter().cloned())
            .fold(0.0, f64::max);
        slack_max.push(sl);
        viol_max.push(
            pred_x[1..]
                .iter()
                .flat_map(|x| violations(m, x))
                .fold(0.0, f64::max),
        );
        let j = objective_of(m, &setup.x_rest, &pred_x, &pred_u);
        objs.push(j);
        if t == 0 {
            first = json!({
                "objective": j,
                "solver_objective": s.objective(),
                "report_objective": rep.as_ref().map(|r| r.objective).unwrap_or(f64::NAN),
                "report_max_slack": rep.as_ref().map(|r| r.max_slack).unwrap_or(f64::NAN),
                "max_slack": sl,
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
    let dist = x
        .iter()
        .zip(setup.x_rest.iter())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let plant_min_y = xs
        .iter()
        .flat_map(|x| (0..m).map(move |i| x[3 * i + 1]))
        .fold(f64::INFINITY, f64::min);
    let mode_name = match mode {
        Mode::Sqp => "sqp",
        Mode::Rti => "rti",
    };
    let backend = format!("{qp:?}").to_lowercase();
    json!({
        "side": "ocp", "M": m, "N": n, "nx": NX, "disturbance": setup.disturbance,
        "label": mode_name, "mode": mode_name, "backend": backend,
        "auto_resolves_to": format!("{:?}", auto_backend::<P, NX, NU, NP, NC, NT>()),
        "steps": steps,
        "time_ms": times, "time_stats_ms": stats(&times),
        "rti_prepare_ms": if t_prep.is_empty() { Value::Null } else { stats(&t_prep) },
        "rti_feedback_ms": if t_fb.is_empty() { Value::Null } else { stats(&t_fb) },
        "iterations": iters, "qp_iterations": qp_iters, "status": status, "kkt": kkts,
        "errors": errors, "objective": objs, "first": first,
        "max_slack": slack_max, "max_violation": viol_max,
        "slack_updates": slack_max.iter().filter(|&&v| v > SLACK_ON).count(),
        "plant_min_y": plant_min_y,
        "closed_loop_states": xs, "closed_loop_controls": us,
        "final_distance_to_rest": dist,
    })
}

/// The whole run of one configuration: both modes with the QP backend named by the first
/// argument (`auto`, default, `riccati` or `dense`), written to
/// `results/ocp_{tag}_m{M}_n{N}_{backend}.json` (tag from `$CHAIN_TAG`, default `run1`;
/// updates from `$SOFT_CHAIN_STEPS`, default [`STEPS`]).
pub fn main_for<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    m: usize,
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
    let steps: usize = std::env::var("SOFT_CHAIN_STEPS")
        .ok()
        .map(|v| v.parse().expect("SOFT_CHAIN_STEPS: a number"))
        .unwrap_or(STEPS);
    let setup = load_setup(m);
    assert_eq!(NX, 6 * m + 3);
    let tag = std::env::var("CHAIN_TAG").unwrap_or_else(|_| "run1".into());
    // The generated RK4 step against CasADi's (soft_chain.py) at one point.
    let (cx, cu, cnext) = &setup.check;
    let p: [f64; NP] = setup.params.as_slice().try_into().unwrap();
    let next = plant(
        &cx.as_slice().try_into().unwrap(),
        &cu.as_slice().try_into().unwrap(),
        &p,
    );
    let model_diff = next
        .iter()
        .zip(cnext.iter())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "ocp    M={m} N={} {which}: generated RK4 step vs CasADi's: max |diff| {model_diff:.1e}; Auto resolves to {:?}",
        P::N,
        auto_backend::<P, NX, NU, NP, NC, NT>()
    );
    let mut runs = Vec::new();
    for mode in [Mode::Sqp, Mode::Rti] {
        let mut r = closed_loop(make, plant, &setup, mode, qp, steps);
        r["model_check_max_diff"] = json!(model_diff);
        let ts = &r["time_stats_ms"];
        let it: Vec<f64> = r["iterations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let smax = r["max_slack"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .fold(0.0, f64::max);
        println!(
            "ocp    M={} N={} {:4} {:8} mean {:.3} median {:.3} max {:.3} ms  iters {:.2} (max {})  J0 {:.10} (solver {:.10})  max slack {:.3e} in {}/{} updates  errors {}",
            m,
            P::N,
            r["mode"].as_str().unwrap(),
            which,
            ts["mean"].as_f64().unwrap(),
            ts["median"].as_f64().unwrap(),
            ts["max"].as_f64().unwrap(),
            it.iter().sum::<f64>() / it.len() as f64,
            it.iter().cloned().fold(0.0, f64::max),
            r["first"]["objective"].as_f64().unwrap(),
            r["first"]["solver_objective"].as_f64().unwrap(),
            smax,
            r["slack_updates"],
            steps,
            r["errors"].as_array().unwrap().len(),
        );
        runs.push(r);
    }
    let dir = base_dir().join("results");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("ocp_{tag}_m{m}_n{}_{which}.json", P::N));
    std::fs::write(
        &path,
        serde_json::to_string(&json!({ "runs": runs })).unwrap(),
    )
    .unwrap();
}

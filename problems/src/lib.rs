//! FATROP's 30 benchmark problems, declared with [`ocp!`](ocp_runtime::ocp).
//!
//! Each problem of FATROP's Hessian benchmark (meco-group/fatrop at commit `32a009ed`,
//! `benchmarks/problems/*.hpp`, objectives in `benchmarks/ocp_bfgs_report.md`) is an example of
//! this crate, `examples/<name>.rs`: the same discrete problem written in our language, a
//! `solver()` that sets FATROP's first guess, and a `main` that calls [`run`]:
//!
//! ```sh
//! cargo run --release -p ocp-problems --example cart_pole_swing_up
//! cargo test -p ocp-problems          # every problem reaches FATROP's published objective
//! ```
//!
//! [`run`] solves a fresh solver once as a warm-up and [`REPEATS`] more times, times only
//! `solve()`, and prints one line, which `tools/fatrop_suite/compare.py` parses:
//!
//! ```text
//! problem=<name> status=<SolveStatus> iterations=<n> objective=<%.12e> time_ms=<median> violation=<%.3e>
//! ```
//!
//! # Environment
//!
//! `OCP_PROBLEMS_SOLUTION=<path>`: [`run`] also writes the final point of the last solve to
//! `<path>` as one line of JSON ([`solution_json`]), `{"problem": <name>, "objective": f,
//! "x": [[x_0], ..., [x_N]], "u": [[u_0], ..., [u_{N-1}]]}`, which
//! `tools/fatrop_suite/confirm.py` hands to IPOPT as its starting point. Non-finite numbers are
//! written as `null`. A failed write is reported on stderr and fails the run.
//!
//! # Example
//!
//! ```
//! use ocp_runtime::{ocp, SolveStatus, SqpOptions};
//!
//! ocp! {
//!     /// A point moved from 1 to the origin in ten steps.
//!     pub problem Point {
//!         states [p];
//!         controls [v];
//!         horizon 10;
//!         hessian exact;
//!         dynamics discrete {
//!             next(p) = p + 0.1 * v;
//!         }
//!         minimize {
//!             stage += sq(v);
//!         }
//!         subject_to {
//!             v in -20.0..=20.0;
//!         }
//!         terminal_constraints {
//!             p == 0.0;
//!         }
//!     }
//! }
//!
//! let solver = || {
//!     let mut s = Point::solver_with(SqpOptions::trajectory());
//!     s.set_initial_state(&[1.0]).expect("one finite entry");
//!     s
//! };
//! let (report, median) = ocp_problems::measure(solver)?;
//! assert_eq!(report.status, SolveStatus::Converged);
//! assert!((report.objective - 10.0).abs() < 1e-6); // v = -1 at every step
//! println!("{}", ocp_problems::line("point", &report, median));
//!
//! // What `run` writes to $OCP_PROBLEMS_SOLUTION: the final point of a solve.
//! let mut s = solver();
//! let r = s.solve()?;
//! let json = ocp_problems::solution_json("point", r.objective, &s);
//! assert!(json.contains(r#""problem":"point""#));
//! assert!(json.contains(r#""x":[[1.0],["#) && json.ends_with("]]}\n")); // x_0 = 1
//! # Ok::<(), ocp_runtime::Error>(())
//! ```

use ocp_runtime::{Error, Problem, SolveReport, SolveStatus, Solver};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Timed solves after the warm-up.
pub const REPEATS: usize = 7;

/// The environment variable naming the file that [`run`] writes the final solution to.
pub const SOLUTION_VAR: &str = "OCP_PROBLEMS_SOLUTION";

/// Solves a solver from `make` once as a warm-up, then [`REPEATS`] fresh ones, timing only
/// `solve()`: the report of the last solve and the median time.
pub fn measure<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    make: impl FnMut() -> Solver<P, NX, NU, NP, NC, NT>,
) -> Result<(SolveReport, Duration), Error>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    measure_keep(make).map(|(report, median, _)| (report, median))
}

/// [`measure`], also returning the solver of the last solve.
fn measure_keep<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    mut make: impl FnMut() -> Solver<P, NX, NU, NP, NC, NT>,
) -> Result<(SolveReport, Duration, Solver<P, NX, NU, NP, NC, NT>), Error>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let mut solver = make();
    let mut report = solver.solve()?;
    let mut times = [Duration::ZERO; REPEATS];
    for t in &mut times {
        solver = make();
        let start = Instant::now();
        report = solver.solve()?;
        *t = start.elapsed();
    }
    times.sort();
    Ok((report, times[REPEATS / 2], solver))
}

/// The current point of `solver` as JSON (the format of [`SOLUTION_VAR`]'s file): the problem
/// `name`, the `objective` (of the report) and the states `x_0..=x_N` and controls
/// `u_0..u_{N-1}`, each number in its shortest round-trip form, `null` if not finite.
pub fn solution_json<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    name: &str,
    objective: f64,
    solver: &Solver<P, NX, NU, NP, NC, NT>,
) -> String
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let x: Vec<&[f64]> = (0..=P::N).map(|k| solver.state(k)).collect();
    let u: Vec<&[f64]> = (0..P::N).map(|k| solver.control(k)).collect();
    let mut out =
        serde_json::json!({ "problem": name, "objective": objective, "x": x, "u": u }).to_string();
    out.push('\n');
    out
}

/// The result line of problem `name`.
pub fn line(name: &str, report: &SolveReport, median: Duration) -> String {
    format!(
        "problem={name} status={:?} iterations={} objective={:.12e} time_ms={:.4} violation={:.3e}",
        report.status,
        report.iterations,
        report.objective,
        median.as_secs_f64() * 1e3,
        report.violation
    )
}

/// The `main` of every example: [`measure`], then print the [`line()`] of problem `name` (FATROP's
/// name), and, if [`SOLUTION_VAR`] is set, write the final solution there ([`solution_json`]);
/// on an error, a line with `status=Error` and the error on stderr. Succeeds if the solve
/// converged (and the solution, if asked for, was written).
pub fn run<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>(
    name: &str,
    make: impl FnMut() -> Solver<P, NX, NU, NP, NC, NT>,
) -> ExitCode
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    match measure_keep(make) {
        Ok((report, median, solver)) => {
            println!("{}", line(name, &report, median));
            let mut ok = report.status == SolveStatus::Converged;
            if let Some(path) = std::env::var_os(SOLUTION_VAR) {
                let json = solution_json(name, report.objective, &solver);
                if let Err(e) = std::fs::write(&path, json) {
                    eprintln!("{name}: cannot write {}: {e}", path.to_string_lossy());
                    ok = false;
                }
            }
            if ok {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            println!(
                "problem={name} status=Error iterations=0 objective=NaN time_ms=NaN violation=NaN"
            );
            eprintln!("{name}: {e}");
            ExitCode::FAILURE
        }
    }
}

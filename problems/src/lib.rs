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
//! # Ok::<(), ocp_runtime::Error>(())
//! ```

use ocp_runtime::{Error, Problem, SolveReport, SolveStatus, Solver};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Timed solves after the warm-up.
pub const REPEATS: usize = 7;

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
    mut make: impl FnMut() -> Solver<P, NX, NU, NP, NC, NT>,
) -> Result<(SolveReport, Duration), Error>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let mut report = make().solve()?;
    let mut times = [Duration::ZERO; REPEATS];
    for t in &mut times {
        let mut solver = make();
        let start = Instant::now();
        report = solver.solve()?;
        *t = start.elapsed();
    }
    times.sort();
    Ok((report, times[REPEATS / 2]))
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

/// The `main` of every example: [`measure`], then print the [`line`] of problem `name` (FATROP's
/// name); on an error, a line with `status=Error` and the error on stderr. Succeeds if the
/// solve converged.
pub fn run<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>(
    name: &str,
    make: impl FnMut() -> Solver<P, NX, NU, NP, NC, NT>,
) -> ExitCode
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    match measure(make) {
        Ok((report, median)) => {
            println!("{}", line(name, &report, median));
            if report.status == SolveStatus::Converged {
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

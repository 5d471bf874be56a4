//! Runs the chain's real-time iteration (M = 5, N = 80 by default) many times, for a profiler:
//! `perf record target/release/examples/profile_chain [iterations] [configuration] [qp]`, the
//! configuration one of `m3n20` … `m5n80` or the soft chains `soft_m3n20`, `soft_m3n80`,
//! `soft_m5n80`, the QP backend `auto` (the default), `dense` or `riccati`.

use ocp_benches::chain::*;
use ocp_runtime::{Problem, QpBackend, Solver, SqpOptions};

fn run<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>(
    m: usize,
    make: fn(SqpOptions) -> Solver<P, NX, NU, NP, NC, NT>,
    step: StageMap<NX, NU, NP>,
    iterations: u32,
    qp: QpBackend,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let rest = rest_state::<P, NX, NU, NP, NC, NT>(m);
    let x0 = initial_state(&rest, step);
    let mut s = cold_solver_with(make, qp, &rest, &x0);
    let start = std::time::Instant::now();
    for _ in 0..iterations {
        s.rti_prepare();
        s.rti_feedback(&x0).expect("feedback");
    }
    let each = start.elapsed().as_secs_f64() / f64::from(iterations.max(1));
    eprintln!("M = {m}, N = {}: {:.1} us per RTI", P::N, each * 1e6);
}

fn main() {
    let iterations = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200);
    let config = std::env::args().nth(2).unwrap_or_else(|| "m5n80".into());
    let qp = match std::env::args().nth(3).as_deref() {
        Some("dense") => QpBackend::Dense,
        Some("riccati") => QpBackend::Riccati,
        _ => QpBackend::Auto,
    };
    macro_rules! dispatch {
        ($($name:literal => $m:literal, $p:ident;)*) => {
            match config.as_str() {
                $($name => run($m, $p::solver_with, $p::discrete_dynamics, iterations, qp),)*
                other => eprintln!("unknown configuration {other}: m3n20 … m5n80, soft_m3n20, soft_m3n80, soft_m5n80"),
            }
        };
    }
    dispatch! {
        "m3n20" => 3, ChainM3N20;
        "m3n40" => 3, ChainM3N40;
        "m3n80" => 3, ChainM3N80;
        "m5n20" => 5, ChainM5N20;
        "m5n40" => 5, ChainM5N40;
        "m5n80" => 5, ChainM5N80;
        "soft_m3n20" => 3, SoftChainM3N20;
        "soft_m3n80" => 3, SoftChainM3N80;
        "soft_m5n80" => 5, SoftChainM5N80;
    }
}

//! The Riccati interior point per real-time iteration, `QpBackend::Riccati` forced, on
//!
//! * acados' chain of masses with its soft wall on every free mass (`SoftChainM3N*`, M = 3,
//!   `NX = 21`, `NU = 3`, 3 soft rows per stage): N = 20, 80, 160;
//! * the quadrotor past a sphere (`QuadrotorN*`, `NX = 12`, `NU = 4`, the sphere's row hard and
//!   active): N = 20, 50, 100.
//!
//! Per problem: `rti` (preparation and feedback, repeated at the first update's state from the
//! cold start, as the chain bench) and `feedback` (the feedback alone: the QP copied into the
//! stage-wise storage and solved by the interior point, the step expanded); at N = 20 also the
//! dense backend's `rti_dense` for reference. Each problem prints its sizes, the interior
//! point's iterations in the first RTI and in a repeated one, and the flops of one Riccati
//! factorisation ([`RiccatiSolver::factor_flops`]), the dominant cost of one iteration.
//!
//! ```sh
//! cargo bench -p ocp-benches --bench ipm -- --warm-up-time 1 --measurement-time 3
//! ```

#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use ocp_benches::chain::*;
use ocp_benches::quadrotor::*;
use ocp_runtime::qp::{OcpQpDims, RiccatiSettings, RiccatiSolver};
use ocp_runtime::{Mpc, QpBackend, SqpOptions};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Flops of one Riccati factorisation on the stage-wise QP the structured backend builds:
/// stage 0 without states (`x_0` is eliminated), the last without controls.
fn factor_flops(n: usize, nx: usize, nu: usize, ng: usize) -> f64 {
    let mut dims = OcpQpDims::uniform(n, nx, nu, ng, ng);
    dims.nx[0] = 0;
    RiccatiSolver::new(&dims, RiccatiSettings::default()).factor_flops()
}

/// The group `{prefix}_n{N}` for the solvers made by `make` (one per backend), at the state
/// `x0`, with `rows` general rows per stage.
fn group<S: Mpc>(
    c: &mut Criterion,
    prefix: &str,
    make: impl Fn(SqpOptions) -> S,
    x0: &[f64],
    rows: usize,
) {
    let options = |qp, qp_block| SqpOptions {
        tol: 1e-6,
        max_iter: 100,
        qp,
        qp_block,
        ..Default::default()
    };
    let mut s = make(options(QpBackend::Riccati, 1));
    let (n, nx, nu) = (s.horizon(), s.nx(), s.nu());
    let name = format!("{prefix}_n{n}");
    s.rti_prepare();
    let first = s.rti_feedback(x0).expect("the first RTI");
    let mut later = first;
    for _ in 0..20 {
        s.rti_prepare();
        later = s.rti_feedback(x0).expect("a repeated RTI");
    }
    let flops = factor_flops(n, nx, nu, rows);
    eprintln!(
        "{name}: N {n}, NX {nx}, NU {nu}, {rows} rows per stage; interior-point iterations: \
         first RTI {}, repeated RTI {}; {:.3} Mflop per factorisation ({:.0} per stage)",
        first.qp_iterations,
        later.qp_iterations,
        flops * 1e-6,
        flops / n as f64,
    );
    let mut g = c.benchmark_group(&name);
    g.sample_size(20);
    g.bench_function("rti", |b| {
        b.iter(|| {
            s.rti_prepare();
            black_box(s.rti_feedback(x0).unwrap())
        })
    });
    g.bench_function("feedback", |b| {
        b.iter_custom(|iters| {
            let mut t = Duration::ZERO;
            for _ in 0..iters {
                s.rti_prepare();
                let t0 = Instant::now();
                black_box(s.rti_feedback(x0).unwrap());
                t += t0.elapsed();
            }
            t
        })
    });
    let rule = ocp_runtime::qp::riccati_block(nx, nu);
    eprintln!("{name}: the rule's block {rule}");
    for block in std::iter::once(0).chain(blocks()) {
        let mut p = make(options(QpBackend::Riccati, block));
        p.rti_prepare();
        let it = p.rti_feedback(x0).expect("the first RTI").qp_iterations;
        eprintln!("{name}: blocks of {block}: first RTI {it} iterations");
        let label = match block {
            0 => "rti_rule".to_string(),
            b => format!("rti_block{b}"),
        };
        g.bench_function(label, |b| {
            b.iter(|| {
                p.rti_prepare();
                black_box(p.rti_feedback(x0).unwrap())
            })
        });
    }
    if n == 20 {
        let mut d = make(options(QpBackend::Dense, 0));
        g.bench_function("rti_dense", |b| {
            b.iter(|| {
                d.rti_prepare();
                black_box(d.rti_feedback(x0).unwrap())
            })
        });
    }
    g.finish();
}

/// The block sizes of partial condensing to measure: `IPM_BLOCKS=2,4,8` (default none).
fn blocks() -> Vec<usize> {
    std::env::var("IPM_BLOCKS")
        .map(|v| v.split(',').filter_map(|b| b.trim().parse().ok()).collect())
        .unwrap_or_default()
}

macro_rules! soft_chain {
    ($c:expr, $p:ident) => {{
        let rest = rest_state::<$p, { $p::NX }, 3, { $p::NP }, { $p::NC }, { $p::NT }>(3);
        let x0 = initial_state(&rest, $p::discrete_dynamics);
        group(
            $c,
            "ipm_soft_chain_m3",
            |o| cold_solver_options($p::solver_with, o, &rest, &x0),
            &x0,
            3,
        );
    }};
}

macro_rules! quadrotor {
    ($c:expr, $p:ident) => {{
        let x0 = [0.0; 12];
        group(
            $c,
            "ipm_quadrotor",
            |o| cold_quadrotor_options($p::solver_with, o),
            &x0,
            1,
        );
    }};
}

fn ipm(c: &mut Criterion) {
    soft_chain!(c, SoftChainM3N20);
    soft_chain!(c, SoftChainM3N80);
    soft_chain!(c, SoftChainM3N160);
    quadrotor!(c, QuadrotorN20);
    quadrotor!(c, QuadrotorN50);
    quadrotor!(c, QuadrotorN100);
}

criterion_group!(benches, ipm);
criterion_main!(benches);

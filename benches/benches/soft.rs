//! The rule of `QpBackend::Auto` for soft problems: `Dense` against `Riccati`, per update, on
//! the chain of masses with the soft wall of acados' chain example on every free mass
//! (`SoftChain*`: M = 3, 5; N = 20, 40, 80, and 160 for M = 3) and on the paper's problems
//! with soft distance and obstacle rows (`Centralized3Soft`, `RobotSoft`), measured alternately
//! (both backends of one problem one after the other, one run):
//!
//! * `rti_*`: one real-time iteration (preparation and feedback), repeated at the first
//!   update's state from the cold start (the iterations that follow it at the same state, as
//!   the chain bench);
//! * `solve_*`: the first update's full SQP solve from the cold start.
//!
//! Each problem also prints its sizes, what `Auto` picks, and the first solve's iterations
//! and largest slack (the wall is active).
//!
//! ```sh
//! cargo bench -p ocp-benches --bench soft -- --warm-up-time 1 --measurement-time 3
//! ```

#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use ocp_benches::central::{first_update_robot_soft, first_update_soft};
use ocp_benches::chain::*;
use ocp_runtime::{HessianApprox, Problem, QpBackend, Solver, SqpOptions};
use std::hint::black_box;

const BACKENDS: [(&str, QpBackend); 2] =
    [("dense", QpBackend::Dense), ("riccati", QpBackend::Riccati)];

/// Prints the sizes, `Auto`'s choice and the first solve of `s` (made with `Auto`).
fn describe<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    name: &str,
    mut s: Solver<P, NX, NU, NP, NC, NT>,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let (dense, _) = s.export_qp().expect("the QP");
    let slacks = dense.n() - P::N * NU;
    // Every soft row of these problems has one finite side: one row of the dense QP each.
    let rows = dense.m();
    let auto = QpBackend::Auto.resolve_for(P::N, NX, NU, rows, HessianApprox::GaussNewton, true);
    let r = s.solve().expect("the first solve");
    eprintln!(
        "{name}: N {}, NX {NX}, NU {NU}, {rows} QP rows ({slacks} soft); Auto: {auto:?}; \
         first solve {:?} in {} iterations, largest slack {:.3e}",
        P::N,
        r.status,
        r.iterations,
        r.max_slack,
    );
}

fn chain<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>(
    c: &mut Criterion,
    m: usize,
    make: fn(SqpOptions) -> Solver<P, NX, NU, NP, NC, NT>,
    step: StageMap<NX, NU, NP>,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let name = format!("soft_chain_m{m}_n{}", P::N);
    let rest = rest_state::<P, NX, NU, NP, NC, NT>(m);
    let x0 = initial_state(&rest, step);
    describe(&name, cold_solver_with(make, QpBackend::Auto, &rest, &x0));
    let mut g = c.benchmark_group(&name);
    g.sample_size(20);
    for (label, qp) in BACKENDS {
        let mut s = cold_solver_with(make, qp, &rest, &x0);
        g.bench_function(format!("rti_{label}"), |b| {
            b.iter(|| {
                s.rti_prepare();
                black_box(s.rti_feedback(&x0).unwrap())
            })
        });
    }
    for (label, qp) in BACKENDS {
        g.bench_function(format!("solve_{label}"), |b| {
            b.iter_batched(
                || cold_solver_with(make, qp, &rest, &x0),
                |mut s| black_box(s.solve().unwrap()),
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

fn formation<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    c: &mut Criterion,
    name: &str,
    make: fn(SqpOptions) -> Solver<P, NX, NU, NP, NC, NT>,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let options = |qp| SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        qp,
        ..Default::default()
    };
    describe(name, make(options(QpBackend::Auto)));
    let mut g = c.benchmark_group(name);
    g.sample_size(20);
    for (label, qp) in BACKENDS {
        let mut s = make(options(qp));
        let x0 = s.state(0).to_vec();
        g.bench_function(format!("rti_{label}"), |b| {
            b.iter(|| {
                s.rti_prepare();
                black_box(s.rti_feedback(&x0).unwrap())
            })
        });
    }
    for (label, qp) in BACKENDS {
        g.bench_function(format!("solve_{label}"), |b| {
            b.iter_batched(
                || make(options(qp)),
                |mut s| black_box(s.solve().unwrap()),
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

fn soft(c: &mut Criterion) {
    formation(c, "soft_centralized3", first_update_soft);
    formation(c, "soft_robot", first_update_robot_soft);
    chain(
        c,
        3,
        SoftChainM3N20::solver_with,
        SoftChainM3N20::discrete_dynamics,
    );
    chain(
        c,
        3,
        SoftChainM3N40::solver_with,
        SoftChainM3N40::discrete_dynamics,
    );
    chain(
        c,
        3,
        SoftChainM3N80::solver_with,
        SoftChainM3N80::discrete_dynamics,
    );
    chain(
        c,
        3,
        SoftChainM3N160::solver_with,
        SoftChainM3N160::discrete_dynamics,
    );
    chain(
        c,
        5,
        SoftChainM5N20::solver_with,
        SoftChainM5N20::discrete_dynamics,
    );
    chain(
        c,
        5,
        SoftChainM5N40::solver_with,
        SoftChainM5N40::discrete_dynamics,
    );
    chain(
        c,
        5,
        SoftChainM5N80::solver_with,
        SoftChainM5N80::discrete_dynamics,
    );
}

criterion_group!(benches, soft);
criterion_main!(benches);

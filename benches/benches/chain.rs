//! The chain of masses (acados' benchmark) for M = 3, 5 free masses and N = 20, 40, 80: one
//! real-time iteration (preparation and feedback) near the closed loop's trajectory, and one
//! full SQP solve from the cold start (the closed loop's first update).

#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use ocp_benches::chain::*;
use ocp_runtime::{Problem, Solver, SqpOptions};
use std::hint::black_box;

fn bench<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>(
    c: &mut Criterion,
    m: usize,
    make: fn(SqpOptions) -> Solver<P, NX, NU, NP, NC, NT>,
    step: StageMap<NX, NU, NP>,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let rest = rest_state::<P, NX, NU, NP, NC, NT>(m);
    let x0 = initial_state(&rest, step);
    let mut g = c.benchmark_group(format!("chain_m{m}_n{}", P::N));
    g.sample_size(20);
    let mut s = cold_solver(make, &rest, &x0);
    // The first update's RTI, then the iterations that follow it at the same state.
    g.bench_function("rti", |b| {
        b.iter(|| {
            s.rti_prepare();
            black_box(s.rti_feedback(&x0).unwrap())
        })
    });
    g.bench_function("cold_solve", |b| {
        b.iter_batched(
            || cold_solver(make, &rest, &x0),
            |mut s| black_box(s.solve().unwrap()),
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

fn chain(c: &mut Criterion) {
    bench(c, 3, ChainM3N20::solver_with, ChainM3N20::discrete_dynamics);
    bench(c, 3, ChainM3N40::solver_with, ChainM3N40::discrete_dynamics);
    bench(c, 3, ChainM3N80::solver_with, ChainM3N80::discrete_dynamics);
    bench(c, 5, ChainM5N20::solver_with, ChainM5N20::discrete_dynamics);
    bench(c, 5, ChainM5N40::solver_with, ChainM5N40::discrete_dynamics);
    bench(c, 5, ChainM5N80::solver_with, ChainM5N80::discrete_dynamics);
}

criterion_group!(benches, chain);
criterion_main!(benches);

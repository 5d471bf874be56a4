//! A nonuniform grid against uniform ones on the formation's centralized closed loop (three
//! robots, 100 updates of 0.3 s, full SQP per update): the paper's 9 s in 30 uniform steps, 9 s
//! in 15 geometric steps, and 4.5 s in 15 uniform steps ([`ocp_benches::grid`]). Each
//! measurement is one whole closed loop from the start; the closed-loop costs, which do not
//! depend on the machine, are printed before the timings.

#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ocp_benches::grid::{self, GRIDS, UPDATES};
use std::hint::black_box;

fn closed_loops(c: &mut Criterion) {
    for (i, name) in GRIDS.iter().enumerate() {
        let run = grid::closed_loop(&mut *grid::solver(i));
        println!(
            "{name}: closed-loop cost {:.4}, largest distance to the reference at the end {:.4} m, {} updates not converged, median update {:?}",
            run.cost,
            run.final_error,
            run.failures,
            run.median()
        );
    }
    let mut g = c.benchmark_group("grid/closed_loop");
    g.throughput(Throughput::Elements(UPDATES as u64));
    g.sample_size(10);
    for (i, name) in GRIDS.iter().enumerate() {
        g.bench_function(*name, |b| {
            b.iter(|| black_box(grid::closed_loop(&mut *grid::solver(i)).cost))
        });
    }
    g.finish();
}

criterion_group!(benches, closed_loops);
criterion_main!(benches);

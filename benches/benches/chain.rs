//! The chain of masses (acados' benchmark) for M = 3, 5 free masses and N = 20, 40, 80: one
//! real-time iteration (preparation and feedback, and the preparation alone) near the closed
//! loop's trajectory, and one full SQP solve from the cold start (the closed loop's first
//! update).

#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use ocp_benches::chain::*;
use ocp_runtime::{Problem, Solver, SqpOptions};
use std::hint::black_box;

// The reference for M = 3, N = 80: the same problem with every spring force written out at each
// use (as the chain was written before `let`), in the same run, so that the cost of `let`
// (none expected: the expression graph shares repeated subexpressions either way) shows as a
// ratio.
::ocp_runtime::ocp! {
    /// The chain with 3 free masses and horizon 80, every spring force spelt out where it is used.
    pub problem ChainSpeltM3N80 {
        const NF = 3;            // free masses
        const LAST = NF - 1;       // index of the last free mass
        const NH = 80;             // horizon
        const D = 1.0;             // spring constant, N/m
        const L = 0.033;           // rest length, m
        const MASS = 0.033;        // kg
        const G = 9.81;
        const UMAX = 1.0;
        const QE = NF + 1;         // weight of the end position (the example's M + 1)
        const QN = 5.0;            // terminal factor 1/dt
        const R = 0.01;            // control weight
        states   [px, py, pz; NF];   // free masses' positions
        states   [ex, ey, ez];       // the end mass
        states   [vx, vy, vz; NF];   // free masses' velocities
        controls [ux, uy, uz];       // the end mass's velocity
        params   [rx, ry, rz; NF];   // rest positions of the free masses
        params   [rex, rey, rez];    // where the end should rest
        horizon  NH;
        dt       0.2;
        integrator rk4;

        dynamics {
            for i in 0..NF {
                dot(px[i]) = vx[i];
                dot(py[i]) = vy[i];
                dot(pz[i]) = vz[i];
            }
            dot(ex) = ux;
            dot(ey) = uy;
            dot(ez) = uz;
            // first free mass: its left spring is anchored at the origin
            for i in 0..1 {
                dot(vx[i]) = (D * (1.0 - L / sqrt(sq(px[i+1] - px[i]) + sq(py[i+1] - py[i]) + sq(pz[i+1] - pz[i]))) * (px[i+1] - px[i])
                            - D * (1.0 - L / sqrt(sq(px[i]) + sq(py[i]) + sq(pz[i]))) * px[i]) / MASS;
                dot(vy[i]) = (D * (1.0 - L / sqrt(sq(px[i+1] - px[i]) + sq(py[i+1] - py[i]) + sq(pz[i+1] - pz[i]))) * (py[i+1] - py[i])
                            - D * (1.0 - L / sqrt(sq(px[i]) + sq(py[i]) + sq(pz[i]))) * py[i]) / MASS;
                dot(vz[i]) = (D * (1.0 - L / sqrt(sq(px[i+1] - px[i]) + sq(py[i+1] - py[i]) + sq(pz[i+1] - pz[i]))) * (pz[i+1] - pz[i])
                            - D * (1.0 - L / sqrt(sq(px[i]) + sq(py[i]) + sq(pz[i]))) * pz[i]) / MASS - G;
            }
            // inner free masses: springs to both neighbours
            for i in 1..LAST {
                dot(vx[i]) = (D * (1.0 - L / sqrt(sq(px[i+1] - px[i]) + sq(py[i+1] - py[i]) + sq(pz[i+1] - pz[i]))) * (px[i+1] - px[i])
                            - D * (1.0 - L / sqrt(sq(px[i] - px[i-1]) + sq(py[i] - py[i-1]) + sq(pz[i] - pz[i-1]))) * (px[i] - px[i-1])) / MASS;
                dot(vy[i]) = (D * (1.0 - L / sqrt(sq(px[i+1] - px[i]) + sq(py[i+1] - py[i]) + sq(pz[i+1] - pz[i]))) * (py[i+1] - py[i])
                            - D * (1.0 - L / sqrt(sq(px[i] - px[i-1]) + sq(py[i] - py[i-1]) + sq(pz[i] - pz[i-1]))) * (py[i] - py[i-1])) / MASS;
                dot(vz[i]) = (D * (1.0 - L / sqrt(sq(px[i+1] - px[i]) + sq(py[i+1] - py[i]) + sq(pz[i+1] - pz[i]))) * (pz[i+1] - pz[i])
                            - D * (1.0 - L / sqrt(sq(px[i] - px[i-1]) + sq(py[i] - py[i-1]) + sq(pz[i] - pz[i-1]))) * (pz[i] - pz[i-1])) / MASS - G;
            }
            // last free mass: its right spring ends at the end mass
            for i in LAST..NF {
                dot(vx[i]) = (D * (1.0 - L / sqrt(sq(ex - px[i]) + sq(ey - py[i]) + sq(ez - pz[i]))) * (ex - px[i])
                            - D * (1.0 - L / sqrt(sq(px[i] - px[i-1]) + sq(py[i] - py[i-1]) + sq(pz[i] - pz[i-1]))) * (px[i] - px[i-1])) / MASS;
                dot(vy[i]) = (D * (1.0 - L / sqrt(sq(ex - px[i]) + sq(ey - py[i]) + sq(ez - pz[i]))) * (ey - py[i])
                            - D * (1.0 - L / sqrt(sq(px[i] - px[i-1]) + sq(py[i] - py[i-1]) + sq(pz[i] - pz[i-1]))) * (py[i] - py[i-1])) / MASS;
                dot(vz[i]) = (D * (1.0 - L / sqrt(sq(ex - px[i]) + sq(ey - py[i]) + sq(ez - pz[i]))) * (ez - pz[i])
                            - D * (1.0 - L / sqrt(sq(px[i] - px[i-1]) + sq(py[i] - py[i-1]) + sq(pz[i] - pz[i-1]))) * (pz[i] - pz[i-1])) / MASS - G;
            }
        }

        minimize {
            for i in 0..NF {
                stage += sq(px[i] - rx[i]) + sq(py[i] - ry[i]) + sq(pz[i] - rz[i])
                       + sq(vx[i]) + sq(vy[i]) + sq(vz[i]);
                terminal += QN * (sq(px[i] - rx[i]) + sq(py[i] - ry[i]) + sq(pz[i] - rz[i])
                                + sq(vx[i]) + sq(vy[i]) + sq(vz[i]));
            }
            stage += QE * (sq(ex - rex) + sq(ey - rey) + sq(ez - rez))
                   + R * (sq(ux) + sq(uy) + sq(uz));
            terminal += QN * QE * (sq(ex - rex) + sq(ey - rey) + sq(ez - rez));
        }

        subject_to {
            ux in -UMAX..=UMAX;
            uy in -UMAX..=UMAX;
            uz in -UMAX..=UMAX;
        }
    }
}

fn bench<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>(
    c: &mut Criterion,
    m: usize,
    make: fn(SqpOptions) -> Solver<P, NX, NU, NP, NC, NT>,
    step: StageMap<NX, NU, NP>,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    bench_named(c, &format!("chain_m{m}_n{}", P::N), m, make, step);
}

fn bench_named<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    c: &mut Criterion,
    name: &str,
    m: usize,
    make: fn(SqpOptions) -> Solver<P, NX, NU, NP, NC, NT>,
    step: StageMap<NX, NU, NP>,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let rest = rest_state::<P, NX, NU, NP, NC, NT>(m);
    let x0 = initial_state(&rest, step);
    let mut g = c.benchmark_group(name);
    g.sample_size(20);
    let mut s = cold_solver(make, &rest, &x0);
    // The first update's RTI, then the iterations that follow it at the same state; and the
    // preparation alone (linearisation and condensing).
    g.bench_function("rti_prepare", |b| b.iter(|| s.rti_prepare()));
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
    bench_named(
        c,
        "chain_m3_n80_spelt_out",
        3,
        ChainSpeltM3N80::solver_with,
        ChainSpeltM3N80::discrete_dynamics,
    );
    bench(c, 5, ChainM5N20::solver_with, ChainM5N20::discrete_dynamics);
    bench(c, 5, ChainM5N40::solver_with, ChainM5N40::discrete_dynamics);
    bench(c, 5, ChainM5N80::solver_with, ChainM5N80::discrete_dynamics);
}

criterion_group!(benches, chain);
criterion_main!(benches);

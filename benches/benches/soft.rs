//! The rule of `QpBackend::Auto` for soft problems: `Dense` against `Riccati`, per update, on
//! the chain of masses with the soft wall of acados' chain example on every free mass
//! (`SoftChain*`: M = 3, 5; N = 20, 40, 80, and 160 for M = 3), on the chain M = 3 with a
//! soft box on every free mass's position as well (`BoxChain*`, `box_chain_*`) or on its
//! position and velocity (`BoxVChain*`, `boxv_chain_*`; N = 20, 40, 80) and on the paper's problems
//! with soft distance and obstacle rows (`Centralized3Soft`, `RobotSoft`), measured alternately
//! (both backends of one problem one after the other, one run):
//!
//! * `rti_*`: one real-time iteration (preparation and feedback), repeated at the first
//!   update's state from the cold start (the iterations that follow it at the same state, as
//!   the chain bench);
//! * `solve_*`: the first update's full SQP solve from the cold start.
//!
//! Each problem also prints its sizes, what `Auto` picks, and the first solve's iterations
//! and largest slack; each chain also its largest excursions from rest (how near the boxes
//! are).
//!
//! ```sh
//! cargo bench -p ocp-benches --bench soft -- --warm-up-time 1 --measurement-time 3
//! ```

#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use ocp_benches::central::{first_update_robot_soft, first_update_soft};
use ocp_benches::chain::*;
use ocp_runtime::{
    ConstraintKind, HessianApprox, Mpc, Problem, QpBackend, SimpleBound, Solver, SqpOptions,
};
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
    // The rows as `Auto` counts them: every path row at the stages where it holds, but the
    // hard bounds on a control (simple bounds of the QP), and the terminal rows; a two-sided
    // row once (the dense QP has a soft one twice, a side each).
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
    let auto = QpBackend::Auto.resolve_for(P::N, NX, NU, rows, HessianApprox::GaussNewton, true);
    let r = s.solve().expect("the first solve");
    eprintln!(
        "{name}: N {}, NX {NX}, NU {NU}, {rows} QP rows ({slacks} soft, {} in the dense QP); \
         Auto: {auto:?}; first solve {:?} in {} iterations, largest slack {:.3e}",
        P::N,
        dense.m(),
        r.status,
        r.iterations,
        r.max_slack,
    );
}

/// Prints the largest `|p_i - r_i|` and `|v_i|` of the free masses over the trajectories of the
/// first real-time iteration and of the first solve (how near the box chains' boxes are).
fn excursions<S: Mpc>(
    name: &str,
    m: usize,
    make: impl Fn(SqpOptions) -> S,
    rest: &[f64],
    x0: &[f64],
) {
    let largest = |s: &dyn Mpc| {
        let (mut p, mut v) = (0.0_f64, 0.0_f64);
        for k in 0..=s.horizon() {
            let x = s.state(k);
            for i in 0..3 * m {
                p = p.max((x[i] - rest[i]).abs());
                v = v.max(x[3 * (m + 1) + i].abs());
            }
        }
        (p, v)
    };
    let mut s = cold_solver_with(&make, QpBackend::Auto, rest, x0);
    s.rti_prepare();
    s.rti_feedback(x0).expect("one real-time iteration");
    let (rp, rv) = largest(&s);
    let mut s = cold_solver_with(&make, QpBackend::Auto, rest, x0);
    s.solve().expect("the first solve");
    let (sp, sv) = largest(&s);
    eprintln!(
        "{name}: largest |p - r| {rp:.3} (RTI), {sp:.3} (solve); largest |v| {rv:.3}, {sv:.3}"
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
    chain_named(c, "soft_chain", m, make, step);
}

fn chain_named<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    c: &mut Criterion,
    kind: &str,
    m: usize,
    make: fn(SqpOptions) -> Solver<P, NX, NU, NP, NC, NT>,
    step: StageMap<NX, NU, NP>,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let name = format!("{kind}_m{m}_n{}", P::N);
    let rest = rest_state::<P, NX, NU, NP, NC, NT>(m);
    let x0 = initial_state(&rest, step);
    describe(&name, cold_solver_with(make, QpBackend::Auto, &rest, &x0));
    excursions(&name, m, make, &rest, &x0);
    backends(c, &name, |qp| cold_solver_with(make, qp, &rest, &x0), &x0);
}

/// The group `name`: one RTI at `x0` and the cold full solve, with each backend, the solver
/// made by `make`.
fn backends<S: Mpc>(c: &mut Criterion, name: &str, make: impl Fn(QpBackend) -> S, x0: &[f64]) {
    let mut g = c.benchmark_group(name);
    g.sample_size(20);
    for (label, qp) in BACKENDS {
        let mut s = make(qp);
        g.bench_function(format!("rti_{label}"), |b| {
            b.iter(|| {
                s.rti_prepare();
                black_box(s.rti_feedback(x0).unwrap())
            })
        });
    }
    for (label, qp) in BACKENDS {
        g.bench_function(format!("solve_{label}"), |b| {
            b.iter_batched(
                || make(qp),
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
    let s = make(options(QpBackend::Auto));
    let x0 = s.state(0).to_vec();
    describe(name, s);
    backends(c, name, |qp| make(options(qp)), &x0);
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
    let (boxp, boxpv) = ("box_chain", "boxv_chain");
    chain_named(
        c,
        boxp,
        3,
        BoxChainM3N20::solver_with,
        BoxChainM3N20::discrete_dynamics,
    );
    chain_named(
        c,
        boxp,
        3,
        BoxChainM3N40::solver_with,
        BoxChainM3N40::discrete_dynamics,
    );
    chain_named(
        c,
        boxp,
        3,
        BoxChainM3N80::solver_with,
        BoxChainM3N80::discrete_dynamics,
    );
    chain_named(
        c,
        boxpv,
        3,
        BoxVChainM3N20::solver_with,
        BoxVChainM3N20::discrete_dynamics,
    );
    chain_named(
        c,
        boxpv,
        3,
        BoxVChainM3N40::solver_with,
        BoxVChainM3N40::discrete_dynamics,
    );
    chain_named(
        c,
        boxpv,
        3,
        BoxVChainM3N80::solver_with,
        BoxVChainM3N80::discrete_dynamics,
    );
}

criterion_group!(benches, soft);
criterion_main!(benches);

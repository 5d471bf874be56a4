//! Generated model functions of the paper's centralized three-robot problem: the Jacobian
//! evaluation (`dynamics_sens`: one RK4 step and its sensitivities), the exact cost Hessian and
//! the constraint Jacobian, per stage and over the whole horizon of 30 stages.
//!
//! ```sh
//! cargo bench -p ocp-benches --bench model -- --warm-up-time 1 --measurement-time 3
//! ```
// `criterion_group!` defines an undocumented `pub fn`.
#![allow(missing_docs, non_snake_case)]

use criterion::{Criterion, criterion_group, criterion_main};
use formation::sim::straight_line;
use ocp_benches::central::{Centralized3, poses};
use ocp_runtime::Problem;
use ocp_runtime::nalgebra::{SMatrix, SVector};
use std::hint::black_box;

const NX: usize = 9;
const NU: usize = 6;
const NP: usize = 9;
const NC: usize = 21;
type P = Centralized3;
type X = SVector<f64, NX>;
type U = SVector<f64, NU>;
type Pv = SVector<f64, NP>;

/// The scenario's straight-line initial guess (docs/scenario.md) with small nonzero controls, so
/// that every stage is a different point.
fn horizon() -> (Vec<X>, Vec<U>, Pv) {
    let (x0, r) = poses();
    let n = <P as Problem<NX, NU, NP, NC, 0>>::N;
    let xs = (0..n)
        .map(|k| {
            let line = straight_line(&x0, &r, k);
            X::from_fn(|i, _| line[i] + 0.01 * (i as f64))
        })
        .collect();
    let us = (0..n)
        .map(|k| U::from_fn(|i, _| 0.3 + 0.01 * (k as f64) - 0.05 * (i as f64)))
        .collect();
    (xs, us, Pv::from(r))
}

fn per_stage(c: &mut Criterion) {
    let (xs, us, p) = horizon();
    let (x, u) = (xs[10], us[10]);
    let mut g = c.benchmark_group("centralized3/stage");

    // The generated functions write only the structurally nonzero entries: the buffers are
    // zeroed once, and the structural zeros stay zero across calls.
    let mut next = X::zeros();
    let mut A = SMatrix::<f64, NX, NX>::zeros();
    let mut B = SMatrix::<f64, NX, NU>::zeros();
    g.bench_function("dynamics_sens", |b| {
        b.iter(|| {
            P::dynamics_sens(
                black_box(&x),
                black_box(&u),
                black_box(&p),
                &mut next,
                &mut A,
                &mut B,
            );
            black_box((&next, &A, &B));
        })
    });

    let mut Q = SMatrix::<f64, NX, NX>::zeros();
    let mut S = SMatrix::<f64, NU, NX>::zeros();
    let mut R = SMatrix::<f64, NU, NU>::zeros();
    g.bench_function("stage_cost_hess", |b| {
        b.iter(|| {
            P::stage_cost_hess(
                black_box(&x),
                black_box(&u),
                black_box(&p),
                &mut Q,
                &mut S,
                &mut R,
            );
            black_box((&Q, &S, &R));
        })
    });

    let mut gv = SVector::<f64, NC>::zeros();
    let mut Cx = SMatrix::<f64, NC, NX>::zeros();
    let mut Cu = SMatrix::<f64, NC, NU>::zeros();
    g.bench_function("constraints_jac", |b| {
        b.iter(|| {
            P::constraints_jac(
                black_box(&x),
                black_box(&u),
                black_box(&p),
                &mut gv,
                &mut Cx,
                &mut Cu,
            );
            black_box((&gv, &Cx, &Cu));
        })
    });
    g.finish();
}

/// Per-stage buffers of the whole horizon, as a solver keeps them.
struct Stages {
    next: Vec<X>,
    A: Vec<SMatrix<f64, NX, NX>>,
    B: Vec<SMatrix<f64, NX, NU>>,
    Q: Vec<SMatrix<f64, NX, NX>>,
    S: Vec<SMatrix<f64, NU, NX>>,
    R: Vec<SMatrix<f64, NU, NU>>,
    g: Vec<SVector<f64, NC>>,
    Cx: Vec<SMatrix<f64, NC, NX>>,
    Cu: Vec<SMatrix<f64, NC, NU>>,
}

impl Stages {
    fn new(n: usize) -> Self {
        Self {
            next: vec![X::zeros(); n],
            A: vec![SMatrix::zeros(); n],
            B: vec![SMatrix::zeros(); n],
            Q: vec![SMatrix::zeros(); n],
            S: vec![SMatrix::zeros(); n],
            R: vec![SMatrix::zeros(); n],
            g: vec![SVector::zeros(); n],
            Cx: vec![SMatrix::zeros(); n],
            Cu: vec![SMatrix::zeros(); n],
        }
    }
}

fn whole_horizon(c: &mut Criterion) {
    let (xs, us, p) = horizon();
    let n = xs.len();
    let mut s = Stages::new(n);
    let mut g = c.benchmark_group("centralized3/horizon30");
    g.bench_function("dynamics_sens", |b| {
        b.iter(|| {
            for k in 0..n {
                P::dynamics_sens(&xs[k], &us[k], &p, &mut s.next[k], &mut s.A[k], &mut s.B[k]);
            }
            black_box(&s.A);
        })
    });
    g.bench_function("stage_cost_hess", |b| {
        b.iter(|| {
            for k in 0..n {
                P::stage_cost_hess(&xs[k], &us[k], &p, &mut s.Q[k], &mut s.S[k], &mut s.R[k]);
            }
            black_box(&s.Q);
        })
    });
    g.bench_function("constraints_jac", |b| {
        b.iter(|| {
            for k in 0..n {
                P::constraints_jac(&xs[k], &us[k], &p, &mut s.g[k], &mut s.Cx[k], &mut s.Cu[k]);
            }
            black_box(&s.Cx);
        })
    });
    g.bench_function("all_three", |b| {
        b.iter(|| {
            for k in 0..n {
                let (x, u) = (&xs[k], &us[k]);
                P::dynamics_sens(x, u, &p, &mut s.next[k], &mut s.A[k], &mut s.B[k]);
                P::stage_cost_hess(x, u, &p, &mut s.Q[k], &mut s.S[k], &mut s.R[k]);
                P::constraints_jac(x, u, &p, &mut s.g[k], &mut s.Cx[k], &mut s.Cu[k]);
            }
            black_box((&s.A, &s.Q, &s.Cx));
        })
    });
    g.finish();
}

criterion_group!(benches, per_stage, whole_horizon);
criterion_main!(benches);

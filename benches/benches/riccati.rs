//! The structured QP backend against the condensed dense one on the same stage-wise QPs:
//!
//! * chain-like QPs: `M` masses joined by springs in 3-D, the last end moved by a velocity
//!   control (`NX = 6 M + 3`, `NU = 3`, RK4, `dt = 0.2`, `|u| <= 1`), for `M = 3, 5` and
//!   `N = 20, 40, 80` (and 160 for the scaling), started from a displaced chain so that the control bounds are active;
//! * quadrotor-like QPs: the hover linearisation (12 states, 4 inputs, RK4, `dt = 0.05`,
//!   bounded inputs, one half-plane row on the position per stage, active), `N = 20, 50, 100`
//!   (and 200).
//!
//! Per QP: `riccati` (the interior point, cold), `dense` (condensing plus the dual active-set
//! solve, cold) and `condense` (the condensing alone). Then the first update of the paper's
//! centralized three-robot problem by full SQP with either backend. Last, the cost of soft rows
//! (`soft_*`): the quadrotor's wall row hard, soft with a large `l1` (the same solution), and
//! soft with the wall moved behind the start (infeasible when hard).
//!
//! ```sh
//! cargo bench -p ocp-benches --bench riccati -- --warm-up-time 1 --measurement-time 3
//! ```
// `criterion_group!` defines an undocumented `pub fn`.
#![allow(missing_docs, non_snake_case)]

use criterion::{Criterion, criterion_group, criterion_main};
use ocp_runtime::nalgebra::{DMatrix, DVector};
use ocp_runtime::qp::{
    ClarabelQpSettings, ClarabelQpSolver, Condenser, DenseQpSettings, DenseQpSolver, OcpQp,
    OcpQpDims, OcpQpSolution, QpSolution, RiccatiSettings, RiccatiSolver, SparseQpSolution,
};
use std::hint::black_box;
use std::time::Instant;

/// One RK4 step of `x' = Ac x + Bc u` with `u` held: `(A, B)`.
fn rk4(ac: &DMatrix<f64>, bc: &DMatrix<f64>, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = ac.nrows();
    let i = DMatrix::identity(n, n);
    let a2 = ac * ac;
    let a3 = &a2 * ac;
    let a4 = &a3 * ac;
    let a = &i + ac * h + &a2 * (h * h / 2.0) + &a3 * (h.powi(3) / 6.0) + a4 * (h.powi(4) / 24.0);
    let phi = &i * h + ac * (h * h / 2.0) + &a2 * (h.powi(3) / 6.0) + a3 * (h.powi(4) / 24.0);
    (a, phi * bc)
}

/// The chain: states `[p_1, v_1, ..., p_M, v_M, p_end]` (3-D each), control the end's velocity.
fn chain(m: usize, n: usize) -> OcpQp {
    let nx = 6 * m + 3;
    let (k, c) = (10.0, 0.5);
    let mut ac = DMatrix::zeros(nx, nx);
    let mut bc = DMatrix::zeros(nx, 3);
    let p = |i: usize| 6 * i; // position of mass i
    let v = |i: usize| 6 * i + 3;
    let end = 6 * m;
    for i in 0..m {
        for d in 0..3 {
            ac[(p(i) + d, v(i) + d)] = 1.0;
            ac[(v(i) + d, p(i) + d)] = -2.0 * k;
            ac[(v(i) + d, v(i) + d)] = -c;
            if i > 0 {
                ac[(v(i) + d, p(i - 1) + d)] = k;
            }
            let right = if i + 1 < m { p(i + 1) } else { end };
            ac[(v(i) + d, right + d)] = k;
        }
    }
    for d in 0..3 {
        bc[(end + d, d)] = 1.0;
    }
    let (a, b) = rk4(&ac, &bc, 0.2);
    let dims = OcpQpDims::uniform(n, nx, 3, 0, 0);
    let mut qp = OcpQp::new(&dims);
    let mut q = DMatrix::zeros(nx, nx);
    for i in 0..m {
        for d in 0..3 {
            q[(v(i) + d, v(i) + d)] = 1.0;
        }
    }
    for d in 0..3 {
        q[(end + d, end + d)] = 25.0;
    }
    for kk in 0..=n {
        qp.Q[kk] = q.clone();
        if kk < n {
            qp.A[kk] = a.clone();
            qp.B[kk] = b.clone();
            qp.R[kk] = DMatrix::identity(3, 3) * 0.1;
            qp.lbu[kk] = DVector::from_element(3, -1.0);
            qp.ubu[kk] = DVector::from_element(3, 1.0);
        }
    }
    let x0: Vec<f64> = (0..nx)
        .map(|i| {
            if i >= end {
                1.0
            } else {
                0.1 * ((i % 5) as f64 - 2.0)
            }
        })
        .collect();
    qp.fix_initial_state(&x0).unwrap();
    qp
}

/// The quadrotor: `[p, v, angles, rates]`, inputs `[thrust, torques]`.
fn quadrotor(n: usize) -> OcpQp {
    let (nx, nu, g) = (12, 4, 9.81);
    let mut ac = DMatrix::zeros(nx, nx);
    let mut bc = DMatrix::zeros(nx, nu);
    for d in 0..3 {
        ac[(d, 3 + d)] = 1.0;
        ac[(6 + d, 9 + d)] = 1.0;
        bc[(9 + d, 1 + d)] = 1.0 / [0.02, 0.02, 0.04][d];
    }
    ac[(3, 7)] = g;
    ac[(4, 6)] = -g;
    bc[(5, 0)] = 1.0 / 1.5;
    let (a, b) = rk4(&ac, &bc, 0.05);
    let dims = OcpQpDims::uniform(n, nx, nu, 1, 1);
    let mut qp = OcpQp::new(&dims);
    let mut q = DMatrix::zeros(nx, nx);
    for i in 0..nx {
        q[(i, i)] = if i < 3 { 10.0 } else { 0.1 };
    }
    for k in 0..=n {
        qp.Q[k] = q.clone();
        qp.q[k] =
            -&q * DVector::from_column_slice(&[2.0, 2.0, 1.0, 0., 0., 0., 0., 0., 0., 0., 0., 0.]);
        // a wall in front of the target: x + y <= 3
        qp.C[k][(0, 0)] = 1.0;
        qp.C[k][(0, 1)] = 1.0;
        qp.ug[k][0] = 3.0;
        if k < n {
            qp.A[k] = a.clone();
            qp.B[k] = b.clone();
            qp.R[k] = DMatrix::identity(nu, nu) * 0.1;
            qp.lbu[k] = DVector::from_column_slice(&[-5.0, -0.2, -0.2, -0.2]);
            qp.ubu[k] = DVector::from_column_slice(&[5.0, 0.2, 0.2, 0.2]);
        }
    }
    qp.fix_initial_state(&[0.0; 12]).unwrap();
    qp
}

/// Prints iterations, the flop count of a factorisation and the rate reached, and how far
/// both backends are from each other and from Clarabel.
fn describe(name: &str, qp: &OcpQp, ric: &mut RiccatiSolver, cond: &mut Condenser) {
    let mut sol = OcpQpSolution::new(&qp.dims);
    let it = ric.solve(qp, &mut sol).unwrap().iterations;
    let reps = 20;
    let t = Instant::now();
    for _ in 0..reps {
        ric.solve(qp, &mut sol).unwrap();
    }
    let per_solve = t.elapsed().as_secs_f64() / reps as f64;
    // predictor and corrector share one factorisation per iteration (plus one for polishing)
    let flops = ric.factor_flops() * (it + 1) as f64;
    cond.condense(qp);
    let (n, m) = (cond.qp.n(), cond.qp.m());
    let mut dense = DenseQpSolver::new(n, m, DenseQpSettings::default());
    let mut w = QpSolution::new(n, m);
    let dit = dense.solve(&cond.qp, &mut w).unwrap().iterations;
    let mut dsol = OcpQpSolution::new(&qp.dims);
    cond.expand(qp, &w, &mut dsol);
    let diff = sol
        .u
        .iter()
        .zip(&dsol.u)
        .map(|(a, b)| (a - b).abs().max())
        .fold(0.0, f64::max);
    let active = sol
        .u
        .iter()
        .flat_map(|u| u.iter())
        .filter(|v| (v.abs() - 1.0).abs() < 1e-7 || (v.abs() - 0.2).abs() < 1e-7)
        .count();
    let sp = qp.to_sparse();
    let mut z = SparseQpSolution::default();
    ClarabelQpSolver::new(ClarabelQpSettings::default())
        .solve(&sp, &mut z)
        .unwrap();
    let mut csol = OcpQpSolution::new(&qp.dims);
    qp.from_sparse(&z, &mut csol);
    let off = |s: &OcpQpSolution| {
        s.u.iter()
            .zip(&csol.u)
            .map(|(a, b)| (a - b).abs().max())
            .fold(0.0, f64::max)
    };
    eprintln!(
        "{name}: Riccati {it} iterations, {:.2} Mflop per factorisation, {:.2} GFLOP/s in \
         the factorisations (lower bound); dense {dit} active-set changes; {active} controls \
         on a bound; |u_riccati - u_dense| = {diff:.1e}; from Clarabel: Riccati {:.1e}, \
         dense {:.1e}",
        ric.factor_flops() / 1e6,
        flops / per_solve / 1e9,
        off(&sol),
        off(&dsol),
    );
}

fn riccati(c: &mut Criterion) {
    let mut g = c.benchmark_group("riccati");
    let mut cases: Vec<(String, OcpQp)> = Vec::new();
    for m in [3, 5] {
        for n in [20, 40, 80, 160] {
            cases.push((format!("chain_m{m}_n{n}"), chain(m, n)));
        }
    }
    for n in [20, 50, 100, 200] {
        cases.push((format!("quad_n{n}"), quadrotor(n)));
    }
    for (name, qp) in &cases {
        let mut ric = RiccatiSolver::new(&qp.dims, RiccatiSettings::default());
        let mut cond = Condenser::new(qp).unwrap();
        describe(name, qp, &mut ric, &mut cond);
        let mut sol = OcpQpSolution::new(&qp.dims);
        g.bench_function(format!("{name}_riccati"), |b| {
            b.iter(|| black_box(ric.solve(qp, &mut sol).unwrap()))
        });
        let (n, m) = (cond.qp.n(), cond.qp.m());
        let mut dense = DenseQpSolver::new(n, m, DenseQpSettings::default());
        let mut w = QpSolution::new(n, m);
        g.bench_function(format!("{name}_dense"), |b| {
            b.iter(|| {
                cond.condense(qp);
                black_box(dense.solve(&cond.qp, &mut w).unwrap())
            })
        });
        g.bench_function(format!("{name}_condense"), |b| {
            b.iter(|| cond.condense(black_box(qp)))
        });
    }
    g.finish();
}

/// The paper's centralized three-robot problem (N = 30, NX = 9, NU = 6, many rows): the first
/// update by full SQP with either backend.
fn central(c: &mut Criterion) {
    use criterion::BatchSize;
    use ocp_benches::central::first_update;
    use ocp_runtime::{QpBackend, SqpOptions};
    let mut g = c.benchmark_group("riccati");
    for (name, qp) in [("dense", QpBackend::Dense), ("riccati", QpBackend::Riccati)] {
        g.bench_function(format!("central3_first_update_{name}"), |b| {
            b.iter_batched(
                || {
                    first_update(SqpOptions {
                        tol: 1e-6,
                        max_iter: 1000,
                        qp,
                        ..Default::default()
                    })
                },
                |mut s| black_box(s.solve().unwrap()),
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

/// The quadrotor's wall row hard and soft, by the Riccati interior point: iterations and time
/// per iteration printed, a solve benched per variant.
fn soft(c: &mut Criterion) {
    let mut g = c.benchmark_group("riccati");
    for n in [50, 100] {
        let hard = quadrotor(n);
        let mut soft = hard.clone();
        for k in 0..=n {
            soft.soften(k, 0, 1e3, 1.0);
        }
        // the wall at x + y <= -0.5: the start (the origin) violates it
        let mut behind = soft.clone();
        for k in 0..=n {
            behind.ug[k][0] = -0.5;
        }
        for (variant, qp) in [("hard", &hard), ("soft", &soft), ("soft_violated", &behind)] {
            let mut ric = RiccatiSolver::new(&qp.dims, RiccatiSettings::default());
            let mut sol = OcpQpSolution::new(&qp.dims);
            let it = ric.solve(qp, &mut sol).unwrap().iterations;
            let reps = 20;
            let t = Instant::now();
            for _ in 0..reps {
                ric.solve(qp, &mut sol).unwrap();
            }
            let per = t.elapsed().as_secs_f64() / reps as f64;
            let smax = sol.s.iter().map(|s| s.amax()).fold(0.0, f64::max);
            eprintln!(
                "soft_quad_n{n}_{variant}: {it} iterations, {:.1} us per iteration, \
                 largest slack {smax:.3e}",
                per / it as f64 * 1e6
            );
            g.bench_function(format!("soft_quad_n{n}_{variant}"), |b| {
                b.iter(|| black_box(ric.solve(qp, &mut sol).unwrap()))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, riccati, central, soft);
criterion_main!(benches);

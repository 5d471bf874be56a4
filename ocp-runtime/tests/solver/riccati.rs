//! The Riccati interior point allocates nothing after construction (a counting global
//! allocator watches `RiccatiSolver::solve`, cold and warm started, with active bounds, state
//! bounds and general rows, so the polishing runs too; and with soft rows), and as the SQP's QP backend it gives
//! the solutions of the dense backend, in full SQP and in the real-time iteration.

use crate::counting;
use crate::models::{LqBox, UnicycleObs};
use ocp_runtime::{QpBackend, SolveStatus, SqpOptions};

use ocp_runtime::nalgebra::DMatrix;
use ocp_runtime::qp::{
    OcpQp, OcpQpDims, OcpQpSolution, PartialCondensingSolver, RiccatiSettings, RiccatiSolver,
};

/// Allocations made by `f` on this thread, after its result.
fn count<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let (n, r) = counting::allocations(f);
    (r, n)
}

/// Two double integrators coupled by a row, with force limits, a speed limit and a row bound.
fn qp(n: usize) -> OcpQp {
    let dims = OcpQpDims::uniform(n, 4, 2, 1, 0);
    let mut qp = OcpQp::new(&dims);
    let a1 = [[1.0, 0.1], [0.0, 1.0]];
    for k in 0..=n {
        qp.Q[k] = DMatrix::identity(4, 4);
        qp.Q[k][(1, 1)] = 0.0; // unweighted speed: a semidefinite Q
        if k < n {
            qp.R[k] = DMatrix::identity(2, 2) * 0.01;
            for b in 0..2 {
                for i in 0..2 {
                    for j in 0..2 {
                        qp.A[k][(2 * b + i, 2 * b + j)] = a1[i][j];
                    }
                }
                qp.B[k][(2 * b, b)] = 0.005;
                qp.B[k][(2 * b + 1, b)] = 0.1;
                qp.lbu[k][b] = -1.0;
                qp.ubu[k][b] = 1.0;
            }
            qp.C[k][(0, 0)] = 1.0;
            qp.C[k][(0, 2)] = -1.0;
            qp.lg[k][0] = -0.3;
            qp.ug[k][0] = 0.3;
        }
        if k > 0 {
            qp.lbx[k][1] = -0.55;
        }
    }
    qp.fix_initial_state(&[1.0, 0.0, 0.8, 0.2]).unwrap();
    qp
}

#[test]
fn solve_allocates_nothing() {
    let qp = qp(30);
    let mut s = RiccatiSolver::new(&qp.dims, RiccatiSettings::default());
    let mut sol = OcpQpSolution::new(&qp.dims);
    let (r, n) = count(|| s.solve(&qp, &mut sol));
    assert!(r.unwrap().iterations > 3);
    assert_eq!(n, 0, "cold solve allocated {n} times");
    assert!(
        (sol.u[0][0] + 1.0).abs() < 1e-9,
        "the force limit is active"
    );
    s.settings_mut().warm_start = true;
    let mut q2 = qp.clone();
    q2.fix_initial_state(&[0.9, -0.1, 0.7, 0.1]).unwrap();
    let (r, n) = count(|| s.solve(&q2, &mut sol));
    r.unwrap();
    assert_eq!(n, 0, "warm solve allocated {n} times");
    // an error allocates nothing either
    let mut bad = qp.clone();
    bad.lbu[3][0] = 2.0;
    let (r, n) = count(|| s.solve(&bad, &mut sol));
    assert!(r.is_err());
    assert_eq!(n, 0, "a failed solve allocated {n} times");
}

#[test]
fn soft_rows_allocate_nothing() {
    // the coupling row tightened so far that it cannot hold: soft, half with l2 = 0
    let mut qp = qp(30);
    for k in 0..30 {
        qp.lg[k][0] = -0.05;
        qp.ug[k][0] = 0.05;
        qp.soften(k, 0, 2.0, if k % 2 == 0 { 0.0 } else { 5.0 });
    }
    let mut hard = qp.clone();
    hard.soft.iter_mut().for_each(|s| s.fill(false));
    let mut s = RiccatiSolver::new(&qp.dims, RiccatiSettings::default());
    let mut sol = OcpQpSolution::new(&qp.dims);
    assert!(
        s.solve(&hard, &mut sol).is_err(),
        "the hard QP is infeasible"
    );
    let (r, n) = count(|| s.solve(&qp, &mut sol));
    assert!(r.unwrap().iterations > 3);
    assert_eq!(n, 0, "cold solve allocated {n} times");
    assert!(
        sol.s[0][0] > 0.1,
        "x_0 violates the row: s_0 = {}",
        sol.s[0][0]
    );
    assert!(
        (sol.lam_g[0][0].abs() - 2.0).abs() < 1e-9,
        "l2 = 0: |y| = l1 where s > 0"
    );
    s.settings_mut().warm_start = true;
    let mut q2 = qp.clone();
    q2.fix_initial_state(&[0.9, -0.1, 0.7, 0.1]).unwrap();
    let (r, n) = count(|| s.solve(&q2, &mut sol));
    r.unwrap();
    assert_eq!(n, 0, "warm solve allocated {n} times");
}

#[test]
fn partial_condensing_allocates_nothing() {
    // blocks of 4: the speed bounds of the inner stages become rows of the blocks
    let qp = qp(30);
    let mut s = PartialCondensingSolver::new(&qp, 4, RiccatiSettings::default()).unwrap();
    assert_eq!(s.condensed_dims().horizon(), 8);
    let mut sol = OcpQpSolution::new(&qp.dims);
    let (r, n) = count(|| s.solve(&qp, &mut sol));
    assert!(r.unwrap().iterations > 3);
    assert_eq!(n, 0, "solve allocated {n} times");
    let mut want = OcpQpSolution::new(&qp.dims);
    RiccatiSolver::new(&qp.dims, RiccatiSettings::default())
        .solve(&qp, &mut want)
        .unwrap();
    for k in 0..30 {
        assert!((&sol.u[k] - &want.u[k]).amax() < 1e-8, "stage {k}");
    }
    // soft rows, and an infeasible QP's error, allocate nothing either
    let mut soft = qp.clone();
    for k in 0..30 {
        soft.lg[k][0] = -0.05;
        soft.ug[k][0] = 0.05;
        soft.soften(k, 0, 2.0, 5.0);
    }
    let (r, n) = count(|| s.solve(&soft, &mut sol));
    r.unwrap();
    assert_eq!(n, 0, "soft solve allocated {n} times");
    let mut bad = qp.clone();
    bad.lbu[3][0] = 2.0;
    let (r, n) = count(|| s.solve(&bad, &mut sol));
    assert!(r.is_err());
    assert_eq!(n, 0, "a failed solve allocated {n} times");
}

/// A stage-wise QP with 33 states and 3 inputs (the large kernels' path), input bounds active.
fn large(n: usize) -> OcpQp {
    let (nx, nu) = (33, 3);
    let dims = OcpQpDims::uniform(n, nx, nu, 0, 0);
    let mut qp = OcpQp::new(&dims);
    let a = DMatrix::from_fn(nx, nx, |i, j| {
        let v = ((i * 31 + j * 17) % 13) as f64 / 13.0 - 0.5;
        if i == j { 0.9 + 0.1 * v } else { 0.05 * v }
    });
    let b = DMatrix::from_fn(nx, nu, |i, j| ((i + 3 * j) % 7) as f64 / 7.0 - 0.4);
    for k in 0..=n {
        qp.Q[k] = DMatrix::identity(nx, nx);
        if k < n {
            qp.A[k] = a.clone();
            qp.B[k] = b.clone();
            qp.R[k] = DMatrix::identity(nu, nu) * 0.1;
            for i in 0..nu {
                qp.lbu[k][i] = -0.1;
                qp.ubu[k][i] = 0.1;
            }
        }
    }
    let x0: Vec<f64> = (0..nx).map(|i| ((i % 5) as f64 - 2.0) * 0.8).collect();
    qp.fix_initial_state(&x0).unwrap();
    qp
}

#[test]
fn large_stages_allocate_nothing_and_agree_with_clarabel() {
    use ocp_runtime::qp::{ClarabelQpSettings, ClarabelQpSolver, SparseQpSolution};
    let qp = large(20);
    let mut s = RiccatiSolver::new(&qp.dims, RiccatiSettings::default());
    let mut sol = OcpQpSolution::new(&qp.dims);
    let (r, n) = count(|| s.solve(&qp, &mut sol));
    r.unwrap();
    assert_eq!(n, 0, "solve allocated {n} times");
    let active = sol
        .u
        .iter()
        .flat_map(|u| u.iter())
        .filter(|v| (v.abs() - 0.1).abs() < 1e-9);
    assert!(active.count() > 3, "input bounds active");
    let sp = qp.to_sparse();
    let mut z = SparseQpSolution::default();
    ClarabelQpSolver::new(ClarabelQpSettings::default())
        .solve(&sp, &mut z)
        .unwrap();
    let mut c = OcpQpSolution::new(&qp.dims);
    qp.from_sparse(&z, &mut c);
    for k in 0..=20 {
        assert!((&sol.x[k] - &c.x[k]).abs().max() < 1e-8, "x_{k}");
        assert!((&sol.u[k] - &c.u[k]).abs().max() < 1e-8, "u_{k}");
    }
    let (fr, fc) = (qp.objective(&sol), qp.objective(&c));
    assert!((fr - fc).abs() < 1e-8 * fc.abs());
}

fn sqp(qp: QpBackend) -> SqpOptions {
    SqpOptions {
        tol: 1e-9,
        max_iter: 200,
        qp,
        ..Default::default()
    }
}

fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= tol, "{what}[{i}]: {x} vs {y}");
    }
}

/// The unicycle after `iters` SQP iterations (or converged to `tol`): controls, states,
/// multipliers, objective.
fn unicycle(qp: QpBackend, iters: usize, tol: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, f64) {
    let mut s = UnicycleObs::solver_with(SqpOptions {
        tol,
        max_iter: iters,
        ..sqp(qp)
    });
    s.set_params(&[6.5, 4.0, 0.0]).unwrap();
    s.set_initial_state(&[1.0, 1.0, 0.0]).unwrap();
    let r = s.solve().unwrap();
    if iters > 100 {
        assert_eq!(r.status, SolveStatus::Converged, "{qp:?}: {r:?}");
    }
    let u = (0..UnicycleObs::N)
        .flat_map(|k| s.control(k).to_vec())
        .collect();
    let x = (0..=UnicycleObs::N)
        .flat_map(|k| s.state(k).to_vec())
        .collect();
    let mu = (0..=UnicycleObs::N)
        .flat_map(|k| s.constraint_multipliers(k).to_vec())
        .collect();
    (u, x, mu, s.objective())
}

#[test]
fn full_sqp_with_riccati_matches_dense_on_the_unicycle() {
    // the same iterates: every QP has the same solution
    for iters in [1, 2, 5] {
        let (ud, xd, md, fd) = unicycle(QpBackend::Dense, iters, 1e-12);
        let (ur, xr, mr, fr) = unicycle(QpBackend::Riccati, iters, 1e-12);
        assert_close("u", &ud, &ur, 1e-8);
        assert_close("x", &xd, &xr, 1e-8);
        assert_close("mu", &md, &mr, 1e-6);
        assert!((fd - fr).abs() <= 1e-8 * fd.abs(), "{iters}: {fd} vs {fr}");
    }
    // the same solution
    let (ud, xd, _, fd) = unicycle(QpBackend::Dense, 1000, 1e-7);
    let (ur, xr, _, fr) = unicycle(QpBackend::Riccati, 1000, 1e-7);
    assert_close("u", &ud, &ur, 1e-6);
    assert_close("x", &xd, &xr, 1e-6);
    assert!((fd - fr).abs() <= 1e-8 * fd.abs());
}

#[test]
fn rti_with_riccati_matches_dense() {
    // a linear-quadratic problem with active bounds: one RTI step is the QP's solution
    let x0 = [1.0, -0.5, 0.8, 0.3];
    let mut us = Vec::new();
    for qp in [QpBackend::Dense, QpBackend::Riccati] {
        let mut s = LqBox::solver_with(sqp(qp));
        s.set_initial_state(&[0.0; 4]).unwrap();
        s.rti_prepare();
        let r = s.rti_feedback(&x0).unwrap();
        assert_eq!(r.status, SolveStatus::RealTimeIteration);
        us.push(
            (0..LqBox::N)
                .flat_map(|k| s.control(k).to_vec())
                .collect::<Vec<_>>(),
        );
    }
    assert_close("u", &us[0], &us[1], 1e-8);
    // a closed loop of real-time iterations on the unicycle, shifted between updates
    let mut traj = Vec::new();
    for qp in [QpBackend::Dense, QpBackend::Riccati] {
        let mut s = UnicycleObs::solver_with(SqpOptions {
            tol: 1e-8,
            ..sqp(qp)
        });
        s.set_params(&[6.5, 4.0, 0.0]).unwrap();
        let mut x = [1.0, 1.0, 0.0];
        s.set_initial_state(&x).unwrap();
        s.solve().unwrap();
        let mut u_applied = Vec::new();
        for _ in 0..10 {
            let u = [s.control(0)[0], s.control(0)[1]];
            u_applied.extend_from_slice(&u);
            x = UnicycleObs::discrete_dynamics(&x, &u, &[6.5, 4.0, 0.0]);
            s.shift();
            s.rti_prepare();
            s.rti_feedback(&x).unwrap();
        }
        traj.push(u_applied);
    }
    assert_close("applied u", &traj[0], &traj[1], 1e-8);
}

#[test]
fn sqp_with_riccati_allocates_nothing() {
    let mut s = UnicycleObs::solver_with(sqp(QpBackend::Riccati));
    s.set_params(&[6.5, 4.0, 0.0]).unwrap();
    s.set_initial_state(&[1.0, 1.0, 0.0]).unwrap();
    let (r, n) = count(|| s.solve());
    r.unwrap();
    assert_eq!(n, 0, "solve allocated {n} times");
    let (_, n) = count(|| s.shift());
    assert_eq!(n, 0, "shift allocated {n} times");
    let (_, n) = count(|| s.rti_prepare());
    assert_eq!(n, 0, "rti_prepare allocated {n} times");
    let (r, n) = count(|| s.rti_feedback(&[1.1, 1.0, 0.05]));
    r.unwrap();
    assert_eq!(n, 0, "rti_feedback allocated {n} times");
}

#[test]
fn auto_resolves_by_the_dimensions_and_every_choice_can_be_forced() {
    use ocp_runtime::HessianApprox::{Exact, GaussNewton};
    for b in [QpBackend::Dense, QpBackend::Riccati, QpBackend::Clarabel] {
        assert_eq!(b.resolve(80, 33, 3, 0, GaussNewton), b);
    }
    assert_eq!(
        QpBackend::Auto.resolve(1000, 33, 3, 0, Exact),
        QpBackend::Dense
    );
    assert_eq!(QpBackend::default(), QpBackend::Auto);
    // the measured sides of the crossovers
    let auto = |n, nx, nu, rows| QpBackend::Auto.resolve(n, nx, nu, rows, GaussNewton);
    assert_eq!(auto(80, 21, 3, 0), QpBackend::Dense);
    assert_eq!(auto(160, 21, 3, 0), QpBackend::Riccati);
    assert_eq!(auto(80, 33, 3, 0), QpBackend::Dense);
    assert_eq!(auto(160, 33, 3, 0), QpBackend::Riccati);
    assert_eq!(auto(20, 12, 4, 21), QpBackend::Dense);
    assert_eq!(auto(50, 12, 4, 51), QpBackend::Riccati);
    // the paper's problem stays dense
    assert_eq!(auto(30, 9, 6, 450), QpBackend::Dense);
    // soft problems: the measured points of `prefers_riccati_soft` (the chain with its soft
    // wall, one row per free mass and stage; the paper's soft problems)
    let soft = |n, nx, nu, rows| QpBackend::Auto.resolve_for(n, nx, nu, rows, GaussNewton, true);
    for (n, nx, rows, want) in [
        (20, 21, 60, QpBackend::Riccati),
        (40, 21, 120, QpBackend::Riccati),
        (80, 21, 240, QpBackend::Riccati),
        (160, 21, 480, QpBackend::Riccati),
        (20, 33, 100, QpBackend::Riccati),
        (40, 33, 200, QpBackend::Riccati),
        (80, 33, 400, QpBackend::Riccati),
        // either side of the horizon bound, N NU = 0.5 (3 NX + 5 NU)
        (12, 21, 36, QpBackend::Dense),
        (13, 21, 39, QpBackend::Riccati),
        (18, 33, 90, QpBackend::Dense),
        (19, 33, 95, QpBackend::Riccati),
    ] {
        assert_eq!(soft(n, nx, 3, rows), want, "chain N = {n}, NX = {nx}");
    }
    // the chain M = 3 with the soft box on its positions (12 rows per stage) and on its
    // positions and velocities (21 rows per stage), and either side of the row bound
    for (n, rows, want) in [
        (20, 240, QpBackend::Riccati),
        (40, 480, QpBackend::Riccati),
        (80, 960, QpBackend::Riccati),
        (20, 420, QpBackend::Riccati),
        (40, 840, QpBackend::Riccati),
        (80, 1680, QpBackend::Riccati),
        (80, 3024, QpBackend::Riccati),
        (80, 3025, QpBackend::Dense),
    ] {
        assert_eq!(soft(n, 21, 3, rows), want, "box chain N = {n}, {rows} rows");
    }
    assert_eq!(soft(30, 9, 6, 450), QpBackend::Riccati, "Centralized3Soft");
    assert_eq!(soft(30, 3, 2, 180), QpBackend::Dense, "RobotSoft");
    // where the hard rule differs: the chain at N = 80 is dense when hard
    assert_eq!(auto(80, 21, 3, 0), QpBackend::Dense);
    assert_eq!(
        QpBackend::Auto.resolve_for(160, 21, 3, 480, Exact, true),
        QpBackend::Dense
    );
    assert_eq!(
        QpBackend::Auto.resolve_for(160, 21, 3, 0, GaussNewton, false),
        QpBackend::Riccati
    );
    let bad = SqpOptions {
        qp: QpBackend::Riccati,
        hessian: Exact,
        ..Default::default()
    };
    assert!(bad.validate().is_err());
}

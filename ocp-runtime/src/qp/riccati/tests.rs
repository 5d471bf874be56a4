//! The Riccati interior point against Clarabel, the condensed dense solver, the KKT conditions
//! and the closed-form LQR; infeasible and invalid data.

use super::*;
use crate::qp::{
    ClarabelQpSettings, ClarabelQpSolver, DenseQpSettings, DenseQpSolver, QpSolution,
    SparseQpSolution,
};
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

pub(super) const INF: f64 = f64::INFINITY;

pub(super) fn rmat(rng: &mut StdRng, r: usize, c: usize, s: f64) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| rng.gen_range(-s..s))
}

/// Options of the random QPs.
#[derive(Clone, Copy)]
pub(super) struct Gen {
    pub x0_fixed: bool,
    pub state_bounds: bool,
    pub rows: bool,
    pub psd_q: bool,
    pub varying_nx: bool,
}

/// A random stage-wise QP with a known feasible trajectory around which the bounds are set.
pub(super) fn random_qp(seed: u64, g: Gen) -> OcpQp {
    let mut rng = StdRng::seed_from_u64(seed);
    let n = rng.gen_range(1..7);
    let nxc = rng.gen_range(1..6);
    let nuc = rng.gen_range(1..4);
    let nx: Vec<usize> = (0..=n)
        .map(|_| {
            if g.varying_nx {
                rng.gen_range(1..6)
            } else {
                nxc
            }
        })
        .collect();
    let mut nu: Vec<usize> = (0..=n)
        .map(|_| {
            if g.varying_nx {
                rng.gen_range(1..4)
            } else {
                nuc
            }
        })
        .collect();
    nu[n] = 0;
    let ng: Vec<usize> = (0..=n)
        .map(|_| if g.rows { rng.gen_range(0..3) } else { 0 })
        .collect();
    let dims = OcpQpDims::new(nx.clone(), nu.clone(), ng.clone()).unwrap();
    let mut qp = OcpQp::new(&dims);
    for k in 0..=n {
        let (a, b) = (nx[k], nu[k]);
        let m = rmat(&mut rng, a + b, a + b, 1.0);
        let mut h = &m * m.transpose() / (a + b) as f64;
        if g.psd_q {
            // the states enter the cost through one direction only
            let v = rmat(&mut rng, a, 1, 1.0);
            h.view_mut((0, 0), (a, a)).copy_from(&(&v * v.transpose()));
            h.view_mut((a, 0), (b, a)).fill(0.0);
            h.view_mut((0, a), (a, b)).fill(0.0);
        } else {
            for i in 0..a {
                h[(i, i)] += 0.1;
            }
        }
        for i in a..a + b {
            h[(i, i)] += 0.5;
        }
        qp.Q[k] = h.view((0, 0), (a, a)).into_owned();
        qp.S[k] = h.view((a, 0), (b, a)).into_owned();
        qp.R[k] = h.view((a, a), (b, b)).into_owned();
        qp.q[k] = rmat(&mut rng, a, 1, 2.0).column(0).into_owned();
        qp.r[k] = rmat(&mut rng, b, 1, 2.0).column(0).into_owned();
        qp.C[k] = rmat(&mut rng, ng[k], a, 1.0);
        qp.D[k] = rmat(&mut rng, ng[k], b, 1.0);
    }
    let x0 = rmat(&mut rng, nx[0], 1, 1.0).column(0).into_owned();
    let mut x = x0.clone();
    for k in 0..=n {
        let u = rmat(&mut rng, nu[k], 1, 0.5).column(0).into_owned();
        let side = |v: f64, rng: &mut StdRng| {
            let lo = if rng.gen_bool(0.8) {
                v - rng.gen_range(0.0..0.6)
            } else {
                -INF
            };
            let hi = if rng.gen_bool(0.8) {
                v + rng.gen_range(0.0..0.6)
            } else {
                INF
            };
            (lo, hi)
        };
        for i in 0..nu[k] {
            (qp.lbu[k][i], qp.ubu[k][i]) = side(u[i], &mut rng);
        }
        if k == 0 {
            if g.x0_fixed {
                qp.fix_initial_state(x0.as_slice()).unwrap();
            } else {
                for i in 0..nx[0] {
                    (qp.lbx[0][i], qp.ubx[0][i]) = side(x[i], &mut rng);
                }
            }
        } else if g.state_bounds {
            for i in 0..nx[k] {
                if rng.gen_bool(0.6) {
                    (qp.lbx[k][i], qp.ubx[k][i]) = side(x[i], &mut rng);
                }
            }
        }
        let c = &qp.C[k] * &x + &qp.D[k] * &u;
        for i in 0..ng[k] {
            (qp.lg[k][i], qp.ug[k][i]) = side(c[i], &mut rng);
        }
        if k < n {
            let a =
                rmat(&mut rng, nx[k + 1], nx[k], 0.6) + DMatrix::identity(nx[k + 1], nx[k]) * 0.8;
            qp.A[k] = a;
            qp.B[k] = rmat(&mut rng, nx[k + 1], nu[k], 1.0);
            qp.b[k] = rmat(&mut rng, nx[k + 1], 1, 0.2).column(0).into_owned();
            x = &qp.A[k] * &x + &qp.B[k] * &u + &qp.b[k];
        }
    }
    qp
}

pub(super) fn riccati(qp: &OcpQp) -> Result<(OcpQpSolution, usize), QpError> {
    let mut s = RiccatiSolver::new(&qp.dims, RiccatiSettings::default());
    let mut sol = OcpQpSolution::new(&qp.dims);
    s.solve(qp, &mut sol).map(|st| (sol, st.iterations))
}

pub(super) fn clarabel(qp: &OcpQp) -> Result<OcpQpSolution, QpError> {
    let sp = qp.to_sparse();
    let mut z = SparseQpSolution::default();
    ClarabelQpSolver::new(ClarabelQpSettings::default()).solve(&sp, &mut z)?;
    let mut sol = OcpQpSolution::new(&qp.dims);
    qp.from_sparse(&z, &mut sol);
    Ok(sol)
}

fn dense(qp: &OcpQp) -> Result<OcpQpSolution, QpError> {
    let mut c = Condenser::new(qp)?;
    c.condense(qp);
    let (n, m) = (c.qp.n(), c.qp.m());
    let mut w = QpSolution::new(n, m);
    DenseQpSolver::new(n, m, DenseQpSettings::default()).solve(&c.qp, &mut w)?;
    let mut sol = OcpQpSolution::new(&qp.dims);
    c.expand(qp, &w, &mut sol);
    Ok(sol)
}

pub(super) fn max_diff(a: &[DVector<f64>], b: &[DVector<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs().max() / (1.0 + x.abs().max()))
        .fold(0.0, f64::max)
}

/// Largest violation of stationarity (with the module's signs) and of the dynamics at stage
/// `k`: the part of the KKT conditions that soft rows do not change.
pub(super) fn stage_residual(qp: &OcpQp, s: &OcpQpSolution, k: usize) -> f64 {
    let n = qp.dims.horizon();
    let mut worst: f64 = 0.0;
    let (x, u) = (&s.x[k], &s.u[k]);
    let mut gu = &qp.R[k] * u + &qp.S[k] * x + &qp.r[k] + &s.lam_u[k];
    let mut gx = &qp.Q[k] * x + qp.S[k].transpose() * u + &qp.q[k] + &s.lam_x[k];
    gu += qp.D[k].transpose() * &s.lam_g[k];
    gx += qp.C[k].transpose() * &s.lam_g[k];
    if k < n {
        gu += qp.B[k].transpose() * &s.pi[k];
        gx += qp.A[k].transpose() * &s.pi[k];
        let d = &qp.A[k] * x + &qp.B[k] * u + &qp.b[k] - &s.x[k + 1];
        worst = worst.max(d.abs().max());
    }
    if k > 0 {
        gx -= &s.pi[k - 1];
    }
    worst = worst.max(gu.abs().max()).max(gx.abs().max());
    worst
}

/// Largest violation of stationarity (with the module's signs), feasibility, complementarity
/// and multiplier sign.
pub(super) fn kkt(qp: &OcpQp, s: &OcpQpSolution) -> f64 {
    let n = qp.dims.horizon();
    let mut worst: f64 = 0.0;
    for k in 0..=n {
        worst = worst.max(stage_residual(qp, s, k));
        let (x, u) = (&s.x[k], &s.u[k]);
        let c = &qp.C[k] * x + &qp.D[k] * u;
        let groups = [
            (u, &qp.lbu[k], &qp.ubu[k], &s.lam_u[k]),
            (x, &qp.lbx[k], &qp.ubx[k], &s.lam_x[k]),
            (&c, &qp.lg[k], &qp.ug[k], &s.lam_g[k]),
        ];
        for (v, lo, hi, y) in groups {
            for i in 0..v.len() {
                worst = worst.max(lo[i] - v[i]).max(v[i] - hi[i]);
                if lo[i] == hi[i] {
                    continue;
                }
                // complementarity and sign
                if y[i] > 0.0 {
                    worst = worst.max((y[i] * (hi[i] - v[i])).min(y[i]));
                } else if y[i] < 0.0 {
                    worst = worst.max((-y[i] * (v[i] - lo[i])).min(-y[i]));
                }
            }
        }
    }
    worst
}

fn compare_all(seed: u64, g: Gen, with_dense: bool) -> usize {
    let qp = random_qp(seed, g);
    let (r, it) = riccati(&qp).unwrap_or_else(|e| panic!("seed {seed}: Riccati failed: {e}"));
    let c = clarabel(&qp).unwrap();
    let k = kkt(&qp, &r);
    assert!(k < 1e-8, "seed {seed}: KKT residual {k:e}");
    let dx = max_diff(&r.x, &c.x);
    let du = max_diff(&r.u, &c.u);
    assert!(
        dx < 1e-8 && du < 1e-8,
        "seed {seed}: x {dx:e}, u {du:e} from Clarabel"
    );
    let (fr, fc) = (qp.objective(&r), qp.objective(&c));
    assert!(
        (fr - fc).abs() <= 1e-8 * (1.0 + fc.abs()),
        "seed {seed}: objective {fr} vs {fc}"
    );
    let dpi = max_diff(&r.pi, &c.pi);
    assert!(dpi < 1e-6, "seed {seed}: pi {dpi:e} from Clarabel");
    if with_dense {
        let d = dense(&qp).unwrap();
        let dx = max_diff(&r.x, &d.x);
        let du = max_diff(&r.u, &d.u);
        assert!(
            dx < 1e-8 && du < 1e-8,
            "seed {seed}: x {dx:e}, u {du:e} from Dense"
        );
    }
    it
}

pub(super) const ALL: Gen = Gen {
    x0_fixed: true,
    state_bounds: true,
    rows: true,
    psd_q: false,
    varying_nx: false,
};

#[test]
fn random_qps_agree_with_clarabel_and_dense() {
    let mut iters = 0;
    for seed in 0..60 {
        iters = iters.max(compare_all(seed, ALL, true));
    }
    assert!(iters <= 30, "up to {iters} iterations");
}

#[test]
fn semidefinite_state_weights() {
    for seed in 100..130 {
        compare_all(seed, Gen { psd_q: true, ..ALL }, true);
    }
}

#[test]
fn free_initial_state_and_varying_sizes() {
    for seed in 200..240 {
        compare_all(
            seed,
            Gen {
                x0_fixed: false,
                varying_nx: true,
                ..ALL
            },
            false,
        );
        compare_all(
            seed + 1000,
            Gen {
                varying_nx: true,
                ..ALL
            },
            true,
        );
    }
}

#[test]
fn input_bounds_only() {
    for seed in 300..330 {
        compare_all(
            seed,
            Gen {
                state_bounds: false,
                rows: false,
                ..ALL
            },
            true,
        );
    }
}

/// The QP with `x_0` (fixed, stage 0 without rows) folded into `b_0` and `r_0`: `nx_0 = 0`.
pub(super) fn fold_initial_state(qp: &OcpQp) -> OcpQp {
    let mut qp = qp.clone();
    let d = &qp.dims;
    let dims = OcpQpDims::new(
        std::iter::once(0)
            .chain(d.nx[1..].iter().copied())
            .collect(),
        d.nu.clone(),
        std::iter::once(0)
            .chain(d.ng[1..].iter().copied())
            .collect(),
    )
    .unwrap();
    let x0 = qp.lbx[0].clone();
    qp.b[0] += &qp.A[0] * &x0;
    let mut q2 = OcpQp::new(&dims);
    q2.A = qp.A.clone();
    q2.A[0] = DMatrix::zeros(dims.nx[1], 0);
    q2.B = qp.B.clone();
    q2.b = qp.b.clone();
    q2.r = qp.r.clone();
    q2.R = qp.R.clone();
    q2.lbu = qp.lbu.clone();
    q2.ubu = qp.ubu.clone();
    for k in 1..=dims.horizon() {
        q2.Q[k] = qp.Q[k].clone();
        q2.S[k] = qp.S[k].clone();
        q2.q[k] = qp.q[k].clone();
        q2.C[k] = qp.C[k].clone();
        q2.D[k] = qp.D[k].clone();
        q2.lg[k] = qp.lg[k].clone();
        q2.ug[k] = qp.ug[k].clone();
        q2.lbx[k] = qp.lbx[k].clone();
        q2.ubx[k] = qp.ubx[k].clone();
    }
    // the stage-0 cross term and rows in x_0 become linear terms in u_0
    q2.r[0] += &qp.S[0] * &x0;
    q2.S[0] = DMatrix::zeros(dims.nu[0], 0);
    q2
}

#[test]
fn no_initial_state_variable() {
    // nx_0 = 0: x_0 folded into b_0
    let qp = random_qp(7, ALL);
    let q2 = fold_initial_state(&qp);
    let (r, _) = riccati(&q2).unwrap();
    let c = clarabel(&q2).unwrap();
    assert!(max_diff(&r.u, &c.u) < 1e-8);
    // the same controls as the QP with x_0 fixed, when stage 0 has no rows
    if qp.dims.ng[0] == 0 {
        let (r1, _) = riccati(&qp).unwrap();
        assert!(max_diff(&r.u, &r1.u) < 1e-8);
    }
}

#[test]
fn unconstrained_lqr_matches_closed_form() {
    let (n, nx, nu) = (12, 4, 2);
    let mut rng = StdRng::seed_from_u64(5);
    let dims = OcpQpDims::uniform(n, nx, nu, 0, 0);
    let mut qp = OcpQp::new(&dims);
    let a = rmat(&mut rng, nx, nx, 0.5) + DMatrix::identity(nx, nx);
    let b = rmat(&mut rng, nx, nu, 1.0);
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 0.0, 2.0, 0.5]));
    let r = DMatrix::identity(nu, nu) * 0.3;
    for k in 0..=n {
        qp.Q[k] = q.clone();
        if k < n {
            qp.R[k] = r.clone();
            qp.A[k] = a.clone();
            qp.B[k] = b.clone();
        }
    }
    qp.Q[n] = DMatrix::identity(nx, nx) * 5.0;
    let x0 = [1.0, -1.0, 0.5, 2.0];
    qp.fix_initial_state(&x0).unwrap();
    let (sol, it) = riccati(&qp).unwrap();
    assert_eq!(it, 1, "an unconstrained QP is one Newton step");
    // closed form: P_N = Q_N, K_k = -(R + B'PB)^-1 B'PA, P_k = Q + A'PA + A'PB K
    let mut p = qp.Q[n].clone();
    let mut gains = vec![DMatrix::zeros(nu, nx); n];
    for k in (0..n).rev() {
        let re = &r + b.transpose() * &p * &b;
        let kk = -re
            .clone()
            .cholesky()
            .unwrap()
            .solve(&(b.transpose() * &p * &a));
        p = &q + a.transpose() * &p * &a + a.transpose() * &p * &b * &kk;
        gains[k] = kk;
    }
    let mut x = DVector::from_column_slice(&x0);
    let mut cost = 0.0;
    for k in 0..n {
        let u = &gains[k] * &x;
        assert!((&u - &sol.u[k]).abs().max() < 1e-10, "u_{k}");
        assert!((&x - &sol.x[k]).abs().max() < 1e-10, "x_{k}");
        cost += 0.5 * (x.dot(&(&q * &x)) + u.dot(&(&r * &u)));
        x = &a * &x + &b * &u;
    }
    cost += 0.5 * x.dot(&(&qp.Q[n] * &x));
    let v0 = 0.5 * DVector::from_column_slice(&x0).dot(&(&p * DVector::from_column_slice(&x0)));
    assert!((cost - v0).abs() < 1e-9 * v0);
    assert!((qp.objective(&sol) - v0).abs() < 1e-9 * v0);
}

/// A double integrator pushed hard: the control bound and a state bound are active.
pub(super) fn double_integrator(n: usize) -> OcpQp {
    let dims = OcpQpDims::uniform(n, 2, 1, 0, 0);
    let mut qp = OcpQp::new(&dims);
    for k in 0..=n {
        qp.Q[k] = DMatrix::identity(2, 2);
        if k < n {
            qp.R[k] = DMatrix::identity(1, 1) * 0.01;
            qp.A[k] = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.0, 1.0]);
            qp.B[k] = DMatrix::from_row_slice(2, 1, &[0.005, 0.1]);
            qp.lbu[k][0] = -1.0;
            qp.ubu[k][0] = 1.0;
        }
        if k > 0 {
            qp.lbx[k][1] = -0.55; // speed limit
        }
    }
    qp.fix_initial_state(&[1.0, 0.0]).unwrap();
    qp
}

#[test]
fn active_control_and_state_bounds() {
    let qp = double_integrator(30);
    let (s, _) = riccati(&qp).unwrap();
    assert!(kkt(&qp, &s) < 1e-9);
    assert!(
        (s.u[0][0] + 1.0).abs() < 1e-9,
        "full braking: {}",
        s.u[0][0]
    );
    assert!(s.lam_u[0][0] < -1e-3, "lower side active: y < 0");
    let on_limit = (1..=30)
        .filter(|&k| (s.x[k][1] + 0.55).abs() < 1e-8)
        .count();
    assert!(on_limit >= 2, "the speed limit is active");
    assert!((1..=30).all(|k| s.lam_x[k][1] <= 1e-12));
    let c = clarabel(&qp).unwrap();
    let d = dense(&qp).unwrap();
    assert!(max_diff(&s.x, &c.x) < 1e-8 && max_diff(&s.u, &c.u) < 1e-8);
    let (dlx, dlu) = (max_diff(&s.lam_x, &c.lam_x), max_diff(&s.lam_u, &c.lam_u));
    assert!(
        dlx < 1e-6 && dlu < 1e-6,
        "multipliers: x {dlx:e}, u {dlu:e}"
    );
    assert!(max_diff(&s.x, &d.x) < 1e-8 && max_diff(&s.u, &d.u) < 1e-8);
}

#[test]
fn infeasible_qp_is_an_error() {
    // the speed limit cannot be met from a start at speed 1 with |u| <= 1 within one step
    let mut qp = double_integrator(10);
    qp.fix_initial_state(&[0.0, 1.0]).unwrap();
    qp.ubx[1][1] = 0.5;
    assert_eq!(riccati(&qp).unwrap_err(), QpError::Infeasible);
    assert!(clarabel(&qp).is_err());
    // crossing bounds
    let mut qp = double_integrator(5);
    qp.lbu[2][0] = 2.0;
    assert_eq!(riccati(&qp).unwrap_err(), QpError::Infeasible);
}

#[test]
fn invalid_data_is_an_error() {
    let mut qp = double_integrator(5);
    qp.A[1][(0, 0)] = f64::NAN;
    assert!(matches!(
        riccati(&qp),
        Err(QpError::NonFinite { what: "A" })
    ));
    let mut qp = double_integrator(5);
    qp.q[2] = DVector::zeros(3);
    assert!(matches!(
        riccati(&qp),
        Err(QpError::DimensionMismatch { .. })
    ));
    let qp = double_integrator(5);
    let mut s = RiccatiSolver::new(
        &OcpQpDims::uniform(4, 2, 1, 0, 0),
        RiccatiSettings::default(),
    );
    let mut sol = OcpQpSolution::new(&qp.dims);
    assert!(s.solve(&qp, &mut sol).is_err());
    // a negative definite control Hessian
    let mut qp = double_integrator(5);
    qp.R[1][(0, 0)] = -10.0;
    qp.lbu[1][0] = -INF;
    qp.ubu[1][0] = INF;
    assert_eq!(riccati(&qp).unwrap_err(), QpError::NotConvex);
}

#[test]
fn warm_start_from_a_neighbouring_qp() {
    let qp = double_integrator(30);
    let mut s = RiccatiSolver::new(&qp.dims, RiccatiSettings::default());
    let mut sol = OcpQpSolution::new(&qp.dims);
    let cold = s.solve(&qp, &mut sol).unwrap().iterations;
    s.settings_mut().warm_start = true;
    let mut q2 = qp.clone();
    q2.fix_initial_state(&[0.98, -0.05]).unwrap();
    let warm = s.solve(&q2, &mut sol).unwrap().iterations;
    assert!(kkt(&q2, &sol) < 1e-9);
    let (r2, cold2) = riccati(&q2).unwrap();
    assert!(max_diff(&r2.u, &sol.u) < 1e-8);
    eprintln!("iterations: cold {cold} / {cold2}, warm {warm}");
    // from zero, slacks and multipliers near the boundary (the real-time iteration's start)
    s.settings_mut().warm_primal = false;
    let mut q3 = qp.clone();
    q3.fix_initial_state(&[1.02, 0.05]).unwrap();
    let warm3 = s.solve(&q3, &mut sol).unwrap().iterations;
    assert!(kkt(&q3, &sol) < 1e-9);
    let (r3, cold3) = riccati(&q3).unwrap();
    assert!(max_diff(&r3.u, &sol.u) < 1e-8);
    eprintln!("iterations from zero: cold {cold3}, warm {warm3}");
}

/// The previous solution's active set as the guess: a neighbouring QP with the same active set
/// is solved on it with no interior-point iteration, to the interior point's solution; one
/// whose active set moved (the speed limit no longer reached, or reached at other stages) is
/// rejected and solved by the interior point, with the same solution as from the cold start.
#[test]
fn the_last_active_set_solves_a_neighbouring_qp_or_is_rejected() {
    let qp = double_integrator(30);
    let settings = RiccatiSettings {
        warm_start: true,
        warm_primal: false,
        warm_dual: true,
        guess_active: true,
        ..RiccatiSettings::default()
    };
    let mut s = RiccatiSolver::new(&qp.dims, settings);
    let mut sol = OcpQpSolution::new(&qp.dims);
    assert!(s.solve(&qp, &mut sol).unwrap().iterations > 0);
    // the same active set (full braking, the speed limit), a start moved a little
    let mut near = qp.clone();
    near.fix_initial_state(&[1.001, 0.0]).unwrap();
    let guessed = s.solve(&near, &mut sol).unwrap().iterations;
    assert_eq!(guessed, 0, "solved on the last active set");
    assert!(kkt(&near, &sol) < 1e-9);
    let (cold, _) = riccati(&near).unwrap();
    assert!(max_diff(&cold.u, &sol.u) < 1e-8 && max_diff(&cold.x, &sol.x) < 1e-8);
    assert!(max_diff(&cold.lam_u, &sol.lam_u) < 1e-6);
    // at rest nothing is active: the guess is wrong and the interior point takes over
    let mut rest = qp.clone();
    rest.fix_initial_state(&[0.0, 0.0]).unwrap();
    assert!(s.solve(&rest, &mut sol).unwrap().iterations > 0);
    assert!(kkt(&rest, &sol) < 1e-9);
    let (cold, _) = riccati(&rest).unwrap();
    assert!(max_diff(&cold.u, &sol.u) < 1e-8);
    // and its empty active set then holds for the next QP at rest
    assert_eq!(s.solve(&rest, &mut sol).unwrap().iterations, 0);
    assert!(kkt(&rest, &sol) < 1e-9);
}

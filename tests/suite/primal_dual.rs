//! The MPC warm start is primal-dual: `shift()` moves the multipliers with the trajectory and
//! `set_initial_state` keeps them, so an update whose shifted point already meets the
//! tolerance takes no QP, even on unstable dynamics (where multipliers recomputed backwards
//! from the control gradient carry the shifted tail's error through the products of the
//! dynamics). Every `Converged` is checked against the KKT conditions evaluated here, by
//! finite differences, with the multipliers the solver hands back.

use ocp_runtime::nalgebra::SVector;
use ocp_runtime::{Problem, QpBackend, SolveStatus, Solver, SqpOptions, ocp};

ocp! {
    /// An inverted pendulum held upright (unstable: the open-loop map grows by about 1.17
    /// per interval), torque bounded.
    pub problem Pendulum {
        states [th, w];
        controls [tau];
        horizon 80;
        dt 0.05;
        dynamics {
            dot(th) = w;
            dot(w) = 10.0 * sin(th) + tau;
        }
        minimize {
            stage += 10.0 * sq(th) + 0.1 * sq(w) + 0.01 * sq(tau);
            terminal += 100.0 * sq(th) + 10.0 * sq(w);
        }
        subject_to {
            tau in -6.0..=6.0;
        }
    }
}

const TOL: f64 = 1e-6;

fn options() -> SqpOptions {
    SqpOptions {
        tol: TOL,
        max_iter: 200,
        ..Default::default()
    }
}

/// Central finite-difference gradient of `f` at `z`.
fn gradient<const M: usize>(z: &SVector<f64, M>, f: impl Fn(&SVector<f64, M>) -> f64) -> [f64; M] {
    let mut g = [0.0; M];
    for i in 0..M {
        let h = 1e-6 * z[i].abs().max(1.0);
        let (mut a, mut b) = (*z, *z);
        a[i] += h;
        b[i] -= h;
        g[i] = (f(&a) - f(&b)) / (2.0 * h);
    }
    g
}

fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// The KKT residual `(stationarity, feasibility, complementarity)` of the solver's point with
/// its multipliers, from the model's values alone: the gradient of the Lagrangian
/// `cost + sum lam_k' (F(x_{k-1}, u_{k-1}) - x_k) + sum mu' g` by finite differences.
pub fn true_kkt<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    s: &Solver<P, NX, NU, NP, NC, NT>,
) -> (f64, f64, f64)
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let n = P::N;
    let x = |k: usize| SVector::<f64, NX>::from_column_slice(s.state(k));
    let u = |k: usize| SVector::<f64, NU>::from_column_slice(s.control(k));
    let p = |k: usize| SVector::<f64, NP>::from_column_slice(s.params(k));
    let mu = |k: usize| SVector::<f64, NC>::from_column_slice(s.constraint_multipliers(k));
    let lam = |k: usize| SVector::<f64, NX>::from_column_slice(s.dynamics_multipliers(k).unwrap());
    let g = |x: &SVector<f64, NX>, u: &SVector<f64, NU>, p: &SVector<f64, NP>| {
        let mut g = SVector::<f64, NC>::zeros();
        P::constraints(x, u, p, &mut g);
        g
    };
    let (mut stat, mut feas, mut comp) = (0.0f64, 0.0f64, 0.0f64);
    let mut row = |g: f64, lo: f64, hi: f64, m: f64| {
        feas = feas.max((lo - g).max(g - hi));
        let slack = if m > 0.0 { hi - g } else { g - lo };
        if m != 0.0 {
            comp = comp.max((m * slack).abs());
        }
    };
    for k in 0..=n {
        let (lo, hi) = {
            let (mut lo, mut hi) = (SVector::<f64, NC>::zeros(), SVector::<f64, NC>::zeros());
            P::constraint_bounds(&p(k), &mut lo, &mut hi);
            (lo, hi)
        };
        let uk = if k < n { u(k) } else { SVector::zeros() };
        let gk = g(&x(k), &uk, &p(k));
        for r in 0..NC {
            if P::CONSTRAINT_KINDS[r].holds_at(k, n) {
                row(gk[r], lo[r], hi[r], mu(k)[r]);
            }
        }
    }
    if NT > 0 {
        let (mut gt, mut lo, mut hi) = (SVector::zeros(), SVector::zeros(), SVector::zeros());
        P::terminal_constraints(&x(n), &p(n), &mut gt);
        P::terminal_constraint_bounds(&p(n), &mut lo, &mut hi);
        let mt = s.terminal_multipliers();
        for r in 0..NT {
            row(gt[r], lo[r], hi[r], mt[r]);
        }
    }
    for k in 0..n {
        let defect = P::dynamics(&x(k), &u(k), &p(k)) - x(k + 1);
        feas = feas.max(defect.amax());
        // The stage's part of the Lagrangian in (x_k, u_k).
        let local = |xk: &SVector<f64, NX>, uk: &SVector<f64, NU>| {
            P::stage_cost(xk, uk, &p(k))
                + lam(k + 1).dot(&P::dynamics(xk, uk, &p(k)))
                + mu(k).dot(&g(xk, uk, &p(k)))
        };
        stat = stat.max(amax(&gradient(&u(k), |uk| local(&x(k), uk))));
        if k > 0 {
            let gx = SVector::from(gradient(&x(k), |xk| local(xk, &u(k)))) - lam(k);
            stat = stat.max(gx.amax());
        }
    }
    let terminal = |xn: &SVector<f64, NX>| {
        let mut gt = SVector::<f64, NT>::zeros();
        P::terminal_constraints(xn, &p(n), &mut gt);
        P::terminal_cost(xn, &p(n))
            + mu(n).dot(&g(xn, &SVector::zeros(), &p(n)))
            + SVector::<f64, NT>::from_column_slice(s.terminal_multipliers()).dot(&gt)
    };
    let gx = SVector::from(gradient(&x(n), terminal)) - lam(n);
    (stat.max(gx.amax()), feas, comp)
}

/// Asserts that a `Converged` report is true of the point and its multipliers (to the
/// tolerance plus the finite differences' error), and that the reported stationarity is the
/// one of the multipliers handed back.
pub fn assert_true_convergence<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    s: &Solver<P, NX, NU, NP, NC, NT>,
    r: &ocp_runtime::SolveReport,
    tol: f64,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let (stat, feas, comp) = true_kkt(s);
    let fd = 1e-7;
    if r.status == SolveStatus::Converged {
        assert!(
            stat <= tol + fd && feas <= tol + fd && comp <= tol + fd,
            "Converged at a point whose KKT residual is ({stat:e}, {feas:e}, {comp:e}): {r:?}"
        );
    }
    assert!(
        (stat - r.kkt.stationarity).abs() <= fd,
        "reported stationarity {:e}, that of the multipliers handed back {stat:e}",
        r.kkt.stationarity
    );
}

/// A closed loop of `updates` MPC updates on the model itself from the converged solution for
/// `x0`: returns the SQP iterations of each update, every report checked. (Clarabel is left
/// out: its first solve stalls at a stationarity of 5e-4 on this unstable model.)
fn closed_loop(x0: [f64; 2], updates: usize, qp: QpBackend) -> Vec<usize> {
    let mut s = Pendulum::solver_with(SqpOptions { qp, ..options() });
    s.set_initial_state(&x0).unwrap();
    let r = s.solve().unwrap();
    assert_eq!(r.status, SolveStatus::Converged, "{qp:?}: {r:?}");
    assert_true_convergence(&s, &r, TOL);
    let mut iterations = Vec::new();
    for _ in 0..updates {
        let x: [f64; 2] = s.state(1).try_into().unwrap();
        s.shift();
        s.set_initial_state(&x).unwrap();
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
        assert_true_convergence(&s, &r, TOL);
        iterations.push(r.iterations);
    }
    iterations
}

#[test]
fn a_steady_state_update_takes_no_qp() {
    // Converged at the upright equilibrium's neighbourhood, then shifted with the plant on the
    // prediction: the shifted point is optimal for the new state.
    for qp in [QpBackend::Dense, QpBackend::Riccati] {
        let iterations = closed_loop([0.02, 0.0], 5, qp);
        assert!(
            iterations.iter().all(|&i| i == 0),
            "{qp:?}: iterations per update {iterations:?}"
        );
    }
}

#[test]
fn most_updates_of_a_closed_loop_take_no_qp() {
    for qp in [QpBackend::Dense, QpBackend::Riccati] {
        let iterations = closed_loop([0.4, 0.0], 40, qp);
        let none = iterations.iter().filter(|&&i| i == 0).count();
        assert!(none >= 36, "{qp:?}: iterations per update {iterations:?}");
    }
}

#[test]
fn the_kkt_check_sees_a_false_certificate() {
    // The oracle itself: a solved point with its multipliers disturbed is not optimal.
    let mut s = Pendulum::solver_with(options());
    s.set_initial_state(&[0.4, 0.0]).unwrap();
    let r = s.solve().unwrap();
    assert_true_convergence(&s, &r, TOL);
    s.set_control_guess(3, &[s.control(3)[0] + 1e-3]).unwrap();
    let (stat, feas, _) = true_kkt(&s);
    assert!(feas > 1e-5 && stat > 1e-6, "{stat:e} {feas:e}");
}

ocp! {
    /// A quadrotor (position, velocity, roll-pitch-yaw, body rates; thrust and three torques)
    /// flown past a spherical obstacle.
    pub problem Quadrotor {
        states [px, py, pz, vx, vy, vz, phi, th, psi, p, q, r];
        controls [f, tx, ty, tz];
        horizon 100;
        dt 0.05;
        dynamics {
            dot(px) = vx;
            dot(py) = vy;
            dot(pz) = vz;
            dot(vx) = f * (cos(phi) * sin(th) * cos(psi) + sin(phi) * sin(psi));
            dot(vy) = f * (cos(phi) * sin(th) * sin(psi) - sin(phi) * cos(psi));
            dot(vz) = f * cos(phi) * cos(th) - 9.81;
            dot(phi) = p;
            dot(th) = q;
            dot(psi) = r;
            dot(p) = 10.0 * tx;
            dot(q) = 10.0 * ty;
            dot(r) = 5.0 * tz;
        }
        minimize {
            stage += sq(px - 4.0) + sq(py) + sq(pz - 1.0)
                   + 0.1 * (sq(vx) + sq(vy) + sq(vz) + sq(phi) + sq(th) + sq(psi))
                   + 0.01 * (sq(p) + sq(q) + sq(r))
                   + 0.01 * (sq(f - 9.81) + sq(tx) + sq(ty) + sq(tz));
            terminal += 10.0 * (sq(px - 4.0) + sq(py) + sq(pz - 1.0) + sq(vx) + sq(vy) + sq(vz));
        }
        subject_to {
            f in 0.0..=20.0;
            tx in -1.0..=1.0;
            ty in -1.0..=1.0;
            tz in -1.0..=1.0;
            sq(px - 2.0) + sq(py - 0.1) + sq(pz - 1.0) >= 0.36;
        }
    }
}

/// The quadrotor's closed loop past the obstacle: most updates take no QP (acados takes none
/// in 42 of 60 updates of such a loop; multipliers recomputed backwards gave 16 of 60).
#[test]
fn quadrotor_updates_without_qp() {
    let mut s = Quadrotor::solver_with(SqpOptions {
        tol: 1e-6,
        max_iter: 200,
        ..Default::default()
    });
    let mut x = [0.0; 12];
    x[2] = 1.0;
    s.set_initial_state(&x).unwrap();
    let r = s.solve().unwrap();
    assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
    let mut iterations = Vec::new();
    for _ in 0..60 {
        x = s.state(1).try_into().unwrap();
        s.shift();
        s.set_initial_state(&x).unwrap();
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
        assert_true_convergence(&s, &r, 1e-6);
        iterations.push(r.iterations);
    }
    let none = iterations.iter().filter(|&&i| i == 0).count();
    assert!(none >= 40, "{none} of 60 without QP: {iterations:?}");
}

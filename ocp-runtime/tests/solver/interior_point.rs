//! The interior point on trajectory-optimisation problems with known optima.

use ocp_runtime::{Algorithm, SolveStatus, SqpOptions, ocp};

ocp! {
    /// FATROP's cart-pole swing-up: explicit Euler, 61 nodes, terminal equalities.
    problem CartPole {
        states [p, v, th, w];
        controls [f];
        horizon 60;
        hessian exact;
        dynamics discrete {
            next(p) = p + 0.1 * v;
            next(v) = v + 0.1 * (f - 0.1 * v + 0.2 * sin(th) * w * w);
            next(th) = th + 0.1 * w;
            next(w) = w + 0.1 * (sin(th) - f * cos(th) - 0.1 * w);
        }
        minimize {
            stage += 0.06 * sq(f) + 0.5 * (sq(p) + sq(v) + sq(w)) + (1.0 - cos(th));
            terminal += 4.0 * (sq(p) + sq(v) + sq(w)) + 8.0 * (1.0 - cos(th));
        }
        subject_to {
            f in -2.0..=2.0;
        }
        terminal_constraints {
            p == 0.0;
            v == 0.0;
            th == 0.0;
            w == 0.0;
        }
    }
}

#[test]
fn cart_pole_swing_up_reaches_the_published_optimum() {
    let mut s = CartPole::solver_with(SqpOptions::trajectory());
    s.set_initial_state(&[0.0, 0.0, std::f64::consts::PI, 0.0])
        .unwrap();
    let r = s.solve().unwrap();
    eprintln!("{r:?}");
    assert_eq!(r.status, SolveStatus::Converged);
    assert!(
        (r.objective - 113.624036098).abs() < 1e-6 * 113.6,
        "{}",
        r.objective
    );
    let _ = Algorithm::Auto;
}

ocp! {
    /// Rest to rest in minimum time with a bounded force: T* = 2 (bang-bang, switching at
    /// T/2; exact on an even grid, since RK4 is exact for piecewise constant force).
    problem DoubleIntegrator {
        states [p, v];
        controls [a];
        time free in 0.1..=10.0;
        horizon 20;
        hessian exact;
        dynamics {
            dot(p) = v;
            dot(v) = a;
        }
        minimize {
            terminal += T;
        }
        subject_to {
            a in -1.0..=1.0;
        }
        terminal_constraints {
            p == 1.0;
            v == 0.0;
        }
    }
}

#[test]
fn minimum_time_double_integrator() {
    let mut s = DoubleIntegrator::solver_with(SqpOptions::trajectory());
    s.set_initial_state(&[0.0, 0.0, 1.0]).unwrap();
    let r = s.solve().unwrap();
    eprintln!("{r:?} T = {}", s.state(0)[2]);
    assert_eq!(r.status, SolveStatus::Converged);
    assert!((s.state(0)[2] - 2.0).abs() < 1e-6);
}

ocp! {
    /// The brachistochrone from (0, 0) to (pi, -2) under unit gravity: the cycloid of radius
    /// 1, T* = pi.
    problem Brachistochrone {
        states [x, y, v];
        controls [th];
        time free in 0.1..=10.0;
        horizon 40;
        hessian exact;
        dynamics {
            dot(x) = v * sin(th);
            dot(y) = -v * cos(th);
            dot(v) = cos(th);
        }
        minimize {
            terminal += T;
        }
        subject_to {
            th in 0.0..=3.1;
        }
        terminal_constraints {
            x == 3.141592653589793;
            y == -2.0;
        }
    }
}

#[test]
fn brachistochrone_minimum_time() {
    let mut s = Brachistochrone::solver_with(SqpOptions::trajectory());
    s.set_initial_state(&[0.0, 0.0, 0.0, 3.0]).unwrap();
    for k in 0..40 {
        s.set_control_guess(k, &[1.5]).unwrap();
    }
    let r = s.solve().unwrap();
    eprintln!("{r:?} T = {}", s.state(0)[3]);
    assert_eq!(r.status, SolveStatus::Converged);
    assert!((s.state(0)[3] - std::f64::consts::PI).abs() < 1e-3);
}

#[test]
fn brachistochrone_lagrangian_hessian_matches_finite_differences() {
    use ocp_runtime::Problem;
    use ocp_runtime::nalgebra::{SMatrix, SVector};
    type Pb = Brachistochrone;
    let x = SVector::<f64, 4>::new(0.3, -0.4, 1.2, 3.1);
    let u = SVector::<f64, 1>::new(0.7);
    let p = SVector::<f64, 0>::zeros();
    let lam = SVector::<f64, 4>::new(0.5, -1.5, 0.8, 0.3);
    let mu = SVector::<f64, 2>::new(0.4, -0.2);
    let grad = |x: &SVector<f64, 4>, u: &SVector<f64, 1>| {
        let (mut gx, mut gu) = (SVector::<f64, 4>::zeros(), SVector::<f64, 1>::zeros());
        <Pb as Problem<4, 1, 0, 2, 2>>::stage_cost_grad(x, u, &p, &mut gx, &mut gu);
        let mut next = SVector::zeros();
        let (mut a, mut b) = (SMatrix::<f64, 4, 4>::zeros(), SMatrix::<f64, 4, 1>::zeros());
        <Pb as Problem<4, 1, 0, 2, 2>>::dynamics_sens(x, u, &p, &mut next, &mut a, &mut b);
        let mut g = SVector::zeros();
        let (mut cx, mut cu) = (SMatrix::<f64, 2, 4>::zeros(), SMatrix::<f64, 2, 1>::zeros());
        <Pb as Problem<4, 1, 0, 2, 2>>::constraints_jac(x, u, &p, &mut g, &mut cx, &mut cu);
        (
            gx + a.tr_mul(&lam) + cx.tr_mul(&mu),
            gu + b.tr_mul(&lam) + cu.tr_mul(&mu),
        )
    };
    let (mut q, mut s, mut r) = (
        SMatrix::<f64, 4, 4>::zeros(),
        SMatrix::<f64, 1, 4>::zeros(),
        SMatrix::<f64, 1, 1>::zeros(),
    );
    <Pb as Problem<4, 1, 0, 2, 2>>::stage_lagrangian_hess(
        &x, &u, &p, &lam, &mu, &mut q, &mut s, &mut r,
    );
    let h = 1e-6;
    for j in 0..4 {
        let mut xp = x;
        xp[j] += h;
        let mut xm = x;
        xm[j] -= h;
        let ((gxp, gup), (gxm, gum)) = (grad(&xp, &u), grad(&xm, &u));
        for i in 0..4 {
            let fd = (gxp[i] - gxm[i]) / (2.0 * h);
            assert!(
                (q[(i, j)] - fd).abs() < 1e-6,
                "Q[{i}][{j}] {} vs {fd}",
                q[(i, j)]
            );
        }
        let fd = (gup[0] - gum[0]) / (2.0 * h);
        assert!(
            (s[(0, j)] - fd).abs() < 1e-6,
            "S[0][{j}] {} vs {fd}",
            s[(0, j)]
        );
    }
    let (mut up, mut um) = (u, u);
    up[0] += h;
    um[0] -= h;
    let fd = (grad(&x, &up).1[0] - grad(&x, &um).1[0]) / (2.0 * h);
    assert!((r[(0, 0)] - fd).abs() < 1e-6, "R {} vs {fd}", r[(0, 0)]);
}

/// The default options (Gauss-Newton SQP, Auto) converge on the swing-up: the SQP's first QPs
/// are not convex, so Auto hands over to the interior point with the exact Hessian, which ends at
/// the published optimum.
#[test]
fn cart_pole_with_the_default_options() {
    let mut s = CartPole::solver_with(SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        ..Default::default()
    });
    s.set_initial_state(&[0.0, 0.0, std::f64::consts::PI, 0.0])
        .unwrap();
    let r = s.solve().unwrap();
    assert_eq!(r.status, SolveStatus::Converged, "{r}");
    assert!(
        (r.objective - 113.624036098).abs() < 1e-5 * 113.6,
        "{}",
        r.objective
    );
}

ocp! {
    /// A point mass driven to a target with a bounded speed.
    problem PointMass {
        states [px, py, vx, vy];
        controls [ax, ay];
        horizon 30;
        dt 0.1;
        dynamics {
            dot(px) = vx;
            dot(py) = vy;
            dot(vx) = ax;
            dot(vy) = ay;
        }
        minimize {
            stage += sq(px - 2.0) + sq(py - 1.0) + 0.01 * (sq(ax) + sq(ay));
            terminal += 10.0 * (sq(px - 2.0) + sq(py - 1.0));
        }
        subject_to {
            ax in -2.0..=2.0;
            ay in -2.0..=2.0;
            sq(vx) + sq(vy) <= 1.0;
        }
    }
}

/// Solves `PointMass` from `x0` with each QP backend and checks that every one converges, meets
/// the speed limit, and finds the same objective.
fn point_mass_with_every_backend(x0: [f64; 4]) {
    use ocp_runtime::QpBackend;
    for tol in [1e-6, 1e-8] {
        let mut objectives = Vec::new();
        for qp in [QpBackend::Dense, QpBackend::Riccati, QpBackend::Clarabel] {
            let mut s = PointMass::solver_with(SqpOptions {
                tol,
                qp,
                ..Default::default()
            });
            s.set_initial_state(&x0).unwrap();
            let r = s.solve().unwrap();
            assert_eq!(r.status, SolveStatus::Converged, "{x0:?} {tol} {qp:?}: {r}");
            assert!(r.iterations <= 12, "{x0:?} {tol} {qp:?}: {r}");
            for k in 1..=30 {
                let x = s.state(k);
                assert!(
                    x[2] * x[2] + x[3] * x[3] <= 1.0 + 1e-6,
                    "{x0:?} {qp:?}: speed at {k}"
                );
            }
            objectives.push(r.objective);
        }
        for o in &objectives[1..] {
            assert!(
                (o - objectives[0]).abs() <= 1e-6 * objectives[0].abs().max(1.0),
                "{x0:?} {tol}: {objectives:?}"
            );
        }
    }
}

/// From rest, every backend converges to the same point.
#[test]
fn point_mass_from_rest_with_every_backend() {
    point_mass_with_every_backend([0.0, 0.0, 0.0, 0.0]);
}

/// From a start moving at 0.95 with the limit active from stage 1, and from far away, where
/// the limit is active along most of the path. With the cost Hessian alone, the SQP of every
/// backend ended at its iteration limit (stationarity 6e-2, the limit violated by 1e-3): the
/// speed limit's curvature `2 mu I`, missing from the QP, is far larger than the speed's cost
/// curvature (zero). The Gauss-Newton Hessian now takes the convex part of the rows'
/// curvature, and each start converges in at most 12 iterations.
#[test]
fn point_mass_from_a_fast_start_with_every_backend() {
    point_mass_with_every_backend([-3.0, 2.0, 0.9, -0.3]);
    point_mass_with_every_backend([5.0, -4.0, 0.0, 0.0]);
}

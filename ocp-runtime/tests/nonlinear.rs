//! Nonlinear problems: full SQP to KKT 1e-6 from a cold start and from the straight-line guess,
//! the same solution from both QP backends.

mod common;

use common::{Central3, REFS, STARTS, UnicycleObs};
use ocp_runtime::{QpBackend, SolveStatus, SqpOptions};

fn opts(qp: QpBackend) -> SqpOptions {
    SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        qp,
        ..Default::default()
    }
}

fn line(x0: &[f64], xr: &[f64], k: usize, n: usize) -> Vec<f64> {
    x0.iter()
        .zip(xr)
        .map(|(a, b)| a + (k as f64 / n as f64) * (b - a))
        .collect()
}

fn unicycle(qp: QpBackend, straight: bool) -> (Vec<Vec<f64>>, f64) {
    let mut s = UnicycleObs::solver_with(opts(qp));
    let (x0, xr) = ([1.0, 1.0, 0.0], [6.5, 4.0, 0.0]);
    s.set_params(&xr).unwrap();
    s.set_initial_state(&x0).unwrap();
    if straight {
        for k in 0..=UnicycleObs::N {
            s.set_state_guess(k, &line(&x0, &xr, k, UnicycleObs::N))
                .unwrap();
        }
    }
    let r = s.solve().unwrap();
    assert_eq!(
        r.status,
        SolveStatus::Converged,
        "{qp:?} straight={straight}: {r:?}"
    );
    assert!(r.kkt.max() <= 1e-6);
    check_unicycle_feasible(&s);
    let u = (0..UnicycleObs::N).map(|k| s.control(k).to_vec()).collect();
    (u, s.objective())
}

fn check_unicycle_feasible(s: &ocp_runtime::Solver<UnicycleObs, 3, 2, 3, 6, 0>) {
    for k in 1..=UnicycleObs::N {
        let x = s.state(k);
        let e1 = (x[0] - 3.0).powi(2) / 2.25 + (x[1] - 1.5).powi(2) / 0.25;
        let e2 = (x[0] - 3.5).powi(2) / 2.25 + (x[1] - 6.5).powi(2) / 0.25;
        assert!(e1 >= 1.0 - 1e-6 && e2 >= 1.0 - 1e-6, "stage {k}: {e1} {e2}");
        let next = UnicycleObs::discrete_dynamics(
            s.state(k - 1).try_into().unwrap(),
            s.control(k - 1).try_into().unwrap(),
            &[6.5, 4.0, 0.0],
        );
        for i in 0..3 {
            assert!((next[i] - x[i]).abs() <= 1e-6, "defect at stage {k}");
        }
    }
}

#[test]
fn unicycle_converges_from_both_guesses_with_both_backends() {
    for straight in [false, true] {
        let (ud, fd) = unicycle(QpBackend::Dense, straight);
        let (uc, fc) = unicycle(QpBackend::Clarabel, straight);
        assert!((fd - fc).abs() <= 1e-6 * fd, "objective {fd} vs {fc}");
        for k in 0..ud.len() {
            for c in 0..2 {
                assert!(
                    (ud[k][c] - uc[k][c]).abs() <= 1e-5,
                    "u[{k}][{c}] {} vs {}",
                    ud[k][c],
                    uc[k][c]
                );
            }
        }
    }
}

fn central(qp: QpBackend, straight: bool) -> (Vec<Vec<f64>>, f64, usize) {
    central_with(opts(qp), straight)
}

fn central_with(opts: SqpOptions, straight: bool) -> (Vec<Vec<f64>>, f64, usize) {
    let qp = opts.qp;
    let mut s = Central3::solver_with(opts);
    let x0: Vec<f64> = STARTS.concat();
    let xr: Vec<f64> = REFS.concat();
    s.set_params(&xr).unwrap();
    s.set_initial_state(&x0).unwrap();
    if straight {
        for k in 0..=Central3::N {
            s.set_state_guess(k, &line(&x0, &xr, k, Central3::N))
                .unwrap();
        }
    }
    let r = s.solve().unwrap();
    assert_eq!(
        r.status,
        SolveStatus::Converged,
        "{qp:?} straight={straight}: {r:?}"
    );
    for k in 1..=Central3::N {
        let x = s.state(k);
        for i in 0..3 {
            for j in (i + 1)..3 {
                let d2 = (x[3 * i] - x[3 * j]).powi(2) + (x[3 * i + 1] - x[3 * j + 1]).powi(2);
                assert!(d2 >= 0.25 - 1e-6, "robots {i},{j} at stage {k}: {d2}");
            }
            let (px, py) = (x[3 * i], x[3 * i + 1]);
            assert!((px - 3.0).powi(2) / 2.25 + (py - 1.5).powi(2) / 0.25 >= 1.0 - 1e-6);
            assert!((px - 3.5).powi(2) / 2.25 + (py - 6.5).powi(2) / 0.25 >= 1.0 - 1e-6);
        }
    }
    let u = (0..Central3::N).map(|k| s.control(k).to_vec()).collect();
    (u, s.objective(), r.iterations)
}

#[test]
fn three_robots_converge_from_both_guesses_with_both_backends() {
    for straight in [true, false] {
        let (ud, fd, _) = central(QpBackend::Dense, straight);
        let (uc, fc, _) = central(QpBackend::Clarabel, straight);
        assert!(
            (fd - fc).abs() <= 1e-6 * fd,
            "straight={straight}: objective {fd} vs {fc}"
        );
        for k in 0..ud.len() {
            for c in 0..6 {
                assert!((ud[k][c] - uc[k][c]).abs() <= 1e-5, "u[{k}][{c}]");
            }
        }
    }
}

#[test]
fn condensed_hessian_of_decoupled_robots_is_block_diagonal() {
    let mut s = Central3::solver();
    s.set_params(&REFS.concat()).unwrap();
    s.set_initial_state(&STARTS.concat()).unwrap();
    let (dense, _) = s.export_qp().unwrap();
    // One block of 30 stages x 2 controls per robot.
    let block = |i: usize| i / 60;
    let mut inside = 0;
    for i in 0..180 {
        for j in 0..180 {
            let h = dense.H[(i, j)];
            if block(i) == block(j) {
                inside += usize::from(h != 0.0);
            } else {
                assert_eq!(
                    h,
                    0.0,
                    "H[({i}, {j})] couples robots {} and {}",
                    block(i),
                    block(j)
                );
            }
        }
    }
    assert!(
        inside > 3 * 60,
        "the blocks are not empty: {inside} nonzeros"
    );
}

/// Screening leaves far rows out of the dense QP and adds them back when the step violates them,
/// so the QP steps are those of the QP with every row, and so is the solution.
#[test]
fn constraint_screening_does_not_change_the_solution() {
    for straight in [true, false] {
        let (u_all, f_all, it_all) = central_with(
            SqpOptions {
                screening: f64::INFINITY,
                ..opts(QpBackend::Dense)
            },
            straight,
        );
        for screening in [0.0, 0.3, 2.0] {
            let (u, f, it) = central_with(
                SqpOptions {
                    screening,
                    ..opts(QpBackend::Dense)
                },
                straight,
            );
            // Degenerate QPs have many multipliers, so the path may differ: not the solution.
            assert!(it > 0 && it_all > 0);
            assert!(
                (f - f_all).abs() <= 1e-9 * f_all,
                "objective {f} vs {f_all}"
            );
            for k in 0..u.len() {
                for c in 0..6 {
                    assert!((u[k][c] - u_all[k][c]).abs() <= 1e-7, "u[{k}][{c}]");
                }
            }
        }
    }
}

/// The real-time iterations of a closed loop (the plant being the model) with and without
/// screening: one QP step per update and no line search, so every step must agree.
#[test]
fn constraint_screening_does_not_change_real_time_steps() {
    let run = |screening: f64| {
        let mut s = Central3::solver_with(SqpOptions {
            screening,
            ..opts(QpBackend::Dense)
        });
        let x0: Vec<f64> = STARTS.concat();
        let xr: Vec<f64> = REFS.concat();
        s.set_params(&xr).unwrap();
        s.set_initial_state(&x0).unwrap();
        for k in 0..=Central3::N {
            s.set_state_guess(k, &line(&x0, &xr, k, Central3::N))
                .unwrap();
        }
        s.solve().unwrap();
        let mut us = Vec::new();
        for _ in 0..60 {
            let x1 = s.state(1).to_vec();
            s.shift();
            s.rti_prepare();
            s.rti_feedback(&x1).unwrap();
            us.push(s.control(0).to_vec());
        }
        us
    };
    let all = run(f64::INFINITY);
    let screened = run(0.0);
    for (k, (a, b)) in all.iter().zip(&screened).enumerate() {
        for c in 0..6 {
            assert!((a[c] - b[c]).abs() <= 1e-8, "update {k}: {a:?} vs {b:?}");
        }
    }
}

//! The paper's three-robot problem (`formation::problems::Centralized3`, the one declaration)
//! through the solver: both backends and both guesses to the same solution, the block-diagonal
//! condensed Hessian of decoupled robots, screening that changes no step, the exact Hessian's
//! faster convergence, and solves that allocate nothing.

use formation::problems::Centralized3;
use formation::scenario::{REFS, STARTS};
use formation::sim::straight_line;
use ocp_runtime::{HessianApprox, QpBackend, SolveStatus, SqpOptions};

fn opts(qp: QpBackend) -> SqpOptions {
    SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        qp,
        ..Default::default()
    }
}

/// The straight-line guess of the whole fleet at stage `k`.
fn line(k: usize) -> Vec<f64> {
    let (x0, xr): ([f64; 9], [f64; 9]) = (
        STARTS.concat().try_into().unwrap(),
        REFS.concat().try_into().unwrap(),
    );
    straight_line(&x0, &xr, k).to_vec()
}

fn central(qp: QpBackend, straight: bool) -> (Vec<Vec<f64>>, f64, usize) {
    central_with(opts(qp), straight)
}

fn central_with(opts: SqpOptions, straight: bool) -> (Vec<Vec<f64>>, f64, usize) {
    let qp = opts.qp;
    let mut s = Centralized3::solver_with(opts);
    let x0: Vec<f64> = STARTS.concat();
    let xr: Vec<f64> = REFS.concat();
    s.set_params(&xr).unwrap();
    s.set_initial_state(&x0).unwrap();
    if straight {
        for k in 0..=Centralized3::N {
            s.set_state_guess(k, &line(k)).unwrap();
        }
    }
    let r = s.solve().unwrap();
    assert_eq!(
        r.status,
        SolveStatus::Converged,
        "{qp:?} straight={straight}: {r:?}"
    );
    for k in 1..=Centralized3::N {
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
    let u = (0..Centralized3::N)
        .map(|k| s.control(k).to_vec())
        .collect();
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
    let mut s = Centralized3::solver();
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
        let mut s = Centralized3::solver_with(SqpOptions {
            screening,
            ..opts(QpBackend::Dense)
        });
        let x0: Vec<f64> = STARTS.concat();
        let xr: Vec<f64> = REFS.concat();
        s.set_params(&xr).unwrap();
        s.set_initial_state(&x0).unwrap();
        for k in 0..=Centralized3::N {
            s.set_state_guess(k, &line(k)).unwrap();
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

/// Full SQP with `HessianApprox::Exact` reaches the Gauss-Newton solution in fewer iterations:
/// once the active set has settled the convergence is superlinear.
#[test]
fn exact_hessian_sqp_converges_faster_to_the_same_solution() {
    let run = |hessian| {
        let mut s = Centralized3::solver_with(SqpOptions {
            tol: 1e-8,
            max_iter: 1000,
            hessian,
            ..Default::default()
        });
        let (x0, xr) = (STARTS.concat(), REFS.concat());
        s.set_params(&xr).unwrap();
        s.set_initial_state(&x0).unwrap();
        for k in 0..=Centralized3::N {
            s.set_state_guess(k, &line(k)).unwrap();
        }
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "{hessian:?}: {r:?}");
        let u: Vec<Vec<f64>> = (0..Centralized3::N)
            .map(|k| s.control(k).to_vec())
            .collect();
        (r.iterations, s.objective(), u)
    };
    let (it_gn, f_gn, u_gn) = run(HessianApprox::GaussNewton);
    let (it_ex, f_ex, u_ex) = run(HessianApprox::Exact);
    eprintln!("iterations: exact {it_ex}, Gauss-Newton {it_gn}");
    assert!(
        (f_ex - f_gn).abs() <= 1e-9 * f_gn,
        "objective {f_ex} vs {f_gn}"
    );
    for (a, b) in u_ex.iter().zip(&u_gn) {
        for c in 0..6 {
            assert!((a[c] - b[c]).abs() <= 1e-6, "{a:?} vs {b:?}");
        }
    }
    assert!(
        2 * it_ex <= it_gn,
        "exact Hessian {it_ex} iterations, Gauss-Newton {it_gn}"
    );
}

/// The runtime tests' counting global allocator, shared by this test binary.
#[allow(dead_code)]
#[path = "../../ocp-runtime/tests/solver/counting.rs"]
pub(crate) mod counting;

#[test]
fn counter_sees_allocations() {
    let (n, v) = counting::allocations(|| vec![1.0f64; 16]);
    assert!(n >= 1 && v.len() == 16);
}

#[test]
fn solve_rti_and_shift_allocate_nothing() {
    use counting::allocations;
    let mut s = Centralized3::solver_with(opts(QpBackend::Dense));
    s.set_params(&REFS.concat()).unwrap();
    s.set_initial_state(&STARTS.concat()).unwrap();
    for k in 0..=Centralized3::N {
        s.set_state_guess(k, &line(k)).unwrap();
    }
    let (n, r) = allocations(|| s.solve());
    assert!(r.unwrap().iterations > 1);
    assert_eq!(n, 0, "solve allocated {n} times");
    let (n, ()) = allocations(|| s.shift());
    assert_eq!(n, 0, "shift allocated {n} times");
    let (n, r) = allocations(|| s.solve());
    r.unwrap();
    assert_eq!(n, 0, "warm solve allocated {n} times");
    let x1 = s.state(1).to_vec();
    s.shift();
    let (n, ()) = allocations(|| s.rti_prepare());
    assert_eq!(n, 0, "rti_prepare allocated {n} times");
    let (n, r) = allocations(|| s.rti_feedback(&x1));
    r.unwrap();
    assert_eq!(n, 0, "rti_feedback allocated {n} times");
}

#[test]
fn exact_hessian_solve_allocates_nothing() {
    let mut s = Centralized3::solver_with(SqpOptions {
        hessian: HessianApprox::Exact,
        ..opts(QpBackend::Dense)
    });
    s.set_params(&REFS.concat()).unwrap();
    s.set_initial_state(&STARTS.concat()).unwrap();
    let (n, r) = counting::allocations(|| s.solve());
    assert!(r.unwrap().iterations > 1);
    assert_eq!(n, 0, "solve allocated {n} times");
}

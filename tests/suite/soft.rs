//! Soft constraints, `, soft(l1 = a, l2 = b)`: the l1 penalty is exact (a feasible problem
//! softened with a large `l1` has the hard solution), an infeasible start converges to the
//! minimiser of cost plus penalty (the same problem written with the slacks as extra controls
//! and hard rows has the same optimum), a soft equality with `l2` only is a quadratic penalty,
//! the slacks stay consistent through the real-time iteration and `shift`, without
//! allocating, and the exported QPs of a soft problem (its slacks as extra variables) give the
//! solver's step.

use crate::fleet::counting::allocations;
use ocp_runtime::nalgebra::SVector;
use ocp_runtime::qp::{
    ClarabelQpSettings, ClarabelQpSolver, DenseQp, DenseQpSettings, DenseQpSolver, QpSolution,
    SparseQp, SparseQpSolution,
};
use ocp_runtime::{Algorithm, Error, Problem, QpBackend, SolveStatus, SqpOptions, ocp};

ocp! {
    /// A cart pushed towards `p = 2` but kept below `p = 1`, stopped at the end.
    pub problem Cart {
        states [p, v];
        controls [f];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(p) = v;
            dot(v) = f;
        }
        minimize {
            stage += sq(p - 2.0) + 0.1 * sq(v) + 0.1 * sq(f);
            terminal += sq(p - 2.0);
        }
        subject_to {
            f in -2.0..=2.0;
            p <= 1.0;
        }
        terminal_constraints {
            v == 0.0;
        }
    }

    /// `Cart` with every row soft, the weights far above the multipliers.
    pub problem SoftCart {
        params [w];
        states [p, v];
        controls [f];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(p) = v;
            dot(v) = f;
        }
        minimize {
            stage += sq(p - 2.0) + 0.1 * sq(v) + 0.1 * sq(f);
            terminal += sq(p - 2.0);
        }
        subject_to {
            f in -2.0..=2.0, soft(l1 = 1e4);
            p <= 1.0, soft(l1 = w, l2 = 1.0);
        }
        terminal_constraints {
            v == 0.0, soft(l1 = 1e4);
        }
    }

    /// `Cart` with a soft equality `p == 1` and a soft terminal `v == 0`, both with `l2`
    /// only: quadratic penalties.
    pub problem SoftTrack {
        states [p, v];
        controls [f];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(p) = v;
            dot(v) = f;
        }
        minimize {
            stage += 0.1 * sq(f);
        }
        subject_to {
            p == 1.0, soft(l2 = 4.0);
        }
        terminal_constraints {
            v == 0.0, soft(l2 = 10.0);
        }
    }

    /// `SoftTrack` with the penalties written in the cost.
    pub problem Track {
        states [p, v];
        controls [f];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(p) = v;
            dot(v) = f;
        }
        minimize {
            stage += 0.1 * sq(f) + 2.0 * sq(p - 1.0);
            terminal += 2.0 * sq(p - 1.0) + 5.0 * sq(v);
        }
    }
}

ocp! {
    /// A point mass that starts inside a disc its look-ahead point `x + 0.1 a` may not enter: with
    /// the accelerations bounded, no control gets it out at once.
    pub problem EscapeHard {
        states [px, py, vx, vy];
        controls [ax, ay];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(px) = vx;
            dot(py) = vy;
            dot(vx) = ax;
            dot(vy) = ay;
        }
        minimize {
            stage += sq(px - 2.0) + sq(py - 0.5) + 0.1 * (sq(vx) + sq(vy))
                   + 0.1 * (sq(ax) + sq(ay));
            terminal += 10.0 * (sq(px - 2.0) + sq(py - 0.5)) + sq(vx) + sq(vy);
        }
        subject_to {
            ax in -1.0..=1.0;
            ay in -1.0..=1.0;
            sq(px + 0.1 * ax) + sq(py + 0.1 * ay) >= 1.0;
        }
    }

    /// `EscapeHard` with the disc row soft.
    pub problem Escape {
        states [px, py, vx, vy];
        controls [ax, ay];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(px) = vx;
            dot(py) = vy;
            dot(vx) = ax;
            dot(vy) = ay;
        }
        minimize {
            stage += sq(px - 2.0) + sq(py - 0.5) + 0.1 * (sq(vx) + sq(vy))
                   + 0.1 * (sq(ax) + sq(ay));
            terminal += 10.0 * (sq(px - 2.0) + sq(py - 0.5)) + sq(vx) + sq(vy);
        }
        subject_to {
            ax in -1.0..=1.0;
            ay in -1.0..=1.0;
            sq(px + 0.1 * ax) + sq(py + 0.1 * ay) >= 1.0, soft(l1 = 10.0, l2 = 5.0);
        }
    }

    /// `Escape` without the quadratic weight.
    pub problem EscapeL1 {
        states [px, py, vx, vy];
        controls [ax, ay];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(px) = vx;
            dot(py) = vy;
            dot(vx) = ax;
            dot(vy) = ay;
        }
        minimize {
            stage += sq(px - 2.0) + sq(py - 0.5) + 0.1 * (sq(vx) + sq(vy))
                   + 0.1 * (sq(ax) + sq(ay));
            terminal += 10.0 * (sq(px - 2.0) + sq(py - 0.5)) + sq(vx) + sq(vy);
        }
        subject_to {
            ax in -1.0..=1.0;
            ay in -1.0..=1.0;
            sq(px + 0.1 * ax) + sq(py + 0.1 * ay) >= 1.0, soft(l1 = 10.0);
        }
    }

    /// `Escape` with the slack a control `s`: `g + s >= 1`, `s >= 0`, `l1 s + l2/2 s^2` in the
    /// stage cost.
    pub problem EscapeSlack {
        states [px, py, vx, vy];
        controls [ax, ay, s];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(px) = vx;
            dot(py) = vy;
            dot(vx) = ax;
            dot(vy) = ay;
        }
        minimize {
            stage += sq(px - 2.0) + sq(py - 0.5) + 0.1 * (sq(vx) + sq(vy))
                   + 0.1 * (sq(ax) + sq(ay)) + 10.0 * s + 2.5 * sq(s);
            terminal += 10.0 * (sq(px - 2.0) + sq(py - 0.5)) + sq(vx) + sq(vy);
        }
        subject_to {
            ax in -1.0..=1.0;
            ay in -1.0..=1.0;
            s >= 0.0;
            sq(px + 0.1 * ax) + sq(py + 0.1 * ay) + s >= 1.0;
        }
    }

    /// `EscapeL1` with the slack a control.
    pub problem EscapeSlackL1 {
        states [px, py, vx, vy];
        controls [ax, ay, s];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(px) = vx;
            dot(py) = vy;
            dot(vx) = ax;
            dot(vy) = ay;
        }
        minimize {
            stage += sq(px - 2.0) + sq(py - 0.5) + 0.1 * (sq(vx) + sq(vy))
                   + 0.1 * (sq(ax) + sq(ay)) + 10.0 * s;
            terminal += 10.0 * (sq(px - 2.0) + sq(py - 0.5)) + sq(vx) + sq(vy);
        }
        subject_to {
            ax in -1.0..=1.0;
            ay in -1.0..=1.0;
            s >= 0.0;
            sq(px + 0.1 * ax) + sq(py + 0.1 * ay) + s >= 1.0;
        }
    }
}

fn options(tol: f64) -> SqpOptions {
    SqpOptions {
        tol,
        max_iter: 500,
        ..Default::default()
    }
}

const START: [f64; 4] = [0.3, 0.1, 0.0, 0.0];

/// The disc row's value at stage `k` of a solver of either formulation.
fn disc(x: &[f64], u: &[f64]) -> f64 {
    (x[0] + 0.1 * u[0]).powi(2) + (x[1] + 0.1 * u[1]).powi(2)
}

#[test]
fn the_generated_constants_say_which_rows_are_soft() {
    assert_eq!(<SoftCart as Problem<2, 1, 1, 2, 1>>::SOFT, [true, true]);
    assert_eq!(<SoftCart as Problem<2, 1, 1, 2, 1>>::TERMINAL_SOFT, [true]);
    assert_eq!(<Cart as Problem<2, 1, 0, 2, 1>>::SOFT, [false, false]);
    let mut l1 = SVector::<f64, 2>::zeros();
    let mut l2 = l1;
    let p = SVector::<f64, 1>::new(7.0);
    <SoftCart as Problem<2, 1, 1, 2, 1>>::soft_weights(&p, &mut l1, &mut l2);
    assert_eq!(
        (l1.as_slice(), l2.as_slice()),
        (&[1e4, 7.0][..], &[0.0, 1.0][..])
    );
}

#[test]
fn a_large_l1_weight_gives_the_hard_solution() {
    let mut hard = Cart::solver_with(options(1e-9));
    hard.set_initial_state(&[0.0, 0.0]).unwrap();
    let h = hard.solve().unwrap();
    assert_eq!(h.status, SolveStatus::Converged, "{h:?}");
    assert_eq!(h.max_slack, 0.0);
    // The bound p <= 1 is active: the soft rows matter.
    let top = (1..=Cart::N).map(|k| hard.state(k)[0]).fold(0.0, f64::max);
    assert!((top - 1.0).abs() < 1e-9, "{top}");
    let mu = (0..=Cart::N)
        .map(|k| hard.constraint_multipliers(k)[1].abs())
        .fold(0.0, f64::max);
    assert!(mu > 0.1 && mu < 100.0, "{mu}");

    let mut soft = SoftCart::solver_with(options(1e-9));
    soft.set_params(&[1e4]).unwrap();
    soft.set_initial_state(&[0.0, 0.0]).unwrap();
    let s = soft.solve().unwrap();
    assert_eq!(s.status, SolveStatus::Converged, "{s:?}");
    for k in 0..=Cart::N {
        for (a, b) in hard.state(k).iter().zip(soft.state(k)) {
            assert!((a - b).abs() < 1e-8, "stage {k}: {a} vs {b}");
        }
        if k < Cart::N {
            let (a, b) = (hard.control(k)[0], soft.control(k)[0]);
            assert!((a - b).abs() < 1e-8, "stage {k}: {a} vs {b}");
            let m = (
                hard.constraint_multipliers(k)[1],
                soft.constraint_multipliers(k)[1],
            );
            assert!((m.0 - m.1).abs() < 1e-6, "stage {k}: {m:?}");
        }
    }
    assert!(s.max_slack < 1e-9, "{}", s.max_slack);
    // The objectives differ by the penalty of the QP's rounding, `l1` times a slack of 1e-10.
    assert!((h.objective - s.objective).abs() < 1e-6);
}

#[test]
fn an_l2_only_equality_is_a_quadratic_penalty() {
    let x0 = [0.0, 0.5];
    let mut soft = SoftTrack::solver_with(options(1e-9));
    soft.set_initial_state(&x0).unwrap();
    let s = soft.solve().unwrap();
    assert_eq!(s.status, SolveStatus::Converged, "{s:?}");
    let mut plain = Track::solver_with(options(1e-9));
    plain.set_initial_state(&x0).unwrap();
    let t = plain.solve().unwrap();
    assert_eq!(t.status, SolveStatus::Converged, "{t:?}");
    for k in 0..=Track::N {
        for (a, b) in soft.state(k).iter().zip(plain.state(k)) {
            assert!((a - b).abs() < 1e-8, "stage {k}: {a} vs {b}");
        }
    }
    // The soft rows miss the stage-0 term of the cost, a constant.
    let offset = 2.0 * (x0[0] - 1.0f64).powi(2);
    assert!((s.objective + offset - t.objective).abs() < 1e-8);
    // The slacks are the violations: |p - 1| on the path, |v| at the end.
    for k in 1..SoftTrack::N {
        let want = (soft.state(k)[0] - 1.0).abs();
        assert!((soft.slack(k)[0] - want).abs() < 1e-14, "stage {k}");
    }
    #[allow(deprecated)]
    let at_end = soft.path_slack_at_end();
    assert!((at_end[0] - (soft.state(SoftTrack::N)[0] - 1.0).abs()).abs() < 1e-14);
    assert!((soft.slack(SoftTrack::N)[0] - soft.state(SoftTrack::N)[1].abs()).abs() < 1e-14);
    // `path_slack` and `terminal_slack` hold the same rows at every stage, `N` included.
    assert_eq!(soft.path_slack(SoftTrack::N), at_end);
    assert_eq!(soft.terminal_slack(), soft.slack(SoftTrack::N));
    for k in 0..SoftTrack::N {
        assert_eq!(soft.path_slack(k), soft.slack(k), "stage {k}");
    }
    assert!(
        soft.slack(SoftTrack::N)[0] > 1e-3,
        "the terminal row is violated"
    );
}

/// Solves `S` from `START` with the disc row soft and `E` with the slacks as controls, and
/// checks that both have the same optimum.
macro_rules! same_optimum {
    ($soft:ident, $slack:ident) => {{
        let mut soft = $soft::solver_with(options(1e-8));
        soft.set_initial_state(&START).unwrap();
        let s = soft.solve().unwrap();
        assert_eq!(s.status, SolveStatus::Converged, "{s:?}");
        let mut slack = $slack::solver_with(options(1e-8));
        slack.set_initial_state(&START).unwrap();
        let e = slack.solve().unwrap();
        assert_eq!(e.status, SolveStatus::Converged, "{e:?}");
        for k in 0..=$soft::N {
            for (a, b) in soft.state(k).iter().zip(slack.state(k)) {
                assert!((a - b).abs() < 1e-6, "stage {k}: {a} vs {b}");
            }
        }
        let mut max_slack: f64 = 0.0;
        for k in 0..$soft::N {
            let (u, w) = (soft.control(k), slack.control(k));
            assert!(
                (u[0] - w[0]).abs() < 1e-6 && (u[1] - w[1]).abs() < 1e-6,
                "stage {k}"
            );
            // The soft slack is the violation, the explicit one the control `s`.
            let want = (1.0 - disc(soft.state(k), u)).max(0.0);
            assert!((soft.slack(k)[2] - want).abs() < 1e-12, "stage {k}");
            assert!(
                (soft.slack(k)[2] - w[2]).abs() < 1e-6,
                "stage {k}: {want} vs {}",
                w[2]
            );
            max_slack = max_slack.max(want);
        }
        assert!((s.objective - e.objective).abs() < 1e-6, "{s:?} vs {e:?}");
        assert!((s.max_slack - max_slack).abs() < 1e-12);
        // The start is inside the disc: the soft row is violated at the solution.
        assert!(s.max_slack > 0.1, "{s:?}");
    }};
}

#[test]
fn an_infeasible_start_gives_the_minimiser_of_cost_and_penalty() {
    // The hard problem has no solution from inside the disc.
    let mut hard = EscapeHard::solver_with(options(1e-8));
    hard.set_initial_state(&START).unwrap();
    let h = hard.solve();
    assert!(
        h.as_ref().is_err() || h.as_ref().is_ok_and(|r| r.status != SolveStatus::Converged),
        "{h:?}"
    );
    same_optimum!(Escape, EscapeSlack);
}

#[test]
fn an_l1_penalty_without_l2_gives_the_minimiser_too() {
    same_optimum!(EscapeL1, EscapeSlackL1);
}

#[test]
fn the_slacks_follow_rti_and_shift_without_allocating() {
    let mut s = Escape::solver_with(options(1e-8));
    s.set_initial_state(&START).unwrap();
    let (n, r) = allocations(|| s.solve());
    let r = r.unwrap();
    assert_eq!(n, 0, "solve allocated {n} times");
    assert_eq!(r.status, SolveStatus::Converged);
    let before: Vec<f64> = (0..Escape::N).map(|k| s.slack(k)[2]).collect();
    let (n, ()) = allocations(|| s.shift());
    assert_eq!(n, 0, "shift allocated {n} times");
    // The shifted point's slacks are the old ones one stage on (the last stage repeats its
    // state, with the last control).
    for k in 0..Escape::N - 1 {
        assert_eq!(s.slack(k)[2], before[k + 1], "stage {k}");
    }
    let check = |s: &EscapeSolver| {
        let mut max: f64 = 0.0;
        for k in 0..Escape::N {
            let want = (1.0 - disc(s.state(k), s.control(k))).max(0.0);
            assert!((s.slack(k)[2] - want).abs() < 1e-12, "stage {k}");
            assert_eq!(s.slack(k)[..2], [0.0, 0.0], "hard rows have no slack");
            max = max.max(want);
        }
        max
    };
    check(&s);
    let x1: Vec<f64> = s.state(0).to_vec();
    let (n, ()) = allocations(|| s.rti_prepare());
    assert_eq!(n, 0, "rti_prepare allocated {n} times");
    let (n, r) = allocations(|| s.rti_feedback(&x1));
    assert_eq!(n, 0, "rti_feedback allocated {n} times");
    let r = r.unwrap();
    assert!((r.max_slack - check(&s)).abs() < 1e-12);
    assert!(r.max_slack > 0.0);
    // Another update from a state that moved on: still consistent.
    let x2: Vec<f64> = s.state(1).to_vec();
    s.shift();
    s.rti_prepare();
    let r = s.rti_feedback(&x2).unwrap();
    assert!((r.max_slack - check(&s)).abs() < 1e-12);
}

#[test]
fn auto_solves_soft_problems() {
    let mut s = Escape::solver();
    s.set_initial_state(&START).unwrap();
    assert_eq!(s.solve().unwrap().status, SolveStatus::Converged);
}

#[test]
fn soft_weights_from_params_are_checked() {
    let mut s = SoftCart::solver_with(options(1e-8));
    s.set_initial_state(&[0.0, 0.0]).unwrap();
    for w in [-1.0, 0.0] {
        s.set_params(&[w]).unwrap();
        // `p <= 1` has `l2 = 1`: a zero `l1` is fine, a negative one is not.
        let r = s.solve();
        if w < 0.0 {
            assert!(
                matches!(
                    r,
                    Err(Error::InvalidSoftWeights {
                        row: 1,
                        terminal: false,
                        ..
                    })
                ),
                "{r:?}"
            );
        } else {
            assert_eq!(r.unwrap().status, SolveStatus::Converged);
        }
    }
}

/// `1/2 z'Hz + g'z` of a dense QP.
fn dense_objective(qp: &DenseQp, z: &[f64]) -> f64 {
    let n = qp.n();
    let mut f = 0.0;
    for j in 0..n {
        let hz: f64 = (0..n).map(|i| qp.H[(i, j)] * z[i]).sum();
        f += (0.5 * hz + qp.g[j]) * z[j];
    }
    f
}

/// The objective of a sparse QP at `z`, each soft row's slack its violation.
fn sparse_objective(qp: &SparseQp, z: &[f64]) -> f64 {
    let mut f: f64 = qp.q.iter().zip(z).map(|(q, z)| q * z).sum();
    for &(i, j, v) in &qp.P {
        f += if i == j { 0.5 } else { 1.0 } * v * z[i] * z[j];
    }
    let mut gz = vec![0.0; qp.n_ineq];
    for &(i, j, v) in &qp.G {
        gz[i] += v * z[j];
    }
    for &(i, l1, l2) in &qp.soft {
        let s = (qp.lo[i] - gz[i]).max(gz[i] - qp.hi[i]).max(0.0);
        f += l1 * s + 0.5 * l2 * s * s;
    }
    f
}

/// The variables of the sparse QP (`dx_1..dx_N`, then `du_0..du_{N-1}`) for the control steps
/// `du` (stage-major): the state steps by forward substitution in the dynamics rows.
fn expand(qp: &SparseQp, du: &[f64]) -> Vec<f64> {
    let states = qp.n - du.len();
    let mut z = vec![0.0; qp.n];
    z[states..].copy_from_slice(du);
    let mut rows = vec![Vec::new(); qp.n_eq];
    for &t in &qp.E {
        rows[t.0].push(t);
    }
    // Row `k NX + i` is `dx_{k+1,i} - A_k dx_k - B_k du_k = c_k`, and `dx_{k+1,i}` is variable
    // `k NX + i`: everything else in it is known once the rows before it are done.
    for (row, entries) in rows.iter().enumerate() {
        let rest: f64 = entries
            .iter()
            .filter(|t| t.1 != row)
            .map(|t| t.2 * z[t.1])
            .sum();
        z[row] = qp.e[row] - rest;
    }
    z
}

/// The dense QP's variables for the control steps `du` (stage-major, at the columns `col`),
/// each slack the largest violation of its rows.
fn condense(qp: &DenseQp, nv: usize, col: impl Fn(usize) -> usize, du: &[f64]) -> Vec<f64> {
    let mut z = vec![0.0; qp.n()];
    for (i, &d) in du.iter().enumerate() {
        z[col(i)] = d;
    }
    for l in 0..qp.m() {
        let aw: f64 = (0..nv).map(|j| qp.A[(l, j)] * z[j]).sum();
        for j in nv..qp.n() {
            let sign = qp.A[(l, j)];
            let v = if sign > 0.0 {
                qp.lbA[l] - aw
            } else if sign < 0.0 {
                aw - qp.ubA[l]
            } else {
                continue;
            };
            z[j] = z[j].max(v);
        }
    }
    z
}

fn close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let worst = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst <= tol, "{what}: largest difference {worst:e}");
}

/// The exported QPs of a soft problem, solved apart (the dense one by the dense solver, the
/// sparse one by clarabel), give the solver's own QP step with every backend, and the same
/// objective, at a start that violates the soft row (nonzero slacks).
#[test]
fn the_exported_qps_of_a_soft_problem_give_the_solvers_step() {
    const N: usize = Escape::N;
    const NX: usize = Escape::NX;
    const NU: usize = Escape::NU;
    let fresh = |qp| {
        let mut s = Escape::solver_with(SqpOptions {
            qp,
            ..options(1e-8)
        });
        s.set_initial_state(&START).unwrap();
        s
    };
    let mut s = fresh(QpBackend::Dense);
    let (dense, sparse) = s.export_qp().unwrap();
    // The controls of the two axes are not coupled: two blocks, `ax` then `ay`, each from
    // stage N - 1 down to 0; one slack per stage after them.
    assert_eq!(s.qp_blocks(), [N, N]);
    let nv = N * NU;
    assert_eq!((dense.n(), dense.m()), (nv + N, N));
    let col = |i: usize| (i % NU) * N + (N - 1 - i / NU);
    assert_eq!(sparse.n, N * (NX + NU));
    assert_eq!(sparse.soft.len(), N);

    let mut blocks = s.qp_blocks().to_vec();
    blocks.extend([1; N]);
    let mut native = DenseQpSolver::new(dense.n(), dense.m(), DenseQpSettings::default());
    native.set_diagonal_blocks(&blocks).unwrap();
    let mut dsol = QpSolution::new(dense.n(), dense.m());
    native.solve(&dense, &mut dsol).unwrap();
    let du_dense: Vec<f64> = (0..nv).map(|i| dsol.z[col(i)]).collect();

    let mut ssol = SparseQpSolution::default();
    ClarabelQpSolver::new(ClarabelQpSettings::default())
        .solve(&sparse, &mut ssol)
        .unwrap();
    let (dx_sparse, du_sparse) = ssol.z.split_at(N * NX);

    // The slacks: the same in both, and nonzero.
    let slack_sparse: Vec<f64> = sparse.soft.iter().map(|&(i, ..)| ssol.slack[i]).collect();
    close("slacks", &dsol.z[nv..], &slack_sparse, 1e-8);
    let largest = slack_sparse.iter().fold(0.0, |a: f64, &b| a.max(b));
    assert!(largest > 0.01, "the soft row is violated: {largest}");

    close("du, dense against sparse", &du_dense, du_sparse, 1e-8);
    // Each QP's optimum has the other's objective in its own form.
    let f_sparse = sparse_objective(&sparse, &ssol.z);
    let f_from_dense = sparse_objective(&sparse, &expand(&sparse, &du_dense));
    assert!(
        (f_sparse - f_from_dense).abs() <= 1e-8 * f_sparse.abs().max(1.0),
        "sparse objective {f_sparse} vs {f_from_dense} at the dense QP's step"
    );
    let f_dense = dense_objective(&dense, &dsol.z);
    let f_from_sparse = dense_objective(&dense, &condense(&dense, nv, col, du_sparse));
    assert!(
        (f_dense - f_from_sparse).abs() <= 1e-8 * f_dense.abs().max(1.0),
        "dense objective {f_dense} vs {f_from_sparse} at the sparse QP's step"
    );
    // The objectives differ by the constant that condensing drops: the same decrease from
    // the zero step.
    let zero = vec![0.0; nv];
    let drop_sparse = f_sparse - sparse_objective(&sparse, &expand(&sparse, &zero));
    let drop_dense = f_dense - dense_objective(&dense, &condense(&dense, nv, col, &zero));
    assert!(
        (drop_sparse - drop_dense).abs() <= 1e-8 * drop_dense.abs().max(1.0),
        "decrease {drop_sparse} vs {drop_dense}"
    );

    // The solver's own QP step: one real-time iteration takes it in full.
    for qp in [QpBackend::Dense, QpBackend::Riccati, QpBackend::Clarabel] {
        let mut s = fresh(qp);
        s.rti_prepare();
        s.rti_feedback(&START).unwrap();
        let du: Vec<f64> = (0..N).flat_map(|k| s.control(k).to_vec()).collect();
        let dx: Vec<f64> = (1..=N)
            .flat_map(|k| (0..NX).map(move |i| (k, i)))
            .map(|(k, i)| s.state(k)[i] - START[i])
            .collect();
        close(&format!("{qp:?}: du of the dense QP"), &du, &du_dense, 1e-8);
        close(
            &format!("{qp:?}: du of the sparse QP"),
            &du,
            du_sparse,
            1e-8,
        );
        close(
            &format!("{qp:?}: dx of the sparse QP"),
            &dx,
            dx_sparse,
            1e-8,
        );
    }
}

/// The export of a hard problem has no slacks, and the soft problem's is the hard one with its
/// slack columns (one side per soft row: the disc row has only a lower bound).
#[test]
fn the_export_of_a_hard_problem_has_no_slacks() {
    let mut hard = EscapeHard::solver();
    hard.set_initial_state(&START).unwrap();
    let (hd, hs) = hard.export_qp().unwrap();
    let mut soft = Escape::solver();
    soft.set_initial_state(&START).unwrap();
    let (sd, ss) = soft.export_qp().unwrap();
    let nv = Escape::N * Escape::NU;
    assert_eq!((hd.n(), hd.m()), (nv, Escape::N));
    assert!(hs.soft.is_empty());
    assert_eq!(
        SparseQp {
            soft: Vec::new(),
            ..ss.clone()
        },
        hs
    );
    assert_eq!(ss.soft.len(), Escape::N);
    assert_eq!(sd.m(), hd.m());
    for j in 0..nv {
        for i in 0..nv {
            assert_eq!(sd.H[(i, j)], hd.H[(i, j)], "H[({i}, {j})]");
        }
        for l in 0..hd.m() {
            assert_eq!(sd.A[(l, j)], hd.A[(l, j)], "A[({l}, {j})]");
        }
    }
    assert_eq!(sd.g[..nv], hd.g[..]);
    assert_eq!((&sd.lb[..nv], &sd.ub[..nv]), (&hd.lb[..], &hd.ub[..]));
    assert_eq!((&sd.lbA, &sd.ubA), (&hd.lbA, &hd.ubA));
    for l in 0..sd.m() {
        for j in nv..sd.n() {
            assert_eq!(
                sd.A[(l, j)],
                f64::from(u8::from(j - nv == l)),
                "A[({l}, {j})]"
            );
        }
    }
}

/// Solves `$problem` from `$x0` with the SQP and with the interior point (its soft rows as
/// elastic pairs priced in the objective) and checks that they find the same optimum, slacks
/// and multipliers.
macro_rules! same_with_both_methods {
    ($problem:ident, $x0:expr, $params:expr) => {{
        let solve = |algorithm| {
            let mut s = $problem::solver_with(SqpOptions {
                algorithm,
                ..options(1e-9)
            });
            s.set_initial_state(&$x0).unwrap();
            let params: &[f64] = &$params;
            if !params.is_empty() {
                s.set_params(params).unwrap();
            }
            let r = s.solve().unwrap();
            assert_eq!(r.status, SolveStatus::Converged, "{algorithm:?}: {r}");
            (s, r)
        };
        let (sqp, a) = solve(Algorithm::Sqp);
        let (ip, b) = solve(Algorithm::InteriorPoint);
        for k in 0..=$problem::N {
            for (x, y) in sqp.state(k).iter().zip(ip.state(k)) {
                assert!((x - y).abs() < 1e-6, "state {k}: {x} vs {y}");
            }
            for (x, y) in sqp.slack(k).iter().zip(ip.slack(k)) {
                assert!((x - y).abs() < 1e-6, "slack {k}: {x} vs {y}");
            }
        }
        for k in 0..$problem::N {
            for (x, y) in sqp.control(k).iter().zip(ip.control(k)) {
                assert!((x - y).abs() < 1e-6, "control {k}: {x} vs {y}");
            }
        }
        assert!(
            (a.objective - b.objective).abs() < 1e-7 * a.objective.abs().max(1.0),
            "{a} vs {b}"
        );
        assert!((a.max_slack - b.max_slack).abs() < 1e-6, "{a} vs {b}");
        (a, b)
    }};
}

#[test]
fn the_interior_point_takes_soft_rows() {
    // Soft rows violated at the optimum, with l1 and l2, l1 only, and l2 only (equalities).
    let (a, _) = same_with_both_methods!(Escape, START, []);
    assert!(a.max_slack > 0.1);
    let (a, _) = same_with_both_methods!(EscapeL1, START, []);
    assert!(a.max_slack > 0.1);
    let (a, _) = same_with_both_methods!(SoftTrack, [0.0, 0.5], []);
    assert!(a.max_slack > 1e-3);
    // Soft rows met at the optimum (exact penalty): the hard solution.
    let (a, _) = same_with_both_methods!(SoftCart, [0.0, 0.0], [1e3]);
    assert!(a.max_slack < 1e-6, "{a}");
}

#[test]
fn the_interior_point_checks_soft_weights() {
    let mut s = SoftCart::solver_with(SqpOptions {
        algorithm: Algorithm::InteriorPoint,
        ..options(1e-8)
    });
    s.set_initial_state(&[0.0, 0.0]).unwrap();
    s.set_params(&[-1.0]).unwrap();
    let r = s.solve();
    assert!(
        matches!(
            r,
            Err(Error::InvalidSoftWeights {
                row: 1,
                terminal: false,
                ..
            })
        ),
        "{r:?}"
    );
}

//! A problem with soft rows solved with every QP backend: the condensed dense QP, the Riccati
//! interior point and Clarabel converge to the same solution (controls, states, slacks,
//! multipliers to `1e-8`) from an infeasible start.

use ocp_runtime::{QpBackend, SolveStatus, SqpOptions, ocp};

ocp! {
    /// A point mass that starts inside a disc its look-ahead point may not enter (soft, both
    /// weights) and should stop at the end (soft, l2 only).
    pub problem Escape {
        params [w];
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
            terminal += 10.0 * (sq(px - 2.0) + sq(py - 0.5)) + sq(vy);
        }
        subject_to {
            ax in -1.0..=1.0;
            ay in -1.0..=1.0;
            sq(px + 0.1 * ax) + sq(py + 0.1 * ay) >= 1.0, soft(l1 = w, l2 = 5.0);
        }
        terminal_constraints {
            vx == 0.0, soft(l2 = 50.0);
        }
    }
}

/// Controls, states, slacks, multipliers and the objective of a converged solve.
type Solution = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, f64);

fn solve(qp: QpBackend, w: f64, x0: &[f64]) -> Solution {
    let mut s = Escape::solver_with(SqpOptions {
        tol: 1e-9,
        max_iter: 500,
        qp,
        ..Default::default()
    });
    s.set_params(&[w]).unwrap();
    s.set_initial_state(x0).unwrap();
    let r = s.solve().unwrap();
    assert_eq!(r.status, SolveStatus::Converged, "{qp:?}, w = {w}: {r:?}");
    let n = Escape::N;
    (
        (0..n).flat_map(|k| s.control(k).to_vec()).collect(),
        (0..=n).flat_map(|k| s.state(k).to_vec()).collect(),
        (0..=n).flat_map(|k| s.slack(k).to_vec()).collect(),
        (0..=n)
            .flat_map(|k| s.constraint_multipliers(k).to_vec())
            .chain(s.terminal_multipliers().iter().copied())
            .collect(),
        r.objective,
    )
}

fn assert_same(what: &str, a: &Solution, b: &Solution) {
    let parts = [
        ("u", &a.0, &b.0),
        ("x", &a.1, &b.1),
        ("s", &a.2, &b.2),
        ("mu", &a.3, &b.3),
    ];
    for (v, x, y) in parts {
        assert_eq!(x.len(), y.len());
        for (i, (p, q)) in x.iter().zip(y.iter()).enumerate() {
            assert!(
                (p - q).abs() <= 1e-8 * (1.0 + p.abs()),
                "{what}: {v}[{i}] {p} vs {q}"
            );
        }
    }
    assert!(
        (a.4 - b.4).abs() <= 1e-8 * (1.0 + a.4.abs()),
        "{what}: objective"
    );
}

#[test]
fn every_backend_solves_soft_problems_alike() {
    // inside the disc: the disc row is violated at the solution
    for (w, x0, violated) in [(10.0, [0.3, 0.1, 0.0, 0.0], true)] {
        let dense = solve(QpBackend::Dense, w, &x0);
        let smax = dense.2.iter().fold(0.0f64, |a, s| a.max(*s));
        assert_eq!(smax > 1e-3, violated, "w = {w}: largest slack {smax}");
        for qp in [QpBackend::Riccati, QpBackend::Clarabel] {
            assert_same(&format!("{qp:?}, w = {w}"), &dense, &solve(qp, w, &x0));
        }
    }
}

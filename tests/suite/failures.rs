//! Failures that say where: a solve that ends at its iteration limit or shows the problem
//! infeasible names the worst row by its source text and stage, and the worst dynamics defect
//! by its state and stage, with either method.

use ocp_runtime::{Algorithm, SolveStatus, SqpOptions, Where, ocp};

ocp! {
    /// A cart that must reach p = 1 at rest, with a force too weak to do it in one second.
    pub problem WeakCart {
        states [p, v];
        controls [f];
        params [fmax];
        horizon 10;
        dt 0.1;
        hessian exact;
        dynamics {
            dot(p) = v;
            dot(v) = f;
        }
        minimize {
            stage += sq(f);
        }
        subject_to {
            f in -fmax..=fmax;
            for i in 0..1 {
                sq(v) <= 4.0 + i;
            }
        }
        terminal_constraints {
            p + 0.1 * sq(p) == 1.1;
            v == 0.0;
        }
    }
}

fn solver(algorithm: Algorithm, fmax: f64, max_iter: usize) -> WeakCartSolver {
    let mut s = WeakCart::solver_with(SqpOptions {
        algorithm,
        max_iter,
        ..SqpOptions::trajectory()
    });
    s.set_params(&[fmax]).unwrap();
    s.set_initial_state(&[0.0, 0.0]).unwrap();
    s
}

/// At the iteration limit the report names the worst row and defect, and the larger is the
/// report's violation; a converged solve names none.
#[test]
fn an_iteration_limit_says_where() {
    for algorithm in [Algorithm::InteriorPoint, Algorithm::Sqp] {
        let r = solver(algorithm, 10.0, 1).solve().unwrap();
        assert_eq!(r.status, SolveStatus::IterationLimit, "{algorithm:?}");
        let row = r
            .worst_constraint
            .expect("one step does not meet the curved row");
        assert_eq!(row.at, Where::Terminal);
        assert_eq!(row.what, "p + 0.1 * sq(p) == 1.1");
        assert_eq!(row.stage, 10);
        let worst = row.amount.max(r.worst_defect.map_or(0.0, |d| d.amount));
        assert_eq!(worst, r.violation, "{algorithm:?}: {r}");
        let text = r.to_string();
        assert!(
            text.contains("IterationLimit") && text.contains("terminal `p + 0.1 * sq(p) == 1.1`"),
            "{text}"
        );

        let r = solver(algorithm, 10.0, 200).solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "{algorithm:?}");
        assert_eq!((r.worst_constraint, r.worst_defect), (None, None));
    }
}

/// With the force bounded by 0.1 the cart cannot travel 1 m in a second: both methods say
/// `Infeasible`, and name the terminal row as the one that stays violated. The interior
/// point's verdict is its restoration phase converged: a stationary point of the violation.
#[test]
fn infeasibility_says_where() {
    for algorithm in [Algorithm::InteriorPoint, Algorithm::Sqp] {
        let mut s = solver(algorithm, 0.1, 200);
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Infeasible, "{algorithm:?}: {r}");
        let row = r.worst_constraint.expect("a row stays violated");
        assert_eq!(row.at, Where::Terminal, "{algorithm:?}: {r}");
        assert!(
            row.what == "p + 0.1 * sq(p) == 1.1" || row.what == "v == 0.0",
            "{r}"
        );
        assert!(row.amount > 0.1, "{r}");
        // The controls press against their bound all the way.
        assert!(s.control(0)[0] > 0.099, "{algorithm:?}: {:?}", s.control(0));
    }
}

/// With `Algorithm::Auto` the interior point that follows an SQP which finds the linearised
/// rows inconsistent shares the SQP's iteration budget: the report counts both, and a budget
/// too small for the certificate ends at `IterationLimit`, not at `Infeasible`.
#[test]
fn the_fallback_shares_the_iteration_budget() {
    let run = |max_iter| {
        let mut s = WeakCart::solver_with(SqpOptions {
            max_iter,
            ..Default::default()
        });
        s.set_params(&[0.1]).unwrap();
        s.set_initial_state(&[0.0, 0.0]).unwrap();
        s.solve().unwrap()
    };
    let full = run(200);
    assert_eq!(full.status, SolveStatus::Infeasible, "{full}");
    assert!(full.iterations <= 200, "{full}");
    // The SQP alone: a budget it uses up leaves the interior point nothing.
    let sqp = WeakCart::solver_with(SqpOptions {
        algorithm: Algorithm::Sqp,
        max_iter: 200,
        ..Default::default()
    });
    let mut sqp = sqp;
    sqp.set_params(&[0.1]).unwrap();
    sqp.set_initial_state(&[0.0, 0.0]).unwrap();
    let alone = sqp.solve().unwrap();
    assert_eq!(alone.status, SolveStatus::Infeasible, "{alone}");
    assert!(
        full.iterations > alone.iterations,
        "the interior point's iterations are counted: {full} vs {alone}"
    );
    let short = run(alone.iterations + 1);
    assert!(short.iterations <= alone.iterations + 1, "{short}");
    assert_eq!(short.status, SolveStatus::IterationLimit, "{short}");
}

ocp! {
    /// A pendulum swung up: its dynamics are curved, so one step does not close a defect.
    pub problem Swing {
        states [th, w];
        controls [f];
        horizon 10;
        dt 0.1;
        hessian exact;
        dynamics {
            dot(th) = w;
            dot(w) = -9.81 * sin(th) + f;
        }
        minimize {
            stage += sq(f);
        }
        terminal_constraints {
            th == 3.0;
            w == 0.0;
        }
    }
}

/// A defect is named by its state and interval: a state guess off the dynamics, one
/// iteration.
#[test]
fn a_defect_says_where() {
    let mut s = Swing::solver_with(SqpOptions {
        max_iter: 1,
        ..SqpOptions::trajectory()
    });
    s.set_initial_state(&[0.0, 0.0]).unwrap();
    for k in 1..=10 {
        let w = if k == 4 { 3.0 } else { 1.0 };
        s.set_state_guess(k, &[0.3 * k as f64, w]).unwrap();
    }
    let r = s.solve().unwrap();
    assert_eq!(r.status, SolveStatus::IterationLimit);
    let d = r.worst_defect.expect("the guess breaks the dynamics");
    assert_eq!(d.at, Where::Dynamics);
    assert!(d.what == "th" || d.what == "w", "{d}");
    assert!(r.to_string().contains("the dynamics of"), "{r}");
}

/// A row of a loop is named with the loop variable's value.
#[test]
fn rows_of_loops_carry_their_index() {
    use ocp_runtime::Problem;
    assert_eq!(
        <WeakCart as Problem<2, 1, 1, 2, 2>>::CONSTRAINT_TEXT,
        ["f in -fmax..=fmax", "sq(v) <= 4.0 + i (i = 0)"],
    );
}

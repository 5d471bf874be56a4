//! A problem without `minimize` is a feasibility problem: the solver looks for any trajectory
//! that satisfies the dynamics and the constraints.
#![deny(warnings)]

use ocp_runtime::{SolveStatus, ocp};

ocp! {
    /// Bring a cart to rest at 1 with bounded force; nothing is minimised.
    pub problem Reach {
        states [p, v];
        controls [f];
        horizon 30;
        dt 0.1;
        dynamics {
            dot(p) = v;
            dot(v) = f;
        }
        subject_to {
            f in -1.0..=1.0;
        }
        terminal_constraints {
            p == 1.0;
            v == 0.0;
        }
    }
}

fn main() -> Result<(), ocp_runtime::Error> {
    let mut s = Reach::solver();
    s.set_initial_state(&[0.0, 0.0])?;
    let report = s.solve()?;
    assert_eq!(report.status, SolveStatus::Converged);
    let end = s.state(Reach::N);
    assert!(
        (end[0] - 1.0).abs() < 1e-6 && end[1].abs() < 1e-6,
        "{end:?}"
    );
    for k in 0..Reach::N {
        assert!(s.control(k)[0].abs() <= 1.0 + 1e-9);
    }
    Ok(())
}

// After a mistake in the problem, code that uses the problem still type-checks against stubs:
// only the macro's error is reported.
use ocp_runtime::ocp;

ocp! {
    /// A differential-drive robot.
    problem Robot {
        states   [px, py, theta];
        controls [v, omega];
        horizon  20;
        dt       0.1;
        dynamics {
            dot(px)    = v * cos(theta);
            dot(py)    = v * sin(theta);
            dot(theta) = omegaa;
        }
        minimize {
            stage += sq(px - 1.0) + sq(py) + sq(v) + sq(omega);
        }
    }
}

fn main() {
    let f: [f64; 3] = Robot::ode(&[0.0; 3], &[0.0; 2], &[]);
    let next = Robot::discrete_dynamics(&[0.0; 3], &[0.0; 2], &[]);
    let (a, b) = Robot::discrete_dynamics_jacobian(&f, &[0.0; 2], &[]);
    let solver: RobotSolver = Robot::solver();
    let _ = (next, a, b, solver.options(), Robot::NX + Robot::NC, Robot::DT);
}

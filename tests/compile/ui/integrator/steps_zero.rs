// An implicit integrator with no steps per interval.
use ocp_runtime::ocp;

ocp! {
    /// A differential-drive robot.
    problem Robot {
        states   [px, py, theta];
        controls [v, omega];
        horizon  20;
        dt       0.1;
        integrator radau(stages = 2, steps = 0);
        dynamics {
            dot(px)    = v * cos(theta);
            dot(py)    = v * sin(theta);
            dot(theta) = omega;
        }
        minimize {
            stage += sq(px - 1.0) + sq(py) + sq(v) + sq(omega);
        }
    }
}

fn main() {}

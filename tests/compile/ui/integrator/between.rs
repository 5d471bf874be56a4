// Rows between the samples need the states inside the step.
use ocp_runtime::ocp;

ocp! {
    /// A differential-drive robot.
    problem Robot {
        states   [px, py, theta];
        controls [v, omega];
        horizon  20;
        dt       0.1;
        integrator gauss(stages = 2);
        dynamics {
            dot(px)    = v * cos(theta);
            dot(py)    = v * sin(theta);
            dot(theta) = omega;
        }
        minimize {
            stage += sq(px - 1.0) + sq(py) + sq(v) + sq(omega);
        }
        subject_to {
            px * px <= 4.0, between(4);
        }
    }
}

fn main() {}

// `min` has no derivative where its arguments meet, in method syntax too.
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
            dot(theta) = omega.min(0.5);
        }
        minimize {
            stage += sq(px - 1.0) + sq(py) + sq(v) + sq(omega);
        }
    }
}

fn main() {}

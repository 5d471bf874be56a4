// Independent mistakes are all reported in one compile: an unknown name, a non-smooth function
// and a control in the terminal cost.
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
            stage += abs(px - 1.0) + sq(py) + sq(v) + sq(omega);
            terminal += sq(v);
        }
    }
}

fn main() {}

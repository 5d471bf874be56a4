// A name that depends on a control cannot appear in a terminal constraint.
use ocp_runtime::ocp;

ocp! {
    /// A point mass on a line.
    problem Mass {
        states   [p, v];
        controls [f];
        horizon  20;
        dt       0.1;
        let thrust = f + 0.1 * v;
        dynamics {
            dot(p) = v;
            dot(v) = thrust;
        }
        minimize {
            stage += sq(p) + sq(f);
        }
        terminal_constraints {
            thrust == 0.0;
        }
    }
}

fn main() {}

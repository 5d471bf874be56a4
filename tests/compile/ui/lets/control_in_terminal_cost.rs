// A name that depends on a control cannot appear in the terminal cost.
use ocp_runtime::ocp;

ocp! {
    /// A point mass on a line.
    problem Mass {
        states   [p, v];
        controls [f];
        horizon  20;
        dt       0.1;
        let power = f * v;
        dynamics {
            dot(p) = v;
            dot(v) = f;
        }
        minimize {
            stage += sq(p) + sq(power);
            terminal += 10.0 * sq(p) + power;
        }
    }
}

fn main() {}

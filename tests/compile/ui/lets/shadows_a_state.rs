// A `let` cannot take the name of a state, control, param or constant.
use ocp_runtime::ocp;

ocp! {
    /// A point mass on a line.
    problem Mass {
        states   [p, v];
        controls [f];
        horizon  20;
        dt       0.1;
        let v = 2.0 * f;
        dynamics {
            dot(p) = v;
            dot(v) = f;
        }
        minimize {
            stage += sq(p) + sq(f);
        }
    }
}

fn main() {}

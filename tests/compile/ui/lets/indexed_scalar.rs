// A scalar `let` has no index.
use ocp_runtime::ocp;

ocp! {
    /// A point mass on a line.
    problem Mass {
        states   [p, v];
        controls [f];
        horizon  20;
        dt       0.1;
        let drag = 0.1 * v;
        dynamics {
            dot(p) = v;
            dot(v) = f - drag[0];
        }
        minimize {
            stage += sq(p) + sq(f);
        }
    }
}

fn main() {}

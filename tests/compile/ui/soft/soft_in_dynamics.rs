// `soft(…)` follows a constraint, nothing else.
use ocp_runtime::ocp;

ocp! {
    /// A point mass on a line.
    problem Mass {
        states   [p, v];
        controls [f];
        horizon  20;
        dt       0.1;
        dynamics {
            dot(p) = v, soft(l1 = 1.0);
            dot(v) = f;
        }
        minimize {
            stage += sq(p) + sq(f);
        }
    }
}

fn main() {}

// `lsq(…)` is a whole cost term, not a function.
use ocp_runtime::ocp;

ocp! {
    /// A point mass on a line.
    problem Mass {
        states   [p, v];
        controls [f];
        horizon  20;
        dt       0.1;
        dynamics {
            dot(p) = v;
            dot(v) = f;
        }
        minimize {
            stage += 2.0 * lsq(p, 0.1 * f);
        }
    }
}

fn main() {}

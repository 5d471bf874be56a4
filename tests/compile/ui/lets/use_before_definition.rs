// A block-level `let` is visible only after it, in the rest of its block.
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
            dot(v) = accel;
            let accel = f - 0.1 * v;
        }
        minimize {
            stage += sq(p) + sq(f);
        }
    }
}

fn main() {}

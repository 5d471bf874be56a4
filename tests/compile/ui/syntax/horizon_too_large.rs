// A horizon whose solver would not fit in memory.
use ocp_runtime::ocp;

ocp! {
    /// A cart on a rail.
    problem Cart {
        states   [p, v];
        controls [f];
        horizon  100000;
        dt       0.1;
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

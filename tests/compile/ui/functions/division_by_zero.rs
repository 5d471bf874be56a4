// A division by a divisor that is the constant zero.
use ocp_runtime::ocp;

ocp! {
    /// A cart on a rail.
    problem Cart {
        states   [p, v];
        controls [f];
        horizon  20;
        dt       0.1;
        dynamics {
            dot(p) = v;
            dot(v) = f / (1.0 - 1.0);
        }
        minimize {
            stage += sq(p) + sq(f);
        }
    }
}

fn main() {}

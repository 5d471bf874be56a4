// Constant bounds that no value satisfies.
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
            dot(v) = f;
        }
        minimize {
            stage += sq(p) + sq(f);
        }
        subject_to {
            f in 1.0..=-1.0;
        }
    }
}

fn main() {}

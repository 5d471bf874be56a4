// A section keyword the language does not have, and none is close.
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
        objective {
            stage += sq(v);
        }
    }
}

fn main() {}

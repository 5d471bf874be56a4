// `sqrt` and `ln` of constants outside their domains.
use ocp_runtime::ocp;

ocp! {
    /// A cart on a rail.
    problem Cart {
        const D = -2.0;
        states   [p, v];
        controls [f];
        horizon  20;
        dt       0.1;
        dynamics {
            dot(p) = v * sqrt(D);
            dot(v) = f + ln(0.0) * v;
        }
        minimize {
            stage += sq(p) + sq(f);
        }
    }
}

fn main() {}

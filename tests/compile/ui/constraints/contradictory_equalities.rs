// Two equalities on one expression that cannot both hold.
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
        terminal_constraints {
            p + v == 1.0;
            p + v == 2.0;
        }
    }
}

fn main() {}

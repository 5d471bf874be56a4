// An integer constant that overflows, reported once and nothing else.
use ocp_runtime::ocp;

ocp! {
    /// A cart on a rail.
    problem Cart {
        const K = 9223372036854775807 + 1;
        states   [p, v; K];
        controls [f];
        horizon  20;
        dt       0.1;
        dynamics {
            for i in 0..K {
                dot(p[i]) = v[i];
                dot(v[i]) = f;
            }
        }
        minimize {
            stage += sq(f);
        }
    }
}

fn main() {}

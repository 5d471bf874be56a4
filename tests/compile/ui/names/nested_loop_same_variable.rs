// A loop variable reused by an inner loop would hide the outer one.
use ocp_runtime::ocp;

ocp! {
    /// A cart on a rail.
    problem Cart {
        const K = 3;
        states   [p, v; K];
        controls [f];
        horizon  20;
        dt       0.1;
        dynamics {
            for i in 0..K {
                dot(p[i]) = v[i];
                for i in 0..K {
                    dot(v[i]) = f;
                }
            }
        }
        minimize {
            stage += sq(f);
        }
    }
}

fn main() {}

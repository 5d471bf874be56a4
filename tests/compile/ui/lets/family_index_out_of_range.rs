// A family is defined for the range of its loop only.
use ocp_runtime::ocp;

ocp! {
    /// A point mass on a line.
    problem Mass {
        states   [p, v];
        controls [f];
        horizon  20;
        dt       0.1;
        const K = 3;
        params [w; K];
        for i in 0..K {
            let spring[i] = w[i] * p;
        }
        dynamics {
            dot(p) = v;
            dot(v) = f - spring[0] - spring[1] - spring[K];
        }
        minimize {
            stage += sq(p) + sq(f);
        }
    }
}

fn main() {}

// A constant weight must be positive.
use ocp_runtime::ocp;

ocp! {
    /// A point mass on a line.
    problem Mass {
        states   [p, v];
        controls [f];
        params   [w];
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
            p <= 1.0, soft(l1 = 10.0, l2 = 0.0);
        }
    }
}

fn main() {}

// A weight may use constants and params, never controls.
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
            f in -1.0..=1.0, soft(l2 = sq(f) + w);
        }
    }
}

fn main() {}

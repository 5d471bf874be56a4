// Two `let`s in scope cannot share a name.
use ocp_runtime::ocp;

ocp! {
    /// A point mass on a line.
    problem Mass {
        states   [p, v];
        controls [f];
        horizon  20;
        dt       0.1;
        let drag = 0.1 * v;
        dynamics {
            let drag = 0.2 * sq(v);
            dot(p) = v;
            dot(v) = f - drag;
        }
        minimize {
            stage += sq(p) + sq(f);
        }
    }
}

fn main() {}

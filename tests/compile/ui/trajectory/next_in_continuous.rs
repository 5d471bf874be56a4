// `next(…)` in a continuous `dynamics` block.
use ocp_runtime::ocp;

ocp! {
    problem Cart {
        states [p, v];
        controls [f];
        horizon 10;
        dt 0.1;
        dynamics {
            next(p) = p + 0.1 * v;
            dot(v) = f;
        }
        minimize { stage += sq(p) + sq(f); }
    }
}

fn main() {}

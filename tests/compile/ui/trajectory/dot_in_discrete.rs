// `dot(…)` in a `dynamics discrete` block.
use ocp_runtime::ocp;

ocp! {
    problem Map {
        states [p, v];
        controls [f];
        horizon 10;
        dynamics discrete {
            next(p) = p + 0.1 * v;
            dot(v) = f;
        }
        minimize { stage += sq(p) + sq(f); }
    }
}

fn main() {}

// `between(…)` on a discrete map: there is nothing between the samples.
use ocp_runtime::ocp;

ocp! {
    problem Map {
        states [p];
        controls [f];
        horizon 10;
        dynamics discrete {
            next(p) = p + f;
        }
        minimize { stage += sq(p) + sq(f); }
        subject_to { sq(p) <= 4.0, between(4); }
    }
}

fn main() {}

// A state of a discrete map without its `next` equation.
use ocp_runtime::ocp;

ocp! {
    problem Map {
        states [p, v];
        controls [f];
        horizon 10;
        dynamics discrete {
            next(p) = p + v;
        }
        minimize { stage += sq(p) + sq(f); }
    }
}

fn main() {}

// An integrator for a discrete map.
use ocp_runtime::ocp;

ocp! {
    problem Map {
        states [p];
        controls [f];
        horizon 10;
        integrator rk4;
        dynamics discrete {
            next(p) = p + f;
        }
        minimize { stage += sq(p) + sq(f); }
    }
}

fn main() {}

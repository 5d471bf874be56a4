// A nonuniform grid for a discrete map.
use ocp_runtime::ocp;

ocp! {
    problem Cart {
        states [p, v];
        controls [a];
        horizon 4;
        dt [0.1, 0.2, 0.3, 0.4];
        dynamics discrete { next(p) = p + v; next(v) = v + a; }
        minimize { stage += sq(a); }
        subject_to { a in -1.0..=1.0; }
    }
}

fn main() {}

// A grid of three intervals for a horizon of four.
use ocp_runtime::ocp;

ocp! {
    problem Cart {
        states [p, v];
        controls [a];
        horizon 4;
        dt [0.1, 0.2, 0.3];
        dynamics { dot(p) = v; dot(v) = a; }
        minimize { stage += sq(a); }
        subject_to { a in -1.0..=1.0; }
    }
}

fn main() {}

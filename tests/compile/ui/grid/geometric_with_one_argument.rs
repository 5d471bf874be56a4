// `geometric` takes the first interval and the ratio.
use ocp_runtime::ocp;

ocp! {
    problem Cart {
        states [p, v];
        controls [a];
        horizon 4;
        dt geometric(0.1);
        dynamics { dot(p) = v; dot(v) = a; }
        minimize { stage += sq(a); }
        subject_to { a in -1.0..=1.0; }
    }
}

fn main() {}

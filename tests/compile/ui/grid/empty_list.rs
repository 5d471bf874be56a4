// An empty grid.
use ocp_runtime::ocp;

ocp! {
    problem Cart {
        states [p, v];
        controls [a];
        horizon 4;
        dt [];
        dynamics { dot(p) = v; dot(v) = a; }
        minimize { stage += sq(a); }
        subject_to { a in -1.0..=1.0; }
    }
}

fn main() {}

// A global in a bound: bounds use constants and params only.
use ocp_runtime::ocp;

ocp! {
    problem Design {
        states [p, v];
        controls [a];
        globals [k];
        horizon 20;
        dt 0.1;
        dynamics { dot(p) = v; dot(v) = -k * p + a; }
        minimize { stage += sq(a); }
        subject_to { a in -k..=1.0; }
    }
}

fn main() {}

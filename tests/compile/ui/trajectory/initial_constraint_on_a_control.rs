// An initial constraint on a control.
use ocp_runtime::ocp;

ocp! {
    problem Launch {
        states [p, v];
        controls [a];
        horizon 20;
        dt 0.1;
        dynamics { dot(p) = v; dot(v) = a; }
        minimize { stage += sq(a); }
        initial_constraints { p == 0.0; a <= 1.0; }
    }
}

fn main() {}

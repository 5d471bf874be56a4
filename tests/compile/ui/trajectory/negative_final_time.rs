// A final time allowed below zero.
use ocp_runtime::ocp;

ocp! {
    problem MinTime {
        states [p, v];
        controls [a];
        time free in -1.0..=10.0;
        horizon 20;
        dynamics { dot(p) = v; dot(v) = a; }
        minimize { terminal += T; }
    }
}

fn main() {}

// `dt` with free final time, whose interval is T / N.
use ocp_runtime::ocp;

ocp! {
    problem MinTime {
        states [p, v];
        controls [a];
        time free in 0.1..=10.0;
        horizon 20;
        dt 0.1;
        dynamics { dot(p) = v; dot(v) = a; }
        minimize { terminal += T; }
    }
}

fn main() {}

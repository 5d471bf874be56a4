// `time` without `free`.
use ocp_runtime::ocp;

ocp! {
    problem MinTime {
        states [p, v];
        controls [a];
        time in 0.1..=10.0;
        horizon 20;
        dynamics { dot(p) = v; dot(v) = a; }
        minimize { terminal += p; }
    }
}

fn main() {}

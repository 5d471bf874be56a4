// `time free` names `T`, which is already a state.
use ocp_runtime::ocp;

ocp! {
    problem MinTime {
        states [p, T];
        controls [a];
        time free in 0.1..=10.0;
        horizon 20;
        dynamics { dot(p) = T; dot(T) = a; }
        minimize { terminal += p; }
    }
}

fn main() {}

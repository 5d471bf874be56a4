// An equation for `T`, which is constant over the horizon.
use ocp_runtime::ocp;

ocp! {
    problem MinTime {
        states [p, v];
        controls [a];
        time free in 0.1..=10.0;
        horizon 20;
        dynamics { dot(p) = v; dot(v) = a; dot(T) = 1.0; }
        minimize { terminal += T; }
    }
}

fn main() {}

// An equation for a global, which is constant over the horizon.
use ocp_runtime::ocp;

ocp! {
    problem Design {
        states [p, v];
        controls [a];
        globals [k];
        horizon 20;
        dt 0.1;
        dynamics { dot(p) = v; dot(v) = -k * p + a; dot(k) = 0.0; }
        minimize { stage += sq(a); }
    }
}

fn main() {}

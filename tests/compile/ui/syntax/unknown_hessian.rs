use ocp_runtime::ocp;

ocp! {
    problem P {
        states [x];
        controls [u];
        horizon 10;
        dt 0.1;
        hessian newton;
        dynamics { dot(x) = u; }
        minimize { stage += sq(x) + sq(u); }
    }
}

fn main() {}

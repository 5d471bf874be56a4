// The number of sub-intervals is an integer constant.
use ocp_runtime::ocp;

ocp! {
    pub problem P {
        const K = 3;
        states [px, py];
        controls [vx, vy];
        params [q0, q1];
        horizon 10;
        dt 0.1;
        dynamics {
            dot(px) = vx;
            dot(py) = vy;
        }
        minimize {
            stage += sq(vx) + sq(vy) + 0.0;
        }
        subject_to {
            px >= 0.0, between(2.5);
            py >= 0.0, between(q0);
        }
    }
}

fn main() {}

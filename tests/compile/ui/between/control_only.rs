// Controls are held over the interval: the row would repeat itself.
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
            sq(vx) + sq(vy) <= 1.0, between(4);
        }
    }
}

fn main() {}

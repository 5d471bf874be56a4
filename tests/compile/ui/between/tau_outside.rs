// `tau` is the fraction of the interval of a `between` constraint's point: it has no value
// anywhere else, and neither has a `let` that uses it.
use ocp_runtime::ocp;

ocp! {
    pub problem P {
        states [px, py];
        controls [vx, vy];
        params [q0, q1];
        let lerp = q0 + tau * (q1 - q0);
        horizon 10;
        dt 0.1;
        dynamics {
            dot(px) = vx + tau;
            dot(py) = vy;
        }
        minimize {
            stage += sq(vx) + sq(vy) + sq(px - lerp);
        }
        subject_to {
            px >= q0 + tau * (q1 - q0);
            py >= lerp, between(4);
        }
    }
}

fn main() {}

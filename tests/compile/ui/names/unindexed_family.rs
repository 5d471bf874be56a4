// A family member used without its index.
use ocp_runtime::ocp;

ocp! {
    /// Three robots.
    problem Robots {
        const K = 3;
        states   [x, y; K];
        controls [vx, vy; K];
        horizon  20;
        dt       0.1;
        dynamics {
            for i in 0..K {
                dot(x[i]) = vx[i];
                dot(y[i]) = vy[i];
            }
        }
        minimize {
            for i in 0..K {
                stage += sq(x) + sq(y[i]) + sq(vx[i]) + sq(vy[i]);
            }
        }
    }
}

fn main() {}

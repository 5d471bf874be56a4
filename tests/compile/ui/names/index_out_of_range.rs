// An index one past the end of a family, after index arithmetic.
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
                dot(y[i]) = vy[i] + 0.1 * x[i + 1];
            }
        }
        minimize {
            for i in 0..K {
                stage += sq(x[i]) + sq(y[i]) + sq(vx[i]) + sq(vy[i]);
            }
        }
    }
}

fn main() {}

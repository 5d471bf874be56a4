//! The language's extensions as DESIGN.md writes them: problem-level names, families defined in
//! a loop, block-level names in a loop body, a soft constraint.
use ocp_runtime::ocp;

ocp! {
    pub problem Chain {
        const NF = 3;
        const D = 1.0;
        const L = 0.033;
        const MASS = 0.033;
        states [px, py, vx, vy; NF];
        states [ex, ey];
        controls [ux, uy];
        horizon 10;
        dt 0.1;
        // problem-level names, visible in every block; a family is defined in a loop
        for i in 0..NF {
            let r2[i] = sq(px[i]) + sq(py[i]);       // squared distance from the anchor
        }
        let speed = hypot(ux, uy);
        dynamics {
            for i in 0..NF {
                let f = D * (1.0 - L / sqrt(r2[i])) / MASS;   // block-local: the rest of this body
                dot(px[i]) = vx[i];
                dot(py[i]) = vy[i];
                dot(vx[i]) = -f * px[i];
                dot(vy[i]) = -f * py[i] - 9.81;
            }
            dot(ex) = ux;
            dot(ey) = uy;
        }
        minimize {
            for i in 0..NF {
                stage += r2[i] + sq(vx[i]) + sq(vy[i]);
            }
            stage += lsq(ex - 1.0, 0.1 * speed);
            terminal += lsq(10.0 * (ex - 1.0), 10.0 * ey);
        }
        subject_to {
            speed <= 1.0;
            sq(px[0] - 3.0) + sq(py[0] - 1.5) >= 1.0, soft(l1 = 1000.0, l2 = 10.0);
        }
    }
}

fn main() {
    let x = [0.5; Chain::NX];
    let next = Chain::discrete_dynamics(&x, &[0.1, 0.2], &[]);
    assert!(next.iter().all(|v| v.is_finite()));
}

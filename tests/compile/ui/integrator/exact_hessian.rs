// The exact Lagrangian Hessian through an implicit step of free length is not generated.
use ocp_runtime::ocp;

ocp! {
    /// A double integrator moved in minimum time.
    problem Fast {
        states   [p, v];
        controls [a];
        time free in 0.5..=10.0;
        horizon  20;
        integrator radau(stages = 3);
        hessian exact;
        dynamics {
            dot(p) = v;
            dot(v) = a;
        }
        minimize {
            terminal += T;
        }
        subject_to {
            a in -1.0..=1.0;
        }
        terminal_constraints {
            p == 1.0;
            v == 0.0;
        }
    }
}

fn main() {}

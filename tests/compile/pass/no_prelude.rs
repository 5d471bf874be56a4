//! Hygiene: the generated code names everything by absolute path, so it compiles in a crate
//! without the standard prelude.
#![no_implicit_prelude]
#![deny(warnings)]

::ocp_runtime::ocp! {
    /// A double integrator.
    pub problem Bare {
        states [q, qd];
        controls [f];
        horizon 4;
        dt 0.5;
        integrator euler(steps = 2);
        dynamics {
            dot(q) = qd;
            dot(qd) = f - 0.1 * qd.tanh();
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += 10.0 * sq(q);
        }
        subject_to {
            f in -1.0..=1.0;
        }
    }
}

fn main() {
    let next = Bare::discrete_dynamics(&[1.0, 0.0], &[0.5], &[]);
    let _ = next;
    let _solver: BareSolver = Bare::solver();
}

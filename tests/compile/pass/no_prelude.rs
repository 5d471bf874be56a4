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

::ocp_runtime::ocp! {
    /// The same under Radau IIA steps of free length, with the exact Hessian.
    pub problem BareImplicit {
        states [q, qd];
        controls [f];
        time free in 0.5..=5.0;
        horizon 4;
        integrator radau(stages = 2, steps = 2);
        hessian exact;
        dynamics {
            dot(q) = qd;
            dot(qd) = f - 0.1 * qd.tanh();
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += T;
        }
        subject_to {
            f in -1.0..=1.0;
        }
    }
}

fn main() {
    let next = Bare::discrete_dynamics(&[1.0, 0.0], &[0.5], &[]);
    let _ = next;
    let next = BareImplicit::try_discrete_dynamics(&[1.0, 0.0, 1.0], &[0.5], &[]);
    ::std::assert!(next.is_ok());
    let _solver: BareImplicitSolver = BareImplicit::solver();
    let _solver: BareSolver = Bare::solver();
}

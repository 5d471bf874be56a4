//! The user's names do not reach into the generated code: a problem may be named like any
//! argument, output or temporary of the functions generated for it.
#![deny(warnings)]
#![allow(non_camel_case_types)]

use ocp_runtime::ocp;

ocp! {
    /// A problem named `A`, like a name inside the generated code.
    pub problem A {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `B`, like a name inside the generated code.
    pub problem B {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `Q`, like a name inside the generated code.
    pub problem Q {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `R`, like a name inside the generated code.
    pub problem R {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `S`, like a name inside the generated code.
    pub problem S {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `x`, like a name inside the generated code.
    pub problem x {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `u`, like a name inside the generated code.
    pub problem u {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `p`, like a name inside the generated code.
    pub problem p {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `g`, like a name inside the generated code.
    pub problem g {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `lo`, like a name inside the generated code.
    pub problem lo {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `hi`, like a name inside the generated code.
    pub problem hi {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `Cx`, like a name inside the generated code.
    pub problem Cx {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `next`, like a name inside the generated code.
    pub problem next {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `gx`, like a name inside the generated code.
    pub problem gx {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }

    /// A problem named `options`, like a name inside the generated code.
    pub problem options {
        states [q];
        controls [f];
        params [w];
        horizon 3;
        dt 0.5;
        hessian exact;
        dynamics {
            dot(q) = f * w;
        }
        minimize {
            stage += sq(q) + sq(f);
            terminal += sq(q);
        }
        subject_to {
            f in -w..=w;
            q * f <= 1.0;
        }
        terminal_constraints {
            q >= -1.0;
        }
    }
}

fn main() {
    let (a, _) = A::discrete_dynamics_jacobian(&[1.0], &[0.5], &[2.0]);
    assert_eq!(a, [[1.0]]);
    let step = options::discrete_dynamics(&[1.0], &[0.5], &[2.0]);
    assert!((step[0] - 1.5).abs() < 1e-12);
    let _: ASolver = A::solver();
    let _: BSolver = B::solver();
    let _: QSolver = Q::solver();
    let _: RSolver = R::solver();
    let _: SSolver = S::solver();
    let _: xSolver = x::solver();
    let _: uSolver = u::solver();
    let _: pSolver = p::solver();
    let _: gSolver = g::solver();
    let _: loSolver = lo::solver();
    let _: hiSolver = hi::solver();
    let _: CxSolver = Cx::solver();
    let _: nextSolver = next::solver();
    let _: gxSolver = gx::solver();
    let _: optionsSolver = options::solver();
}

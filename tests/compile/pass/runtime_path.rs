//! A crate that reaches the runtime through a re-export of its own names that path with
//! `#[ocp(crate = …)]`, absolute, relative or through `$crate` in a macro of its own.
#![deny(warnings)]

mod facade {
    pub use ::ocp_runtime as engine;
}

facade::engine::ocp! {
    /// Named through an absolute path.
    #[ocp(crate = crate::facade::engine)]
    pub problem Absolute {
        states [p, v];
        controls [f];
        horizon 10;
        dt 0.1;
        dynamics {
            dot(p) = v;
            dot(v) = f;
        }
        minimize {
            stage += sq(p - 1.0) + 0.1 * sq(f);
        }
        subject_to {
            f in -1.0..=1.0;
        }
    }

    /// Named relative to this module, and as a string, as serde's attribute takes it.
    #[ocp(crate = "self::facade::engine")]
    pub problem Relative {
        states [p];
        controls [f];
        horizon 4;
        dt 0.1;
        dynamics {
            dot(p) = f;
        }
        minimize {
            stage += sq(p) + sq(f);
        }
    }
}

/// A macro of this crate that declares a problem for its users.
macro_rules! wrapped {
    ($name:ident) => {
        $crate::facade::engine::ocp! {
            /// Declared by a macro.
            #[ocp(crate = $crate::facade::engine)]
            pub problem $name {
                states [p];
                controls [f];
                horizon 4;
                dt 0.1;
                dynamics {
                    dot(p) = f;
                }
                minimize {
                    stage += sq(p - 1.0) + sq(f);
                }
            }
        }
    };
}

wrapped!(ByMacro);

fn main() -> Result<(), facade::engine::Error> {
    let mut s: AbsoluteSolver = Absolute::solver();
    s.set_initial_state(&[0.0, 0.0])?;
    let report = s.solve()?;
    assert_eq!(report.status, facade::engine::SolveStatus::Converged);
    assert!(s.control(0)[0] > 0.0);
    let _: RelativeSolver = Relative::solver();
    let _: ByMacroSolver = ByMacro::solver();
    Ok(())
}

//! The problem type and its solver alias keep the visibility the user wrote, wherever the
//! macro is invoked: at module level with `pub(crate)`, `pub(super)`, `pub(in path)` or private,
//! and inside a function body.
#![deny(warnings)]

use ocp_runtime::ocp;

mod outer {
    pub mod inner {
        use ocp_runtime::ocp;

        ocp! {
            pub(crate) problem CrateWide {
                states [s]; controls [c]; horizon 2; dt 1.0;
                dynamics { dot(s) = c; }
                minimize { stage += sq(c); }
            }
            pub(super) problem ParentOnly {
                states [s]; controls [c]; horizon 2; dt 1.0;
                dynamics { dot(s) = c; }
                minimize { stage += sq(c); }
            }
            pub(in crate::outer) problem InPath {
                states [s]; controls [c]; horizon 2; dt 1.0;
                dynamics { dot(s) = c; }
                minimize { stage += sq(c); }
            }
            problem Private {
                states [s]; controls [c]; horizon 2; dt 1.0;
                dynamics { dot(s) = c; }
                minimize { stage += sq(c); }
            }
        }

        pub fn private_nx() -> usize {
            Private::NX
        }
    }

    pub fn parent_nx() -> usize {
        inner::ParentOnly::NX + inner::InPath::NX
    }
}

fn main() {
    ocp! {
        problem Local {
            states [s]; controls [c]; horizon 2; dt 1.0;
            dynamics { dot(s) = 2.0 * c; }
            minimize { stage += sq(c); }
        }
    }
    let next = Local::discrete_dynamics(&[1.0], &[0.5], &[]);
    let _solver: LocalSolver = Local::solver();
    let _crate_wide: outer::inner::CrateWideSolver = outer::inner::CrateWide::solver();
    let _ = (next, outer::parent_nx(), outer::inner::private_nx());
}

//! The paper's centralized problem (declared in `formation`) at its first update.

pub use formation::problems::{Centralized3, Centralized3Solver};
use formation::scenario::{REFS, STARTS};
use formation::sim::straight_line;
use ocp_runtime::SqpOptions;

/// A solver at the first update: initial poses, references, docs/scenario.md's straight-line state
/// guess.
pub fn first_update(options: SqpOptions) -> Centralized3Solver {
    let (x0, xr) = poses();
    let mut s = Centralized3::solver_with(options);
    s.set_params(&xr).expect("nine params");
    s.set_initial_state(&x0).expect("nine states");
    for k in 0..=Centralized3::N {
        s.set_state_guess(k, &straight_line(&x0, &xr, k))
            .expect("nine states");
    }
    s
}

/// The scenario's initial poses and references, stacked as the centralized states.
pub fn poses() -> ([f64; 9], [f64; 9]) {
    let stack = |p: [[f64; 3]; 3]| core::array::from_fn(|c| p[c / 3][c % 3]);
    (stack(STARTS), stack(REFS))
}

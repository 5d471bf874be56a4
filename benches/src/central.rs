//! The paper's centralized problem (declared in `formation`) at its first update.

pub use formation::problems::{Centralized3, Centralized3Solver};
use formation::scenario::{REFS, STARTS};
use ocp_runtime::SqpOptions;

/// A solver at the first update: initial poses, references, docs/scenario.md's straight-line state
/// guess.
pub fn first_update(options: SqpOptions) -> Centralized3Solver {
    let (x0, xr) = (STARTS.concat(), REFS.concat());
    let mut s = Centralized3::solver_with(options);
    s.set_params(&xr).expect("nine params");
    s.set_initial_state(&x0).expect("nine states");
    for k in 0..=Centralized3::N {
        let a = k as f64 / Centralized3::N as f64;
        let x: Vec<f64> = x0.iter().zip(&xr).map(|(s, r)| s + a * (r - s)).collect();
        s.set_state_guess(k, &x).expect("nine states");
    }
    s
}

//! The paper's centralized problem (declared in `formation`) at its first update.

pub use formation::problems::{Centralized3, Centralized3Soft, Centralized3Solver};
pub use formation::problems::{Centralized3SoftSolver, RobotSoft, RobotSoftSolver};
use formation::scenario::{REFS, STARTS};
use formation::sim::straight_line;
use ocp_runtime::{Problem, Solver, SqpOptions};

/// A solver at the first update: initial poses, references, docs/scenario.md's straight-line state
/// guess.
pub fn first_update(options: SqpOptions) -> Centralized3Solver {
    at_first_update(Centralized3::solver_with(options))
}

/// [`first_update`] of [`Centralized3Soft`], the problem with soft distance and obstacle rows.
pub fn first_update_soft(options: SqpOptions) -> Centralized3SoftSolver {
    at_first_update(Centralized3Soft::solver_with(options))
}

/// `s`, a solver of a centralized three-robot problem, at the first update.
fn at_first_update<P, const NC: usize>(
    mut s: Solver<P, 9, 6, 9, NC, 0>,
) -> Solver<P, 9, 6, 9, NC, 0>
where
    P: Problem<9, 6, 9, NC, 0>,
{
    let (x0, xr) = poses();
    s.set_params(&xr).expect("nine params");
    s.set_initial_state(&x0).expect("nine states");
    for k in 0..=P::N {
        s.set_state_guess(k, &straight_line(&x0, &xr, k))
            .expect("nine states");
    }
    s
}

/// The first robot's problem of the distributed scheme with soft rows ([`RobotSoft`]) at the
/// first update: its pose and reference, the two others predicted on their straight lines,
/// its own straight-line guess.
pub fn first_update_robot_soft(options: SqpOptions) -> RobotSoftSolver {
    let mut s = RobotSoft::solver_with(options);
    let line = |i: usize, k: usize| straight_line(&STARTS[i], &REFS[i], k);
    for k in 0..=RobotSoft::N {
        let (a, b) = (line(1, k), line(2, k));
        let p = [REFS[0][0], REFS[0][1], REFS[0][2], a[0], a[1], b[0], b[1]];
        s.set_stage_params(k, &p).expect("seven params");
        s.set_state_guess(k, &line(0, k)).expect("three states");
    }
    s.set_initial_state(&STARTS[0]).expect("three states");
    s
}

/// The scenario's initial poses and references, stacked as the centralized states.
pub fn poses() -> ([f64; 9], [f64; 9]) {
    let stack = |p: [[f64; 3]; 3]| core::array::from_fn(|c| p[c / 3][c % 3]);
    (stack(STARTS), stack(REFS))
}

//! What a closed-loop controller is to the loop: from the measured poses, the controls.

use super::history::UpdateRecord;
use super::plant::{Input, Pose};
use ocp_runtime::Error;

/// A closed-loop controller of `K` robots: from the measured poses, the controls to apply.
pub trait Controller {
    /// Number of robots `K`.
    fn robots(&self) -> usize;

    /// One update from the measured poses of robots 1..K: their controls and what the update
    /// did. Solver failures are recorded in the [`UpdateRecord`] (the previous plan is applied);
    /// the only error is a wrong number of poses.
    fn update(&mut self, poses: &[Pose]) -> Result<(Vec<Input>, UpdateRecord), Error>;
}

/// `Err(WrongLength)` unless there are `k` poses.
pub(super) fn check_poses(poses: &[Pose], k: usize) -> Result<(), Error> {
    if poses.len() == k {
        Ok(())
    } else {
        Err(Error::WrongLength {
            what: "poses",
            expected: k,
            found: poses.len(),
        })
    }
}

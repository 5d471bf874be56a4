//! What a [`Disturbance`] does to the closed loop: Gaussian noise on the measured poses and
//! wheels that deliver a fraction of the commanded speeds.

use super::plant::{Input, Pose};
use crate::config::Disturbance;
use crate::random::gaussian;

impl Disturbance {
    /// Robot `robot`'s pose as measured at update `update`: `pose` plus independent
    /// `N(0, noise^2)` draws, the same for the same seed, update and robot. Exactly `pose` when
    /// the noise is 0.
    pub fn measure(&self, pose: &Pose, update: usize, robot: usize) -> Pose {
        if self.noise == 0.0 {
            return *pose;
        }
        core::array::from_fn(|c| pose[c] + self.noise * gaussian(self.seed, update, robot, c))
    }

    /// What the wheels deliver for the commanded control `u`: `mismatch * u` (exactly `u` when
    /// the mismatch is 1).
    pub fn deliver(&self, u: &Input) -> Input {
        [self.mismatch * u[0], self.mismatch * u[1]]
    }
}

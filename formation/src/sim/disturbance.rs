//! Disturbances of the closed loop: Gaussian noise on the measured poses and wheels that deliver
//! a fraction of the commanded speeds.

use super::{Input, Pose};
use crate::random::gaussian;
use ocp_runtime::Error;
use serde::{Deserialize, Serialize};

/// What disturbs the closed loop. The default disturbs nothing: the paper's run.
///
/// ```
/// use formation::sim::Disturbance;
/// let d = Disturbance { noise: 0.02, mismatch: 0.9, seed: 3 };
/// assert_eq!(d.deliver(&[0.5, 0.0]), [0.45, 0.0]);
/// let m = d.measure(&[1.0, 2.0, 0.0], 0, 1);
/// assert_eq!(m, d.measure(&[1.0, 2.0, 0.0], 0, 1), "the same seed, the same noise");
/// assert!(Disturbance::default().is_none());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Disturbance {
    /// Standard deviation of the Gaussian noise added to each component of every measured pose
    /// fed to the controllers, in m for `x`, `y` and in rad for `theta`; 0 measures exactly.
    pub noise: f64,
    /// The fraction of the commanded `(v, omega)` the plant's wheels deliver (scaling both wheel
    /// speeds scales both); 1 delivers exactly.
    pub mismatch: f64,
    /// Seed of the noise (shared with the message losses of a run over zenoh, on a separate
    /// stream).
    pub seed: u64,
}

impl Default for Disturbance {
    /// No noise, no mismatch, seed 0.
    fn default() -> Self {
        Self {
            noise: 0.0,
            mismatch: 1.0,
            seed: 0,
        }
    }
}

impl Disturbance {
    /// Whether nothing is disturbed (the seed aside).
    pub fn is_none(&self) -> bool {
        self.noise == 0.0 && self.mismatch == 1.0
    }

    /// An [`Error::InvalidOption`] unless the noise is finite and non-negative and the mismatch
    /// lies in `(0, 2]`.
    pub fn check(&self) -> Result<(), Error> {
        if !(self.noise.is_finite() && self.noise >= 0.0) {
            return Err(Error::InvalidOption {
                field: "noise",
                reason: "a standard deviation must be finite and non-negative",
            });
        }
        if !(self.mismatch > 0.0 && self.mismatch <= 2.0) {
            return Err(Error::InvalidOption {
                field: "mismatch",
                reason: "the fraction of the commanded speed delivered must lie in (0, 2]",
            });
        }
        Ok(())
    }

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

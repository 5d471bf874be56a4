//! The first update's state guess (docs/scenario.md "Initial guess").

use super::plant::Pose;
use crate::config::Guess;
use crate::scenario::N;

/// The straight-line state guess `x_k = x_0 + (k/N)(x_r - x_0)` (docs/scenario.md "Initial guess").
pub fn straight_line<const NX: usize>(x0: &[f64; NX], xr: &[f64; NX], k: usize) -> [f64; NX] {
    let s = k as f64 / N as f64;
    core::array::from_fn(|c| x0[c] + s * (xr[c] - x0[c]))
}

impl Guess {
    /// The guess of a robot's pose at stage `k` on its way from `x0` to `xr`.
    pub fn pose(self, x0: &Pose, xr: &Pose, k: usize) -> Pose {
        let mut g = straight_line(x0, xr, k);
        if self == Self::Heading && k > 0 {
            g[2] = (xr[1] - x0[1]).atan2(xr[0] - x0[0]);
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_guess_runs_from_start_to_reference() {
        let (x0, xr) = ([1.0, 1.0, 0.0], [6.5, 4.0, 0.0]);
        assert_eq!(straight_line(&x0, &xr, 0), x0);
        assert_eq!(straight_line(&x0, &xr, N), xr);
        assert_eq!(straight_line(&x0, &xr, N / 2), [3.75, 2.5, 0.0]);
        assert_eq!(Guess::Line.pose(&x0, &xr, 7), straight_line(&x0, &xr, 7));
        let h = Guess::Heading.pose(&x0, &xr, 7);
        assert_eq!(h[..2], straight_line(&x0, &xr, 7)[..2]);
        assert!((h[2] - (3.0f64 / 5.5).atan()).abs() < 1e-15);
        assert_eq!(Guess::Heading.pose(&x0, &xr, 0), x0);
    }
}

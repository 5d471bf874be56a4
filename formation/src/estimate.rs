//! Moving horizon estimation of each robot's pose and of the fraction of the commanded speeds
//! its wheels deliver (the slip `s`; [`crate::config::Disturbance::mismatch`] is its true
//! value), from the noisy measured poses and the commanded controls of the last
//! [`WINDOW`] samples.
//!
//! The window is an `ocp!` problem ([`RobotMhe`]): the unicycle with its speeds scaled by `s`,
//! the process noise as controls, the commanded controls and measured poses as per-stage
//! params, the initial state free (`initial_constraints`) with an arrival cost that moves on
//! with the window ([`Solver::update_arrival_cost`](ocp_runtime::Solver::update_arrival_cost),
//! the smoothed EKF-style update). Until the window fills, the estimate is the measurement.
//!
//! ```
//! use formation::estimate::Estimator;
//! use formation::sim::plant;
//!
//! // A robot driving straight whose wheels deliver 90 % of the command, measured exactly.
//! let mut e = Estimator::new(0.01).unwrap();
//! let (mut pose, u) = ([0.0, 0.0, 0.0], [0.5, 0.1]);
//! let mut last = None;
//! for _ in 0..30 {
//!     let est = e.update(&pose, last.as_ref()).unwrap();
//!     last = Some(u);
//!     pose = plant(&pose, &[0.9 * u[0], 0.9 * u[1]], 0.3);
//!     if e.is_full() {
//!         assert!((est.pose[0] - pose[0]).abs() < 0.2);
//!     }
//! }
//! let est = e.update(&pose, last.as_ref()).unwrap();
//! assert!((est.slip - 0.9).abs() < 0.01, "{est:?}");
//! ```

use crate::error::Error;
use crate::sim::{Input, Pose};
use ocp_runtime::{SolveStatus, ocp};

/// Samples in the estimation window (intervals of 0.3 s): 3 s of measurements.
pub const WINDOW: usize = 10;

ocp! {
    /// One robot's estimation window: pose and slip `s` at each of the last `WINDOW + 1`
    /// samples, the process noise `w` as controls (standard deviations 0.005 m/s, 0.005 rad/s
    /// and 0.01 per second on `s`), the commanded `(v, omega)` and the measured pose as
    /// per-stage params, `wm` the inverse of the measurement noise's standard deviation.
    pub problem RobotMhe {
        const QP = 200.0;    // 1 / (0.005 m/s)
        const QS = 100.0;    // 1 / (0.01 per second)
        states   [x, y, theta, s];
        controls [wx, wy, wth, ws];
        params   [v, omega, mx, my, mth, wm];
        horizon  10;
        dt       0.3;
        integrator rk4;
        dynamics {
            dot(x)     = s * v * cos(theta) + wx;
            dot(y)     = s * v * sin(theta) + wy;
            dot(theta) = s * omega + wth;
            dot(s)     = ws;
        }
        minimize {
            stage += lsq(wm * (x - mx), wm * (y - my), wm * (theta - mth),
                         QP * wx, QP * wy, QP * wth, QS * ws);
            terminal += lsq(wm * (x - mx), wm * (y - my), wm * (theta - mth));
        }
        initial_constraints {}
        subject_to { s in 0.5..=1.5; }
    }
}

/// The prior standard deviation of the slip when the window first fills (its mean is 1).
const SLIP_PRIOR: f64 = 0.2;

/// The smallest measurement noise the weights assume, m and rad.
const MIN_NOISE: f64 = 1e-3;

/// An estimate: pose and slip at the newest sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The pose `(x, y, theta)`.
    pub pose: Pose,
    /// The fraction of the commanded speeds the wheels deliver.
    pub slip: f64,
    /// Whether the estimate comes from a solved window (else it is the measurement).
    pub from_window: bool,
}

/// One robot's moving horizon estimator.
pub struct Estimator {
    solver: RobotMheSolver,
    /// The window's params: commanded controls and measured poses, oldest first.
    params: [[f64; 6]; WINDOW + 1],
    /// Samples in the window so far.
    len: usize,
    weight: f64,
}

impl Estimator {
    /// An estimator for measurements with Gaussian noise of standard deviation `noise` (m for
    /// the position, rad for the heading; at least 1e-3 is assumed).
    pub fn new(noise: f64) -> Result<Self, Error> {
        if !(noise.is_finite() && noise >= 0.0) {
            return Err(Error::config("noise", "must be finite and non-negative"));
        }
        Ok(Self {
            solver: RobotMhe::try_solver_with(ocp_runtime::SqpOptions {
                tol: 1e-8,
                max_iter: 100,
                ..Default::default()
            })?,
            params: [[0.0; 6]; WINDOW + 1],
            len: 0,
            weight: 1.0 / noise.max(MIN_NOISE),
        })
    }

    /// Whether the window is full, so that estimates come from it.
    pub fn is_full(&self) -> bool {
        self.len == WINDOW + 1
    }

    /// Adds the pose measured now and the control commanded over the last interval (`None`
    /// at the first sample), and returns the estimate at this sample.
    pub fn update(
        &mut self,
        measured: &Pose,
        commanded: Option<&Input>,
    ) -> Result<Estimate, Error> {
        if measured.iter().any(|v| !v.is_finite()) {
            return Err(ocp_runtime::Error::NonFinite {
                what: "measured pose",
                index: 0,
            }
            .into());
        }
        let row = |u: &Input, m: &Pose, w: f64| [u[0], u[1], m[0], m[1], m[2], w];
        let w = self.weight;
        if let Some(u) = commanded
            && self.len > 0
        {
            self.params[self.len - 1][..2].copy_from_slice(u);
        }
        if self.is_full() {
            // The window moves on: the prior of the new first sample from the solution, then
            // the guess and the params one sample on.
            self.solver.update_arrival_cost()?;
            self.solver.shift();
            self.params.copy_within(1.., 0);
            self.params[WINDOW] = row(&[0.0, 0.0], measured, w);
        } else {
            self.params[self.len] = row(&[0.0, 0.0], measured, w);
            self.len += 1;
            if !self.is_full() {
                return Ok(Estimate {
                    pose: *measured,
                    slip: 1.0,
                    from_window: false,
                });
            }
            self.first_window(w)?;
        }
        for (k, p) in self.params.iter().enumerate() {
            self.solver.set_stage_params(k, p)?;
        }
        // The newest sample's guess: the last one predicted over the last interval.
        let last: [f64; 4] = std::array::from_fn(|i| self.solver.state(WINDOW - 1)[i]);
        let next = RobotMhe::discrete_dynamics(&last, &[0.0; 4], &self.params[WINDOW - 1]);
        self.solver.set_state_guess(WINDOW, &next)?;
        let r = self.solver.solve()?;
        let x = self.solver.state(WINDOW);
        Ok(Estimate {
            pose: [x[0], x[1], x[2]],
            slip: x[3],
            from_window: r.status == SolveStatus::Converged,
        })
    }

    /// The first full window: the prior of its first sample is that sample's measurement, with
    /// the slip 1, and the guess holds the measurements.
    fn first_window(&mut self, w: f64) -> Result<(), Error> {
        let first = &self.params[0];
        let mean = [first[2], first[3], first[4], 1.0];
        let s = 1.0 / (SLIP_PRIOR * SLIP_PRIOR);
        let diag = [w * w, w * w, w * w, s];
        let weight: Vec<f64> = (0..16)
            .map(|i| if i % 5 == 0 { diag[i / 4] } else { 0.0 })
            .collect();
        self.solver.set_arrival_cost(&mean, &weight)?;
        self.solver.set_initial_state(&mean)?;
        for (k, p) in self.params.iter().enumerate() {
            self.solver.set_state_guess(k, &[p[2], p[3], p[4], 1.0])?;
        }
        Ok(())
    }

    /// The last window's solver (its report, timings).
    pub fn solver(&self) -> &RobotMheSolver {
        &self.solver
    }
}

const _: () = assert!(RobotMhe::N == WINDOW);

ocp! {
    /// The MPC of [`RobotMhe`]'s model and horizon, for timing the estimator against: one
    /// robot's pose, its slip as a param, the paper's costs and input bounds.
    pub problem RobotMpc {
        states   [x, y, theta];
        controls [v, omega];
        params   [xr, yr, thr, s];
        horizon  10;
        dt       0.3;
        integrator rk4;
        dynamics {
            dot(x)     = s * v * cos(theta);
            dot(y)     = s * v * sin(theta);
            dot(theta) = s * omega;
        }
        minimize {
            stage += 0.5 * sq(x - xr) + 2.0 * sq(y - yr) + 0.5 * sq(theta - thr)
                   + 20.0 * sq(v) + 60.0 * sq(omega);
            terminal += 0.5 * (0.5 * sq(x - xr) + 2.0 * sq(y - yr) + 0.5 * sq(theta - thr));
        }
        subject_to { v in -0.25..=0.6; omega in -0.7..=0.7; }
    }
}

/// A closed loop of the centralized controller with soft distance and obstacle constraints
/// and a margin of 2 cm on the distance for the estimates' error
/// ([`Centralized3Margin`](crate::problems::Centralized3Margin), which stays feasible when a
/// measured or estimated pose lies inside a constraint) fed by one estimator per robot: each
/// update measures the poses with the disturbance's noise, estimates poses and slips, solves
/// from the estimated poses, and commands the plan's control divided by the estimated slip, of
/// which the wheels deliver the disturbance's fraction. Without estimation the controller
/// takes the measured poses as they are, and the slip as 1.
#[derive(Clone, Debug, Default)]
pub struct EstimatedRun {
    /// True poses at each update (and after the last), per robot.
    pub states: Vec<Vec<Pose>>,
    /// Measured poses at each update.
    pub measured: Vec<Vec<Pose>>,
    /// Estimates at each update.
    pub estimates: Vec<Vec<Estimate>>,
    /// Per update, the three estimators' solve times, s.
    pub mhe_times: Vec<f64>,
    /// Per update, the centralized MPC's solve time, s.
    pub mpc_times: Vec<f64>,
    /// Per update, the solve time of [`RobotMpc`] from robot 0's estimate, s.
    pub same_size_mpc_times: Vec<f64>,
    /// Updates whose MPC did not converge.
    pub mpc_failures: usize,
}

/// Runs [`EstimatedRun`] for `updates` updates of the paper's scenario under `disturbance`,
/// with the estimators if `estimate` (else the measurements as the estimates).
pub fn closed_loop(
    disturbance: &crate::config::Disturbance,
    updates: usize,
    estimate: bool,
) -> Result<EstimatedRun, Error> {
    use crate::scenario::{self, DT, Scenario};
    use ocp_runtime::Mpc;
    disturbance.check()?;
    let sc = Scenario::paper();
    let mut mpc = crate::problems::Centralized3Margin::try_solver_with(scenario::sqp_options())?;
    mpc.set_params(&sc.refs.concat())?;
    let x0 = sc.starts.concat();
    let xr = sc.refs.concat();
    for k in 0..=mpc.horizon() {
        let f = k as f64 / mpc.horizon() as f64;
        let g: Vec<f64> = (0..9).map(|c| x0[c] + f * (xr[c] - x0[c])).collect();
        mpc.set_state_guess(k, &g)?;
    }
    let mut same = RobotMpc::try_solver_with(scenario::sqp_options())?;
    let mut estimators = (0..3)
        .map(|_| Estimator::new(disturbance.noise))
        .collect::<Result<Vec<_>, _>>()?;
    let mut run = EstimatedRun::default();
    let mut poses = sc.starts.clone();
    let mut commanded: Option<Vec<Input>> = None;
    for j in 0..updates {
        let measured: Vec<Pose> = (poses.iter().enumerate())
            .map(|(i, x)| disturbance.measure(x, j, i))
            .collect();
        let start = std::time::Instant::now();
        let estimates = (estimators.iter_mut().enumerate())
            .map(|(i, e)| match estimate {
                true => e.update(&measured[i], commanded.as_ref().map(|c| &c[i])),
                false => Ok(Estimate {
                    pose: measured[i],
                    slip: 1.0,
                    from_window: false,
                }),
            })
            .collect::<Result<Vec<_>, _>>()?;
        run.mhe_times.push(start.elapsed().as_secs_f64() / 3.0);
        let x: Vec<f64> = estimates.iter().flat_map(|e| e.pose).collect();
        mpc.set_initial_state(&x)?;
        let start = std::time::Instant::now();
        let ok = mpc
            .solve()
            .is_ok_and(|r| r.status == SolveStatus::Converged);
        run.mpc_times.push(start.elapsed().as_secs_f64());
        run.mpc_failures += usize::from(!ok);
        // The same-size MPC of robot 0, from its estimate with its estimated slip.
        let e0 = &estimates[0];
        same.set_params(&[sc.refs[0][0], sc.refs[0][1], sc.refs[0][2], e0.slip])?;
        same.set_initial_state(&e0.pose)?;
        let start = std::time::Instant::now();
        let _ = same.solve();
        run.same_size_mpc_times.push(start.elapsed().as_secs_f64());
        same.shift();
        let u: Vec<Input> = (0..3)
            .map(|i| {
                let s = estimates[i].slip.clamp(0.5, 1.5);
                [mpc.control(0)[2 * i] / s, mpc.control(0)[2 * i + 1] / s]
            })
            .collect();
        let next = (poses.iter().zip(&u))
            .map(|(x, u)| crate::sim::plant(x, &disturbance.deliver(u), DT))
            .collect();
        run.measured.push(measured);
        run.estimates.push(estimates);
        run.states.push(std::mem::replace(&mut poses, next));
        commanded = Some(u);
        mpc.shift();
    }
    run.states.push(poses);
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_noise_is_an_error() {
        assert!(Estimator::new(f64::NAN).is_err());
        assert!(Estimator::new(-1.0).is_err());
    }
}

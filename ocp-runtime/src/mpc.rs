//! [`Mpc`]: the solver as a trait object, for code that drives solvers of different problems.
//!
//! Every solver the macro generates is a [`Solver`] whose problem and dimensions are type
//! parameters, so two problems give two types. Code that holds several of them in one
//! collection, or is written once for any problem (a closed loop, a benchmark harness, a
//! test oracle), takes `&mut dyn Mpc`, `Box<dyn Mpc>` or `impl Mpc` instead. The trait's
//! methods are the solver's own, with slices for states, controls and params; their lengths
//! are [`nx`](Mpc::nx), [`nu`](Mpc::nu) and [`np`](Mpc::np), checked at run time as the
//! solver's are.
//!
//! ```
//! use ocp_runtime::{ocp, Mpc, SolveStatus};
//!
//! ocp! {
//!     /// A point moved to 1.
//!     pub problem Point {
//!         states [p];
//!         controls [v];
//!         horizon 10;
//!         dt 0.1;
//!         dynamics { dot(p) = v; }
//!         minimize { stage += sq(p - 1.0) + sq(v); }
//!     }
//! }
//!
//! fn first_control(mpc: &mut dyn Mpc, x0: &[f64]) -> Result<Vec<f64>, ocp_runtime::Error> {
//!     mpc.set_initial_state(x0)?;
//!     let report = mpc.solve()?;
//!     assert_eq!(report.status, SolveStatus::Converged);
//!     Ok(mpc.control(0).to_vec())
//! }
//!
//! let mut s = Point::solver();
//! assert_eq!((s.nx(), s.nu(), s.horizon()), (1, 1, 10));
//! let u = first_control(&mut s, &[0.0])?;
//! assert!(u[0] > 0.0, "towards 1");
//! # Ok::<(), ocp_runtime::Error>(())
//! ```

use crate::error::Error;
use crate::problem::Problem;
use crate::sqp::{SolveReport, Solver};

/// A model predictive controller: a solver of one problem, seen through slices. Implemented by
/// every [`Solver`] (so by every solver `ocp!` generates) and object safe.
///
/// Each method is the solver's method of the same name; see [`Solver`] for what it does and
/// when it fails. Indices run over stages: `k` in `0..=N` for states, params and path slacks,
/// `0..N` for controls, with `N` = [`horizon`](Self::horizon).
pub trait Mpc {
    /// Number of states `NX`.
    fn nx(&self) -> usize;

    /// Number of controls `NU`.
    fn nu(&self) -> usize;

    /// Number of params per stage `NP`.
    fn np(&self) -> usize;

    /// The horizon `N` (stages `0..=N`).
    fn horizon(&self) -> usize;

    /// Seconds per step, `DT` (the first interval on a nonuniform grid).
    fn dt(&self) -> f64;

    /// The length in seconds of interval `k`; `dt()` on a uniform grid.
    fn interval(&self, k: usize) -> f64 {
        let _ = k;
        self.dt()
    }

    /// Sets the initial state `x_0` ([`Solver::set_initial_state`]).
    fn set_initial_state(&mut self, x0: &[f64]) -> Result<(), Error>;

    /// Sets the params of every stage `0..=N` ([`Solver::set_params`]).
    fn set_params(&mut self, p: &[f64]) -> Result<(), Error>;

    /// Sets the params of stage `k` ([`Solver::set_stage_params`]).
    fn set_stage_params(&mut self, k: usize, p: &[f64]) -> Result<(), Error>;

    /// Sets the state guess at stage `k` ([`Solver::set_state_guess`]).
    fn set_state_guess(&mut self, k: usize, x: &[f64]) -> Result<(), Error>;

    /// Sets the control guess at stage `k` ([`Solver::set_control_guess`]).
    fn set_control_guess(&mut self, k: usize, u: &[f64]) -> Result<(), Error>;

    /// Full SQP from the current guess ([`Solver::solve`]).
    fn solve(&mut self) -> Result<SolveReport, Error>;

    /// First half of a real-time iteration ([`Solver::rti_prepare`]).
    fn rti_prepare(&mut self);

    /// Second half of a real-time iteration for the measured state ([`Solver::rti_feedback`]).
    fn rti_feedback(&mut self, x0: &[f64]) -> Result<SolveReport, Error>;

    /// Moves the solution one stage on for the next update ([`Solver::shift`]).
    fn shift(&mut self);

    /// The control at stage `k` (`0..N`) of the current solution; panics past the horizon.
    fn control(&self, k: usize) -> &[f64];

    /// The state at stage `k` (`0..=N`) of the current solution; panics past the horizon.
    fn state(&self, k: usize) -> &[f64];

    /// The params of stage `k` (`0..=N`); panics past the horizon.
    fn params(&self, k: usize) -> &[f64];

    /// Slacks of the soft path rows at stage `k` (`0..=N`), one per path row
    /// ([`Solver::path_slack`]); panics past the horizon.
    fn path_slack(&self, k: usize) -> &[f64];

    /// Slacks of the soft terminal rows, one per terminal row ([`Solver::terminal_slack`]).
    fn terminal_slack(&self) -> &[f64];

    /// Objective of the current point ([`Solver::objective`]).
    fn objective(&self) -> f64;

    /// The report of the last `solve` or `rti_feedback`, `None` if it failed or there was none
    /// ([`Solver::last_report`]).
    fn last_report(&self) -> Option<SolveReport>;
}

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize> Mpc
    for Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    fn nx(&self) -> usize {
        NX
    }

    fn nu(&self) -> usize {
        NU
    }

    fn np(&self) -> usize {
        NP
    }

    fn horizon(&self) -> usize {
        P::N
    }

    fn dt(&self) -> f64 {
        Solver::interval(self, 0)
    }

    fn interval(&self, k: usize) -> f64 {
        Solver::interval(self, k)
    }

    fn set_initial_state(&mut self, x0: &[f64]) -> Result<(), Error> {
        Solver::set_initial_state(self, x0)
    }

    fn set_params(&mut self, p: &[f64]) -> Result<(), Error> {
        Solver::set_params(self, p)
    }

    fn set_stage_params(&mut self, k: usize, p: &[f64]) -> Result<(), Error> {
        Solver::set_stage_params(self, k, p)
    }

    fn set_state_guess(&mut self, k: usize, x: &[f64]) -> Result<(), Error> {
        Solver::set_state_guess(self, k, x)
    }

    fn set_control_guess(&mut self, k: usize, u: &[f64]) -> Result<(), Error> {
        Solver::set_control_guess(self, k, u)
    }

    fn solve(&mut self) -> Result<SolveReport, Error> {
        Solver::solve(self)
    }

    fn rti_prepare(&mut self) {
        Solver::rti_prepare(self)
    }

    fn rti_feedback(&mut self, x0: &[f64]) -> Result<SolveReport, Error> {
        Solver::rti_feedback(self, x0)
    }

    fn shift(&mut self) {
        Solver::shift(self)
    }

    fn control(&self, k: usize) -> &[f64] {
        Solver::control(self, k)
    }

    fn state(&self, k: usize) -> &[f64] {
        Solver::state(self, k)
    }

    fn params(&self, k: usize) -> &[f64] {
        Solver::params(self, k)
    }

    fn path_slack(&self, k: usize) -> &[f64] {
        Solver::path_slack(self, k)
    }

    fn terminal_slack(&self) -> &[f64] {
        Solver::terminal_slack(self)
    }

    fn objective(&self) -> f64 {
        Solver::objective(self)
    }

    fn last_report(&self) -> Option<SolveReport> {
        Solver::last_report(self)
    }
}

/// A boxed controller is a controller, so `Box<dyn Mpc>` goes where `impl Mpc` is asked for.
impl<M: Mpc + ?Sized> Mpc for Box<M> {
    fn nx(&self) -> usize {
        (**self).nx()
    }

    fn nu(&self) -> usize {
        (**self).nu()
    }

    fn np(&self) -> usize {
        (**self).np()
    }

    fn horizon(&self) -> usize {
        (**self).horizon()
    }

    fn dt(&self) -> f64 {
        (**self).dt()
    }

    fn interval(&self, k: usize) -> f64 {
        (**self).interval(k)
    }

    fn set_initial_state(&mut self, x0: &[f64]) -> Result<(), Error> {
        (**self).set_initial_state(x0)
    }

    fn set_params(&mut self, p: &[f64]) -> Result<(), Error> {
        (**self).set_params(p)
    }

    fn set_stage_params(&mut self, k: usize, p: &[f64]) -> Result<(), Error> {
        (**self).set_stage_params(k, p)
    }

    fn set_state_guess(&mut self, k: usize, x: &[f64]) -> Result<(), Error> {
        (**self).set_state_guess(k, x)
    }

    fn set_control_guess(&mut self, k: usize, u: &[f64]) -> Result<(), Error> {
        (**self).set_control_guess(k, u)
    }

    fn solve(&mut self) -> Result<SolveReport, Error> {
        (**self).solve()
    }

    fn rti_prepare(&mut self) {
        (**self).rti_prepare()
    }

    fn rti_feedback(&mut self, x0: &[f64]) -> Result<SolveReport, Error> {
        (**self).rti_feedback(x0)
    }

    fn shift(&mut self) {
        (**self).shift()
    }

    fn control(&self, k: usize) -> &[f64] {
        (**self).control(k)
    }

    fn state(&self, k: usize) -> &[f64] {
        (**self).state(k)
    }

    fn params(&self, k: usize) -> &[f64] {
        (**self).params(k)
    }

    fn path_slack(&self, k: usize) -> &[f64] {
        (**self).path_slack(k)
    }

    fn terminal_slack(&self) -> &[f64] {
        (**self).terminal_slack()
    }

    fn objective(&self) -> f64 {
        (**self).objective()
    }

    fn last_report(&self) -> Option<SolveReport> {
        (**self).last_report()
    }
}

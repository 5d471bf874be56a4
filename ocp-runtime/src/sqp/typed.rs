//! The solver where the sizes are known: construction that checks the options, and array forms
//! of the setters and getters of fixed length beside the slice forms (which stay, for code that
//! holds slices, and for [`Mpc`](crate::Mpc)). An array of the wrong length is a compile error
//! instead of an [`Error::WrongLength`].

use super::Solver;
use crate::error::Error;
use crate::options::SqpOptions;
use crate::problem::Problem;

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// A solver with the given options, or the error of the first invalid one (as
    /// [`SqpOptions::validate`] finds it, or an exact Hessian for a problem that declares none).
    /// [`new`](Self::new) makes the solver either way and reports an invalid option from every
    /// call that can fail; the generated `Name::try_solver_with(options)` calls this.
    ///
    /// ```
    /// use ocp_runtime::{ocp, Error, SqpOptions};
    ///
    /// ocp! {
    ///     problem Point {
    ///         states [p];
    ///         controls [v];
    ///         horizon 5;
    ///         dt 0.1;
    ///         dynamics { dot(p) = v; }
    ///         minimize { stage += sq(p) + sq(v); }
    ///     }
    /// }
    ///
    /// let bad = SqpOptions { tol: -1.0, ..Default::default() };
    /// assert!(matches!(Point::try_solver_with(bad), Err(Error::InvalidOption { field: "tol", .. })));
    /// assert!(Point::try_solver_with(SqpOptions::default()).is_ok());
    /// ```
    pub fn try_new(options: SqpOptions) -> Result<Self, Error> {
        let solver = Self::new(options);
        match solver.usable() {
            Ok(()) => Ok(solver),
            Err(e) => Err(e),
        }
    }

    /// [`set_initial_state`](Self::set_initial_state) with an array of the state's length.
    pub fn set_initial_state_array(&mut self, x0: &[f64; NX]) -> Result<(), Error> {
        self.set_initial_state(x0)
    }

    /// [`set_params`](Self::set_params) with an array of the params' length.
    pub fn set_params_array(&mut self, p: &[f64; NP]) -> Result<(), Error> {
        self.set_params(p)
    }

    /// [`set_stage_params`](Self::set_stage_params) with an array of the params' length.
    pub fn set_stage_params_array(&mut self, k: usize, p: &[f64; NP]) -> Result<(), Error> {
        self.set_stage_params(k, p)
    }

    /// [`set_state_guess`](Self::set_state_guess) with an array of the state's length.
    pub fn set_state_guess_array(&mut self, k: usize, x: &[f64; NX]) -> Result<(), Error> {
        self.set_state_guess(k, x)
    }

    /// [`set_control_guess`](Self::set_control_guess) with an array of the control's length.
    pub fn set_control_guess_array(&mut self, k: usize, u: &[f64; NU]) -> Result<(), Error> {
        self.set_control_guess(k, u)
    }

    /// [`rti_feedback`](Self::rti_feedback) with an array of the state's length.
    pub fn rti_feedback_array(&mut self, x0: &[f64; NX]) -> Result<super::SolveReport, Error> {
        self.rti_feedback(x0)
    }

    /// The control at stage `k` of the current solution, as an array: what
    /// `Name::discrete_dynamics` takes.
    ///
    /// # Panics
    /// If `k >= N`.
    pub fn control_array(&self, k: usize) -> [f64; NU] {
        self.pt.u[k].into()
    }

    /// The state at stage `k` of the current solution, as an array.
    ///
    /// # Panics
    /// If `k > N`.
    pub fn state_array(&self, k: usize) -> [f64; NX] {
        self.pt.x[k].into()
    }

    /// The params of stage `k`, as an array.
    ///
    /// # Panics
    /// If `k > N`.
    pub fn params_array(&self, k: usize) -> [f64; NP] {
        self.pt.p[k].into()
    }

    /// [`path_slack`](Self::path_slack) as an array, one slack per path row.
    ///
    /// # Panics
    /// If `k > N`.
    pub fn path_slack_array(&self, k: usize) -> [f64; NC] {
        self.slack[k].into()
    }

    /// [`terminal_slack`](Self::terminal_slack) as an array, one slack per terminal row.
    pub fn terminal_slack_array(&self) -> [f64; NT] {
        self.slack_t.into()
    }
}

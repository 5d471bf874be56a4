//! The SQP solver.
use crate::options::SqpOptions;
use crate::problem::Problem;
use core::marker::PhantomData;

/// Multiple-shooting SQP solver for problem `P`.
pub struct Solver<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize> {
    options: SqpOptions,
    _p: PhantomData<P>,
}

impl<P: Problem<NX, NU, NP, NC, NT>, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
{
    /// A solver with the given options.
    pub fn new(options: SqpOptions) -> Self {
        Self { options, _p: PhantomData }
    }

    /// The options.
    pub fn options(&self) -> &SqpOptions {
        &self.options
    }
}

//! Quadrotor benchmark, horizon 50. Argument: the QP backend, `auto` (default), `riccati` or
//! `dense`.
quadrotor_bench::quadrotor_problem!(
    /// The quadrotor past the sphere, horizon 50.
    Quadrotor, 50
);

fn main() {
    quadrotor_bench::main_for(Quadrotor::solver_with, Quadrotor::discrete_dynamics);
}

//! Quadrotor benchmark, horizon 20. Argument: the QP backend, `auto` (default), `riccati` or
//! `dense`.
quadrotor_bench::quadrotor_problem!(
    /// The quadrotor past the sphere, horizon 20.
    Quadrotor, 20
);

fn main() {
    quadrotor_bench::main_for(Quadrotor::solver_with, Quadrotor::discrete_dynamics);
}

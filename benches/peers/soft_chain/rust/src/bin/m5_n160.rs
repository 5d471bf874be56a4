//! Soft chain benchmark, 5 free masses (NX = 33), horizon 160. Argument: the QP backend,
//! `auto` (default), `riccati` or `dense`.
soft_chain_bench::chain_problem!(
    /// The chain of 5 free masses with the soft wall, horizon 160.
    SoftChain, 5, 160, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0)
);

fn main() {
    soft_chain_bench::main_for(5, SoftChain::solver_with, SoftChain::discrete_dynamics);
}

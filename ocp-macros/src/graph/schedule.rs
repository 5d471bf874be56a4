//! Scheduling for emission: the nodes that the outputs need (dead code is dropped), in arena
//! order, which is a topological order, so one forward walk emits valid straight-line code.

use super::{Graph, Id, Node};

impl Graph {
    /// The interior nodes (neither constants nor variables) that `roots` depend on, in order.
    pub fn schedule(&self, roots: &[Id]) -> Vec<Id> {
        let Some(top) = roots.iter().map(|r| r.0 as usize).max() else {
            return Vec::new();
        };
        let reach = self.reachable(roots, top + 1);
        (0..=top)
            .filter(|&i| reach[i])
            .map(|i| Id(i as u32))
            .filter(|&id| !matches!(self.node(id), Node::Const(_) | Node::Var(_)))
            .collect()
    }
}

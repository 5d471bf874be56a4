//! The expression arena: every node's children come earlier, and a memo table shares common
//! subexpressions as nodes are built (hash-consing). Constructors fold constants and apply
//! simplifications that keep the value for finite inputs (`a + 0`, `a * 1`, `a * 0`, `a - a`,
//! `--a`, `powi(a, 1)`), so derivatives come out sparse without a separate pass.

pub mod diff;
#[cfg(test)]
pub mod eval;
pub mod schedule;

use std::collections::HashMap;

/// Index of a node in a [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

/// What a variable node stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Var {
    /// State component.
    X(usize),
    /// Control component.
    U(usize),
    /// Param component.
    P(usize),
    /// Multiplier of a dynamics row (Lagrangian Hessians only).
    Lam(usize),
    /// Multiplier of a path constraint row (Lagrangian Hessians only).
    Mu(usize),
    /// Multiplier of a terminal constraint row (Lagrangian Hessians only).
    MuT(usize),
    /// `tau`, the fraction of the interval in a `between(M)` constraint: replaced by a
    /// constant in every row before derivatives are taken.
    Tau,
    /// The interval of the stage on a fixed nonuniform grid (`dt [..];`): a per-stage
    /// constant, like a param.
    Dt,
}

/// Smooth functions of one argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum F1 {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Exp,
    Ln,
    Sqrt,
}

/// Smooth functions of two arguments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum F2 {
    Atan2,
    Hypot,
}

impl F1 {
    /// The `f64` method of the same name.
    pub const fn name(self) -> &'static str {
        match self {
            F1::Sin => "sin",
            F1::Cos => "cos",
            F1::Tan => "tan",
            F1::Asin => "asin",
            F1::Acos => "acos",
            F1::Atan => "atan",
            F1::Sinh => "sinh",
            F1::Cosh => "cosh",
            F1::Tanh => "tanh",
            F1::Exp => "exp",
            F1::Ln => "ln",
            F1::Sqrt => "sqrt",
        }
    }

    /// Evaluates the function.
    pub fn apply(self, a: f64) -> f64 {
        match self {
            F1::Sin => a.sin(),
            F1::Cos => a.cos(),
            F1::Tan => a.tan(),
            F1::Asin => a.asin(),
            F1::Acos => a.acos(),
            F1::Atan => a.atan(),
            F1::Sinh => a.sinh(),
            F1::Cosh => a.cosh(),
            F1::Tanh => a.tanh(),
            F1::Exp => a.exp(),
            F1::Ln => a.ln(),
            F1::Sqrt => a.sqrt(),
        }
    }
}

impl F2 {
    /// The `f64` method of the same name.
    pub fn name(self) -> &'static str {
        match self {
            F2::Atan2 => "atan2",
            F2::Hypot => "hypot",
        }
    }

    /// Evaluates the function.
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            F2::Atan2 => a.atan2(b),
            F2::Hypot => a.hypot(b),
        }
    }
}

/// One node of the arena.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant, stored by its bits so nodes hash.
    Const(u64),
    Var(Var),
    Add(Id, Id),
    Sub(Id, Id),
    Mul(Id, Id),
    Div(Id, Id),
    Neg(Id),
    Powi(Id, i32),
    Powf(Id, Id),
    F1(F1, Id),
    F2(F2, Id, Id),
}

impl Node {
    /// The children of the node, in order.
    pub fn children(&self) -> impl Iterator<Item = Id> {
        let (a, b) = match *self {
            Node::Const(_) | Node::Var(_) => (None, None),
            Node::Neg(a) | Node::Powi(a, _) | Node::F1(_, a) => (Some(a), None),
            Node::Add(a, b)
            | Node::Sub(a, b)
            | Node::Mul(a, b)
            | Node::Div(a, b)
            | Node::Powf(a, b)
            | Node::F2(_, a, b) => (Some(a), Some(b)),
        };
        a.into_iter().chain(b)
    }
}

/// Which kinds of variables a node depends on, kept for every node as it is built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Uses {
    pub states: bool,
    pub controls: bool,
    pub params: bool,
    pub multipliers: bool,
    /// Whether the node depends on `tau`.
    pub tau: bool,
}

impl Uses {
    fn of(v: Var) -> Self {
        let mut u = Uses::default();
        match v {
            Var::X(_) => u.states = true,
            Var::U(_) => u.controls = true,
            Var::P(_) | Var::Dt => u.params = true,
            Var::Lam(_) | Var::Mu(_) | Var::MuT(_) => u.multipliers = true,
            Var::Tau => u.tau = true,
        }
        u
    }

    fn or(self, o: Uses) -> Self {
        Uses {
            states: self.states || o.states,
            controls: self.controls || o.controls,
            params: self.params || o.params,
            multipliers: self.multipliers || o.multipliers,
            tau: self.tau || o.tau,
        }
    }

    /// Whether the node depends on a variable of the optimisation (not only on params).
    pub fn decision(self) -> bool {
        self.states || self.controls || self.multipliers
    }
}

/// A hash-consed expression DAG.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    uses: Vec<Uses>,
    memo: HashMap<Node, Id>,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of nodes.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// The node behind an id.
    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.0 as usize]
    }

    /// The constant value of a node, if it is a constant.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    /// Whether the node is the constant `v`.
    pub fn is_const(&self, id: Id, v: f64) -> bool {
        self.as_const(id) == Some(v)
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.memo.get(&node) {
            return id;
        }
        let id = Id(self.nodes.len() as u32);
        let uses = match node {
            Node::Var(v) => Uses::of(v),
            _ => node
                .children()
                .fold(Uses::default(), |u, c| u.or(self.uses[c.0 as usize])),
        };
        self.nodes.push(node);
        self.uses.push(uses);
        self.memo.insert(node, id);
        id
    }

    /// A constant node. `-0.0` is stored as `0.0` so that zeros are recognised.
    pub fn constant(&mut self, v: f64) -> Id {
        let v = if v == 0.0 { 0.0 } else { v };
        self.intern(Node::Const(v.to_bits()))
    }

    /// A variable node.
    pub fn var(&mut self, v: Var) -> Id {
        self.intern(Node::Var(v))
    }

    /// Folds a constant result, unless it is not finite (then the node is kept, so that the
    /// generated code computes what the user wrote).
    fn fold(&mut self, v: f64) -> Option<Id> {
        v.is_finite().then(|| self.constant(v))
    }

    /// `a + b`.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b))
            && let Some(id) = self.fold(x + y)
        {
            return id;
        }
        if self.is_const(a, 0.0) {
            return b;
        }
        if self.is_const(b, 0.0) {
            return a;
        }
        if let Node::Neg(nb) = self.node(b) {
            return self.sub(a, nb);
        }
        if let Node::Neg(na) = self.node(a) {
            return self.sub(b, na);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    /// `a - b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b))
            && let Some(id) = self.fold(x - y)
        {
            return id;
        }
        if a == b {
            return self.constant(0.0);
        }
        if self.is_const(b, 0.0) {
            return a;
        }
        if self.is_const(a, 0.0) {
            return self.neg(b);
        }
        if let Node::Neg(nb) = self.node(b) {
            return self.add(a, nb);
        }
        self.intern(Node::Sub(a, b))
    }

    /// `a * b`.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b))
            && let Some(id) = self.fold(x * y)
        {
            return id;
        }
        if self.is_const(a, 0.0) || self.is_const(b, 0.0) {
            return self.constant(0.0);
        }
        if self.is_const(a, 1.0) {
            return b;
        }
        if self.is_const(b, 1.0) {
            return a;
        }
        if self.is_const(a, -1.0) {
            return self.neg(b);
        }
        if self.is_const(b, -1.0) {
            return self.neg(a);
        }
        match (self.node(a), self.node(b)) {
            (Node::Neg(x), Node::Neg(y)) => return self.mul(x, y),
            (Node::Neg(x), _) => {
                let m = self.mul(x, b);
                return self.neg(m);
            }
            (_, Node::Neg(y)) => {
                let m = self.mul(a, y);
                return self.neg(m);
            }
            _ => {}
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    /// `a / b`.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b))
            && let Some(id) = self.fold(x / y)
        {
            return id;
        }
        if self.is_const(a, 0.0) && !self.is_const(b, 0.0) {
            return self.constant(0.0);
        }
        if self.is_const(b, 1.0) {
            return a;
        }
        if self.is_const(b, -1.0) {
            return self.neg(a);
        }
        if let Node::Neg(x) = self.node(a) {
            let d = self.div(x, b);
            return self.neg(d);
        }
        self.intern(Node::Div(a, b))
    }

    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        if let Some(x) = self.as_const(a) {
            return self.constant(-x);
        }
        match self.node(a) {
            Node::Neg(x) => x,
            Node::Sub(x, y) => self.sub(y, x),
            _ => self.intern(Node::Neg(a)),
        }
    }

    /// `a.powi(n)`.
    pub fn powi(&mut self, a: Id, n: i32) -> Id {
        if let Some(x) = self.as_const(a)
            && let Some(id) = self.fold(x.powi(n))
        {
            return id;
        }
        match n {
            0 => self.constant(1.0),
            1 => a,
            _ => {
                if let (Node::Neg(x), true) = (self.node(a), n % 2 == 0) {
                    return self.powi(x, n);
                }
                self.intern(Node::Powi(a, n))
            }
        }
    }

    /// `a.powf(b)`.
    pub fn powf(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b))
            && let Some(id) = self.fold(x.powf(y))
        {
            return id;
        }
        if self.is_const(b, 1.0) {
            return a;
        }
        if self.is_const(b, 0.0) {
            return self.constant(1.0);
        }
        self.intern(Node::Powf(a, b))
    }

    /// A function of one argument.
    pub fn f1(&mut self, f: F1, a: Id) -> Id {
        if let Some(x) = self.as_const(a)
            && let Some(id) = self.fold(f.apply(x))
        {
            return id;
        }
        self.intern(Node::F1(f, a))
    }

    /// A function of two arguments.
    pub fn f2(&mut self, f: F2, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b))
            && let Some(id) = self.fold(f.apply(x, y))
        {
            return id;
        }
        let (a, b) = match f {
            F2::Hypot if a > b => (b, a),
            _ => (a, b),
        };
        self.intern(Node::F2(f, a, b))
    }

    /// Rebuilds `root` with variables replaced by `map(var)`; `memo` is reused across calls
    /// that share the same map.
    pub fn substitute(
        &mut self,
        root: Id,
        map: &dyn Fn(Var) -> Id,
        memo: &mut HashMap<Id, Id>,
    ) -> Id {
        // Nodes are topologically ordered, so an explicit stack walk in id order is enough.
        let mut stack = vec![root];
        while let Some(&id) = stack.last() {
            if memo.contains_key(&id) {
                stack.pop();
                continue;
            }
            let node = self.node(id);
            let pending: Vec<Id> = node.children().filter(|c| !memo.contains_key(c)).collect();
            if !pending.is_empty() {
                stack.extend(pending);
                continue;
            }
            stack.pop();
            let m = |c: Id| memo[&c];
            let new = match node {
                Node::Const(_) => id,
                Node::Var(v) => map(v),
                Node::Add(a, b) => self.add(m(a), m(b)),
                Node::Sub(a, b) => self.sub(m(a), m(b)),
                Node::Mul(a, b) => self.mul(m(a), m(b)),
                Node::Div(a, b) => self.div(m(a), m(b)),
                Node::Neg(a) => self.neg(m(a)),
                Node::Powi(a, n) => self.powi(m(a), n),
                Node::Powf(a, b) => self.powf(m(a), m(b)),
                Node::F1(f, a) => self.f1(f, m(a)),
                Node::F2(f, a, b) => self.f2(f, m(a), m(b)),
            };
            memo.insert(id, new);
        }
        memo[&root]
    }

    /// Which kinds of variables `id` depends on.
    pub fn uses(&self, id: Id) -> Uses {
        self.uses[id.0 as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn common_subexpressions_are_shared() {
        let mut g = Graph::new();
        let x = g.var(Var::X(0));
        let y = g.var(Var::X(1));
        let a = g.mul(x, y);
        let b = g.mul(y, x);
        assert_eq!(a, b);
        let s1 = g.f1(F1::Sin, a);
        let s2 = g.f1(F1::Sin, b);
        assert_eq!(s1, s2);
        assert_eq!(g.len(), 4);
    }

    #[test]
    fn simplifications_keep_the_value() {
        let mut g = Graph::new();
        let x = g.var(Var::X(0));
        assert_eq!(g.powi(x, 1), x);
        let (zero, one) = (g.constant(0.0), g.constant(1.0));
        assert_eq!(g.add(x, zero), x);
        assert_eq!(g.mul(x, one), x);
        assert_eq!(g.mul(zero, x), zero);
        assert_eq!(g.sub(x, x), zero);
        let n = g.neg(x);
        assert_eq!(g.neg(n), x);
        let two = g.constant(2.0);
        let three = g.constant(3.0);
        let six = g.mul(two, three);
        assert_eq!(g.as_const(six), Some(6.0));
    }

    #[test]
    fn non_finite_constants_are_not_folded() {
        let mut g = Graph::new();
        let m1 = g.constant(-1.0);
        let s = g.f1(F1::Sqrt, m1);
        assert!(g.as_const(s).is_none());
    }
}

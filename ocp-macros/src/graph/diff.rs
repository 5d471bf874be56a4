//! Symbolic differentiation: forward mode over the DAG, one seed variable at a time. Every
//! derivative is itself a node of the same arena, so it shares subexpressions with the values and
//! with the other derivatives, and a node that does not depend on the seed has derivative zero.

use super::{F1, F2, Graph, Id, Node, Var};

impl Graph {
    /// `d root_i / d var` for every root, sharing work across the roots.
    pub fn derivatives(&mut self, roots: &[Id], var: Var) -> Vec<Id> {
        let Some(top) = roots.iter().map(|r| r.0 as usize).max() else {
            return Vec::new();
        };
        let reach = self.reachable(roots, top + 1);
        let zero = self.constant(0.0);
        let one = self.constant(1.0);
        let mut d = vec![zero; top + 1];
        for i in 0..=top {
            if !reach[i] {
                continue;
            }
            let id = Id(i as u32);
            d[i] = self.derivative_of(id, var, &d, zero, one);
        }
        roots.iter().map(|r| d[r.0 as usize]).collect()
    }

    /// Marks the nodes below `len` reachable from `roots`.
    pub(crate) fn reachable(&self, roots: &[Id], len: usize) -> Vec<bool> {
        let mut reach = vec![false; len];
        for r in roots {
            reach[r.0 as usize] = true;
        }
        for i in (0..len).rev() {
            if reach[i] {
                for c in self.node(Id(i as u32)).children() {
                    reach[c.0 as usize] = true;
                }
            }
        }
        reach
    }

    fn derivative_of(&mut self, id: Id, var: Var, d: &[Id], zero: Id, one: Id) -> Id {
        let node = self.node(id);
        if let Node::Var(v) = node {
            return if v == var { one } else { zero };
        }
        if node.children().all(|c| d[c.0 as usize] == zero) {
            return zero;
        }
        let dd = |c: Id| d[c.0 as usize];
        match node {
            Node::Const(_) | Node::Var(_) => zero,
            Node::Add(a, b) => self.add(dd(a), dd(b)),
            Node::Sub(a, b) => self.sub(dd(a), dd(b)),
            Node::Mul(a, b) => {
                let l = self.mul(dd(a), b);
                let r = self.mul(a, dd(b));
                self.add(l, r)
            }
            Node::Div(a, b) => {
                // d(a/b) = (da - (a/b) db) / b
                let q_db = self.mul(id, dd(b));
                let num = self.sub(dd(a), q_db);
                self.div(num, b)
            }
            Node::Neg(a) => self.neg(dd(a)),
            Node::Powi(a, n) => {
                let p = self.powi(a, n - 1);
                let c = self.constant(f64::from(n));
                let f = self.mul(c, p);
                self.mul(f, dd(a))
            }
            Node::Powf(a, b) => {
                if let Some(c) = self.as_const(b) {
                    let cm1 = self.constant(c - 1.0);
                    let p = self.powf(a, cm1);
                    let f = self.mul(b, p);
                    self.mul(f, dd(a))
                } else {
                    // d(a^b) = a^b (db ln a + b da / a)
                    let ln = self.f1(F1::Ln, a);
                    let t1 = self.mul(dd(b), ln);
                    let bda = self.mul(b, dd(a));
                    let t2 = self.div(bda, a);
                    let s = self.add(t1, t2);
                    self.mul(id, s)
                }
            }
            Node::F1(f, a) => {
                let da = dd(a);
                let factor = match f {
                    F1::Sin => self.f1(F1::Cos, a),
                    F1::Cos => {
                        let s = self.f1(F1::Sin, a);
                        self.neg(s)
                    }
                    F1::Tan => {
                        let y2 = self.powi(id, 2);
                        self.add(one, y2)
                    }
                    F1::Asin | F1::Acos => {
                        let a2 = self.powi(a, 2);
                        let r = self.sub(one, a2);
                        let s = self.f1(F1::Sqrt, r);
                        let inv = self.div(one, s);
                        if f == F1::Asin { inv } else { self.neg(inv) }
                    }
                    F1::Atan => {
                        let a2 = self.powi(a, 2);
                        let r = self.add(one, a2);
                        self.div(one, r)
                    }
                    F1::Sinh => self.f1(F1::Cosh, a),
                    F1::Cosh => self.f1(F1::Sinh, a),
                    F1::Tanh => {
                        let y2 = self.powi(id, 2);
                        self.sub(one, y2)
                    }
                    F1::Exp => id,
                    F1::Ln => return self.div(da, a),
                    F1::Sqrt => {
                        let two = self.constant(2.0);
                        let den = self.mul(two, id);
                        return self.div(da, den);
                    }
                };
                self.mul(factor, da)
            }
            Node::F2(F2::Atan2, a, b) => {
                // d atan2(a, b) = (b da - a db) / (a^2 + b^2)
                let l = self.mul(b, dd(a));
                let r = self.mul(a, dd(b));
                let num = self.sub(l, r);
                let a2 = self.powi(a, 2);
                let b2 = self.powi(b, 2);
                let den = self.add(a2, b2);
                self.div(num, den)
            }
            Node::F2(F2::Hypot, a, b) => {
                let l = self.mul(a, dd(a));
                let r = self.mul(b, dd(b));
                let num = self.add(l, r);
                self.div(num, id)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::eval::eval;
    use super::*;

    /// Central finite difference of node `f` in `x[0]`.
    fn fd(g: &Graph, f: Id, x: f64) -> f64 {
        let h = 1e-6 * x.abs().max(1.0);
        (eval(g, f, &[x + h], &[], &[]) - eval(g, f, &[x - h], &[], &[])) / (2.0 * h)
    }

    #[test]
    fn every_function_matches_finite_differences() {
        let mut g = Graph::new();
        let x = g.var(Var::X(0));
        let c = g.constant(1.7);
        let half = g.constant(0.5);
        let hx = g.mul(half, x);
        let xx = g.mul(x, x);
        let mut fs = vec![
            g.add(x, xx),
            g.sub(c, xx),
            g.mul(xx, x),
            g.div(c, xx),
            g.div(x, c),
            g.neg(xx),
            g.powi(x, 3),
            g.powi(x, -2),
            g.powf(x, c),
            g.powf(x, x),
            g.f2(F2::Atan2, x, c),
            g.f2(F2::Atan2, c, xx),
            g.f2(F2::Hypot, x, c),
        ];
        for f in [
            F1::Sin,
            F1::Cos,
            F1::Tan,
            F1::Atan,
            F1::Sinh,
            F1::Cosh,
            F1::Tanh,
            F1::Exp,
            F1::Ln,
            F1::Sqrt,
        ] {
            fs.push(g.f1(f, x));
        }
        fs.push(g.f1(F1::Asin, hx));
        fs.push(g.f1(F1::Acos, hx));
        let ds = g.derivatives(&fs, Var::X(0));
        for (f, d) in fs.iter().zip(&ds) {
            for &x0 in &[0.3, 0.9, 1.4] {
                let exact = eval(&g, *d, &[x0], &[], &[]);
                let approx = fd(&g, *f, x0);
                assert!(
                    (exact - approx).abs() <= 1e-6 * exact.abs().max(1.0),
                    "{:?} at {x0}: {exact} vs {approx}",
                    g.node(*f)
                );
            }
        }
    }

    #[test]
    fn independent_nodes_have_zero_derivative() {
        let mut g = Graph::new();
        let x = g.var(Var::X(0));
        let y = g.var(Var::X(1));
        let s = g.f1(F1::Sin, y);
        let f = g.mul(s, y);
        let d = g.derivatives(&[f, x], Var::X(0));
        assert!(g.is_const(d[0], 0.0));
        assert!(g.is_const(d[1], 1.0));
    }
}

//! The symbolic part of the condensing, computed once from the problem's sparsity: the
//! patterns of the sensitivities `G` and of the backward recursion, the entries of each
//! product that can be nonzero, and the ordering of the controls that makes the condensed
//! Hessian block diagonal.
#![allow(non_snake_case)]

use crate::pattern::{Pattern, Product};

/// The structural sparsity the condensing exploits.
pub(crate) struct Patterns {
    pub A: Pattern,
    pub B: Pattern,
    pub Q: Pattern,
    pub S: Pattern,
    pub R: Pattern,
    pub QN: Pattern,
    pub Cx: Pattern,
}

/// What the numeric condensing needs to know of the structure, computed once.
pub(crate) struct Symbolic {
    pub AG: Product,
    /// Whether a constraint row can depend on the states, so that `G` is needed.
    pub needs_g: bool,
    /// Pattern of a block `H_{i,j}` of the condensed Hessian, `NU x NU`.
    pub Hp: Pattern,
    /// Groups of states and controls that neither the dynamics nor the cost couple, each
    /// `(states, controls)` with at least one control: their Hessians are condensed apart.
    pub groups: Vec<(Vec<usize>, Vec<usize>)>,
    /// Per path row, the `(control column, state)` pairs of `Cx G` that can be nonzero, by column.
    pub row_terms: Vec<Vec<(usize, usize)>>,
    /// Control columns of each path row's `Cx G`.
    pub row_cols: Vec<Vec<usize>>,
    /// QP variable of control `c` at stage `k`, at `k * NU + c`: the controls are ordered by
    /// groups that the Hessian does not couple (one robot each, say), so the condensed Hessian
    /// is block diagonal, and within a group stage by stage from the last stage to the first,
    /// so that the backward recursion's factor of each block is lower triangular
    /// ([`hessian`](super::hessian)).
    pub col: Vec<usize>,
    /// Sizes of the diagonal blocks of the condensed Hessian, in QP order.
    pub blocks: Vec<usize>,
}

impl Symbolic {
    /// The analysis for a horizon of `n` stages of a model with `NX` states, `NU` controls,
    /// `NC` path rows and `NT` terminal rows.
    pub fn new<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        n: usize,
        p: &Patterns,
    ) -> Self {
        // Patterns of the sensitivities G and of the backward recursion's P, by fixed point.
        let mut Gp = p.B.clone();
        loop {
            let next = Gp.union(&p.A.times(&Gp));
            if next == Gp {
                break;
            }
            Gp = next;
        }
        let At = p.A.transpose();
        let mut Pp = p.QN.times(&Gp).union(&p.Q.times(&Gp));
        loop {
            let next = Pp.union(&At.times(&Pp));
            if next == Pp {
                break;
            }
            Pp = next;
        }
        let Hp =
            p.B.transpose()
                .times(&Pp)
                .union(&p.S.times(&Gp))
                .union(&p.R);
        let Hp = Hp.union(&Hp.transpose());
        let groups = Self::groups::<NX, NU>(p);
        let (col, blocks) = Self::ordering::<NU>(n, &Hp);
        let mut row_terms = Vec::with_capacity(NC);
        let mut row_cols = Vec::with_capacity(NC);
        for r in 0..NC {
            let mut terms = Vec::new();
            let mut cols = Vec::new();
            for c in 0..NU {
                let before = terms.len();
                for i in 0..NX {
                    if p.Cx.get(r, i) && Gp.get(i, c) {
                        terms.push((c, i));
                    }
                }
                if terms.len() > before {
                    cols.push(c);
                }
            }
            row_terms.push(terms);
            row_cols.push(cols);
        }
        Self {
            AG: Product::new(&p.A, false, &Gp),
            needs_g: NT > 0 || row_terms.iter().any(|t| !t.is_empty()),
            Hp,
            groups,
            col,
            blocks,
            row_terms,
            row_cols,
        }
    }

    /// Connected components of the states (`0..NX`) and controls (`NX..`) under the couplings
    /// of `A`, `B`, `Q`, `QN`, `S` and `R`, those with a control, by their first control.
    fn groups<const NX: usize, const NU: usize>(p: &Patterns) -> Vec<(Vec<usize>, Vec<usize>)> {
        let roots = components::<NX, NU>(p);
        let mut groups: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
        for c in 0..NU {
            let r = roots[NX + c];
            if (0..c).any(|d| roots[NX + d] == r) {
                continue;
            }
            let xs = (0..NX).filter(|&x| roots[x] == r).collect();
            let us = (0..NU).filter(|&d| roots[NX + d] == r).collect();
            groups.push((xs, us));
        }
        groups
    }

    /// Groups of controls that the Hessian pattern `Hp` couples (connected components), and
    /// the QP ordering that makes the condensed Hessian block diagonal over them.
    fn ordering<const NU: usize>(n: usize, Hp: &Pattern) -> (Vec<usize>, Vec<usize>) {
        let mut group: Vec<usize> = (0..NU).collect();
        fn root(g: &mut [usize], mut a: usize) -> usize {
            while g[a] != a {
                g[a] = g[g[a]];
                a = g[a];
            }
            a
        }
        for a in 0..NU {
            for b in 0..NU {
                if Hp.get(a, b) {
                    let (ra, rb) = (root(&mut group, a), root(&mut group, b));
                    group[ra.max(rb)] = ra.min(rb);
                }
            }
        }
        let roots: Vec<usize> = (0..NU).map(|a| root(&mut group, a)).collect();
        let mut col = vec![0; n * NU];
        let mut blocks = Vec::new();
        let mut offset = 0;
        for g in (0..NU).filter(|&a| roots[a] == a) {
            let members: Vec<usize> = (0..NU).filter(|&a| roots[a] == g).collect();
            for k in 0..n {
                for (pos, &c) in members.iter().enumerate() {
                    col[k * NU + c] = offset + (n - 1 - k) * members.len() + pos;
                }
            }
            blocks.push(n * members.len());
            offset += n * members.len();
        }
        (col, blocks)
    }
}

/// The component of each state (`0..NX`) and control (`NX..`) under the couplings of `A`, `B`,
/// `Q`, `QN`, `S` and `R`: the variables of one component carry the same root.
pub(crate) fn components<const NX: usize, const NU: usize>(p: &Patterns) -> Vec<usize> {
    let mut up: Vec<usize> = (0..NX + NU).collect();
    fn root(g: &mut [usize], mut a: usize) -> usize {
        while g[a] != a {
            g[a] = g[g[a]];
            a = g[a];
        }
        a
    }
    let mut join = |a: usize, b: usize| {
        let (ra, rb) = (root(&mut up, a), root(&mut up, b));
        up[ra.max(rb)] = ra.min(rb);
    };
    let pairs = [
        (&p.A, 0, 0),
        (&p.Q, 0, 0),
        (&p.QN, 0, 0),
        (&p.B, 0, NX),
        (&p.S, NX, 0),
        (&p.R, NX, NX),
    ];
    for (m, r0, c0) in pairs {
        for i in 0..m.rows {
            for j in 0..m.cols {
                if m.get(i, j) {
                    join(r0 + i, c0 + j);
                }
            }
        }
    }
    (0..NX + NU).map(|a| root(&mut up, a)).collect()
}

//! `Chain`: families `[x, v; K]` with a `const K`, index arithmetic (`x[i + 1]`, `x[K - 1]`,
//! `x[2 * 1]`), nested loops, the pair shorthand `for i in 0..K, j in (i + 1)..K` and loop
//! variables used as numbers.

use crate::oracle::{Hand, Method, Point};
use ocp_runtime::{ConstraintKind, Problem, SimpleBound};
use ocp_tests::models::Chain;
use rand::Rng;
use rand::rngs::StdRng;

const K: usize = 4;
const GAP: f64 = 0.1;
const INF: f64 = f64::INFINITY;

/// Interleaved layout: state `x[i]` is slot `2 i`, `v[i]` is slot `2 i + 1`.
fn xs(x: &[f64; 8]) -> ([f64; K], [f64; K]) {
    (
        std::array::from_fn(|i| x[2 * i]),
        std::array::from_fn(|i| x[2 * i + 1]),
    )
}

pub fn sample(rng: &mut StdRng) -> Point<8, 4, 2> {
    let x = std::array::from_fn(|s| {
        if s % 2 == 0 {
            rng.gen_range(-1.0..3.0)
        } else {
            rng.gen_range(-1.0..1.0)
        }
    });
    let u = std::array::from_fn(|_| rng.gen_range(-1.0..1.0));
    (x, u, [rng.gen_range(0.5..2.0), rng.gen_range(0.0..1.0)])
}

fn ode(state: &[f64; 8], f: &[f64; 4], p: &[f64; 2]) -> [f64; 8] {
    let (x, v) = xs(state);
    let s = p[0];
    let mut out = [0.0; 8];
    for i in 0..K {
        out[2 * i] = v[i];
        let spring = match i {
            0 => s * (x[1] - 2.0 * x[0]),
            i if i == K - 1 => s * (x[K - 2] - x[K - 1]),
            i => s * (x[i + 1] - 2.0 * x[i] + x[i - 1]),
        };
        out[2 * i + 1] = f[i] + spring - 0.5 * x[i].sin();
    }
    out
}

fn stage(state: &[f64; 8], f: &[f64; 4], p: &[f64; 2]) -> f64 {
    let (x, v) = xs(state);
    let mut l = 0.0;
    for i in 0..K {
        l += (x[i] - p[1] * (i + 1) as f64).powi(2) + 0.1 * v[i].powi(2) + 0.01 * f[i].powi(2);
    }
    for i in 0..K {
        for j in (i + 1)..K {
            l += 0.001 * (j - i) as f64 * (x[i] - x[j]).powi(2) * v[i];
        }
    }
    l
}

fn terminal(state: &[f64; 8], p: &[f64; 2]) -> f64 {
    let (x, v) = xs(state);
    (0..K)
        .map(|i| 10.0 * (x[i] - p[1] * (i + 1) as f64).powi(2) + v[i].powi(2))
        .sum()
}

/// Rows: `f[i]` bounds, neighbour gaps, pair distances (with a control coupling), one product.
fn constraints(state: &[f64; 8], f: &[f64; 4], _p: &[f64; 2]) -> [f64; 14] {
    let (x, v) = xs(state);
    let mut g = Vec::new();
    g.extend_from_slice(f);
    for i in 0..K - 1 {
        g.push(x[i + 1] - x[i]);
    }
    for i in 0..K {
        for j in (i + 1)..K {
            g.push((x[i] - x[j]).powi(2) + 0.1 * f[i] * f[j]);
        }
    }
    g.push(x[2] * v[2]);
    g.try_into().expect("14 rows")
}

fn bounds(_p: &[f64; 2]) -> ([f64; 14], [f64; 14]) {
    let mut lo = vec![-1.0; K];
    let mut hi = vec![1.0; K];
    lo.extend([GAP; K - 1]);
    hi.extend([INF; K - 1]);
    for i in 0..K {
        for j in (i + 1)..K {
            lo.push((GAP * (j - i) as f64).powi(2));
            hi.push(INF);
        }
    }
    lo.push(-INF);
    hi.push(5.0);
    (lo.try_into().expect("14"), hi.try_into().expect("14"))
}

pub const HAND: Hand<8, 4, 2, 14, 2> = Hand {
    ode,
    stage,
    terminal,
    constraints,
    bounds,
    terminal_constraints: |x, _| [x[7], x[5]],
    terminal_bounds: |_| ([-0.1; 2], [0.1; 2]),
};

crate::oracle_tests! {
    model: Chain,
    sample: sample,
    hand: HAND,
    integrator: Method::Rk4, 1,
    seed: 300,
}

#[test]
fn families_are_interleaved() {
    assert_eq!(
        <Chain as Problem<8, 4, 2, 14, 2>>::STATE_NAMES,
        [
            "x[0]", "v[0]", "x[1]", "v[1]", "x[2]", "v[2]", "x[3]", "v[3]"
        ]
    );
    assert_eq!(
        <Chain as Problem<8, 4, 2, 14, 2>>::CONTROL_NAMES,
        ["f[0]", "f[1]", "f[2]", "f[3]"]
    );
    assert_eq!(
        <Chain as Problem<8, 4, 2, 14, 2>>::PARAM_NAMES,
        ["spring", "xref"]
    );
    assert_eq!(
        (Chain::NX, Chain::NU, Chain::NP, Chain::NC, Chain::NT),
        (8, 4, 2, 14, 2)
    );
}

#[test]
fn constraint_kinds_follow_the_rules() {
    use ConstraintKind::*;
    use SimpleBound::No;
    crate::oracle::check_kinds::<Chain, 8, 4, 2, 14, 2>(
        "Chain",
        [
            Control, Control, Control, Control, State, State, State, Mixed, Mixed, Mixed, Mixed,
            Mixed, Mixed, State,
        ],
        [
            SimpleBound::Control(0),
            SimpleBound::Control(1),
            SimpleBound::Control(2),
            SimpleBound::Control(3),
            No,
            No,
            No,
            No,
            No,
            No,
            No,
            No,
            No,
            No,
        ],
        [SimpleBound::State(7), SimpleBound::State(5)],
    );
}

//! `Centralized3`: the paper's centralized problem with three robots (docs/scenario.md), as the
//! `formation` crate declares it. Its values against the scenario written by hand and against
//! three `Unicycle`s side by side, its derivatives against finite differences, and its sparsity:
//! the robots' dynamics do not couple.

use crate::oracle::{self, Hand, Method, Point};
use ocp_runtime::nalgebra::SVector;
use ocp_runtime::{ConstraintKind, Problem, SimpleBound};
use ocp_tests::models::{Centralized3, Unicycle};
use rand::Rng;
use rand::rngs::StdRng;
use std::f64::consts::PI;

const K: usize = 3;
const NC: usize = 21;
const INF: f64 = f64::INFINITY;
const RC: f64 = 0.25;
/// Q = P = diag(0.5, 2, 0.5), R = diag(20, 60).
const Q: [f64; 3] = [0.5, 2.0, 0.5];
const R: [f64; 2] = [20.0, 60.0];
/// Ellipse centres; semi-axes a = 1.5 along x, b = 0.5 along y.
const OBSTACLES: [(f64, f64); 2] = [(3.0, 1.5), (3.5, 6.5)];

pub fn sample(rng: &mut StdRng) -> Point<9, 6, 9> {
    let mut x = [0.0; 9];
    let mut u = [0.0; 6];
    let mut p = [0.0; 9];
    for i in 0..K {
        x[3 * i] = rng.gen_range(-0.5..8.5);
        x[3 * i + 1] = rng.gen_range(-0.5..8.5);
        x[3 * i + 2] = rng.gen_range(-PI..PI);
        u[2 * i] = rng.gen_range(-0.3..0.7);
        u[2 * i + 1] = rng.gen_range(-0.8..0.8);
        p[3 * i] = rng.gen_range(0.0..8.0);
        p[3 * i + 1] = rng.gen_range(0.0..8.0);
        p[3 * i + 2] = rng.gen_range(-1.0..1.0);
    }
    (x, u, p)
}

fn ode(x: &[f64; 9], u: &[f64; 6], _p: &[f64; 9]) -> [f64; 9] {
    let mut f = [0.0; 9];
    for i in 0..K {
        let (theta, v, omega) = (x[3 * i + 2], u[2 * i], u[2 * i + 1]);
        f[3 * i] = v * theta.cos();
        f[3 * i + 1] = v * theta.sin();
        f[3 * i + 2] = omega;
    }
    f
}

/// e' Q e for robot `i`.
fn weighted_error(x: &[f64; 9], p: &[f64; 9], i: usize) -> f64 {
    (0..3)
        .map(|c| Q[c] * (x[3 * i + c] - p[3 * i + c]).powi(2))
        .sum()
}

fn stage(x: &[f64; 9], u: &[f64; 6], p: &[f64; 9]) -> f64 {
    (0..K)
        .map(|i| weighted_error(x, p, i) + R[0] * u[2 * i].powi(2) + R[1] * u[2 * i + 1].powi(2))
        .sum()
}

/// 1/2 sum_i e_iN' P e_iN.
fn terminal(x: &[f64; 9], p: &[f64; 9]) -> f64 {
    0.5 * (0..K).map(|i| weighted_error(x, p, i)).sum::<f64>()
}

/// Rows: per robot v, omega, x, y and both ellipses; then the pairs (0, 1), (0, 2), (1, 2).
fn constraints(x: &[f64; 9], u: &[f64; 6], _p: &[f64; 9]) -> [f64; NC] {
    let mut g = Vec::new();
    for i in 0..K {
        g.extend([u[2 * i], u[2 * i + 1], x[3 * i], x[3 * i + 1]]);
        for (xo, yo) in OBSTACLES {
            g.push(
                (x[3 * i] - xo).powi(2) / 1.5f64.powi(2)
                    + (x[3 * i + 1] - yo).powi(2) / 0.5f64.powi(2),
            );
        }
    }
    for i in 0..K {
        for j in (i + 1)..K {
            g.push((x[3 * i] - x[3 * j]).powi(2) + (x[3 * i + 1] - x[3 * j + 1]).powi(2));
        }
    }
    g.try_into().expect("21 rows")
}

fn bounds(_p: &[f64; 9]) -> ([f64; NC], [f64; NC]) {
    let mut lo = Vec::new();
    let mut hi = Vec::new();
    for _ in 0..K {
        lo.extend([-0.25, -0.7, 0.0, 0.0, 1.0, 1.0]);
        hi.extend([0.6, 0.7, 8.0, 8.0, INF, INF]);
    }
    lo.extend([(2.0 * RC).powi(2); 3]);
    hi.extend([INF; 3]);
    (lo.try_into().expect("21"), hi.try_into().expect("21"))
}

pub const HAND: Hand<9, 6, 9, NC, 0> = Hand {
    ode,
    stage,
    terminal,
    constraints,
    bounds,
    terminal_constraints: |_, _| [],
    terminal_bounds: |_| ([], []),
};

crate::oracle_tests! {
    model: Centralized3,
    sample: sample,
    hand: HAND,
    integrator: Method::Rk4, 1,
    seed: 800,
}

type P3 = Centralized3;

#[test]
fn dimensions_and_names() {
    assert_eq!(
        (P3::NX, P3::NU, P3::NP, P3::NC, P3::NT, P3::N),
        (9, 6, 9, NC, 0, 30)
    );
    assert_eq!(P3::DT, 0.3);
    assert_eq!(
        <P3 as Problem<9, 6, 9, NC, 0>>::STATE_NAMES,
        [
            "x[0]", "y[0]", "theta[0]", "x[1]", "y[1]", "theta[1]", "x[2]", "y[2]", "theta[2]"
        ]
    );
    assert_eq!(
        <P3 as Problem<9, 6, 9, NC, 0>>::CONTROL_NAMES,
        ["v[0]", "omega[0]", "v[1]", "omega[1]", "v[2]", "omega[2]"]
    );
    assert_eq!(
        <P3 as Problem<9, 6, 9, NC, 0>>::PARAM_NAMES,
        [
            "xr[0]", "yr[0]", "thr[0]", "xr[1]", "yr[1]", "thr[1]", "xr[2]", "yr[2]", "thr[2]"
        ]
    );
    const {
        assert!(
            <P3 as Problem<9, 6, 9, NC, 0>>::CONSTANT_COST_HESSIAN,
            "the scenario's cost is quadratic"
        )
    };
}

#[test]
fn constraint_kinds_follow_the_rules() {
    use ConstraintKind::{Control, State};
    let mut kinds = Vec::new();
    let mut simple = Vec::new();
    for i in 0..K {
        kinds.extend([Control, Control, State, State, State, State]);
        simple.extend([
            SimpleBound::Control(2 * i),
            SimpleBound::Control(2 * i + 1),
            SimpleBound::State(3 * i),
            SimpleBound::State(3 * i + 1),
            SimpleBound::No,
            SimpleBound::No,
        ]);
    }
    kinds.extend([State; 3]);
    simple.extend([SimpleBound::No; 3]);
    oracle::check_kinds::<P3, 9, 6, 9, NC, 0>(
        "Centralized3",
        kinds.try_into().expect("21"),
        simple.try_into().expect("21"),
        [],
    );
}

#[test]
fn the_robots_dynamics_do_not_couple() {
    let a = <P3 as Problem<9, 6, 9, NC, 0>>::A_PATTERN;
    let b = <P3 as Problem<9, 6, 9, NC, 0>>::B_PATTERN;
    for i in 0..9 {
        for j in 0..9 {
            if i / 3 != j / 3 {
                assert!(
                    !a[i][j],
                    "Centralized3: A_PATTERN[{i}][{j}] couples robots {} and {}",
                    i / 3,
                    j / 3
                );
            }
        }
        for j in 0..6 {
            if i / 3 != j / 2 {
                assert!(
                    !b[i][j],
                    "Centralized3: B_PATTERN[{i}][{j}] couples robots {} and {}",
                    i / 3,
                    j / 2
                );
            }
        }
    }
    // Within a block: x and y depend on theta, theta only on itself; the unicycle's pattern.
    let block = [
        [true, false, true],
        [false, true, true],
        [false, false, true],
    ];
    for r in 0..K {
        for i in 0..3 {
            for j in 0..3 {
                assert_eq!(
                    a[3 * r + i][3 * r + j],
                    block[i][j],
                    "Centralized3: robot {r} A_PATTERN[{i}][{j}]"
                );
            }
        }
    }
}

#[test]
fn the_constraint_jacobian_touches_only_the_robots_involved() {
    let cx = <P3 as Problem<9, 6, 9, NC, 0>>::CX_PATTERN;
    let cu = <P3 as Problem<9, 6, 9, NC, 0>>::CU_PATTERN;
    let pairs = [(0, 1), (0, 2), (1, 2)];
    for (row, (i, j)) in pairs.iter().enumerate() {
        let r = 6 * K + row;
        for s in 0..9 {
            let involved = (s / 3 == *i || s / 3 == *j) && s % 3 != 2;
            assert_eq!(
                cx[r][s], involved,
                "Centralized3: pair ({i}, {j}) row {r}, state {s}"
            );
        }
        assert!(
            cu[r].iter().all(|&c| !c),
            "Centralized3: pair row {r} does not depend on controls"
        );
    }
}

#[test]
fn it_is_three_unicycles_side_by_side() {
    // The reference `Unicycle` has the same model and weights (its terminal weights are half of
    // P), so the centralized values are the three robots' values.
    let mut rng = oracle::rng(810);
    for k in 0..oracle::POINTS {
        let (x, u, p) = sample(&mut rng);
        let next = P3::discrete_dynamics(&x, &u, &p);
        let (a, b) = P3::discrete_dynamics_jacobian(&x, &u, &p);
        let mut l = 0.0;
        let mut m = 0.0;
        for r in 0..K {
            let xr: [f64; 3] = x[3 * r..3 * r + 3].try_into().expect("3");
            let ur: [f64; 2] = u[2 * r..2 * r + 2].try_into().expect("2");
            let pr: [f64; 3] = p[3 * r..3 * r + 3].try_into().expect("3");
            let one = Unicycle::discrete_dynamics(&xr, &ur, &pr);
            let (a1, b1) = Unicycle::discrete_dynamics_jacobian(&xr, &ur, &pr);
            for i in 0..3 {
                assert_eq!(next[3 * r + i], one[i], "point {k}: robot {r} next[{i}]");
                for j in 0..3 {
                    assert_eq!(
                        a[3 * r + i][3 * r + j],
                        a1[i][j],
                        "point {k}: robot {r} a[{i}][{j}]"
                    );
                }
                for j in 0..2 {
                    assert_eq!(
                        b[3 * r + i][2 * r + j],
                        b1[i][j],
                        "point {k}: robot {r} b[{i}][{j}]"
                    );
                }
            }
            l += <Unicycle as Problem<3, 2, 3, 4, 0>>::stage_cost(
                &SVector::from(xr),
                &SVector::from(ur),
                &SVector::from(pr),
            );
            m += <Unicycle as Problem<3, 2, 3, 4, 0>>::terminal_cost(
                &SVector::from(xr),
                &SVector::from(pr),
            );
        }
        let (xs, us, ps) = (SVector::from(x), SVector::from(u), SVector::from(p));
        oracle::assert_close(
            &format!("point {k}: stage cost"),
            <P3 as Problem<9, 6, 9, NC, 0>>::stage_cost(&xs, &us, &ps),
            l,
            oracle::VALUE_TOL,
        );
        oracle::assert_close(
            &format!("point {k}: terminal cost"),
            <P3 as Problem<9, 6, 9, NC, 0>>::terminal_cost(&xs, &ps),
            m,
            oracle::VALUE_TOL,
        );
    }
}

#[test]
fn the_scenario_start_is_feasible() {
    // docs/scenario.md: initial poses (1, 1, 0), (1, 2, 0), (1, 3, 0); references as params.
    let x = SVector::from([1.0, 1.0, 0.0, 1.0, 2.0, 0.0, 1.0, 3.0, 0.0]);
    let u = SVector::<f64, 6>::zeros();
    let p = SVector::from([6.5, 4.0, 0.0, 6.0, 6.0, 0.0, 6.0, 2.0, 0.0]);
    let mut g = SVector::<f64, NC>::zeros();
    let (mut lo, mut hi) = (SVector::<f64, NC>::zeros(), SVector::<f64, NC>::zeros());
    <P3 as Problem<9, 6, 9, NC, 0>>::constraints(&x, &u, &p, &mut g);
    <P3 as Problem<9, 6, 9, NC, 0>>::constraint_bounds(&p, &mut lo, &mut hi);
    for i in 0..NC {
        assert!(
            lo[i] <= g[i] && g[i] <= hi[i],
            "Centralized3: row {i} = {} outside [{}, {}]",
            g[i],
            lo[i],
            hi[i]
        );
    }
    // Stage cost at the start: sum of e' Q e, no control cost.
    let want = 0.5 * 5.5f64.powi(2)
        + 2.0 * 3.0f64.powi(2)
        + 0.5 * 5.0f64.powi(2)
        + 2.0 * 4.0f64.powi(2)
        + 0.5 * 5.0f64.powi(2)
        + 2.0 * 1.0f64.powi(2);
    oracle::assert_close(
        "Centralized3: stage cost at the start",
        <P3 as Problem<9, 6, 9, NC, 0>>::stage_cost(&x, &u, &p),
        want,
        oracle::VALUE_TOL,
    );
    oracle::assert_close(
        "Centralized3: terminal cost at the start",
        <P3 as Problem<9, 6, 9, NC, 0>>::terminal_cost(&x, &p),
        0.5 * want,
        oracle::VALUE_TOL,
    );
}

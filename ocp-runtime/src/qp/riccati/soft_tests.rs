//! Soft rows: the Riccati interior point against Clarabel (soft rows as its extra variables)
//! and against the same QP written with explicit slack controls and hard rows; the exact
//! penalty; QPs that are infeasible when hard; invalid weights.

use super::tests::{
    ALL, Gen, INF, clarabel, double_integrator, max_diff, random_qp, riccati, stage_residual,
};
use super::*;
use crate::qp::{ClarabelQpSettings, ClarabelQpSolver, SparseQp, SparseQpSolution};
use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// How the random rows are softened.
#[derive(Clone, Copy)]
pub(super) struct Soften {
    /// Probability that a row is soft.
    pub p: f64,
    /// Probability that a soft row is moved away from the feasible trajectory (making the
    /// hard QP infeasible, in general).
    pub shift: f64,
    /// Whether every soft row has `l2 = 0`.
    pub linear: bool,
}

/// Softens rows of `qp` at random; returns the number of soft rows.
pub(super) fn soften(qp: &mut OcpQp, seed: u64, o: Soften) -> usize {
    let mut rng = StdRng::seed_from_u64(seed ^ 0x5eed);
    let mut count = 0;
    for k in 0..=qp.dims.horizon() {
        for i in 0..qp.dims.ng[k] {
            let (lo, hi) = (qp.lg[k][i], qp.ug[k][i]);
            if !(lo.is_finite() || hi.is_finite()) || !rng.gen_bool(o.p) {
                continue;
            }
            let l1 = if rng.gen_bool(0.2) {
                0.0
            } else {
                10f64.powf(rng.gen_range(-3.0..4.0))
            };
            let l2 = if o.linear || (l1 > 0.0 && rng.gen_bool(0.3)) {
                0.0
            } else {
                10f64.powf(rng.gen_range(-3.0..3.0))
            };
            let l1 = if l1 + l2 == 0.0 { 1.0 } else { l1 };
            qp.soften(k, i, l1, l2);
            if rng.gen_bool(o.shift) {
                // far from the trajectory, sometimes an equality
                let at = if lo.is_finite() { lo } else { hi } + rng.gen_range(1.0..2.5);
                qp.lg[k][i] = at;
                qp.ug[k][i] = if rng.gen_bool(0.3) { at } else { at + 0.2 };
            }
            count += 1;
        }
    }
    count
}

/// Largest violation of the KKT conditions of a QP with soft rows: stationarity, dynamics,
/// feasibility of bounds and (widened) rows, complementarity, multiplier signs and bounds
/// `|y| <= l1 + l2 s` (with equality where `s > 0`).
pub(super) fn soft_kkt(qp: &OcpQp, s: &OcpQpSolution) -> f64 {
    let n = qp.dims.horizon();
    let mut worst: f64 = 0.0;
    for k in 0..=n {
        worst = worst.max(stage_residual(qp, s, k));
        let (x, u) = (&s.x[k], &s.u[k]);
        let c = &qp.C[k] * x + &qp.D[k] * u;
        let groups = [
            (u, &qp.lbu[k], &qp.ubu[k], &s.lam_u[k], None),
            (x, &qp.lbx[k], &qp.ubx[k], &s.lam_x[k], None),
            (&c, &qp.lg[k], &qp.ug[k], &s.lam_g[k], Some(k)),
        ];
        for (v, lo, hi, y, rows) in groups {
            for i in 0..v.len() {
                let soft = rows.is_some_and(|k| qp.soft[k][i]);
                let sl = if soft { s.s[k][i] } else { 0.0 };
                if !soft && rows.is_some() {
                    worst = worst.max(s.s[k][i].abs());
                }
                worst = worst.max(lo[i] - sl - v[i]).max(v[i] - hi[i] - sl);
                if soft {
                    let cap = qp.l1[k][i] + qp.l2[k][i] * sl;
                    worst = worst.max(-sl).max(y[i].abs() - cap);
                    worst = worst.max(((cap - y[i].abs()) * sl).abs());
                } else if lo[i] == hi[i] {
                    continue;
                }
                if y[i] > 0.0 {
                    worst = worst.max((y[i] * (hi[i] + sl - v[i])).min(y[i]));
                } else if y[i] < 0.0 {
                    worst = worst.max((-y[i] * (v[i] - lo[i] + sl)).min(-y[i]));
                }
            }
        }
    }
    worst
}

/// The same QP with each soft row's slack as an extra control `s >= 0` of its stage (cost
/// `l1 s + l2/2 s^2`) and the row split in two hard rows, `C x + D u - s <= hi` (in the row's
/// place) and `C x + D u + s >= lo` (appended).
fn explicit_slacks(qp: &OcpQp) -> OcpQp {
    let d = &qp.dims;
    let n = d.horizon();
    let ns: Vec<usize> = qp
        .soft
        .iter()
        .map(|s| s.iter().filter(|&&b| b).count())
        .collect();
    let nu: Vec<usize> = (0..=n).map(|k| d.nu[k] + ns[k]).collect();
    let ng: Vec<usize> = (0..=n).map(|k| d.ng[k] + ns[k]).collect();
    let dims = OcpQpDims::new(d.nx.clone(), nu.clone(), ng.clone()).unwrap();
    let mut e = OcpQp::new(&dims);
    for k in 0..=n {
        let (nx, m) = (d.nx[k], d.nu[k]);
        if k < n {
            e.A[k] = qp.A[k].clone();
            e.B[k]
                .view_mut((0, 0), (d.nx[k + 1], m))
                .copy_from(&qp.B[k]);
            e.b[k] = qp.b[k].clone();
        }
        e.Q[k] = qp.Q[k].clone();
        e.q[k] = qp.q[k].clone();
        e.lbx[k] = qp.lbx[k].clone();
        e.ubx[k] = qp.ubx[k].clone();
        e.S[k].view_mut((0, 0), (m, nx)).copy_from(&qp.S[k]);
        e.R[k].view_mut((0, 0), (m, m)).copy_from(&qp.R[k]);
        e.r[k].rows_mut(0, m).copy_from(&qp.r[k]);
        e.lbu[k].rows_mut(0, m).copy_from(&qp.lbu[k]);
        e.ubu[k].rows_mut(0, m).copy_from(&qp.ubu[k]);
        e.C[k].view_mut((0, 0), (d.ng[k], nx)).copy_from(&qp.C[k]);
        e.D[k].view_mut((0, 0), (d.ng[k], m)).copy_from(&qp.D[k]);
        e.lg[k].rows_mut(0, d.ng[k]).copy_from(&qp.lg[k]);
        e.ug[k].rows_mut(0, d.ng[k]).copy_from(&qp.ug[k]);
        let mut j = 0;
        for i in 0..d.ng[k] {
            if !qp.soft[k][i] {
                continue;
            }
            let (c, r) = (m + j, d.ng[k] + j);
            e.R[k][(c, c)] = qp.l2[k][i];
            e.r[k][c] = qp.l1[k][i];
            e.lbu[k][c] = 0.0;
            e.ubu[k][c] = INF;
            e.lg[k][i] = -INF;
            e.D[k][(i, c)] = -1.0;
            e.C[k].row_mut(r).copy_from(&qp.C[k].row(i));
            for a in 0..m {
                e.D[k][(r, a)] = qp.D[k][(i, a)];
            }
            e.D[k][(r, c)] = 1.0;
            e.lg[k][r] = qp.lg[k][i];
            e.ug[k][r] = INF;
            j += 1;
        }
    }
    e
}

/// The solution of [`explicit_slacks`] in the soft QP's terms.
fn from_explicit(qp: &OcpQp, e: &OcpQpSolution) -> OcpQpSolution {
    let d = &qp.dims;
    let mut sol = OcpQpSolution::new(d);
    for k in 0..=d.horizon() {
        let m = d.nu[k];
        sol.x[k] = e.x[k].clone();
        sol.u[k] = e.u[k].rows(0, m).into_owned();
        if k < d.horizon() {
            sol.pi[k] = e.pi[k].clone();
        }
        sol.lam_x[k] = e.lam_x[k].clone();
        sol.lam_u[k] = e.lam_u[k].rows(0, m).into_owned();
        let mut j = 0;
        for i in 0..d.ng[k] {
            sol.lam_g[k][i] = e.lam_g[k][i];
            if qp.soft[k][i] {
                sol.lam_g[k][i] += e.lam_g[k][d.ng[k] + j];
                sol.s[k][i] = e.u[k][m + j];
                j += 1;
            }
        }
    }
    sol
}

/// Riccati against Clarabel (soft) and the explicit formulation on Clarabel: states,
/// controls, slacks and row multipliers to `1e-8`; returns the Riccati solution.
fn agree(seed: u64, qp: &OcpQp) -> OcpQpSolution {
    let (r, _) = riccati(qp).unwrap_or_else(|e| panic!("seed {seed}: Riccati failed: {e}"));
    let k = soft_kkt(qp, &r);
    assert!(k < 1e-8, "seed {seed}: KKT residual {k:e}");
    let c = clarabel(qp).unwrap_or_else(|e| panic!("seed {seed}: Clarabel failed: {e}"));
    let ex = explicit_slacks(qp);
    let mut e = OcpQpSolution::new(&ex.dims);
    let mut z = SparseQpSolution::default();
    ClarabelQpSolver::new(ClarabelQpSettings::default())
        .solve(&ex.to_sparse(), &mut z)
        .unwrap_or_else(|e| panic!("seed {seed}: explicit slacks failed: {e}"));
    ex.from_sparse(&z, &mut e);
    let e = from_explicit(qp, &e);
    for (what, other) in [("Clarabel", &c), ("explicit slacks", &e)] {
        let diffs = [
            ("x", max_diff(&r.x, &other.x)),
            ("u", max_diff(&r.u, &other.u)),
            ("s", max_diff(&r.s, &other.s)),
            ("lam_g", max_diff(&r.lam_g, &other.lam_g)),
            ("lam_u", max_diff(&r.lam_u, &other.lam_u)),
            ("lam_x", max_diff(&r.lam_x, &other.lam_x)),
            ("pi", max_diff(&r.pi, &other.pi)),
        ];
        for (v, dv) in diffs {
            assert!(dv < 1e-8, "seed {seed}: {v} differs by {dv:e} from {what}");
        }
        let (fr, fo) = (qp.objective(&r), qp.objective(other));
        assert!(
            (fr - fo).abs() <= 1e-9 * (1.0 + fo.abs()),
            "seed {seed}: objective {fr} vs {fo} ({what})"
        );
    }
    r
}

#[test]
fn random_soft_qps_agree_with_clarabel_and_explicit_slacks() {
    let mut rows = 0;
    for seed in 0..100 {
        let mut qp = random_qp(seed, ALL);
        let o = Soften {
            p: 0.7,
            shift: 0.0,
            linear: false,
        };
        rows += soften(&mut qp, seed, o);
        agree(seed, &qp);
    }
    assert!(rows > 60, "{rows} soft rows");
}

#[test]
fn semidefinite_weights_free_initial_state_and_varying_sizes() {
    for seed in 900..960 {
        let g = match seed % 3 {
            0 => Gen { psd_q: true, ..ALL },
            1 => Gen {
                x0_fixed: false,
                varying_nx: true,
                ..ALL
            },
            _ => Gen {
                varying_nx: true,
                ..ALL
            },
        };
        let mut qp = random_qp(seed, g);
        let o = Soften {
            p: 0.8,
            shift: 0.4,
            linear: seed % 2 == 0,
        };
        soften(&mut qp, seed, o);
        agree(seed, &qp);
    }
}

#[test]
fn soft_qps_infeasible_when_hard() {
    let (mut infeasible, mut violated) = (0, 0);
    for seed in 500..600 {
        let mut qp = random_qp(seed, ALL);
        let o = Soften {
            p: 0.8,
            shift: 0.5,
            linear: seed % 3 == 0,
        };
        soften(&mut qp, seed, o);
        let r = agree(seed, &qp);
        let mut hard = qp.clone();
        hard.soft.iter_mut().for_each(|s| s.fill(false));
        if riccati(&hard).is_err() {
            assert!(
                clarabel(&hard).is_err(),
                "seed {seed}: Clarabel solves the hard QP"
            );
            infeasible += 1;
        }
        violated += r.s.iter().filter(|s| s.max() > 1e-6).count();
    }
    assert!(infeasible >= 15, "only {infeasible} hard QPs infeasible");
    assert!(
        violated >= 30,
        "only {violated} stages with positive slacks"
    );
}

#[test]
fn linear_penalties_only() {
    for seed in 700..740 {
        let mut qp = random_qp(seed, ALL);
        let o = Soften {
            p: 1.0,
            shift: 0.4,
            linear: true,
        };
        soften(&mut qp, seed, o);
        for k in 0..=qp.dims.horizon() {
            qp.l1[k].iter_mut().for_each(|l| *l = l.max(0.5));
        }
        let r = agree(seed, &qp);
        // with l2 = 0 a positive slack's row multiplier is l1 exactly
        for k in 0..=qp.dims.horizon() {
            for i in 0..qp.dims.ng[k] {
                if qp.soft[k][i] && r.s[k][i] > 1e-6 {
                    let d = (r.lam_g[k][i].abs() - qp.l1[k][i]).abs();
                    assert!(d < 1e-9, "seed {seed}: |y| - l1 = {d:e}");
                }
            }
        }
    }
}

#[test]
fn large_l1_gives_the_hard_solution() {
    for seed in 0..40 {
        let hard = random_qp(seed, ALL);
        let (h, _) = riccati(&hard).unwrap();
        let ymax = h.lam_g.iter().map(|y| y.amax()).fold(0.0, f64::max);
        for l1 in [10.0 * (1.0 + ymax), 1e6] {
            let mut qp = hard.clone();
            for k in 0..=qp.dims.horizon() {
                for i in 0..qp.dims.ng[k] {
                    if qp.lg[k][i].is_finite() || qp.ug[k][i].is_finite() {
                        qp.soften(k, i, l1, if i % 2 == 0 { 0.0 } else { 3.0 });
                    }
                }
            }
            let r = agree(seed, &qp);
            let smax = r.s.iter().map(|s| s.amax()).fold(0.0, f64::max);
            assert!(smax < 1e-10, "seed {seed}, l1 {l1}: slack {smax:e}");
            for (v, a, b) in [
                ("x", &r.x, &h.x),
                ("u", &r.u, &h.u),
                ("lam_g", &r.lam_g, &h.lam_g),
            ] {
                let d = max_diff(a, b);
                assert!(d < 1e-8, "seed {seed}, l1 {l1}: {v} differs by {d:e}");
            }
        }
    }
}

#[test]
fn speed_limit_that_cannot_be_met() {
    // from speed 1 with |u| <= 1 the speed cannot drop to 0.5 in one step: the hard row is
    // infeasible, the soft one is violated by exactly what the braking cannot remove
    let n = 10;
    let base = double_integrator(n);
    let mut dims = base.dims.clone();
    dims.ng = vec![1; n + 1];
    let mut qp = OcpQp::new(&dims);
    qp.A = base.A.clone();
    qp.B = base.B.clone();
    qp.Q = base.Q.clone();
    qp.R = base.R.clone();
    qp.lbu = base.lbu.clone();
    qp.ubu = base.ubu.clone();
    qp.fix_initial_state(&[0.0, 1.0]).unwrap();
    // the limit on stages 1..=3 (the rows of the other stages are free)
    for k in 1..=3 {
        qp.C[k] = DMatrix::from_row_slice(1, 2, &[0.0, 1.0]);
        qp.ug[k][0] = 0.5;
    }
    assert_eq!(riccati(&qp).unwrap_err(), QpError::Infeasible);
    assert!(clarabel(&qp).is_err());
    for (l1, l2) in [(100.0, 0.0), (100.0, 10.0), (0.0, 50.0)] {
        for k in 1..=3 {
            qp.soften(k, 0, l1, l2);
        }
        let r = agree(0, &qp);
        for k in 1..=3 {
            // the speed is at least 1 - 0.1 k
            let least = 0.5 - 0.1 * k as f64;
            assert!(r.s[k][0] >= least - 1e-10, "s_{k} = {}", r.s[k][0]);
            if l1 > 0.0 {
                // the penalty outweighs the braking cost: full braking
                assert!((r.u[k - 1][0] + 1.0).abs() < 1e-9, "u = {}", r.u[k - 1][0]);
                assert!((r.s[k][0] - least).abs() < 1e-9, "s_{k} = {}", r.s[k][0]);
            }
            let cap = l1 + l2 * r.s[k][0];
            assert!(
                (r.lam_g[k][0] - cap).abs() < 1e-8,
                "y_{k} = {}",
                r.lam_g[k][0]
            );
        }
    }
}

#[test]
fn invalid_soft_data_is_an_error() {
    let mut qp = random_qp(3, ALL);
    let (k, i) = (0..=qp.dims.horizon())
        .flat_map(|k| (0..qp.dims.ng[k]).map(move |i| (k, i)))
        .next()
        .unwrap();
    qp.soften(k, i, 0.0, 0.0);
    assert!(matches!(riccati(&qp), Err(QpError::Backend { .. })));
    assert!(matches!(clarabel(&qp), Err(QpError::Backend { .. })));
    qp.soften(k, i, -1.0, 1.0);
    assert!(matches!(riccati(&qp), Err(QpError::Backend { .. })));
    qp.soften(k, i, 1.0, f64::NAN);
    assert!(matches!(riccati(&qp), Err(QpError::NonFinite { .. })));
    assert!(matches!(clarabel(&qp), Err(QpError::NonFinite { .. })));
    qp.soften(k, i, 1.0, 1.0);
    qp.lg[k][i] = -INF;
    qp.ug[k][i] = INF;
    assert!(matches!(riccati(&qp), Err(QpError::Backend { .. })));
    // a soft row is not condensed
    qp.ug[k][i] = 1.0;
    assert!(Condenser::new(&qp).is_err());
}

#[test]
fn soft_rows_by_hand_on_clarabel() {
    // min 1/2 z0^2 + 1/2 (z1 - 3)^2,  z0 >= 1 soft (l1 = 0.5, l2 = 1),  z1 = 1 soft (l1 = 1):
    // z0 = (1 + l1) / 2 = 0.75, s0 = 0.25, y0 = -(l1 + l2 s0) = -0.75;
    // z1: the pull 3 - 1 = 2 exceeds l1 = 1, so z1 = 3 - 1 = 2, s1 = 1, y1 = 1
    let qp = SparseQp {
        n: 2,
        n_ineq: 2,
        P: vec![(0, 0, 1.0), (1, 1, 1.0)],
        q: vec![0.0, -3.0],
        G: vec![(0, 0, 1.0), (1, 1, 1.0)],
        lo: vec![1.0, 1.0],
        hi: vec![INF, 1.0],
        soft: vec![(0, 0.5, 1.0), (1, 1.0, 0.0)],
        ..SparseQp::default()
    };
    let mut sol = SparseQpSolution::default();
    ClarabelQpSolver::new(ClarabelQpSettings::default())
        .solve(&qp, &mut sol)
        .unwrap();
    for (what, got, want) in [
        ("z", &sol.z, [0.75, 2.0]),
        ("slack", &sol.slack, [0.25, 1.0]),
        ("y", &sol.y_ineq, [-0.75, 1.0]),
    ] {
        for i in 0..2 {
            assert!((got[i] - want[i]).abs() < 1e-9, "{what}[{i}] = {}", got[i]);
        }
    }
    // a repeated soft row is invalid data
    let bad = SparseQp {
        soft: vec![(0, 1.0, 0.0), (0, 1.0, 0.0)],
        ..qp
    };
    assert!(ClarabelQpSolver::default().solve(&bad, &mut sol).is_err());
}

#[test]
fn warm_start_with_soft_rows() {
    for seed in 40..60 {
        let mut qp = random_qp(seed, ALL);
        let o = Soften {
            p: 0.8,
            shift: 0.4,
            linear: seed % 2 == 0,
        };
        soften(&mut qp, seed, o);
        let mut s = RiccatiSolver::new(&qp.dims, RiccatiSettings::default());
        s.settings_mut().warm_start = true;
        let mut sol = OcpQpSolution::new(&qp.dims);
        s.solve(&qp, &mut sol).unwrap();
        // a neighbouring QP: another initial state, from the previous solution
        let mut q2 = qp.clone();
        let x0 = q2.lbx[0].map(|v| v + 0.05);
        q2.fix_initial_state(x0.as_slice()).unwrap();
        s.solve(&q2, &mut sol)
            .unwrap_or_else(|e| panic!("seed {seed}: warm solve failed: {e}"));
        let cold = agree(seed, &q2);
        for (v, a, b) in [("x", &sol.x, &cold.x), ("s", &sol.s, &cold.s)] {
            let d = max_diff(a, b);
            assert!(d < 1e-8, "seed {seed}: warm {v} differs by {d:e}");
        }
    }
}

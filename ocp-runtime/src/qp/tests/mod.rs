//! Tests of the QP backends: hand-derived tiny QPs, random QPs against Clarabel and the KKT
//! conditions, warm starts, infeasible and invalid data.
#![allow(non_snake_case)]

use super::*;
use faer::Mat;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

mod degenerate;
mod failures;
mod random;
mod small;
mod warm_start;

const INF: f64 = f64::INFINITY;

fn dense_solve(qp: &DenseQp) -> Result<QpSolution, QpError> {
    let mut s = DenseQpSolver::new(qp.n(), qp.m(), DenseQpSettings::default());
    let mut sol = QpSolution::new(qp.n(), qp.m());
    s.solve(qp, &mut sol).map(|_| sol)
}

/// Solves the dense QP with Clarabel through [`dense_to_sparse`] and maps the multipliers back.
fn clarabel_solve(qp: &DenseQp) -> Result<QpSolution, QpError> {
    let sp = dense_to_sparse(qp);
    let mut s = ClarabelQpSolver::new(ClarabelQpSettings::default());
    let mut sol = SparseQpSolution::default();
    s.solve(&sp, &mut sol)?;
    let n = qp.n();
    Ok(QpSolution {
        z: sol.z,
        y_bounds: sol.y_ineq[..n].to_vec(),
        y_constraints: sol.y_ineq[n..].to_vec(),
    })
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

fn assert_vec_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            close(*x, *y, tol),
            "{what}[{i}]: {x} vs {y} (diff {:e})",
            x - y
        );
    }
}

/// Maximum KKT violations at `sol`: (stationarity, primal infeasibility, complementarity,
/// wrong multiplier sign), each scaled to the data.
fn kkt_residuals(qp: &DenseQp, sol: &QpSolution) -> [f64; 4] {
    let (n, m) = (qp.n(), qp.m());
    let z = &sol.z;
    let mut stat: f64 = 0.0;
    let mut scale: f64 = 1.0;
    for i in 0..n {
        let mut r = qp.g[i] + sol.y_bounds[i];
        let mut s = qp.g[i].abs() + sol.y_bounds[i].abs();
        for j in 0..n {
            let h = if i >= j { qp.H[(i, j)] } else { qp.H[(j, i)] };
            r += h * z[j];
            s += (h * z[j]).abs();
        }
        for k in 0..m {
            r += qp.A[(k, i)] * sol.y_constraints[k];
            s += (qp.A[(k, i)] * sol.y_constraints[k]).abs();
        }
        stat = stat.max(r.abs());
        scale = scale.max(s);
    }
    let mut prim: f64 = 0.0;
    let mut comp: f64 = 0.0;
    let mut sign: f64 = 0.0;
    let mut side = |v: f64, l: f64, u: f64, y: f64| {
        let sc = 1.0 + v.abs();
        prim = prim.max((l - v) / sc).max((v - u) / sc);
        if y > 0.0 {
            comp = comp.max(y.min(1.0) * (u - v).abs() / sc);
            if u == INF {
                sign = sign.max(y);
            }
        } else if y < 0.0 {
            comp = comp.max((-y).min(1.0) * (v - l).abs() / sc);
            if l == -INF {
                sign = sign.max(-y);
            }
        }
    };
    for i in 0..n {
        side(z[i], qp.lb[i], qp.ub[i], sol.y_bounds[i]);
    }
    for k in 0..m {
        let v: f64 = (0..n).map(|j| qp.A[(k, j)] * z[j]).sum();
        side(v, qp.lbA[k], qp.ubA[k], sol.y_constraints[k]);
    }
    [stat / scale, prim, comp, sign]
}

fn assert_kkt(qp: &DenseQp, sol: &QpSolution) {
    let [stat, prim, comp, sign] = kkt_residuals(qp, sol);
    assert!(stat <= 1e-9, "stationarity residual {stat:e}");
    assert!(prim <= 1e-8, "primal infeasibility {prim:e}");
    assert!(comp <= 1e-8, "complementarity {comp:e}");
    assert!(sign == 0.0, "multiplier of an absent side {sign:e}");
}

fn identity_qp(n: usize, m: usize) -> DenseQp {
    let mut qp = DenseQp::new(n, m);
    for i in 0..n {
        qp.H[(i, i)] = 1.0;
    }
    qp
}

/// Both backends on a tiny QP with a known solution.
fn check_tiny(qp: &DenseQp, z: &[f64], yb: &[f64], yc: &[f64]) {
    for (name, sol) in [
        ("dense", dense_solve(qp).unwrap()),
        ("clarabel", clarabel_solve(qp).unwrap()),
    ] {
        let tol = if name == "dense" { 1e-12 } else { 1e-8 };
        assert_vec_close(&format!("{name} z"), &sol.z, z, tol);
        assert_vec_close(&format!("{name} y_bounds"), &sol.y_bounds, yb, tol);
        assert_vec_close(
            &format!("{name} y_constraints"),
            &sol.y_constraints,
            yc,
            tol,
        );
        assert_kkt(qp, &sol);
    }
}

/// Options of the random QP generator.
#[derive(Clone, Copy)]
struct Gen {
    n: usize,
    m: usize,
    /// Probability that a bound / row side is present (finite).
    p_side: f64,
    /// Probability of an equality row / bound.
    p_eq: f64,
    /// Scale of the gradient (larger pushes the unconstrained minimiser out of the box).
    g_scale: f64,
    /// Condition-number exponent of H.
    cond_exp: f64,
}

/// A random strictly convex QP with a known feasible point.
fn random_qp(rng: &mut StdRng, o: Gen) -> DenseQp {
    let (n, m) = (o.n, o.m);
    let mut qp = DenseQp::new(n, m);
    // H = U diag(d) U' with random U via B B' + diag (cheap, well defined)
    let B = Mat::<f64>::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
    let mut H = &B * B.transpose();
    for i in 0..n {
        let d = 10f64.powf(rng.gen_range(0.0..o.cond_exp));
        H[(i, i)] += d;
    }
    let s = 1.0 / n as f64;
    for j in 0..n {
        for i in 0..n {
            qp.H[(i, j)] = H[(i, j)] * s;
        }
    }
    qp.g = (0..n)
        .map(|_| o.g_scale * rng.gen_range(-1.0..1.0))
        .collect();
    for i in 0..m {
        for j in 0..n {
            if rng.gen_bool(0.7) {
                qp.A[(i, j)] = rng.gen_range(-1.0..1.0);
            }
        }
    }
    let z0: Vec<f64> = (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let mut n_eq = 0;
    let max_eq = n / 3;
    for i in 0..n {
        if n_eq < max_eq && rng.gen_bool(o.p_eq) {
            qp.lb[i] = z0[i];
            qp.ub[i] = z0[i];
            n_eq += 1;
            continue;
        }
        if rng.gen_bool(o.p_side) {
            qp.lb[i] = z0[i] - rng.gen_range(0.0..1.0);
        }
        if rng.gen_bool(o.p_side) {
            qp.ub[i] = z0[i] + rng.gen_range(0.0..1.0);
        }
    }
    for k in 0..m {
        let v: f64 = (0..n).map(|j| qp.A[(k, j)] * z0[j]).sum();
        if n_eq < max_eq && rng.gen_bool(o.p_eq) {
            qp.lbA[k] = v;
            qp.ubA[k] = v;
            n_eq += 1;
            continue;
        }
        if rng.gen_bool(o.p_side) {
            qp.lbA[k] = v - rng.gen_range(0.0..1.0);
        }
        if rng.gen_bool(o.p_side) {
            qp.ubA[k] = v + rng.gen_range(0.0..1.0);
        }
    }
    qp
}

fn random_gen(rng: &mut StdRng) -> Gen {
    Gen {
        n: rng.gen_range(2..=60),
        m: rng.gen_range(0..=100),
        p_side: rng.gen_range(0.3..1.0),
        p_eq: if rng.gen_bool(0.5) { 0.0 } else { 0.05 },
        g_scale: 10f64.powf(rng.gen_range(-1.0..1.5)),
        cond_exp: rng.gen_range(0.0..4.0),
    }
}

/// `qp` with one more row, `lo <= sum_j a(j) z_j <= hi`.
fn with_row(qp: &DenseQp, a: impl Fn(usize) -> f64, lo: f64, hi: f64) -> DenseQp {
    let (n, m) = (qp.n(), qp.m());
    let mut q = qp.clone();
    q.A.resize_with(m + 1, n, |_, j| a(j));
    q.lbA.push(lo);
    q.ubA.push(hi);
    q
}

/// The rows of `qp` truncated to the first `m`.
fn first_rows(qp: &DenseQp, m: usize) -> DenseQp {
    let mut q = qp.clone();
    q.A.resize_with(m, qp.n(), |_, _| 0.0);
    q.lbA.truncate(m);
    q.ubA.truncate(m);
    q
}

fn both_infeasible(qp: &DenseQp) {
    assert_eq!(dense_solve(qp).unwrap_err(), QpError::Infeasible);
    assert_eq!(clarabel_solve(qp).unwrap_err(), QpError::Infeasible);
}

/// Largest relative difference between the dense solution and Clarabel's (through
/// [`dense_to_sparse`]) over `z` and all multipliers.
fn max_rel_diff(d: &QpSolution, c: &SparseQpSolution, n: usize) -> f64 {
    let dense = d.z.iter().chain(&d.y_bounds).chain(&d.y_constraints);
    let clar = c.z.iter().chain(&c.y_ineq[..n]).chain(&c.y_ineq[n..]);
    dense
        .zip(clar)
        .map(|(a, b)| (a - b).abs() / a.abs().max(b.abs()).max(1.0))
        .fold(0.0, f64::max)
}

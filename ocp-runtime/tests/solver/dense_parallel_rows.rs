//! The dense QP solver on nearly parallel active rows with an ill-conditioned Hessian: its
//! solution meets every row to `1e-9` relative to the row's scale (`|a| + |b|`), or the solve
//! reports that it could not. The minimiser computed from the active set's factorisation
//! misses such rows by up to `5e-7`; a step of iterative refinement brings them back.

use ocp_runtime::qp::{DenseQp, DenseQpSettings, DenseQpSolver, QpError, QpSolution};

/// A deterministic generator of numbers in `[-1, 1)`.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

const N: usize = 30;
const ROWS: usize = 12;
const SPREAD: f64 = 3.0;

/// A QP in `N` variables whose `ROWS` rows `a_i' z <= b_i` are `a + eps d_i` for one row `a`
/// (entries of size 10-100) and random directions `d_i`, with a Hessian of condition about
/// `1e6`, all active with positive
/// multipliers at the known minimiser `z*` (also of size 10-100): `b = A z*` and
/// `g = -H z* - A' lam`.
fn parallel_rows(seed: u64, eps: f64) -> DenseQp {
    let mut rng = Lcg(seed);
    let mut qp = DenseQp::new(N, ROWS);
    let mut L = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..=i {
            L[i][j] = 0.3 * rng.next() * 10f64.powf(-SPREAD * j as f64 / (N - 1) as f64);
        }
        L[i][i] = (1.0 + L[i][i].abs()) * 10f64.powf(-SPREAD * i as f64 / (N - 1) as f64);
    }
    for i in 0..N {
        for j in 0..N {
            qp.H[(i, j)] = (0..N).map(|k| L[i][k] * L[j][k]).sum();
        }
    }
    let a: Vec<f64> = (0..N).map(|_| 10.0 + 90.0 * rng.next().abs()).collect();
    let z: Vec<f64> = (0..N).map(|_| 100.0 * rng.next()).collect();
    let lam: Vec<f64> = (0..ROWS).map(|_| 1.0 + rng.next().abs()).collect();
    for r in 0..ROWS {
        for j in 0..N {
            qp.A[(r, j)] = a[j] * (1.0 + eps * rng.next());
        }
        qp.ubA[r] = (0..N).map(|j| qp.A[(r, j)] * z[j]).sum();
        qp.lbA[r] = f64::NEG_INFINITY;
    }
    for i in 0..N {
        let hz: f64 = (0..N).map(|j| qp.H[(i, j)] * z[j]).sum();
        let at_lam: f64 = (0..ROWS).map(|r| qp.A[(r, i)] * lam[r]).sum();
        qp.g[i] = -hz - at_lam;
        qp.lb[i] = f64::NEG_INFINITY;
        qp.ub[i] = f64::INFINITY;
    }
    qp
}

/// The largest violation of a row at `z`, relative to the row's scale `|a| + |b|`.
fn row_residual(qp: &DenseQp, z: &[f64]) -> f64 {
    let mut worst = 0.0f64;
    for r in 0..qp.A.nrows() {
        let v: f64 = (0..z.len()).map(|j| qp.A[(r, j)] * z[j]).sum();
        let norm = (0..z.len())
            .map(|j| qp.A[(r, j)].powi(2))
            .sum::<f64>()
            .sqrt();
        let b = qp.ubA[r];
        worst = worst.max((v - b).max(qp.lbA[r] - v).max(0.0) / (norm + b.abs()));
    }
    worst
}

fn solve(qp: &DenseQp) -> (Result<(), QpError>, QpSolution) {
    let mut solver = DenseQpSolver::new(N, ROWS, DenseQpSettings::default());
    let mut sol = QpSolution::new(N, ROWS);
    (solver.solve(qp, &mut sol).map(|_| ()), sol)
}

/// Down to a relative difference of `1e-5` every solve succeeds and meets its rows (without
/// the refinement, these end `Inaccurate`).
#[test]
fn nearly_parallel_rows_hold_to_their_scale() {
    for eps in [1e-3, 1e-4, 1e-5] {
        for seed in 0..40 {
            let qp = parallel_rows(seed, eps);
            let (result, sol) = solve(&qp);
            assert!(result.is_ok(), "eps {eps:e}, seed {seed}: {result:?}");
            let residual = row_residual(&qp, &sol.z);
            assert!(residual <= 1e-9, "eps {eps:e}, seed {seed}: {residual:e}");
        }
    }
}

/// Closer still, a solve either meets every row, active or not, or says that it could not
/// (a row nearly parallel to the active ones used to end violated by up to `4e-9`).
#[test]
fn rows_hold_or_the_solve_says_it_could_not() {
    for eps in [1e-6, 1e-7, 1e-8, 1e-9] {
        for seed in 0..40 {
            let qp = parallel_rows(seed, eps);
            match solve(&qp) {
                (Ok(()), sol) => {
                    let residual = row_residual(&qp, &sol.z);
                    assert!(residual <= 1e-9, "eps {eps:e}, seed {seed}: {residual:e}");
                }
                (Err(QpError::Inaccurate { .. } | QpError::IterationLimit { .. }), _) => {}
                (Err(e), _) => panic!("eps {eps:e}, seed {seed}: {e:?}"),
            }
        }
    }
}

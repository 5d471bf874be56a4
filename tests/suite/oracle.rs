//! The oracles every model is checked against: central finite differences of the generated
//! values for every generated derivative, hand-written evaluations for the values, hand-written
//! integrators for the discrete map, and the written entries for the sparsity patterns.
//!
//! Tolerances are relative with a unit floor: `|exact - oracle| <= tol * (1 + |exact|)`.
#![allow(non_snake_case)]

use ocp_runtime::nalgebra::{SMatrix, SVector};
use ocp_runtime::{ConstraintKind, Problem, SimpleBound};
use rand::SeedableRng;
use rand::rngs::StdRng;

/// Tolerance of derivatives against central finite differences.
pub const FD_TOL: f64 = 1e-6;
/// Tolerance of generated values against hand-written ones (the operations may be reordered).
pub const VALUE_TOL: f64 = 1e-12;
/// Tolerance of the generated integrator map against a hand-written one of the same `ode`.
pub const MAP_TOL: f64 = 1e-14;
/// Random points per check.
pub const POINTS: usize = 200;

/// A function of a stage point, as generated on plain arrays.
pub type StageFn<const NX: usize, const NU: usize, const NP: usize, Out> =
    fn(&[f64; NX], &[f64; NU], &[f64; NP]) -> Out;

/// A function of the params giving the lower and upper bounds of `N` rows.
pub type BoundsFn<const NP: usize, const N: usize> = fn(&[f64; NP]) -> ([f64; N], [f64; N]);

/// The row-major Jacobians `(a, b)` of the discrete dynamics.
pub type Jacobians<const NX: usize, const NU: usize> = ([[f64; NX]; NX], [[f64; NU]; NX]);

/// A point `(x, u, p)`.
pub type Point<const NX: usize, const NU: usize, const NP: usize> =
    ([f64; NX], [f64; NU], [f64; NP]);

/// Draws a random point in the model's domain.
pub type Sampler<const NX: usize, const NU: usize, const NP: usize> =
    fn(&mut StdRng) -> Point<NX, NU, NP>;

/// The inherent functions `ocp!` generates on plain arrays.
pub struct Inherent<const NX: usize, const NU: usize, const NP: usize> {
    pub ode: StageFn<NX, NU, NP, [f64; NX]>,
    pub discrete_dynamics: StageFn<NX, NU, NP, [f64; NX]>,
    pub discrete_dynamics_jacobian: StageFn<NX, NU, NP, Jacobians<NX, NU>>,
}

/// The same model written by hand, the oracle of the values.
pub struct Hand<const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
{
    pub ode: StageFn<NX, NU, NP, [f64; NX]>,
    pub stage: StageFn<NX, NU, NP, f64>,
    pub terminal: fn(&[f64; NX], &[f64; NP]) -> f64,
    pub constraints: StageFn<NX, NU, NP, [f64; NC]>,
    pub bounds: BoundsFn<NP, NC>,
    pub terminal_constraints: fn(&[f64; NX], &[f64; NP]) -> [f64; NT],
    pub terminal_bounds: BoundsFn<NP, NT>,
}

/// The declared integrator.
#[derive(Clone, Copy, Debug)]
pub enum Method {
    Rk4,
    Euler,
}

pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// Asserts `|exact - oracle| <= tol * (1 + |exact|)`, naming what is compared.
#[track_caller]
pub fn assert_close(label: &str, exact: f64, oracle: f64, tol: f64) {
    let err = (exact - oracle).abs();
    assert!(
        exact.is_finite() && oracle.is_finite() && err <= tol * (1.0 + exact.abs()),
        "{label}: generated {exact:e}, oracle {oracle:e}, error {err:e} above {tol:e}"
    );
}

fn step(v: f64) -> f64 {
    1e-5 * (1.0 + v.abs())
}

/// Central differences `J[i][j] = d f_i / d z_j` of `f` at `z`.
pub fn fd<const N: usize, const M: usize>(
    f: impl Fn(&[f64; N]) -> [f64; M],
    z: &[f64; N],
) -> [[f64; N]; M] {
    let mut J = [[0.0; N]; M];
    for j in 0..N {
        let h = step(z[j]);
        let (mut zp, mut zm) = (*z, *z);
        zp[j] += h;
        zm[j] -= h;
        let (fp, fm) = (f(&zp), f(&zm));
        for i in 0..M {
            J[i][j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    J
}

fn sv<const N: usize>(a: &[f64; N]) -> SVector<f64, N> {
    SVector::from(*a)
}

fn arr<const N: usize>(v: &SVector<f64, N>) -> [f64; N] {
    v.clone_owned().into()
}

fn nan_matrix<const R: usize, const C: usize>() -> SMatrix<f64, R, C> {
    SMatrix::from_element(f64::NAN)
}

/// Compares a generated matrix entry by entry with an oracle `[[f64; C]; R]`.
#[track_caller]
fn assert_matrix<const R: usize, const C: usize>(
    label: &str,
    exact: &SMatrix<f64, R, C>,
    oracle: &[[f64; C]; R],
    tol: f64,
) {
    for i in 0..R {
        for j in 0..C {
            assert_close(
                &format!("{label}[{i}][{j}]"),
                exact[(i, j)],
                oracle[i][j],
                tol,
            );
        }
    }
}

/// `discrete_dynamics_jacobian` (row-major arrays) and the trait's `dynamics_sens` against
/// central differences of `discrete_dynamics`, and their values against each other.
pub fn check_dynamics_derivatives<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    model: &str,
    inherent: &Inherent<NX, NU, NP>,
    sample: Sampler<NX, NU, NP>,
    seed: u64,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let mut rng = rng(seed);
    for k in 0..POINTS {
        let (x, u, p) = sample(&mut rng);
        let F = inherent.discrete_dynamics;
        let fd_a = fd(|z| F(z, &u, &p), &x);
        let fd_b = fd(|z| F(&x, z, &p), &u);
        let (a, b) = (inherent.discrete_dynamics_jacobian)(&x, &u, &p);
        for i in 0..NX {
            for j in 0..NX {
                assert_close(
                    &format!("{model} point {k}: discrete_dynamics_jacobian a[{i}][{j}]"),
                    a[i][j],
                    fd_a[i][j],
                    FD_TOL,
                );
            }
            for j in 0..NU {
                assert_close(
                    &format!("{model} point {k}: discrete_dynamics_jacobian b[{i}][{j}]"),
                    b[i][j],
                    fd_b[i][j],
                    FD_TOL,
                );
            }
        }

        let mut next = SVector::<f64, NX>::zeros();
        let mut A = SMatrix::<f64, NX, NX>::zeros();
        let mut B = SMatrix::<f64, NX, NU>::zeros();
        P::dynamics_sens(&sv(&x), &sv(&u), &sv(&p), &mut next, &mut A, &mut B);
        assert_matrix(
            &format!("{model} point {k}: dynamics_sens A"),
            &A,
            &fd_a,
            FD_TOL,
        );
        assert_matrix(
            &format!("{model} point {k}: dynamics_sens B"),
            &B,
            &fd_b,
            FD_TOL,
        );
        let f = F(&x, &u, &p);
        let dynamics = P::dynamics(&sv(&x), &sv(&u), &sv(&p));
        for i in 0..NX {
            assert_eq!(
                next[i], f[i],
                "{model} point {k}: dynamics_sens next[{i}] vs discrete_dynamics"
            );
            assert_eq!(
                dynamics[i], f[i],
                "{model} point {k}: Problem::dynamics[{i}] vs discrete_dynamics"
            );
            for j in 0..NX {
                assert_eq!(
                    A[(i, j)],
                    a[i][j],
                    "{model} point {k}: dynamics_sens A[{i}][{j}] vs discrete_dynamics_jacobian"
                );
            }
            for j in 0..NU {
                assert_eq!(
                    B[(i, j)],
                    b[i][j],
                    "{model} point {k}: dynamics_sens B[{i}][{j}] vs discrete_dynamics_jacobian"
                );
            }
        }
    }
}

/// Stage cost gradient against central differences of the cost, Hessian blocks against central
/// differences of the gradient, and the returned value against `stage_cost`.
pub fn check_stage_cost_derivatives<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    model: &str,
    sample: Sampler<NX, NU, NP>,
    seed: u64,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let grad = |x: &[f64; NX], u: &[f64; NU], p: &[f64; NP]| {
        let mut gx = SVector::<f64, NX>::zeros();
        let mut gu = SVector::<f64, NU>::zeros();
        let l = P::stage_cost_grad(&sv(x), &sv(u), &sv(p), &mut gx, &mut gu);
        (l, arr(&gx), arr(&gu))
    };
    let mut rng = rng(seed);
    for k in 0..POINTS {
        let (x, u, p) = sample(&mut rng);
        let (l, gx, gu) = grad(&x, &u, &p);
        assert_eq!(
            l,
            P::stage_cost(&sv(&x), &sv(&u), &sv(&p)),
            "{model} point {k}: stage_cost_grad returns the cost"
        );
        let fd_gx = fd(|z| [P::stage_cost(&sv(z), &sv(&u), &sv(&p))], &x);
        let fd_gu = fd(|z| [P::stage_cost(&sv(&x), &sv(z), &sv(&p))], &u);
        for j in 0..NX {
            assert_close(
                &format!("{model} point {k}: stage_cost_grad gx[{j}]"),
                gx[j],
                fd_gx[0][j],
                FD_TOL,
            );
        }
        for j in 0..NU {
            assert_close(
                &format!("{model} point {k}: stage_cost_grad gu[{j}]"),
                gu[j],
                fd_gu[0][j],
                FD_TOL,
            );
        }

        let mut Q = SMatrix::<f64, NX, NX>::zeros();
        let mut S = SMatrix::<f64, NU, NX>::zeros();
        let mut R = SMatrix::<f64, NU, NU>::zeros();
        P::stage_cost_hess(&sv(&x), &sv(&u), &sv(&p), &mut Q, &mut S, &mut R);
        let fd_q = fd(|z| grad(z, &u, &p).1, &x);
        let fd_s = fd(|z| grad(z, &u, &p).2, &x);
        let fd_r = fd(|z| grad(&x, z, &p).2, &u);
        assert_matrix(
            &format!("{model} point {k}: stage_cost_hess Q"),
            &Q,
            &fd_q,
            FD_TOL,
        );
        assert_matrix(
            &format!("{model} point {k}: stage_cost_hess S"),
            &S,
            &fd_s,
            FD_TOL,
        );
        assert_matrix(
            &format!("{model} point {k}: stage_cost_hess R"),
            &R,
            &fd_r,
            FD_TOL,
        );
        assert_eq!(
            Q,
            Q.transpose(),
            "{model} point {k}: stage_cost_hess Q is symmetric"
        );
        assert_eq!(
            R,
            R.transpose(),
            "{model} point {k}: stage_cost_hess R is symmetric"
        );
    }
}

/// Terminal cost gradient and Hessian against central differences.
pub fn check_terminal_cost_derivatives<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    model: &str,
    sample: Sampler<NX, NU, NP>,
    seed: u64,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let grad = |x: &[f64; NX], p: &[f64; NP]| {
        let mut gx = SVector::<f64, NX>::zeros();
        let m = P::terminal_cost_grad(&sv(x), &sv(p), &mut gx);
        (m, arr(&gx))
    };
    let mut rng = rng(seed);
    for k in 0..POINTS {
        let (x, _, p) = sample(&mut rng);
        let (m, gx) = grad(&x, &p);
        assert_eq!(
            m,
            P::terminal_cost(&sv(&x), &sv(&p)),
            "{model} point {k}: terminal_cost_grad returns the cost"
        );
        let fd_gx = fd(|z| [P::terminal_cost(&sv(z), &sv(&p))], &x);
        for j in 0..NX {
            assert_close(
                &format!("{model} point {k}: terminal_cost_grad gx[{j}]"),
                gx[j],
                fd_gx[0][j],
                FD_TOL,
            );
        }
        let mut Q = SMatrix::<f64, NX, NX>::zeros();
        P::terminal_cost_hess(&sv(&x), &sv(&p), &mut Q);
        let fd_q = fd(|z| grad(z, &p).1, &x);
        assert_matrix(
            &format!("{model} point {k}: terminal_cost_hess Q"),
            &Q,
            &fd_q,
            FD_TOL,
        );
        assert_eq!(
            Q,
            Q.transpose(),
            "{model} point {k}: terminal_cost_hess Q is symmetric"
        );
    }
}

/// Path and terminal constraint Jacobians against central differences of the values, and the
/// values they return against `constraints` / `terminal_constraints`.
pub fn check_constraint_derivatives<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    model: &str,
    sample: Sampler<NX, NU, NP>,
    seed: u64,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let g = |x: &[f64; NX], u: &[f64; NU], p: &[f64; NP]| {
        let mut g = SVector::<f64, NC>::zeros();
        P::constraints(&sv(x), &sv(u), &sv(p), &mut g);
        arr(&g)
    };
    let gn = |x: &[f64; NX], p: &[f64; NP]| {
        let mut g = SVector::<f64, NT>::zeros();
        P::terminal_constraints(&sv(x), &sv(p), &mut g);
        arr(&g)
    };
    let mut rng = rng(seed);
    for k in 0..POINTS {
        let (x, u, p) = sample(&mut rng);
        let mut gv = SVector::<f64, NC>::zeros();
        let mut Cx = SMatrix::<f64, NC, NX>::zeros();
        let mut Cu = SMatrix::<f64, NC, NU>::zeros();
        P::constraints_jac(&sv(&x), &sv(&u), &sv(&p), &mut gv, &mut Cx, &mut Cu);
        let values = g(&x, &u, &p);
        for i in 0..NC {
            assert_eq!(
                gv[i], values[i],
                "{model} point {k}: constraints_jac g[{i}] vs constraints"
            );
        }
        assert_matrix(
            &format!("{model} point {k}: constraints_jac Cx"),
            &Cx,
            &fd(|z| g(z, &u, &p), &x),
            FD_TOL,
        );
        assert_matrix(
            &format!("{model} point {k}: constraints_jac Cu"),
            &Cu,
            &fd(|z| g(&x, z, &p), &u),
            FD_TOL,
        );

        let mut tv = SVector::<f64, NT>::zeros();
        let mut Tx = SMatrix::<f64, NT, NX>::zeros();
        P::terminal_constraints_jac(&sv(&x), &sv(&p), &mut tv, &mut Tx);
        let values = gn(&x, &p);
        for i in 0..NT {
            assert_eq!(
                tv[i], values[i],
                "{model} point {k}: terminal_constraints_jac g[{i}] vs terminal_constraints"
            );
        }
        assert_matrix(
            &format!("{model} point {k}: terminal_constraints_jac Cx"),
            &Tx,
            &fd(|z| gn(z, &p), &x),
            FD_TOL,
        );
    }
}

/// Every generated value against the hand-written model.
pub fn check_values<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    model: &str,
    inherent: &Inherent<NX, NU, NP>,
    hand: &Hand<NX, NU, NP, NC, NT>,
    sample: Sampler<NX, NU, NP>,
    seed: u64,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let mut rng = rng(seed);
    for k in 0..POINTS {
        let (x, u, p) = sample(&mut rng);
        let (xs, us, ps) = (sv(&x), sv(&u), sv(&p));
        let ode = (inherent.ode)(&x, &u, &p);
        let want = (hand.ode)(&x, &u, &p);
        assert_all_close(&format!("{model} point {k}: ode"), &ode, &want);
        assert_close(
            &format!("{model} point {k}: stage_cost"),
            P::stage_cost(&xs, &us, &ps),
            (hand.stage)(&x, &u, &p),
            VALUE_TOL,
        );
        assert_close(
            &format!("{model} point {k}: terminal_cost"),
            P::terminal_cost(&xs, &ps),
            (hand.terminal)(&x, &p),
            VALUE_TOL,
        );

        let mut g = SVector::<f64, NC>::zeros();
        P::constraints(&xs, &us, &ps, &mut g);
        let want = (hand.constraints)(&x, &u, &p);
        assert_all_close(
            &format!("{model} point {k}: constraints"),
            g.as_slice(),
            &want,
        );
        let (mut lo, mut hi) = (SVector::<f64, NC>::zeros(), SVector::<f64, NC>::zeros());
        P::constraint_bounds(&ps, &mut lo, &mut hi);
        let (want_lo, want_hi) = (hand.bounds)(&p);
        assert_bounds(
            &format!("{model} point {k}: constraint_bounds"),
            (lo.as_slice(), hi.as_slice()),
            (&want_lo, &want_hi),
        );

        let mut t = SVector::<f64, NT>::zeros();
        P::terminal_constraints(&xs, &ps, &mut t);
        let want = (hand.terminal_constraints)(&x, &p);
        assert_all_close(
            &format!("{model} point {k}: terminal_constraints"),
            t.as_slice(),
            &want,
        );
        let (mut lo, mut hi) = (SVector::<f64, NT>::zeros(), SVector::<f64, NT>::zeros());
        P::terminal_constraint_bounds(&ps, &mut lo, &mut hi);
        let (want_lo, want_hi) = (hand.terminal_bounds)(&p);
        assert_bounds(
            &format!("{model} point {k}: terminal_constraint_bounds"),
            (lo.as_slice(), hi.as_slice()),
            (&want_lo, &want_hi),
        );
    }
}

/// [`assert_close`] on every entry, labelled `label[i]`.
#[track_caller]
fn assert_all_close(label: &str, exact: &[f64], oracle: &[f64]) {
    assert_eq!(exact.len(), oracle.len(), "{label}: lengths");
    for (i, (&e, &o)) in exact.iter().zip(oracle).enumerate() {
        assert_close(&format!("{label}[{i}]"), e, o, VALUE_TOL);
    }
}

/// [`assert_bound`] on every lower and upper bound, labelled `label lo[i]` and `label hi[i]`.
#[track_caller]
fn assert_bounds(label: &str, (lo, hi): (&[f64], &[f64]), (want_lo, want_hi): (&[f64], &[f64])) {
    assert_eq!(
        (lo.len(), hi.len()),
        (want_lo.len(), want_hi.len()),
        "{label}: lengths"
    );
    for i in 0..lo.len() {
        assert_bound(&format!("{label} lo[{i}]"), lo[i], want_lo[i]);
        assert_bound(&format!("{label} hi[{i}]"), hi[i], want_hi[i]);
    }
}

#[track_caller]
fn assert_bound(label: &str, exact: f64, oracle: f64) {
    if oracle.is_infinite() {
        assert_eq!(exact, oracle, "{label}");
    } else {
        assert_close(label, exact, oracle, VALUE_TOL);
    }
}

/// One interval of `method` with `steps` steps of `f`, written out plainly.
pub fn integrate<const NX: usize, const NU: usize, const NP: usize>(
    f: impl Fn(&[f64; NX], &[f64; NU], &[f64; NP]) -> [f64; NX],
    method: Method,
    steps: usize,
    dt: f64,
    (x0, u, p): &Point<NX, NU, NP>,
) -> [f64; NX] {
    let h = dt / steps as f64;
    let axpy = |x: &[f64; NX], a: f64, k: &[f64; NX]| -> [f64; NX] {
        std::array::from_fn(|i| x[i] + a * k[i])
    };
    let mut x = *x0;
    for _ in 0..steps {
        x = match method {
            Method::Euler => axpy(&x, h, &f(&x, u, p)),
            Method::Rk4 => {
                let k1 = f(&x, u, p);
                let k2 = f(&axpy(&x, h / 2.0, &k1), u, p);
                let k3 = f(&axpy(&x, h / 2.0, &k2), u, p);
                let k4 = f(&axpy(&x, h, &k3), u, p);
                let sum: [f64; NX] =
                    std::array::from_fn(|i| k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                axpy(&x, h / 6.0, &sum)
            }
        };
    }
    x
}

/// The generated map against the declared integrator written out by hand, first over the
/// generated `ode` (to `MAP_TOL`), then over the hand-written one (to `VALUE_TOL`).
pub fn check_integrator<const NX: usize, const NU: usize, const NP: usize>(
    model: &str,
    inherent: &Inherent<NX, NU, NP>,
    hand_ode: StageFn<NX, NU, NP, [f64; NX]>,
    (method, steps, dt): (Method, usize, f64),
    sample: Sampler<NX, NU, NP>,
    seed: u64,
) {
    let mut rng = rng(seed);
    for k in 0..POINTS {
        let point = sample(&mut rng);
        let (x, u, p) = &point;
        let map = (inherent.discrete_dynamics)(x, u, p);
        let over_ode = integrate(inherent.ode, method, steps, dt, &point);
        let over_hand = integrate(hand_ode, method, steps, dt, &point);
        for i in 0..NX {
            assert_close(
                &format!("{model} point {k}: discrete_dynamics[{i}] vs {method:?}({steps}) of ode"),
                map[i],
                over_ode[i],
                MAP_TOL,
            );
            assert_close(
                &format!(
                    "{model} point {k}: discrete_dynamics[{i}] vs {method:?}({steps}) by hand"
                ),
                map[i],
                over_hand[i],
                VALUE_TOL,
            );
        }
    }
}

/// Which entries of a function with matrix outputs are written, found by filling the buffers
/// with NaN before the call.
fn written<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> [[bool; C]; R] {
    std::array::from_fn(|i| std::array::from_fn(|j| !m[(i, j)].is_nan()))
}

/// Checks one structural pattern against the generated code and the numbers: the generated code
/// writes exactly the `true` entries, a `false` entry is zero by finite differences at every
/// point, and a `true` entry is nonzero at some point.
struct PatternCheck<const R: usize, const C: usize> {
    label: &'static str,
    pattern: [[bool; C]; R],
    seen_nonzero: [[bool; C]; R],
}

impl<const R: usize, const C: usize> PatternCheck<R, C> {
    fn new(label: &'static str, pattern: [[bool; C]; R]) -> Self {
        Self {
            label,
            pattern,
            seen_nonzero: [[false; C]; R],
        }
    }

    #[track_caller]
    fn point(
        &mut self,
        model: &str,
        k: usize,
        nan_filled: &SMatrix<f64, R, C>,
        fd: &[[f64; C]; R],
    ) {
        let w = written(nan_filled);
        for i in 0..R {
            for j in 0..C {
                let label = format!("{model} point {k}: {}[{i}][{j}]", self.label);
                assert_eq!(
                    w[i][j], self.pattern[i][j],
                    "{label}: written entries differ from the pattern"
                );
                if self.pattern[i][j] {
                    self.seen_nonzero[i][j] |= nan_filled[(i, j)] != 0.0;
                } else {
                    assert!(
                        fd[i][j].abs() <= 1e-9,
                        "{label}: structurally zero but finite differences give {:e}",
                        fd[i][j]
                    );
                }
            }
        }
    }

    #[track_caller]
    fn finish(&self, model: &str) {
        for i in 0..R {
            for j in 0..C {
                if self.pattern[i][j] {
                    assert!(
                        self.seen_nonzero[i][j],
                        "{model}: {}[{i}][{j}] is structurally nonzero but was zero at every point",
                        self.label
                    );
                }
            }
        }
    }
}

/// `A_PATTERN`, `B_PATTERN`, `CX_PATTERN`, `CU_PATTERN` are exactly the nonzero entries, and
/// the values beside the derivatives (`next`, `g`) are always written in full.
pub fn check_sparsity<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    model: &str,
    inherent: &Inherent<NX, NU, NP>,
    sample: Sampler<NX, NU, NP>,
    seed: u64,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let mut a = PatternCheck::new("A_PATTERN", P::A_PATTERN);
    let mut b = PatternCheck::new("B_PATTERN", P::B_PATTERN);
    let mut cx = PatternCheck::new("CX_PATTERN", P::CX_PATTERN);
    let mut cu = PatternCheck::new("CU_PATTERN", P::CU_PATTERN);
    let g = |x: &[f64; NX], u: &[f64; NU], p: &[f64; NP]| {
        let mut g = SVector::<f64, NC>::zeros();
        P::constraints(&sv(x), &sv(u), &sv(p), &mut g);
        arr(&g)
    };
    let mut rng = rng(seed);
    for k in 0..POINTS {
        let (x, u, p) = sample(&mut rng);
        let (xs, us, ps) = (sv(&x), sv(&u), sv(&p));
        let F = inherent.discrete_dynamics;
        let mut next = SVector::<f64, NX>::from_element(f64::NAN);
        let (mut A, mut B) = (nan_matrix::<NX, NX>(), nan_matrix::<NX, NU>());
        P::dynamics_sens(&xs, &us, &ps, &mut next, &mut A, &mut B);
        for i in 0..NX {
            assert!(
                !next[i].is_nan(),
                "{model} point {k}: dynamics_sens leaves next[{i}] unwritten"
            );
        }
        a.point(model, k, &A, &fd(|z| F(z, &u, &p), &x));
        b.point(model, k, &B, &fd(|z| F(&x, z, &p), &u));

        let mut gv = SVector::<f64, NC>::from_element(f64::NAN);
        let (mut Cx, mut Cu) = (nan_matrix::<NC, NX>(), nan_matrix::<NC, NU>());
        P::constraints_jac(&xs, &us, &ps, &mut gv, &mut Cx, &mut Cu);
        for i in 0..NC {
            assert!(
                !gv[i].is_nan(),
                "{model} point {k}: constraints_jac leaves g[{i}] unwritten"
            );
        }
        cx.point(model, k, &Cx, &fd(|z| g(z, &u, &p), &x));
        cu.point(model, k, &Cu, &fd(|z| g(&x, z, &p), &u));
    }
    a.finish(model);
    b.finish(model);
    cx.finish(model);
    cu.finish(model);
}

/// `CONSTRAINT_KINDS`, `SIMPLE_BOUNDS` and `TERMINAL_SIMPLE_BOUNDS` as the DSL's rules say.
pub fn check_kinds<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    model: &str,
    kinds: [ConstraintKind; NC],
    simple: [SimpleBound; NC],
    terminal_simple: [SimpleBound; NT],
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    assert_eq!(P::CONSTRAINT_KINDS, kinds, "{model}: CONSTRAINT_KINDS");
    assert_eq!(P::SIMPLE_BOUNDS, simple, "{model}: SIMPLE_BOUNDS");
    assert_eq!(
        P::TERMINAL_SIMPLE_BOUNDS,
        terminal_simple,
        "{model}: TERMINAL_SIMPLE_BOUNDS"
    );
}

/// The standard battery of oracle tests for one model, as `#[test]` functions.
#[macro_export]
macro_rules! oracle_tests {
    (
        model: $P:ident,
        sample: $sample:expr,
        hand: $hand:expr,
        integrator: $method:expr, $steps:expr,
        seed: $seed:expr $(,)?
    ) => {
        fn inherent() -> $crate::oracle::Inherent<{ $P::NX }, { $P::NU }, { $P::NP }> {
            $crate::oracle::Inherent {
                ode: $P::ode,
                discrete_dynamics: $P::discrete_dynamics,
                discrete_dynamics_jacobian: $P::discrete_dynamics_jacobian,
            }
        }

        #[test]
        fn dynamics_jacobians_match_finite_differences() {
            $crate::oracle::check_dynamics_derivatives::<$P, _, _, _, _, _>(
                stringify!($P),
                &inherent(),
                $sample,
                $seed,
            );
        }

        #[test]
        fn stage_cost_derivatives_match_finite_differences() {
            $crate::oracle::check_stage_cost_derivatives::<$P, _, _, _, _, _>(
                stringify!($P),
                $sample,
                $seed + 1,
            );
        }

        #[test]
        fn terminal_cost_derivatives_match_finite_differences() {
            $crate::oracle::check_terminal_cost_derivatives::<$P, _, _, _, _, _>(
                stringify!($P),
                $sample,
                $seed + 2,
            );
        }

        #[test]
        fn constraint_jacobians_match_finite_differences() {
            $crate::oracle::check_constraint_derivatives::<$P, _, _, _, _, _>(
                stringify!($P),
                $sample,
                $seed + 3,
            );
        }

        #[test]
        fn values_match_the_hand_written_model() {
            $crate::oracle::check_values::<$P, _, _, _, _, _>(
                stringify!($P),
                &inherent(),
                &$hand,
                $sample,
                $seed + 4,
            );
        }

        #[test]
        fn integrator_matches_a_hand_written_one() {
            $crate::oracle::check_integrator(
                stringify!($P),
                &inherent(),
                $hand.ode,
                ($method, $steps, $P::DT),
                $sample,
                $seed + 5,
            );
        }

        #[test]
        fn sparsity_patterns_are_the_nonzero_entries() {
            $crate::oracle::check_sparsity::<$P, _, _, _, _, _>(
                stringify!($P),
                &inherent(),
                $sample,
                $seed + 6,
            );
        }
    };
}

//! The generated values against the hand-written model, the generated map against the
//! declared integrator written out by hand, and the declared structure (sparsity patterns,
//! constraint kinds, simple bounds) against the generated code and the DSL's rules.
#![allow(non_snake_case)]

use super::{
    Hand, Inherent, MAP_TOL, Method, POINTS, Point, Sampler, StageFn, VALUE_TOL, arr, assert_close,
    fd, nan_matrix, rng, sv,
};
use ocp_runtime::nalgebra::{SMatrix, SVector};
use ocp_runtime::{ConstraintKind, Problem, SimpleBound};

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

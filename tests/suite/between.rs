//! Constraints between the samples, `, between(M)`: the intermediate rows are the constraint
//! on the declared integrator's partial step (against a hand-written RK4, and their Jacobians
//! against finite differences), `tau` interpolates per-stage params, and `soft` combines with
//! it.

use ocp_runtime::nalgebra::{SMatrix, SVector};
use ocp_runtime::{ConstraintKind, Problem, ocp};

ocp! {
    /// Rows to probe: a disc kept out of at 3 inner points, a param line interpolated by `tau`
    /// (soft, options in both orders) and a control bound.
    pub problem Probe {
        const M = 4;
        states [px, py, theta];
        controls [v, omega];
        params [a0, a1];
        horizon 5;
        dt 0.5;
        integrator rk4(steps = 3);
        dynamics {
            dot(px) = v * cos(theta);
            dot(py) = v * sin(theta);
            dot(theta) = omega;
        }
        minimize {
            stage += sq(v) + sq(omega);
        }
        subject_to {
            sq(px - 3.0) + sq(py - 0.3) >= 0.25, between(M);
            px - (a0 + tau * (a1 - a0)) >= 0.0, soft(l1 = 5.0), between(2);
            py <= a0 + tau, between(3), soft(l2 = 2.0);
            v in 0.0..=1.0;
        }
    }
}

type X3 = SVector<f64, 3>;
type U2 = SVector<f64, 2>;

fn ode(x: &X3, u: &U2) -> X3 {
    X3::new(u[0] * x[2].cos(), u[0] * x[2].sin(), u[1])
}

/// `steps` RK4 steps over `t` seconds.
fn rk4(x: &X3, u: &U2, t: f64, steps: usize) -> X3 {
    let h = t / steps as f64;
    let mut x = *x;
    for _ in 0..steps {
        let k1 = ode(&x, u);
        let k2 = ode(&(x + h / 2.0 * k1), u);
        let k3 = ode(&(x + h / 2.0 * k2), u);
        let k4 = ode(&(x + h * k3), u);
        x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    x
}

const NC: usize = 4 + 2 + 3 + 1;
type P = dyn Fn(&X3, &U2, &SVector<f64, 2>, &mut SVector<f64, NC>);

fn probe_point() -> (X3, U2, SVector<f64, 2>) {
    (
        X3::new(2.2, 0.1, 0.4),
        U2::new(0.8, -0.6),
        SVector::<f64, 2>::new(2.0, 2.6),
    )
}

#[test]
fn intermediate_rows_are_the_constraint_on_the_partial_rk4_step() {
    assert_eq!(<Probe as Problem<3, 2, 2, NC, 0>>::CONSTRAINT_KINDS, {
        use ConstraintKind::*;
        [
            State, Mixed, Mixed, Mixed, State, Mixed, State, Mixed, Mixed, Control,
        ]
    });
    let (x, u, p) = probe_point();
    let mut g = SVector::<f64, NC>::zeros();
    <Probe as Problem<3, 2, 2, NC, 0>>::constraints(&x, &u, &p, &mut g);
    let (a0, a1) = (p[0], p[1]);
    let dt = 0.5;
    // Steps of the partial map: max(1, ceil(3 j / M)).
    let at = |j: usize, m: usize| rk4(&x, &u, dt * j as f64 / m as f64, (3 * j).div_ceil(m));
    let disc = |y: &X3| (y[0] - 3.0).powi(2) + (y[1] - 0.3).powi(2);
    let mut want = vec![disc(&x)];
    want.extend((1..4).map(|j| disc(&at(j, 4))));
    want.push(x[0] - a0);
    want.push(at(1, 2)[0] - (a0 + 0.5 * (a1 - a0)));
    want.push(x[1]);
    want.extend((1..3).map(|j| at(j, 3)[1]));
    want.push(u[0]);
    for (r, w) in want.iter().enumerate() {
        assert!((g[r] - w).abs() < 1e-12, "row {r}: {} vs {w}", g[r]);
    }
    // The bounds: `tau` in a bound is the point's fraction too.
    let (mut lo, mut hi) = (SVector::<f64, NC>::zeros(), SVector::<f64, NC>::zeros());
    <Probe as Problem<3, 2, 2, NC, 0>>::constraint_bounds(&p, &mut lo, &mut hi);
    for r in 0..4 {
        assert_eq!((lo[r], hi[r]), (0.25, f64::INFINITY), "row {r}");
    }
    for (r, j) in (6..9).zip(0..3) {
        assert!((hi[r] - (a0 + j as f64 / 3.0)).abs() < 1e-15, "row {r}");
        assert_eq!(lo[r], f64::NEG_INFINITY);
    }
}

#[test]
fn intermediate_rows_keep_the_softness_of_their_constraint() {
    let soft = <Probe as Problem<3, 2, 2, NC, 0>>::SOFT;
    let mut want = [false; NC];
    want[4..9].fill(true);
    assert_eq!(soft, want);
    let (_, _, p) = probe_point();
    let (mut l1, mut l2) = (SVector::<f64, NC>::zeros(), SVector::<f64, NC>::zeros());
    <Probe as Problem<3, 2, 2, NC, 0>>::soft_weights(&p, &mut l1, &mut l2);
    for r in 4..6 {
        assert_eq!((l1[r], l2[r]), (5.0, 0.0), "row {r}");
    }
    for r in 6..9 {
        assert_eq!((l1[r], l2[r]), (0.0, 2.0), "row {r}");
    }
}

#[test]
fn intermediate_jacobians_match_finite_differences() {
    let (x, u, p) = probe_point();
    let f: &P = &|x, u, p, g| <Probe as Problem<3, 2, 2, NC, 0>>::constraints(x, u, p, g);
    let mut g = SVector::<f64, NC>::zeros();
    let mut cx = SMatrix::<f64, NC, 3>::zeros();
    let mut cu = SMatrix::<f64, NC, 2>::zeros();
    <Probe as Problem<3, 2, 2, NC, 0>>::constraints_jac(&x, &u, &p, &mut g, &mut cx, &mut cu);
    let e = 1e-6;
    let diff = |xp: X3, up: U2, xm: X3, um: U2| {
        let (mut gp, mut gm) = (SVector::<f64, NC>::zeros(), SVector::<f64, NC>::zeros());
        f(&xp, &up, &p, &mut gp);
        f(&xm, &um, &p, &mut gm);
        (gp - gm) / (2.0 * e)
    };
    for j in 0..3 {
        let mut d = X3::zeros();
        d[j] = e;
        let fd = diff(x + d, u, x - d, u);
        for r in 0..NC {
            assert!(
                (cx[(r, j)] - fd[r]).abs() < 1e-7,
                "dg{r}/dx{j}: {} vs {}",
                cx[(r, j)],
                fd[r]
            );
        }
    }
    for j in 0..2 {
        let mut d = U2::zeros();
        d[j] = e;
        let fd = diff(x, u + d, x, u - d);
        for r in 0..NC {
            assert!(
                (cu[(r, j)] - fd[r]).abs() < 1e-7,
                "dg{r}/du{j}: {} vs {}",
                cu[(r, j)],
                fd[r]
            );
        }
    }
    // The node rows of a state-only constraint do not depend on the control.
    assert_eq!(cu[(0, 0)], 0.0);
}

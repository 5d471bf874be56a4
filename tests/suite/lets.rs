//! `let` bindings: a model written with problem-level names, a family defined in a loop and
//! block-level names gives the same generated functions as the same model spelt out, to
//! 1e-12 on random points (values, Jacobians, cost gradients and Hessians, constraint rows).

use crate::oracle::{VALUE_TOL, assert_close, rng};
use ocp_runtime::Problem;
use ocp_runtime::nalgebra::{SMatrix, SVector};
use ocp_runtime::ocp;
use rand::Rng;

ocp! {
    /// A planar chain of two masses between an anchor and a driven end, with names.
    problem Named {
        const K = 2;
        const D = 1.5;
        const L = 0.2;
        states [px, py, vx, vy; K];
        states [ex, ey];
        controls [ux, uy];
        params [c];
        horizon 5;
        dt 0.1;
        // Spring `i` joins mass `i - 1` to mass `i`; spring 0 holds mass 0 to the anchor.
        let f0 = D * (1.0 - L / sqrt(sq(px[0]) + sq(py[0])));
        for i in 1..K {
            let dx[i] = px[i] - px[i - 1];
            let dy[i] = py[i] - py[i - 1];
            let f[i] = D * (1.0 - L / sqrt(sq(dx[i]) + sq(dy[i])));
        }
        let gx = ex - px[K - 1];
        let gy = ey - py[K - 1];
        let fe = D * (1.0 - L / hypot(gx, gy));
        let speed = sq(ux) + sq(uy);
        dynamics {
            for i in 0..K {
                dot(px[i]) = vx[i];
                dot(py[i]) = vy[i];
            }
            for i in 0..1 {
                let drag = c * hypot(vx[i], vy[i]);
                dot(vx[i]) = f[i + 1] * dx[i + 1] - f0 * px[i] - drag * vx[i];
                dot(vy[i]) = f[i + 1] * dy[i + 1] - f0 * py[i] - drag * vy[i] - 9.81;
            }
            dot(vx[K - 1]) = fe * gx - f[K - 1] * dx[K - 1];
            dot(vy[K - 1]) = fe * gy - f[K - 1] * dy[K - 1] - 9.81;
            dot(ex) = ux;
            dot(ey) = uy;
        }
        minimize {
            let e0 = sq(px[0]) + sq(py[0]);
            stage += e0 + sq(vx[0]) + sq(vy[0]);
            terminal += 10.0 * e0;
            for i in 1..K {
                let e = sq(dx[i]) + sq(dy[i]);
                stage += e + sq(vx[i]) + sq(vy[i]);
                terminal += 10.0 * e;
            }
            stage += c * speed + fe * sq(gx);
            terminal += sq(gx) + sq(gy);
        }
        subject_to {
            speed <= 1.0;
            f0 * c in -2.0..=2.0;
            for i in 1..K {
                f[i] * c in -2.0..=2.0;
            }
        }
        terminal_constraints {
            gx * gy <= 1.0;
        }
    }
}

ocp! {
    /// The same chain, every name spelt out.
    problem Spelt {
        const K = 2;
        const D = 1.5;
        const L = 0.2;
        states [px, py, vx, vy; K];
        states [ex, ey];
        controls [ux, uy];
        params [c];
        horizon 5;
        dt 0.1;
        dynamics {
            for i in 0..K {
                dot(px[i]) = vx[i];
                dot(py[i]) = vy[i];
            }
            dot(vx[0]) = D * (1.0 - L / sqrt(sq(px[1] - px[0]) + sq(py[1] - py[0]))) * (px[1] - px[0])
                - D * (1.0 - L / sqrt(sq(px[0]) + sq(py[0]))) * px[0]
                - c * hypot(vx[0], vy[0]) * vx[0];
            dot(vy[0]) = D * (1.0 - L / sqrt(sq(px[1] - px[0]) + sq(py[1] - py[0]))) * (py[1] - py[0])
                - D * (1.0 - L / sqrt(sq(px[0]) + sq(py[0]))) * py[0]
                - c * hypot(vx[0], vy[0]) * vy[0] - 9.81;
            dot(vx[1]) = D * (1.0 - L / hypot(ex - px[1], ey - py[1])) * (ex - px[1])
                - D * (1.0 - L / sqrt(sq(px[1] - px[0]) + sq(py[1] - py[0]))) * (px[1] - px[0]);
            dot(vy[1]) = D * (1.0 - L / hypot(ex - px[1], ey - py[1])) * (ey - py[1])
                - D * (1.0 - L / sqrt(sq(px[1] - px[0]) + sq(py[1] - py[0]))) * (py[1] - py[0]) - 9.81;
            dot(ex) = ux;
            dot(ey) = uy;
        }
        minimize {
            stage += sq(px[0]) + sq(py[0]) + sq(vx[0]) + sq(vy[0])
                + sq(px[1] - px[0]) + sq(py[1] - py[0]) + sq(vx[1]) + sq(vy[1])
                + c * (sq(ux) + sq(uy))
                + D * (1.0 - L / hypot(ex - px[1], ey - py[1])) * sq(ex - px[1]);
            terminal += 10.0 * (sq(px[0]) + sq(py[0])) + 10.0 * (sq(px[1] - px[0]) + sq(py[1] - py[0]))
                + sq(ex - px[1]) + sq(ey - py[1]);
        }
        subject_to {
            sq(ux) + sq(uy) <= 1.0;
            D * (1.0 - L / sqrt(sq(px[0]) + sq(py[0]))) * c in -2.0..=2.0;
            D * (1.0 - L / sqrt(sq(px[1] - px[0]) + sq(py[1] - py[0]))) * c in -2.0..=2.0;
        }
        terminal_constraints {
            (ex - px[1]) * (ey - py[1]) <= 1.0;
        }
    }
}

const NX: usize = 10;
type X = SVector<f64, NX>;
type U = SVector<f64, 2>;
type Pv = SVector<f64, 1>;

/// Every value and derivative the solver reads at one point, flattened.
fn everything<P: Problem<NX, 2, 1, 3, 1>>(x: &X, u: &U, p: &Pv) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = Vec::new();
    let mut put = |name: &str, v: &[f64]| {
        out.extend(
            v.iter()
                .enumerate()
                .map(|(i, &v)| (format!("{name}[{i}]"), v)),
        );
    };
    let (mut next, mut a, mut b) = (
        X::zeros(),
        SMatrix::<f64, NX, NX>::zeros(),
        SMatrix::<f64, NX, 2>::zeros(),
    );
    P::dynamics_sens(x, u, p, &mut next, &mut a, &mut b);
    put("F", next.as_slice());
    put("A", a.as_slice());
    put("B", b.as_slice());
    let (mut gx, mut gu) = (X::zeros(), U::zeros());
    let l = P::stage_cost_grad(x, u, p, &mut gx, &mut gu);
    put("l", &[l]);
    put("lx", gx.as_slice());
    put("lu", gu.as_slice());
    let (mut q, mut s, mut r) = (
        SMatrix::<f64, NX, NX>::zeros(),
        SMatrix::<f64, 2, NX>::zeros(),
        SMatrix::<f64, 2, 2>::zeros(),
    );
    P::stage_cost_hess(x, u, p, &mut q, &mut s, &mut r);
    put("Q", q.as_slice());
    put("S", s.as_slice());
    put("R", r.as_slice());
    let mut mx = X::zeros();
    let m = P::terminal_cost_grad(x, p, &mut mx);
    put("m", &[m]);
    put("mx", mx.as_slice());
    let mut qn = SMatrix::<f64, NX, NX>::zeros();
    P::terminal_cost_hess(x, p, &mut qn);
    put("QN", qn.as_slice());
    let (mut g, mut cx, mut cu) = (
        SVector::<f64, 3>::zeros(),
        SMatrix::<f64, 3, NX>::zeros(),
        SMatrix::<f64, 3, 2>::zeros(),
    );
    P::constraints_jac(x, u, p, &mut g, &mut cx, &mut cu);
    put("g", g.as_slice());
    put("Cx", cx.as_slice());
    put("Cu", cu.as_slice());
    let (mut lo, mut hi) = (SVector::<f64, 3>::zeros(), SVector::<f64, 3>::zeros());
    P::constraint_bounds(p, &mut lo, &mut hi);
    put("lo", lo.as_slice());
    put("hi", hi.as_slice());
    let (mut t, mut tx) = (SVector::<f64, 1>::zeros(), SMatrix::<f64, 1, NX>::zeros());
    P::terminal_constraints_jac(x, p, &mut t, &mut tx);
    put("gN", t.as_slice());
    put("CxN", tx.as_slice());
    out
}

#[test]
fn named_and_spelt_out_models_generate_the_same_functions() {
    assert_eq!(Named::NX, Spelt::NX);
    assert_eq!(
        <Named as Problem<NX, 2, 1, 3, 1>>::CONSTRAINT_KINDS,
        <Spelt as Problem<NX, 2, 1, 3, 1>>::CONSTRAINT_KINDS
    );
    let mut rng = rng(12);
    for k in 0..200 {
        let x: [f64; NX] = std::array::from_fn(|_| rng.gen_range(-1.0..1.0));
        let u: [f64; 2] = std::array::from_fn(|_| rng.gen_range(-1.0..1.0));
        let p = [rng.gen_range(0.1..1.0)];
        let ode = (Named::ode(&x, &u, &p), Spelt::ode(&x, &u, &p));
        for i in 0..NX {
            assert_close(
                &format!("point {k}: ode[{i}]"),
                ode.0[i],
                ode.1[i],
                VALUE_TOL,
            );
        }
        let (xs, us, ps) = (X::from(x), U::from(u), Pv::from(p));
        let named = everything::<Named>(&xs, &us, &ps);
        let spelt = everything::<Spelt>(&xs, &us, &ps);
        assert_eq!(named.len(), spelt.len());
        for ((label, a), (_, b)) in named.iter().zip(&spelt) {
            if a == b {
                continue; // infinite bounds included
            }
            assert_close(&format!("point {k}: {label}"), *a, *b, VALUE_TOL);
        }
    }
}

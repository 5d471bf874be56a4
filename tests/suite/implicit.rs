//! The implicit integrators, `gauss(stages = s)` and `radau(stages = s)`: their measured
//! orders on a model with a known solution, their exact Jacobians against finite differences
//! (with params, with several steps, with free final time), a stiff model that RK4 cannot take
//! at the step where Radau IIA solves the control problem, optima equal to CasADi + IPOPT's on
//! the same collocation NLP, and a step without a solution, reported as an error.

use crate::oracle::{self, FD_TOL, assert_close};
use ocp_runtime::{Error, HessianApprox, Problem, SolveStatus, SqpOptions, ocp};
use rand::Rng;

/// Declares `$name`: a cubic decay beside a harmonic oscillator, over one interval of 1 s
/// with the given integrator. With `u = 0` the solution is known:
/// `y(t) = y0 / sqrt(1 + 2 y0^2 t)`, `(r, s)` a rotation of `(r0, s0)` by `t`.
macro_rules! decay {
    ($name:ident, $($integrator:tt)*) => {
        ocp! {
            pub problem $name {
                states [y, r, s];
                controls [u];
                horizon 1;
                dt 1.0;
                integrator $($integrator)*;
                dynamics {
                    dot(y) = u - powi(y, 3);
                    dot(r) = s;
                    dot(s) = u - r;
                }
                minimize { stage += sq(u); }
            }
        }
    };
}

mod order {
    use super::*;

    decay!(G1a, gauss(stages = 1, steps = 16));
    decay!(G1b, gauss(stages = 1, steps = 32));
    decay!(G2a, gauss(stages = 2, steps = 8));
    decay!(G2b, gauss(stages = 2, steps = 16));
    decay!(G3a, gauss(stages = 3, steps = 8));
    decay!(G3b, gauss(stages = 3, steps = 16));
    decay!(R1a, radau(stages = 1, steps = 16));
    decay!(R1b, radau(stages = 1, steps = 32));
    decay!(R2a, radau(stages = 2, steps = 8));
    decay!(R2b, radau(stages = 2, steps = 16));
    decay!(R3a, radau(stages = 3, steps = 8));
    decay!(R3b, radau(stages = 3, steps = 16));

    const X0: [f64; 3] = [1.0, 1.0, 0.0];

    fn exact() -> [f64; 3] {
        let t = 1.0f64;
        let [y0, r0, s0] = X0;
        [
            y0 / (1.0 + 2.0 * y0 * y0 * t).sqrt(),
            r0 * t.cos() + s0 * t.sin(),
            s0 * t.cos() - r0 * t.sin(),
        ]
    }

    type Map = fn(&[f64; 3], &[f64; 1], &[f64; 0]) -> [f64; 3];

    /// `log2(e(h) / e(h/2))`, the error the max norm of the state at `t = 1`.
    fn order(coarse: Map, fine: Map) -> f64 {
        let want = exact();
        let err = |f: Map| {
            let x = f(&X0, &[0.0], &[]);
            (0..3).map(|i| (x[i] - want[i]).abs()).fold(0.0, f64::max)
        };
        let (a, b) = (err(coarse), err(fine));
        assert!(b > 1e-13, "the finer error {b:e} is at roundoff");
        (a / b).log2()
    }

    #[test]
    fn gauss_and_radau_have_orders_2s_and_2s_minus_1() {
        let cases: [(&str, Map, Map, f64); 6] = [
            (
                "gauss(stages = 1)",
                G1a::discrete_dynamics,
                G1b::discrete_dynamics,
                2.0,
            ),
            (
                "gauss(stages = 2)",
                G2a::discrete_dynamics,
                G2b::discrete_dynamics,
                4.0,
            ),
            (
                "gauss(stages = 3)",
                G3a::discrete_dynamics,
                G3b::discrete_dynamics,
                6.0,
            ),
            (
                "radau(stages = 1)",
                R1a::discrete_dynamics,
                R1b::discrete_dynamics,
                1.0,
            ),
            (
                "radau(stages = 2)",
                R2a::discrete_dynamics,
                R2b::discrete_dynamics,
                3.0,
            ),
            (
                "radau(stages = 3)",
                R3a::discrete_dynamics,
                R3b::discrete_dynamics,
                5.0,
            ),
        ];
        let measured = cases.map(|(label, coarse, fine, want)| {
            let p = order(coarse, fine);
            eprintln!("{label}: measured order {p:.3} (theory {want})");
            (label, p, want)
        });
        for (label, p, want) in measured {
            assert!(
                (p - want).abs() <= 0.3,
                "{label}: order {p}, expected {want}"
            );
        }
    }
}

mod jacobians {
    use super::*;

    ocp! {
        /// Van der Pol with its damping as a param, two Gauss steps per interval.
        pub problem VdpGauss {
            states [p, v];
            controls [f];
            params [mu];
            horizon 10;
            dt 0.5;
            integrator gauss(stages = 2, steps = 2);
            dynamics {
                dot(p) = v;
                dot(v) = mu * (1.0 - sq(p)) * v - p + f;
            }
            minimize { stage += sq(p) + sq(f); }
        }
    }

    ocp! {
        /// A pendulum on a cart with free final time: `T / N` is the step, `T` a state.
        pub problem CartRadau {
            states [x, th, w];
            controls [f];
            time free in 0.5..=10.0;
            horizon 10;
            integrator radau(stages = 3);
            dynamics {
                dot(x) = f;
                dot(th) = w;
                dot(w) = -9.81 * sin(th) - f * cos(th);
            }
            minimize { terminal += T; }
            subject_to { f in -2.0..=2.0; }
        }
    }

    ocp! {
        /// Implicit Euler, a global (a decay rate) and a state-independent row.
        pub problem DecayEuler {
            states [a, b];
            controls [c];
            globals [k];
            horizon 5;
            dt 0.4;
            integrator radau(stages = 1, steps = 3);
            dynamics {
                dot(a) = -k * a + b * c;
                dot(b) = -exp(a) * b;
            }
            minimize { stage += sq(a) + sq(c); }
            subject_to { k in 0.1..=5.0; }
        }
    }

    #[test]
    fn gauss_jacobians_match_finite_differences() {
        oracle::check_map_jacobians(
            "VdpGauss",
            VdpGauss::discrete_dynamics,
            VdpGauss::discrete_dynamics_jacobian,
            |rng| {
                (
                    [rng.gen_range(-2.0..2.0), rng.gen_range(-2.0..2.0)],
                    [rng.gen_range(-1.0..1.0)],
                    [rng.gen_range(0.0..2.0)],
                )
            },
            2500,
        );
    }

    #[test]
    fn radau_jacobians_match_finite_differences_with_free_final_time() {
        oracle::check_map_jacobians(
            "CartRadau",
            CartRadau::discrete_dynamics,
            CartRadau::discrete_dynamics_jacobian,
            |rng| {
                (
                    [
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-3.0..3.0),
                        rng.gen_range(-3.0..3.0),
                        rng.gen_range(0.5..5.0),
                    ],
                    [rng.gen_range(-2.0..2.0)],
                    [],
                )
            },
            2501,
        );
        // `T` is constant over the interval, and its column is nonzero.
        let (x, u) = ([0.1, 0.5, -0.2, 3.0], [0.5]);
        assert_eq!(CartRadau::discrete_dynamics(&x, &u, &[])[3], 3.0);
        let (a, _) = CartRadau::discrete_dynamics_jacobian(&x, &u, &[]);
        assert!(a[1][3].abs() > 1e-3, "d th+ / dT = {}", a[1][3]);
        type C = CartRadau;
        let pattern = <C as Problem<4, 1, 0, 2, 0>>::A_PATTERN;
        assert_eq!(pattern[3], [false, false, false, true], "T is its own");
        assert_eq!(
            pattern[0],
            [true, false, false, true],
            "x depends on f and T only"
        );
    }

    #[test]
    fn implicit_euler_jacobians_match_finite_differences_with_a_global() {
        oracle::check_map_jacobians(
            "DecayEuler",
            DecayEuler::discrete_dynamics,
            DecayEuler::discrete_dynamics_jacobian,
            |rng| {
                (
                    [
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(0.1..5.0),
                    ],
                    [rng.gen_range(-1.0..1.0)],
                    [],
                )
            },
            2502,
        );
    }
}

mod stiff {
    use super::*;

    /// `y` relaxes to `cos(z)` with the time constant 1 ms, a thousandth of the 1 s step; the
    /// control steers `z`. Declared twice: with Radau IIA and with RK4 at the same step.
    macro_rules! relaxation {
        ($name:ident, $($integrator:tt)*) => {
            ocp! {
                pub problem $name {
                    states [y, z];
                    controls [u];
                    horizon 20;
                    dt 1.0;
                    integrator $($integrator)*;
                    dynamics {
                        dot(y) = -1000.0 * (y - cos(z));
                        dot(z) = u;
                    }
                    minimize {
                        stage += sq(y - 0.5) + 0.1 * sq(u);
                        terminal += 10.0 * sq(y - 0.5);
                    }
                    // `cos` is monotone on the range: one minimum.
                    subject_to { u in -1.0..=1.0; z in 0.0..=3.0; }
                }
            }
        };
    }
    relaxation!(StiffRadau, radau(stages = 3));
    relaxation!(StiffRk4, rk4);

    #[test]
    fn rk4_diverges_at_the_step_radau_takes() {
        let (mut r, mut e) = ([0.0, 0.0], [0.0, 0.0]);
        for _ in 0..20 {
            r = StiffRadau::discrete_dynamics(&r, &[0.2], &[]);
            e = StiffRk4::discrete_dynamics(&e, &[0.2], &[]);
        }
        // Beyond 1e100 or not finite.
        assert!(
            e[0].abs().partial_cmp(&1e100) != Some(std::cmp::Ordering::Less),
            "RK4 at 1000 times its stable step: {e:?}"
        );
        // Radau IIA stays on the slow manifold `y = cos(z)`, `z = 0.2 t`.
        assert!((r[1] - 4.0).abs() < 1e-12, "{r:?}");
        assert!((r[0] - 4.0f64.cos()).abs() < 1e-3, "{r:?}");
    }

    #[test]
    fn radau_solves_the_stiff_problem_and_rk4_does_not() {
        let options = SqpOptions {
            tol: 1e-8,
            max_iter: 200,
            ..Default::default()
        };
        let mut s = StiffRadau::solver_with(options);
        s.set_initial_state(&[0.0, 0.2]).unwrap();
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
        eprintln!("stiff Radau IIA: {r:?}");
        // On the slow manifold after the first step (which damps the initial distance 1 by
        // Radau IIA's `R(-1000)`, 3e-3), and at `y = 0.5` at the end.
        for k in 1..=20 {
            let x = s.state(k);
            let tol = if k == 1 { 5e-3 } else { 2e-3 };
            assert!((x[0] - x[1].cos()).abs() < tol, "stage {k}: {x:?}");
        }
        assert!((s.state(20)[0] - 0.5).abs() < 0.05, "{:?}", s.state(20));

        // CasADi + IPOPT on the same collocation NLP (tools/irk_reference.py: every K_i a
        // variable, the collocation equations as constraints): objective 0.313395922762017,
        // u_0 = 0.747727612177.
        assert_close(
            "StiffRadau objective",
            r.objective,
            0.313395922762017,
            1e-10,
        );
        assert_close("StiffRadau u_0", s.control(0)[0], 0.747727612177, 1e-8);

        let mut s = StiffRk4::solver_with(options);
        s.set_initial_state(&[0.0, 0.2]).unwrap();
        let failed = match s.solve() {
            Ok(r) => {
                r.status != SolveStatus::Converged || r.objective.is_nan() || r.objective >= 1e6
            }
            Err(_) => true,
        };
        assert!(failed, "RK4 solved a problem it cannot integrate");
    }
}

mod reference {
    use super::*;

    ocp! {
        /// Van der Pol steered to rest under a lower bound on the speed, two Gauss steps per
        /// interval.
        pub problem VdpGaussOcp {
            states [p, v];
            controls [f];
            horizon 20;
            dt 0.25;
            integrator gauss(stages = 2, steps = 2);
            dynamics {
                dot(p) = v;
                dot(v) = (1.0 - sq(p)) * v - p + f;
            }
            minimize {
                stage += sq(p) + sq(v) + 0.1 * sq(f);
                terminal += 10.0 * (sq(p) + sq(v));
            }
            subject_to {
                f in -1.0..=1.0;
                v >= -0.6;
            }
        }
    }

    ocp! {
        /// The same problem with the exact Lagrangian Hessian.
        pub problem VdpGaussExact {
            states [p, v];
            controls [f];
            horizon 20;
            dt 0.25;
            integrator gauss(stages = 2, steps = 2);
            hessian exact;
            dynamics {
                dot(p) = v;
                dot(v) = (1.0 - sq(p)) * v - p + f;
            }
            minimize {
                stage += sq(p) + sq(v) + 0.1 * sq(f);
                terminal += 10.0 * (sq(p) + sq(v));
            }
            subject_to {
                f in -1.0..=1.0;
                v >= -0.6;
            }
        }
    }

    /// With the exact Hessian, by the SQP and by the interior point: IPOPT's optimum too.
    #[test]
    fn the_gauss_optimum_with_the_exact_hessian_is_ipopts() {
        let sqp = SqpOptions {
            tol: 1e-9,
            max_iter: 300,
            hessian: HessianApprox::Exact,
            ..Default::default()
        };
        let ip = SqpOptions {
            tol: 1e-10,
            ..SqpOptions::trajectory()
        };
        for options in [sqp, ip] {
            let mut s = VdpGaussExact::solver_with(options);
            s.set_initial_state(&[1.5, 0.0]).unwrap();
            let r = s.solve().unwrap();
            assert_eq!(r.status, SolveStatus::Converged, "{options:?}: {r:?}");
            eprintln!(
                "VdpGaussExact {:?}: {} iterations",
                options.algorithm, r.iterations
            );
            assert_close(
                "VdpGaussExact objective",
                r.objective,
                14.4123802293699,
                1e-10,
            );
        }
    }

    /// CasADi + IPOPT on the same collocation NLP (tools/irk_reference.py): objective
    /// 14.4123802293699, `u_0 = -1` (at its bound; IPOPT without bound relaxation).
    #[test]
    fn the_gauss_optimum_is_ipopts() {
        for options in [
            SqpOptions {
                tol: 1e-9,
                max_iter: 300,
                ..Default::default()
            },
            // The interior point, with the Hessian of the cost (an implicit step has no exact
            // Lagrangian Hessian).
            SqpOptions {
                hessian: HessianApprox::GaussNewton,
                tol: 1e-10,
                ..SqpOptions::trajectory()
            },
        ] {
            let mut s = VdpGaussOcp::solver_with(options);
            s.set_initial_state(&[1.5, 0.0]).unwrap();
            let r = s.solve().unwrap();
            assert_eq!(r.status, SolveStatus::Converged, "{options:?}: {r:?}");
            assert_close(
                "VdpGaussOcp objective",
                r.objective,
                14.4123802293699,
                1e-10,
            );
            assert_close("VdpGaussOcp u_0", s.control(0)[0], -1.0, 1e-7);
        }
    }
}

mod hessian {
    #![allow(non_snake_case)]
    use super::*;
    use ocp_runtime::nalgebra::{SMatrix, SVector};

    ocp! {
        /// Van der Pol with a param, a mixed row and two Gauss steps, with the exact Hessian.
        pub problem VdpExact {
            states [p, v];
            controls [f];
            params [mu];
            horizon 10;
            dt 0.5;
            integrator gauss(stages = 2, steps = 2);
            hessian exact;
            dynamics {
                dot(p) = v;
                dot(v) = mu * (1.0 - sq(p)) * v - p + f * cos(p);
            }
            minimize { stage += sq(p) + sq(f) * v; }
            subject_to { p * f <= 1.0; }
        }
    }

    ocp! {
        /// Three states with a global, Radau IIA, the exact Hessian.
        pub problem TankExact {
            states [h1, h2];
            controls [q];
            globals [c];
            horizon 8;
            dt 0.25;
            integrator radau(stages = 3, steps = 3);
            hessian exact;
            dynamics {
                dot(h1) = q - c * sqrt(1.0 + sq(h1));
                dot(h2) = c * sqrt(1.0 + sq(h1)) - exp(-h2) * q;
            }
            minimize { stage += sq(h2 - 1.0) + 0.1 * sq(q); }
            subject_to { c in 0.1..=2.0; }
        }
    }

    ocp! {
        /// A double integrator with drag moved in minimum time: `T / N` is the step.
        pub problem DragExact {
            states [p, v];
            controls [a];
            time free in 0.5..=10.0;
            horizon 10;
            integrator radau(stages = 2, steps = 2);
            hessian exact;
            dynamics {
                dot(p) = v;
                dot(v) = a - 0.3 * sq(v) * p;
            }
            minimize { terminal += T; }
            subject_to { a in -1.0..=1.0; }
            terminal_constraints { p == 1.0; v == 0.0; }
        }
    }

    ocp! {
        /// Rest to rest over a unit distance in minimum time with `|a| <= 1`: `T* = 2`, which
        /// Radau IIA with two stages integrates exactly (the states are quadratic in time).
        pub problem RestRadau {
            states [p, v];
            controls [a];
            time free in 0.5..=10.0;
            horizon 10;
            integrator radau(stages = 2);
            hessian exact;
            dynamics {
                dot(p) = v;
                dot(v) = a;
            }
            minimize { terminal += T; }
            subject_to { a in -1.0..=1.0; }
            terminal_constraints { p == 1.0; v == 0.0; }
        }
    }

    /// The gradient `(L_x, L_u)` of `l + lam' F + mu' g` from the generated first derivatives.
    fn gradient<
        P,
        const NX: usize,
        const NU: usize,
        const NP: usize,
        const NC: usize,
        const NT: usize,
    >(
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
        lam: &SVector<f64, NX>,
        mu: &SVector<f64, NC>,
    ) -> (SVector<f64, NX>, SVector<f64, NU>)
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let (mut next, mut A, mut B) = (SVector::zeros(), SMatrix::zeros(), SMatrix::zeros());
        P::dynamics_sens(x, u, p, &mut next, &mut A, &mut B);
        let (mut gx, mut gu) = (SVector::zeros(), SVector::zeros());
        P::stage_cost_grad(x, u, p, &mut gx, &mut gu);
        let (mut g, mut Cx, mut Cu) = (SVector::zeros(), SMatrix::zeros(), SMatrix::zeros());
        P::constraints_jac(x, u, p, &mut g, &mut Cx, &mut Cu);
        (
            gx + A.transpose() * lam + Cx.transpose() * mu,
            gu + B.transpose() * lam + Cu.transpose() * mu,
        )
    }

    /// `stage_lagrangian_hess` against central differences of the gradient.
    fn check<
        P,
        const NX: usize,
        const NU: usize,
        const NP: usize,
        const NC: usize,
        const NT: usize,
    >(
        label: &str,
        sample: impl Fn(&mut rand::rngs::StdRng) -> oracle::Point<NX, NU, NP>,
        seed: u64,
    ) where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        const { assert!(P::EXACT_HESSIAN) };
        let mut rng = oracle::rng(seed);
        for _ in 0..50 {
            let (x, u, p) = sample(&mut rng);
            let (x, u, p) = (SVector::from(x), SVector::from(u), SVector::from(p));
            let lam = SVector::<f64, NX>::from_fn(|_, _| rng.gen_range(-2.0..2.0));
            let mu = SVector::<f64, NC>::from_fn(|_, _| rng.gen_range(0.0..2.0));
            let (mut Q, mut S, mut R) = (SMatrix::zeros(), SMatrix::zeros(), SMatrix::zeros());
            P::stage_lagrangian_hess(&x, &u, &p, &lam, &mu, &mut Q, &mut S, &mut R);
            let step = |v: f64| 1e-5 * (1.0 + v.abs());
            for j in 0..NX {
                let (mut xp, mut xm) = (x, x);
                let e = step(x[j]);
                xp[j] += e;
                xm[j] -= e;
                let (gp, hp) = gradient::<P, NX, NU, NP, NC, NT>(&xp, &u, &p, &lam, &mu);
                let (gm, hm) = gradient::<P, NX, NU, NP, NC, NT>(&xm, &u, &p, &lam, &mu);
                for i in 0..NX {
                    let fd = (gp[i] - gm[i]) / (2.0 * e);
                    assert_close(&format!("{label} Q[{i}][{j}]"), Q[(i, j)], fd, FD_TOL);
                }
                for i in 0..NU {
                    let fd = (hp[i] - hm[i]) / (2.0 * e);
                    assert_close(&format!("{label} S[{i}][{j}]"), S[(i, j)], fd, FD_TOL);
                }
            }
            for j in 0..NU {
                let (mut up, mut um) = (u, u);
                let e = step(u[j]);
                up[j] += e;
                um[j] -= e;
                let (_, hp) = gradient::<P, NX, NU, NP, NC, NT>(&x, &up, &p, &lam, &mu);
                let (_, hm) = gradient::<P, NX, NU, NP, NC, NT>(&x, &um, &p, &lam, &mu);
                for i in 0..NU {
                    let fd = (hp[i] - hm[i]) / (2.0 * e);
                    assert_close(&format!("{label} R[{i}][{j}]"), R[(i, j)], fd, FD_TOL);
                }
            }
        }
    }

    #[test]
    fn gauss_lagrangian_hessian_matches_finite_differences() {
        check::<VdpExact, 2, 1, 1, 1, 0>(
            "VdpExact",
            |rng| {
                (
                    [rng.gen_range(-2.0..2.0), rng.gen_range(-2.0..2.0)],
                    [rng.gen_range(-1.0..1.0)],
                    [rng.gen_range(0.0..2.0)],
                )
            },
            2600,
        );
    }

    #[test]
    fn radau_lagrangian_hessian_matches_finite_differences_with_a_global() {
        check::<TankExact, 3, 1, 0, 1, 0>(
            "TankExact",
            |rng| {
                (
                    [
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..2.0),
                        rng.gen_range(0.1..2.0),
                    ],
                    [rng.gen_range(-1.0..1.0)],
                    [],
                )
            },
            2601,
        );
    }
    #[test]
    fn radau_lagrangian_hessian_matches_finite_differences_with_free_final_time() {
        check::<DragExact, 3, 1, 0, 2, 2>(
            "DragExact",
            |rng| {
                (
                    [
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(0.5..5.0),
                    ],
                    [rng.gen_range(-1.0..1.0)],
                    [],
                )
            },
            2602,
        );
    }

    /// The interior point with the exact Hessian through the Radau steps of free length.
    #[test]
    fn minimum_time_through_radau_steps_is_the_bang_bang_time() {
        let mut s = RestRadau::solver_with(SqpOptions::trajectory());
        s.set_initial_state(&[0.0, 0.0, 3.0]).unwrap();
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
        let t = s.final_time();
        assert_close("RestRadau T", t, 2.0, 1e-7);
    }
}

mod failure {
    use super::*;

    ocp! {
        /// `dot(x) = 1 + x^2` blows up at `t = pi/2`: implicit Euler over 10 s has no real
        /// solution (`10 k^2 - k + 1 = 0` at `x = 0`).
        pub problem BlowUp {
            states [x];
            controls [u];
            horizon 3;
            dt 10.0;
            integrator radau(stages = 1);
            dynamics { dot(x) = 1.0 + sq(x) + u; }
            minimize { stage += sq(u); }
        }
    }

    #[test]
    fn a_step_without_solution_is_an_error_not_a_nan() {
        type B = BlowUp;
        let f = <B as Problem<1, 1, 0, 0, 0>>::dynamics_failure(
            &[0.0].into(),
            &[0.0].into(),
            &[].into(),
        );
        let f = f.expect("the step fails");
        assert_eq!(f.step, 0);
        let mut s = BlowUp::solver();
        s.set_initial_state(&[0.0]).unwrap();
        match s.solve() {
            Err(e @ Error::IntegratorFailed { stage: 0, .. }) => {
                let msg = e.to_string();
                assert!(msg.contains("steps = M"), "{msg}");
            }
            other => panic!("expected IntegratorFailed at stage 0, got {other:?}"),
        }
        match BlowUp::try_discrete_dynamics(&[0.0], &[0.0], &[]) {
            Err(Error::IntegratorFailed {
                stage: 0, step: 0, ..
            }) => {}
            other => panic!("expected IntegratorFailed, got {other:?}"),
        }
        assert!(BlowUp::discrete_dynamics(&[0.0], &[0.0], &[])[0].is_nan());
        let next = BlowUp::try_discrete_dynamics(&[0.0], &[-1.0], &[]).expect("a step");
        assert_eq!(next, BlowUp::discrete_dynamics(&[0.0], &[-1.0], &[]));
        // A step that has a solution is not a failure.
        let ok = <B as Problem<1, 1, 0, 0, 0>>::dynamics_failure(
            &[0.0].into(),
            &[-1.0].into(),
            &[].into(),
        );
        assert_eq!(ok, None);
    }
}

//! The trajectory-optimisation language: discrete maps, free final time, globals and initial
//! constraints. Each model's generated functions against hand-written ones and finite
//! differences, its declared structure, and its optimum: two minimum-time problems of the
//! textbooks at their published optimal times, a problem with a global and one with a partly
//! free initial state against CasADi + IPOPT on the same discrete problem.

use crate::oracle::{self, VALUE_TOL, assert_close};
use ocp_runtime::{ConstraintKind, Problem, SimpleBound, SolveStatus, SqpOptions, ocp};
use rand::Rng;
use std::f64::consts::PI;

/// One RK4 step of `f` over `h`.
fn rk4<const NX: usize>(f: impl Fn(&[f64; NX]) -> [f64; NX], x: &[f64; NX], h: f64) -> [f64; NX] {
    let add = |x: &[f64; NX], k: &[f64; NX], a: f64| -> [f64; NX] {
        std::array::from_fn(|i| x[i] + a * k[i])
    };
    let k1 = f(x);
    let k2 = f(&add(x, &k1, h / 2.0));
    let k3 = f(&add(x, &k2, h / 2.0));
    let k4 = f(&add(x, &k3, h));
    std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

mod discrete {
    use super::*;

    ocp! {
        /// A pendulum given as its explicit Euler map, with a param and a path row.
        pub problem PendulumMap {
            const PI = 3.141592653589793;
            states [th, w];
            controls [tau];
            params [len];
            horizon 30;
            hessian exact;
            dynamics discrete {
                next(th) = th + 0.05 * w;
                next(w) = w + 0.05 * (-9.81 / len * sin(th) + tau);
            }
            minimize {
                stage += sq(th - PI) + 0.1 * sq(w) + 0.01 * sq(tau);
                terminal += 10.0 * sq(th - PI);
            }
            subject_to {
                tau in -5.0..=5.0;
                w * cos(th) <= 4.0;
            }
        }
    }

    fn sample(rng: &mut rand::rngs::StdRng) -> oracle::Point<2, 1, 1> {
        (
            [rng.gen_range(-PI..PI), rng.gen_range(-3.0..3.0)],
            [rng.gen_range(-5.0..5.0)],
            [rng.gen_range(0.5..2.0)],
        )
    }

    #[test]
    fn the_map_is_the_declared_one() {
        let mut rng = oracle::rng(900);
        for _ in 0..oracle::POINTS {
            let (x, u, p) = sample(&mut rng);
            let next = PendulumMap::discrete_dynamics(&x, &u, &p);
            let want = [
                x[0] + 0.05 * x[1],
                x[1] + 0.05 * (-9.81 / p[0] * x[0].sin() + u[0]),
            ];
            for i in 0..2 {
                assert_close(&format!("next[{i}]"), next[i], want[i], VALUE_TOL);
            }
        }
        const { assert!(<PendulumMap as Problem<2, 1, 1, 2, 0>>::DISCRETE) };
        assert_eq!(PendulumMap::DT, 1.0, "a map without `dt` counts steps");
    }

    #[test]
    fn map_jacobians_match_finite_differences() {
        oracle::check_map_jacobians(
            "PendulumMap",
            PendulumMap::discrete_dynamics,
            PendulumMap::discrete_dynamics_jacobian,
            sample,
            901,
        );
    }

    #[test]
    fn costs_and_rows_match_finite_differences() {
        oracle::check_stage_cost_derivatives::<PendulumMap, 2, 1, 1, 2, 0>(
            "PendulumMap",
            sample,
            902,
        );
        oracle::check_constraint_derivatives::<PendulumMap, 2, 1, 1, 2, 0>(
            "PendulumMap",
            sample,
            903,
        );
    }

    /// The interior point and the SQP solve the map to the same optimum.
    #[test]
    fn the_two_methods_agree_on_a_map() {
        let solve = |options: SqpOptions| {
            let mut s = PendulumMap::solver_with(options);
            s.set_params(&[1.0]).unwrap();
            s.set_initial_state(&[0.0, 0.0]).unwrap();
            let r = s.solve().unwrap();
            assert_eq!(r.status, SolveStatus::Converged, "{options:?}: {r:?}");
            (r.objective, s.control(0)[0])
        };
        let (fi, ui) = solve(SqpOptions::trajectory());
        let (fs, us) = solve(SqpOptions {
            tol: 1e-9,
            max_iter: 500,
            ..Default::default()
        });
        assert!((fi - fs).abs() <= 1e-6 * fs.abs(), "{fi} vs {fs}");
        assert!((ui - us).abs() <= 1e-4, "{ui} vs {us}");
    }
}

mod free_time {
    use super::*;

    ocp! {
        /// Rest to rest in minimum time with a bounded force.
        pub problem RestToRest {
            states [p, v];
            controls [a];
            time free in 0.1..=10.0;
            horizon 20;
            hessian exact;
            dynamics {
                dot(p) = v;
                dot(v) = a;
            }
            minimize {
                terminal += T;
            }
            subject_to {
                a in -1.0..=1.0;
            }
            terminal_constraints {
                p == 1.0;
                v == 0.0;
            }
        }
    }

    ocp! {
        /// The brachistochrone from (0, 0) to (pi, -2) under unit gravity.
        pub problem Brachistochrone {
            states [x, y, v];
            controls [th];
            time free in 0.1..=10.0;
            horizon 40;
            hessian exact;
            dynamics {
                dot(x) = v * sin(th);
                dot(y) = -v * cos(th);
                dot(v) = cos(th);
            }
            minimize {
                terminal += T;
            }
            subject_to {
                th in 0.0..=3.1;
            }
            terminal_constraints {
                x == 3.141592653589793;
                y == -2.0;
            }
        }
    }

    fn sample(rng: &mut rand::rngs::StdRng) -> oracle::Point<4, 1, 0> {
        (
            [
                rng.gen_range(-2.0..2.0),
                rng.gen_range(-2.0..2.0),
                rng.gen_range(0.0..3.0),
                rng.gen_range(0.5..5.0),
            ],
            [rng.gen_range(0.0..3.0)],
            [],
        )
    }

    /// `T` is the last state, constant over an interval, and the step is `T / N`.
    #[test]
    fn the_step_is_t_over_n() {
        let mut rng = oracle::rng(910);
        for _ in 0..oracle::POINTS {
            let (x, u, p) = sample(&mut rng);
            let f = |z: &[f64; 4]| [z[2] * u[0].sin(), -z[2] * u[0].cos(), u[0].cos(), 0.0];
            let want = rk4(f, &x, x[3] / 40.0);
            let got = Brachistochrone::discrete_dynamics(&x, &u, &p);
            for i in 0..4 {
                assert_close(&format!("next[{i}]"), got[i], want[i], 1e-13);
            }
            assert_eq!(got[3], x[3], "T is constant over the horizon");
        }
        type B = Brachistochrone;
        assert_eq!(<B as Problem<4, 1, 0, 2, 2>>::TIME, Some(3));
        assert_eq!(
            <B as Problem<4, 1, 0, 2, 2>>::FREE_INITIAL,
            [false, false, false, true]
        );
        assert_eq!(
            <B as Problem<4, 1, 0, 2, 2>>::SIMPLE_BOUNDS,
            [SimpleBound::Control(0), SimpleBound::State(3)],
        );
        assert_eq!(
            <B as Problem<4, 1, 0, 2, 2>>::CONSTRAINT_TEXT,
            ["th in 0.0..=3.1", "T in 0.1..=10.0"],
        );
        // The first guess of T is the middle of its bounds.
        assert_eq!(B::DT, 5.05 / 40.0);
    }

    #[test]
    fn map_jacobians_match_finite_differences_in_t_too() {
        oracle::check_map_jacobians(
            "Brachistochrone",
            Brachistochrone::discrete_dynamics,
            Brachistochrone::discrete_dynamics_jacobian,
            sample,
            911,
        );
    }

    /// Bang-bang at T* = 2: exact on an even grid (RK4 integrates a piecewise constant force
    /// exactly), so to the solver's tolerance.
    #[test]
    fn rest_to_rest_takes_the_published_minimum_time() {
        let mut s = RestToRest::solver_with(SqpOptions::trajectory());
        s.set_initial_state(&[0.0, 0.0, 1.0]).unwrap();
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
        assert!(
            (s.final_time() - 2.0).abs() < 1e-6,
            "T = {}",
            s.final_time()
        );
        assert!(r.violation <= 1e-8);
    }

    /// The cycloid of radius 1 takes T* = pi; on 40 RK4 intervals with the angle held per
    /// interval the discrete optimum is 3.1417946 (CasADi + IPOPT on the same discrete
    /// problem: 3.1417946), within 3e-4 of pi.
    #[test]
    fn the_brachistochrone_takes_the_cycloids_time() {
        let mut s = Brachistochrone::solver_with(SqpOptions::trajectory());
        s.set_initial_state(&[0.0, 0.0, 0.0, 3.0]).unwrap();
        for k in 0..40 {
            s.set_control_guess(k, &[1.5]).unwrap();
        }
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
        let t = s.final_time();
        assert!((t - 3.1417946).abs() < 1e-6, "T = {t}");
        assert!((t - PI).abs() < 3e-4);
    }
}

mod globals {
    use super::*;

    ocp! {
        /// The stiffness of a spring chosen with the force that brings the mass to rest.
        pub problem Spring {
            states [p, v];
            controls [f];
            globals [k];
            horizon 40;
            dt 0.05;
            hessian exact;
            dynamics {
                dot(p) = v;
                dot(v) = -k * p + f;
            }
            minimize {
                stage += 0.05 * sq(f);
                terminal += 0.01 * k;
            }
            subject_to {
                k in 0.0..=10.0;
            }
            terminal_constraints {
                p == 0.0;
                v == 0.0;
            }
        }
    }

    fn sample(rng: &mut rand::rngs::StdRng) -> oracle::Point<3, 1, 0> {
        (
            [
                rng.gen_range(-2.0..2.0),
                rng.gen_range(-2.0..2.0),
                rng.gen_range(0.0..10.0),
            ],
            [rng.gen_range(-3.0..3.0)],
            [],
        )
    }

    #[test]
    fn a_global_is_a_constant_state() {
        let mut rng = oracle::rng(920);
        for _ in 0..oracle::POINTS {
            let (x, u, p) = sample(&mut rng);
            let f = |z: &[f64; 3]| [z[1], -z[2] * z[0] + u[0], 0.0];
            let want = rk4(f, &x, 0.05);
            let got = Spring::discrete_dynamics(&x, &u, &p);
            for i in 0..3 {
                assert_close(&format!("next[{i}]"), got[i], want[i], 1e-13);
            }
        }
        oracle::check_map_jacobians(
            "Spring",
            Spring::discrete_dynamics,
            Spring::discrete_dynamics_jacobian,
            sample,
            921,
        );
        type S = Spring;
        assert_eq!(<S as Problem<3, 1, 0, 1, 2>>::GLOBALS, &[2]);
        assert_eq!(
            <S as Problem<3, 1, 0, 1, 2>>::FREE_INITIAL,
            [false, false, true]
        );
        assert_eq!(<S as Problem<3, 1, 0, 1, 2>>::TIME, None);
    }

    /// CasADi + IPOPT on the same discrete problem (x_0 = (1, 0), k free in [0, 10]):
    /// objective 1.0126970449734, k = 0.82907645.
    #[test]
    fn the_global_is_solved_for() {
        let mut s = Spring::solver_with(SqpOptions::trajectory());
        s.set_initial_state(&[1.0, 0.0, 1.0]).unwrap();
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
        assert!(
            (r.objective - 1.0126970449734).abs() < 1e-8,
            "{}",
            r.objective
        );
        assert!(
            (s.global(0) - 0.82907645).abs() < 1e-6,
            "k = {}",
            s.global(0)
        );
        assert_eq!(s.try_global(1), None);
        for k in 0..=40 {
            assert_eq!(s.state(k)[2], s.global(0), "one value over the horizon");
        }
    }
}

mod initial {
    use super::*;

    ocp! {
        /// Reach p = 1 at rest from p = 0 with a bounded initial speed of one's choosing.
        pub problem Launch {
            states [p, v];
            controls [a];
            horizon 20;
            dt 0.1;
            hessian exact;
            dynamics {
                dot(p) = v;
                dot(v) = a;
            }
            minimize {
                stage += 0.05 * sq(a) + 0.1 * sq(v);
            }
            initial_constraints {
                p == 0.0;
                v in -1.0..=1.0;
            }
            terminal_constraints {
                p == 1.0;
                v == 0.0;
            }
        }
    }

    #[test]
    fn initial_rows_hold_at_the_start_only() {
        type L = Launch;
        assert_eq!(
            <L as Problem<2, 1, 0, 2, 2>>::CONSTRAINT_KINDS,
            [ConstraintKind::Initial, ConstraintKind::Initial],
        );
        assert!(
            ConstraintKind::Initial.holds_at(0, 20) && !ConstraintKind::Initial.holds_at(1, 20)
        );
        assert_eq!(<L as Problem<2, 1, 0, 2, 2>>::FREE_INITIAL, [true, true]);
        let mut g = ocp_runtime::nalgebra::SVector::<f64, 2>::zeros();
        let x = [0.3, -0.7].into();
        <L as Problem<2, 1, 0, 2, 2>>::constraints(&x, &[0.5].into(), &[].into(), &mut g);
        assert_eq!(g.as_slice(), &[0.3, -0.7]);
    }

    /// CasADi + IPOPT on the same discrete problem: objective 0.79381302158633, v_0 =
    /// 0.65425825.
    #[test]
    fn the_free_initial_speed_is_solved_for() {
        // No measured state: every component of x_0 is a variable.
        let mut s = Launch::solver_with(SqpOptions::trajectory());
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
        assert!(
            (r.objective - 0.79381302158633).abs() < 1e-8,
            "{}",
            r.objective
        );
        assert!(s.state(0)[0].abs() < 1e-9);
        assert!(
            (s.state(0)[1] - 0.65425825).abs() < 1e-6,
            "v0 = {}",
            s.state(0)[1]
        );
    }
}

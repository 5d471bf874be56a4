//! Nonuniform time grids: `dt [..];` and `dt geometric(first, ratio);` (fixed at compile time)
//! and `dt h;` (a param per stage). Each stage's map equals the uniform problem's at that
//! step, the stage costs are weighted by `dt_k / dt_0`, the derivatives of every stage equal
//! finite differences, the two forms give one optimum, and `shift()` reads the trajectory at
//! the shifted times.

use crate::oracle::{self, FD_TOL, assert_close};
use ocp_runtime::nalgebra::{SMatrix, SVector};
use ocp_runtime::{Algorithm, HessianApprox, Mpc, Problem, SolveStatus, SqpOptions, ocp};
use rand::Rng;

/// Declares `$name`: a pendulum-like cart on the given grid and integrator.
macro_rules! cart {
    ($name:ident, [$($dt:tt)*], $($integrator:tt)*) => {
        ocp! {
            pub problem $name {
                states [p, v];
                controls [a];
                horizon 4;
                dt $($dt)*;
                integrator $($integrator)*;
                dynamics {
                    dot(p) = v;
                    dot(v) = a - sin(p) - 0.3 * v * sq(v);
                }
                minimize {
                    stage += sq(p - 1.0) + 0.1 * sq(a);
                    stage += lsq(0.5 * (v - 0.2));
                    terminal += 10.0 * sq(p - 1.0) + sq(v);
                }
                subject_to { a in -2.0..=2.0; }
            }
        }
    };
}

const GRID: [f64; 4] = [0.1, 0.2, 0.3, 0.4];

cart!(OnGrid, [[0.1, 0.2, 0.3, 0.4]], rk4(steps = 2));
cart!(Step1, [0.1], rk4(steps = 2));
cart!(Step2, [0.2], rk4(steps = 2));
cart!(Step3, [0.3], rk4(steps = 2));
cart!(Step4, [0.4], rk4(steps = 2));
cart!(RadauGrid, [[0.1, 0.2, 0.3, 0.4]], radau(stages = 2));
cart!(Radau1, [0.1], radau(stages = 2));
cart!(Radau4, [0.4], radau(stages = 2));
cart!(Geometric, [geometric(0.05, 1.5)], euler);
cart!(Flat, [[0.2, 0.2, 0.2, 0.2]], rk4);
cart!(Uniform, [0.2], rk4);

type P = OnGrid;
type Dims = (SVector<f64, 2>, SVector<f64, 1>, SVector<f64, 0>);

fn point(rng: &mut impl Rng) -> Dims {
    (
        SVector::from_fn(|_, _| rng.gen_range(-1.5..1.5)),
        SVector::from_fn(|_, _| rng.gen_range(-1.5..1.5)),
        SVector::zeros(),
    )
}

#[test]
fn each_interval_is_the_uniform_problems_step() {
    assert_eq!(<P as Problem<2, 1, 0, 1, 0>>::GRID, GRID);
    assert_eq!(P::DT, 0.1);
    let mut rng = oracle::rng(31);
    for _ in 0..50 {
        let (x, u, p) = point(&mut rng);
        let uniform = [
            Step1::discrete_dynamics(&x.into(), &u.into(), &[]),
            Step2::discrete_dynamics(&x.into(), &u.into(), &[]),
            Step3::discrete_dynamics(&x.into(), &u.into(), &[]),
            Step4::discrete_dynamics(&x.into(), &u.into(), &[]),
        ];
        for (k, want) in uniform.iter().enumerate() {
            let got = <P as Problem<2, 1, 0, 1, 0>>::dynamics_at(k, &x, &u, &p);
            for i in 0..2 {
                assert_close(&format!("F_{k}[{i}]"), got[i], want[i], 1e-14);
            }
        }
        // The plain forms are interval 0's.
        let plain = <P as Problem<2, 1, 0, 1, 0>>::dynamics(&x, &u, &p);
        assert_eq!(
            plain,
            <P as Problem<2, 1, 0, 1, 0>>::dynamics_at(0, &x, &u, &p)
        );
        assert_eq!(P::discrete_dynamics(&x.into(), &u.into(), &[]), uniform[0]);
        // Radau IIA on the grid: the same steps as the uniform problems'.
        let r0 = <RadauGrid as Problem<2, 1, 0, 1, 0>>::dynamics_at(0, &x, &u, &p);
        let r3 = <RadauGrid as Problem<2, 1, 0, 1, 0>>::dynamics_at(3, &x, &u, &p);
        let w0 = Radau1::discrete_dynamics(&x.into(), &u.into(), &[]);
        let w3 = Radau4::discrete_dynamics(&x.into(), &u.into(), &[]);
        for i in 0..2 {
            assert_close("radau F_0", r0[i], w0[i], 1e-12);
            assert_close("radau F_3", r3[i], w3[i], 1e-12);
        }
    }
}

#[test]
fn the_stage_costs_are_weighted_by_the_interval() {
    let mut rng = oracle::rng(32);
    for _ in 0..50 {
        let (x, u, p) = point(&mut rng);
        let base = <Step1 as Problem<2, 1, 0, 1, 0>>::stage_cost(&x, &u, &p);
        for (k, dt) in GRID.iter().enumerate() {
            let l = <P as Problem<2, 1, 0, 1, 0>>::stage_cost_at(k, &x, &u, &p);
            assert_close(&format!("l_{k}"), l, dt / 0.1 * base, 1e-13);
        }
        // The terminal cost is not weighted.
        assert_eq!(
            <P as Problem<2, 1, 0, 1, 0>>::terminal_cost(&x, &p),
            <Step1 as Problem<2, 1, 0, 1, 0>>::terminal_cost(&x, &p)
        );
    }
}

#[test]
fn a_geometric_grid_and_a_flat_list() {
    let g = <Geometric as Problem<2, 1, 0, 1, 0>>::GRID;
    let want = [0.05, 0.075, 0.1125, 0.16875];
    for k in 0..4 {
        assert_close("geometric", g[k], want[k], 1e-15);
    }
    // Equal entries are a uniform grid: no weights, the same map as `dt 0.2;`.
    assert!(<Flat as Problem<2, 1, 0, 1, 0>>::GRID.is_empty());
    let (x, u) = ([0.3, -0.2], [0.7]);
    assert_eq!(
        Flat::discrete_dynamics(&x, &u, &[]),
        Uniform::discrete_dynamics(&x, &u, &[])
    );
}

/// Finite differences of `f` at `z` (a function of the stacked `(x, u)`).
fn fd_jacobian<const M: usize>(f: impl Fn(&[f64; 3]) -> [f64; M], z: [f64; 3]) -> [[f64; 3]; M] {
    let mut jac = [[0.0; 3]; M];
    for j in 0..3 {
        let h = 1e-6 * (1.0 + z[j].abs());
        let (mut a, mut b) = (z, z);
        a[j] += h;
        b[j] -= h;
        let (fa, fb) = (f(&a), f(&b));
        for i in 0..M {
            jac[i][j] = (fa[i] - fb[i]) / (2.0 * h);
        }
    }
    jac
}

fn split(z: &[f64; 3]) -> (SVector<f64, 2>, SVector<f64, 1>) {
    (SVector::from([z[0], z[1]]), SVector::from([z[2]]))
}

/// The sensitivities, cost gradients and Hessians of every stage against finite differences.
fn check_stages<Q: Problem<2, 1, 0, 1, 0>>(seed: u64) {
    let mut rng = oracle::rng(seed);
    let p = SVector::<f64, 0>::zeros();
    for _ in 0..20 {
        let z: [f64; 3] = std::array::from_fn(|_| rng.gen_range(-1.2..1.2));
        let (x, u) = split(&z);
        for k in 0..4 {
            let (mut next, mut a, mut b) = (SVector::zeros(), SMatrix::zeros(), SMatrix::zeros());
            Q::dynamics_sens_at(k, &x, &u, &p, &mut next, &mut a, &mut b);
            assert_eq!(next, Q::dynamics_at(k, &x, &u, &p));
            let jac = fd_jacobian(
                |z| {
                    let (x, u) = split(z);
                    Q::dynamics_at(k, &x, &u, &p).into()
                },
                z,
            );
            for i in 0..2 {
                for j in 0..2 {
                    assert_close("A", a[(i, j)], jac[i][j], FD_TOL);
                }
                assert_close("B", b[(i, 0)], jac[i][2], FD_TOL);
            }
            let (mut gx, mut gu) = (SVector::zeros(), SVector::zeros());
            let l = Q::stage_cost_grad_at(k, &x, &u, &p, &mut gx, &mut gu);
            assert_eq!(l, Q::stage_cost_at(k, &x, &u, &p));
            let grad = fd_jacobian(
                |z| {
                    let (x, u) = split(z);
                    [Q::stage_cost_at(k, &x, &u, &p)]
                },
                z,
            );
            assert_close("l_x", gx[0], grad[0][0], FD_TOL);
            assert_close("l_v", gx[1], grad[0][1], FD_TOL);
            assert_close("l_u", gu[0], grad[0][2], FD_TOL);
            // The Lagrangian Hessian with random multipliers against differences of its
            // gradient (`l + lam' F + mu' g`, the dynamics' part from `dynamics_sens_at`).
            let lam = SVector::<f64, 2>::from_fn(|_, _| rng.gen_range(-1.0..1.0));
            let mu = SVector::<f64, 1>::from_fn(|_, _| rng.gen_range(-1.0..1.0));
            let (mut hq, mut hs, mut hr) = (SMatrix::zeros(), SMatrix::zeros(), SMatrix::zeros());
            Q::stage_lagrangian_hess_at(k, &x, &u, &p, &lam, &mu, &mut hq, &mut hs, &mut hr);
            let gradient = |z: &[f64; 3]| -> [f64; 3] {
                let (x, u) = split(z);
                let (mut gx, mut gu) = (SVector::zeros(), SVector::zeros());
                Q::stage_cost_grad_at(k, &x, &u, &p, &mut gx, &mut gu);
                let (mut n, mut a, mut b) = (SVector::zeros(), SMatrix::zeros(), SMatrix::zeros());
                Q::dynamics_sens_at(k, &x, &u, &p, &mut n, &mut a, &mut b);
                let gx = gx + a.transpose() * lam;
                let gu = gu + b.transpose() * lam;
                [gx[0], gx[1], gu[0]]
            };
            let h = fd_jacobian(gradient, z);
            if Q::EXACT_HESSIAN {
                for i in 0..2 {
                    for j in 0..2 {
                        assert_close("L_xx", hq[(i, j)], h[i][j], 1e-5);
                    }
                    assert_close("L_ux", hs[(0, i)], h[2][i], 1e-5);
                }
                assert_close("L_uu", hr[(0, 0)], h[2][2], 1e-5);
            } else {
                // Gauss-Newton: the weighted cost Hessian of stage k.
                let (mut cq, mut cs, mut cr) =
                    (SMatrix::zeros(), SMatrix::zeros(), SMatrix::zeros());
                Q::stage_cost_hess_at(k, &x, &u, &p, &mut cq, &mut cs, &mut cr);
                assert_eq!((hq, hs, hr), (cq, cs, cr));
                let w = GRID[k] / GRID[0];
                assert_close("R", cr[(0, 0)], w * 0.2, 1e-14);
            }
        }
    }
}

ocp! {
    /// [`OnGrid`] with the exact Hessian.
    pub problem ExactGrid {
        states [p, v];
        controls [a];
        horizon 4;
        dt [0.1, 0.2, 0.3, 0.4];
        integrator rk4(steps = 2);
        hessian exact;
        dynamics {
            dot(p) = v;
            dot(v) = a - sin(p) - 0.3 * v * sq(v);
        }
        minimize {
            stage += sq(p - 1.0) + 0.1 * sq(a) + cos(v) * a;
            terminal += 10.0 * sq(p - 1.0) + sq(v);
        }
        subject_to { a in -2.0..=2.0; }
    }
}

#[test]
fn every_stages_derivatives_equal_finite_differences() {
    check_stages::<OnGrid>(33);
    check_stages::<ExactGrid>(34);
    check_stages::<RadauGrid>(35);
}

ocp! {
    /// [`OnGrid`] with its interval a param, the cost weighted by hand as the grid does.
    pub problem ParamGrid {
        states [p, v];
        controls [a];
        params [h];
        horizon 4;
        dt h;
        integrator rk4(steps = 2);
        dynamics {
            dot(p) = v;
            dot(v) = a - sin(p) - 0.3 * v * sq(v);
        }
        minimize {
            stage += (h / 0.1) * (sq(p - 1.0) + 0.1 * sq(a) + 0.5 * sq(0.5 * (v - 0.2)));
            terminal += 10.0 * sq(p - 1.0) + sq(v);
        }
        subject_to { a in -2.0..=2.0; }
    }
}

#[test]
fn a_fixed_grid_and_a_param_grid_have_one_optimum() {
    let options = SqpOptions {
        tol: 1e-10,
        max_iter: 200,
        ..SqpOptions::default()
    };
    let mut fixed = OnGrid::solver_with(options);
    let mut param = ParamGrid::solver_with(options);
    for k in 0..=4 {
        param.set_stage_params(k, &[GRID[k.min(3)]]).unwrap();
    }
    let x0 = [-0.4, 0.3];
    fixed.set_initial_state(&x0).unwrap();
    param.set_initial_state(&x0).unwrap();
    let (a, b) = (fixed.solve().unwrap(), param.solve().unwrap());
    assert_eq!(a.status, SolveStatus::Converged);
    assert_eq!(b.status, SolveStatus::Converged);
    assert_close("objective", a.objective, b.objective, 1e-9);
    for k in 0..4 {
        assert_close("u", fixed.control(k)[0], param.control(k)[0], 1e-7);
        assert_close("interval", Mpc::interval(&fixed, k), GRID[k], 0.0);
        assert_close("interval", Mpc::interval(&param, k), GRID[k], 0.0);
    }
    assert_close("final time", fixed.final_time(), 1.0, 1e-15);
    assert_close("final time", param.final_time(), 1.0, 1e-15);
    assert!(a.kkt.max() <= 1e-10, "{:?}", a.kkt);
    // The interior point with the exact Hessian on the same grid: the same optimum.
    let mut ip = ExactGrid::solver_with(SqpOptions {
        algorithm: Algorithm::InteriorPoint,
        ..SqpOptions::trajectory()
    });
    let mut sqp = ExactGrid::solver_with(SqpOptions {
        tol: 1e-10,
        max_iter: 200,
        hessian: HessianApprox::Exact,
        ..SqpOptions::default()
    });
    ip.set_initial_state(&x0).unwrap();
    sqp.set_initial_state(&x0).unwrap();
    let (c, d) = (ip.solve().unwrap(), sqp.solve().unwrap());
    assert_eq!(c.status, SolveStatus::Converged);
    assert_eq!(d.status, SolveStatus::Converged);
    assert_close("objective", c.objective, d.objective, 1e-7);
    for k in 0..4 {
        assert_close("u", ip.control(k)[0], sqp.control(k)[0], 1e-5);
    }
}

#[test]
fn the_shift_reads_the_trajectory_at_the_shifted_times() {
    // t_k = 0, 0.1, 0.3, 0.6, 1.0; the guess p_k = t_k, u_k = k.
    let times = [0.0, 0.1, 0.3, 0.6, 1.0];
    for mut s in [
        Box::new(OnGrid::solver()) as Box<dyn Mpc>,
        Box::new(ParamGrid::solver()),
    ] {
        if s.np() == 1 {
            for k in 0..=4 {
                s.set_stage_params(k, &[GRID[k.min(3)]]).unwrap();
            }
        }
        for k in 0..=4 {
            s.set_state_guess(k, &[times[k], 2.0 * times[k]]).unwrap();
        }
        for k in 0..4 {
            s.set_control_guess(k, &[k as f64]).unwrap();
        }
        s.shift();
        // Shifted by dt_0 = 0.1: 0.1, 0.2, 0.4, 0.7, then past the end the last node.
        let want = [0.1, 0.2, 0.4, 0.7, 1.0];
        for k in 0..=4 {
            assert_close("p", s.state(k)[0], want[k], 1e-14);
            assert_close("v", s.state(k)[1], 2.0 * want[k], 1e-14);
        }
        // The controls of the old intervals that hold the new intervals' midpoints
        // (0.15, 0.3 + 0.0..., 0.55, 0.9).
        let controls: Vec<f64> = (0..4).map(|k| s.control(k)[0]).collect();
        assert_eq!(controls, [1.0, 2.0, 2.0, 3.0]);
    }
}

#[test]
fn an_mpc_loop_on_a_grid_reaches_the_target() {
    let mut s = OnGrid::solver();
    let mut x = [-0.4, 0.0];
    for _ in 0..60 {
        s.set_initial_state(&x).unwrap();
        let r = s.solve().unwrap();
        assert!(r.status == SolveStatus::Converged, "{r:?}");
        let u = s.control(0)[0];
        assert!(u.abs() <= 2.0 + 1e-9);
        x = Step1::discrete_dynamics(&x, &[u], &[]);
        s.shift();
    }
    assert!((x[0] - 1.0).abs() < 0.05 && x[1].abs() < 0.05, "{x:?}");
}

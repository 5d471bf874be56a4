//! The chain of masses (Wirsching, Schlöder & Bock; acados' `chain_mass` benchmark), in 3-D:
//! M free masses hang between an anchor at the origin and an end mass whose velocity is the
//! control. NX = 6 M + 3 (positions of the free masses, the end's position, the free masses'
//! velocities, in that order), NU = 3, one RK4 step of 0.2 s, |u_i| <= 1, and the quadratic
//! tracking cost l = sum q_i (x_i - xr_i)^2 + 0.01 |u|^2, m = 5 sum q_i (x_i - xr_i)^2 with
//! q = M + 1 on the end's position and 1 elsewhere. The reference xr is the rest state with the
//! end at (6 L (M + 1), 0, 0) ([`rest_state`]); the closed loop starts from it disturbed by
//! u = (-1, 1, 1) for five steps ([`initial_state`]).
//!
//! Each spring's force is written once, with `let`: spring `j` joins mass `j - 1` to mass `j`
//! (spring 0 holds mass 0 to the anchor, the last one joins the last free mass to the end) and
//! pulls with `D (1 - L / |d|) d` along its vector `d`.

use ocp_runtime::nalgebra::{DMatrix, DVector};
use ocp_runtime::{Mpc, Problem, QpBackend, SqpOptions};

/// Declares the chain problem `$name` with `$m` free masses (at least 2) and horizon `$n`;
/// with `wall = [y0], soft(l1 = a, l2 = b)`, also the soft wall `py_i >= y0` on every free mass
/// (acados' chain example has one), `soft(l1 = a, l2 = b)`; with `box = [bp]` after it, also
/// the soft box `|p_i - r_i| <= bp` on every free mass's position about its rest position
/// (3 two-sided rows per mass, each one row), and with `box = [bp, bv]` also `|v_i| <= bv` on
/// its velocity (3 more), with the wall's weights.
#[macro_export]
macro_rules! chain_problem {
    ($(#[$doc:meta])* $name:ident, $m:tt, $n:tt
     $(, wall = [$($wall:tt)+], soft(l1 = $l1:tt, l2 = $l2:tt)
       $(, box = [$bp:tt $(, $bv:tt)?])?)?) => {
        ::ocp_runtime::ocp! {
            $(#[$doc])*
            pub problem $name {
                const NF = $m;             // free masses
                const LAST = NF - 1;       // the last free mass
                const D = 1.0;             // spring constant, N/m
                const L = 0.033;           // rest length, m
                const MASS = 0.033;        // kg
                const G = 9.81;
                const UMAX = 1.0;
                const QE = NF + 1;         // weight of the end's position
                const QN = 5.0;            // terminal factor, 1 / dt
                const R = 0.01;            // control weight
                states   [px, py, pz; NF];   // the free masses' positions
                states   [ex, ey, ez];       // the end's position
                states   [vx, vy, vz; NF];   // the free masses' velocities
                controls [ux, uy, uz];       // the end's velocity
                params   [rx, ry, rz; NF];   // the rest positions of the free masses
                params   [rex, rey, rez];    // and of the end
                horizon  $n;
                dt       0.2;
                integrator rk4;

                // Spring forces D (1 - L / |d|) d, each written once.
                let k0 = D * (1.0 - L / sqrt(sq(px[0]) + sq(py[0]) + sq(pz[0])));
                let f0x = k0 * px[0];
                let f0y = k0 * py[0];
                let f0z = k0 * pz[0];
                for j in 1..NF {
                    let dx[j] = px[j] - px[j - 1];
                    let dy[j] = py[j] - py[j - 1];
                    let dz[j] = pz[j] - pz[j - 1];
                    let k[j] = D * (1.0 - L / sqrt(sq(dx[j]) + sq(dy[j]) + sq(dz[j])));
                    let fx[j] = k[j] * dx[j];
                    let fy[j] = k[j] * dy[j];
                    let fz[j] = k[j] * dz[j];
                }
                let gx = ex - px[LAST];
                let gy = ey - py[LAST];
                let gz = ez - pz[LAST];
                let ke = D * (1.0 - L / sqrt(sq(gx) + sq(gy) + sq(gz)));

                dynamics {
                    for i in 0..NF {
                        dot(px[i]) = vx[i];
                        dot(py[i]) = vy[i];
                        dot(pz[i]) = vz[i];
                    }
                    dot(ex) = ux;
                    dot(ey) = uy;
                    dot(ez) = uz;
                    // Each free mass is pulled by the spring on its right, less the one on its
                    // left.
                    dot(vx[0]) = (fx[1] - f0x) / MASS;
                    dot(vy[0]) = (fy[1] - f0y) / MASS;
                    dot(vz[0]) = (fz[1] - f0z) / MASS - G;
                    for i in 1..LAST {
                        dot(vx[i]) = (fx[i + 1] - fx[i]) / MASS;
                        dot(vy[i]) = (fy[i + 1] - fy[i]) / MASS;
                        dot(vz[i]) = (fz[i + 1] - fz[i]) / MASS - G;
                    }
                    dot(vx[LAST]) = (ke * gx - fx[LAST]) / MASS;
                    dot(vy[LAST]) = (ke * gy - fy[LAST]) / MASS;
                    dot(vz[LAST]) = (ke * gz - fz[LAST]) / MASS - G;
                }

                minimize {
                    for i in 0..NF {
                        let e = sq(px[i] - rx[i]) + sq(py[i] - ry[i]) + sq(pz[i] - rz[i])
                            + sq(vx[i]) + sq(vy[i]) + sq(vz[i]);
                        stage += e;
                        terminal += QN * e;
                    }
                    let end = sq(ex - rex) + sq(ey - rey) + sq(ez - rez);
                    stage += QE * end + R * (sq(ux) + sq(uy) + sq(uz));
                    terminal += QN * QE * end;
                }

                subject_to {
                    ux in -UMAX..=UMAX;
                    uy in -UMAX..=UMAX;
                    uz in -UMAX..=UMAX;
                    $(
                        for i in 0..NF {
                            py[i] >= $($wall)+, soft(l1 = $l1, l2 = $l2);
                        }
                        $(
                            for i in 0..NF {
                                px[i] - rx[i] in -$bp..=$bp, soft(l1 = $l1, l2 = $l2);
                                py[i] - ry[i] in -$bp..=$bp, soft(l1 = $l1, l2 = $l2);
                                pz[i] - rz[i] in -$bp..=$bp, soft(l1 = $l1, l2 = $l2);
                            }
                            $(
                                for i in 0..NF {
                                    vx[i] in -$bv..=$bv, soft(l1 = $l1, l2 = $l2);
                                    vy[i] in -$bv..=$bv, soft(l1 = $l1, l2 = $l2);
                                    vz[i] in -$bv..=$bv, soft(l1 = $l1, l2 = $l2);
                                }
                            )?
                        )?
                    )?
                }
            }
        }
    };
}

chain_problem!(
    /// The chain with 3 free masses (NX = 21), horizon 20.
    ChainM3N20, 3, 20
);
chain_problem!(
    /// The chain with 3 free masses (NX = 21), horizon 40.
    ChainM3N40, 3, 40
);
chain_problem!(
    /// The chain with 3 free masses (NX = 21), horizon 80.
    ChainM3N80, 3, 80
);
chain_problem!(
    /// The chain with 5 free masses (NX = 33), horizon 20.
    ChainM5N20, 5, 20
);
chain_problem!(
    /// The chain with 5 free masses (NX = 33), horizon 40.
    ChainM5N40, 5, 40
);
chain_problem!(
    /// The chain with 5 free masses (NX = 33), horizon 80.
    ChainM5N80, 5, 80
);

// The soft chains: the wall of acados' chain example (`yPosWall = -0.05`) on every free mass,
// with our weights.
chain_problem!(
    /// `ChainM3N20` with the soft wall `py_i >= -0.05` on its free masses.
    SoftChainM3N20, 3, 20, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0)
);
chain_problem!(
    /// `ChainM3N40` with the soft wall.
    SoftChainM3N40, 3, 40, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0)
);
chain_problem!(
    /// `ChainM3N80` with the soft wall.
    SoftChainM3N80, 3, 80, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0)
);
chain_problem!(
    /// The chain with 3 free masses, horizon 160, with the soft wall.
    SoftChainM3N160, 3, 160, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0)
);
chain_problem!(
    /// `ChainM5N20` with the soft wall.
    SoftChainM5N20, 5, 20, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0)
);
chain_problem!(
    /// `ChainM5N40` with the soft wall.
    SoftChainM5N40, 5, 40, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0)
);
chain_problem!(
    /// `ChainM5N80` with the soft wall.
    SoftChainM5N80, 5, 80, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0)
);

// The soft chains with many rows per stage: the wall and a soft box on each free mass's
// position (4 M rows per stage, 0.57 per state and stage at M = 3), or on its position and
// velocity (7 M rows, 1.0 per state and stage): bounds just beyond the first update's largest
// excursions (|p - r| <= 0.93, |v| <= 1.40), so that no box row is violated but those of the
// disturbed masses come near their bounds.
chain_problem!(
    /// `SoftChainM3N20` with the soft box on the positions.
    BoxChainM3N20, 3, 20, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0), box = [1.0]
);
chain_problem!(
    /// `SoftChainM3N40` with the soft box on the positions.
    BoxChainM3N40, 3, 40, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0), box = [1.0]
);
chain_problem!(
    /// `SoftChainM3N80` with the soft box on the positions.
    BoxChainM3N80, 3, 80, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0), box = [1.0]
);
chain_problem!(
    /// `SoftChainM3N20` with the soft box on the positions and velocities.
    BoxVChainM3N20, 3, 20, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0), box = [1.0, 1.5]
);
chain_problem!(
    /// `SoftChainM3N40` with the soft box on the positions and velocities.
    BoxVChainM3N40, 3, 40, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0), box = [1.0, 1.5]
);
chain_problem!(
    /// `SoftChainM3N80` with the soft box on the positions and velocities.
    BoxVChainM3N80, 3, 80, wall = [-0.05], soft(l1 = 100.0, l2 = 10.0), box = [1.0, 1.5]
);

/// A generated function of a stage point on plain arrays (`ode`, `discrete_dynamics`).
pub type StageMap<const NX: usize, const NU: usize, const NP: usize> =
    fn(&[f64; NX], &[f64; NU], &[f64; NP]) -> [f64; NX];

/// Rest length of a spring, as in the model.
const L: f64 = 0.033;
/// The disturbance that makes the initial state: this control for this many steps from rest.
const DISTURBANCE: ([f64; 3], usize) = ([-1.0, 1.0, 1.0], 5);

/// The rest state of the chain with `m` free masses whose end is at (6 L (m + 1), 0, 0): the
/// free positions where one RK4 step from rest leaves every velocity at zero, by Newton's
/// method on the generated step and its exact Jacobian.
pub fn rest_state<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    m: usize,
) -> [f64; NX]
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    assert_eq!(NX, 6 * m + 3, "a chain of {m} free masses");
    let end = [L * (m + 1) as f64 * 6.0, 0.0, 0.0];
    let mut x = [0.0; NX];
    for i in 0..m {
        let t = (i + 1) as f64 / (m + 1) as f64;
        x[3 * i] = end[0] * t;
        x[3 * i + 2] = -0.05 * (i + 1) as f64;
    }
    x[3 * m..3 * m + 3].copy_from_slice(&end);
    let np = 3 * m;
    let v = 3 * (m + 1);
    let (u, p) = ([0.0; NU], [0.0; NP]);
    for _ in 0..100 {
        let sv = |a: &[f64]| ocp_runtime::nalgebra::SVector::<f64, NX>::from_column_slice(a);
        let mut next = sv(&x);
        let mut a = ocp_runtime::nalgebra::SMatrix::<f64, NX, NX>::zeros();
        let mut b = ocp_runtime::nalgebra::SMatrix::<f64, NX, NU>::zeros();
        P::dynamics_sens(
            &sv(&x),
            &ocp_runtime::nalgebra::SVector::from(u),
            &ocp_runtime::nalgebra::SVector::from(p),
            &mut next,
            &mut a,
            &mut b,
        );
        let r = DVector::from_iterator(np, (0..np).map(|i| next[v + i]));
        if r.amax() < 1e-15 {
            break;
        }
        let j = DMatrix::from_fn(np, np, |i, k| a[(v + i, k)]);
        let step = j
            .lu()
            .solve(&r)
            .expect("the rest state's Jacobian is regular");
        for i in 0..np {
            x[i] -= step[i];
        }
    }
    x
}

/// The initial state: the rest state moved by the disturbance, with the generated RK4 step.
pub fn initial_state<const NX: usize, const NU: usize, const NP: usize>(
    rest: &[f64; NX],
    step: StageMap<NX, NU, NP>,
) -> [f64; NX] {
    let (u, n) = DISTURBANCE;
    let u: [f64; NU] = std::array::from_fn(|i| u[i]);
    let p = params(rest);
    let mut x = *rest;
    for _ in 0..n {
        x = step(&x, &u, &p);
    }
    x
}

/// The params: the rest positions of the free masses and of the end.
pub fn params<const NX: usize, const NP: usize>(rest: &[f64; NX]) -> [f64; NP] {
    std::array::from_fn(|i| rest[i])
}

/// A solver at the cold start of the closed loop: the initial state held over the horizon
/// (given as the state guess, so that later updates keep their shifted trajectory), u = 0.
pub fn cold_solver<S: Mpc>(make: impl Fn(SqpOptions) -> S, rest: &[f64], x0: &[f64]) -> S {
    cold_solver_with(make, QpBackend::Auto, rest, x0)
}

/// [`cold_solver`] with the QP backend `qp`; any problem's solver, through [`Mpc`] (the params
/// are the first `NP` entries of the rest state, as [`params`] takes them).
pub fn cold_solver_with<S: Mpc>(
    make: impl Fn(SqpOptions) -> S,
    qp: QpBackend,
    rest: &[f64],
    x0: &[f64],
) -> S {
    let options = SqpOptions {
        tol: 1e-6,
        max_iter: 100,
        qp,
        ..Default::default()
    };
    cold_solver_options(make, options, rest, x0)
}

/// [`cold_solver`] with the options `options`.
pub fn cold_solver_options<S: Mpc>(
    make: impl Fn(SqpOptions) -> S,
    options: SqpOptions,
    rest: &[f64],
    x0: &[f64],
) -> S {
    let mut s = make(options);
    s.set_params(&rest[..s.np()]).expect("params");
    s.set_initial_state(x0).expect("x0");
    for k in 0..=s.horizon() {
        s.set_state_guess(k, x0).expect("state guess");
    }
    let zero = vec![0.0; s.nu()];
    for k in 0..s.horizon() {
        s.set_control_guess(k, &zero).expect("control guess");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first objective after one real-time iteration and after the first full solve from
    /// the cold start, as acados computes them on the same discrete problem (full condensing
    /// with qpOASES; SQP to 1e-6).
    const ACADOS: [(usize, usize, f64, f64); 6] = [
        (3, 20, 96.48931654201192, 97.38447541192261),
        (3, 40, 96.52120339724343, 97.38447409188598),
        (3, 80, 96.58508274791821, 97.38447409185312),
        (5, 20, 236.88505929071982, 238.77454760801905),
        (5, 40, 236.91222101573348, 238.7714169213444),
        (5, 80, 236.96700111339769, 238.77141684133264),
    ];

    fn check<
        P,
        const NX: usize,
        const NU: usize,
        const NP: usize,
        const NC: usize,
        const NT: usize,
    >(
        m: usize,
        make: fn(SqpOptions) -> ocp_runtime::Solver<P, NX, NU, NP, NC, NT>,
        step: StageMap<NX, NU, NP>,
        ode: StageMap<NX, NU, NP>,
    ) where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let &(_, _, rti, sqp) = ACADOS
            .iter()
            .find(|r| r.0 == m && r.1 == P::N)
            .expect("a reference");
        let rest = rest_state::<P, NX, NU, NP, NC, NT>(m);
        let acc = ode(&rest, &[0.0; NU], &params(&rest));
        assert!(acc.iter().all(|a| a.abs() < 1e-10), "at rest: {acc:?}");
        let x0 = initial_state(&rest, step);
        let mut s = cold_solver(make, &rest, &x0);
        s.rti_prepare();
        s.rti_feedback(&x0).expect("one real-time iteration");
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(
            rel(s.objective(), rti) < 1e-8,
            "M = {m}, N = {}: RTI {} against {rti}",
            P::N,
            s.objective()
        );
        let mut s = cold_solver(make, &rest, &x0);
        let rep = s.solve().expect("the first solve");
        assert_eq!(rep.status, ocp_runtime::SolveStatus::Converged);
        assert!(
            rel(s.objective(), sqp) < 1e-8,
            "M = {m}, N = {}: SQP {} against {sqp}",
            P::N,
            s.objective()
        );
    }

    #[test]
    fn first_objectives_equal_acados() {
        check(
            3,
            ChainM3N20::solver_with,
            ChainM3N20::discrete_dynamics,
            ChainM3N20::ode,
        );
        check(
            3,
            ChainM3N40::solver_with,
            ChainM3N40::discrete_dynamics,
            ChainM3N40::ode,
        );
        check(
            3,
            ChainM3N80::solver_with,
            ChainM3N80::discrete_dynamics,
            ChainM3N80::ode,
        );
        check(
            5,
            ChainM5N20::solver_with,
            ChainM5N20::discrete_dynamics,
            ChainM5N20::ode,
        );
        check(
            5,
            ChainM5N40::solver_with,
            ChainM5N40::discrete_dynamics,
            ChainM5N40::ode,
        );
        check(
            5,
            ChainM5N80::solver_with,
            ChainM5N80::discrete_dynamics,
            ChainM5N80::ode,
        );
    }

    /// The inherent Jacobian of the one-step map on a model of more than 32 states (nalgebra's
    /// `Default` stops at 32 rows), against central differences of the map.
    #[test]
    fn discrete_jacobian_of_33_states_matches_finite_differences() {
        const NX: usize = ChainM5N20::NX;
        let rest = rest_state::<
            ChainM5N20,
            NX,
            3,
            { ChainM5N20::NP },
            { ChainM5N20::NC },
            { ChainM5N20::NT },
        >(5);
        let x0 = initial_state(&rest, ChainM5N20::discrete_dynamics);
        let (u, p) = ([0.3, -0.2, 0.1], params(&rest));
        let (a, b) = ChainM5N20::discrete_dynamics_jacobian(&x0, &u, &p);
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for j in 0..NX + 3 {
            let (mut xp, mut xm, mut up, mut um) = (x0, x0, u, u);
            if j < NX {
                xp[j] += h;
                xm[j] -= h;
            } else {
                up[j - NX] += h;
                um[j - NX] -= h;
            }
            let fp = ChainM5N20::discrete_dynamics(&xp, &up, &p);
            let fm = ChainM5N20::discrete_dynamics(&xm, &um, &p);
            for i in 0..NX {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                let exact = if j < NX { a[i][j] } else { b[i][j - NX] };
                worst = worst.max((fd - exact).abs() / (1.0 + exact.abs()));
            }
        }
        assert!(worst < 1e-6, "largest relative difference {worst:e}");
    }
}

//! A quadrotor past a sphere: 12 states (position, velocity, ZYX Euler angles, body rates), 4
//! rotor thrusts in `[0, 2.5]` N (about twice the hover thrust), RK4 with a step of 0.1 s,
//! flown from rest at the origin to rest at (4, 0, 0) while a sphere of radius 0.6 about
//! (1.5, 0.05, 0) blocks the straight line: the row `|p - o|^2 >= r^2` holds at every stage
//! (hard) and is active over a stretch of the horizon in the first updates. Tracking cost on the goal and on the hover
//! thrust, the terminal one ten times heavier. The horizons: `N = 20, 50, 100`.
//!
//! The translational dynamics are the thrust along the body's z axis rotated into the world,
//! less gravity; the rotational ones the rotors' torques on a diagonal inertia (gyroscopic
//! terms kept); the Euler angles' rates from the body rates.

use ocp_runtime::{Mpc, QpBackend, SqpOptions};

/// Declares the quadrotor problem `$name` with horizon `$n`.
#[macro_export]
macro_rules! quadrotor_problem {
    ($(#[$doc:meta])* $name:ident, $n:tt) => {
        ::ocp_runtime::ocp! {
            $(#[$doc])*
            pub problem $name {
                const MASS = 0.5;          // kg
                const G = 9.81;
                const ARM = 0.17;          // m
                const KT = 0.016;          // yaw torque per thrust, m
                const IXX = 0.0023;        // kg m^2
                const IYY = 0.0023;
                const IZZ = 0.004;
                const FMAX = 2.5;          // N per rotor (about twice the hover thrust)
                const FH = 1.22625;        // the hover thrust per rotor, MASS G / 4
                const OX = 1.5;            // the sphere's centre and radius
                const OY = 0.05;
                const OZ = 0.0;
                const RO = 0.6;
                states   [px, py, pz, vx, vy, vz, phi, theta, psi, wx, wy, wz];
                controls [f1, f2, f3, f4];
                horizon  $n;
                dt       0.1;
                integrator rk4;

                let thrust = (f1 + f2 + f3 + f4) / MASS;
                dynamics {
                    dot(px) = vx;
                    dot(py) = vy;
                    dot(pz) = vz;
                    dot(vx) = (cos(phi) * sin(theta) * cos(psi) + sin(phi) * sin(psi)) * thrust;
                    dot(vy) = (cos(phi) * sin(theta) * sin(psi) - sin(phi) * cos(psi)) * thrust;
                    dot(vz) = cos(phi) * cos(theta) * thrust - G;
                    dot(phi) = wx + (sin(phi) * wy + cos(phi) * wz) * tan(theta);
                    dot(theta) = cos(phi) * wy - sin(phi) * wz;
                    dot(psi) = (sin(phi) * wy + cos(phi) * wz) / cos(theta);
                    dot(wx) = (ARM * (f2 - f4) + (IYY - IZZ) * wy * wz) / IXX;
                    dot(wy) = (ARM * (f3 - f1) + (IZZ - IXX) * wx * wz) / IYY;
                    dot(wz) = (KT * (f1 - f2 + f3 - f4) + (IXX - IYY) * wx * wy) / IZZ;
                }

                minimize {
                    let e = 10.0 * (sq(px - 4.0) + sq(py) + sq(pz))
                        + sq(vx) + sq(vy) + sq(vz)
                        + sq(phi) + sq(theta) + sq(psi)
                        + 0.1 * (sq(wx) + sq(wy) + sq(wz));
                    stage += e + 0.1 * (sq(f1 - FH) + sq(f2 - FH) + sq(f3 - FH) + sq(f4 - FH));
                    terminal += 10.0 * e;
                }

                subject_to {
                    f1 in 0.0..=FMAX;
                    f2 in 0.0..=FMAX;
                    f3 in 0.0..=FMAX;
                    f4 in 0.0..=FMAX;
                    sq(px - OX) + sq(py - OY) + sq(pz - OZ) >= sq(RO);
                }
            }
        }
    };
}

quadrotor_problem!(
    /// The quadrotor past the sphere, horizon 20 (2 s).
    QuadrotorN20, 20
);
quadrotor_problem!(
    /// The quadrotor past the sphere, horizon 50 (5 s).
    QuadrotorN50, 50
);
quadrotor_problem!(
    /// The quadrotor past the sphere, horizon 100 (10 s).
    QuadrotorN100, 100
);

/// The hover thrust per rotor, as in the model.
pub const HOVER: f64 = 0.5 * 9.81 / 4.0;

/// A solver at the cold start: at rest at the origin, held over the horizon, hover thrusts;
/// SQP to `1e-6`, the QP backend `qp`.
pub fn cold_quadrotor<S: Mpc>(make: impl Fn(SqpOptions) -> S, qp: QpBackend) -> S {
    let options = SqpOptions {
        tol: 1e-6,
        max_iter: 100,
        qp,
        ..Default::default()
    };
    cold_quadrotor_options(make, options)
}

/// [`cold_quadrotor`] with the options `options`.
pub fn cold_quadrotor_options<S: Mpc>(make: impl Fn(SqpOptions) -> S, options: SqpOptions) -> S {
    let mut s = make(options);
    let x0 = [0.0; 12];
    s.set_initial_state(&x0).expect("x0");
    for k in 0..=s.horizon() {
        s.set_state_guess(k, &x0).expect("state guess");
    }
    for k in 0..s.horizon() {
        s.set_control_guess(k, &[HOVER; 4]).expect("control guess");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first solve goes around the sphere (never inside it), and the sphere's row is active
    /// at some stage. (Gauss-Newton leaves out the row's curvature, so the SQP converges only
    /// linearly near the end: stationarity to `1e-5` is asked for, not the options' `1e-6`.)
    #[test]
    fn first_solve_goes_around_the_sphere() {
        let mut s = cold_quadrotor(QuadrotorN50::solver_with, QpBackend::Auto);
        let r = s.solve().expect("the first solve");
        assert!(r.kkt.max() < 1e-5, "{r:?}");
        let mut closest = f64::INFINITY;
        for k in 0..=s.horizon() {
            let x = s.state(k);
            let d = ((x[0] - 1.5).powi(2) + (x[1] - 0.05).powi(2) + x[2].powi(2)).sqrt();
            closest = closest.min(d);
        }
        assert!((closest - 0.6).abs() < 1e-5, "closest distance {closest}");
    }

    /// Partial condensing gives the uncondensed backend's real-time iterations: blocks of 3
    /// (the rule's), and of 6, where the interior point on the condensed QP loses its accuracy
    /// near convergence and the QP is solved uncondensed instead. (The SQP's tolerance `1e-8`
    /// asks the QP for `1e-10`, which blocks of 6 do not reach; at the default `1e-6` they
    /// need no fallback.)
    #[test]
    fn partial_condensing_gives_the_same_iterations() {
        let make = |qp_block| {
            let options = SqpOptions {
                tol: 1e-8,
                max_iter: 100,
                qp: QpBackend::Riccati,
                qp_block,
                ..Default::default()
            };
            cold_quadrotor_options(QuadrotorN20::solver_with, options)
        };
        let mut solvers: Vec<_> = [1, 0, 3, 6].into_iter().map(make).collect();
        assert_eq!(ocp_runtime::qp::riccati_block(12, 4), 3);
        let mut fallbacks = 0;
        for update in 0..30 {
            let mut iterations = [0; 4];
            for (s, it) in solvers.iter_mut().zip(&mut iterations) {
                s.rti_prepare();
                *it = s
                    .rti_feedback(&[0.0; 12])
                    .unwrap_or_else(|e| panic!("update {update}: {e}"))
                    .qp_iterations;
            }
            // a fallback counts the failed iterations too
            fallbacks += usize::from(iterations[3] > iterations[0] + 5);
            let (first, rest) = solvers.split_first().unwrap();
            for (i, s) in rest.iter().enumerate() {
                for k in 0..first.horizon() {
                    for (a, b) in s.control(k).iter().zip(first.control(k)) {
                        assert!(
                            (a - b).abs() < 1e-7,
                            "update {update}, solver {i}, stage {k}: {a} vs {b}"
                        );
                    }
                }
            }
        }
        assert!(fallbacks > 0, "blocks of 6 never needed the fallback");
    }
}

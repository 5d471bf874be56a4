//! Moving horizon estimation: a window with a free initial state, measurements as per-stage
//! params, the process noise as controls and the arrival cost moved on with the window. On a
//! linear model with Gaussian noise the estimate at the end of each window and the arrival
//! cost after each update are the Kalman filter's.

use crate::oracle::assert_close;
use ocp_runtime::nalgebra::{Matrix2, Vector2};
use ocp_runtime::{Error, SolveStatus, SqpOptions, ocp};

ocp! {
    /// A cart whose position is measured: `yp` the measurement, `a` the known acceleration,
    /// `wp`, `wv` the process noise (precisions 100 and 25), the measurement's precision 4.
    pub problem LinearWindow {
        states [p, v];
        controls [wp, wv];
        params [yp, a];
        horizon 5;
        dynamics discrete {
            next(p) = p + 0.1 * v + wp;
            next(v) = v + 0.1 * a + wv;
        }
        minimize {
            stage += lsq(2.0 * (p - yp), 10.0 * wp, 5.0 * wv);
            terminal += lsq(2.0 * (p - yp));
        }
        initial_constraints {}
    }
}

const N: usize = 5;

/// The Kalman filter of the same model: `(filtered mean, predicted mean and covariance of the
/// next state)` at each time.
struct Kalman {
    m: Vector2<f64>,
    p: Matrix2<f64>,
}

impl Kalman {
    fn step(&mut self, y: f64, a: f64) -> Vector2<f64> {
        let c = Vector2::new(1.0, 0.0);
        let s = c.dot(&(self.p * c)) + 0.25;
        let k = self.p * c / s;
        let post = self.m + k * (y - c.dot(&self.m));
        let p_post = self.p - k * c.transpose() * self.p;
        let f = Matrix2::new(1.0, 0.1, 0.0, 1.0);
        self.m = f * post + Vector2::new(0.0, 0.1 * a);
        self.p = f * p_post * f.transpose() + Matrix2::new(0.01, 0.0, 0.0, 0.04);
        post
    }
}

#[test]
fn the_window_estimates_what_the_kalman_filter_does() {
    let steps = 20;
    let y: Vec<f64> = (0..steps + N + 1)
        .map(|t| 0.05 * t as f64 + 0.3 * (0.7 * t as f64).sin())
        .collect();
    let a: Vec<f64> = (0..steps + N + 1).map(|t| (0.3 * t as f64).cos()).collect();
    let prior_mean = Vector2::new(0.1, 0.0);
    let prior_cov = Matrix2::new(0.5, 0.1, 0.1, 0.8);
    let mut kf = Kalman {
        m: prior_mean,
        p: prior_cov,
    };
    // The filter's estimates (filtered at each time) and priors (predicted for each time).
    let mut filtered = Vec::new();
    let mut priors = vec![(kf.m, kf.p)];
    for t in 0..steps + N + 1 {
        filtered.push(kf.step(y[t], a[t]));
        priors.push((kf.m, kf.p));
    }
    let mut s = LinearWindow::solver_with(SqpOptions {
        tol: 1e-10,
        ..SqpOptions::default()
    });
    let w = prior_cov.try_inverse().unwrap();
    s.set_arrival_cost(prior_mean.as_slice(), w.transpose().as_slice())
        .unwrap();
    s.set_initial_state(&[0.0, 0.0]).unwrap();
    for t in 0..steps {
        for k in 0..=N {
            s.set_stage_params(k, &[y[t + k], a[t + k]]).unwrap();
        }
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "window {t}");
        let end = s.state(N);
        let want = filtered[t + N];
        assert_close("p at the window's end", end[0], want[0], 1e-7);
        assert_close("v at the window's end", end[1], want[1], 1e-7);
        s.update_arrival_cost().unwrap();
        let (mean, weight) = s.arrival_cost().unwrap();
        let (m, p) = priors[t + 1];
        let want_w = p.try_inverse().unwrap();
        for i in 0..2 {
            assert_close("arrival mean", mean[i], m[i], 1e-7);
            for j in 0..2 {
                assert_close("arrival weight", weight[i][j], want_w[(i, j)], 1e-6);
            }
        }
        s.shift();
    }
}

#[test]
fn a_bad_arrival_cost_is_an_error() {
    let mut s = LinearWindow::solver();
    let not_symmetric = [1.0, 0.5, 0.0, 1.0];
    let indefinite = [1.0, 0.0, 0.0, -1.0];
    for (w, reason) in [
        (not_symmetric, "not symmetric"),
        (indefinite, "not positive semidefinite"),
    ] {
        match s.set_arrival_cost(&[0.0, 0.0], &w) {
            Err(Error::InvalidArrivalCost { reason: r }) => assert!(r.contains(reason), "{r}"),
            other => panic!("{other:?}"),
        }
    }
    assert!(matches!(
        s.set_arrival_cost(&[0.0], &[1.0; 4]),
        Err(Error::WrongLength { .. })
    ));
    assert!(matches!(
        s.set_arrival_cost(&[f64::NAN, 0.0], &[1.0, 0.0, 0.0, 1.0]),
        Err(Error::NonFinite { .. })
    ));
    assert!(s.arrival_cost().is_none());
    // A problem whose initial state is measured has no arrival cost.
    let mut mpc = Measured::solver();
    assert!(matches!(
        mpc.set_arrival_cost(&[0.0], &[1.0]),
        Err(Error::InvalidArrivalCost { .. })
    ));
}

ocp! {
    /// An MPC problem: `x_0` measured.
    pub problem Measured {
        states [p];
        controls [u];
        horizon 3;
        dt 0.1;
        dynamics { dot(p) = u; }
        minimize { stage += sq(p) + sq(u); }
    }
}

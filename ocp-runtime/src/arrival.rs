//! The arrival cost of moving horizon estimation: the prior `1/2 (x_0 - m)' W (x_0 - m)` on a
//! window's free initial state, and its update when the window moves one sample on.
//!
//! The update is the smoothed (EKF-style) one: the quadratic model of the window's first
//! stage at its solution, with the prior, the stage's cost Hessian (Gauss-Newton for `lsq`
//! terms: the measurement and process-noise weights) and gradient, is minimised over
//! `(x_0, w_0)` for each value of `x_1 = F(x_0, w_0)` linearised. What remains is a quadratic
//! in `x_1`, the next window's prior. With `H` the model's Hessian in `(x_0, w_0)` and
//! `M = [A B]`, the new weight is `(M H^-1 M')^-1` and the new mean
//! `F(x_0, w_0) - M H^-1 g`. For a linear model with Gaussian noise this is the Kalman
//! filter's covariance and mean (`A P+ A' + B R^-1 B'` with the measurement update in `P+`),
//! so the estimate at the end of the window is the filter's.

use nalgebra::{SMatrix, SVector};

/// The prior on `x_0`: mean and weight (a symmetric positive semidefinite matrix, the inverse
/// of the prior covariance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Arrival<const NX: usize> {
    pub mean: SVector<f64, NX>,
    pub weight: SMatrix<f64, NX, NX>,
}

impl<const NX: usize> Arrival<NX> {
    /// The cost at `x`.
    pub fn cost(&self, x: &SVector<f64, NX>) -> f64 {
        let e = x - self.mean;
        0.5 * e.dot(&(self.weight * e))
    }

    /// The gradient at `x`.
    pub fn gradient(&self, x: &SVector<f64, NX>) -> SVector<f64, NX> {
        self.weight * (x - self.mean)
    }
}

/// The first stage's quadratic model at the solution: the cost Hessian blocks `Q = l_xx`,
/// `S = l_ux`, `R = l_uu` and gradients, the map `F` and its Jacobians.
pub(crate) struct FirstStage<'a, const NX: usize, const NU: usize> {
    pub x: &'a SVector<f64, NX>,
    pub hessian: (
        &'a SMatrix<f64, NX, NX>,
        &'a SMatrix<f64, NU, NX>,
        &'a SMatrix<f64, NU, NU>,
    ),
    pub gradient: (&'a SVector<f64, NX>, &'a SVector<f64, NU>),
    pub next: &'a SVector<f64, NX>,
    pub a: &'a SMatrix<f64, NX, NX>,
    pub b: &'a SMatrix<f64, NX, NU>,
}

/// The prior of the next window, or `None` where the first stage's model is not positive
/// definite in the controls (the process noise) or in `x_0` given them.
pub(crate) fn marginalize<const NX: usize, const NU: usize>(
    prior: &Arrival<NX>,
    s: &FirstStage<NX, NU>,
) -> Option<Arrival<NX>> {
    let (q, sx, r) = s.hessian;
    let r_inv = r.cholesky()?.inverse();
    // The joint covariance H^-1 by blocks: the Schur complement of R in H.
    let schur = prior.weight + q - sx.transpose() * r_inv * sx;
    let cxx = symmetric(schur).cholesky()?.inverse();
    let cux = -(r_inv * sx * cxx);
    let cuu = r_inv + r_inv * sx * cxx * sx.transpose() * r_inv;
    let gx = prior.gradient(s.x) + s.gradient.0;
    let gu = s.gradient.1;
    let dx = -(cxx * gx + cux.transpose() * gu);
    let du = -(cux * gx + cuu * gu);
    let mean = s.next + s.a * dx + s.b * du;
    let (a, b) = (s.a, s.b);
    let cov = a * cxx * a.transpose()
        + a * cux.transpose() * b.transpose()
        + b * cux * a.transpose()
        + b * cuu * b.transpose();
    let weight = symmetric(cov).cholesky()?.inverse();
    let weight = symmetric(weight);
    (mean.iter().chain(weight.iter()).all(|v| v.is_finite())).then_some(Arrival { mean, weight })
}

/// `(m + m') / 2`.
fn symmetric<const N: usize>(m: SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    (m + m.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One step of the Kalman filter for `x+ = A x + w`, `y = x + v` (measurement of the
    /// whole state at the first node), `w ~ N(0, R^-1)`, `v ~ N(0, Q^-1)`: the marginal of the
    /// window's first stage at its minimiser.
    #[test]
    fn the_update_of_a_linear_gaussian_model_is_the_kalman_filters() {
        let a = SMatrix::<f64, 2, 2>::new(1.0, 0.1, 0.0, 1.0);
        let b = SMatrix::<f64, 2, 2>::identity();
        let q = SMatrix::<f64, 2, 2>::new(4.0, 0.0, 0.0, 1.0); // measurement weight C' V^-1 C
        let r = SMatrix::<f64, 2, 2>::new(100.0, 0.0, 0.0, 25.0); // process-noise weight
        let s = SMatrix::<f64, 2, 2>::zeros();
        let prior = Arrival {
            mean: SVector::from([0.5, -0.2]),
            weight: SMatrix::<f64, 2, 2>::new(2.0, 0.3, 0.3, 1.5),
        };
        let y = SVector::<f64, 2>::from([0.7, 0.1]);
        // The filter: measurement update, then prediction.
        let p = prior.weight.try_inverse().unwrap();
        let v = q.try_inverse().unwrap();
        let k = p * (p + v).try_inverse().unwrap();
        let post = prior.mean + k * (y - prior.mean);
        let p_post = (SMatrix::identity() - k) * p;
        let mean = a * post;
        let cov = a * p_post * a.transpose() + r.try_inverse().unwrap();
        // The stage's model at an arbitrary point (the update does not depend on it for a
        // linear model): the cost `1/2 |x - y|^2_Q + 1/2 |w|^2_R`.
        let x = SVector::<f64, 2>::from([0.3, 0.4]);
        let w = SVector::<f64, 2>::from([0.05, -0.02]);
        let (gx, gu) = (q * (x - y), r * w);
        let next = a * x + b * w;
        let stage = FirstStage {
            x: &x,
            hessian: (&q, &s, &r),
            gradient: (&gx, &gu),
            next: &next,
            a: &a,
            b: &b,
        };
        let got = marginalize(&prior, &stage).unwrap();
        let want = cov.try_inverse().unwrap();
        for i in 0..2 {
            assert!((got.mean[i] - mean[i]).abs() < 1e-12, "{got:?} {mean}");
            for j in 0..2 {
                assert!(
                    (got.weight[(i, j)] - want[(i, j)]).abs() < 1e-10,
                    "{got:?} {want}"
                );
            }
        }
    }

    #[test]
    fn a_stage_without_process_noise_weight_has_no_update() {
        let z = SMatrix::<f64, 1, 1>::zeros();
        let one = SMatrix::<f64, 1, 1>::identity();
        let v = SVector::<f64, 1>::zeros();
        let prior = Arrival {
            mean: v,
            weight: one,
        };
        let stage = FirstStage {
            x: &v,
            hessian: (&one, &z, &z),
            gradient: (&v, &v),
            next: &v,
            a: &one,
            b: &one,
        };
        assert_eq!(marginalize(&prior, &stage), None);
    }
}

//! The exact unicycle plant (docs/scenario.md "Plant and metrics"): the closed-form arc for
//! constant controls, and the predictions of the distributed scheme made with it.

use crate::scenario::DT;

/// A robot pose `(x, y, theta)`.
pub type Pose = [f64; 3];

/// A robot control `(v, omega)`.
pub type Input = [f64; 2];

/// `sin(a) / a`, exact to rounding also near `a = 0`.
fn sinc(a: f64) -> f64 {
    if a.abs() < 1e-4 {
        // The Taylor series; its next term, a^4 / 120, is below 1e-18 here.
        1.0 - a * a / 6.0
    } else {
        a.sin() / a
    }
}

/// The exact unicycle flow: the pose after `t` seconds at constant `(v, omega)` from `x`.
///
/// For `omega != 0` the robot drives along a circular arc, `x(t) = x + v/omega (sin(theta +
/// omega t) - sin(theta))` and likewise for `y`; written as the chord `v t sinc(omega t / 2)`
/// along the mean heading `theta + omega t / 2`, which is the same formula and has the straight
/// line as its smooth limit at `omega = 0`.
///
/// ```
/// use formation::sim::plant;
/// let x = plant(&[0.0, 0.0, 0.0], &[0.5, 0.0], 2.0);
/// assert!((x[0] - 1.0).abs() < 1e-15 && x[1] == 0.0);
/// ```
pub fn plant(x: &Pose, u: &Input, t: f64) -> Pose {
    let [v, omega] = *u;
    let half = 0.5 * omega * t;
    let chord = v * t * sinc(half);
    let heading = x[2] + half;
    [
        x[0] + chord * heading.cos(),
        x[1] + chord * heading.sin(),
        x[2] + omega * t,
    ]
}

/// `samples + 1` poses evenly spaced in time along the plant arc from `x` over `dt`, both ends
/// included.
pub fn arc(x: &Pose, u: &Input, dt: f64, samples: usize) -> impl Iterator<Item = Pose> + use<> {
    let samples = samples.max(1);
    let (x, u) = (*x, *u);
    (0..=samples).map(move |m| plant(&x, &u, dt * m as f64 / samples as f64))
}

/// Robot `j`'s position at `k DT` as every robot predicts it: the exact plant from `j`'s
/// shared pose with its last applied control held constant (docs/scenario.md "Distributed NMPC").
///
/// ```
/// use formation::sim::predict;
/// assert_eq!(predict(&[1.0, 2.0, 0.0], &[0.0, 0.0], 30), [1.0, 2.0]);
/// ```
pub fn predict(pose: &Pose, last: &Input, k: usize) -> [f64; 2] {
    let p = plant(pose, last, k as f64 * DT);
    [p[0], p[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rk4(x: &Pose, u: &Input, t: f64, steps: usize) -> Pose {
        let f = |x: &Pose| [u[0] * x[2].cos(), u[0] * x[2].sin(), u[1]];
        let h = t / steps as f64;
        let mut x = *x;
        for _ in 0..steps {
            let add =
                |x: &Pose, k: &Pose, s: f64| [x[0] + s * k[0], x[1] + s * k[1], x[2] + s * k[2]];
            let k1 = f(&x);
            let k2 = f(&add(&x, &k1, h / 2.0));
            let k3 = f(&add(&x, &k2, h / 2.0));
            let k4 = f(&add(&x, &k3, h));
            for c in 0..3 {
                x[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
            }
        }
        x
    }

    #[test]
    fn plant_matches_fine_rk4() {
        let cases = [
            ([1.0, 1.0, 0.0], [0.6, 0.7]),
            ([2.0, -1.0, 2.5], [-0.25, -0.7]),
            ([0.0, 0.0, -1.0], [0.4, 1e-7]),
            ([3.0, 4.0, 0.3], [0.5, 0.0]),
            ([3.0, 4.0, 0.3], [0.0, 0.5]),
            ([3.0, 4.0, 0.3], [0.3, -2e-5]),
        ];
        for (x, u) in cases {
            for t in [DT, 1.0, 9.0] {
                let exact = plant(&x, &u, t);
                let fine = rk4(&x, &u, t, 2000);
                for c in 0..3 {
                    assert!(
                        (exact[c] - fine[c]).abs() <= 1e-12,
                        "x={x:?} u={u:?} t={t} component {c}: {} vs {}",
                        exact[c],
                        fine[c]
                    );
                }
            }
        }
    }

    #[test]
    fn plant_is_continuous_at_zero_turn_rate() {
        let x = [1.0, 2.0, 0.7];
        let a = plant(&x, &[0.5, 0.0], DT);
        for w in [1e-3, 1e-4, 1.0001e-4, 0.9999e-4, 1e-6, 1e-9, -1e-5] {
            let b = plant(&x, &[0.5, w], DT);
            assert!((a[0] - b[0]).abs() <= 0.2 * w.abs() && (a[1] - b[1]).abs() <= 0.2 * w.abs());
        }
    }

    #[test]
    fn arc_runs_from_start_to_plant_step() {
        let (x, u) = ([1.0, 1.0, 0.2], [0.6, -0.5]);
        let pts: Vec<Pose> = arc(&x, &u, DT, 50).collect();
        assert_eq!(pts.len(), 51);
        assert_eq!(pts[0], plant(&x, &u, 0.0));
        assert_eq!(pts[50], plant(&x, &u, DT));
        let mid = plant(&x, &u, DT / 2.0);
        assert!((pts[25][0] - mid[0]).abs() < 1e-15);
    }

    #[test]
    fn prediction_holds_the_last_control() {
        let pose = [1.0, 2.0, 0.0];
        assert_eq!(predict(&pose, &[0.0, 0.0], 30), [1.0, 2.0]);
        let p = predict(&pose, &[0.5, 0.0], 10);
        assert!((p[0] - 2.5).abs() < 1e-12 && (p[1] - 2.0).abs() < 1e-15);
    }
}

//! The crate's one source of randomness: a counter-based generator, SplitMix64's finaliser over
//! a seed and three counters. A draw depends only on its seed and counters, never on the order
//! of the draws, so every process of a run decides alike and a run is reproducible. Message
//! losses (`--drop`) and measurement noise (`--noise`) draw from it, on separate streams.

/// The stream of the measurement noise, mixed into the seed so that its draws are independent of
/// the message losses' with the same seed.
const NOISE_STREAM: u64 = 0x6E6F_6973_655F_7631;

/// A uniform draw in `[0, 1)` for `(seed, a, b, c)`, with 53 random bits.
pub(crate) fn unit(seed: u64, a: usize, b: usize, c: usize) -> f64 {
    let mut z = seed
        ^ ((a as u64) << 48)
        ^ ((b as u64) << 32)
        ^ (c as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// A standard normal draw for robot `robot`'s pose component `component` at update `update`:
/// Box-Muller from two uniform draws of the noise stream. Always finite (the logarithm's
/// argument lies in `(0, 1]`), at most about 8.6 in magnitude.
pub(crate) fn gaussian(seed: u64, update: usize, robot: usize, component: usize) -> f64 {
    let s = seed ^ NOISE_STREAM;
    let u1 = unit(s, robot, 2 * component, update);
    let u2 = unit(s, robot, 2 * component + 1, update);
    (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_draws_have_unit_moments_and_follow_the_seed() {
        let n = 20_000;
        let draws: Vec<f64> = (0..n).map(|j| gaussian(5, j, 1, 2)).collect();
        let mean = draws.iter().sum::<f64>() / n as f64;
        let var = draws.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n as f64;
        let within = draws.iter().filter(|d| d.abs() <= 1.0).count() as f64 / n as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.04, "variance {var}");
        assert!((within - 0.6827).abs() < 0.015, "P(|z| <= 1) = {within}");
        assert!(draws.iter().all(|d| d.is_finite()));
        assert_eq!(
            gaussian(5, 7, 1, 2),
            draws[7],
            "a draw depends on its counters only"
        );
        assert_ne!(gaussian(6, 7, 1, 2), draws[7], "another seed, another draw");
        assert_ne!(
            gaussian(5, 7, 1, 1),
            draws[7],
            "another component, another draw"
        );
    }
}

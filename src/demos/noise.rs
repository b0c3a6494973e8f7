//! Correlated noise on the end-effector target, as from a hand on a joystick: an
//! Ornstein–Uhlenbeck process sampled at the control rate,
//!
//! ```text
//! n_0 ~ N(0, σ² I),   n_{k+1} = a n_k + √(1 − a²) σ ξ_k,   a = exp(−Δt / τ),   ξ_k ~ N(0, I)
//! ```
//!
//! stationary with standard deviation σ per axis and correlation exp(−|t − t'| / τ).

use rand::Rng;

use crate::engine::Vec3;

/// `steps` samples (m) of the process with standard deviation `std_m` and correlation time
/// `correlation_s`, at spacing `dt_s`.
pub fn correlated_noise(
    steps: usize,
    dt_s: f64,
    std_m: f64,
    correlation_s: f64,
    rng: &mut impl Rng,
) -> Vec<Vec3> {
    let a = (-dt_s / correlation_s).exp();
    let innovation = (1.0 - a * a).sqrt() * std_m;
    let mut state: Vec3 = std::array::from_fn(|_| std_m * standard_normal(rng));
    (0..steps)
        .map(|_| {
            let sample = state;
            state = std::array::from_fn(|axis| a * state[axis] + innovation * standard_normal(rng));
            sample
        })
        .collect()
}

/// One N(0, 1) draw (Box–Muller).
fn standard_normal(rng: &mut impl Rng) -> f64 {
    let u: f64 = 1.0 - rng.random::<f64>(); // (0, 1]: ln u is finite
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_process_has_its_standard_deviation_and_correlation() {
        let (dt, std, tau) = (0.05, 0.004, 0.3);
        let samples = correlated_noise(200_000, dt, std, tau, &mut ChaCha8Rng::seed_from_u64(1));
        let x: Vec<f64> = samples.iter().map(|sample| sample[0]).collect();
        let n = x.len() as f64;
        let mean = x.iter().sum::<f64>() / n;
        let variance = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        assert!(mean.abs() < 2e-4, "{mean}");
        assert!(
            (variance.sqrt() / std - 1.0).abs() < 0.03,
            "{}",
            variance.sqrt()
        );
        // Lag-1 autocorrelation exp(−0.05 / 0.3) = 0.8465.
        let lag1 = x
            .windows(2)
            .map(|w| (w[0] - mean) * (w[1] - mean))
            .sum::<f64>()
            / (n - 1.0)
            / variance;
        assert!((lag1 - (-dt / tau).exp()).abs() < 0.01, "{lag1}");
    }
}

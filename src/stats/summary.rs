//! One arm's numbers: mean ± sample standard deviation, success rate and a 95% percentile
//! bootstrap interval of the mean.
//!
//! Values are expected finite; a NaN makes the statistics it enters NaN, never a panic.

use rand::Rng;
use statrs::statistics::{Data, OrderStatistics, Statistics};

/// n, mean, sample standard deviation and 95% bootstrap interval of the mean of one sample.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    pub std: f64,
    pub ci95: [f64; 2],
}

/// The arithmetic mean; `None` for no values.
pub fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.mean())
}

/// The median: the middle value, or the mean of the middle two for an even count; `None` for
/// no values.
pub fn median(values: &[f64]) -> Option<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(sorted[n / 2]),
        _ => Some(0.5 * (sorted[n / 2 - 1] + sorted[n / 2])),
    }
}

/// The sample standard deviation, √(Σ (v − mean)² / (n − 1)); `None` for n < 2.
pub fn sample_std(values: &[f64]) -> Option<f64> {
    (values.len() >= 2).then(|| values.std_dev())
}

/// The fraction of `true` outcomes; `None` for no outcomes.
pub fn success_rate(outcomes: &[bool]) -> Option<f64> {
    (!outcomes.is_empty())
        .then(|| outcomes.iter().filter(|&&success| success).count() as f64 / outcomes.len() as f64)
}

/// 95% percentile bootstrap interval [lo, hi] of the mean: `resamples` (B) means of n values
/// drawn with replacement from `values` using `rng`, and their 2.5% and 97.5% quantiles
/// (statrs' quantile, R's type 8). The same generator state gives the same interval.
/// `None` for no values or B = 0. A constant sample gives [v, v].
pub fn bootstrap_mean_ci95(
    values: &[f64],
    resamples: usize,
    rng: &mut impl Rng,
) -> Option<[f64; 2]> {
    if values.is_empty() || resamples == 0 {
        return None;
    }
    let n = values.len();
    let mut resample = vec![0.0; n];
    let means: Vec<f64> = (0..resamples)
        .map(|_| {
            for slot in resample.iter_mut() {
                *slot = values[rng.random_range(0..n)];
            }
            resample.iter().mean()
        })
        .collect();
    let mut means = Data::new(means);
    Some([means.quantile(0.025), means.quantile(0.975)])
}

/// [`Summary`] of `values`, the interval from [`bootstrap_mean_ci95`] with `resamples` B;
/// `None` for n < 2 (no sample standard deviation) or B = 0. Zero variance is a value:
/// std 0 and ci95 [mean, mean].
pub fn summarize(values: &[f64], resamples: usize, rng: &mut impl Rng) -> Option<Summary> {
    Some(Summary {
        n: values.len(),
        mean: mean(values)?,
        std: sample_std(values)?,
        ci95: bootstrap_mean_ci95(values, resamples, rng)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn uniform_sample(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
        (0..n).map(|_| rng.random::<f64>()).collect()
    }

    #[test]
    fn the_median_of_an_even_count_is_the_mean_of_the_middle_two() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&[]), None);
    }

    #[test]
    fn mean_std_and_success_rate_by_hand() {
        // Mean 40 / 8 = 5; Σ (v − 5)² = 9 + 1 + 1 + 1 + 0 + 0 + 4 + 16 = 32, std = √(32 / 7).
        let values = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert_eq!(mean(&values), Some(5.0));
        assert!((sample_std(&values).unwrap() - (32.0f64 / 7.0).sqrt()).abs() < 1e-14);
        assert_eq!(success_rate(&[true, false, true, true]), Some(0.75));
        assert_eq!(mean(&[]), None);
        assert_eq!(sample_std(&[1.0]), None);
        assert_eq!(success_rate(&[]), None);
    }

    #[test]
    fn bootstrap_is_deterministic_and_contains_the_mean() {
        let mut data_rng = ChaCha8Rng::seed_from_u64(1);
        let values = uniform_sample(&mut data_rng, 30);
        let first = bootstrap_mean_ci95(&values, 2000, &mut ChaCha8Rng::seed_from_u64(5)).unwrap();
        let again = bootstrap_mean_ci95(&values, 2000, &mut ChaCha8Rng::seed_from_u64(5)).unwrap();
        let other = bootstrap_mean_ci95(&values, 2000, &mut ChaCha8Rng::seed_from_u64(6)).unwrap();
        assert_eq!(first, again);
        assert_ne!(first, other);
        let sample_mean = mean(&values).unwrap();
        assert!(first[0] < sample_mean && sample_mean < first[1]);
    }

    #[test]
    fn bootstrap_width_shrinks_with_n_like_the_standard_error() {
        let mut data_rng = ChaCha8Rng::seed_from_u64(2);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let width = |values: &[f64], rng: &mut ChaCha8Rng| {
            let [lo, hi] = bootstrap_mean_ci95(values, 4000, rng).unwrap();
            hi - lo
        };
        let small = uniform_sample(&mut data_rng, 10);
        let large = uniform_sample(&mut data_rng, 1000);
        let (small_width, large_width) = (width(&small, &mut rng), width(&large, &mut rng));
        // 100× the data: about a tenth of the width.
        assert!(large_width < 0.2 * small_width);
        // And close to the normal interval 2 · 1.96 · s / √n (within 10%).
        let normal_width = 2.0 * 1.96 * sample_std(&large).unwrap() / 1000f64.sqrt();
        assert!((large_width / normal_width - 1.0).abs() < 0.1);
    }

    #[test]
    fn summary_edge_cases() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        assert_eq!(summarize(&[0.3], 100, &mut rng), None);
        assert_eq!(summarize(&[0.3, 0.5], 0, &mut rng), None);
        assert_eq!(
            summarize(&[0.4, 0.4, 0.4], 100, &mut rng),
            Some(Summary {
                n: 3,
                mean: 0.4,
                std: 0.0,
                ci95: [0.4, 0.4]
            })
        );
    }
}

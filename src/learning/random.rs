//! Randomness from seeded ChaCha8 generators passed in, never libtorch's global one: the same
//! seed gives the same numbers on every device, and a generator's position can be saved in a
//! checkpoint and restored.

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tch::{Device, Kind, Tensor};

/// Independent streams of one seed, one per use.
#[derive(Debug, Clone, Copy)]
pub enum Stream {
    /// Initial weights.
    Weights = 0,
    /// Which demos are held out.
    Split = 1,
    /// Batches, diffusion steps, noise and goal masks of training.
    Batches = 2,
    /// Validation noise (reseeded at every validation, so it never moves `Batches`).
    Validation = 3,
}

/// A generator for `stream` of `seed`.
pub fn generator(seed: u64, stream: Stream) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream as u64);
    rng
}

/// A tensor of standard normal values (Box–Muller on ChaCha8 draws), row-major.
pub fn gaussian(rng: &mut ChaCha8Rng, shape: &[i64], kind: Kind, device: Device) -> Tensor {
    let count: i64 = shape.iter().product();
    let count = count as usize;
    let mut values = Vec::with_capacity(count + 1);
    while values.len() < count {
        // u₁ ∈ (0, 1] keeps the logarithm finite.
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random::<f64>();
        let radius = (-2.0 * u1.ln()).sqrt();
        let angle = std::f64::consts::TAU * u2;
        values.push(radius * angle.cos());
        values.push(radius * angle.sin());
    }
    values.truncate(count);
    Tensor::from_slice(&values)
        .reshape(shape)
        .to_kind(kind)
        .to_device(device)
}

/// `count` indices drawn with replacement from the weights `probabilities` (any positive
/// scale), by inverting their cumulative sum at uniform draws of `rng`.
pub fn multinomial(probabilities: &[f64], count: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let mut cumulative = Vec::with_capacity(probabilities.len());
    let mut total = 0.0;
    for &p in probabilities {
        total += p;
        cumulative.push(total);
    }
    (0..count)
        .map(|_| {
            let u = rng.random::<f64>() * total;
            cumulative
                .partition_point(|&c| c <= u)
                .min(probabilities.len() - 1)
        })
        .collect()
}

/// A tensor of values uniform in [low, high), row-major.
pub fn uniform(
    rng: &mut ChaCha8Rng,
    shape: &[i64],
    [low, high]: [f64; 2],
    kind: Kind,
    device: Device,
) -> Tensor {
    let count: i64 = shape.iter().product();
    let values: Vec<f64> = (0..count).map(|_| rng.random_range(low..high)).collect();
    Tensor::from_slice(&values)
        .reshape(shape)
        .to_kind(kind)
        .to_device(device)
}

/// Dropout with its mask drawn from `rng`: each element kept unless its random byte falls
/// below round(256 p) (so p is rounded to a multiple of 1/256: 0.1 drops 26/256), the kept ones
/// scaled by 256 / (256 − round(256 p)). Without a generator (evaluation), `x` itself.
pub fn dropout(x: &Tensor, p: f64, rng: Option<&mut ChaCha8Rng>) -> Tensor {
    let threshold = (256.0 * p).round() as i64;
    let Some(rng) = rng.filter(|_| threshold > 0) else {
        return x.shallow_clone();
    };
    let mut bytes = vec![0u8; x.numel()];
    rng.fill_bytes(&mut bytes);
    let keep = Tensor::from_slice(&bytes)
        .to_device(x.device())
        .reshape(x.size())
        .ge(threshold)
        .to_kind(x.kind());
    x * keep * (256.0 / (256 - threshold) as f64)
}

/// The generator's full state: seed (32 bytes), stream (8), word position (16), little-endian.
pub fn state_bytes(rng: &ChaCha8Rng) -> Vec<u8> {
    let mut bytes = rng.get_seed().to_vec();
    bytes.extend(rng.get_stream().to_le_bytes());
    bytes.extend(rng.get_word_pos().to_le_bytes());
    bytes
}

/// The generator [`state_bytes`] describes; `None` if the bytes are not 56 long.
pub fn from_state_bytes(bytes: &[u8]) -> Option<ChaCha8Rng> {
    if bytes.len() != 56 {
        return None;
    }
    let seed: [u8; 32] = bytes[..32].try_into().ok()?;
    let stream = u64::from_le_bytes(bytes[32..40].try_into().ok()?);
    let word_pos = u128::from_le_bytes(bytes[40..56].try_into().ok()?);
    let mut rng = ChaCha8Rng::from_seed(seed);
    rng.set_stream(stream);
    rng.set_word_pos(word_pos);
    Some(rng)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn multinomial_draws_in_proportion_and_never_a_zero_weight() {
        let mut rng = generator(4, Stream::Batches);
        let draws = multinomial(&[1.0, 0.0, 3.0], 4000, &mut rng);
        let ones = draws.iter().filter(|&&i| i == 0).count();
        assert!(!draws.contains(&1));
        // Binomial(4000, 1/4): 1000 ± 27.
        assert!((900..=1100).contains(&ones), "{ones}");
    }

    #[test]
    fn a_restored_generator_continues_the_same_sequence() {
        let mut rng = generator(7, Stream::Batches);
        let _: Vec<u64> = (0..13).map(|_| rng.random()).collect();
        let mut restored = from_state_bytes(&state_bytes(&rng)).unwrap();
        let a: Vec<u64> = (0..5).map(|_| rng.random()).collect();
        let b: Vec<u64> = (0..5).map(|_| restored.random()).collect();
        assert_eq!(a, b);
    }

    #[test]
    fn gaussian_values_have_unit_moments() {
        let mut rng = generator(1, Stream::Validation);
        let x = gaussian(&mut rng, &[200, 100], Kind::Double, Device::Cpu);
        let mean = x.mean(Kind::Double).double_value(&[]);
        let variance = x.var(true).double_value(&[]);
        // 20 000 samples: standard error of the mean 0.007, of the variance 0.01.
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((variance - 1.0).abs() < 0.04, "{variance}");
    }
}

//! The noise schedule and the reverse steps, as diffusers' `DDPMScheduler` and `DDIMScheduler`
//! (the 0.11 line Diffusion Policy pins) compute them for its configuration:
//! `squaredcos_cap_v2` betas, ε-prediction, `fixed_small` variance, clipped samples (range 1).
//!
//! ```text
//! ᾱ(s) = cos²((s + 0.008)/1.008 · π/2),  β_k = min(1 − ᾱ((k+1)/K)/ᾱ(k/K), 0.999),  ᾱ_k = Π_{j≤k} (1 − β_j)
//! forward:   x_k = √ᾱ_k x_0 + √(1 − ᾱ_k) ε
//! x̂_0 = clip((x_k − √(1 − ᾱ_k) ε̂) / √ᾱ_k, −1, 1)
//! DDPM:      x_{k−1} = √ᾱ_{k−1} β_k / (1 − ᾱ_k) · x̂_0 + √(1 − β_k) (1 − ᾱ_{k−1}) / (1 − ᾱ_k) · x_k + σ_k z,
//!            σ_k² = max((1 − ᾱ_{k−1}) / (1 − ᾱ_k) · β_k, 1e−20), no noise at k = 0, ᾱ_{−1} = 1
//! DDIM:      x_prev = √ᾱ_prev x̂_0 + √(1 − ᾱ_prev − σ²) ε + σ z,  σ = η √((1 − ᾱ_prev)/(1 − ᾱ_k) · (1 − ᾱ_k/ᾱ_prev)),
//!            steps k = i·⌊K/n⌋ descending, ᾱ_prev = 1 past 0 (`set_alpha_to_one`);
//!            ε the network's ε̂ (diffusers' `use_clipped_model_output=False`, the default), or
//!            re-derived from the clipped x̂_0, ε = (x_k − √ᾱ_k x̂_0)/√(1 − ᾱ_k) (Glide; `True`),
//!            or x̂_0 not clipped at all ([`DdimClip`])
//! ```
//!
//! The tables are computed in f64; tensors keep their own kind.

use tch::Tensor;

/// β_k, ᾱ_k for k = 0..K.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseSchedule {
    betas: Vec<f64>,
    alphas_cumprod: Vec<f64>,
}

/// The largest β, as diffusers caps it.
const MAX_BETA: f64 = 0.999;

impl NoiseSchedule {
    /// `squaredcos_cap_v2` (Nichol & Dhariwal's cosine schedule) over `steps` diffusion steps.
    pub fn squaredcos_cap_v2(steps: usize) -> Self {
        let alpha_bar = |s: f64| {
            ((s + 0.008) / 1.008 * std::f64::consts::FRAC_PI_2)
                .cos()
                .powi(2)
        };
        let betas: Vec<f64> = (0..steps)
            .map(|k| {
                let (now, next) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
                (1.0 - alpha_bar(next) / alpha_bar(now)).min(MAX_BETA)
            })
            .collect();
        let alphas_cumprod = betas
            .iter()
            .scan(1.0, |product, beta| {
                *product *= 1.0 - beta;
                Some(*product)
            })
            .collect();
        Self {
            betas,
            alphas_cumprod,
        }
    }

    /// K, the number of diffusion steps.
    pub fn steps(&self) -> usize {
        self.betas.len()
    }

    pub fn betas(&self) -> &[f64] {
        &self.betas
    }

    /// ᾱ_k.
    pub fn alphas_cumprod(&self) -> &[f64] {
        &self.alphas_cumprod
    }

    /// ᾱ_{k−1}, 1 before the first step.
    fn alpha_cumprod_before(&self, k: usize) -> f64 {
        if k == 0 {
            1.0
        } else {
            self.alphas_cumprod[k - 1]
        }
    }

    /// σ_k² of `fixed_small`: the posterior variance (1 − ᾱ_{k−1}) / (1 − ᾱ_k) · β_k, at least 1e−20.
    pub fn posterior_variance(&self, k: usize) -> f64 {
        let a_t = self.alphas_cumprod[k];
        ((1.0 - self.alpha_cumprod_before(k)) / (1.0 - a_t) * self.betas[k]).max(1e-20)
    }

    /// x_k = √ᾱ_k x_0 + √(1 − ᾱ_k) ε, per sample: x0 and noise (B, ...), `steps` B values.
    pub fn add_noise(&self, x0: &Tensor, noise: &Tensor, steps: &[i64]) -> Tensor {
        let per_sample = |f: &dyn Fn(f64) -> f64| {
            let values: Vec<f64> = steps
                .iter()
                .map(|&k| f(self.alphas_cumprod[k as usize]))
                .collect();
            let mut shape = vec![steps.len() as i64];
            shape.extend(std::iter::repeat_n(1, x0.dim() - 1));
            Tensor::from_slice(&values)
                .to_kind(x0.kind())
                .to_device(x0.device())
                .reshape(shape)
        };
        per_sample(&|a| a.sqrt()) * x0 + per_sample(&|a| (1.0 - a).sqrt()) * noise
    }

    /// x̂_0 from x_k and the predicted noise, not clipped.
    fn unclipped_original(&self, x_t: &Tensor, epsilon: &Tensor, k: usize) -> Tensor {
        let a_t = self.alphas_cumprod[k];
        (x_t - epsilon * (1.0 - a_t).sqrt()) / a_t.sqrt()
    }

    /// x̂_0 from x_k and the predicted noise, clipped to [−1, 1].
    fn predicted_original(&self, x_t: &Tensor, epsilon: &Tensor, k: usize) -> Tensor {
        self.unclipped_original(x_t, epsilon, k).clamp(-1.0, 1.0)
    }

    /// One reverse DDPM step x_k → x_{k−1}; `noise` (the shape of x_k, standard normal) is
    /// used for k > 0 only.
    pub fn ddpm_step(&self, x_t: &Tensor, epsilon: &Tensor, k: usize, noise: &Tensor) -> Tensor {
        let (a_t, a_prev, beta) = (
            self.alphas_cumprod[k],
            self.alpha_cumprod_before(k),
            self.betas[k],
        );
        let x0 = self.predicted_original(x_t, epsilon, k);
        let mean = x0 * (a_prev.sqrt() * beta / (1.0 - a_t))
            + x_t * ((1.0 - beta).sqrt() * (1.0 - a_prev) / (1.0 - a_t));
        if k == 0 {
            mean
        } else {
            mean + noise * self.posterior_variance(k).sqrt()
        }
    }

    /// σ² of a DDIM step from k to `previous` at η = 1: (1 − ᾱ_prev)/(1 − ᾱ_k) · (1 − ᾱ_k/ᾱ_prev)
    /// (0 past step 0, where ᾱ_prev = 1).
    pub fn ddim_variance(&self, k: usize, previous: Option<usize>) -> f64 {
        let a_t = self.alphas_cumprod[k];
        let a_prev = previous.map_or(1.0, |p| self.alphas_cumprod[p]);
        (1.0 - a_prev) / (1.0 - a_t) * (1.0 - a_t / a_prev)
    }

    /// One DDIM step from k to `previous` (`None`: past step 0, ᾱ = 1) with stochasticity η and
    /// the clipping `clip`; `noise` (standard normal, the shape of x_k) is used only where
    /// σ = η √[`Self::ddim_variance`] is not zero.
    pub fn ddim_step(
        &self,
        x_t: &Tensor,
        epsilon: &Tensor,
        (k, previous): (usize, Option<usize>),
        (eta, clip): (f64, DdimClip),
        noise: Option<&Tensor>,
    ) -> Tensor {
        let a_t = self.alphas_cumprod[k];
        let a_prev = previous.map_or(1.0, |p| self.alphas_cumprod[p]);
        let (x0, direction) = match clip {
            DdimClip::RawEpsilon => (
                self.predicted_original(x_t, epsilon, k),
                epsilon.shallow_clone(),
            ),
            DdimClip::RederivedEpsilon => {
                let x0 = self.predicted_original(x_t, epsilon, k);
                let rederived = (x_t - &x0 * a_t.sqrt()) / (1.0 - a_t).sqrt();
                (x0, rederived)
            }
            DdimClip::Off => (
                self.unclipped_original(x_t, epsilon, k),
                epsilon.shallow_clone(),
            ),
        };
        let sigma = if eta > 0.0 {
            eta * self.ddim_variance(k, previous).sqrt()
        } else {
            0.0
        };
        let deterministic = x0 * a_prev.sqrt() + direction * (1.0 - a_prev - sigma * sigma).sqrt();
        match noise {
            Some(noise) if sigma > 0.0 => deterministic + noise * sigma,
            _ => deterministic,
        }
    }
}

/// What a DDIM step does with the clipping of x̂_0 (`guidance.ddim_clip`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DdimClip {
    /// Clip x̂_0 to [−1, 1], keep the network's ε̂ for the step's direction: diffusers' DDIM
    /// with `clip_sample` (`use_clipped_model_output=False`), as Diffusion Policy samples.
    #[default]
    RawEpsilon,
    /// Clip x̂_0 and re-derive ε from it, so that x̂_0 and ε describe the same x_k (Glide;
    /// diffusers' `use_clipped_model_output=True`).
    RederivedEpsilon,
    /// No clipping: x̂_0 and ε̂ as the network predicts them.
    Off,
}

impl DdimClip {
    pub fn is_default(&self) -> bool {
        *self == DdimClip::default()
    }

    /// The setting's name in a study file.
    pub fn name(&self) -> &'static str {
        match self {
            DdimClip::RawEpsilon => "raw-epsilon",
            DdimClip::RederivedEpsilon => "rederived-epsilon",
            DdimClip::Off => "off",
        }
    }
}

/// Which reverse process samples an action chunk.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Sampler {
    /// Every one of the K training steps, stochastic (Diffusion Policy's choice).
    Ddpm,
    /// `steps` DDIM steps, k = i·⌊K/steps⌋, with stochasticity η ∈ [0, 1] (0: deterministic)
    /// and the clipping `clip`.
    Ddim {
        steps: usize,
        eta: f64,
        clip: DdimClip,
    },
}

impl Sampler {
    /// Diffusion Policy's DDIM: `steps` deterministic steps (η = 0), x̂_0 clipped, ε̂ raw.
    pub fn ddim(steps: usize) -> Self {
        Sampler::Ddim {
            steps,
            eta: 0.0,
            clip: DdimClip::RawEpsilon,
        }
    }

    /// The diffusion steps visited, from the noisiest down, each with the step that follows it.
    pub fn timesteps(&self, schedule: &NoiseSchedule) -> Vec<(usize, Option<usize>)> {
        let (count, stride) = match *self {
            Sampler::Ddpm => (schedule.steps(), 1),
            Sampler::Ddim { steps, .. } => {
                let count = steps.clamp(1, schedule.steps());
                (count, schedule.steps() / count)
            }
        };
        (0..count)
            .rev()
            .map(|i| (i * stride, i.checked_sub(1).map(|p| p * stride)))
            .collect()
    }

    /// One reverse step from k; `noise` is drawn only for a stochastic step: DDPM's with k > 0,
    /// DDIM's with η > 0 and a step after it.
    pub fn step(
        &self,
        schedule: &NoiseSchedule,
        x_t: &Tensor,
        epsilon: &Tensor,
        (k, previous): (usize, Option<usize>),
        noise: impl FnOnce() -> Tensor,
    ) -> Tensor {
        match *self {
            Sampler::Ddpm if k > 0 => schedule.ddpm_step(x_t, epsilon, k, &noise()),
            Sampler::Ddpm => schedule.ddpm_step(x_t, epsilon, k, &x_t.zeros_like()),
            Sampler::Ddim { eta, clip, .. } => {
                let noise = (eta > 0.0 && previous.is_some()).then(noise);
                schedule.ddim_step(x_t, epsilon, (k, previous), (eta, clip), noise.as_ref())
            }
        }
    }
}

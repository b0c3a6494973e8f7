//! The optimization pieces of Diffusion Policy's training, written out so that their state can
//! be saved and restored exactly: PyTorch's AdamW, diffusers' cosine schedule with warm-up and
//! diffusion_policy's `EMAModel`.

use tch::Tensor;

/// PyTorch's `torch.optim.AdamW` (decoupled weight decay, bias-corrected moments):
///
/// ```text
/// θ ← θ (1 − η λ);  m ← β₁ m + (1 − β₁) g;  v ← β₂ v + (1 − β₂) g²
/// θ ← θ − η / (1 − β₁ᵗ) · m / (√v / √(1 − β₂ᵗ) + ε)
/// ```
#[derive(Debug)]
pub struct AdamW {
    /// m and v of each parameter, in the order of the parameters passed to [`AdamW::step`].
    pub exp_avg: Vec<Tensor>,
    pub exp_avg_sq: Vec<Tensor>,
    /// t, the steps taken.
    pub steps: i64,
    pub betas: [f64; 2],
    pub eps: f64,
    pub weight_decay: f64,
}

impl AdamW {
    /// Zero moments shaped like `parameters`.
    pub fn new(parameters: &[Tensor], betas: [f64; 2], weight_decay: f64) -> Self {
        Self {
            exp_avg: parameters.iter().map(Tensor::zeros_like).collect(),
            exp_avg_sq: parameters.iter().map(Tensor::zeros_like).collect(),
            steps: 0,
            betas,
            eps: 1e-8,
            weight_decay,
        }
    }

    /// One update of every parameter from its gradient, at learning rate `lr`.
    pub fn step(&mut self, parameters: &[Tensor], lr: f64) {
        self.step_decaying(parameters, lr, None);
    }

    /// [`AdamW::step`] with weight decay on the parameters `decayed` marks only (all when
    /// `None`): PyTorch's two parameter groups, one with `weight_decay` and one without.
    pub fn step_decaying(&mut self, parameters: &[Tensor], lr: f64, decayed: Option<&[bool]>) {
        self.steps += 1;
        let [beta1, beta2] = self.betas;
        let correction1 = 1.0 - beta1.powi(self.steps as i32);
        let correction2_sqrt = (1.0 - beta2.powi(self.steps as i32)).sqrt();
        tch::no_grad(|| {
            for (index, ((parameter, m), v)) in parameters
                .iter()
                .zip(&mut self.exp_avg)
                .zip(&mut self.exp_avg_sq)
                .enumerate()
            {
                let gradient = parameter.grad();
                if !gradient.defined() {
                    continue;
                }
                let mut parameter = parameter.shallow_clone();
                if decayed.is_none_or(|decayed| decayed[index]) {
                    let _ = parameter.g_mul_scalar_(1.0 - lr * self.weight_decay);
                }
                let _ = m.lerp_(&gradient, 1.0 - beta1);
                let _ = v.g_mul_scalar_(beta2);
                let _ = v.addcmul_(&gradient, &(&gradient * (1.0 - beta2)));
                let denominator = v.sqrt() / correction2_sqrt + self.eps;
                let _ = parameter.addcdiv_(&(&*m * (-lr / correction1)), &denominator);
            }
        });
    }
}

/// PyTorch's `clip_grad_norm_`: when the gradients' total L2 norm exceeds `max_norm`, every
/// gradient is scaled by max_norm / (norm + 1e-6). Returns the norm before clipping.
pub fn clip_grad_norm(parameters: &[Tensor], max_norm: f64) -> f64 {
    let gradients: Vec<Tensor> = parameters
        .iter()
        .map(Tensor::grad)
        .filter(Tensor::defined)
        .collect();
    let norm = gradients
        .iter()
        .map(|g| {
            g.to_kind(tch::Kind::Double)
                .square()
                .sum(tch::Kind::Double)
                .double_value(&[])
        })
        .sum::<f64>()
        .sqrt();
    let coefficient = max_norm / (norm + 1e-6);
    if coefficient < 1.0 {
        tch::no_grad(|| {
            for gradient in &gradients {
                let _ = gradient.shallow_clone().g_mul_scalar_(coefficient);
            }
        });
    }
    norm
}

/// diffusers' `get_cosine_schedule_with_warmup` (half a cycle): the learning rate factor at
/// optimizer step `step` (0-based), linear from 0 over `warmup`, then ½(1 + cos πp) with p the
/// fraction of the remaining steps done.
pub fn cosine_with_warmup(step: usize, warmup: usize, total: usize) -> f64 {
    if step < warmup {
        return step as f64 / warmup.max(1) as f64;
    }
    let progress = (step - warmup) as f64 / (total.saturating_sub(warmup)).max(1) as f64;
    (0.5 * (1.0 + (std::f64::consts::PI * progress).cos())).max(0.0)
}

/// diffusion_policy's `EMAModel` decay before its `optimization_step`-th update (0-based):
/// 0 for the first two, then 1 − (1 + n)^(−power) with n = step − 1, at most `max_decay`.
pub fn ema_decay(optimization_step: usize, power: f64, max_decay: f64) -> f64 {
    let n = optimization_step.saturating_sub(1);
    if n == 0 {
        return 0.0;
    }
    (1.0 - (1.0 + n as f64).powf(-power)).clamp(0.0, max_decay)
}

/// θ_ema ← d θ_ema + (1 − d) θ for each pair.
pub fn ema_update(ema: &[Tensor], parameters: &[Tensor], decay: f64) {
    tch::no_grad(|| {
        for (average, parameter) in ema.iter().zip(parameters) {
            let mut average = average.shallow_clone();
            let _ = average.g_mul_scalar_(decay);
            let _ = average.g_add_(&(parameter * (1.0 - decay)));
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedules_match_their_definitions() {
        assert_eq!(cosine_with_warmup(0, 10, 110), 0.0);
        assert_eq!(cosine_with_warmup(5, 10, 110), 0.5);
        assert_eq!(cosine_with_warmup(10, 10, 110), 1.0);
        assert!((cosine_with_warmup(60, 10, 110) - 0.5).abs() < 1e-15);
        assert!(cosine_with_warmup(110, 10, 110).abs() < 1e-15);
        assert_eq!(ema_decay(0, 0.75, 0.9999), 0.0);
        assert_eq!(ema_decay(1, 0.75, 0.9999), 0.0);
        // n = 1: 1 − 2^(−3/4).
        assert!((ema_decay(2, 0.75, 0.9999) - (1.0 - 2f64.powf(-0.75))).abs() < 1e-15);
        assert_eq!(ema_decay(100_000_000, 0.75, 0.9999), 0.9999);
    }

    /// PyTorch, for the numbers below:
    /// ```python
    /// p = torch.tensor([1.0, -2.0], dtype=torch.float64, requires_grad=True)
    /// opt = torch.optim.AdamW([p], lr=0.1, betas=(0.9, 0.99), weight_decay=0.01)
    /// for g in ([0.5, -1.0], [0.25, 2.0]):
    ///     p.grad = torch.tensor(g, dtype=torch.float64); opt.step()
    /// print(p.tolist())  # [0.8047562041857672, -1.9326627721016054]
    /// ```
    #[test]
    fn adamw_matches_pytorch() {
        let parameter = Tensor::from_slice(&[1.0f64, -2.0]).set_requires_grad(true);
        let mut optimizer = AdamW::new(std::slice::from_ref(&parameter), [0.9, 0.99], 0.01);
        for gradient in [[0.5, -1.0], [0.25, 2.0]] {
            let mut grad = parameter.grad();
            if !grad.defined() {
                (&parameter * 0.0).sum(tch::Kind::Double).backward();
                grad = parameter.grad();
            }
            tch::no_grad(|| grad.copy_(&Tensor::from_slice(&gradient)));
            optimizer.step(std::slice::from_ref(&parameter), 0.1);
        }
        let values: Vec<f64> = Vec::try_from(parameter.detach()).unwrap();
        let expected = [0.8047562041857672, -1.9326627721016054];
        for (a, b) in values.iter().zip(expected) {
            assert!((a - b).abs() < 1e-12, "{values:?}");
        }
    }
}

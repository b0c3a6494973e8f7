//! `legible bench diffusion`: the learned arms' two hot loops, each against its peer in the
//! same process (one libtorch, the same threads and load):
//!
//! - one training step (forward, MSE, backward, AdamW) of the study's ConditionalUnet1D at a
//!   batch, in Rust through tch and in PyTorch from Python (`python/bench_diffusion.py`);
//! - one guided chunk of K DDPM steps for E environments, the three conditionings of Eq. 6 in
//!   one batched call (3E rows) against three separate calls of E rows.

use std::time::Instant;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use tch::{Device, Kind, Reduction, Tensor};

use crate::diffusion::data::{OBSERVATION_DIM, global_condition};
use crate::diffusion::optim::AdamW;
use crate::diffusion::random::gaussian;
use crate::diffusion::train::network_config;
use crate::diffusion::{
    Conditioning, DiffusionError, Guidance, Network, Noise, NoiseSchedule, Sampler, UnetConfig,
    sample_chunk,
};
use crate::engine::interpreter::{import, with_python};
use crate::settings::TrainingSettings;

/// Medians of the two comparisons.
#[derive(Debug, Clone, Serialize)]
pub struct DiffusionBench {
    pub network: UnetConfig,
    pub parameters: usize,
    pub threads: i32,
    pub batch: usize,
    pub repeats: usize,
    /// Median seconds of one training step.
    pub tch_step_secs: f64,
    pub pytorch_step_secs: f64,
    /// pytorch / tch.
    pub training_speedup: f64,
    pub environments: usize,
    pub diffusion_steps: usize,
    /// Median seconds of one guided chunk.
    pub batched_chunk_secs: f64,
    pub separate_chunk_secs: f64,
    /// separate / batched.
    pub batching_speedup: f64,
}

/// Times `repeats` of each (after one untimed warm-up) on the CPU.
pub fn bench_diffusion(
    settings: &TrainingSettings,
    batch: usize,
    environments: usize,
    repeats: usize,
) -> Result<DiffusionBench, DiffusionError> {
    let config = network_config(settings);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let network = Network::new(&config, Device::Cpu, Kind::Float, &mut rng);
    let horizon = settings.horizon as i64;

    let tch_steps = training_steps(&network, batch as i64, horizon, repeats, &mut rng);
    let pytorch_steps = pytorch_training_steps(&config, batch, settings.horizon, repeats)?;

    let schedule = NoiseSchedule::squaredcos_cap_v2(settings.diffusion_steps);
    let e = environments as i64;
    let observations = gaussian(
        &mut rng,
        &[e, settings.observation_steps as i64, OBSERVATION_DIM as i64],
        Kind::Float,
        Device::Cpu,
    );
    let target = gaussian(
        &mut rng,
        &[e, OBSERVATION_DIM as i64],
        Kind::Float,
        Device::Cpu,
    );
    let opposing = gaussian(
        &mut rng,
        &[e, OBSERVATION_DIM as i64],
        Kind::Float,
        Device::Cpu,
    );
    let conditioning = Conditioning {
        observations: &observations,
        target: &target,
        opposing: Some(&opposing),
    };
    let guidance = Guidance {
        weight: 1.0,
        alpha: 0.5,
    };
    let mut network = network;
    network.freeze();
    let batched = timed(repeats, || {
        let mut noise = ChaCha8Rng::seed_from_u64(1);
        sample_chunk(
            &network,
            &schedule,
            Sampler::Ddpm,
            horizon,
            &conditioning,
            guidance,
            Noise::Shared(&mut noise),
        )
        .map(drop)
    })?;
    let separate = timed(repeats, || {
        separate_passes(&network, &schedule, horizon, &conditioning, guidance);
        Ok(())
    })?;

    let tch_step_secs = median(tch_steps);
    let pytorch_step_secs = median(pytorch_steps);
    let batched_chunk_secs = median(batched);
    let separate_chunk_secs = median(separate);
    Ok(DiffusionBench {
        parameters: network.parameter_count(),
        network: config,
        threads: tch::get_num_threads(),
        batch,
        repeats,
        tch_step_secs,
        pytorch_step_secs,
        training_speedup: pytorch_step_secs / tch_step_secs,
        environments,
        diffusion_steps: settings.diffusion_steps,
        batched_chunk_secs,
        separate_chunk_secs,
        batching_speedup: separate_chunk_secs / batched_chunk_secs,
    })
}

/// Seconds of each training step after one warm-up.
fn training_steps(
    network: &Network,
    batch: i64,
    horizon: i64,
    repeats: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<f64> {
    let input_dim = network.config().input_dim;
    let sample = gaussian(rng, &[batch, horizon, input_dim], Kind::Float, Device::Cpu);
    let noise = gaussian(rng, &[batch, horizon, input_dim], Kind::Float, Device::Cpu);
    let condition = gaussian(
        rng,
        &[batch, network.config().global_cond_dim],
        Kind::Float,
        Device::Cpu,
    );
    let steps = Tensor::from_slice(&(0..batch).map(|i| i % 100).collect::<Vec<i64>>());
    let parameters = network.tensors();
    let mut optimizer = AdamW::new(&parameters, [0.95, 0.999], 1e-6);
    let mut seconds = Vec::new();
    for index in 0..=repeats {
        let started = Instant::now();
        let loss = network
            .forward(&sample, &steps, &condition)
            .mse_loss(&noise, Reduction::Mean);
        for parameter in &parameters {
            parameter.shallow_clone().zero_grad();
        }
        loss.backward();
        optimizer.step(&parameters, 1e-4);
        if index > 0 {
            seconds.push(started.elapsed().as_secs_f64());
        }
    }
    seconds
}

fn pytorch_training_steps(
    config: &UnetConfig,
    batch: usize,
    horizon: usize,
    repeats: usize,
) -> Result<Vec<f64>, DiffusionError> {
    let call = "bench_diffusion.training_step_seconds";
    Ok(with_python(call, |py| {
        let arguments = PyDict::new(py);
        arguments.set_item("input_dim", config.input_dim)?;
        arguments.set_item("global_cond_dim", config.global_cond_dim)?;
        arguments.set_item("diffusion_step_embed_dim", config.diffusion_step_embed_dim)?;
        arguments.set_item("down_dims", config.down_dims.clone())?;
        arguments.set_item("kernel_size", config.kernel_size)?;
        arguments.set_item("n_groups", config.n_groups)?;
        import(py, "bench_diffusion")?
            .call_method1(
                "training_step_seconds",
                (arguments, batch, horizon, repeats, 1),
            )?
            .extract()
    })?)
}

/// ε̄ from three network calls of E rows per step: what one batched call replaces.
fn separate_passes(
    network: &Network,
    schedule: &NoiseSchedule,
    horizon: i64,
    conditioning: &Conditioning<'_>,
    guidance: Guidance,
) {
    let observations = conditioning.observations;
    let conditions = [
        global_condition(observations, Some(conditioning.target)),
        global_condition(observations, conditioning.opposing),
        global_condition(observations, None),
    ];
    let coefficients = guidance.coefficients();
    let batch = observations.size()[0];
    let shape = [batch, horizon, network.config().input_dim];
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    tch::no_grad(|| {
        let mut x = gaussian(&mut rng, &shape, Kind::Float, Device::Cpu);
        for (k, previous) in Sampler::Ddpm.timesteps(schedule) {
            let steps = Tensor::full([batch], k as i64, (Kind::Int64, Device::Cpu));
            let mut epsilon = x.zeros_like();
            for (condition, coefficient) in conditions.iter().zip(coefficients) {
                epsilon += network.forward(&x, &steps, condition) * coefficient;
            }
            x = Sampler::Ddpm.step(schedule, &x, &epsilon, (k, previous), || {
                gaussian(&mut rng, &shape, Kind::Float, Device::Cpu)
            });
        }
    });
}

/// Seconds of each of `repeats` runs of `body` after one warm-up.
fn timed(
    repeats: usize,
    mut body: impl FnMut() -> Result<(), DiffusionError>,
) -> Result<Vec<f64>, DiffusionError> {
    let mut seconds = Vec::new();
    for index in 0..=repeats {
        let started = Instant::now();
        body()?;
        if index > 0 {
            seconds.push(started.elapsed().as_secs_f64());
        }
    }
    Ok(seconds)
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// The two comparisons as a table.
pub fn format_table(bench: &DiffusionBench) -> String {
    format!(
        "ConditionalUnet1D {:?}, {} parameters, {} libtorch threads, medians of {}\n\
         training step, batch {:>4}   tch {:>8.1} ms   PyTorch {:>8.1} ms   PyTorch/tch {:.2}\n\
         guided chunk, {} envs × {} DDPM steps   one 3E-row call {:>7.2} s   three E-row calls {:>7.2} s   ratio {:.2}\n",
        bench.network.down_dims,
        bench.parameters,
        bench.threads,
        bench.repeats,
        bench.batch,
        1e3 * bench.tch_step_secs,
        1e3 * bench.pytorch_step_secs,
        bench.training_speedup,
        bench.environments,
        bench.diffusion_steps,
        bench.batched_chunk_secs,
        bench.separate_chunk_secs,
        bench.batching_speedup,
    )
}

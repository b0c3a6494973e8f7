//! `legible bench diffusion`: the learned arms' two hot loops, each against its peer in the
//! same process (one libtorch, the same threads and load):
//!
//! - one training step (forward, MSE, backward, AdamW) of the study's ConditionalUnet1D at a
//!   batch, in Rust through tch and in PyTorch from Python (`python/bench_diffusion.py`), and
//!   in PyTorch with the forward in bfloat16 (`torch.autocast("cpu")`), with whether the CPU
//!   has bf16 instructions (`avx512_bf16` or `amx_bf16` in `/proc/cpuinfo`);
//! - one guided chunk of K DDPM steps for E environments, the conditionings of Eq. 6 in one
//!   batched call against three separate calls of E rows per step (the paper's code's way), both
//!   in this crate and in PyTorch from Python (`bench_diffusion.GuidedChunk`), at two
//!   settings: α = 0.5, where all three terms weigh (3E rows), and the paper's α = 1, where
//!   ε(∅)'s coefficient (1 − α) w is zero and the batched call leaves it out (2E rows).
//!
//! The sides of a comparison take turns, one repetition each per round (which one goes first
//! rotates), after two untimed rounds: this machine's speed drifts by ±20% over a minute,
//! and timing one side's repetitions after the other's measured the drift, not the code.

use std::time::Instant;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use tch::{Device, Kind, Reduction, Tensor};

use crate::diffusion::train::network_config;
use crate::diffusion::{
    Conditioning, Guidance, Network, Noise, NoiseSchedule, NullGoal, Sampler, UnetConfig,
    sample_chunk,
};
use crate::engine::interpreter::{import, with_python};
use crate::learning::LearningError;
use crate::learning::data::global_condition;
use crate::learning::optim::AdamW;
use crate::learning::random::gaussian;
use crate::settings::TrainingSettings;

/// Medians of the two comparisons.
#[derive(Debug, Clone, Serialize)]
pub struct DiffusionBench {
    pub network: UnetConfig,
    pub parameters: usize,
    pub threads: i32,
    pub batch: usize,
    pub repeats: usize,
    /// One training step, in Rust through tch.
    pub tch_step: StepPhases,
    /// The same step in PyTorch from Python.
    pub pytorch_step: StepPhases,
    /// PyTorch's total / tch's total.
    pub training_speedup: f64,
    /// GFLOP of one training step by the network's layers
    /// ([`UnetConfig::training_step_flops`]).
    pub step_gflop: f64,
    /// The same step's GFLOP by PyTorch's `FlopCounterMode` (`bench_diffusion.flops`), which
    /// skips the first convolution's input gradient.
    pub pytorch_counted_step_gflop: f64,
    /// step_gflop over tch's median step time.
    pub tch_gflops: f64,
    /// step_gflop over PyTorch's median step time.
    pub pytorch_gflops: f64,
    /// This CPU's nominal and measured peak.
    pub peak: super::peak::CpuPeak,
    /// The PyTorch step with its forward under bf16 autocast.
    pub pytorch_bf16_step: StepPhases,
    /// PyTorch fp32's total / PyTorch bf16's total.
    pub bf16_speedup: f64,
    /// The CPU's bf16 instruction sets (`avx512_bf16`, `amx_bf16`), empty without.
    pub bf16_instructions: Vec<String>,
    pub environments: usize,
    pub diffusion_steps: usize,
    /// w = 1, α = 0.5: three weighted conditionings.
    pub three_terms: ChunkBench,
    /// w = 1, α = 1 (the paper's sim setting): ε(∅) weighs nothing.
    pub paper_alpha: ChunkBench,
}

/// Median seconds of a training step and of its phases.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct StepPhases {
    /// Forward and the MSE to the noise.
    pub forward_secs: f64,
    /// Zeroing the gradients and backward.
    pub backward_secs: f64,
    /// The AdamW update.
    pub optimizer_secs: f64,
    /// The whole step (the median of the sums).
    pub total_secs: f64,
}

impl StepPhases {
    /// Medians over steps of [forward, backward, optimizer] seconds.
    fn of(steps: &[[f64; 3]]) -> Self {
        let phase = |index: usize| median(steps.iter().map(|step| step[index]).collect());
        Self {
            forward_secs: phase(0),
            backward_secs: phase(1),
            optimizer_secs: phase(2),
            total_secs: median(steps.iter().map(|step| step.iter().sum()).collect()),
        }
    }
}

/// One guided chunk, batched against three separate passes.
#[derive(Debug, Clone, Serialize)]
pub struct ChunkBench {
    pub guidance: Guidance,
    /// Rows of the batched call: E times the conditionings the sampler computes
    /// ([`Guidance::weighted_terms`]).
    pub batched_rows: usize,
    /// Median seconds of one chunk, one batched call per step.
    pub batched_chunk_secs: f64,
    /// Median seconds of one chunk, three calls of E rows per step.
    pub separate_chunk_secs: f64,
    /// The same in PyTorch from Python.
    pub pytorch_chunk_secs: f64,
    /// separate / batched.
    pub batching_speedup: f64,
    /// PyTorch's separate / batched.
    pub pytorch_speedup: f64,
}

/// Times `repeats` of each side on the CPU, the sides taking turns after two untimed rounds.
/// `observation_dim`, `action_dim`: D_o and D_a of the study's task.
pub fn bench_diffusion(
    settings: &TrainingSettings,
    observation_dim: usize,
    action_dim: usize,
    batch: usize,
    environments: usize,
    repeats: usize,
) -> Result<DiffusionBench, LearningError> {
    let config = network_config(settings, observation_dim, action_dim);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let network = Network::new(&config, Device::Cpu, Kind::Float, &mut rng);
    let horizon = settings.horizon as i64;

    let mut tch_step = TchTrainingStep::new(&network, batch as i64, horizon, &mut rng);
    let pytorch_step = pytorch_training_step(&config, batch, settings.horizon, false)?;
    let pytorch_bf16_step = pytorch_training_step(&config, batch, settings.horizon, true)?;
    let [tch_steps, pytorch_steps, bf16_steps] = in_turn(
        repeats,
        [
            &mut || Ok(tch_step.run()),
            &mut || call_python(&pytorch_step, "bench_diffusion.TrainingStep"),
            &mut || call_python(&pytorch_bf16_step, "bench_diffusion.TrainingStep(bf16)"),
        ],
    )?;
    drop(tch_step);
    let (tch_step, pytorch_step) = (StepPhases::of(&tch_steps), StepPhases::of(&pytorch_steps));
    let pytorch_bf16_step = StepPhases::of(&bf16_steps);
    let step_gflop = config.training_step_flops(batch as i64, horizon) / 1e9;
    let [_, pytorch_counted_step_flops] = pytorch_flops(&config, batch, settings.horizon)?;
    let peak = super::peak::cpu_peak(repeats);

    let schedule = NoiseSchedule::squaredcos_cap_v2(settings.diffusion_steps);
    let e = environments as i64;
    let observations = gaussian(
        &mut rng,
        &[e, settings.observation_steps as i64, observation_dim as i64],
        Kind::Float,
        Device::Cpu,
    );
    let target = gaussian(
        &mut rng,
        &[e, observation_dim as i64],
        Kind::Float,
        Device::Cpu,
    );
    let opposing = gaussian(
        &mut rng,
        &[e, observation_dim as i64],
        Kind::Float,
        Device::Cpu,
    );
    let conditioning = Conditioning {
        observations: &observations,
        target: &target,
        opposing: Some(&opposing),
        null: None,
    };
    let mut network = network;
    network.freeze();
    let chunk = |alpha: f64| -> Result<ChunkBench, LearningError> {
        let guidance = Guidance {
            weight: 1.0,
            alpha,
            null: NullGoal::Training,
        };
        let pytorch = pytorch_chunk(&config, settings, observation_dim, environments, guidance)?;
        let [batched, separate, pytorch] = in_turn(
            repeats,
            [
                &mut || {
                    let mut noise = ChaCha8Rng::seed_from_u64(1);
                    let started = Instant::now();
                    let _chunk = sample_chunk(
                        &network,
                        &schedule,
                        Sampler::Ddpm,
                        horizon,
                        &conditioning,
                        guidance,
                        Noise::Shared(&mut noise),
                    )?;
                    Ok(started.elapsed().as_secs_f64())
                },
                &mut || {
                    let started = Instant::now();
                    separate_passes(&network, &schedule, horizon, &conditioning, guidance);
                    Ok(started.elapsed().as_secs_f64())
                },
                &mut || call_python(&pytorch, "bench_diffusion.GuidedChunk"),
            ],
        )?;
        let batched_chunk_secs = median(batched);
        let (separate_chunk_secs, pytorch_chunk_secs) = (median(separate), median(pytorch));
        Ok(ChunkBench {
            guidance,
            batched_rows: guidance.weighted_terms().len() * environments,
            batched_chunk_secs,
            separate_chunk_secs,
            pytorch_chunk_secs,
            batching_speedup: separate_chunk_secs / batched_chunk_secs,
            pytorch_speedup: pytorch_chunk_secs / batched_chunk_secs,
        })
    };
    let three_terms = chunk(0.5)?;
    let paper_alpha = chunk(1.0)?;

    Ok(DiffusionBench {
        parameters: network.parameter_count(),
        network: config,
        threads: tch::get_num_threads(),
        batch,
        repeats,
        tch_step,
        pytorch_step,
        training_speedup: pytorch_step.total_secs / tch_step.total_secs,
        step_gflop,
        pytorch_counted_step_gflop: pytorch_counted_step_flops / 1e9,
        tch_gflops: step_gflop / tch_step.total_secs,
        pytorch_gflops: step_gflop / pytorch_step.total_secs,
        peak,
        bf16_speedup: pytorch_step.total_secs / pytorch_bf16_step.total_secs,
        pytorch_bf16_step,
        bf16_instructions: bf16_instructions(),
        environments,
        diffusion_steps: settings.diffusion_steps,
        three_terms,
        paper_alpha,
    })
}

/// One training step (forward, MSE to the noise, backward, AdamW) of the crate's network on
/// fixed random data.
struct TchTrainingStep<'a> {
    network: &'a Network,
    sample: Tensor,
    noise: Tensor,
    condition: Tensor,
    steps: Tensor,
    parameters: Vec<Tensor>,
    optimizer: AdamW,
}

impl<'a> TchTrainingStep<'a> {
    fn new(network: &'a Network, batch: i64, horizon: i64, rng: &mut ChaCha8Rng) -> Self {
        let config = network.config();
        let shape = [batch, horizon, config.input_dim];
        let parameters = network.tensors();
        Self {
            network,
            sample: gaussian(rng, &shape, Kind::Float, Device::Cpu),
            noise: gaussian(rng, &shape, Kind::Float, Device::Cpu),
            condition: gaussian(
                rng,
                &[batch, config.global_cond_dim],
                Kind::Float,
                Device::Cpu,
            ),
            steps: Tensor::from_slice(&(0..batch).map(|i| i % 100).collect::<Vec<i64>>()),
            optimizer: AdamW::new(&parameters, [0.95, 0.999], 1e-6),
            parameters,
        }
    }

    /// Seconds of [forward, backward, optimizer].
    fn run(&mut self) -> [f64; 3] {
        let started = Instant::now();
        let loss = self
            .network
            .forward(&self.sample, &self.steps, &self.condition)
            .mse_loss(&self.noise, Reduction::Mean);
        let forward = Instant::now();
        for parameter in &self.parameters {
            parameter.shallow_clone().zero_grad();
        }
        loss.backward();
        let backward = Instant::now();
        self.optimizer.step(&self.parameters, 1e-4);
        [
            (forward - started).as_secs_f64(),
            (backward - forward).as_secs_f64(),
            backward.elapsed().as_secs_f64(),
        ]
    }
}

/// `bench_diffusion.TrainingStep`: the same step in PyTorch; calling it runs one step and
/// returns the seconds of its phases.
fn pytorch_training_step(
    config: &UnetConfig,
    batch: usize,
    horizon: usize,
    bf16: bool,
) -> Result<Py<PyAny>, LearningError> {
    Ok(with_python("bench_diffusion.TrainingStep", |py| {
        Ok(import(py, "bench_diffusion")?
            .getattr("TrainingStep")?
            .call1((config_dict(py, config)?, batch, horizon, bf16))?
            .unbind())
    })?)
}

/// `bench_diffusion.flops`: [forward, training step] FLOPs of the reference network as
/// PyTorch's `FlopCounterMode` counts them.
pub fn pytorch_flops(
    config: &UnetConfig,
    batch: usize,
    horizon: usize,
) -> Result<[f64; 2], LearningError> {
    Ok(with_python("bench_diffusion.flops", |py| {
        import(py, "bench_diffusion")?
            .getattr("flops")?
            .call1((config_dict(py, config)?, batch, horizon))?
            .extract()
            .map_err(Into::into)
    })?)
}

/// The bf16 instruction sets among the CPU's flags (`/proc/cpuinfo`; none where it cannot be
/// read).
fn bf16_instructions() -> Vec<String> {
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let flags = cpuinfo
        .lines()
        .find(|line| line.starts_with("flags"))
        .unwrap_or_default();
    ["avx512_bf16", "amx_bf16"]
        .into_iter()
        .filter(|flag| flags.split_whitespace().any(|word| word == *flag))
        .map(String::from)
        .collect()
}

/// `bench_diffusion.GuidedChunk`: the chunk the paper's code's way, in PyTorch; calling it
/// samples one and returns its seconds.
fn pytorch_chunk(
    config: &UnetConfig,
    settings: &TrainingSettings,
    observation_dim: usize,
    environments: usize,
    guidance: Guidance,
) -> Result<Py<PyAny>, LearningError> {
    Ok(with_python("bench_diffusion.GuidedChunk", |py| {
        let arguments = (
            config_dict(py, config)?,
            environments,
            settings.horizon,
            settings.observation_steps,
            observation_dim,
            settings.diffusion_steps,
            guidance.weight,
            guidance.alpha,
        );
        Ok(import(py, "bench_diffusion")?
            .getattr("GuidedChunk")?
            .call1(arguments)?
            .unbind())
    })?)
}

/// UnetConfig's fields as the Python side's `config`.
fn config_dict<'py>(py: Python<'py>, config: &UnetConfig) -> PyResult<Bound<'py, PyDict>> {
    let arguments = PyDict::new(py);
    arguments.set_item("input_dim", config.input_dim)?;
    arguments.set_item("global_cond_dim", config.global_cond_dim)?;
    arguments.set_item("diffusion_step_embed_dim", config.diffusion_step_embed_dim)?;
    arguments.set_item("down_dims", config.down_dims.clone())?;
    arguments.set_item("kernel_size", config.kernel_size)?;
    arguments.set_item("n_groups", config.n_groups)?;
    Ok(arguments)
}

/// Calls a Python timer object and reads what it returns.
fn call_python<T: for<'a, 'py> FromPyObjectOwned<'py>>(
    timer: &Py<PyAny>,
    call: &str,
) -> Result<T, LearningError> {
    Ok(with_python(call, |py| {
        timer.bind(py).call0()?.extract().map_err(Into::into)
    })?)
}

/// ε̄ from three network calls of E rows per step, whatever the coefficients (as the paper's
/// code does): what one batched call replaces.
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

/// `repeats` measurements of each body, the bodies taking turns after two untimed rounds:
/// round r runs them starting from body r mod N.
fn in_turn<T, const N: usize>(
    repeats: usize,
    bodies: [&mut dyn FnMut() -> Result<T, LearningError>; N],
) -> Result<[Vec<T>; N], LearningError> {
    const WARM_UP: usize = 2;
    let mut measured: [Vec<T>; N] = std::array::from_fn(|_| Vec::new());
    for round in 0..WARM_UP + repeats {
        for offset in 0..N {
            let index = (round + offset) % N;
            let value = bodies[index]()?;
            if round >= WARM_UP {
                measured[index].push(value);
            }
        }
    }
    Ok(measured)
}

/// The median of some timings (`stats::median`); NaN for none.
fn median(values: Vec<f64>) -> f64 {
    crate::stats::median(&values).unwrap_or(f64::NAN)
}

/// The comparisons as a table.
pub fn format_table(bench: &DiffusionBench) -> String {
    let chunk = |row: &ChunkBench| {
        format!(
            "guided chunk, {} envs × {} DDPM steps, w = {}, α = {}   one {}-row call {:>7.2} s   \
             three {}-row calls {:>7.2} s (ratio {:.2}), in PyTorch {:>7.2} s (ratio {:.2})\n",
            bench.environments,
            bench.diffusion_steps,
            row.guidance.weight,
            row.guidance.alpha,
            row.batched_rows,
            row.batched_chunk_secs,
            bench.environments,
            row.separate_chunk_secs,
            row.batching_speedup,
            row.pytorch_chunk_secs,
            row.pytorch_speedup,
        )
    };
    let phase = |name: &str, secs: fn(&StepPhases) -> f64| {
        format!(
            "  {name:<22}              tch {:>8.1} ms   PyTorch {:>8.1} ms\n",
            1e3 * secs(&bench.tch_step),
            1e3 * secs(&bench.pytorch_step),
        )
    };
    let instructions = if bench.bf16_instructions.is_empty() {
        "no bf16 instructions: emulated".to_string()
    } else {
        bench.bf16_instructions.join(", ")
    };
    format!(
        "ConditionalUnet1D {:?}, {} parameters, {} libtorch threads, medians of {}\n\
         training step, batch {:>4}   tch {:>8.1} ms   PyTorch {:>8.1} ms   PyTorch/tch {:.2}\n\
         {}{}{}\
         training step, batch {:>4}   PyTorch, bf16 autocast forward {:>8.1} ms   fp32/bf16 \
         {:.2} (CPU: {instructions})\n\
         training step, batch {:>4}   {:.2} GFLOP by its layers (PyTorch's FlopCounterMode: \
         {:.2})   tch {:.1} GFLOP/s, PyTorch {:.1} GFLOP/s = {:.0}% and {:.0}% of the \
         measured peak\n\
         peak: fp32 matmul {}² {:.1} GFLOP/s; nominal {:.1} ({} cores × {} fp32 lanes × {} × \
         {:.2} GHz)\n\
         {}{}",
        bench.network.down_dims,
        bench.parameters,
        bench.threads,
        bench.repeats,
        bench.batch,
        1e3 * bench.tch_step.total_secs,
        1e3 * bench.pytorch_step.total_secs,
        bench.training_speedup,
        phase("forward + MSE", |step| step.forward_secs),
        phase("zero_grad + backward", |step| step.backward_secs),
        phase("AdamW", |step| step.optimizer_secs),
        bench.batch,
        1e3 * bench.pytorch_bf16_step.total_secs,
        bench.bf16_speedup,
        bench.batch,
        bench.step_gflop,
        bench.pytorch_counted_step_gflop,
        bench.tch_gflops,
        bench.pytorch_gflops,
        100.0 * bench.tch_gflops / bench.peak.measured_gflops,
        100.0 * bench.pytorch_gflops / bench.peak.measured_gflops,
        bench.peak.matmul_size,
        bench.peak.measured_gflops,
        bench.peak.nominal_gflops,
        bench.peak.cores,
        bench.peak.vector_bits / 32,
        if bench.peak.fma { "2 (FMA)" } else { "1" },
        bench.peak.clock_ghz,
        chunk(&bench.three_terms),
        chunk(&bench.paper_alpha),
    )
}

//! The learned arms' core (`legible::diffusion`): the network and the schedule against the
//! PyTorch reference (`python/test_diffusion_reference.py` writes the golden files), guided
//! sampling against Eq. 6 with a stub network, training (overfitting, determinism, resume) and
//! bad input as clear errors.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use indicatif::ProgressBar;
use legible::diffusion::schedule::{DdimClip, NoiseSchedule, Sampler};
use legible::diffusion::{
    Conditioning, Guidance, Network, Noise, NoisePredictor, NullGoal, TrainedModel, UnetConfig,
    guided_noise, sample_chunk, train,
};
use legible::engine::dataset::{self, Dataset, Demonstration};
use legible::learning::{LearningError, TensorFile, TrainOptions};
use legible::settings::Study;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tch::{Device, Kind, Tensor};

mod common;
use common::golden::{
    assert_within, data, family_scale, float64_bound, max_difference, network_terms, values,
};

/// The golden network of `unet_golden.safetensors` (its config), with the file's weights.
fn golden_network(file: &TensorFile) -> Network {
    let config: serde_json::Value =
        serde_json::from_slice(&file.bytes("config.json").unwrap()).unwrap();
    let dims = |key: &str| config[key].as_i64().unwrap();
    let unet = UnetConfig {
        input_dim: dims("input_dim"),
        global_cond_dim: dims("global_cond_dim"),
        diffusion_step_embed_dim: dims("diffusion_step_embed_dim"),
        down_dims: config["down_dims"]
            .as_array()
            .unwrap()
            .iter()
            .map(|d| d.as_i64().unwrap())
            .collect(),
        kernel_size: dims("kernel_size"),
        n_groups: dims("n_groups"),
    };
    let network = Network::new(
        &unet,
        Device::Cpu,
        Kind::Double,
        &mut ChaCha8Rng::seed_from_u64(9),
    );
    // Every parameter is named as in diffusion_policy's state_dict and found in the file.
    network.load(file, "param.").unwrap();
    network
}

/// One family of the golden network's comparison: its worst difference and its bound.
#[derive(Debug)]
struct FamilyError {
    family: &'static str,
    worst: (String, f64),
    bound: f64,
}

impl FamilyError {
    fn holds(&self) -> bool {
        self.worst.1 <= self.bound
    }
}

/// The golden network's forward pass and the gradients of Σ output ⊙ loss_weights against the
/// file's, each family to terms × ε × its scale (`common::golden`): the output to the largest
/// |output|, every gradient (the input sample's and every parameter's) to the largest gradient
/// of the whole network. terms = 2 × layers × widest reduction (`network_terms`).
fn compare_with_golden(network: &Network, file: &TensorFile) -> [FamilyError; 2] {
    let tensor = |name: &str| file.tensor(name).unwrap();
    let sample = tensor("input.sample").copy().set_requires_grad(true);
    let output = network.forward(
        &sample,
        tensor("input.timestep"),
        tensor("input.global_cond"),
    );
    (&output * tensor("input.loss_weights"))
        .sum(Kind::Double)
        .backward();

    let parameters = network.parameters();
    let [batch, horizon, _] = sample.size()[..] else {
        panic!("input.sample is (B, T, D)")
    };
    let terms = network_terms(parameters.iter().map(|(_, p)| p), batch * horizon);
    let mut gradients = vec![("input.sample".to_string(), sample.grad())];
    gradients.extend(
        parameters
            .iter()
            .map(|(name, p)| (format!("grad.{name}"), p.grad())),
    );
    let reference = |name: &str| {
        tensor(if name == "input.sample" {
            "grad_input.sample"
        } else {
            name
        })
    };
    let gradient_scale = family_scale(gradients.iter().map(|(name, _)| reference(name)));
    let worst_gradient = gradients
        .iter()
        .map(|(name, ours)| {
            let difference = max_difference(&values(ours), &values(reference(name)));
            (name.clone(), difference)
        })
        .fold((String::new(), -1.0), |worst, next| {
            if next.1 > worst.1 { next } else { worst }
        });
    let output_difference = max_difference(&values(&output), &values(tensor("output")));
    [
        FamilyError {
            family: "output",
            worst: ("output".into(), output_difference),
            bound: float64_bound(terms, family_scale([tensor("output")])),
        },
        FamilyError {
            family: "gradients",
            worst: worst_gradient,
            bound: float64_bound(terms, gradient_scale),
        },
    ]
}

#[test]
fn the_network_matches_pytorch_forward_and_every_gradient() {
    let file = TensorFile::open(&data("unet_golden.safetensors")).unwrap();
    let network = golden_network(&file);
    let families = compare_with_golden(&network, &file);
    for family in &families {
        println!("golden network: {family:?}");
        assert!(family.holds(), "{}: {family:?}", family.family);
    }
    // The final block's GroupNorm has one channel a group, so the bias of the convolution
    // before it cancels: its gradient is zero analytically, rounding noise on both sides, held
    // to the network's gradient bound, not to its own size.
    let bias = "final_conv.0.block.0.bias";
    let gradient = network
        .parameters()
        .iter()
        .find(|(name, _)| name == bias)
        .map(|(_, p)| values(&p.grad()))
        .unwrap();
    let zero = max_difference(&gradient, &vec![0.0; gradient.len()]);
    assert!(zero <= families[1].bound, "{bias}: |gradient| {zero:e}");
}

/// The FLOPs `legible bench diffusion` divides by, counted from the network's layers, are the
/// ones PyTorch's own counter finds in the reference network: the forward exactly, at two
/// shapes (three levels over 16 steps; two levels, another kernel, over 10), and a
/// training step within 1% of three forwards (the counter skips the first convolution's
/// gradient of its input, which the sample does not need).
#[test]
fn the_flops_counted_from_the_layers_are_pytorchs() {
    let small = UnetConfig {
        input_dim: 9,
        global_cond_dim: 40,
        diffusion_step_embed_dim: 32,
        down_dims: vec![16, 32, 64],
        kernel_size: 5,
        n_groups: 8,
    };
    let wider = UnetConfig {
        down_dims: vec![24, 48],
        kernel_size: 3,
        ..small.clone()
    };
    for (config, batch, horizon) in [(&small, 4, 16), (&wider, 3, 10)] {
        let [forward, step] =
            legible::bench::diffusion::pytorch_flops(config, batch, horizon).unwrap();
        let ours = config.forward_flops(batch as i64, horizon as i64);
        assert_eq!(
            ours, forward,
            "{config:?}, batch {batch}, horizon {horizon}"
        );
        let ours = config.training_step_flops(batch as i64, horizon as i64);
        assert!(
            step < ours && ours < 1.01 * step,
            "step: ours {ours}, PyTorch's {step}"
        );
    }
    // Not a constant: twice the batch is twice the count, a wider network more.
    assert_eq!(small.forward_flops(8, 16), 2.0 * small.forward_flops(4, 16));
    assert!(wider.forward_flops(4, 16) != small.forward_flops(4, 16));
}

/// The bound is tight enough to matter: one weight moved by 1e-6 of itself, in any parameter
/// tensor but the one whose effect cancels exactly, fails the comparison.
#[test]
fn a_weight_perturbed_by_a_millionth_fails_the_golden_comparison() {
    let file = TensorFile::open(&data("unet_golden.safetensors")).unwrap();
    let names: Vec<String> = golden_network(&file)
        .parameters()
        .iter()
        .map(|(name, _)| name.clone())
        .filter(|name| name != "final_conv.0.block.0.bias")
        .collect();
    // The least any perturbation leaves its bound by: (tensor, difference / bound).
    let mut weakest = (String::new(), f64::INFINITY);
    for name in names {
        let network = golden_network(&file);
        let parameters = network.parameters();
        let (_, parameter) = parameters.iter().find(|(n, _)| *n == name).unwrap();
        tch::no_grad(|| {
            let mut first = parameter.flatten(0, -1).get(0);
            let moved = &first * (1.0 + 1e-6);
            first.copy_(&moved);
        });
        let families = compare_with_golden(&network, &file);
        assert!(
            families.iter().any(|family| !family.holds()),
            "{name}[0] × (1 + 1e-6) passed: {families:?}"
        );
        let ratio = families
            .iter()
            .map(|family| family.worst.1 / family.bound)
            .fold(0.0, f64::max);
        if ratio < weakest.1 {
            weakest = (name, ratio);
        }
    }
    println!(
        "a millionth of one weight: at least {:.0} × the bound ({})",
        weakest.1, weakest.0
    );
}

/// Terms of every value of the scheduler's golden file (as `python/test_diffusion_reference.py`
/// counts them): the K = 100 factors of ᾱ, each carrying a β's error of about 16 ulps (two
/// squared cosines, a ratio, a difference near 1), and a reverse step's few dozen operations
/// (x̂₀'s 1/√ᾱ_k is at most √(1/0.001) ≈ 32 after the posterior coefficient).
const SCHEDULE_TERMS: f64 = 17.0 * 100.0 + 64.0;

#[test]
fn the_schedule_and_the_reverse_steps_match_the_formulas() {
    let file = TensorFile::open(&data("scheduler_golden.safetensors")).unwrap();
    let schedule = NoiseSchedule::squaredcos_cap_v2(100);
    // Each schedule array against its own largest value (β's is 0.999, ᾱ's and the variance's
    // about 1): terms × ε × that scale.
    let close = |ours: &[f64], name: &str| {
        let theirs = file.tensor(name).unwrap();
        let bound = float64_bound(SCHEDULE_TERMS, family_scale([theirs]));
        let difference = max_difference(ours, &values(theirs));
        assert!(
            difference <= bound,
            "{name}: {difference:e} above {bound:e}"
        );
    };
    close(schedule.betas(), "betas");
    close(schedule.alphas_cumprod(), "alphas_cumprod");
    let variance: Vec<f64> = (0..100).map(|k| schedule.posterior_variance(k)).collect();
    close(&variance, "posterior_variance");

    let x = file.tensor("x").unwrap();
    let epsilon = file.tensor("epsilon").unwrap();
    let noise = file.tensor("noise").unwrap();
    // The reverse steps, one family: terms × ε × the largest of them.
    let step_names = [
        "ddpm.99",
        "ddpm.50",
        "ddpm.1",
        "ddpm.0",
        "ddim10.90",
        "ddim10.0",
    ];
    let steps_bound = float64_bound(
        SCHEDULE_TERMS,
        family_scale(step_names.map(|name| file.tensor(name).unwrap())),
    );
    for k in [99, 50, 1, 0] {
        let stepped = schedule.ddpm_step(x, epsilon, k, noise);
        let name = format!("ddpm.{k}");
        assert_within(&name, &stepped, file.tensor(&name).unwrap(), steps_bound);
    }
    let ddim = Sampler::ddim(10);
    let timesteps = ddim.timesteps(&schedule);
    assert_eq!(timesteps.first(), Some(&(90, Some(80))));
    assert_eq!(timesteps.last(), Some(&(0, None)));
    assert_eq!(timesteps.len(), 10);
    use DdimClip::{Off, RawEpsilon, RederivedEpsilon};
    for (k, previous, eta, clip, name) in [
        (90, Some(80), 0.0, RawEpsilon, "ddim10.90"),
        (0, None, 0.0, RawEpsilon, "ddim10.0"),
        (
            90,
            Some(80),
            0.0,
            RederivedEpsilon,
            "ddim10.90.rederived-epsilon",
        ),
        (90, Some(80), 0.0, Off, "ddim10.90.off"),
        (90, Some(80), 0.5, RawEpsilon, "ddim10.90.eta0.5"),
        (
            90,
            Some(80),
            1.0,
            RederivedEpsilon,
            "ddim10.90.eta1.rederived-epsilon",
        ),
        (0, None, 1.0, RawEpsilon, "ddim10.0.eta1"),
    ] {
        let stepped = schedule.ddim_step(x, epsilon, (k, previous), (eta, clip), Some(noise));
        let theirs = file.tensor(name).unwrap();
        // The DDIM variants' own scale: their steps are of the size of x.
        let bound = steps_bound.max(float64_bound(SCHEDULE_TERMS, family_scale([theirs])));
        assert_within(name, &stepped, theirs, bound);
    }
    // The clipping matters here (some x̂_0 leave [−1, 1]), and η draws on the noise.
    let at = |eta, clip| schedule.ddim_step(x, epsilon, (90, Some(80)), (eta, clip), Some(noise));
    assert!(max_difference_of(&at(0.0, RawEpsilon), &at(0.0, Off)) > 1e-3);
    assert!(max_difference_of(&at(0.0, RawEpsilon), &at(0.0, RederivedEpsilon)) > 1e-3);
    assert!(max_difference_of(&at(0.0, RawEpsilon), &at(0.5, RawEpsilon)) > 1e-3);
    assert_eq!(Sampler::Ddpm.timesteps(&schedule).len(), 100);
    assert_eq!(Sampler::Ddpm.timesteps(&schedule)[0], (99, Some(98)));
}

fn max_difference_of(a: &Tensor, b: &Tensor) -> f64 {
    max_difference(&values(a), &values(b))
}

#[test]
fn ddim_with_eta_one_and_the_epsilon_of_the_clipped_estimate_over_every_step_is_ddpm() {
    // Song et al. (2021): with η = 1 and consecutive steps, σ² is DDPM's posterior variance,
    // and a DDIM step whose ε agrees with x̂_0 is the posterior mean μ̃(x_k, x̂_0) plus σ z. So
    // DDIM over all K steps with the re-derived ε is DDPM, step for step; with the raw ε it is
    // not where x̂_0 was clipped (the golden file's x clips some).
    let file = TensorFile::open(&data("scheduler_golden.safetensors")).unwrap();
    let (x, epsilon, noise) = (
        file.tensor("x").unwrap(),
        file.tensor("epsilon").unwrap(),
        file.tensor("noise").unwrap(),
    );
    let schedule = NoiseSchedule::squaredcos_cap_v2(100);
    let full = Sampler::Ddim {
        steps: 100,
        eta: 1.0,
        clip: DdimClip::RederivedEpsilon,
    };
    assert_eq!(
        full.timesteps(&schedule),
        Sampler::Ddpm.timesteps(&schedule)
    );
    for (k, previous) in [(99, Some(98)), (50, Some(49)), (1, Some(0)), (0, None)] {
        let ddpm = Sampler::Ddpm.step(&schedule, x, epsilon, (k, previous), || noise.copy());
        let ddim = full.step(&schedule, x, epsilon, (k, previous), || noise.copy());
        let difference = max_difference_of(&ddpm, &ddim);
        assert!(difference < 1e-12, "k {k}: {difference:e}");
        let raw = Sampler::Ddim {
            steps: 100,
            eta: 1.0,
            clip: DdimClip::RawEpsilon,
        };
        let raw = raw.step(&schedule, x, epsilon, (k, previous), || noise.copy());
        // Past step 0 (ᾱ_prev = 1) the direction's weight is 0: both are x̂_0.
        assert_eq!(max_difference_of(&ddpm, &raw) > 1e-3, k > 0, "k {k}");
    }
    // η = 0 draws no noise; η > 0 draws it for every step but the last.
    let draws = |sampler: Sampler, previous| {
        let mut drawn = 0;
        let _ = sampler.step(&schedule, x, epsilon, (10, previous), || {
            drawn += 1;
            noise.copy()
        });
        drawn
    };
    assert_eq!(draws(Sampler::ddim(10), Some(0)), 0);
    assert_eq!(draws(full, Some(9)), 1);
    assert_eq!(draws(full, None), 0);
}

// --- Guidance (Eq. 6) with a stub network ---------------------------------------------------

/// Returns, for every row, a constant ε that depends only on which goal the row's condition
/// carries: `values[0]` for g*, `values[1]` for g⁻, `values[2]` for ∅; records each call's rows.
struct Stub {
    values: [f64; 3],
    calls: RefCell<Vec<i64>>,
}

impl Stub {
    fn new() -> Self {
        Self {
            values: [0.3, -1.7, 2.9],
            calls: RefCell::new(Vec::new()),
        }
    }
}

const GOAL_DIM: i64 = 2;
const STEPS: i64 = 2;

impl NoisePredictor for Stub {
    fn action_dim(&self) -> i64 {
        3
    }

    fn predict_noise(&self, sample: &Tensor, _steps: &Tensor, global_cond: &Tensor) -> Tensor {
        let rows = sample.size()[0];
        self.calls.borrow_mut().push(rows);
        // The goal part of the condition: g* rows hold +1, g⁻ rows −1, ∅ rows 0.
        let marker = values(&global_cond.select(1, STEPS * GOAL_DIM));
        let per_row: Vec<f64> = marker
            .iter()
            .map(|&m| match m {
                m if m > 0.5 => self.values[0],
                m if m < -0.5 => self.values[1],
                _ => self.values[2],
            })
            .collect();
        Tensor::from_slice(&per_row)
            .reshape([rows, 1, 1])
            .expand_as(sample)
            .copy()
    }
}

fn stub_conditioning(batch: i64) -> (Tensor, Tensor, Tensor) {
    let observations = Tensor::zeros([batch, STEPS, GOAL_DIM], (Kind::Double, Device::Cpu));
    let target = Tensor::ones([batch, GOAL_DIM], (Kind::Double, Device::Cpu));
    (observations, target.shallow_clone(), -target)
}

#[test]
fn guidance_combines_the_three_predictions_as_eq_6_in_one_batched_pass() {
    let stub = Stub::new();
    let (observations, target, opposing) = stub_conditioning(5);
    let conditioning = Conditioning {
        observations: &observations,
        target: &target,
        opposing: Some(&opposing),
        null: None,
    };
    let sample = Tensor::zeros([5, 4, 3], (Kind::Double, Device::Cpu));
    let [a, b, c] = stub.values;
    for (weight, alpha) in [(2.5, 0.8), (1.0, 0.0), (0.7, 1.0), (-0.5, 0.25)] {
        stub.calls.borrow_mut().clear();
        let guidance = Guidance {
            weight,
            alpha,
            null: NullGoal::Training,
        };
        let epsilon = guided_noise(&stub, &sample, 42, &conditioning, guidance).unwrap();
        let expected = (1.0 + weight) * a - alpha * weight * b - (1.0 - alpha) * weight * c;
        for value in values(&epsilon) {
            assert!(
                (value - expected).abs() <= 1e-15,
                "w {weight}, α {alpha}: {value} vs {expected}"
            );
        }
        // One call; a term whose coefficient is zero is not computed.
        let terms = 1 + (alpha != 0.0) as i64 + (alpha != 1.0) as i64;
        assert_eq!(*stub.calls.borrow(), [5 * terms], "w {weight}, α {alpha}");
    }
}

#[test]
fn without_guidance_one_pass_of_b_rows_gives_the_target_prediction() {
    let stub = Stub::new();
    let (observations, target, _) = stub_conditioning(4);
    // No opposing goal is needed with w = 0.
    let conditioning = Conditioning {
        observations: &observations,
        target: &target,
        opposing: None,
        null: None,
    };
    let sample = Tensor::zeros([4, 4, 3], (Kind::Double, Device::Cpu));
    let epsilon = guided_noise(&stub, &sample, 7, &conditioning, Guidance::NONE).unwrap();
    assert!(values(&epsilon).iter().all(|&v| v == 0.3));
    assert_eq!(*stub.calls.borrow(), [4]);

    // A whole DDIM chunk of 10 steps: 10 calls of B rows.
    stub.calls.borrow_mut().clear();
    let schedule = NoiseSchedule::squaredcos_cap_v2(100);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let chunk = sample_chunk(
        &stub,
        &schedule,
        Sampler::ddim(10),
        4,
        &conditioning,
        Guidance::NONE,
        Noise::Shared(&mut rng),
    )
    .unwrap();
    assert_eq!(chunk.size(), [4, 4, 3]);
    assert_eq!(*stub.calls.borrow(), [4; 10]);
    // And w ≠ 0 without g⁻ is refused.
    let guidance = Guidance {
        weight: 1.0,
        alpha: 0.5,
        null: NullGoal::Training,
    };
    let error = guided_noise(&stub, &sample, 7, &conditioning, guidance).unwrap_err();
    assert!(
        error.to_string().contains("needs the opposing goals"),
        "{error}"
    );
}

#[test]
fn the_raw_zeros_null_conditions_eps_null_on_the_goals_given_for_it() {
    let stub = Stub::new();
    let (observations, target, opposing) = stub_conditioning(3);
    // A null goal the stub reads as g* (its goal part > 0.5): ε(∅) becomes the stub's g* value.
    let null = Tensor::full([3, GOAL_DIM], 2.0, (Kind::Double, Device::Cpu));
    let sample = Tensor::zeros([3, 4, 3], (Kind::Double, Device::Cpu));
    let [a, b, c] = stub.values;
    let (weight, alpha) = (2.0, 0.25);
    for (null_goal, given, expected_null) in [
        (NullGoal::Training, Some(&null), c),
        (NullGoal::RawZeros, Some(&null), a),
    ] {
        let conditioning = Conditioning {
            observations: &observations,
            target: &target,
            opposing: Some(&opposing),
            null: given,
        };
        let guidance = Guidance {
            weight,
            alpha,
            null: null_goal,
        };
        let epsilon = guided_noise(&stub, &sample, 3, &conditioning, guidance).unwrap();
        let expected =
            (1.0 + weight) * a - alpha * weight * b - (1.0 - alpha) * weight * expected_null;
        assert!(
            values(&epsilon)
                .iter()
                .all(|v| (v - expected).abs() < 1e-12),
            "{null_goal:?}"
        );
    }
    let conditioning = Conditioning {
        observations: &observations,
        target: &target,
        opposing: Some(&opposing),
        null: None,
    };
    let guidance = Guidance {
        weight,
        alpha,
        null: NullGoal::RawZeros,
    };
    let error = guided_noise(&stub, &sample, 3, &conditioning, guidance).unwrap_err();
    assert!(
        error.to_string().contains("raw-zeros null needs its goals"),
        "{error}"
    );
}

// --- Training ---------------------------------------------------------------------------------

/// A smooth reach from a start towards the target block and a short lift: `steps` rows.
fn reach(index: usize, steps: usize) -> Demonstration {
    let side = if index.is_multiple_of(2) { 1.0 } else { -1.0 };
    let blocks = [[0.6, 0.15, 0.02], [0.6, -0.15, 0.02]];
    let target = if side > 0.0 { blocks[0] } else { blocks[1] };
    let start = [0.3, 0.02 * index as f64, 0.3];
    let ee: Vec<[f64; 3]> = (0..steps)
        .map(|t| {
            let s = (t as f64 / (steps - 1) as f64).min(1.0);
            let eased = s * s * (3.0 - 2.0 * s);
            std::array::from_fn(|d| {
                start[d] + eased * (target[d] + if d == 2 { 0.05 } else { 0.0 } - start[d])
            })
        })
        .collect();
    let actions = (0..steps)
        .map(|t| {
            let next = ee[(t + 1).min(steps - 1)];
            vec![
                next[0],
                next[1],
                next[2],
                if t > steps * 3 / 4 { 1.0 } else { -1.0 },
            ]
        })
        .collect();
    Demonstration {
        target: if side > 0.0 {
            "block_left"
        } else {
            "block_right"
        }
        .into(),
        mode: Some("direct".into()),
        ee_position: ee,
        gripper_opening: (0..steps)
            .map(|t| if t > steps * 3 / 4 { 0.02 } else { 0.08 })
            .collect(),
        objects: vec![blocks.concat(); steps],
        actions,
        goal: None,
    }
}

/// A dataset of `demos` reaches in a fresh folder.
fn dataset_file(demos: usize) -> (PathBuf, PathBuf) {
    let folder = tempfile::tempdir().unwrap().keep();
    let path = folder.join("dataset.hdf5");
    let dataset = Dataset {
        demos: (0..demos).map(|i| reach(i, 30 + 3 * i)).collect(),
        env_args: serde_json::json!({ "env_name": "block_reach" }),
    };
    dataset::write(&path, &dataset).unwrap();
    (folder, path)
}

/// A study with a tiny network and a short run. One libtorch thread: for networks this small
/// on a shared 2-core machine, several threads are slower.
fn tiny_study(steps: usize) -> Study {
    tch::set_num_threads(1);
    let mut study = Study::default();
    let training = &mut study.training;
    training.down_dims = vec![16, 32];
    training.kernel_size = 3;
    training.diffusion_step_embed_dim = 16;
    training.batch_size = 32;
    training.steps = steps;
    training.warmup_steps = 10;
    training.learning_rate = 1e-3;
    training.validation_fraction = 0.25;
    training.validation_every = 5;
    training.checkpoint_every = 4;
    training.device = "cpu".into();
    training.seed = 3;
    assert!(study.validate().is_empty(), "{:?}", study.validate());
    study
}

fn run(
    study: &Study,
    dataset: &Path,
    out: &Path,
    options: TrainOptions,
) -> Result<legible::learning::TrainingReport, LearningError> {
    let demos = dataset::read(dataset, &study.dataset.with_masks_of(&[]))?;
    train(study, &demos, dataset, out, options, &ProgressBar::hidden())
}

/// Every tensor of a checkpoint but its meta (which records the data path and the step), as
/// bytes.
fn checkpoint_tensors(path: &Path) -> Vec<(String, Vec<u8>)> {
    let mut tensors: Vec<(String, Tensor)> = Tensor::read_safetensors(path).unwrap();
    tensors.sort_by(|a, b| a.0.cmp(&b.0));
    tensors
        .into_iter()
        .filter(|(name, _)| name != "meta.json")
        .map(|(name, tensor)| {
            let mut bytes = vec![0u8; tensor.numel() * tensor.kind().elt_size_in_bytes()];
            tensor.copy_data_u8(&mut bytes, tensor.numel());
            (name, bytes)
        })
        .collect()
}

#[test]
fn a_tiny_run_overfits_four_demos() {
    let (folder, dataset) = dataset_file(4);
    let mut study = tiny_study(400);
    let training = &mut study.training;
    training.down_dims = vec![32, 64];
    training.learning_rate = 3e-3;
    training.validation_fraction = 0.0;
    training.checkpoint_every = 1000;
    let report = run(
        &study,
        &dataset,
        &folder.join("run"),
        TrainOptions::default(),
    )
    .unwrap();
    println!(
        "overfit: {} parameters, loss {:.4} → {:.4}, {:.1} steps/s",
        report.parameters, report.first_loss, report.final_loss, report.steps_per_second
    );
    assert_eq!(
        (report.step, report.training_demos, report.validation_demos),
        (400, 4, 0)
    );
    assert!(report.final_loss * 10.0 < report.first_loss, "{report:?}");

    // The checkpoint samples chunks of the dataset's units, near the demonstrated actions.
    let model = TrainedModel::load(&report.checkpoint, Device::Cpu).unwrap();
    assert_eq!(
        (
            model.horizon(),
            model.observation_steps(),
            model.action_dim()
        ),
        (16, 2, 4)
    );
    let demo = reach(0, 30);
    let observation = legible::learning::data::observations(&demo);
    let goal = legible::learning::data::goal(&demo);
    let window: Vec<f64> = [observation[0].clone(), observation[0].clone()].concat();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let chunk = model
        .sample(
            &window,
            &goal,
            None,
            Guidance::NONE,
            Sampler::ddim(10),
            Noise::Shared(&mut rng),
        )
        .unwrap();
    assert_eq!((chunk.batch, chunk.horizon, chunk.action_dim), (1, 16, 4));
    let first = chunk.executed(0, 2, 8)[0];
    assert!(
        (first[0] - demo.actions[0][0]).abs() < 0.05,
        "{first:?} vs {:?}",
        demo.actions[0]
    );
}

#[test]
fn an_interrupted_run_resumed_equals_the_uninterrupted_run_bitwise() {
    let (folder, dataset) = dataset_file(4);
    let study = tiny_study(12);
    let whole = run(
        &study,
        &dataset,
        &folder.join("whole"),
        TrainOptions::default(),
    )
    .unwrap();
    // Stopped after step 6 (not a multiple of checkpoint_every = 4: the stop writes its own).
    let out = folder.join("pieces");
    let first = run(
        &study,
        &dataset,
        &out,
        TrainOptions {
            resume: false,
            stop_after: Some(6),
        },
    )
    .unwrap();
    assert_eq!(first.step, 6);
    // Without --resume an existing run is not overwritten.
    let error = run(&study, &dataset, &out, TrainOptions::default())
        .unwrap_err()
        .to_string();
    assert!(error.contains("pass --resume"), "{error}");
    let second = run(
        &study,
        &dataset,
        &out,
        TrainOptions {
            resume: true,
            stop_after: None,
        },
    )
    .unwrap();
    assert_eq!((second.resumed_from, second.step), (Some(6), 12));
    assert_eq!(second.validation_loss, whole.validation_loss);
    assert!(checkpoint_tensors(&whole.checkpoint) == checkpoint_tensors(&second.checkpoint));
}

#[test]
fn the_same_seed_gives_the_same_weights() {
    let (folder, dataset) = dataset_file(3);
    let study = tiny_study(3);
    let a = run(&study, &dataset, &folder.join("a"), TrainOptions::default()).unwrap();
    let b = run(&study, &dataset, &folder.join("b"), TrainOptions::default()).unwrap();
    assert!(checkpoint_tensors(&a.checkpoint) == checkpoint_tensors(&b.checkpoint));
    let mut other = study.clone();
    other.training.seed = 4;
    let c = run(&other, &dataset, &folder.join("c"), TrainOptions::default()).unwrap();
    assert!(checkpoint_tensors(&a.checkpoint) != checkpoint_tensors(&c.checkpoint));
}

// --- Bad input ----------------------------------------------------------------------------------

#[test]
fn weights_of_another_network_shape_are_refused_naming_the_tensor() {
    let other = UnetConfig {
        input_dim: 4,
        global_cond_dim: 6,
        diffusion_step_embed_dim: 8,
        down_dims: vec![8, 16, 16],
        kernel_size: 3,
        n_groups: 4,
    };
    let network = Network::new(
        &other,
        Device::Cpu,
        Kind::Double,
        &mut ChaCha8Rng::seed_from_u64(0),
    );
    let path = data("unet_golden.safetensors");
    let error = network
        .load(&TensorFile::open(&path).unwrap(), "param.")
        .unwrap_err()
        .to_string();
    assert!(error.starts_with(&path.display().to_string()), "{error}");
    assert!(
        error.contains("has shape") && error.contains("another network shape"),
        "{error}"
    );
    assert!(error.contains("`param.down_modules.1."), "{error}");
}

/// The error of `legible train --resume`.
fn resume_error(study: &Study, dataset: &Path, out: &Path) -> String {
    let options = TrainOptions {
        resume: true,
        stop_after: None,
    };
    run(study, dataset, out, options).unwrap_err().to_string()
}

#[test]
fn resuming_with_other_settings_or_from_a_truncated_checkpoint_fails_clearly() {
    let (folder, dataset) = dataset_file(3);
    let study = tiny_study(2);
    let out = folder.join("run");
    let report = run(&study, &dataset, &out, TrainOptions::default()).unwrap();

    let mut wider = study.clone();
    wider.training.down_dims = vec![32, 64];
    let error = resume_error(&wider, &dataset, &out);
    assert!(
        error.contains("training.down_dims: checkpoint [16,32], study [32,64]"),
        "{error}"
    );
    assert!(
        error.starts_with(&report.checkpoint.display().to_string()),
        "{error}"
    );

    let bytes = std::fs::read(&report.checkpoint).unwrap();
    std::fs::write(&report.checkpoint, &bytes[..bytes.len() / 2]).unwrap();
    let error = resume_error(&study, &dataset, &out);
    assert!(error.contains("truncated"), "{error}");
    assert!(
        error.starts_with(&report.checkpoint.display().to_string()),
        "{error}"
    );
    let error = TrainedModel::load(&report.checkpoint, Device::Cpu)
        .unwrap_err()
        .to_string();
    assert!(error.contains("truncated"), "{error}");
    let error = TrainedModel::load(&folder.join("missing.safetensors"), Device::Cpu)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("missing.safetensors: cannot read"),
        "{error}"
    );
    // A weights file is not a checkpoint.
    let error = TrainedModel::load(&data("unet_golden.safetensors"), Device::Cpu)
        .unwrap_err()
        .to_string();
    assert!(error.contains("no `meta.json`"), "{error}");
}

#[test]
fn a_dataset_with_the_wrong_observation_size_fails_naming_file_and_key() {
    let folder = tempfile::tempdir().unwrap().keep();
    let path = folder.join("dataset.hdf5");
    legible::engine::interpreter::with_python("writing a bad dataset", |py| {
        let locals = pyo3::types::PyDict::new(py);
        pyo3::types::PyDictMethods::set_item(&locals, "path", path.to_string_lossy().as_ref())?;
        py.run(
            cr#"
import h5py, numpy as np
with h5py.File(path, "w") as f:
    g = f.create_group("data/demo_0")
    g.attrs["num_samples"] = 20
    g.attrs["target"] = "block_left"
    g["obs/robot0_eef_pos"] = np.zeros((20, 3))
    g["obs/robot0_gripper_qpos"] = np.zeros((20, 1))
    g["obs/object"] = np.zeros((20, 5))
    g["actions"] = np.zeros((20, 4))
"#,
            None,
            Some(&locals),
        )
    })
    .unwrap();
    // The study's task reads the datasets it trains on: five object values a step where the
    // scene's two blocks need six.
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/scenes/block_reach.xml");
    let task = legible::tasks::Task::of_scene("block_reach", &scene).unwrap();
    let error = task
        .read_dataset(&path, &tiny_study(2).dataset)
        .unwrap_err()
        .to_string();
    assert!(error.contains(&path.display().to_string()), "{error}");
    assert!(
        error.contains("data/demo_0/obs/object: 5 values a step, where the scene's objects"),
        "{error}"
    );
}

#[test]
fn a_corrupted_checkpoint_is_refused_naming_the_tensor() {
    let (folder, dataset) = dataset_file(2);
    let report = run(
        &tiny_study(1),
        &dataset,
        &folder.join("run"),
        TrainOptions::default(),
    )
    .unwrap();
    TrainedModel::load(&report.checkpoint, Device::Cpu).unwrap();
    // A checkpoint from before the checksums (the same tensors, no checksums.json) still
    // loads (with a warning on stderr).
    let legacy = folder.join("legacy.safetensors");
    let tensors: Vec<(String, Tensor)> = Tensor::read_safetensors(&report.checkpoint)
        .unwrap()
        .into_iter()
        .filter(|(name, _)| name != "checksums.json")
        .collect();
    Tensor::write_safetensors(&tensors, &legacy).unwrap();
    TrainedModel::load(&legacy, Device::Cpu).unwrap();
    // 400 bytes inside the data of the largest EMA weight overwritten.
    let mut bytes = std::fs::read(&report.checkpoint).unwrap();
    let header_len = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + header_len]).unwrap();
    let span = |entry: &serde_json::Value| {
        let offset = |i: usize| entry["data_offsets"][i].as_u64().unwrap() as usize;
        (offset(0), offset(1))
    };
    let (name, entry) = header
        .as_object()
        .unwrap()
        .iter()
        .filter(|(name, _)| name.starts_with("ema."))
        .max_by_key(|(_, entry)| span(entry).1 - span(entry).0)
        .unwrap();
    let start = 8 + header_len + span(entry).0;
    for byte in &mut bytes[start..start + 400] {
        *byte ^= 0x5a;
    }
    std::fs::write(&report.checkpoint, &bytes).unwrap();
    let error = TrainedModel::load(&report.checkpoint, Device::Cpu)
        .unwrap_err()
        .to_string();
    assert!(
        error.starts_with(&report.checkpoint.display().to_string())
            && error.contains(&format!("tensor `{name}` does not match its checksum")),
        "{error}"
    );
}

#[test]
fn sampling_refuses_arrays_of_the_wrong_size() {
    let (folder, dataset) = dataset_file(2);
    let report = run(
        &tiny_study(1),
        &dataset,
        &folder.join("run"),
        TrainOptions::default(),
    )
    .unwrap();
    let model = TrainedModel::load(&report.checkpoint, Device::Cpu).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let observations = vec![0.0; 3 * 2 * 10];
    let goals = vec![0.0; 3 * 10];
    let ddim = Sampler::ddim(2);
    let error = model
        .sample(
            &observations[..25],
            &goals,
            None,
            Guidance::NONE,
            ddim,
            Noise::Shared(&mut rng),
        )
        .unwrap_err()
        .to_string();
    assert!(error.contains("B × τ_s × D_o = B × 2 × 10"), "{error}");
    let error = model
        .sample(
            &observations,
            &goals[..20],
            None,
            Guidance::NONE,
            ddim,
            Noise::Shared(&mut rng),
        )
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("target goals hold 20 values: expected B × D_o = 3 × 10"),
        "{error}"
    );
    let guided = Guidance {
        weight: 2.0,
        alpha: 1.0,
        null: NullGoal::Training,
    };
    let chunk = model
        .sample(
            &observations,
            &goals,
            Some(&goals),
            guided,
            ddim,
            Noise::Shared(&mut rng),
        )
        .unwrap();
    assert_eq!(chunk.values.len(), 3 * 16 * 4);
    assert!(chunk.values.iter().all(|v| v.is_finite()));

    // With one generator per environment, an environment's chunk is the one it gets alone.
    let generators = || (0..3).map(ChaCha8Rng::seed_from_u64).collect::<Vec<_>>();
    let observations: Vec<f64> = (0..60).map(|i| (i as f64 * 0.37).sin()).collect();
    let goals: Vec<f64> = (0..30).map(|i| (i as f64 * 0.11).cos()).collect();
    let together = model
        .sample(
            &observations,
            &goals,
            Some(&goals),
            guided,
            ddim,
            Noise::PerRow(&mut generators()),
        )
        .unwrap();
    let alone = model
        .sample(
            &observations[40..],
            &goals[20..],
            Some(&goals[20..]),
            guided,
            ddim,
            Noise::PerRow(&mut generators()[2..]),
        )
        .unwrap();
    for (a, b) in together.values[2 * 64..].iter().zip(&alone.values) {
        assert!((a - b).abs() < 1e-5, "{a} vs {b}");
    }

    // The raw-zeros ∅ with α = 0 is g⁻ = raw zeros with α = 1: (1 + w) ε(g*) − w ε(0).
    let zeros = vec![0.0; goals.len()];
    let with = |null, alpha, opposing: &[f64]| {
        let guidance = Guidance {
            weight: 2.0,
            alpha,
            null,
        };
        model
            .sample(
                &observations,
                &goals,
                Some(opposing),
                guidance,
                ddim,
                Noise::PerRow(&mut generators()),
            )
            .unwrap()
            .values
    };
    let raw_null = with(NullGoal::RawZeros, 0.0, &goals);
    let zero_opposing = with(NullGoal::Training, 1.0, &zeros);
    let training_null = with(NullGoal::Training, 0.0, &goals);
    let largest = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    assert!(largest(&raw_null, &zero_opposing) < 1e-5);
    assert!(largest(&raw_null, &training_null) > 1e-3);
    let error = model
        .sample(
            &observations,
            &goals,
            None,
            Guidance::NONE,
            ddim,
            Noise::PerRow(&mut generators()[1..]),
        )
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("2 noise generators for a batch of 3"),
        "{error}"
    );
}

#[test]
fn legible_train_killed_and_resumed_equals_the_uninterrupted_run() {
    let (folder, dataset) = dataset_file(4);
    let study = folder.join("study.toml");
    // The scene by absolute path: the task reads the dataset against its objects.
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/scenes/block_reach.xml");
    std::fs::write(
        &study,
        format!(
            "[scene]\nmjcf = \"{}\"\n\n[training]\ndown_dims = [16, 32]\nkernel_size = 3\n\
             diffusion_step_embed_dim = 16\nbatch_size = 32\nsteps = 150\nwarmup_steps = 10\n\
             learning_rate = 1e-3\nvalidation_fraction = 0.25\nvalidation_every = 10\n\
             checkpoint_every = 10\ndevice = \"cpu\"\n",
            scene.display()
        ),
    )
    .unwrap();
    let legible = |out: &Path, resume: bool| {
        let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_legible"));
        command
            .arg("--quiet")
            .arg("train")
            .arg(&study)
            .arg("--dataset")
            .arg(&dataset)
            .arg("--out")
            .arg(out)
            // The same thread count in every run: libtorch's CPU reductions depend on it.
            .env("OMP_NUM_THREADS", "1");
        if resume {
            command.arg("--resume");
        }
        command
    };
    let whole = folder.join("whole");
    assert!(legible(&whole, false).status().unwrap().success());

    let killed = folder.join("killed");
    let mut child = legible(&killed, false)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let checkpoint = killed.join("checkpoint.safetensors");
    let started = std::time::Instant::now();
    while !checkpoint.exists() && started.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let file = TensorFile::open(&checkpoint).unwrap();
    let step = legible::diffusion::checkpoint::read_meta(&file)
        .unwrap()
        .step;
    assert!(step < 150, "the run finished before it was killed");

    let output = legible(&killed, true).output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        text.contains(&format!("step 150/150, resumed from step {step}")),
        "{text}"
    );
    assert!(
        checkpoint_tensors(&checkpoint)
            == checkpoint_tensors(&whole.join("checkpoint.safetensors"))
    );
}

/// `legible bench training` trains what `legible train` does: its reference run's validation
/// curve is the checkpoint's history, value for value; a run with another schedule differs,
/// and the race names when each run first reached the reference's final loss.
#[test]
fn the_training_race_trains_what_train_trains() {
    use legible::bench::training::{Schedule, bench_training};
    let (folder, dataset) = dataset_file(4);
    let study = tiny_study(20);
    run(
        &study,
        &dataset,
        &folder.join("run"),
        TrainOptions::default(),
    )
    .unwrap();
    let file =
        legible::learning::TensorFile::open(&folder.join("run").join("checkpoint.safetensors"))
            .unwrap();
    let history = file.values("history.validation", &[4, 2]).unwrap();

    let demos = dataset::read(&dataset, &study.dataset.with_masks_of(&[])).unwrap();
    let schedules = [
        Schedule::parse("20:1e-3", 32).unwrap(),
        Schedule::parse("10:3e-3:16", 32).unwrap(),
    ];
    let bench = bench_training(&study, &demos, &dataset, &schedules, &|_| {
        ProgressBar::hidden()
    })
    .unwrap();
    let reference: Vec<f64> = bench.runs[0]
        .validation
        .iter()
        .flat_map(|point| [point.step as f64, point.loss])
        .collect();
    assert_eq!(reference, history);
    assert_eq!(bench.target_loss, history[7]);
    assert_eq!(bench.runs[0].time_ratio, Some(1.0));
    let other = &bench.runs[1];
    assert_eq!(
        other
            .validation
            .iter()
            .map(|point| point.step)
            .collect::<Vec<_>>(),
        [5, 10]
    );
    assert_ne!(other.validation[1].loss, history[3]);
    match other.reaches_target {
        Some(point) => assert!(point.loss <= bench.target_loss),
        None => assert!(other.validation.iter().all(|p| p.loss > bench.target_loss)),
    }
    for run in &bench.runs {
        let cost = run.cost;
        assert!(
            cost.network_ms > 0.0 && cost.batch_ms > 0.0 && cost.ema_ms > 0.0,
            "{cost:?}"
        );
        let seconds: Vec<f64> = run.validation.iter().map(|point| point.seconds).collect();
        assert!(seconds.windows(2).all(|pair| pair[0] < pair[1]) && seconds[0] > 0.0);
    }
}

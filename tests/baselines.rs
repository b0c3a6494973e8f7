//! The baselines (`legible::baselines`): IBC's energy MLP and loss and C-BeT's transformer and
//! loss against the PyTorch reference, k-means against scipy (`python/test_baselines_reference.py`
//! writes the golden files), each method recovering both modes of a bimodal toy dataset (an
//! untrained one does not), seeded sampling, and resuming training bit for bit, after
//! `kill -9` too.

use std::path::{Path, PathBuf};

use indicatif::ProgressBar;
use legible::baselines::kmeans;
use legible::baselines::{Baseline, BehaviorTransformer, EnergyMlp, Trained};
use legible::engine::dataset::{self, Dataset, Demonstration};
use legible::learning::parameters::Parameters;
use legible::learning::{TensorFile, TrainOptions, TrainingReport};
use legible::policy::{Goals, TrainedMethod};
use legible::settings::Study;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tch::{Device, Kind, Tensor};

mod common;
use common::golden::{
    assert_within, data, family_scale, float64_bound, max_difference, network_terms, values,
};

/// Every gradient of `parameters` against the file's `grad.<name>`, one family: terms × ε × the
/// model's largest gradient (`common::golden`), terms from its layers and `positions` (what a
/// weight's gradient sums over). The last bias of an InfoNCE energy has a gradient that is zero
/// analytically (Σ softmax − 1): rounding noise on both sides, held to that family bound.
fn check_gradients(parameters: &Parameters, file: &TensorFile, positions: i64) {
    let named = parameters.named();
    assert!(!named.is_empty());
    let terms = network_terms(named.iter().map(|(_, p)| p), positions);
    let reference = |name: &str| file.tensor(&format!("grad.{name}")).unwrap();
    let bound = float64_bound(terms, family_scale(named.iter().map(|(n, _)| reference(n))));
    for (name, parameter) in named {
        assert_within(
            &format!("gradient of {name}"),
            &parameter.grad(),
            reference(name),
            bound,
        );
    }
}

// --- Against PyTorch and scipy ------------------------------------------------------------------

#[test]
fn ibc_energy_and_info_nce_match_pytorch_with_every_gradient() {
    let file = TensorFile::open(&data("ibc_golden.safetensors")).unwrap();
    let store = Parameters::store(Device::Cpu, Kind::Double);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    // [2 observations of 3 | the goal twice] and one action of 2.
    let model = EnergyMlp::new(&store.root(), 2 * 2 * 3 + 2, 16, 4, 0.0, &mut rng);
    let parameters = Parameters::of(store);
    parameters.load(&file, "param.").unwrap();
    let tensor = |name: &str| file.tensor(name).unwrap().shallow_clone();
    let condition =
        legible::learning::data::global_condition(&tensor("obs"), Some(&tensor("goal")));
    let positive = tensor("positive").squeeze_dim(1);
    let negatives = tensor("negatives").squeeze_dim(2);
    let samples = Tensor::cat(&[positive.unsqueeze(1), negatives.shallow_clone()], 1);
    // 3 examples × 6 samples (the positive and 5 negatives).
    let positions = 3 * 6;
    let terms = network_terms(parameters.named().iter().map(|(_, p)| p), positions);
    // The logits and the loss (logsumexp(logits) − logit₀) at the logits' scale.
    let bound = float64_bound(terms, family_scale([&tensor("logits")]));
    let logits = model.forward(&condition, &samples, None);
    assert_within("logits", &logits, &tensor("logits"), bound);
    let loss = model.info_nce(&condition, &positive, &negatives, None);
    assert_within("loss", &loss.reshape([1]), &tensor("loss"), bound);
    loss.backward();
    check_gradients(&parameters, &file, positions);
}

#[test]
fn the_behavior_transformer_and_its_loss_match_pytorch_with_every_gradient() {
    let file = TensorFile::open(&data("cbet_golden.safetensors")).unwrap();
    let tensor = |name: &str| file.tensor(name).unwrap().shallow_clone();
    let store = Parameters::store(Device::Cpu, Kind::Double);
    let shape = legible::baselines::cbet::BetShape {
        observation_dim: 3,
        window: 3,
        width: 8,
        heads: 2,
        layers: 2,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let model = BehaviorTransformer::new(&store.root(), shape, tensor("centers"), 0.0, &mut rng);
    let parameters = Parameters::of(store);
    parameters.load(&file, "param.").unwrap();
    // 2 windows × (3 goal + 3 observation tokens).
    let positions = 2 * 6;
    let terms = network_terms(parameters.named().iter().map(|(_, p)| p), positions);
    let (logits, offsets) = model.forward(&tensor("obs"), &tensor("goal"), None);
    for (name, ours) in [("logits", &logits), ("offsets", &offsets)] {
        let bound = float64_bound(terms, family_scale([&tensor(name)]));
        assert_within(name, ours, &tensor(name), bound);
    }
    let actions = tensor("actions");
    assert_eq!(
        values(&model.bins_of(&actions.reshape([-1, 2]))),
        values(&tensor("bins"))
    );
    // The focal loss plus the offsets' MSE: a sum of non-negative terms, at its own scale.
    let loss = model.loss(&tensor("obs"), &tensor("goal"), &actions, 2.0, 10.0, None);
    let bound = float64_bound(terms, family_scale([&tensor("loss")]));
    assert_within("loss", &loss.reshape([1]), &tensor("loss"), bound);
    loss.backward();
    check_gradients(&parameters, &file, positions);
}

#[test]
fn kmeans_matches_scipys_lloyd_iterations() {
    let file = TensorFile::open(&data("kmeans_golden.safetensors")).unwrap();
    let rows = |name: &str| -> Vec<Vec<f64>> {
        values(file.tensor(name).unwrap())
            .chunks(2)
            .map(<[f64]>::to_vec)
            .collect()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let (centres, labels) = kmeans::lloyd(&rows("points"), rows("initial"), 50, &mut rng);
    let expected = rows("centers");
    // A centre is the mean of at most all the points: that many terms at the points' scale.
    let points = file.tensor("points").unwrap();
    let bound = float64_bound(rows("points").len() as f64, family_scale([points]));
    let difference = max_difference(&centres.concat(), &expected.concat());
    assert!(
        difference <= bound,
        "{centres:?} vs {expected:?}: {difference:e} > {bound:e}"
    );
    let expected: Vec<usize> = values(file.tensor("labels").unwrap())
        .iter()
        .map(|&l| l as usize)
        .collect();
    assert_eq!(labels, expected);
}

// --- Learning a bimodal toy ---------------------------------------------------------------------

/// Two goals; under goal A the demos move x to +0.5 or −0.5 (y at 0), under goal B y to
/// +0.5 or −0.5 (x at 0), with uniform noise of ±0.03. Observations carry the goal's objects.
fn toy_demo(index: usize, rng: &mut ChaCha8Rng) -> Demonstration {
    let goal_a = index.is_multiple_of(2);
    let sign = if (index / 2).is_multiple_of(2) {
        1.0
    } else {
        -1.0
    };
    let steps = 16;
    let objects = if goal_a {
        vec![0.6, 0.15, 0.02, 0.6, -0.15, 0.02]
    } else {
        vec![0.6, -0.15, 0.02, 0.6, 0.15, 0.02]
    };
    let ee = (0..steps)
        .map(|t| [0.3 + 0.005 * t as f64, 0.0, 0.3])
        .collect();
    let actions = (0..steps)
        .map(|_| {
            let mut noise = || 0.03 * (rng.random::<f64>() * 2.0 - 1.0);
            let (x, y) = if goal_a {
                (0.5 * sign, 0.0)
            } else {
                (0.0, 0.5 * sign)
            };
            vec![x + noise(), y + noise(), 0.3, -1.0]
        })
        .collect();
    Demonstration {
        target: if goal_a { "block_left" } else { "block_right" }.into(),
        mode: None,
        ee_position: ee,
        gripper_opening: vec![0.08; steps],
        objects: vec![objects; steps],
        actions,
        goal: None,
    }
}

fn toy_dataset(demos: usize) -> (PathBuf, PathBuf, Dataset) {
    let folder = tempfile::tempdir().unwrap().keep();
    let path = folder.join("dataset.hdf5");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let dataset = Dataset {
        demos: (0..demos).map(|i| toy_demo(i, &mut rng)).collect(),
        env_args: serde_json::json!({ "env_name": "block_reach" }),
    };
    dataset::write(&path, &dataset).unwrap();
    (folder, path, dataset)
}

/// Small baselines on the CPU, one libtorch thread (faster for models this small on 2 cores).
fn toy_study(steps: usize) -> Study {
    tch::set_num_threads(1);
    let mut study = Study::default();
    study.training.device = "cpu".into();
    let ibc = &mut study.ibc;
    ibc.width = 64;
    ibc.layers = 2;
    ibc.negatives = 128;
    ibc.batch_size = 64;
    ibc.steps = steps;
    ibc.warmup_steps = 20;
    ibc.learning_rate = 1e-3;
    ibc.samples = 256;
    ibc.checkpoint_every = 50;
    ibc.seed = 2;
    let c_bet = &mut study.c_bet;
    c_bet.bins = 8;
    c_bet.window = 2;
    c_bet.layers = 2;
    c_bet.heads = 2;
    c_bet.width = 32;
    c_bet.batch_size = 64;
    c_bet.steps = steps;
    c_bet.learning_rate = 1e-3;
    c_bet.checkpoint_every = 50;
    c_bet.seed = 2;
    assert!(study.validate().is_empty(), "{:?}", study.validate());
    study
}

fn train<M: Baseline>(
    study: &Study,
    dataset: &Path,
    demos: &Dataset,
    out: &Path,
    options: TrainOptions,
) -> TrainingReport {
    legible::baselines::train::train::<M>(
        study,
        demos,
        dataset,
        out,
        options,
        &ProgressBar::hidden(),
    )
    .unwrap()
}

/// 200 actions of the trained `M` at goal A's first observations (seeds 0..200).
fn sampled_actions<M: Baseline + 'static>(
    checkpoint: &Path,
    demos: &Dataset,
    arm: &str,
) -> Vec<Vec<f64>>
where
    Trained<M>: TrainedMethod,
{
    let trained = Trained::<M>::load(checkpoint, Device::Cpu).unwrap();
    let demo = &demos.demos[0];
    let observations = legible::learning::data::observations(demo);
    let goal = legible::learning::data::goal(demo);
    let study = Study::default();
    let arm = legible::arms::arm(arm).unwrap();
    let rngs = (0..200).map(ChaCha8Rng::seed_from_u64).collect();
    let mut policy = trained.policy(arm, &study, rngs);
    let window = vec![observations[0].clone(); policy.observation_steps()];
    let targets = vec![goal.clone(); 200];
    let actions = policy
        .act(
            &vec![window; 200],
            &Goals {
                target: &targets,
                opposing: &targets,
            },
        )
        .unwrap();
    assert!(actions.iter().all(|chunk| chunk.len() == 1));
    actions.into_iter().map(|chunk| chunk[0].clone()).collect()
}

/// What goal A's samples look like: the shares with x beyond +0.25 and beyond −0.25 (both
/// with |y| < 0.2, goal A's y), and the share in the gap between the modes, |x| < 0.1, where a
/// unimodal regression would put its mean.
fn mode_shares(actions: &[Vec<f64>]) -> [f64; 3] {
    let share = |keep: &dyn Fn(&[f64]) -> bool| {
        actions.iter().filter(|a| keep(a)).count() as f64 / actions.len() as f64
    };
    [
        share(&|a| a[0] > 0.25 && a[1].abs() < 0.2),
        share(&|a| a[0] < -0.25 && a[1].abs() < 0.2),
        share(&|a| a[0].abs() < 0.1),
    ]
}

/// Both modes at ≥ 25% each, ≤ 15% in the gap. (IBC's samples stay broad around its modes:
/// its last draw is from the energies' softmax; C-BeT's untrained bins already sit on the
/// data, at both goals' modes, so its untrained samples fill the gap with goal B's.)
fn bimodal([plus, minus, gap]: [f64; 3]) -> bool {
    plus >= 0.25 && minus >= 0.25 && gap <= 0.15
}

fn recovers_both_modes<M: Baseline + 'static>(arm: &str)
where
    Trained<M>: TrainedMethod,
{
    let (folder, path, demos) = toy_dataset(16);
    let mut study = toy_study(1000);
    // IBC's energy sharpens slowly: its final draw is from the softmax of the energies.
    study.ibc.steps = 1500;
    let untrained = folder.join("untrained");
    train::<M>(
        &study,
        &path,
        &demos,
        &untrained,
        TrainOptions {
            resume: false,
            stop_after: Some(0),
        },
    );
    let trained = folder.join("trained");
    let report = train::<M>(&study, &path, &demos, &trained, TrainOptions::default());
    assert!(report.final_loss < report.first_loss, "{report:?}");
    let file = <M as Baseline>::CHECKPOINT;
    let shares = mode_shares(&sampled_actions::<M>(&trained.join(file), &demos, arm));
    println!("{arm}: trained, [x > 0.25, x < −0.25, |x| < 0.1] shares {shares:.2?}");
    assert!(bimodal(shares), "{arm} trained: {shares:?}");
    let shares = mode_shares(&sampled_actions::<M>(&untrained.join(file), &demos, arm));
    println!("{arm}: untrained, shares {shares:.2?}");
    assert!(!bimodal(shares), "an untrained {arm} passes: {shares:?}");
}

#[test]
fn ibc_recovers_both_modes_of_a_bimodal_toy() {
    recovers_both_modes::<EnergyMlp>(legible::arms::IBC);
}

#[test]
fn c_bet_recovers_both_modes_of_a_bimodal_toy() {
    recovers_both_modes::<BehaviorTransformer>(legible::arms::C_BET);
}

#[test]
fn sampling_is_reproducible_from_the_seeds_and_independent_of_batch_mates() {
    let (folder, path, demos) = toy_dataset(8);
    let study = toy_study(20);
    for (arm, file) in [
        (legible::arms::IBC, EnergyMlp::CHECKPOINT),
        (legible::arms::C_BET, BehaviorTransformer::CHECKPOINT),
    ] {
        let out = folder.join(arm);
        if arm == legible::arms::IBC {
            train::<EnergyMlp>(&study, &path, &demos, &out, TrainOptions::default());
        } else {
            train::<BehaviorTransformer>(&study, &path, &demos, &out, TrainOptions::default());
        }
        let sample = |seeds: &[u64]| {
            let trained: Box<dyn TrainedMethod> = if arm == legible::arms::IBC {
                Box::new(Trained::<EnergyMlp>::load(&out.join(file), Device::Cpu).unwrap())
            } else {
                Box::new(
                    Trained::<BehaviorTransformer>::load(&out.join(file), Device::Cpu).unwrap(),
                )
            };
            let demo = &demos.demos[0];
            let observations = legible::learning::data::observations(demo);
            let goal = legible::learning::data::goal(demo);
            let rngs = seeds
                .iter()
                .map(|&s| ChaCha8Rng::seed_from_u64(s))
                .collect();
            let mut policy = trained.policy(legible::arms::arm(arm).unwrap(), &study, rngs);
            let window = vec![observations[3].clone(); policy.observation_steps()];
            let targets = vec![goal; seeds.len()];
            policy
                .act(
                    &vec![window; seeds.len()],
                    &Goals {
                        target: &targets,
                        opposing: &targets,
                    },
                )
                .unwrap()
        };
        let first = sample(&[5, 6, 7]);
        assert_eq!(first, sample(&[5, 6, 7]), "{arm}: same seeds");
        // Alone, seed 6 draws what it drew beside 5 and 7 (up to the batch's float rounding).
        let alone = sample(&[6]);
        let gap = (0..4)
            .map(|d| (first[1][0][d] - alone[0][0][d]).abs())
            .fold(0.0, f64::max);
        assert!(gap < 1e-5, "{arm}: seed 6 alone differs by {gap}");
        // Other seeds draw other actions (C-BeT's only draw is the bin: some seeds share one).
        let seeds: Vec<u64> = (0..50).collect();
        let mut drawn: Vec<String> = sample(&seeds)
            .iter()
            .map(|chunk| format!("{:?}", chunk[0]))
            .collect();
        drawn.sort();
        drawn.dedup();
        assert!(drawn.len() >= 2, "{arm}: one action for 50 seeds");
    }
}

/// IBC's options of issue #32: `warm_start` with one sample and one pass keeps the previous
/// step's action exactly (a cold start draws a new one); a final temperature near 0 makes
/// `selection = "sample"` the argmax (at 1 it is not); `resample_shrink` scales each pass's
/// noise by its power; `action_steps` 3 acts three steps a call.
#[test]
fn ibc_warm_start_final_temperature_shrink_and_action_steps_do_what_they_say() {
    let (folder, path, demos) = toy_dataset(8);
    let study = toy_study(20);
    let out = folder.join("ibc");
    train::<EnergyMlp>(&study, &path, &demos, &out, TrainOptions::default());
    let trained =
        Trained::<EnergyMlp>::load(&out.join(EnergyMlp::CHECKPOINT), Device::Cpu).unwrap();
    let demo = &demos.demos[0];
    let observations = legible::learning::data::observations(demo);
    let goal = legible::learning::data::goal(demo);
    let seeds: Vec<u64> = (0..50).collect();
    let arm = legible::arms::arm(legible::arms::IBC).unwrap();
    // Two control steps of 50 environments at the same window.
    let steps = |study: &Study| {
        let rngs = seeds
            .iter()
            .map(|&s| ChaCha8Rng::seed_from_u64(s))
            .collect();
        let mut policy = trained.policy(arm, study, rngs);
        let window = vec![observations[3].clone(); policy.observation_steps()];
        let targets = vec![goal.clone(); seeds.len()];
        let goals = Goals {
            target: &targets,
            opposing: &targets,
        };
        let windows = vec![window; seeds.len()];
        let first = policy.act(&windows, &goals).unwrap();
        (first, policy.act(&windows, &goals).unwrap())
    };
    let mut one = study.clone();
    one.ibc.samples = 1;
    one.ibc.iterations = 1;
    one.ibc.warm_start = true;
    let (first, second) = steps(&one);
    assert_eq!(
        first, second,
        "a warm start with one sample keeps the action"
    );
    one.ibc.warm_start = false;
    let (first, second) = steps(&one);
    assert!(
        first.iter().zip(&second).all(|(a, b)| a != b),
        "a cold start draws a new action every step"
    );
    let (mut sample, mut argmax) = (study.clone(), study.clone());
    argmax.ibc.selection = legible::settings::Selection::Argmax;
    assert_ne!(
        steps(&sample).0,
        steps(&argmax).0,
        "at T = 1 a draw is not the argmax"
    );
    sample.ibc.final_temperature = 1e-6;
    assert_eq!(
        steps(&sample).0,
        steps(&argmax).0,
        "at T → 0 a draw is the argmax"
    );
    // `resample_shrink` s: pass i perturbs by σ·sⁱ. With one sample every pass keeps it, so
    // after three passes the action is u + σ n₁ + σ s n₂ (after two, u + σ n₁), the draws the
    // same whatever s: the third pass adds s times what it adds at s = 1 (the unnormalization
    // is affine).
    let mut one = study.clone();
    one.ibc.samples = 1;
    one.ibc.resample_std = 0.05;
    let at = |iterations: usize, shrink: f64| {
        let mut s = one.clone();
        s.ibc.iterations = iterations;
        s.ibc.resample_shrink = shrink;
        steps(&s).0
    };
    let (two, full, half) = (at(2, 1.0), at(3, 1.0), at(3, 0.5));
    let flat = |chunks: &[Vec<Vec<f64>>]| -> Vec<f64> {
        chunks.iter().flatten().flatten().copied().collect()
    };
    let (two, full, half) = (flat(&two), flat(&full), flat(&half));
    for ((t, f), h) in two.iter().zip(&full).zip(&half) {
        assert!((f - t).abs() > 1e-6, "the third pass perturbs: {t} {f}");
        assert!(((h - t) - 0.5 * (f - t)).abs() < 1e-9, "{t} {f} {h}");
    }
    // `action_steps` 3: the energy scores three actions, and a call returns all three.
    let mut three = study.clone();
    three.ibc.action_steps = 3;
    let out = folder.join("ibc-3");
    let report = train::<EnergyMlp>(&three, &path, &demos, &out, TrainOptions::default());
    assert!(report.final_loss.is_finite(), "{report:?}");
    let trained =
        Trained::<EnergyMlp>::load(&out.join(EnergyMlp::CHECKPOINT), Device::Cpu).unwrap();
    let rngs = seeds
        .iter()
        .map(|&s| ChaCha8Rng::seed_from_u64(s))
        .collect();
    let mut policy = trained.policy(arm, &study, rngs);
    let window = vec![observations[3].clone(); policy.observation_steps()];
    let targets = vec![goal.clone(); seeds.len()];
    let chunks = policy
        .act(
            &vec![window; seeds.len()],
            &Goals {
                target: &targets,
                opposing: &targets,
            },
        )
        .unwrap();
    assert!(chunks.iter().all(|chunk| chunk.len() == 3), "{chunks:?}");
}

// --- Resuming -------------------------------------------------------------------------------------

/// Every tensor of a checkpoint but its meta, as bytes.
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

fn resumes_bitwise<M: Baseline>() {
    let (folder, path, demos) = toy_dataset(8);
    let study = toy_study(30);
    let whole = train::<M>(
        &study,
        &path,
        &demos,
        &folder.join("whole"),
        TrainOptions::default(),
    );
    let out = folder.join("pieces");
    let stop = TrainOptions {
        resume: false,
        stop_after: Some(17),
    };
    assert_eq!(train::<M>(&study, &path, &demos, &out, stop).step, 17);
    let error = legible::baselines::train::train::<M>(
        &study,
        &demos,
        &path,
        &out,
        TrainOptions::default(),
        &ProgressBar::hidden(),
    )
    .unwrap_err()
    .to_string();
    assert!(error.contains("pass --resume"), "{error}");
    let resume = TrainOptions {
        resume: true,
        stop_after: None,
    };
    let second = train::<M>(&study, &path, &demos, &out, resume);
    assert_eq!((second.resumed_from, second.step), (Some(17), 30));
    assert!(checkpoint_tensors(&whole.checkpoint) == checkpoint_tensors(&second.checkpoint));
    // Another seed trains other weights.
    let mut other = study.clone();
    other.ibc.seed += 1;
    other.c_bet.seed += 1;
    let third = train::<M>(
        &other,
        &path,
        &demos,
        &folder.join("other"),
        TrainOptions::default(),
    );
    assert!(checkpoint_tensors(&whole.checkpoint) != checkpoint_tensors(&third.checkpoint));
    // Other settings refuse to resume, naming the key.
    let mut changed = study.clone();
    changed.ibc.learning_rate *= 2.0;
    changed.c_bet.learning_rate *= 2.0;
    let error = legible::baselines::train::train::<M>(
        &changed,
        &demos,
        &path,
        &out,
        resume,
        &ProgressBar::hidden(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        error.contains(&format!("{}.learning_rate", M::SECTION)),
        "{error}"
    );
}

#[test]
fn an_interrupted_ibc_run_resumed_equals_the_uninterrupted_run_bitwise() {
    resumes_bitwise::<EnergyMlp>();
}

#[test]
fn an_interrupted_c_bet_run_resumed_equals_the_uninterrupted_run_bitwise() {
    resumes_bitwise::<BehaviorTransformer>();
}

#[test]
fn legible_train_c_bet_killed_and_resumed_equals_the_uninterrupted_run() {
    let (folder, dataset, _) = toy_dataset(8);
    let study = folder.join("study.toml");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/scenes/block_reach.xml");
    std::fs::write(
        &study,
        format!(
            "[scene]\nmjcf = \"{}\"\n\n[training]\ndevice = \"cpu\"\n\n[c_bet]\nbins = 8\n\
             window = 2\nlayers = 2\nheads = 2\nwidth = 32\nbatch_size = 64\nsteps = 400\n\
             checkpoint_every = 10\n",
            scene.display()
        ),
    )
    .unwrap();
    let legible = |out: &Path, resume: bool| {
        let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_legible"));
        command
            .args(["--quiet", "train"])
            .arg(&study)
            .arg("--dataset")
            .arg(&dataset)
            .arg("--out")
            .arg(out)
            .args(["--method", "c-bet"])
            .env("OMP_NUM_THREADS", "1");
        if resume {
            command.arg("--resume");
        }
        command
    };
    let whole = folder.join("whole");
    // --resume with nothing to continue says so (even with --quiet), then starts.
    let started = legible(&whole, true).output().unwrap();
    assert!(started.status.success());
    assert!(
        String::from_utf8_lossy(&started.stderr).contains(&format!(
            "--resume: there is no {} to continue; starting a new training",
            whole.join(BehaviorTransformer::CHECKPOINT).display()
        )),
        "{}",
        String::from_utf8_lossy(&started.stderr)
    );
    // A baseline's checkpoint given for the diffusion network names what it is.
    let error = legible::diffusion::TrainedModel::load(
        &whole.join(BehaviorTransformer::CHECKPOINT),
        tch::Device::Cpu,
    )
    .unwrap_err()
    .to_string();
    assert!(
        error.contains(
            "a checkpoint of c-bet (`legible train --method c-bet`), not of the diffusion \
             network: evaluate it with --arm c-bet"
        ),
        "{error}"
    );
    let killed = folder.join("killed");
    let mut child = legible(&killed, false)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let checkpoint = killed.join(BehaviorTransformer::CHECKPOINT);
    let started = std::time::Instant::now();
    while !checkpoint.exists() && started.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let meta: serde_json::Value = serde_json::from_slice(
        &TensorFile::open(&checkpoint)
            .unwrap()
            .bytes("meta.json")
            .unwrap(),
    )
    .unwrap();
    let step = meta["step"].as_u64().unwrap();
    assert!(step < 400, "the run finished before it was killed");
    let output = legible(&killed, true).output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        text.contains(&format!("step 400/400, resumed from step {step}")),
        "{text}"
    );
    assert!(
        checkpoint_tensors(&checkpoint)
            == checkpoint_tensors(&whole.join(BehaviorTransformer::CHECKPOINT))
    );
}

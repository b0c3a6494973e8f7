//! Recording scripted demos in MuJoCo: the demos of a batch run in parallel environments,
//! through the controller every rollout uses ([`MujocoSim::step`], one bridge call per control
//! step for the whole batch), recorded at the control rate.
//!
//! Attempt i has its own generator, ChaCha8 seeded with the study's seed on stream i: its
//! target (block i mod K), mode, block jitter, via-point, duration and noise depend on the
//! seed and i alone, not on the batch size. Attempts run in index order, skipping targets that
//! already have their share; the first successes of each target are kept, so the dataset does
//! not depend on the batch size either.

use std::collections::BTreeMap;

use indicatif::ProgressBar;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::script::{GRIPPER_OPEN, Start, script};
use super::{Blocks, Criteria, Failure, Mode, Target, judge, positions};
use crate::demos::DemosError;
use crate::demos::{Playing, play_scripts};
use crate::engine::{Action, Demonstration, EngineError, MujocoSim};
use crate::settings::Study;

/// At most this many attempts per requested demo before giving up.
pub const MAX_ATTEMPTS_PER_DEMO: usize = 3;

/// The kept demos and what it took to get them.
#[derive(Debug, Clone)]
pub struct Recorded {
    /// Successful demos, in attempt order.
    pub demos: Vec<Demonstration>,
    /// Attempts judged until every target had its share.
    pub attempts: usize,
    /// The attempts that failed among those.
    pub failures: Vec<FailedAttempt>,
}

/// A dropped demo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FailedAttempt {
    pub index: usize,
    pub target: Target,
    pub mode: Mode,
    pub failure: Failure,
}

/// Records `study.demos.count` successful demos (fewer only on error), updating `progress`
/// (length: the count; position: demos kept).
pub fn record(
    study: &Study,
    blocks: &Blocks,
    progress: &ProgressBar,
) -> Result<Recorded, DemosError> {
    let settings = &study.demos;
    let scene = &study.scene;
    let sim = MujocoSim::load(
        &scene.mjcf,
        &crate::engine::SceneObject::bodies(blocks.names()),
        settings.environments,
        scene.control_hz,
        scene.jitter_m,
    )?;
    let criteria = Criteria::of(study);
    let shares = blocks.shares(settings.count);
    let limit = MAX_ATTEMPTS_PER_DEMO * settings.count;
    let mut kept: Vec<Vec<(usize, Demonstration)>> = vec![Vec::new(); blocks.len()];
    let mut failures: Vec<FailedAttempt> = Vec::new();
    let mut attempts = 0;
    let mut next = 0;
    progress.set_length(settings.count as u64);
    let missing = |kept: &[Vec<(usize, Demonstration)>], target: Target| {
        kept[target.index()].len() < shares[target.index()]
    };
    while blocks.targets().any(|target| missing(&kept, target)) {
        let mut batch = Vec::new();
        while batch.len() < settings.environments && next < limit {
            if missing(&kept, blocks.demo_target(next)) {
                batch.push(Attempt::new(
                    settings.seed,
                    next,
                    blocks.demo_target(next),
                    study,
                ));
            }
            next += 1;
        }
        if batch.is_empty() {
            let target = blocks
                .targets()
                .find(|&target| missing(&kept, target))
                .expect("the loop runs while a target is missing demos");
            let kept = kept[target.index()].len();
            let failed = failures.iter().filter(|f| f.target == target).count();
            return Err(DemosError::TooManyFailures {
                target: blocks.name(target).to_string(),
                kept,
                wanted: shares[target.index()],
                attempts: kept + failed,
                failures: failure_counts(&failures),
            });
        }
        let demos = run_batch(&sim, blocks, &mut batch, study)?;
        for (attempt, demo) in batch.iter().zip(demos) {
            if !missing(&kept, attempt.target) {
                continue; // a surplus success or failure past the target's share
            }
            attempts += 1;
            match judge(&demo, attempt.target, &criteria) {
                Ok(_) => kept[attempt.target.index()].push((attempt.index, demo)),
                Err(failure) => failures.push(FailedAttempt {
                    index: attempt.index,
                    target: attempt.target,
                    mode: attempt.mode,
                    failure,
                }),
            }
        }
        progress.set_position(kept.iter().map(Vec::len).sum::<usize>() as u64);
        progress.set_message(format!("{attempts} attempts, {} failed", failures.len()));
    }
    let mut demos: Vec<(usize, Demonstration)> = kept.into_iter().flatten().collect();
    demos.sort_by_key(|(index, _)| *index);
    Ok(Recorded {
        demos: demos.into_iter().map(|(_, demo)| demo).collect(),
        attempts,
        failures,
    })
}

/// Failures counted by kind, sorted by kind.
pub fn failure_counts(failures: &[FailedAttempt]) -> BTreeMap<&'static str, usize> {
    let mut counts = BTreeMap::new();
    for failed in failures {
        *counts.entry(failed.failure.kind()).or_default() += 1;
    }
    counts
}

/// One try at a demo, with the generator of everything random about it.
struct Attempt {
    index: usize,
    target: Target,
    mode: Mode,
    reset_seed: u64,
    rng: ChaCha8Rng,
}

impl Attempt {
    fn new(seed: u64, index: usize, target: Target, study: &Study) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(index as u64);
        let mode = Mode::draw(&study.demos.modes, &mut rng);
        Self {
            index,
            target,
            mode,
            reset_seed: rng.random(),
            rng,
        }
    }
}

/// Runs the attempts side by side, one per environment (the spare environments hold still),
/// and records each until its script ends.
fn run_batch(
    sim: &MujocoSim,
    blocks: &Blocks,
    batch: &mut [Attempt],
    study: &Study,
) -> Result<Vec<Demonstration>, EngineError> {
    let environments = sim.environments();
    let seeds: Vec<u64> = (0..environments)
        .map(|env| batch.get(env).map_or(0, |attempt| attempt.reset_seed))
        .collect();
    let observation = sim.reset(&seeds)?;
    let dt = study.scene.control_dt();
    let scripts: Vec<Vec<Action>> = (0..environments)
        .map(|env| {
            let start = Start {
                ee_position: observation.ee_position[env],
                blocks: positions(&observation.objects[env]),
            };
            match batch.get_mut(env) {
                Some(attempt) => script(
                    attempt.target,
                    attempt.mode,
                    &start,
                    &study.demos,
                    dt,
                    &mut attempt.rng,
                ),
                None => vec![crate::engine::action(start.ee_position, GRIPPER_OPEN, None)],
            }
        })
        .collect();
    let mut demos: Vec<Demonstration> = batch
        .iter()
        .map(|attempt| Demonstration::empty(blocks.name(attempt.target), Some(attempt.mode.name())))
        .collect();
    play_scripts(
        sim,
        observation,
        &scripts,
        &mut demos,
        Playing::UntilTheLastEnds,
    )?;
    Ok(demos)
}

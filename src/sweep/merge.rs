//! Merging shard directories into one sweep result (`sweep.json`): the shards must come from
//! the same grid, settings and checkpoint, and cover the grid exactly once. The statistics are
//! computed here, point by point in grid order from one generator seeded with
//! `evaluation.first_seed`, so any split into shards gives the same bytes as the whole grid.
//! A kitchen sweep's success is its object count ([`super::results::SuccessMeasure`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rand::SeedableRng;

use super::SweepError;
use super::results::{DdimCost, PointResult, SuccessMeasure, SweepResults, success_of};
use super::run::{MANIFEST_FORMAT, Manifest, point_file};
use super::tuned::{diffusion_policy_point, tuned_point};
use crate::eval::Episode;
use crate::eval::read_episodes;
use crate::report::results::{ArmResult, normalized_scores};
use crate::run_dir::RunDir;
use crate::settings::Study;
use crate::stats::bootstrap_mean_ci95;

/// One shard directory, read.
struct ShardFiles {
    dir: PathBuf,
    manifest: Manifest,
}

/// Merges `shard_dirs` (any order); also returns the study the shards ran (from the first
/// one's `config.toml`).
pub fn merge(shard_dirs: &[PathBuf]) -> Result<(SweepResults, Study), SweepError> {
    let shards = shard_dirs
        .iter()
        .map(|dir| read_manifest(dir))
        .collect::<Result<Vec<_>, _>>()?;
    let Some(first) = shards.first() else {
        return Err(SweepError::NoShards);
    };
    for shard in &shards[1..] {
        let (a, b) = (&first.manifest, &shard.manifest);
        let differs = [
            ("study", a.study != b.study),
            (
                "settings_key (the study's settings)",
                a.settings_key != b.settings_key,
            ),
            (
                "checkpoint_sha256 (the checkpoint)",
                a.checkpoint_sha256 != b.checkpoint_sha256,
            ),
            ("grid", a.grid != b.grid),
            ("shard count", a.shard.count != b.shard.count),
        ];
        if let Some((field, _)) = differs.iter().find(|(_, differs)| *differs) {
            return Err(SweepError::Mismatch {
                dir: shard.dir.clone(),
                message: format!(
                    "its {field} differs from that of {} — shards of different sweeps",
                    first.dir.display()
                ),
            });
        }
    }
    let count = first.manifest.shard.count;
    let mut by_index: BTreeMap<usize, &ShardFiles> = BTreeMap::new();
    for shard in &shards {
        if let Some(other) = by_index.insert(shard.manifest.shard.index, shard) {
            return Err(SweepError::DuplicateShard {
                shard: shard.manifest.shard.to_string(),
                dirs: [other.dir.clone(), shard.dir.clone()],
            });
        }
    }
    if let Some(missing) = (0..count).find(|index| !by_index.contains_key(index)) {
        return Err(SweepError::MissingShard {
            shard: format!("{missing}/{count}"),
            given: shards
                .iter()
                .map(|s| s.manifest.shard.to_string())
                .collect(),
        });
    }
    let study = RunDir::new(&first.dir).study()?;
    let grid = &first.manifest.grid;
    let mut episodes: Vec<Option<Vec<Episode>>> = vec![None; grid.len()];
    for shard in by_index.values() {
        for &index in &shard.manifest.points {
            let file = point_file(&shard.dir, &grid[index]);
            if !file.exists() {
                return Err(SweepError::Incomplete {
                    dir: shard.dir.clone(),
                    message: format!(
                        "{} is missing: run `legible sweep --shard {}` again to finish it",
                        file.display(),
                        shard.manifest.shard
                    ),
                });
            }
            let read = read_episodes(&file)?;
            if read.len() != study.sweep.seeds {
                return Err(SweepError::Incomplete {
                    dir: shard.dir.clone(),
                    message: format!(
                        "{} has {} episodes, the sweep {}",
                        file.display(),
                        read.len(),
                        study.sweep.seeds
                    ),
                });
            }
            episodes[index] = Some(read);
        }
    }
    // The group swept (the kitchen's difficulty; `None`: the task's one group) and whether
    // its success is a count.
    let task = crate::tasks::Task::of_study(&study)?;
    let difficulty = task.sweep_group(&study)?.name;
    let naming = task.sweep_naming(difficulty.as_deref());
    let success = success_of(naming.count);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(study.evaluation.first_seed);
    let resamples = study.evaluation.bootstrap_resamples;
    let points: Vec<PointResult> = grid
        .iter()
        .zip(&episodes)
        .map(|(point, episodes)| {
            let episodes = episodes.as_deref().unwrap_or_default();
            let scores = normalized_scores(episodes);
            let arm = ArmResult::of(episodes, &scores, resamples, &mut rng);
            let outcomes: Vec<f64> = episodes
                .iter()
                .filter_map(|e| success.per_episode(e))
                .collect();
            PointResult {
                point: point.clone(),
                arm,
                success_ci95: bootstrap_mean_ci95(&outcomes, resamples, &mut rng),
            }
        })
        .collect();
    let results = SweepResults {
        study: first.manifest.study.clone(),
        checkpoint_sha256: first.manifest.checkpoint_sha256.clone(),
        seeds: study.sweep.seeds,
        diffusion_policy: diffusion_policy_point(&points),
        tuned: tuned_point(&points, study.sweep.success_margin, success),
        success_margin: study.sweep.success_margin,
        ddim_cost: ddim_cost(&points, success),
        points,
        difficulty,
        naming,
    };
    Ok((results, study))
}

fn read_manifest(dir: &Path) -> Result<ShardFiles, SweepError> {
    let path = dir.join("manifest.json");
    let not_a_shard = |message: String| SweepError::NotAShard {
        dir: dir.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(&path)
        .map_err(|error| not_a_shard(format!("cannot read manifest.json: {error}")))?;
    let manifest: Manifest = serde_json::from_str(&text)
        .map_err(|error| not_a_shard(format!("manifest.json: {error}")))?;
    if manifest.format != MANIFEST_FORMAT {
        return Err(not_a_shard(format!(
            "manifest.json has format {:?}, this build reads {MANIFEST_FORMAT:?}",
            manifest.format
        )));
    }
    Ok(ShardFiles {
        dir: dir.to_path_buf(),
        manifest,
    })
}

/// The DDPM reference point against the same setting sampled with the sweep's DDIM.
fn ddim_cost(points: &[PointResult], success: SuccessMeasure) -> Option<DdimCost> {
    let ddpm = points
        .iter()
        .position(|p| p.point.ddim_steps == 0 && p.point.families.is_empty())?;
    let reference = &points[ddpm].point;
    let ddim = points.iter().position(|p| {
        p.point.ddim_steps > 0
            && (p.point.w, p.point.alpha, p.point.gamma)
                == (reference.w, reference.alpha, reference.gamma)
    })?;
    let difference = |a: Option<f64>, b: Option<f64>| Some(a? - b?);
    Some(DdimCost {
        ddim,
        ddpm,
        legibility_difference: difference(
            points[ddim].arm.legibility_mean,
            points[ddpm].arm.legibility_mean,
        ),
        success_difference: difference(
            success.of(&points[ddim].arm),
            success.of(&points[ddpm].arm),
        ),
    })
}

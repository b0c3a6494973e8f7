//! The kitchen's `legible demos` stage: record demos that each complete
//! `kitchen.objects_per_demo` objects, write `dataset.hdf5`, draw `figures/dataset`, and
//! summarize.
//!
//! Attempt i does the objects of subset i mod C(m, k) (the k-object subsets of the sequence,
//! in lexicographic order, so every subset and every o*, o⁻ pair is covered), in sequence
//! order (`order = "fixed"`) or in an order drawn from its generator (`"varied"`). Its
//! generator is ChaCha8 seeded with `demos.seed` on stream i, so a demo depends on the seed
//! and i alone, not on the batch. Attempts run in index order; each subset keeps its first
//! successes up to its share (`demos.count` / C(m, k), the remainder one each to the first
//! subsets). A demo is kept when every one of its objects is at its goal at the end, their
//! first completions come in the order it did them, and no other object reached its goal;
//! the rest are dropped and counted by kind.
//!
//! A demo's `target` attribute lists its objects in the order done, joined by `+`
//! (`microwave+kettle+bottom_burner+top_burner`); its `mode` is `fixed` or `varied`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::ProgressBar;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::DemoOrder;
use super::Kitchen;
use super::script::{GRIPPER_OPEN, Start, script};
use crate::demos::DemosError;
use crate::demos::{Playing, play_scripts};
use crate::engine::{Action, Dataset, Demonstration, EngineError, MujocoSim, dataset};
use crate::settings::Study;

/// At most this many attempts per requested demo before giving up.
pub const MAX_ATTEMPTS_PER_DEMO: usize = 3;

/// Why a demo was dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Failure {
    /// One of its objects is not at its goal at the end.
    Missed,
    /// Its objects were completed, but not in the order it did them.
    OutOfOrder,
    /// An object it was not doing reached its goal.
    Disturbed,
}

impl Failure {
    pub fn kind(self) -> &'static str {
        match self {
            Self::Missed => "missed",
            Self::OutOfOrder => "out_of_order",
            Self::Disturbed => "disturbed",
        }
    }
}

/// What the stage wrote and found.
#[derive(Debug, Clone, serde::Serialize)]
pub struct KitchenDemosReport {
    pub dataset: PathBuf,
    pub figures: [PathBuf; 2],
    /// `figures/demo_completions.png|svg` ([`draw_completions`]).
    pub completions: [PathBuf; 2],
    pub demos: usize,
    /// Attempts judged, and the failures among them by kind.
    pub attempts: usize,
    pub failures: BTreeMap<&'static str, usize>,
    /// Kept demos per subset (objects joined by `+`).
    pub per_subset: BTreeMap<String, usize>,
    /// The longest and the mean demo (control steps): the longest is Eq. 9's t_max.
    pub longest_steps: usize,
    pub mean_steps: f64,
    pub recording_seconds: f64,
}

impl std::fmt::Display for KitchenDemosReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let failures: Vec<String> = self
            .failures
            .iter()
            .map(|(kind, count)| format!("{count} {kind}"))
            .collect();
        writeln!(
            f,
            "{} demos over {} subsets in {} attempts ({} failed{}), {:.1} s",
            self.demos,
            self.per_subset.len(),
            self.attempts,
            self.failures.values().sum::<usize>(),
            if failures.is_empty() {
                String::new()
            } else {
                format!(": {}", failures.join(", "))
            },
            self.recording_seconds
        )?;
        writeln!(
            f,
            "demo length: mean {:.1} control steps, longest {} (t_max of Eq. 9)",
            self.mean_steps, self.longest_steps
        )?;
        writeln!(f, "dataset: {}", self.dataset.display())?;
        writeln!(f, "figure: {}", self.figures[0].display())?;
        write!(f, "figure: {}", self.completions[0].display())
    }
}

/// The k-object subsets of m objects, in lexicographic order.
pub fn subsets(m: usize, k: usize) -> Vec<Vec<usize>> {
    fn extend(from: usize, m: usize, k: usize, prefix: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if prefix.len() == k {
            out.push(prefix.clone());
            return;
        }
        for next in from..m {
            prefix.push(next);
            extend(next + 1, m, k, prefix, out);
            prefix.pop();
        }
    }
    let mut out = Vec::new();
    extend(0, m, k, &mut Vec::new(), &mut out);
    out
}

/// Judges a recorded demo that did the objects `order`.
pub fn judge(kitchen: &Kitchen, demo: &Demonstration, order: &[usize]) -> Result<(), Failure> {
    let completions = kitchen.completions(&demo.objects);
    let last = demo.objects.last().ok_or(Failure::Missed)?;
    if order.iter().any(|&i| !kitchen.objects()[i].at_goal(last)) {
        return Err(Failure::Missed);
    }
    if (0..kitchen.objects().len()).any(|i| !order.contains(&i) && completions[i].is_some()) {
        return Err(Failure::Disturbed);
    }
    let steps: Vec<usize> = order.iter().filter_map(|&i| completions[i]).collect();
    if steps.windows(2).any(|pair| pair[0] >= pair[1]) {
        return Err(Failure::OutOfOrder);
    }
    Ok(())
}

/// One try at a demo.
struct Attempt {
    index: usize,
    subset: usize,
    order: Vec<usize>,
    reset_seed: u64,
    rng: ChaCha8Rng,
}

impl Attempt {
    fn new(seed: u64, index: usize, subsets: &[Vec<usize>], order: DemoOrder) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(index as u64);
        let subset = index % subsets.len();
        let mut objects = subsets[subset].clone();
        if order == DemoOrder::Varied {
            objects.shuffle(&mut rng);
        }
        Self {
            index,
            subset,
            order: objects,
            reset_seed: rng.random(),
            rng,
        }
    }
}

/// The name of a demo that did `order`: its objects joined by `+`.
pub fn order_name(kitchen: &Kitchen, order: &[usize]) -> String {
    order
        .iter()
        .map(|&i| kitchen.names()[i].as_str())
        .collect::<Vec<_>>()
        .join("+")
}

/// Records the study's demos into `out/dataset.hdf5` and draws them.
pub fn run(
    study: &Study,
    kitchen: &Kitchen,
    out: &Path,
    progress: &ProgressBar,
) -> Result<KitchenDemosReport, DemosError> {
    let started = Instant::now();
    let settings = &study.demos;
    let sim = MujocoSim::load(
        &study.scene.mjcf,
        &kitchen.observed(),
        settings.environments,
        study.scene.control_hz,
        study.scene.jitter_m,
    )?;
    let all = subsets(kitchen.objects().len(), kitchen.settings().objects_per_demo);
    let shares = crate::demos::equal_shares(settings.count, all.len());
    let share = |subset: usize| shares[subset];
    let mut kept: Vec<Vec<(usize, Demonstration)>> = vec![Vec::new(); all.len()];
    let mut failures: BTreeMap<&'static str, usize> = BTreeMap::new();
    let (mut attempts, mut next) = (0, 0);
    let limit = MAX_ATTEMPTS_PER_DEMO * settings.count.max(all.len());
    let missing =
        |kept: &[Vec<(usize, Demonstration)>], subset: usize| kept[subset].len() < share(subset);
    progress.set_length(settings.count as u64);
    while (0..all.len()).any(|s| missing(&kept, s)) {
        let mut batch = Vec::new();
        while batch.len() < settings.environments && next < limit {
            let attempt = Attempt::new(settings.seed, next, &all, kitchen.settings().order);
            if missing(&kept, attempt.subset) {
                batch.push(attempt);
            }
            next += 1;
        }
        if batch.is_empty() {
            let subset = (0..all.len())
                .find(|&s| missing(&kept, s))
                .expect("one is missing");
            return Err(DemosError::TooManyFailures {
                target: order_name(kitchen, &all[subset]),
                kept: kept[subset].len(),
                wanted: share(subset),
                attempts,
                failures,
            });
        }
        let demos = run_batch(&sim, kitchen, &mut batch, study)?;
        for (attempt, demo) in batch.iter().zip(demos) {
            if !missing(&kept, attempt.subset) {
                continue;
            }
            attempts += 1;
            match judge(kitchen, &demo, &attempt.order) {
                Ok(()) => kept[attempt.subset].push((attempt.index, demo)),
                Err(failure) => *failures.entry(failure.kind()).or_default() += 1,
            }
        }
        progress.set_position(kept.iter().map(Vec::len).sum::<usize>() as u64);
        progress.set_message(format!(
            "{attempts} attempts, {} failed",
            failures.values().sum::<usize>()
        ));
    }
    let recording_seconds = started.elapsed().as_secs_f64();
    progress.finish_and_clear();
    let mut per_subset = BTreeMap::new();
    for (subset, demos) in all.iter().zip(&kept) {
        per_subset.insert(order_name(kitchen, subset), demos.len());
    }
    let mut demos: Vec<(usize, Demonstration)> = kept.into_iter().flatten().collect();
    demos.sort_by_key(|(index, _)| *index);
    let demos: Vec<Demonstration> = demos.into_iter().map(|(_, demo)| demo).collect();
    let lengths: Vec<usize> = demos.iter().map(Demonstration::steps).collect();

    let dataset = Dataset {
        demos,
        env_args: crate::demos::env_args(
            study,
            "kitchen",
            serde_json::to_value(kitchen.settings().without_tuned()).unwrap_or_default(),
        )?,
    };
    let run = crate::run_dir::RunDir::new(out);
    let dataset_path = run.dataset();
    dataset::write(&dataset_path, &dataset)?;
    // Coloured by each demo's first object.
    let by_first: Vec<Demonstration> = dataset
        .demos
        .iter()
        .map(|demo| Demonstration {
            target: demo
                .target
                .split('+')
                .next()
                .unwrap_or_default()
                .to_string(),
            ..demo.clone()
        })
        .collect();
    let title = format!(
        "kitchen demonstrations from above: {} demos, by first object",
        dataset.demos.len()
    );
    let figures = crate::demos::draw_dataset(study, kitchen.names(), &by_first, title, out)?;
    let completions = draw_completions(kitchen, study, &dataset.demos, out)?;
    Ok(KitchenDemosReport {
        dataset: dataset_path,
        figures,
        completions,
        demos: lengths.len(),
        attempts,
        failures,
        per_subset,
        longest_steps: lengths.iter().copied().max().unwrap_or(0),
        mean_steps: lengths.iter().sum::<usize>() as f64 / lengths.len().max(1) as f64,
        recording_seconds,
    })
}

/// `figures/demo_completions.png|svg` of the run directory `out`: each kept demo a row, in
/// recording order, with a mark at each object's first completion (control step), coloured by
/// object; the episode's limit (`scene.t_max_s`) dashed, which every demo must end before for a
/// policy to repeat it.
fn draw_completions(
    kitchen: &Kitchen,
    study: &Study,
    demos: &[Demonstration],
    out: &Path,
) -> Result<[PathBuf; 2], DemosError> {
    use crate::plot::timeline_view::{TimelinePanel, TimelineRow, TimelineView};
    let names = kitchen.names();
    let rows = demos
        .iter()
        .map(|demo| TimelineRow {
            completions: kitchen.completions(&demo.objects),
        })
        .collect();
    let limit = study.scene.max_steps();
    let longest = demos.iter().map(Demonstration::steps).max().unwrap_or(0);
    let view = TimelineView {
        title: format!(
            "{} kitchen demos: each object's first completion; dashed: the episode's limit",
            demos.len()
        ),
        panels: vec![TimelinePanel {
            title: "demos, in recording order (control steps)".into(),
            rows,
        }],
        objects: names
            .iter()
            .map(|name| {
                let colour = crate::plot::rollouts_view::target_colour(names, name);
                (name.clone(), colour)
            })
            .collect(),
        o_star: None,
        o_minus: None,
        steps: longest.max(limit),
        row_name: "demo",
        t_max: limit,
    };
    Ok(crate::plot::save(
        &view,
        &crate::run_dir::RunDir::new(out).figure("demo_completions"),
    )?)
}

/// Runs the attempts side by side, one per environment (spare environments hold still), each
/// until its script ends.
fn run_batch(
    sim: &MujocoSim,
    kitchen: &Kitchen,
    batch: &mut [Attempt],
    study: &Study,
) -> Result<Vec<Demonstration>, EngineError> {
    let environments = sim.environments();
    let seeds: Vec<u64> = (0..environments)
        .map(|env| batch.get(env).map_or(0, |attempt| attempt.reset_seed))
        .collect();
    let observation = sim.reset(&seeds)?;
    let mut handle_path = super::arms::handle_path_of(kitchen, sim);
    let mut scripts: Vec<Vec<Action>> = Vec::with_capacity(environments);
    for env in 0..environments {
        let start = Start {
            ee_position: observation.ee_position[env],
            objects: observation.objects[env].clone(),
        };
        scripts.push(match batch.get_mut(env) {
            Some(attempt) => script(
                kitchen,
                &attempt.order,
                &start,
                study,
                &mut handle_path,
                &mut attempt.rng,
            )?,
            None => vec![kitchen.action(start.ee_position, GRIPPER_OPEN, 0.0)],
        });
    }
    let mut demos: Vec<Demonstration> = batch
        .iter()
        .map(|attempt| {
            let mode = match kitchen.settings().order {
                DemoOrder::Fixed => "fixed",
                DemoOrder::Varied => "varied",
            };
            Demonstration::empty(&order_name(kitchen, &attempt.order), Some(mode))
        })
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subsets_are_every_combination_in_lexicographic_order() {
        let four = subsets(7, 4);
        assert_eq!(four.len(), 35);
        assert_eq!(four[0], [0, 1, 2, 3]);
        assert_eq!(four[34], [3, 4, 5, 6]);
        assert!(four.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(subsets(3, 2), [vec![0, 1], vec![0, 2], vec![1, 2]]);
    }
}

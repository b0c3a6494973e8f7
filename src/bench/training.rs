//! `legible bench training`: training schedules (steps, peak learning rate, batch) of the
//! study's network raced on one dataset in one process, each from the study's seed as `legible
//! train` starts it. The runs take turns step by step (which one goes first rotates), so the
//! machine's drift and load fall on all of them alike.
//!
//! The first schedule is the reference: its final validation loss is the target, and each run
//! reports the first validation (every `training.validation_every` steps) at or below it, the
//! steps and the seconds it took, and those seconds over the reference's total. Every run also
//! reports where its step's time goes: drawing the batch, the network's forward, backward and
//! AdamW, the EMA, and validation (amortized per step).

use std::path::{Path, PathBuf};

use indicatif::ProgressBar;
use serde::{Deserialize, Serialize};

use crate::diffusion::UnetConfig;
use crate::diffusion::train::Session;
use crate::engine::Dataset;
use crate::learning::{LearningError, device};
use crate::plot::band_view::{BandSeries, BandView};
use crate::plot::{self, PlotError};
use crate::settings::Study;

/// What a schedule changes in `[training]`; the rest (warm-up included) stays the study's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    pub steps: usize,
    pub learning_rate: f64,
    pub batch_size: usize,
}

impl Schedule {
    /// `STEPS:LR` or `STEPS:LR:BATCH` (batch: `default_batch` when left out), e.g.
    /// `20000:1e-4`.
    pub fn parse(text: &str, default_batch: usize) -> Result<Self, String> {
        let fields: Vec<&str> = text.split(':').collect();
        if !(2..=3).contains(&fields.len()) {
            return Err(format!(
                "{text:?}: expected STEPS:LEARNING_RATE or STEPS:LEARNING_RATE:BATCH"
            ));
        }
        let count = |name: &str, field: &str| match field.parse::<usize>() {
            Ok(value) if value >= 1 => Ok(value),
            _ => Err(format!(
                "{text:?}: {name} must be a whole number ≥ 1, got {field:?}"
            )),
        };
        let learning_rate = match fields[1].parse::<f64>() {
            Ok(rate) if rate > 0.0 && rate.is_finite() => rate,
            _ => {
                return Err(format!(
                    "{text:?}: the learning rate must be a positive number, got {:?}",
                    fields[1]
                ));
            }
        };
        Ok(Self {
            steps: count("steps", fields[0])?,
            learning_rate,
            batch_size: match fields.get(2) {
                Some(field) => count("the batch", field)?,
                None => default_batch,
            },
        })
    }

    /// `20000 × 1e-4, batch 128`.
    pub fn label(&self) -> String {
        format!(
            "{} × {:e}, batch {}",
            self.steps, self.learning_rate, self.batch_size
        )
    }
}

/// One validation of a run.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct ValidationPoint {
    pub step: usize,
    /// Seconds of this run's own steps (validations included) up to here.
    pub seconds: f64,
    pub loss: f64,
}

/// Mean milliseconds a step spends in each phase.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct StepCost {
    pub batch_ms: f64,
    /// Forward, MSE, backward and AdamW.
    pub network_ms: f64,
    pub ema_ms: f64,
    /// Validation time over all steps.
    pub validation_ms: f64,
}

/// One schedule's run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ScheduleRun {
    pub schedule: Schedule,
    pub seconds: f64,
    pub steps_per_second: f64,
    pub cost: StepCost,
    pub validation: Vec<ValidationPoint>,
    /// The first validation at or below the target; `None` if it never got there.
    pub reaches_target: Option<ValidationPoint>,
    /// `reaches_target.seconds` over the reference run's `seconds`.
    pub time_ratio: Option<f64>,
}

/// The race.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrainingBench {
    pub dataset: PathBuf,
    pub network: UnetConfig,
    pub parameters: usize,
    pub threads: i32,
    /// The reference run's final validation loss.
    pub target_loss: f64,
    pub runs: Vec<ScheduleRun>,
}

/// Runs every schedule of `schedules` (the first the reference) on `dataset` on the study's
/// device, one bar each on `bars`.
pub fn bench_training(
    study: &Study,
    dataset: &Dataset,
    dataset_path: &Path,
    schedules: &[Schedule],
    bars: &dyn Fn(&Schedule) -> ProgressBar,
) -> Result<TrainingBench, LearningError> {
    if schedules.is_empty() {
        return Err(LearningError::Input("no schedule to run".into()));
    }
    if study.training.validation_fraction == 0.0 {
        return Err(LearningError::Input(
            "training.validation_fraction = 0: the race needs held-out demos for its target".into(),
        ));
    }
    let device = device(&study.training.device)?;
    let settings: Vec<_> = schedules
        .iter()
        .map(|schedule| crate::settings::TrainingSettings {
            steps: schedule.steps,
            learning_rate: schedule.learning_rate,
            batch_size: schedule.batch_size,
            ..study.training.clone()
        })
        .collect();
    let mut sessions = settings
        .iter()
        .map(|settings| {
            Session::fresh(
                settings,
                study.score.action_steps,
                dataset,
                dataset_path,
                device,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let bars: Vec<ProgressBar> = schedules.iter().map(bars).collect();
    for (bar, schedule) in bars.iter().zip(schedules) {
        bar.set_length(schedule.steps as u64);
    }
    // Per run: seconds of [batch, network, EMA, validation] summed, and the validations.
    let mut phases = vec![[0.0f64; 4]; sessions.len()];
    let mut curves: Vec<Vec<ValidationPoint>> = vec![Vec::new(); sessions.len()];
    let mut round = 0;
    loop {
        let mut stepped = false;
        for offset in 0..sessions.len() {
            let index = (round + offset) % sessions.len();
            let session = &mut sessions[index];
            if session.step() == schedules[index].steps {
                continue;
            }
            stepped = true;
            let seconds = session.advance();
            for (sum, phase) in phases[index].iter_mut().zip(seconds) {
                *sum += phase;
            }
            if let Some(&(step, loss)) = session.validation_history().last()
                && curves[index].last().is_none_or(|point| point.step != step)
            {
                curves[index].push(ValidationPoint {
                    step,
                    seconds: phases[index].iter().sum(),
                    loss,
                });
                bars[index].set_message(format!("validation {loss:.4}"));
            }
            bars[index].set_position(session.step() as u64);
        }
        if !stepped {
            break;
        }
        round += 1;
    }
    for bar in &bars {
        bar.finish_and_clear();
    }
    let parameters = sessions[0].parameter_count();
    let network = sessions[0].network().clone();
    Ok(race(
        schedules,
        &phases,
        curves,
        dataset_path,
        network,
        parameters,
    ))
}

/// The runs' summaries from their phase sums and validation curves.
fn race(
    schedules: &[Schedule],
    phases: &[[f64; 4]],
    curves: Vec<Vec<ValidationPoint>>,
    dataset_path: &Path,
    network: UnetConfig,
    parameters: usize,
) -> TrainingBench {
    let target_loss = curves[0].last().map_or(f64::NAN, |point| point.loss);
    let reference_seconds: f64 = phases[0].iter().sum();
    let runs = schedules
        .iter()
        .zip(phases)
        .zip(curves)
        .map(|((&schedule, sums), validation)| {
            let seconds: f64 = sums.iter().sum();
            let per_step = |sum: f64| 1e3 * sum / schedule.steps as f64;
            let reaches_target = validation
                .iter()
                .copied()
                .find(|point| point.loss <= target_loss);
            ScheduleRun {
                schedule,
                seconds,
                steps_per_second: schedule.steps as f64 / seconds.max(1e-9),
                cost: StepCost {
                    batch_ms: per_step(sums[0]),
                    network_ms: per_step(sums[1]),
                    ema_ms: per_step(sums[2]),
                    validation_ms: per_step(sums[3]),
                },
                time_ratio: reaches_target.map(|point| point.seconds / reference_seconds),
                reaches_target,
                validation,
            }
        })
        .collect();
    TrainingBench {
        dataset: dataset_path.to_path_buf(),
        network,
        parameters,
        threads: tch::get_num_threads(),
        target_loss,
        runs,
    }
}

/// The race as a table: per run its time, where a step's time goes, and when it reached the
/// target; then the validation curves side by side.
pub fn format_table(bench: &TrainingBench) -> String {
    let mut text = format!(
        "ConditionalUnet1D {:?}, {} parameters, {} libtorch threads, on {}\n\
         target: the reference's final validation loss {:.4}\n\n\
         | schedule | steps/s | total (s) | batch (ms) | network (ms) | EMA (ms) | validation \
         (ms/step) | final validation | reaches the target at | in (s) | time / reference |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
        bench.network.down_dims,
        bench.parameters,
        bench.threads,
        bench.dataset.display(),
        bench.target_loss,
    );
    for run in &bench.runs {
        let (at, seconds, ratio) = match (run.reaches_target, run.time_ratio) {
            (Some(point), Some(ratio)) => (
                format!("step {}", point.step),
                format!("{:.1}", point.seconds),
                format!("{ratio:.2}"),
            ),
            _ => ("never".into(), "—".into(), "—".into()),
        };
        text += &format!(
            "| {} | {:.2} | {:.1} | {:.2} | {:.2} | {:.2} | {:.2} | {:.4} | {at} | {seconds} | \
             {ratio} |\n",
            run.schedule.label(),
            run.steps_per_second,
            run.seconds,
            run.cost.batch_ms,
            run.cost.network_ms,
            run.cost.ema_ms,
            run.cost.validation_ms,
            run.validation.last().map_or(f64::NAN, |point| point.loss),
        );
    }
    text += "\nvalidation loss by step\n\n| step |";
    for run in &bench.runs {
        text += &format!(" {} |", run.schedule.label());
    }
    text += "\n|---|";
    text += &"---|".repeat(bench.runs.len());
    text += "\n";
    let mut steps: Vec<usize> = bench
        .runs
        .iter()
        .flat_map(|run| run.validation.iter().map(|point| point.step))
        .collect();
    steps.sort_unstable();
    steps.dedup();
    for step in steps {
        text += &format!("| {step} |");
        for run in &bench.runs {
            text += &match run.validation.iter().find(|point| point.step == step) {
                Some(point) => format!(" {:.4} |", point.loss),
                None => " |".into(),
            };
        }
        text += "\n";
    }
    text
}

/// `base.png|svg`: each run's validation loss over its own training seconds, the target as a
/// grey line.
pub fn write_figure(bench: &TrainingBench, base: &Path) -> Result<[PathBuf; 2], PlotError> {
    const COLOURS: [plotters::style::RGBColor; 4] = [
        plotters::style::RGBColor(90, 90, 90),
        plotters::style::RGBColor(31, 119, 180),
        plotters::style::RGBColor(214, 39, 40),
        plotters::style::RGBColor(44, 160, 44),
    ];
    let points = || bench.runs.iter().flat_map(|run| &run.validation);
    // Up to 4× the target: the first validations, far above it, would flatten the part that
    // decides the race, and are left out.
    let top = points()
        .map(|point| point.loss)
        .fold(0.0, f64::max)
        .min(4.0 * bench.target_loss);
    let right = points().map(|point| point.seconds).fold(0.0, f64::max);
    let target = BandSeries {
        label: format!("target {:.4}", bench.target_loss),
        colour: plotters::style::RGBColor(190, 190, 190),
        x: vec![0.0, right],
        centre: vec![bench.target_loss; 2],
        band: vec![[bench.target_loss; 2]; 2],
    };
    let series = bench
        .runs
        .iter()
        .enumerate()
        .map(|(index, run)| {
            let shown: Vec<&ValidationPoint> = run
                .validation
                .iter()
                .filter(|point| point.loss <= top)
                .collect();
            BandSeries {
                label: run.schedule.label(),
                colour: COLOURS[index % COLOURS.len()],
                x: shown.iter().map(|point| point.seconds).collect(),
                centre: shown.iter().map(|point| point.loss).collect(),
                band: shown.iter().map(|point| [point.loss; 2]).collect(),
            }
        })
        .chain(std::iter::once(target))
        .collect();
    let view = BandView {
        series,
        title: format!(
            "Validation loss (EMA weights) against training time, {:?}",
            bench.network.down_dims
        ),
        x_desc: "training time (s)".into(),
        y_desc: "validation loss".into(),
        x_range: (0.0, right.max(1e-9) * 1.02),
        y_range: (0.0, top.max(1e-9) * 1.05),
        legend: plotters::chart::SeriesLabelPosition::UpperRight,
        x_ticks: |value| format!("{value:.0}"),
        y_ticks: |value| format!("{value:.3}"),
    };
    plot::save(&view, base)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedules_parse_and_bad_ones_name_their_field() {
        assert_eq!(
            Schedule::parse("20000:1e-4", 128),
            Ok(Schedule {
                steps: 20000,
                learning_rate: 1e-4,
                batch_size: 128
            })
        );
        assert_eq!(Schedule::parse("10:3e-4:64", 128).unwrap().batch_size, 64);
        assert!(
            Schedule::parse("10", 1)
                .unwrap_err()
                .contains("STEPS:LEARNING_RATE")
        );
        assert!(Schedule::parse("0:1e-4", 1).unwrap_err().contains("steps"));
        assert!(
            Schedule::parse("10:-1", 1)
                .unwrap_err()
                .contains("learning rate")
        );
        assert!(
            Schedule::parse("10:1e-4:x", 1)
                .unwrap_err()
                .contains("batch")
        );
    }

    #[test]
    fn the_race_finds_the_first_validation_at_the_target() {
        let point = |step, seconds, loss| ValidationPoint {
            step,
            seconds,
            loss,
        };
        let schedules = [
            Schedule::parse("4:1e-4", 2).unwrap(),
            Schedule::parse("2:3e-4", 2).unwrap(),
            Schedule::parse("2:1e-5", 2).unwrap(),
        ];
        let curves = vec![
            vec![point(2, 2.0, 0.5), point(4, 4.0, 0.3)],
            vec![point(1, 1.0, 0.4), point(2, 2.0, 0.29)],
            vec![point(2, 2.0, 0.6)],
        ];
        let phases = [
            [1.0, 2.0, 0.5, 0.5],
            [0.5, 1.0, 0.25, 0.25],
            [0.5, 1.0, 0.25, 0.25],
        ];
        let config = UnetConfig {
            input_dim: 10,
            global_cond_dim: 4,
            diffusion_step_embed_dim: 8,
            down_dims: vec![8],
            kernel_size: 3,
            n_groups: 8,
        };
        let bench = race(&schedules, &phases, curves, Path::new("d"), config, 1);
        assert_eq!(bench.target_loss, 0.3);
        assert_eq!(bench.runs[0].time_ratio, Some(1.0));
        assert_eq!(bench.runs[1].reaches_target.unwrap().step, 2);
        assert_eq!(bench.runs[1].time_ratio, Some(0.5));
        assert!(bench.runs[2].reaches_target.is_none());
        assert_eq!(bench.runs[0].cost.network_ms, 500.0);
        assert_eq!(bench.runs[0].steps_per_second, 1.0);
        let dir = tempfile::tempdir().unwrap();
        let [png, svg] = write_figure(&bench, &dir.path().join("race")).unwrap();
        assert_eq!(&std::fs::read(png).unwrap()[..4], b"\x89PNG");
        assert!(
            std::fs::read_to_string(svg)
                .unwrap()
                .contains("target 0.3000")
        );
        let table = format_table(&bench);
        assert!(table.contains("| 2 × 1e-5, batch 2 |"), "{table}");
        assert!(table.contains("never"), "{table}");
        assert!(table.contains("| 1 | | 0.4000 | |"), "{table}");
    }
}

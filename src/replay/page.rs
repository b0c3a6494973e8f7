//! `legible replay`: chosen rollouts of a run side by side in one 3-D page (Drake's Meshcat,
//! `engine::meshcat`), each in its own copy of the scene, played together and looped; the
//! target marked green and the other goal red, the end-effector trace drawn, each rollout
//! named by its arm and seed in the page's caption.

use std::path::{Path, PathBuf};

use super::{ReplayError, RunMotion};
use crate::engine::EngineError;
use crate::engine::meshcat::{Animated, Page, write_page};
use crate::eval::Episode;

/// A replay page that cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum PageError {
    #[error(transparent)]
    Replay(#[from] ReplayError),
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// Boxed: the task's errors are large.
    #[error(transparent)]
    Task(Box<crate::tasks::TaskError>),
    #[error(transparent)]
    Write(#[from] crate::files::WriteError),
}

impl From<crate::tasks::TaskError> for PageError {
    fn from(error: crate::tasks::TaskError) -> Self {
        Self::Task(Box::new(error))
    }
}

/// Writes the page of `episodes` of `motion`'s run to `out`, atomically.
pub fn write(motion: &RunMotion, episodes: &[&Episode], out: &Path) -> Result<Page, PageError> {
    let task = &motion.task;
    let objects = task.objects();
    let marked: Vec<(&str, &str)> = episodes
        .iter()
        .map(|episode| task.marked_objects(episode))
        .collect::<Result<_, _>>()?;
    let rollouts: Vec<Animated<'_>> = episodes
        .iter()
        .zip(marked)
        .map(|(episode, (target, other))| Animated {
            label: format!("{} · seed {}", episode.arm, episode.seed),
            arm: &episode.arm,
            seed: episode.seed,
            control_dt: episode.control_dt,
            joint_path: &episode.joint_path,
            object_states: &episode.object_states,
            ee_path: &episode.ee_path,
            target,
            other,
        })
        .collect();
    let cannot_write = |source| crate::files::WriteError {
        path: out.to_path_buf(),
        source,
    };
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        crate::files::create_dir_all(parent).map_err(cannot_write)?;
    }
    // Refused here, before the page is built, if the folder takes no files.
    let temporary = crate::files::temporary_path(out);
    std::fs::File::create(&temporary).map_err(cannot_write)?;
    let page = crate::files::discard_on_error(
        &temporary,
        write_page(&motion.study.scene.mjcf, objects, &rollouts, &temporary),
    )?;
    crate::files::commit(&temporary, out)?;
    Ok(page)
}

/// Time into the animation of the frame [`screenshot`] draws: the reach under way, before the
/// hand hides the target's marker.
pub const FRAME_AT_MS: u64 = 1500;

/// Writes `png`, a frame of the page `page` at [`FRAME_AT_MS`], atomically; `false` where
/// there is no Chromium to draw it.
pub fn screenshot(page: &Path, png: &Path) -> Result<bool, PageError> {
    let temporary = crate::files::temporary_path(png);
    let drawn = crate::files::discard_on_error(
        &temporary,
        crate::engine::meshcat::screenshot(page, &temporary, FRAME_AT_MS),
    )?;
    if drawn {
        crate::files::commit(&temporary, png)?;
    }
    Ok(drawn)
}

/// The replay page beside a published run's figures, and a frame of it.
pub const REPLAY_PAGE: &str = "replay.html";
pub const REPLAY_FRAME: &str = "replay.png";

/// Writes the 3-D replay of each arm's first seed of `run_dir` (its rollout group `group`) to
/// `folder`/[`REPLAY_PAGE`] and, where Chromium is installed, a frame of it to
/// [`REPLAY_FRAME`]; returns the paths written.
pub fn publish(
    run_dir: &Path,
    group: Option<&str>,
    folder: &Path,
) -> Result<Vec<PathBuf>, PageError> {
    let mut written = Vec::new();
    let motion = super::RunMotion::read(run_dir, group)?;
    let first_seeds = motion.select(None, &[])?;
    let page = folder.join(REPLAY_PAGE);
    write(&motion, &first_seeds, &page)?;
    let frame = folder.join(REPLAY_FRAME);
    if screenshot(&page, &frame)? {
        written.push(frame);
    } else {
        eprintln!(
            "no chromium: {} is not redrawn (Debian: apt-get install chromium)",
            frame.display()
        );
    }
    written.push(page);
    Ok(written)
}

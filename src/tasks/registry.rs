//! The tasks a study file may name in `[scene] task`: the built-in ones, one line each in
//! [`BUILT_IN`], and any a program using the library adds with [`register`] before it loads a
//! study (a task defined outside the crate, as `tests/` does with one of its own).

use std::sync::{LazyLock, RwLock};

use super::{TaskError, TaskKind};
use crate::settings::Study;

/// A task's registry entry: its name (`[scene] task`) and how it is built from a study.
#[derive(Clone, Copy)]
pub struct TaskEntry {
    pub name: &'static str,
    /// The task of `study` (its scene, and its own settings section where it has one).
    pub build: fn(&Study) -> Result<Box<dyn TaskKind>, TaskError>,
    /// Its own settings section, where it has one: parsed and validated by the task, kept in
    /// [`Study::sections`].
    pub section: Option<&'static dyn crate::settings::TaskSection>,
}

impl std::fmt::Debug for TaskEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TaskEntry")
            .field("name", &self.name)
            .field("section", &self.section.map(|s| s.name()))
            .finish()
    }
}

/// The tasks of this crate, in the order their names are listed.
pub const BUILT_IN: [TaskEntry; 2] = [super::block_reach::task::ENTRY, super::kitchen::task::ENTRY];

static REGISTRY: LazyLock<RwLock<Vec<TaskEntry>>> =
    LazyLock::new(|| RwLock::new(BUILT_IN.to_vec()));

/// Adds `entry` (or replaces the entry of its name): every study loaded after names it.
pub fn register(entry: TaskEntry) {
    let mut tasks = REGISTRY
        .write()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    tasks.retain(|task| task.name != entry.name);
    tasks.push(entry);
}

/// The entry named `name`.
pub fn entry(name: &str) -> Option<TaskEntry> {
    entries().into_iter().find(|entry| entry.name == name)
}

/// Every entry, built-in first.
pub fn entries() -> Vec<TaskEntry> {
    REGISTRY
        .read()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
        .clone()
}

/// Every task's name.
pub fn names() -> Vec<String> {
    entries()
        .iter()
        .map(|entry| entry.name.to_string())
        .collect()
}

/// The registry as the settings see it.
pub struct Registry;

impl crate::settings::TaskCatalog for Registry {
    fn section_of(&self, name: &str) -> Option<Option<&'static dyn crate::settings::TaskSection>> {
        entry(name).map(|entry| entry.section)
    }
    fn names(&self) -> Vec<String> {
        names()
    }
    fn owner_of(&self, section: &str) -> Option<String> {
        entries()
            .into_iter()
            .find(|entry| entry.section.is_some_and(|s| s.name() == section))
            .map(|entry| entry.name.to_string())
    }
}

/// Reads, resolves and validates the study file at `path`, its task one of the registry's.
pub fn load_study(path: &std::path::Path) -> Result<Study, crate::settings::SettingsError> {
    Study::load_with(path, &Registry)
}

/// Parses `text` as the study file at `path`, its task one of the registry's.
pub fn parse_study(
    text: &str,
    path: &std::path::Path,
) -> Result<Study, crate::settings::SettingsError> {
    Study::parse_with(text, path, &Registry)
}

//! From byte spans to what a person looks for: the line and the dotted key.

use std::ops::Range;
use std::path::Path;

use toml::de::{DeTable, DeValue};

use super::{LocatedProblem, Problem};

/// Places a validation problem at the line of its key (`None` when the file does not set it).
pub fn locate(text: &str, path: &Path, problem: Problem) -> LocatedProblem {
    // A list entry (`sweep.w[3]`) is on the line of its list's key.
    let key = problem.key.split('[').next().unwrap_or(&problem.key);
    let line = DeTable::parse(text).ok().and_then(|document| {
        entries(document.get_ref())
            .into_iter()
            .find(|entry| entry.key.join(".") == key)
            .map(|entry| line_of(text, entry.key_span.start))
    });
    LocatedProblem {
        path: path.to_path_buf(),
        line,
        key: problem.key,
        message: problem.message,
    }
}

/// Places a syntax or deserialization error: its line from toml's span, its key from the entry
/// whose key or value holds that span.
pub fn locate_parse_error(text: &str, path: &Path, error: &toml::de::Error) -> LocatedProblem {
    let start = error.span().map_or(0, |span| span.start);
    let line = line_of(text, start);
    let key = DeTable::parse(text)
        .ok()
        .and_then(|document| key_at(document.get_ref(), start))
        .unwrap_or_else(|| key_on_line(text, line));
    LocatedProblem {
        path: path.to_path_buf(),
        line: Some(line),
        key,
        message: error.message().trim().to_string(),
    }
}

/// One key of the document, at any depth.
struct Entry {
    key: Vec<String>,
    key_span: Range<usize>,
    value_span: Range<usize>,
}

/// Every key of `table` and of the tables inside it, depth first.
fn entries(table: &DeTable<'_>) -> Vec<Entry> {
    let mut found = Vec::new();
    collect(table, &[], &mut found);
    found
}

fn collect(table: &DeTable<'_>, prefix: &[String], found: &mut Vec<Entry>) {
    for (key, value) in table.iter() {
        let mut path = prefix.to_vec();
        path.push(key.get_ref().to_string());
        if let DeValue::Table(inner) = value.get_ref() {
            collect(inner, &path, found);
        }
        found.push(Entry {
            key: path,
            key_span: key.span(),
            value_span: value.span(),
        });
    }
}

/// The dotted key whose name, or else whose value, contains byte `position` (the deepest).
fn key_at(table: &DeTable<'_>, position: usize) -> Option<String> {
    let found = entries(table);
    let deepest = |holds: &dyn Fn(&Entry) -> bool| {
        found
            .iter()
            .filter(|entry| holds(entry))
            .max_by_key(|entry| entry.key.len())
            .map(|entry| entry.key.join("."))
    };
    deepest(&|entry| entry.key_span.contains(&position))
        .or_else(|| deepest(&|entry| entry.value_span.contains(&position)))
}

/// For text that does not parse: what stands left of `=` on the line, or the line itself.
fn key_on_line(text: &str, line: usize) -> String {
    let content = text.lines().nth(line - 1).unwrap_or("").trim();
    content
        .split_once('=')
        .map_or(content, |(key, _)| key.trim())
        .to_string()
}

/// 1-based line of byte `position`.
fn line_of(text: &str, position: usize) -> usize {
    1 + text.as_bytes()[..position.min(text.len())]
        .iter()
        .filter(|&&byte| byte == b'\n')
        .count()
}

//! Progress where people look for it: bars on a terminal; in a log (stderr redirected to a
//! file, a SLURM job's output), plain lines, as tqdm writes them there — a line when a stage
//! begins and ends, and every bar's line when bars come or go and every [`LOG_PERIOD`] while
//! they run (step, rate, time left, the loss: whatever the bar shows); nothing with `--quiet`.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle, TermLike};

/// How often a log gets the bars' lines while nothing else changes.
pub const LOG_PERIOD: Duration = Duration::from_secs(30);

/// Where progress goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    Bars,
    Log,
    Quiet,
}

impl Output {
    /// `Quiet` if asked, `Bars` when stderr is a terminal, `Log` otherwise.
    pub fn of(quiet: bool) -> Self {
        match (quiet, std::io::stderr().is_terminal()) {
            (true, _) => Self::Quiet,
            (false, true) => Self::Bars,
            (false, false) => Self::Log,
        }
    }

    /// The draw target of this output's bars.
    pub fn target(self) -> ProgressDrawTarget {
        match self {
            Self::Bars => ProgressDrawTarget::stderr(),
            Self::Log => ProgressDrawTarget::term_like_with_hz(Box::new(LogLines::default()), 1),
            Self::Quiet => ProgressDrawTarget::hidden(),
        }
    }

    /// A bar of unknown length yet, drawn with `template` (indicatif's).
    pub fn bar(self, template: &str) -> ProgressBar {
        ProgressBar::with_draw_target(Some(0), self.target()).with_style(style(template))
    }

    /// A line for the reader on a terminal or in a log (not with `--quiet`): what a command
    /// did that its flags do not show.
    pub fn say(self, line: &str) {
        if self != Self::Quiet {
            eprintln!("{line}");
        }
    }

    /// A plain line in a log (a stage begun, done); on a terminal the bars say it.
    pub fn note(self, line: &str) {
        if self == Self::Log {
            eprintln!("{line}");
        }
    }
}

/// A bar style from an indicatif template.
pub fn style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template).expect("a valid progress template")
}

/// Width the bars are laid out in, wide enough that no line wraps.
const LOG_WIDTH: u16 = 240;

/// A terminal that is a log: indicatif draws a frame (every bar's line, each padded with
/// spaces to the width) and flushes; the frame's new lines go to stderr as plain lines when a
/// bar came or went or [`LOG_PERIOD`] has passed. Cursor movements, which only redraw in
/// place, are ignored.
#[derive(Debug, Default)]
struct LogLines {
    state: Mutex<LogState>,
}

#[derive(Debug, Default)]
struct LogState {
    /// The frame being drawn: finished lines, and the one being written.
    lines: Vec<String>,
    current: String,
    /// The last frame taken in, and when lines were last written.
    seen: Vec<String>,
    at: Option<Instant>,
}

impl LogLines {
    fn state(&self) -> std::sync::MutexGuard<'_, LogState> {
        self.state
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

impl LogState {
    fn end_line(&mut self) {
        let line = std::mem::take(&mut self.current);
        let line = line.trim_end();
        if !line.is_empty() {
            self.lines.push(line.to_string());
        }
    }

    /// The frame's new lines (those not in the last frame seen) if they are due in the log:
    /// when a bar came or went, or a period after the last lines written.
    fn due(&mut self, now: Instant) -> Option<Vec<String>> {
        self.end_line();
        let frame = std::mem::take(&mut self.lines);
        let changed = frame.len() != self.seen.len();
        let period = self.at.is_none_or(|at| now - at >= LOG_PERIOD);
        let new: Vec<String> = frame
            .iter()
            .filter(|line| !self.seen.contains(line))
            .cloned()
            .collect();
        if !(changed || period) {
            return None;
        }
        self.seen = frame;
        if new.is_empty() {
            return None;
        }
        self.at = Some(now);
        Some(new)
    }
}

impl TermLike for LogLines {
    fn width(&self) -> u16 {
        LOG_WIDTH
    }

    fn height(&self) -> u16 {
        u16::MAX
    }

    fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }

    fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }

    fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }

    fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }

    fn write_line(&self, text: &str) -> std::io::Result<()> {
        let mut state = self.state();
        state.current.push_str(text);
        state.end_line();
        Ok(())
    }

    /// A line's text, or the spaces that pad it to the width (which end it).
    fn write_str(&self, text: &str) -> std::io::Result<()> {
        let mut state = self.state();
        if !text.is_empty() && text.trim().is_empty() {
            state.end_line();
        } else {
            state.current.push_str(text.trim_start_matches('\r'));
        }
        Ok(())
    }

    fn clear_line(&self) -> std::io::Result<()> {
        Ok(())
    }

    fn flush(&self) -> std::io::Result<()> {
        let due = self.state().due(Instant::now());
        if let Some(lines) = due {
            let mut stderr = std::io::stderr().lock();
            for line in lines {
                use std::io::Write;
                writeln!(stderr, "{line}")?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(log: &LogLines, lines: &[&str]) {
        for line in lines {
            log.write_str(line).unwrap();
            log.write_str(&" ".repeat(10)).unwrap();
        }
    }

    #[test]
    fn a_log_gets_a_frame_when_bars_come_or_go_and_once_a_period() {
        let log = LogLines::default();
        let start = Instant::now();
        frame(&log, &["study 0/7", "  demos 1/200"]);
        assert_eq!(
            log.state().due(start),
            Some(vec!["study 0/7".into(), "  demos 1/200".into()])
        );
        frame(&log, &["study 0/7", "  demos 2/200"]);
        assert_eq!(
            log.state().due(start + Duration::from_secs(1)),
            None,
            "too soon"
        );
        frame(&log, &["study 0/7"]);
        assert_eq!(
            log.state().due(start + Duration::from_secs(2)),
            None,
            "a bar went, and what is left was written"
        );
        frame(&log, &["study 1/7", "  train 0/20"]);
        assert_eq!(
            log.state().due(start + Duration::from_secs(3)),
            Some(vec!["study 1/7".into(), "  train 0/20".into()]),
            "a bar came"
        );
        frame(&log, &["study 1/7", "  train 0/20"]);
        assert_eq!(log.state().due(start + LOG_PERIOD * 2), None, "nothing new");
        frame(&log, &["study 1/7", "  train 9/20"]);
        assert_eq!(
            log.state().due(start + LOG_PERIOD * 2),
            Some(vec!["  train 9/20".into()]),
            "a period passed"
        );
    }
}

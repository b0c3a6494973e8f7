//! Validation findings, keyed by the dotted TOML key they are about.

/// An invalid value or combination of values.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Dotted key, `demos.transit_s`.
    pub key: String,
    pub message: String,
}

/// Collects [`Problem`]s under a key prefix (one per section or sub-table).
pub struct Problems<'a> {
    prefix: String,
    found: &'a mut Vec<Problem>,
}

impl<'a> Problems<'a> {
    /// A collector at the top of the file.
    pub fn new(found: &'a mut Vec<Problem>) -> Self {
        Self {
            prefix: String::new(),
            found,
        }
    }

    /// A collector for the table `name` inside this one.
    pub fn section(&mut self, name: &str) -> Problems<'_> {
        Problems {
            prefix: self.key(name),
            found: self.found,
        }
    }

    /// Records that `key` (in this table) is invalid.
    pub fn invalid(&mut self, key: &str, message: impl Into<String>) {
        let key = self.key(key);
        self.found.push(Problem {
            key,
            message: message.into(),
        });
    }

    /// `value` must be finite and > 0.
    pub fn positive(&mut self, key: &str, value: f64) {
        if !(value.is_finite() && value > 0.0) {
            self.invalid(key, format!("must be a positive number, got {value}"));
        }
    }

    /// `value` must be finite and ≥ 0.
    pub fn non_negative(&mut self, key: &str, value: f64) {
        if !(value.is_finite() && value >= 0.0) {
            self.invalid(key, format!("must be a number ≥ 0, got {value}"));
        }
    }

    /// `[low, high]` must be finite with low ≤ high, inside `[min, max]`.
    pub fn interval(&mut self, key: &str, [low, high]: [f64; 2], [min, max]: [f64; 2]) {
        if !(low.is_finite() && high.is_finite() && low <= high) {
            self.invalid(
                key,
                format!("must be [low, high] with low ≤ high, got [{low}, {high}]"),
            );
        } else if low < min || high > max {
            self.invalid(
                key,
                format!("must lie within [{min}, {max}], got [{low}, {high}]"),
            );
        }
    }

    fn key(&self, name: &str) -> String {
        if self.prefix.is_empty() {
            name.to_string()
        } else {
            format!("{}.{name}", self.prefix)
        }
    }
}

//! Errors for bad input: every one names where the input came from (a file, or the command
//! line), the key and the offending value, and fits on one line.

use std::fmt;
use std::path::Path;

/// An input that `downwash` refuses, with enough context for the user to find and fix it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct InputError {
    /// The file the input came from, or `command line` for flags.
    pub origin: String,
    /// The dotted key path, e.g. `surface[0].section[1].chord`, or a flag such as `--mach`.
    pub key: String,
    /// The offending value as written (or as parsed), empty when there is none.
    pub value: String,
    /// Why the value is refused.
    pub reason: String,
}

impl InputError {
    pub fn new(
        source: impl Into<String>,
        key: impl Into<String>,
        value: impl fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        Self {
            origin: source.into(),
            key: key.into(),
            value: readable(value.to_string()),
            reason: reason.into(),
        }
    }

    /// An error about a command-line flag.
    pub fn flag(flag: &str, value: impl fmt::Display, reason: impl Into<String>) -> Self {
        Self::new("command line", flag, value, reason)
    }

    /// An error about a file as a whole (it cannot be read, or it is not TOML).
    pub fn file(path: &Path, reason: impl Into<String>) -> Self {
        Self::new(path.display().to_string(), "", "", reason)
    }
}

/// A number written without an exponent and far from 1 (`1e300` prints 301 digits) is shown
/// with one; anything else as it is.
fn readable(text: String) -> String {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v != 0.0 && (v.abs() >= 1e9 || v.abs() < 1e-6) => {
            format!("{v:e}")
        }
        _ => text,
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        match (self.key.is_empty(), self.value.is_empty()) {
            (true, _) => {}
            (false, true) => write!(f, ": {}", self.key)?,
            (false, false) => write!(f, ": {} = {}", self.key, self.value)?,
        }
        // Some parser messages span several lines; the user gets one.
        let reason = self.reason.split_whitespace().collect::<Vec<_>>().join(" ");
        write!(f, ": {reason}")
    }
}

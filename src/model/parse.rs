//! TOML to typed model, with errors that carry the key path and the source position.

use super::InputError;
use serde::de::DeserializeOwned;

/// Parses `text` into `T`, rejecting unknown keys; the error names `source`, the key path and,
/// where the parser knows it, the line.
pub fn from_toml<T: DeserializeOwned>(text: &str, source: &str) -> Result<T, InputError> {
    let deserializer =
        toml::Deserializer::parse(text).map_err(|e| syntax_error(text, source, &e))?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        let position = inner.span().map(|s| position_of(text, s.start));
        // For an unknown key the span is the key itself, which the path already names.
        let value = match inner.span() {
            Some(_) if inner.message().starts_with("unknown field") => String::new(),
            Some(span) => snippet(text, span),
            None => String::new(),
        };
        let message = match suggestion(inner.message()) {
            Some(near) => format!("{}; did you mean `{near}`?", inner.message()),
            None => inner.message().to_string(),
        };
        let reason = match position {
            Some((line, column)) => format!("{message} (line {line}, column {column})"),
            None => message,
        };
        let key = if key == "." { String::new() } else { key };
        InputError::new(source, key, value, reason)
    })
}

fn syntax_error(text: &str, source: &str, error: &toml::de::Error) -> InputError {
    let reason = match error.span() {
        Some(span) => {
            let (line, column) = position_of(text, span.start);
            format!(
                "not valid TOML at line {line}, column {column}: {}",
                error.message()
            )
        }
        None => format!("not valid TOML: {}", error.message()),
    };
    InputError::new(source, "", "", reason)
}

/// Line and column (both from 1, the column in characters) of a byte offset.
fn position_of(text: &str, byte: usize) -> (usize, usize) {
    let before = text.get(..byte.min(text.len())).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().unwrap_or("").chars().count() + 1;
    (line, column)
}

/// For serde's "unknown field `x`, expected one of `a`, `b`" (or "expected `a`"), the expected
/// name nearest to `x` when it is near enough to be a typo.
fn suggestion(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    let (unknown, expected) = rest.split_once('`')?;
    let names: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    let (distance, near) = names
        .iter()
        .map(|n| (edit_distance(unknown, n), *n))
        .min()?;
    (distance <= (unknown.chars().count() / 3).max(2)).then(|| near.to_string())
}

/// Levenshtein distance in characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitution = diagonal + usize::from(ca != *cb);
            diagonal = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

/// The offending text, shortened to one line.
fn snippet(text: &str, span: std::ops::Range<usize>) -> String {
    let raw = text.get(span).unwrap_or("");
    let first_line = raw.lines().next().unwrap_or("").trim();
    if first_line.chars().count() > 60 {
        let cut: String = first_line.chars().take(57).collect();
        format!("{cut}...")
    } else {
        first_line.to_string()
    }
}

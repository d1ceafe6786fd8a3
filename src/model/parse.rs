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
        let position = inner.span().map(|s| line_of(text, s.start));
        // For an unknown key the span is the key itself, which the path already names.
        let value = match inner.span() {
            Some(_) if inner.message().starts_with("unknown field") => String::new(),
            Some(span) => snippet(text, span),
            None => String::new(),
        };
        let reason = match position {
            Some(line) => format!("{} (line {line})", inner.message()),
            None => inner.message().to_string(),
        };
        let key = if key == "." { String::new() } else { key };
        InputError::new(source, key, value, reason)
    })
}

fn syntax_error(text: &str, source: &str, error: &toml::de::Error) -> InputError {
    let reason = match error.span() {
        Some(span) => format!(
            "not valid TOML at line {}: {}",
            line_of(text, span.start),
            error.message()
        ),
        None => format!("not valid TOML: {}", error.message()),
    };
    InputError::new(source, "", "", reason)
}

fn line_of(text: &str, byte: usize) -> usize {
    text[..byte.min(text.len())].matches('\n').count() + 1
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

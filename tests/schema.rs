//! `downwash schema`: every shipped model and spec (which the loaders accept) validates against
//! the schema the binary prints for its kind, and the schema refuses what the loaders refuse by
//! type: an unknown key, a string for a number, a missing required key.

mod common;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn schema(kind: &str) -> jsonschema::Validator {
    let run = common::downwash(&["schema", kind]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let value: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    jsonschema::validator_for(&value).unwrap()
}

fn as_json(text: &str) -> serde_json::Value {
    toml::from_str(text).unwrap()
}

#[test]
fn shipped_files_validate_and_bad_ones_do_not() {
    let files = [
        ("model", "sweeps/aircraft/uharw.toml"),
        ("sweep", "sweeps/layout.toml"),
        ("sweep", "sweeps/bench.toml"),
        ("optimise", "sweeps/paper.toml"),
        ("optimise", "sweeps/partial_te.toml"),
        ("optimise", "sweeps/paper_free.toml"),
        ("optimise", "sweeps/paper_front.toml"),
    ];
    for (kind, file) in files {
        let validator = schema(kind);
        let text = std::fs::read_to_string(format!("{ROOT}/{file}")).unwrap();
        let value = as_json(&text);
        let errors: Vec<String> = validator
            .iter_errors(&value)
            .map(|e| e.to_string())
            .collect();
        assert!(errors.is_empty(), "{file}: {errors:?}");
    }
    let model = std::fs::read_to_string(format!("{ROOT}/sweeps/aircraft/uharw.toml")).unwrap();
    let validator = schema("model");
    for (what, bad) in [
        (
            "an unknown key",
            model.replace("chord = 2.48", "chrod = 2.48"),
        ),
        (
            "a string for a number",
            model.replace("span = 62.0", "span = \"62\""),
        ),
        ("a missing required key", model.replace("area = 153.76", "")),
    ] {
        assert!(
            !validator.is_valid(&as_json(&bad)),
            "{what} passed the schema"
        );
    }
}

//! The bad-input corpus (`tests/bad_inputs/cases.toml`): every case through the binary, each
//! checked for exit code 2, one error line naming what the case lists (file, key, value), no
//! panic, and no results left that a later `--resume` would trust.

mod common;

use serde::Deserialize;
use std::path::Path;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Corpus {
    case: Vec<Case>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    name: String,
    base: String,
    #[serde(default)]
    text: String,
    #[serde(default)]
    binary: bool,
    #[serde(default)]
    replace: Vec<[String; 2]>,
    #[serde(default)]
    append: String,
    /// Also write this kind of spec (`"optimise"`) at `{dir}/spec.toml`, on the case's model.
    #[serde(default)]
    spec: Option<String>,
    /// Set up the output folder first: `"foreign_store"` or `"corrupt_store"`.
    #[serde(default)]
    prepare: Option<String>,
    args: Vec<String>,
    expect: Vec<String>,
}

fn model() -> String {
    format!("{ROOT}/sweeps/aircraft/uharw.toml")
}

fn sweep_spec() -> String {
    "aircraft = \"{model}\"\nflight_points = [8]\n[regions]\ny1 = [0.0, 0.3]\n\
     y2 = [0.7, 1.0]\nc_mov = [0.2, 0.3]\ndy_cp = 3.0\n[mla]\nload_factor = 2.5\n\
     weights = [[1.05, 0.05], [0.05, 1.05]]\n[screening]\ntop_k = 2\n"
        .to_string()
}

fn optimise_spec(aircraft: &str) -> String {
    std::fs::read_to_string(format!("{ROOT}/sweeps/paper.toml"))
        .unwrap()
        .replace(
            "aircraft = \"aircraft/uharw.toml\"",
            &format!("aircraft = \"{aircraft}\""),
        )
}

/// A valid net on y1=0,y2=1,c_mov=0.2,dy_cp=3 of the reference wing: 4 x 11 points.
fn net() -> String {
    let mut text = String::from("i,l,value\n");
    for l in 0..11 {
        for i in 0..4 {
            text.push_str(&format!("{i},{l},0.1\n"));
        }
    }
    text
}

fn base_text(case: &Case) -> String {
    match case.base.as_str() {
        "model" => std::fs::read_to_string(model()).unwrap(),
        "sweep" => sweep_spec(),
        "optimise" => optimise_spec("{model}"),
        "net" => net(),
        "none" => case.text.clone(),
        other => panic!("{}: unknown base {other}", case.name),
    }
}

fn fill(text: &str, vars: &[(&str, &str)]) -> String {
    vars.iter()
        .fold(text.to_string(), |t, (k, v)| t.replace(k, v))
}

/// Sets up the output folder as the case asks.
fn prepare(case: &Case, out: &Path) {
    match case.prepare.as_deref() {
        Some("foreign_store") => {
            std::fs::create_dir_all(out).unwrap();
            downwash::sweep::store::Store::create(out, "a fingerprint of other inputs").unwrap();
        }
        Some("corrupt_store") => {
            std::fs::create_dir_all(out).unwrap();
            std::fs::write(out.join("results.sqlite"), b"not a database at all").unwrap();
        }
        Some(other) => panic!("{}: unknown preparation {other}", case.name),
        None => {}
    }
}

#[test]
fn every_bad_input_is_refused_with_a_message_that_names_it() {
    let corpus: Corpus = toml::from_str(
        &std::fs::read_to_string(format!("{ROOT}/tests/bad_inputs/cases.toml")).unwrap(),
    )
    .unwrap();
    assert!(corpus.case.len() >= 40, "{} cases", corpus.case.len());
    let scratch = common::Scratch::new("bad-inputs");
    let mut failures = Vec::new();
    for (k, case) in corpus.case.iter().enumerate() {
        let dir = scratch.0.join(format!("case{k:02}"));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("out");
        let extension = if case.base == "net" { "csv" } else { "toml" };
        let file = dir.join(format!("input.{extension}"));
        let (model, dir_s, out_s, file_s) = (
            model(),
            dir.display().to_string(),
            out.display().to_string(),
            file.display().to_string(),
        );
        let vars = [
            ("{model}", model.as_str()),
            ("{dir}", dir_s.as_str()),
            ("{out}", out_s.as_str()),
            ("{case}", file_s.as_str()),
        ];
        let mut text = fill(&base_text(case), &vars);
        for [from, to] in &case.replace {
            let from = fill(from, &vars);
            assert!(
                text.contains(&from),
                "{}: the base has no {from:?}",
                case.name
            );
            text = text.replacen(&from, &fill(to, &vars), 1);
        }
        text.push_str(&case.append);
        let text = fill(&text, &vars);
        if case.binary {
            std::fs::write(&file, [0xff_u8, 0xfe, 0x00]).unwrap();
        } else if case.base != "none" || !case.text.is_empty() {
            std::fs::write(&file, &text).unwrap();
        }
        if case.spec.as_deref() == Some("optimise") {
            std::fs::write(dir.join("spec.toml"), optimise_spec(&file_s)).unwrap();
        }
        prepare(case, &out);
        let args: Vec<String> = case.args.iter().map(|a| fill(a, &vars)).collect();
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let run = common::downwash(&refs);
        let stderr = String::from_utf8_lossy(&run.stderr).to_string();
        let errors = stderr
            .lines()
            .filter(|l| l.starts_with("downwash: error"))
            .count();
        let mut wrong = Vec::new();
        if run.status.code() != Some(2) {
            wrong.push(format!("exit code {:?}", run.status.code()));
        }
        if stderr.contains("panicked") {
            wrong.push("a panic".to_string());
        }
        if errors != 1 {
            wrong.push(format!("{errors} error lines"));
        }
        if let Some(other) = stderr.lines().find(|l| !l.starts_with("downwash: ")) {
            wrong.push(format!("a line not from downwash: {other:?}"));
        }
        for needle in &case.expect {
            let needle = fill(needle, &vars);
            if !stderr.contains(&needle) {
                wrong.push(format!("no {needle:?}"));
            }
        }
        if Path::new(&out).join("results.csv").exists() {
            wrong.push("results.csv written".to_string());
        }
        if !wrong.is_empty() {
            failures.push(format!("{}: {} in {stderr:?}", case.name, wrong.join(", ")));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases:\n{}",
        failures.len(),
        corpus.case.len(),
        failures.join("\n")
    );
}

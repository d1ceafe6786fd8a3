//! The README is the user's guide, so it must not drift from the code: every command in its
//! code blocks parses as the binary would parse it, every figure it shows exists and has what
//! a reader needs, and the paper study's figures are the ones a fresh run draws (the same
//! titles, which carry each figure's flight points and headline numbers).

mod common;

use clap::Parser;
use common::figures::{assert_trustworthy_figure, title};
use common::{Scratch, downwash};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn readme() -> String {
    std::fs::read_to_string(format!("{ROOT}/README.md")).unwrap()
}

/// The targets of every `![alt](target)` in the README.
fn images(readme: &str) -> Vec<String> {
    readme
        .split("![")
        .skip(1)
        .filter_map(|rest| {
            let (_, after) = rest.split_once("](")?;
            Some(after.split(')').next()?.to_string())
        })
        .collect()
}

/// The arguments after the program name of every `downwash ...` or `cargo run --release --
/// ...` line inside a fenced code block, up to a redirection or pipe, with its line number.
fn commands(readme: &str) -> Vec<(usize, Vec<String>)> {
    let mut inside = false;
    let mut found = Vec::new();
    for (k, line) in readme.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            inside = !inside;
            continue;
        }
        let line = line.split(" # ").next().unwrap_or("").trim();
        let line = line.strip_prefix("$ ").unwrap_or(line);
        let rest = line
            .strip_prefix("cargo run --release -- ")
            .or_else(|| line.strip_prefix("downwash "));
        if let (true, Some(rest)) = (inside, rest) {
            // The shell's redirections and pipes are not the command's arguments.
            let args = rest
                .split_whitespace()
                .take_while(|w| !matches!(*w, ">" | ">>" | "|" | "&&" | "2>"))
                .map(String::from)
                .collect();
            found.push((k + 1, args));
        }
    }
    found
}

#[test]
fn every_command_in_the_readme_parses() {
    let text = readme();
    let commands = commands(&text);
    assert!(commands.len() >= 20, "{} commands found", commands.len());
    for (line, args) in commands {
        let argv = std::iter::once("downwash".to_string()).chain(args.iter().cloned());
        match downwash::cli::Cli::try_parse_from(argv) {
            Ok(_) => {}
            Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelp => {}
            Err(e) => panic!("README line {line}: `downwash {}`: {e}", args.join(" ")),
        }
    }
    let first: Vec<&str> = text.lines().take(5).collect();
    assert!(
        first
            .iter()
            .any(|l| l.starts_with("cargo run --release -- sweep"))
            && first.iter().any(|l| l.starts_with("cargo test --release")),
        "the README's first lines give the main job and the tests: {first:?}"
    );
}

#[test]
fn every_figure_in_the_readme_exists_and_has_what_a_reader_needs() {
    let images = images(&readme());
    assert!(images.len() >= 8, "{} figures", images.len());
    for image in images {
        let svg = std::fs::read_to_string(format!("{ROOT}/{image}"))
            .unwrap_or_else(|e| panic!("README figure {image}: {e}"));
        assert_trustworthy_figure(&image, &svg);
    }
}

#[test]
fn the_readme_figures_of_the_paper_study_are_what_a_fresh_run_draws() {
    let scratch = Scratch::new("readme-figures");
    let images = images(&readme());
    for (prefix, spec) in [("paper_", "paper.toml"), ("front_", "paper_front.toml")] {
        let out = scratch.0.join(prefix);
        let run = downwash(&[
            "optimise",
            &format!("{ROOT}/sweeps/{spec}"),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let shown: Vec<&String> = images
            .iter()
            .filter(|i| i.starts_with(&format!("docs/figures/{prefix}")))
            .collect();
        assert!(!shown.is_empty(), "no {prefix} figure in the README");
        for image in shown {
            let name = image.trim_start_matches(&format!("docs/figures/{prefix}"));
            let fresh = std::fs::read_to_string(out.join("figures").join(name))
                .unwrap_or_else(|e| panic!("{spec} draws no {name}: {e}"));
            let committed = std::fs::read_to_string(format!("{ROOT}/{image}")).unwrap();
            assert_eq!(
                title(&committed),
                title(&fresh),
                "{image} is not what `downwash optimise sweeps/{spec}` draws now: copy it again"
            );
        }
    }
}

/// ARCHITECTURE.md is the map of the code, so it must not name what is gone: every file or
/// folder it names in backticks (`aero/dlm.rs` under `src/`, `kernels/pdhg.wgsl`,
/// `tests/layers.rs`) exists, and its code map has a row for every folder under `src/`.
#[test]
fn the_architecture_document_names_only_what_exists_and_maps_every_folder() {
    let text = std::fs::read_to_string(format!("{ROOT}/ARCHITECTURE.md")).unwrap();
    let named: Vec<&str> = text
        .split('`')
        .skip(1)
        .step_by(2)
        .filter(|t| {
            !t.contains(' ')
                && (t.ends_with(".rs") || t.ends_with(".wgsl") || t.ends_with(".toml"))
                && !t.starts_with("../")
        })
        .collect();
    assert!(named.len() > 40, "the paths it names: {named:?}");
    let missing: Vec<&&str> = named
        .iter()
        .filter(|path| {
            !std::path::Path::new(&format!("{ROOT}/{path}")).exists()
                && !std::path::Path::new(&format!("{ROOT}/src/{path}")).exists()
        })
        .collect();
    assert!(
        missing.is_empty(),
        "ARCHITECTURE.md names missing files: {missing:?}"
    );
    for entry in std::fs::read_dir(format!("{ROOT}/src")).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            let folder = format!("`src/{}/`", path.file_name().unwrap().to_string_lossy());
            assert!(
                text.contains(&folder),
                "the code map has no row for {folder}"
            );
        }
    }
}

//! The README and the guide in `docs/` must not drift from the code or from each other: every
//! command in their code blocks parses as the binary would parse it, every relative link and
//! anchor resolves, every figure they show exists and has what a reader needs, the paper
//! study's figures are the ones a fresh run draws (the same titles, which carry each figure's
//! flight points and headline numbers), and the README stays a short front page into every
//! page of the guide.

mod common;

use clap::Parser;
use common::figures::{assert_trustworthy_figure, title};
use common::{Scratch, downwash};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The front page and the guide's pages, each with its path from the repository's root.
fn pages() -> Vec<(String, String)> {
    let mut paths = vec!["README.md".to_string()];
    let mut guide: Vec<String> = std::fs::read_dir(format!("{ROOT}/docs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".md"))
        .map(|name| format!("docs/{name}"))
        .collect();
    guide.sort();
    paths.extend(guide);
    paths
        .into_iter()
        .map(|path| {
            let text = std::fs::read_to_string(format!("{ROOT}/{path}")).unwrap();
            (path, text)
        })
        .collect()
}

fn readme() -> String {
    std::fs::read_to_string(format!("{ROOT}/README.md")).unwrap()
}

/// `page`'s text outside its fenced code blocks, line by line with line numbers (code blocks
/// hold shell comments and TOML tables, not headings or links).
fn prose(page: &str) -> Vec<(usize, &str)> {
    let mut inside = false;
    let mut out = Vec::new();
    for (k, line) in page.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            inside = !inside;
        } else if !inside {
            out.push((k + 1, line));
        }
    }
    out
}

/// The targets of every `[text](target)` and `![alt](target)` outside code blocks and inline
/// code, with their line numbers.
fn links(page: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (line_number, line) in prose(page) {
        let outside_code: String = line
            .split('`')
            .enumerate()
            .filter(|(k, _)| k % 2 == 0)
            .map(|(_, part)| part)
            .collect::<Vec<_>>()
            .join(" ");
        for rest in outside_code.split("](").skip(1) {
            if let Some(target) = rest.split(')').next() {
                found.push((line_number, target.to_string()));
            }
        }
    }
    found
}

/// The targets of every `![alt](target)`, as paths from the repository's root.
fn images(path: &str, page: &str) -> Vec<String> {
    let folder = std::path::Path::new(path).parent().unwrap();
    page.split("![")
        .skip(1)
        .filter_map(|rest| {
            let (_, after) = rest.split_once("](")?;
            let target = after.split(')').next()?;
            Some(normalised(&folder.join(target)))
        })
        .collect()
}

/// `path` with its `..` and `.` steps resolved, '/'-separated.
fn normalised(path: &std::path::Path) -> String {
    let mut parts: Vec<String> = Vec::new();
    for part in path.components() {
        match part {
            std::path::Component::ParentDir => {
                parts.pop();
            }
            std::path::Component::CurDir => {}
            other => parts.push(other.as_os_str().to_string_lossy().into_owned()),
        }
    }
    parts.join("/")
}

/// GitHub's anchor for a heading: lower case, letters, digits, '-' and '_' kept, spaces to
/// '-', everything else dropped; a repeated anchor gets `-1`, `-2`, ...
fn anchors(page: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for (_, line) in prose(page) {
        let Some(heading) = line.strip_prefix('#') else {
            continue;
        };
        let heading = heading.trim_start_matches('#');
        if !heading.starts_with(' ') {
            continue;
        }
        let slug: String = heading
            .trim()
            .to_lowercase()
            .chars()
            .filter(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | ' '))
            .map(|c| if c == ' ' { '-' } else { c })
            .collect();
        let repeats = out
            .iter()
            .filter(|a| **a == slug || a.starts_with(&format!("{slug}-")))
            .count();
        out.push(if repeats == 0 {
            slug
        } else {
            format!("{slug}-{repeats}")
        });
    }
    out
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
fn every_command_in_the_readme_and_the_guide_parses() {
    let mut count = 0;
    for (path, text) in pages() {
        for (line, args) in commands(&text) {
            count += 1;
            let argv = std::iter::once("downwash".to_string()).chain(args.iter().cloned());
            match downwash::cli::Cli::try_parse_from(argv) {
                Ok(_) => {}
                Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelp => {}
                Err(e) => panic!("{path} line {line}: `downwash {}`: {e}", args.join(" ")),
            }
        }
    }
    assert!(count >= 30, "{count} commands found");
    let text = readme();
    let first: Vec<&str> = text.lines().take(5).collect();
    assert!(
        first
            .iter()
            .any(|l| l.starts_with("cargo run --release -- sweep"))
            && first.iter().any(|l| l.starts_with("cargo test --release")),
        "the README's first lines give the main job and the tests: {first:?}"
    );
}

/// The README is a front page: short, and a way into every page of the guide; every page
/// of the guide says first what it is for (a paragraph of prose after its title).
#[test]
fn the_readme_is_a_front_page_into_every_page_of_the_guide() {
    let text = readme();
    assert!(text.len() <= 15_000, "README.md is {} bytes", text.len());
    for (path, page) in pages().into_iter().skip(1) {
        let name = path.trim_start_matches("docs/");
        assert!(
            text.contains(&format!("](docs/{name})")),
            "the README links no {path}"
        );
        let mut lines = page.lines().filter(|l| !l.trim().is_empty());
        let title = lines.next().unwrap_or("");
        let opening = lines.next().unwrap_or("");
        assert!(
            title.starts_with("# ")
                && !opening.starts_with(['#', '|', '-', '!', '<'])
                && !opening.starts_with("```")
                && !opening.starts_with("**"),
            "{path} does not open with what it is for: {title:?} then {opening:?}"
        );
    }
}

/// Every relative link of the README and the guide reaches a file, and every anchor a heading
/// of the page it names (GitHub's anchors).
#[test]
fn every_relative_link_and_anchor_of_the_readme_and_the_guide_resolves() {
    let pages = pages();
    let mut checked = 0;
    for (path, text) in &pages {
        let folder = std::path::Path::new(path).parent().unwrap();
        for (line, target) in links(text) {
            if target.starts_with("http://") || target.starts_with("https://") {
                continue;
            }
            let (file, anchor) = match target.split_once('#') {
                Some((file, anchor)) => (file, Some(anchor)),
                None => (target.as_str(), None),
            };
            let linked = if file.is_empty() {
                path.clone()
            } else {
                normalised(&folder.join(file))
            };
            let absolute = format!("{ROOT}/{linked}");
            assert!(
                std::path::Path::new(&absolute).exists(),
                "{path} line {line}: the link ({target}) names no file {linked}"
            );
            if let Some(anchor) = anchor {
                let linked_text = std::fs::read_to_string(&absolute).unwrap();
                assert!(
                    anchors(&linked_text).iter().any(|a| a == anchor),
                    "{path} line {line}: {linked} has no heading whose anchor is #{anchor}"
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 80, "{checked} links checked");
}

#[test]
fn every_figure_in_the_readme_and_the_guide_exists_and_has_what_a_reader_needs() {
    let images: Vec<String> = pages()
        .iter()
        .flat_map(|(path, text)| images(path, text))
        .collect();
    assert!(images.len() >= 15, "{} figures", images.len());
    for image in images {
        let svg = std::fs::read_to_string(format!("{ROOT}/{image}"))
            .unwrap_or_else(|e| panic!("figure {image}: {e}"));
        assert_trustworthy_figure(&image, &svg);
    }
}

#[test]
fn the_guide_figures_of_the_paper_study_are_what_a_fresh_run_draws() {
    let scratch = Scratch::new("readme-figures");
    let images: Vec<String> = pages()
        .iter()
        .flat_map(|(path, text)| images(path, text))
        .collect();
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
        assert!(!shown.is_empty(), "no {prefix} figure in the guide");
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

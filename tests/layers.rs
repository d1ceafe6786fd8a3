//! The module layout of ARCHITECTURE.md keeps lower layers from importing higher ones, so no two
//! modules may import each other (a circle of two is how an upward import shows first). The
//! imports are read from the sources: every `crate::` and `super::` path, in `use` items (with
//! their brace groups) and inline, resolved to the deepest module it names. A module and its
//! own ancestors or descendants do not count (a parent declares its children). The layout
//! also keeps each file of `src/` to 700 lines and each function to 120, so that a module holds
//! one concern a reader can take in.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

type Module = Vec<String>;

/// Every `.rs` file under `root`.
fn rust_files(root: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    out
}

/// Every module of `src/` by path (`["sweep", "execute"]`), with its source.
fn modules(root: &Path) -> BTreeMap<Module, String> {
    rust_files(root)
        .into_iter()
        .map(|path| {
            (
                module_of(root, &path),
                std::fs::read_to_string(&path).unwrap(),
            )
        })
        .collect()
}

/// The `crate::`/`super::` paths in `source` outside comments (doc links are not imports),
/// brace groups of `use` items expanded one level.
fn paths(source: &str) -> Vec<String> {
    let source: String = source
        .lines()
        .map(|line| line.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    let mut out = Vec::new();
    let ident = |c: char| c.is_alphanumeric() || c == '_' || c == ':';
    let bytes: Vec<char> = source.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        let rest: String = bytes[i..bytes.len().min(i + 7)].iter().collect();
        let starts = (rest.starts_with("crate::") || rest.starts_with("super::"))
            && (i == 0 || !ident(bytes[i - 1]));
        if !starts {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < bytes.len() && ident(bytes[j]) {
            j += 1;
        }
        let head: String = bytes[i..j].iter().collect();
        let head = head.trim_end_matches(':').to_string();
        if j < bytes.len() && bytes[j] == '{' {
            let close = (j..bytes.len()).find(|&k| bytes[k] == '}').unwrap_or(j);
            let group: String = bytes[j + 1..close].iter().collect();
            for item in group.split(',') {
                let first = item.trim().split("::").next().unwrap_or("").trim();
                if !first.is_empty() && first.chars().all(|c| c.is_alphanumeric() || c == '_') {
                    out.push(format!("{head}::{first}"));
                }
            }
        }
        out.push(head);
        i = j;
    }
    out
}

/// The deepest module `path` names, seen from `module`.
fn resolve(modules: &BTreeMap<Module, String>, module: &Module, path: &str) -> Option<Module> {
    let mut segments: Vec<&str> = path.split("::").collect();
    let mut base: Module = match segments.first() {
        Some(&"crate") => Vec::new(),
        Some(&"super") => module[..module.len().saturating_sub(1)].to_vec(),
        _ => return None,
    };
    segments.remove(0);
    while segments.first() == Some(&"super") {
        base.pop();
        segments.remove(0);
    }
    (0..=segments.len()).rev().find_map(|k| {
        let mut candidate = base.clone();
        candidate.extend(segments[..k].iter().map(|s| s.to_string()));
        modules.contains_key(&candidate).then_some(candidate)
    })
}

fn related(a: &Module, b: &Module) -> bool {
    a.starts_with(b) || b.starts_with(a)
}

fn circles(root: &Path) -> Vec<String> {
    let modules = modules(root);
    let mut imports: BTreeSet<(Module, Module)> = BTreeSet::new();
    for (module, source) in &modules {
        for path in paths(source) {
            if let Some(target) = resolve(&modules, module, &path)
                && !related(module, &target)
            {
                imports.insert((module.clone(), target));
            }
        }
    }
    imports
        .iter()
        .filter(|(a, b)| a < b && imports.contains(&(b.clone(), a.clone())))
        .map(|(a, b)| format!("{} <-> {}", a.join("::"), b.join("::")))
        .collect()
}

#[test]
fn no_two_modules_import_each_other() {
    let found = circles(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    assert!(found.is_empty(), "modules importing each other: {found:?}");
}

/// The check can fail: two modules that import each other are found.
#[test]
fn a_circle_of_two_modules_is_found() {
    let root = std::env::temp_dir().join(format!("downwash-layers-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(root.join("sweep")).unwrap();
    let files = [
        ("lib.rs", "pub mod sweep;\n"),
        (
            "sweep/mod.rs",
            "pub mod store;\npub mod execute;\npub mod pareto;\n",
        ),
        ("sweep/pareto.rs", "use super::store::Row;\n"),
        (
            "sweep/store.rs",
            "//! Not [`super::pareto`].\nuse super::execute::{Row, Stage};\n",
        ),
        (
            "sweep/execute.rs",
            "fn f() { let _ = crate::sweep::store::FILE; }\n",
        ),
    ];
    for (name, text) in files {
        std::fs::write(root.join(name), text).unwrap();
    }
    let found = circles(&root);
    std::fs::remove_dir_all(&root).unwrap();
    assert_eq!(found, ["sweep::execute <-> sweep::store"]);
}

/// Files and functions of `src/` longer than the layout allows (issue 36: 700 lines a file,
/// 120 a function), as `path: N lines` and `path:line fn name: N lines`. A function runs from
/// its `fn` line to the first line after it that is its own indentation and `}` (rustfmt's
/// layout); declarations without a body and one-line bodies are skipped.
fn too_long(sources: &BTreeMap<Module, String>, names: &BTreeMap<Module, String>) -> Vec<String> {
    const FILE_LINES: usize = 700;
    const FUNCTION_LINES: usize = 120;
    let mut found = Vec::new();
    for (module, source) in sources {
        let path = &names[module];
        let lines: Vec<&str> = source.lines().collect();
        if lines.len() > FILE_LINES {
            found.push(format!("{path}: {} lines", lines.len()));
        }
        for (start, line) in lines.iter().enumerate() {
            let code = line.trim_start();
            let indent = &line[..line.len() - code.len()];
            let signature = code
                .trim_start_matches("pub(crate) ")
                .trim_start_matches("pub(super) ")
                .trim_start_matches("pub ")
                .trim_start_matches("const ")
                .trim_start_matches("unsafe ");
            if !signature.starts_with("fn ") {
                continue;
            }
            let Some(open) = (start..lines.len()).find(|&k| {
                let l = lines[k].trim_end();
                l.ends_with('{') || l.ends_with(';') || l.ends_with("{}")
            }) else {
                continue;
            };
            if !lines[open].trim_end().ends_with('{') {
                continue;
            }
            let closing = format!("{indent}}}");
            if let Some(end) = (open + 1..lines.len()).find(|&k| lines[k] == closing) {
                let length = end - start + 1;
                if length > FUNCTION_LINES {
                    let name = signature[3..].split(['(', '<']).next().unwrap_or("");
                    found.push(format!("{path}:{} fn {name}: {length} lines", start + 1));
                }
            }
        }
    }
    found
}

/// The module a source file of `root` declares: `sweep/execute/mod.rs` is `["sweep",
/// "execute"]`, `lib.rs` and `main.rs` the crate's root.
fn module_of(root: &Path, path: &Path) -> Module {
    let relative = path.strip_prefix(root).unwrap().with_extension("");
    let mut parts: Module = relative
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    if parts == ["lib"] || parts == ["main"] {
        parts.clear();
    }
    parts
}

/// Every module's file path from the repository's root, for the messages.
fn file_names(root: &Path) -> BTreeMap<Module, String> {
    rust_files(root)
        .into_iter()
        .map(|path| {
            let shown = path.strip_prefix(root.parent().unwrap()).unwrap();
            (module_of(root, &path), shown.display().to_string())
        })
        .collect()
}

#[test]
fn no_file_of_src_is_over_700_lines_and_no_function_over_120() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let found = too_long(&modules(&root), &file_names(&root));
    assert!(found.is_empty(), "too long: {found:#?}");
}

/// The check can fail: a file of 701 lines and a function of 121 are found, a declaration and
/// a one-line body are not.
#[test]
fn a_long_file_and_a_long_function_are_found() {
    let body: String = (0..119)
        .map(|k| format!("    let _x{k} = {k};\n"))
        .collect();
    let function = format!("pub(crate) fn long(\n    a: u8,\n) {{\n{body}}}\n");
    let padding = "// a line\n".repeat(701 - function.lines().count() - 2);
    let source = format!("{function}fn declared();\nfn short() {{}}\n{padding}");
    assert_eq!(source.lines().count(), 701);
    let module: Module = vec!["big".into()];
    let sources = BTreeMap::from([(module.clone(), source)]);
    let names = BTreeMap::from([(module, "src/big.rs".to_string())]);
    assert_eq!(
        too_long(&sources, &names),
        ["src/big.rs: 701 lines", "src/big.rs:1 fn long: 123 lines"]
    );
}

//! Fuzzing the loaders (issue 11): the reference model, a sweep spec, an optimise spec and a
//! control net, each mutated at random (spans deleted, lines duplicated or swapped, numbers
//! replaced by NaN, infinities, huge, tiny, negative or mistyped values, bytes flipped,
//! files truncated), and read by the loaders the commands use. Every case must end in a
//! value or an [`InputError`], never a panic; an error must name the file.
//!
//! `cargo test --release --test fuzz` runs 10^5 cases from a fixed seed. A longer run:
//! `DOWNWASH_FUZZ_CASES=10000000 DOWNWASH_FUZZ_SEED=7 cargo test --release --test fuzz`.

use downwash::model::Aircraft;
use downwash::model::parse::from_toml;
use downwash::movables::MovableKind;
use downwash::movables::nets::parse_csv;
use downwash::optimise::spec::OptimiseSpec;
use downwash::sweep::spec::SweepSpec;
use rand::{Rng, SeedableRng};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const SOURCE: &str = "fuzz.toml";

fn setting(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

const VALUES: [&str; 16] = [
    "nan",
    "inf",
    "-inf",
    "0",
    "-0.0",
    "-1",
    "1e308",
    "1e-308",
    "99999999999999",
    "2.5",
    "\"x\"",
    "[]",
    "[1, 2]",
    "true",
    "{}",
    "1e400",
];

/// One random edit of `text`.
fn mutate(text: &mut Vec<u8>, rng: &mut impl Rng) {
    if text.is_empty() {
        text.extend_from_slice(b"x = 1\n");
        return;
    }
    let at = rng.random_range(0..text.len());
    match rng.random_range(0..7) {
        0 => {
            let end = (at + rng.random_range(1..20)).min(text.len());
            text.drain(at..end);
        }
        1 => text.truncate(at),
        2 => text[at] = rng.random(),
        3 => {
            // A number (or a value after `=`) replaced.
            let start = text[at..]
                .iter()
                .position(|b| b.is_ascii_digit())
                .map(|p| at + p);
            if let Some(start) = start {
                let end = text[start..]
                    .iter()
                    .position(|b| !(b.is_ascii_digit() || *b == b'.' || *b == b'e' || *b == b'-'))
                    .map_or(text.len(), |p| start + p);
                let value = VALUES[rng.random_range(0..VALUES.len())];
                text.splice(start..end, value.bytes());
            }
        }
        4 | 5 => {
            let lines: Vec<&[u8]> = text.split(|b| *b == b'\n').collect();
            let (i, j) = (
                rng.random_range(0..lines.len()),
                rng.random_range(0..lines.len()),
            );
            let mut out: Vec<Vec<u8>> = lines.iter().map(|l| l.to_vec()).collect();
            if rng.random_bool(0.5) {
                out.swap(i, j);
            } else {
                let copy = out[i].clone();
                out.insert(j, copy);
            }
            *text = out.join(&b'\n');
        }
        _ => {
            let key = [
                "\nname = \"wing\"\n",
                "\n[[surface]]\n",
                "\nn_span = 3\n",
                "\nfoo = 1\n",
            ][rng.random_range(0..4)];
            text.splice(at..at, key.bytes());
        }
    }
}

/// Reads `bytes` as the loader of `kind` would; `Err` carries the message.
fn load(kind: usize, bytes: &[u8]) -> Result<(), String> {
    let text = || String::from_utf8(bytes.to_vec()).map_err(|e| e.to_string());
    let named = |e: downwash::model::InputError| {
        let message = e.to_string();
        assert!(
            message.contains(SOURCE) || message.contains("fuzz.csv"),
            "an error that does not name the file: {message}"
        );
        message
    };
    match kind {
        0 => Aircraft::from_toml(&text()?, SOURCE)
            .map(|_| ())
            .map_err(named),
        1 => {
            let spec: SweepSpec = from_toml(&text()?, SOURCE).map_err(named)?;
            spec.regions.candidates(SOURCE).map(|_| ()).map_err(named)
        }
        2 => from_toml::<OptimiseSpec>(&text()?, SOURCE)
            .map(|_| ())
            .map_err(named),
        _ => parse_csv(bytes, "fuzz.csv", MovableKind::Flap, 4, 11)
            .map(|_| ())
            .map_err(named),
    }
}

fn seeds() -> [Vec<u8>; 4] {
    let read = |path: &str| std::fs::read(format!("{ROOT}/{path}")).unwrap();
    let mut net = String::from("i,l,value\n");
    for l in 0..11 {
        for i in 0..4 {
            net.push_str(&format!("{i},{l},0.1\n"));
        }
    }
    [
        read("sweeps/aircraft/uharw.toml"),
        read("sweeps/bench.toml"),
        read("sweeps/paper.toml"),
        net.into_bytes(),
    ]
}

#[test]
fn mutated_inputs_never_panic_a_loader() {
    let cases = setting("DOWNWASH_FUZZ_CASES", 100_000) as usize;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(setting("DOWNWASH_FUZZ_SEED", 2026));
    let seeds = seeds();
    // The unmutated inputs load.
    for (kind, seed) in seeds.iter().enumerate() {
        assert_eq!(load(kind, seed), Ok(()), "seed {kind}");
    }
    let (mut accepted, mut refused) = ([0usize; 4], [0usize; 4]);
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut panics = Vec::new();
    for case in 0..cases {
        // The model is the largest and most varied input: 40 % of the cases.
        let kind = [0, 0, 0, 0, 1, 1, 1, 2, 3, 3][case % 10];
        let mut bytes = seeds[kind].clone();
        for _ in 0..rng.random_range(1..=4) {
            mutate(&mut bytes, &mut rng);
        }
        match std::panic::catch_unwind(|| load(kind, &bytes)) {
            Ok(Ok(())) => accepted[kind] += 1,
            Ok(Err(_)) => refused[kind] += 1,
            Err(panic) => {
                let why = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                panics.push(format!("case {case} (input {kind}): {why}"));
            }
        }
    }
    std::panic::set_hook(previous);
    eprintln!(
        "{cases} cases: accepted {accepted:?}, refused {refused:?} (model, sweep, optimise, net)"
    );
    assert!(
        panics.is_empty(),
        "{} panics, first: {}",
        panics.len(),
        panics[..panics.len().min(5)].join("\n")
    );
    // The mutations reach both outcomes of every loader.
    for kind in 0..4 {
        assert!(
            accepted[kind] > 0 && refused[kind] > 0,
            "input {kind}: {accepted:?} {refused:?}"
        );
    }
}

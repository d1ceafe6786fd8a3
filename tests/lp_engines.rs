//! The two exact LP engines on every LP of the paper study, its exact fronts and a GLA study
//! (issue 33). `downwash --lp-engine simplex` (the warm-started simplex of
//! `optimise::simplex`) writes every problem it solves with `--dump-problems`; clarabel (the
//! interior-point method) reads each file back on its own and solves it: the objectives must
//! agree within 1e-7 relative (to the larger of 1 and the magnitude: the objectives are of
//! unit scale). For the paper study, a second run with `--lp-engine clarabel` must also solve
//! the same programs to the same status and objectives. The simplex run must
//! have solved by the simplex (its `solver` column), most of it warm from an earlier basis.

mod common;

use common::{Scratch, read_csv};
use std::collections::HashMap;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

const AGREE: f64 = 1e-7;

/// `index.csv` of one engine's run of `args` (`--dump-problems` is appended).
fn dumped(scratch: &Scratch, engine: &str, args: &[&str]) -> Vec<HashMap<String, String>> {
    let dump = scratch.0.join(format!("problems-{engine}"));
    let out = scratch.0.join(format!("out-{engine}"));
    let mut all = vec!["--lp-engine", engine];
    all.extend_from_slice(args);
    all.extend_from_slice(&[
        "--out",
        out.to_str().unwrap(),
        "--dump-problems",
        dump.to_str().unwrap(),
    ]);
    common::downwash_ok(&all);
    read_csv(&dump.join("index.csv"))
}

/// Notes `file` where the simplex's objective `a` and clarabel's `b` differ by more than
/// [`AGREE`].
fn agree(disagreements: &mut Vec<String>, file: &str, a: f64, b: f64) {
    let error = (a - b).abs() / a.abs().max(b.abs()).max(1.0);
    if error > AGREE {
        disagreements.push(format!(
            "{file}: simplex {a:.12e} against clarabel {b:.12e} ({error:.1e})"
        ));
    }
}

fn all_agree(name: &str, disagreements: &[String], programs: usize) {
    assert!(
        disagreements.is_empty(),
        "{name}: {} of {programs} disagree:\n{}",
        disagreements.len(),
        disagreements.join("\n")
    );
}

/// Every optimal program of the simplex run of `args`, re-solved by clarabel from its file;
/// returns (rows, warm simplex solves) and the run's index.
fn resolve(
    scratch: &Scratch,
    name: &str,
    args: &[&str],
) -> (usize, usize, Vec<HashMap<String, String>>) {
    use clarabel::solver::{DefaultSolver, IPSolver, SolverJSONReadWrite, SolverStatus};
    let simplex = dumped(scratch, "simplex", args);
    let dump = scratch.0.join("problems-simplex");
    let mut disagreements = Vec::new();
    let mut warm = 0;
    for row in &simplex {
        let file = &row["file"];
        if row["status"] != "optimal" {
            continue;
        }
        assert!(
            row["solver"].starts_with("simplex"),
            "{name}: {file} by the simplex engine: {}",
            row["solver"]
        );
        warm += usize::from(row["solver"] == "simplex, warm");
        let mut text = std::fs::File::open(dump.join(file)).unwrap();
        let mut solver = DefaultSolver::<f64>::load_from_file(&mut text, None).unwrap();
        solver.solve();
        assert!(
            matches!(
                solver.solution.status,
                SolverStatus::Solved | SolverStatus::AlmostSolved
            ),
            "{name}: {file}: clarabel {:?}",
            solver.solution.status
        );
        let a: f64 = row["objective"].parse().unwrap();
        agree(&mut disagreements, file, a, solver.solution.obj_val);
    }
    all_agree(name, &disagreements, simplex.len());
    (simplex.len(), warm, simplex)
}

/// [`resolve`], then a run with clarabel as the engine compared row by row with the simplex's.
fn compare(name: &str, args: &[&str]) -> (usize, usize) {
    let scratch = Scratch::new(name);
    let (rows, warm, simplex) = resolve(&scratch, name, args);
    let clarabel = dumped(&scratch, "clarabel", args);
    assert_eq!(
        simplex.iter().map(|r| &r["file"]).collect::<Vec<_>>(),
        clarabel.iter().map(|r| &r["file"]).collect::<Vec<_>>(),
        "{name}: both engines solve the same programs"
    );
    let mut disagreements = Vec::new();
    for (s, c) in simplex.iter().zip(&clarabel) {
        let file = &s["file"];
        // The verdict and its culprits; the labels after them carry the budgets HQ left,
        // which the two engines' HQ optima give to rounding (0 against 4e-12).
        let verdict = |status: &str| status.split(';').next().unwrap_or_default().to_string();
        assert_eq!(
            verdict(&s["status"]),
            verdict(&c["status"]),
            "{name}: {file}'s status"
        );
        assert!(
            !c["solver"].starts_with("simplex"),
            "{name}: {file} by clarabel: {}",
            c["solver"]
        );
        if s["status"] != "optimal" {
            continue;
        }
        let (a, b): (f64, f64) = (
            s["objective"].parse().unwrap(),
            c["objective"].parse().unwrap(),
        );
        agree(&mut disagreements, file, a, b);
    }
    all_agree(name, &disagreements, simplex.len());
    (rows, warm)
}

#[test]
fn both_engines_agree_on_every_lp_of_the_paper_study() {
    let (rows, warm) = compare(
        "engines-paper",
        &["optimise", &format!("{ROOT}/sweeps/paper.toml")],
    );
    assert!(
        rows >= 9 * 3,
        "HQ's two stages and MLA at 9 flight points: {rows}"
    );
    assert!(warm > 0, "no solve started warm");
}

/// The front's programs are re-solved from the files only: each weighting after the first
/// two comes from the vertices before it, which two engines may find on different points of a
/// flat edge, so the two runs pose other programs.
#[test]
fn both_engines_agree_on_every_lp_of_the_exact_fronts() {
    let scratch = Scratch::new("engines-front");
    let (rows, warm, _) = resolve(
        &scratch,
        "engines-front",
        &["optimise", &format!("{ROOT}/sweeps/paper_front.toml")],
    );
    assert!(rows > 50, "{rows} programs");
    // The front's vertices follow one another by a change of weights: all but the first of
    // each front from the basis before.
    assert!(2 * warm > rows, "{warm} of {rows} warm");
}

#[test]
fn both_engines_agree_on_every_lp_of_a_gla_study() {
    let scratch = Scratch::new("engines-gla-spec");
    let spec = common::paper_gla_spec_at_fp8("[20.0, 50.0]");
    let path = scratch.file("gla.toml", &spec);
    let (rows, warm, index) = resolve(&scratch, "engines-gla", &["gla", &path]);
    let gla = index.iter().filter(|r| r["problem"] == "GLA").count();
    assert_eq!(gla, 4, "the last program of each gust");
    assert!(
        warm >= gla,
        "each gust's last round from the round before: {warm}"
    );
    // HQ's stages and MLA, then the last program of each of the four gusts.
    assert!(rows >= 3 + 4, "{rows} programs");
}

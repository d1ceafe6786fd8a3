//! Every LP the paper study solves, re-solved by an independent simplex.
//!
//! `downwash optimise SPEC --dump-problems DIR` writes every problem clarabel (an interior-point
//! method) solved, in clarabel's JSON form, with the objective it found in `DIR/index.csv`. Here
//! each file is read back and handed to `microlp`, a revised simplex with its own sparse LU that
//! shares no code with clarabel or with downwash: its vertex optimum must agree with clarabel's
//! to 1e-7 relative, and a problem clarabel found infeasible must be infeasible for it too.
//! The specs cover the HQ stages (least hinge moment, then least deflection), the MLA weightings
//! and every LP of the exact Pareto front (NISE vertices, weighted sums, epsilon points).

mod common;

use common::simplex::{self, Simplex};
use common::{Scratch, read_csv};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The agreement asked of every objective, relative to the larger of 1 and its magnitude (the
/// LPs' objectives are of unit scale: hinge moments in 1e4 N m, RBM ratios, deflections).
const AGREE: f64 = 1e-7;

/// Runs `downwash optimise` on a spec of `sweeps/` with `--dump-problems`, re-solves every
/// problem written, and returns how many it compared: optimal and infeasible for both, and
/// those downwash rejected (a failed check) that the simplex solves.
fn resolve_every_dumped_problem(spec: &str, agree: f64) -> Compared {
    let scratch = Scratch::new(&format!("simplex-{spec}"));
    let dump = scratch.0.join("problems");
    common::downwash_ok(&[
        "optimise",
        &format!("{ROOT}/sweeps/{spec}"),
        "--out",
        scratch.0.join("out").to_str().unwrap(),
        "--dump-problems",
        dump.to_str().unwrap(),
    ]);
    let (mut optimal, mut infeasible) = (0, 0);
    let mut worst: (f64, String) = (0.0, String::new());
    let mut disagreements = Vec::new();
    let mut failed = Vec::new();
    for row in read_csv(&dump.join("index.csv")) {
        let file = &row["file"];
        let text = std::fs::read_to_string(dump.join(file)).unwrap();
        let status = row["status"].as_str();
        let simplex = simplex::solve_json(&text, file);
        match (simplex, status) {
            (Simplex::Optimal(simplex), "optimal") => {
                let clarabel: f64 = row["objective"].parse().unwrap();
                let error = (simplex - clarabel).abs() / clarabel.abs().max(1.0);
                if error > worst.0 {
                    worst = (error, file.clone());
                }
                if error > agree {
                    disagreements.push(format!(
                        "{file}: simplex {simplex:.12e} against clarabel {clarabel:.12e} (relative {error:.1e} > {agree:.0e})"
                    ));
                }
                optimal += 1;
            }
            (Simplex::Infeasible, s) if s.starts_with("infeasible") => infeasible += 1,
            (Simplex::Optimal(simplex), s) if s.starts_with("failed") => {
                failed.push(format!("{file} ({s}; the simplex finds {simplex:.9e})"))
            }
            (simplex, s) => {
                let simplex = match simplex {
                    Simplex::Optimal(v) => format!("optimal at {v:.12e}"),
                    Simplex::Infeasible => "infeasible".to_string(),
                    Simplex::Unbounded => "unbounded".to_string(),
                };
                disagreements.push(format!("{file}: downwash says {s}, the simplex {simplex}"));
            }
        }
    }
    for f in &failed {
        eprintln!("{spec}: downwash rejected clarabel's answer to {f}");
    }
    assert!(
        disagreements.is_empty(),
        "{spec}:\n{}",
        disagreements.join("\n")
    );
    eprintln!(
        "{spec}: {optimal} optima agree with the simplex (worst {:.1e} in {}), {infeasible} infeasible for both",
        worst.0, worst.1
    );
    Compared {
        optimal,
        infeasible,
        failed,
    }
}

/// What [`resolve_every_dumped_problem`] compared.
struct Compared {
    optimal: usize,
    infeasible: usize,
    /// Files downwash rejected (a failed check) that the simplex solves, with both verdicts.
    failed: Vec<String>,
}

#[test]
fn every_lp_of_the_paper_study_agrees_with_a_simplex() {
    let compared = resolve_every_dumped_problem("paper.toml", AGREE);
    // Flight point 1: HQ infeasible; 2: both HQ stages, MLA infeasible; 3-9: the least hinge
    // moment, one or more tie-break weights, the MLA.
    assert_eq!(compared.failed, Vec::<String>::new(), "every LP accepted");
    assert!(
        compared.optimal >= 23,
        "{} optima compared",
        compared.optimal
    );
    assert_eq!(compared.infeasible, 2, "flight point 1's HQ and 2's MLA");
}

#[test]
fn every_lp_of_the_free_chordwise_study_agrees_with_a_simplex() {
    // A reflex nulls the hinge moment: the least is 0.5-40 N m, below 4e-3 of the LP's 1e4 N m
    // unit, from hinge rows whose coefficients span eight decades. clarabel's accepted optima
    // agree with the simplex to 3e-7 of that unit (3e-3 N m), so the bar here is 1e-6 of it.
    let compared = resolve_every_dumped_problem("paper_free.toml", 10.0 * AGREE);
    assert!(
        compared.optimal >= 13,
        "{} optima compared",
        compared.optimal
    );
    // There clarabel may stop at `AlmostSolved` with a gap of 1e-6 of the unit, which the
    // checks refuse, in either HQ stage (docs/tutorial.md, "Free chordwise control points"): the row
    // says so. The MLA is never refused.
    for failed in &compared.failed {
        assert!(failed.contains("_hq_"), "{failed}");
    }
}

#[test]
fn every_lp_of_the_exact_fronts_agrees_with_a_simplex() {
    let compared = resolve_every_dumped_problem("paper_front.toml", AGREE);
    assert_eq!(compared.failed, Vec::<String>::new(), "every LP accepted");
    assert!(
        compared.optimal >= 15,
        "{} optima compared",
        compared.optimal
    );
}

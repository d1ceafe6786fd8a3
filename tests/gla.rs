//! Gust load alleviation (issue 21) on the reference aircraft at flight point 8, in the 50 m
//! gust up and down: `downwash gla` once (its results, schedules and every program it solved),
//! then each claim against a path the programs do not share:
//!
//! - the bound's schedule, put through the forward gust response of `downwash gust
//!   --schedule` (a separate process: its own DLM tables, one control column per control
//!   point where the program has one per station, the schedule's whole transform instead of
//!   shifted hat responses), gives the program's peak RBM to 1e-6;
//! - the zero schedule through the same path gives the clean aircraft's peak;
//! - each schedule keeps the model's downwash limits and the actuator's rate at every knot;
//! - each program, re-solved by the independent simplex (`microlp`), has clarabel's optimum;
//! - the tuned load-factor law reduces the increment, and the gap column is the difference of
//!   the reductions (the law is not in the preview ceiling's family of schedules, so no theorem
//!   orders the two);
//! - the best causal controller, realised as `K` and closed by `u = K y` around the open-loop
//!   transfer functions, gives its program's peaks to 1e-6.

mod common;

use common::simplex::{self, Simplex};
use common::{Scratch, read_csv};
use std::collections::HashMap;
use std::sync::OnceLock;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The region of the spec, as `--region` takes it.
const REGION: &str = "y1=0.0,y2=1.0,c_mov=0.2,dy_cp=3.0";

/// The region's outboard 30 %: a fifth of the full trailing edge's knots and a third of its
/// strips, whose programs an independent simplex solves in seconds (each strip's hinge rows
/// are dense in every station's knots; on the full trailing edge microlp takes minutes).
const OUTBOARD: (&str, &str) = ("y1 = 0.0", "y1 = 0.7");

struct Study {
    scratch: Scratch,
    rows: Vec<HashMap<String, String>>,
}

/// The program's own status: what precedes the tuned law's flag, "; law unstable below 1.15
/// V_D", when `downwash gla` adds it.
fn lp_status(row: &HashMap<String, String>) -> &str {
    let status = row["status"].as_str();
    status.split("; law ").next().unwrap_or(status)
}

fn number(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} = {:?} is not a number", row[key]))
}

/// `downwash gla` on the paper's region at flight point 8, H = 50 m up and down, with the
/// spec's knots and `edits` made to its `[gla]` table.
fn run(name: &str, edits: &[(&str, &str)]) -> Study {
    let scratch = Scratch::new(name);
    let mut spec = common::paper_gla_spec_at_fp8("[50.0]");
    assert!(spec.contains("gradients_m = [50.0]") && spec.contains("knot_spacing_s = 0.1 "));
    for (from, to) in edits {
        assert!(spec.contains(from), "the spec has {from}");
        spec = spec.replace(from, to);
    }
    let path = scratch.file("gla.toml", &spec);
    common::downwash_ok(&[
        "gla",
        &path,
        "--out",
        scratch.0.join("out").to_str().unwrap(),
        "--dump-problems",
        scratch.0.join("problems").to_str().unwrap(),
    ]);
    let rows = read_csv(&scratch.0.join("out/results.csv"));
    Study { scratch, rows }
}

/// The paper's region at flight point 8, H = 50 m up and down, the spec's knots.
fn study() -> &'static Study {
    static STUDY: OnceLock<Study> = OnceLock::new();
    STUDY.get_or_init(|| run("gla", &[]))
}

/// The up gust's peak RBM from `downwash gust` at flight point 8, H = 50 m, with the region
/// following `schedule`.
fn forward(schedule: &std::path::Path) -> f64 {
    up_gust(schedule)["peak_rbm_nm"].as_f64().unwrap()
}

/// The up gust's case of `downwash gust --json` at flight point 8, H = 50 m, with the region
/// following `schedule`.
fn up_gust(schedule: &std::path::Path) -> serde_json::Value {
    let value = common::json(&[
        "gust",
        &format!("{ROOT}/sweeps/aircraft/uharw.toml"),
        "--flight-point",
        "8",
        "--gradient-m",
        "50",
        "--region",
        REGION,
        "--surface",
        "flap",
        "--schedule",
        schedule.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(value["peaks"], "samples");
    value["gusts"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["sign"].as_f64() == Some(1.0))
        .unwrap()
        .clone()
}

#[test]
fn every_schedule_resimulates_to_its_programs_peak_within_the_limits() {
    let study = study();
    assert_eq!(study.rows.len(), 2, "one row per gust sign");
    for row in &study.rows {
        assert_eq!(lp_status(row), "optimal", "{row:?}");
        assert_eq!(row["surface"], "flaperon", "the spec's surface");
        let bound = number(row, "rbm_preview_peak_nm");
        // The study's own forward response of the whole schedule.
        common::assert_close(
            number(row, "rbm_resimulated_peak_nm"),
            bound,
            1e-6,
            "the schedule's transform against the shifted hats",
        );
        // The knots: within C_defl of the model (Table 4's flaperon limits, which the HQ
        // budgets lie inside) and the actuator's 1.047 /s.
        let schedule = study.scratch.0.join("out").join(&row["schedule"]);
        let knots = read_csv(&schedule);
        let spacings = [
            number(row, "knot_spacing_s"),
            number(row, "settle_knot_spacing_s"),
        ];
        let mut last: HashMap<(String, String), (f64, f64)> = HashMap::new();
        for k in &knots {
            let (t, v) = (number(k, "time_s"), number(k, "value"));
            assert!((-0.4 - 1e-9..=0.55 + 1e-9).contains(&v), "{k:?}");
            let key = (k["i"].clone(), k["l"].clone());
            if let Some((t0, v0)) = last.insert(key, (t, v)) {
                let step = t - t0;
                assert!(
                    spacings.iter().any(|h| (step - h).abs() <= 1e-9 * h),
                    "knots {step} s apart, not {spacings:?}"
                );
                assert!(
                    (v - v0).abs() <= 1.047 * step * (1.0 + 1e-7) + 1e-12,
                    "rate {} > 1.047 /s at {k:?}",
                    (v - v0) / step
                );
            }
        }
        // The ends are the trim's.
        for k in knots.iter().filter(|k| number(k, "time_s") == 0.0) {
            assert_eq!(number(k, "value"), 0.0);
        }
    }
    // The up gust's schedule through `downwash gust --schedule`.
    let up = study.rows.iter().find(|r| r["sign"] == "1").unwrap();
    common::assert_close(
        forward(&study.scratch.0.join("out").join(&up["schedule"])),
        number(up, "rbm_preview_peak_nm"),
        1e-6,
        "downwash gust --schedule against the program's peak",
    );
}

/// The hinge term from the whole pressure (issue 34, §3): at an optimum each strip's epigraph
/// `t_j` is its peak `max_t |M_j(t)|`, so the program's hinge term, `w_hinge MLA_WINGS sum_j
/// t_j / M_beta,max`, is the strips' peaks from a fresh forward response of the schedule
/// (`hinge_peak_nm`, which never sees the program's rows) over one scale shared by both gusts:
/// the two gusts' ratios agree only if the lazy rows found every strip's peak. `hinge.csv`'s
/// strips add up to `hinge_peak_nm` on both wings, and under `hinge_load = "control"` (the
/// spec's default) the gust alone moves no movable.
#[test]
fn the_hinge_term_is_every_strips_peak_from_a_forward_response() {
    let study = study();
    let ratios: Vec<f64> = study
        .rows
        .iter()
        .map(|r| number(r, "hinge_peak_nm") / number(r, "objective_hinge"))
        .collect();
    assert!(ratios[0] > 0.0 && ratios[0].is_finite(), "{ratios:?}");
    common::assert_close(
        ratios[0],
        ratios[1],
        1e-6,
        "M_beta,max / w_hinge from the up and the down gust",
    );
    let strips = read_csv(&study.scratch.0.join("out/hinge.csv"));
    for row in &study.rows {
        let direction = if row["sign"] == "1" { "up" } else { "down" };
        let mine: Vec<&HashMap<String, String>> = strips
            .iter()
            .filter(|s| s["direction"] == direction && s["gradient_m"] == "50.0")
            .collect();
        assert!(mine.len() > 10, "{} strips", mine.len());
        let both_wings: f64 = 2.0 * mine.iter().map(|s| number(s, "bound_peak_nm")).sum::<f64>();
        common::assert_close(
            both_wings,
            number(row, "hinge_peak_nm"),
            1e-9,
            "hinge.csv's strips against results.csv",
        );
        for s in &mine {
            assert_eq!(s["hinge_load"], "control");
            assert_eq!(number(s, "clean_peak_nm"), 0.0);
            assert_eq!(number(s, "one_g_nm"), 0.0);
        }
        // The up gust's schedule through `downwash gust --schedule`: its own tables, transfer
        // functions and forward response give every strip's peak of the schedule's own load.
        if direction == "up" {
            let case = up_gust(&study.scratch.0.join("out").join(&row["schedule"]));
            let peaks: Vec<f64> = case["peak_hinge_control_nm"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            assert_eq!(peaks.len(), mine.len(), "one peak per strip");
            let largest = peaks.iter().fold(0.0_f64, |m, v| m.max(*v));
            for (s, peak) in mine.iter().zip(&peaks) {
                let ours = number(s, "bound_peak_nm");
                assert!(
                    (ours - peak).abs() <= 1e-6 * largest,
                    "strip {}: hinge.csv {ours} against downwash gust {peak}",
                    s["strip"]
                );
            }
        }
    }
}

/// Under `hinge_load = "total"` a strip's hinge moment counts the 1 g trim's load: on the
/// outboard region its 1 g part in `hinge.csv` is the steady hinge moment that `downwash trim
/// --manoeuvre M0 --hinge-load total` gives the same strip (its own trim and its own sum over
/// the movable's panels, `Movable::hinge_moments`), to 1e-9; and the clean gust's peak holds
/// it.
#[test]
fn the_total_hinge_load_starts_from_the_trims_steady_hinge_moments() {
    let study = run(
        "gla_total",
        &[
            OUTBOARD,
            (
                "chordwise = \"rigid\"",
                "chordwise = \"rigid\"\nhinge_load = \"total\"",
            ),
        ],
    );
    let mut net = String::from("i,l,value\n");
    for i in 0..4 {
        for l in 0..4 {
            net.push_str(&format!("{i},{l},0.0\n"));
        }
    }
    let net = study.scratch.file("zero_net.csv", &net);
    let trimmed = common::json(&[
        "trim",
        &format!("{ROOT}/sweeps/aircraft/uharw.toml"),
        "--flight-point",
        "8",
        "--manoeuvre",
        "M0",
        "--region",
        "y1=0.7,y2=1.0,c_mov=0.2,dy_cp=3.0",
        "--control-points",
        &net,
        "--hinge-load",
        "total",
        "--json",
    ]);
    let steady: Vec<(f64, f64)> = trimmed["hinge_moment_strips"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["side"] == "right")
        .map(|s| (s["y"].as_f64().unwrap(), s["m"].as_f64().unwrap()))
        .collect();
    let strips = read_csv(&study.scratch.0.join("out/hinge.csv"));
    let up: Vec<_> = strips.iter().filter(|s| s["direction"] == "up").collect();
    assert_eq!(up.len(), steady.len(), "one row per starboard strip");
    let largest = steady.iter().fold(0.0_f64, |m, (_, v)| m.max(v.abs()));
    assert!(largest > 0.0);
    for (row, (y, m)) in up.iter().zip(&steady) {
        assert_eq!(row["hinge_load"], "total");
        common::assert_close(number(row, "y_m"), *y, 1e-12, "the strip's mid-span");
        assert!(
            (number(row, "one_g_nm") - m).abs() <= 1e-9 * largest,
            "strip at y {y}: hinge.csv's 1 g moment {} against downwash trim's {m}",
            row["one_g_nm"]
        );
        assert!(number(row, "clean_peak_nm") >= m.abs() * (1.0 - 1e-12));
    }
}

#[test]
fn a_program_stopped_by_the_round_limit_is_not_called_optimal() {
    // One round solves the starting rows only (the RBM at the knots); between the knots the
    // schedule's RBM and loads still break rows, so it is no optimum of the whole program.
    let study = run(
        "gla_one_round",
        &[("settle_s = 1.5", "settle_s = 1.5\nmax_rounds = 1")],
    );
    assert_eq!(study.rows.len(), 2, "one row per gust sign");
    for row in &study.rows {
        let status = lp_status(row);
        let detail = status
            .strip_prefix("not converged (")
            .and_then(|s| s.strip_suffix(" of its bound)"))
            .unwrap_or_else(|| panic!("status {status:?}"));
        let (count, worst) = detail.split_once(" rows broken, worst ").unwrap();
        assert!(count.parse::<usize>().unwrap() > 0, "{status}");
        assert!(worst.parse::<f64>().unwrap() > 1e-9, "{status}");
        assert_eq!(row["lp_rounds"], "1");
        assert_eq!(
            row["rbm_preview_peak_nm"], "",
            "no bound without an optimum"
        );
    }
}

#[test]
fn the_zero_schedule_gives_the_clean_aircraft() {
    let study = study();
    let up = study.rows.iter().find(|r| r["sign"] == "1").unwrap();
    let bound = study.scratch.0.join("out").join(&up["schedule"]);
    let zero: String = std::fs::read_to_string(&bound)
        .unwrap()
        .lines()
        .enumerate()
        .map(|(n, line)| {
            if n == 0 {
                format!("{line}\n")
            } else {
                let (head, _) = line.rsplit_once(',').unwrap();
                format!("{head},0\n")
            }
        })
        .collect();
    let path = study.scratch.file("zero.csv", &zero);
    common::assert_close(
        forward(std::path::Path::new(&path)),
        number(up, "rbm_clean_peak_nm"),
        1e-9,
        "the zero schedule against the clean peak of downwash gla",
    );
}

#[test]
fn the_figures_have_what_a_reader_needs() {
    let figures = study().scratch.0.join("out/figures");
    for name in [
        "fp8_rbm_history.svg",
        "fp8_schedule.svg",
        "fp8_downwash_map.svg",
        "fp8_peak_rbm.svg",
    ] {
        let svg = std::fs::read_to_string(figures.join(name)).unwrap();
        common::figures::assert_trustworthy_figure(name, &svg);
        assert!(
            common::figures::title(&svg).contains("flight point 8"),
            "{name}"
        );
    }
}

#[test]
fn the_load_factor_law_reduces_the_increment_and_the_gap_is_the_difference() {
    for row in &study().rows {
        let (bound, law) = (
            number(row, "reduction_preview_pct"),
            number(row, "reduction_controller_pct"),
        );
        assert!(law > 0.0, "the tuned law reduces the increment: {row:?}");
        common::assert_close(number(row, "gap_points"), bound - law, 1e-9, "the gap");
    }
}

/// Issue 35 §3: the tuned law's stability in the p-k sweep at its flight point, against the
/// tuner's own tests. The tuner keeps only a law whose return difference does not wind around
/// the origin (Nyquist), with a disk margin of 0.5, at the flight point's speed; so the law's
/// first instability in the p-k sweep, with its lag and load-factor sensor in the state
/// vector, a path that shares only the DLM tables, must lie above that speed. The flag follows the verdict: a law unstable below
/// 1.15 V_D (V_D = 1.25 V_C at this cruise point) marks every row of its flight point, and
/// the open loop's first instability is past the law's.
#[test]
fn the_tuned_laws_flutter_speed_lies_above_the_speed_it_was_tuned_stable_at() {
    let study = study();
    let controllers = read_csv(&study.scratch.0.join("out/controller.csv"));
    assert_eq!(controllers.len(), 1, "{controllers:?}");
    let law = &controllers[0];
    let clearance = number(law, "clearance_m_s");
    let speed = clearance / (1.15 * 1.25);
    // Flight point 8: Mach 0.78 at 9,144 m (ISA: 228.71 K, a = 303.17 m/s).
    common::assert_close(speed, 0.78 * 303.17, 1e-4, "flight point 8's speed");
    let unstable = number(law, "law_instability_m_s");
    common::say(&format!(
        "fp 8 (V {speed:.1} m/s): the law is unstable from {unstable:.1} m/s; {}",
        law["law_stability"]
    ));
    assert!(unstable > speed, "{law:?}");
    let open = &law["open_loop_instability_m_s"];
    assert!(
        open.is_empty() || open.parse::<f64>().unwrap() > unstable,
        "{law:?}"
    );
    let clear = law["law_stability"].ends_with(": clear");
    assert!(
        clear || law["law_stability"].ends_with(": NOT CLEAR"),
        "{law:?}"
    );
    assert_eq!(clear, unstable > clearance, "{law:?}");
    for row in &study.rows {
        assert_eq!(
            row["status"].ends_with("; law unstable below 1.15 V_D"),
            !clear,
            "{row:?}"
        );
        common::assert_close(
            number(row, "law_instability_m_s"),
            unstable,
            1e-12,
            "results.csv's instability",
        );
    }
}

/// Every program written agrees with microlp's simplex on its dual (strong duality: a program
/// of many dense rows over fewer knots has a dual whose basis is the knots'), on the outboard
/// 30 % of the span ([`OUTBOARD`]).
#[test]
fn every_gla_program_agrees_with_a_simplex() {
    let study = &run("gla_outboard", &[OUTBOARD]);
    let dump = study.scratch.0.join("problems");
    let index = read_csv(&dump.join("index.csv"));
    let gla: Vec<_> = index.iter().filter(|r| r["problem"] == "GLA").collect();
    assert_eq!(gla.len(), 2, "the last program of each gust is written");
    for row in gla {
        let text = std::fs::read_to_string(dump.join(&row["file"])).unwrap();
        let Simplex::Optimal(simplex) = simplex::solve_json_dual(&text, &row["file"]) else {
            panic!("{}: the simplex finds no optimum", row["file"]);
        };
        let clarabel: f64 = row["objective"].parse().unwrap();
        let error = (simplex - clarabel).abs() / clarabel.abs().max(1.0);
        assert!(
            error <= 1e-7,
            "{}: simplex {simplex:.12e} against clarabel {clarabel:.12e}",
            row["file"]
        );
    }
}

/// Without a hinge term the `worst` mode's program is separable: the least envelope over the
/// two gusts is the larger of their bounds solved alone (the `each` mode's two programs, other
/// programs than the envelope's). Each gust's schedule re-simulates to its own peak, and the
/// simplex finds the envelope program's optimum.
#[test]
fn the_worst_mode_without_a_hinge_term_is_the_larger_of_the_gusts_alone() {
    let rbm_only = (
        "weights = [1.0, 1.0]         # [w_hinge",
        "weights = [0.0, 1.0]         # [w_hinge",
    );
    let each = run("gla_each_rbm", &[rbm_only]);
    let worst = run(
        "gla_worst_rbm",
        &[rbm_only, ("mode = \"each\"", "mode = \"worst\"")],
    );
    // The down gust's clean history is the up gust's negated, so 1 g is their mean.
    let one_g = each
        .rows
        .iter()
        .map(|r| number(r, "rbm_clean_peak_nm"))
        .sum::<f64>()
        / 2.0;
    let envelope = |rows: &[HashMap<String, String>]| {
        rows.iter()
            .map(|r| {
                assert_eq!(lp_status(r), "optimal", "{r:?}");
                (number(r, "rbm_preview_peak_nm") - one_g).abs()
            })
            .fold(0.0, f64::max)
    };
    common::assert_close(
        envelope(&worst.rows),
        envelope(&each.rows),
        1e-6,
        "the worst mode's envelope against the larger bound of the gusts alone",
    );
    for row in &worst.rows {
        common::assert_close(
            number(row, "rbm_resimulated_peak_nm"),
            number(row, "rbm_preview_peak_nm"),
            1e-6,
            "a gust's schedule in the envelope program against its own peak",
        );
    }
}

/// The `worst` mode with the spec's hinge term, on coarse knots that keep the simplex quick
/// (0.2 s, acting 0.5 s after the gust): the envelope program, re-solved by the simplex, has
/// clarabel's optimum, which lies between the larger optimum of the gusts alone (each
/// restricted to its gust is feasible there; both gusts share one clean increment, so one
/// normalisation) and the envelope's objective at the gusts' own optima (feasible for the
/// envelope; its hinge term at most the sum of the two gusts').
#[test]
fn the_worst_mode_lies_between_the_gusts_alone_and_their_sum() {
    let coarse = [
        ("knot_spacing_s = 0.1 ", "knot_spacing_s = 0.2 "),
        ("settle_s = 1.5", "settle_s = 0.5"),
        OUTBOARD,
    ];
    let alone = run("gla_each_coarse", &coarse);
    let worst = run(
        "gla_worst_coarse",
        &[
            coarse[0],
            coarse[1],
            coarse[2],
            ("mode = \"each\"", "mode = \"worst\""),
        ],
    );
    let simplex_agrees = |study: &Study| -> Vec<f64> {
        let dump = study.scratch.0.join("problems");
        let index = read_csv(&dump.join("index.csv"));
        let programs: Vec<_> = index.iter().filter(|r| r["problem"] == "GLA").collect();
        programs
            .iter()
            .map(|row| {
                let text = std::fs::read_to_string(dump.join(&row["file"])).unwrap();
                let Simplex::Optimal(simplex) = simplex::solve_json_dual(&text, &row["file"])
                else {
                    panic!("{}: the simplex finds no optimum", row["file"]);
                };
                let clarabel: f64 = row["objective"].parse().unwrap();
                assert!(
                    (simplex - clarabel).abs() <= 1e-7 * clarabel.abs().max(1.0),
                    "{}: simplex {simplex:.12e} against clarabel {clarabel:.12e}",
                    row["file"]
                );
                clarabel
            })
            .collect()
    };
    assert_eq!(simplex_agrees(&alone).len(), 2, "one program per gust");
    let envelope = simplex_agrees(&worst);
    assert_eq!(envelope.len(), 1, "one program for the envelope");
    let envelope = envelope[0];
    let objectives: Vec<f64> = alone.rows.iter().map(|r| number(r, "objective")).collect();
    let larger = objectives.iter().copied().fold(f64::MIN, f64::max);
    assert!(
        envelope >= larger * (1.0 - 1e-7),
        "{envelope} below {larger}"
    );
    // w_rbm max_g r_g + w_hinge (hinge_up + hinge_down) / M_beta,max at the gusts' optima.
    let rbm_terms = alone.rows.iter().map(|r| number(r, "objective_rbm"));
    let hinge_terms: f64 = alone
        .rows
        .iter()
        .map(|r| number(r, "objective_hinge"))
        .sum();
    let upper = rbm_terms.fold(f64::MIN, f64::max) + hinge_terms;
    assert!(envelope <= upper * (1.0 + 1e-7), "{envelope} above {upper}");
    assert!(
        envelope < upper * (1.0 - 1e-3),
        "the gusts share the hinge peaks: {envelope}"
    );
}

/// `downwash sweep` with `[gla]` and sensors gives every exactly solved region its three GLA
/// answers over the gusts: the preview ceiling, the tuned law and the causal controller. It
/// builds them through its own region, operator and flight-point context (one hinge scale,
/// tables factored once for every region), where `downwash gla` builds them directly: for
/// the paper region the two give the same programs, so the same design-gust numbers (1e-6),
/// and the outboard half of the span reduces the increment by less (the inboard half cannot
/// keep the tip's stations within C_loads in this gust). Both runs leave the hinge term out
/// (`w_hinge = 0`) and take the CG's accelerometer with 4 taps, which keeps the sweep's two
/// causal programs to seconds; the hinge columns are still every strip's peak.
#[test]
fn a_sweep_with_gla_gives_every_region_the_three_answers_of_gla() {
    let keys = "sensors = [\"nz_cg\"]\nn_taps = 4\ntap_spacing_s = 0.06";
    let gla = run(
        "gla-sweep-reference",
        &[
            ("sign = \"both\"", "sign = \"up\""),
            ("weights = [1.0, 1.0]", "weights = [0.0, 1.0]"),
            ("settle_s = 1.5", &format!("settle_s = 1.5\n{keys}")),
        ],
    );
    let scratch = Scratch::new("gla-sweep");
    let spec = format!(
        "aircraft = \"{ROOT}/sweeps/aircraft/uharw.toml\"\nflight_points = [8]\n\
         [regions]\ny1 = [0.0, 0.5]\ny2 = [1.0]\nc_mov = [0.2]\ndy_cp = 3.0\n\
         [hq]\nroll_rate_deg_s = 15.0\n[limits]\nalpha_deg = 10.0\nelevator_deg = 15.0\n\
         [mla]\nload_factor = 2.5\nweights = [[1.0, 1.0]]\n[screening]\ntop_k = 2\n\
         [refinement]\nsqp = false\n[outputs]\ndiscretise_k_max = 0\nmaps = false\n\
         [gla]\ngradients_m = [50.0]\nsign = \"up\"\nweights = [0.0, 1.0]\n{keys}\n"
    );
    let path = scratch.file("sweep.toml", &spec);
    let out = scratch.0.join("out");
    common::downwash_ok(&[
        "sweep",
        &path,
        "--out",
        out.to_str().unwrap(),
        "--backend",
        "cpu",
    ]);
    let rows = read_csv(&out.join("results.csv"));
    let exact: Vec<_> = rows.iter().filter(|r| r["stage"] == "exact").collect();
    assert_eq!(exact.len(), 2, "both regions solved exactly");
    let full = exact
        .iter()
        .find(|r| r["y1"] == "0.0")
        .expect("the paper region");
    let short = exact
        .iter()
        .find(|r| r["y1"] == "0.5")
        .expect("the outboard half");
    for r in [full, short] {
        assert_eq!(r["gust_status"], "optimal", "{r:?}");
        assert_eq!(r["gust_causal_status"], "optimal", "{r:?}");
    }
    let [reference] = &gla.rows[..] else {
        panic!("one gust: {:?}", gla.rows)
    };
    // Without a hinge term the program does not price the hinge moment, so it follows the
    // two paths' round-off in the optimal schedule (measured: 2.4e-6), not the optimum's.
    for (sweep_key, gla_key, tolerance) in [
        ("gust_rbm_clean_nm", "rbm_clean_peak_nm", 1e-6),
        ("gust_rbm_preview_nm", "rbm_preview_peak_nm", 1e-6),
        ("gust_reduction_preview_pct", "reduction_preview_pct", 1e-6),
        ("gust_rbm_law_nm", "rbm_controller_peak_nm", 1e-6),
        ("gust_reduction_law_pct", "reduction_controller_pct", 1e-6),
        ("gust_rbm_causal_nm", "rbm_causal_peak_nm", 1e-6),
        ("gust_reduction_causal_pct", "reduction_causal_pct", 1e-6),
        ("gust_hinge_nm", "hinge_peak_nm", 2e-5),
    ] {
        let (ours, theirs) = (number(full, sweep_key), number(reference, gla_key));
        assert!(
            (ours - theirs).abs() <= tolerance * theirs.abs().max(1.0),
            "{sweep_key} {ours} against gla's {gla_key} {theirs}"
        );
    }
    let reduction = |r: &HashMap<String, String>, answer: &str| {
        number(r, &format!("gust_reduction_{answer}_pct"))
    };
    // Not a theorem (tests/gla_causal.rs says why), but with this margin a regression shows.
    assert!(
        reduction(full, "law") < reduction(full, "causal"),
        "the law below the causal controller: {full:?}"
    );
    assert!(
        reduction(short, "preview") < reduction(full, "preview"),
        "the outboard half alleviates less: {} against {}",
        short["gust_reduction_preview_pct"],
        full["gust_reduction_preview_pct"]
    );
    // Without a hinge term the objective is the remaining increment, and the combined
    // objective is MLA's plus GLA's (the programs share only the HQ budgets).
    for r in [full, short] {
        let gust_objective = number(r, "gust_objective");
        let remaining = 1.0 - reduction(r, "preview") / 100.0;
        assert!((gust_objective - remaining).abs() <= 1e-6, "{r:?}");
        let combined = number(r, "objective") + gust_objective;
        assert!((number(r, "combined_objective") - combined).abs() <= 1e-12 * combined.abs());
    }
    let front = read_csv(&out.join("pareto_gust.csv"));
    assert!(!front.is_empty(), "a gust front");
    for r in &front {
        assert!(number(r, "gust_reduction_preview_pct") > 0.0, "{r:?}");
    }
}

/// The best causal controller (issue 34, §1) from the CG's and a mid-span accelerometer, at
/// flight point 8 in the 50 m gust up and down: one controller for both.
#[test]
fn the_causal_controller_closes_its_loop_to_its_programs_peaks() {
    let study = run(
        "gla_causal",
        &[(
            "settle_s = 1.5",
            "settle_s = 1.5\nsensors = [\"nz_cg\", \"nz_wing:0.5\"]\nn_taps = 8\ntap_spacing_s = 0.06",
        )],
    );
    for row in &study.rows {
        assert_eq!(row["causal_status"], "optimal", "{row:?}");
        // The realised K closed by u = K y around the open-loop transfer functions, a path
        // that never forms the program's affine map in Q.
        let (lp, closed) = (
            number(row, "rbm_causal_peak_nm"),
            number(row, "rbm_causal_resimulated_peak_nm"),
        );
        assert!(
            (lp - closed).abs() <= 1e-6 * lp.abs(),
            "the program's peak {lp} against the closed loop's {closed}"
        );
        // Not a theorem (the law has no C_loads, hinge term or lag, and is only nearly of the
        // family, tests/gla_causal.rs), but with this margin a regression would show.
        assert!(
            number(row, "reduction_causal_pct") > number(row, "reduction_controller_pct"),
            "{row:?}"
        );
    }
    let summary = read_csv(&study.scratch.0.join("out/causal.csv"));
    assert_eq!(summary.len(), 1);
    let row = &summary[0];
    assert_eq!(row["sensors"], "nz_cg;nz_wing:0.5");
    assert!(number(row, "disk_margin") > 0.0, "{row:?}");
    let taps = read_csv(&study.scratch.0.join("out/causal/fp8_taps.csv"));
    let stations = 11;
    assert_eq!(
        taps.len(),
        stations * 2 * 8,
        "every station, sensor and tap"
    );
    let index = std::fs::read_to_string(study.scratch.0.join("problems/index.csv")).unwrap();
    assert!(
        index.contains("fp8_gla_causal.json,8,GLA,causal,optimal"),
        "the causal program is dumped: {index}"
    );
    assert!(
        study
            .scratch
            .0
            .join("out/figures/fp8_causal_controller.svg")
            .exists(),
        "the controller's figure"
    );
}

//! `downwash optimise` as a user checks it: every row of the paper study is reproduced by
//! `downwash trim` on the row's own net (a separate process, a fresh flight-point set-up), its
//! section loads lie within the envelope of `downwash loads`, and bad specs are refused on
//! their key.

mod common;

use common::{Scratch, assert_input_error, downwash, json, read_csv};
use std::collections::HashMap;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn number(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} = '{}' is not a number", row[key]))
}

fn assert_relative(value: f64, reference: f64, scale: f64, what: &str) {
    let error = (value - reference).abs() / scale.max(reference.abs()).max(1e-300);
    assert!(
        error <= 1e-6,
        "{what}: trim {value} vs optimise {reference} (relative {error:.1e})"
    );
}

/// Every station's Fz, Mx and My within the envelope of `downwash loads` (1e-6 relative), on
/// both wings (the trim lists the starboard stations, then the port ones).
fn assert_within_envelope(
    what: &str,
    loads: &serde_json::Value,
    envelope: &[HashMap<String, String>],
) {
    let loads = loads.as_array().unwrap();
    assert_eq!(
        loads.len(),
        2 * envelope.len(),
        "{what}: both wings' stations"
    );
    for (k, load) in loads.iter().enumerate() {
        let station = &envelope[k % envelope.len()];
        for (component, unit) in [("fz", "n"), ("mx", "nm"), ("my", "nm")] {
            let lo = number(station, &format!("{component}_min_{unit}"));
            let hi = number(station, &format!("{component}_max_{unit}"));
            let slack = 1e-6 * lo.abs().max(hi.abs());
            let v = load[component].as_f64().unwrap();
            assert!(
                v >= lo - slack && v <= hi + slack,
                "{what}: station {k} {component} {v} outside [{lo}, {hi}]"
            );
        }
    }
}

#[test]
fn every_row_of_the_paper_study_is_reproduced_by_trim_and_within_the_envelope() {
    let scratch = Scratch::new("optimise-paper");
    let out = scratch.0.join("paper");
    let spec = format!("{ROOT}/sweeps/paper.toml");
    let run = downwash(&["optimise", &spec, "--out", out.to_str().unwrap()]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let model = format!("{ROOT}/sweeps/aircraft/uharw.toml");
    let envelope_path = scratch.0.join("envelope.csv");
    let loads = downwash(&["loads", &model, "--out", envelope_path.to_str().unwrap()]);
    assert!(loads.status.success());
    let envelope = read_csv(&envelope_path);
    let rows = read_csv(&out.join("results.csv"));
    assert_eq!(rows.len(), 18, "HQ and MLA at nine flight points");
    let mut checked = 0;
    for row in rows.iter().filter(|r| r["status"] == "optimal") {
        let net = out.join(&row["net"]);
        let result = json(&[
            "trim",
            &model,
            "--flight-point",
            &row["flight_point"],
            "--manoeuvre",
            &row["manoeuvre"],
            "--region",
            &row["region"],
            "--control-points",
            net.to_str().unwrap(),
            "--surface",
            &row["surface"],
            "--json",
        ]);
        let what = format!("{} at flight point {}", row["problem"], row["flight_point"]);
        let get = |key: &str| result[key].as_f64().unwrap();
        assert_relative(
            get("alpha_deg"),
            number(row, "alpha_deg"),
            1.0,
            &format!("{what} alpha"),
        );
        assert_relative(
            get("eta_deg"),
            number(row, "eta_deg"),
            1.0,
            &format!("{what} eta"),
        );
        assert_relative(
            get("p_deg_s"),
            number(row, "p_deg_s"),
            1.0,
            &format!("{what} p"),
        );
        let root = result["section_loads"][0]["mx"].as_f64().unwrap();
        assert_relative(
            root,
            number(row, "rbm_nm"),
            0.0,
            &format!("{what} root bending moment"),
        );
        let hinge_key = if row["problem"] == "HQ" {
            "hinge_roll_nm"
        } else {
            "hinge_mla_nm"
        };
        assert_relative(
            get("hinge_moment_total"),
            number(row, hinge_key),
            0.0,
            &format!("{what} hinge moment"),
        );
        // Table 4, measured on the fresh trim: C_AoA, C_eta, and C_p for the roll.
        assert!(get("alpha_deg").abs() <= 10.0 + 1e-6, "{what}: C_AoA");
        assert!(get("eta_deg").abs() <= 15.0 + 1e-6, "{what}: C_eta");
        if row["problem"] == "HQ" {
            assert!(get("p_deg_s") >= 15.0 - 1e-6, "{what}: C_p");
        }
        // C_loads, in HQ (the roll, both wings) as in MLA (Eq. 15 applies to both).
        assert_within_envelope(&what, &result["section_loads"], &envelope);
        if row["problem"] == "MLA" {
            assert_mla_net_within_its_budget(&what, &net, &out, &row["flight_point"]);
        }
        checked += 1;
    }
    // Flight point 1 has no HQ optimum (so no MLA), flight point 2 no MLA optimum: the other
    // fifteen rows are optimal.
    assert_eq!(checked, 15, "optimal rows");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["rows"], 18);
}

/// C_defl and Eq. 16 from the written nets: the MLA net alone within the flaperon limits of
/// Table 4, and with the HQ flaperon (`flap +- aileron`) added on either wing.
fn assert_mla_net_within_its_budget(
    what: &str,
    mla: &std::path::Path,
    out: &std::path::Path,
    flight_point: &str,
) {
    let [lo, hi] = [-0.4 - 1e-7, 0.55 + 1e-7];
    let mla = read_csv(mla);
    let hq = read_csv(&out.join(format!("nets/fp{flight_point}_hq.csv")));
    assert_eq!(mla.len(), hq.len(), "{what}: control points");
    for (m, h) in mla.iter().zip(&hq) {
        let (m, f, a) = (number(m, "value"), number(h, "flap"), number(h, "aileron"));
        for w in [m, m + f + a, m + f - a] {
            assert!(
                lo <= w && w <= hi,
                "{what}: downwash {w} outside C_defl (m {m}, f {f}, a {a})"
            );
        }
    }
}

fn spec_with(scratch: &Scratch, name: &str, edit: impl Fn(String) -> String) -> String {
    let text = std::fs::read_to_string(format!("{ROOT}/sweeps/paper.toml")).unwrap();
    let text = text.replace(
        "aircraft/uharw.toml",
        &format!("{ROOT}/sweeps/aircraft/uharw.toml"),
    );
    scratch.file(name, &edit(text))
}

/// A change to the paper spec's text.
type Edit = Box<dyn Fn(String) -> String>;

#[test]
fn bad_optimisation_specs_are_refused_on_their_key() {
    let scratch = Scratch::new("optimise-bad");
    let out = scratch.0.join("out").display().to_string();
    let cases: [(&str, Edit, &[&str]); 7] = [
        (
            "roll.toml",
            Box::new(|t: String| {
                t.replace("flight_points = \"all\"", "flight_points = [8]")
                    .replace("roll_rate_deg_s = 15.0", "roll_rate_deg_s = 300.0")
            }),
            &["hq.roll_rate_deg_s = 300", "flight point 8", "the most is"],
        ),
        (
            "negative.toml",
            Box::new(|t: String| t.replace("weights = [[1.0, 1.0]]", "weights = [[-1.0, 1.0]]")),
            &["mla.weights[0]", "[-1, 1]", "non-negative"],
        ),
        (
            "zero.toml",
            Box::new(|t: String| t.replace("weights = [[1.0, 1.0]]", "weights = [[0.0, 0.0]]")),
            &["mla.weights[0]", "sum to a positive"],
        ),
        (
            "region.toml",
            Box::new(|t: String| t.replace("y2 = 1.0", "y2 = 1.2")),
            &["region", "y2 = 1.2", "(y1, 1]"],
        ),
        (
            "unknown.toml",
            Box::new(|t: String| t.replace("[hq]", "[hq]\nroll_rate = 15.0")),
            &["hq", "unknown field `roll_rate`"],
        ),
        (
            "surface.toml",
            Box::new(|t: String| t.replace("surface = \"flaperon\"", "surface = \"flap\"")),
            &["surface = flap", "flaperon"],
        ),
        (
            "epsilon.toml",
            Box::new(|t: String| {
                t.replace("flight_points = \"all\"", "flight_points = [8]")
                    + "\n[pareto]\nepsilon = [0.5]\n"
            }),
            &["pareto.epsilon[0] = 0.5", "below the least RBM ratio"],
        ),
    ];
    for (name, edit, needles) in cases {
        let path = spec_with(&scratch, name, edit);
        let mut expected = vec![path.as_str()];
        expected.extend_from_slice(needles);
        assert_input_error(&["optimise", &path, "--out", &out], &expected);
    }
}

#[test]
fn problems_are_exported_with_the_objective_clarabel_found() {
    let scratch = Scratch::new("optimise-dump");
    let spec = spec_with(&scratch, "one.toml", |t| {
        t.replace("flight_points = \"all\"", "flight_points = [8]")
    });
    let out = scratch.0.join("out");
    let dump = scratch.0.join("problems");
    let run = downwash(&[
        "optimise",
        &spec,
        "--out",
        out.to_str().unwrap(),
        "--dump-problems",
        dump.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let index = read_csv(&dump.join("index.csv"));
    assert!(index.len() >= 3, "HQ (two stages) and MLA");
    for row in &index {
        // Re-solve each written problem with clarabel from the file alone.
        let mut file = std::fs::File::open(dump.join(&row["file"])).unwrap();
        use clarabel::solver::{DefaultSolver, IPSolver, SolverJSONReadWrite};
        let mut solver = DefaultSolver::<f64>::load_from_file(&mut file, None).unwrap();
        solver.solve();
        let objective: f64 = row["objective"].parse().unwrap();
        let again = solver.solution.obj_val;
        assert!(
            (again - objective).abs() <= 1e-6 * (1.0 + objective.abs()),
            "{}: {again} vs {objective}",
            row["file"]
        );
    }
}

#[test]
fn front_vertices_are_reproduced_by_trim_and_the_figures_are_written() {
    let scratch = Scratch::new("optimise-front");
    let spec = std::fs::read_to_string(format!("{ROOT}/sweeps/paper_front.toml")).unwrap();
    let spec = spec
        .replace(
            "aircraft/uharw.toml",
            &format!("{ROOT}/sweeps/aircraft/uharw.toml"),
        )
        .replace("flight_points = [3, 6, 8]", "flight_points = [3]");
    let path = scratch.file("front.toml", &spec);
    let out = scratch.0.join("out");
    let run = downwash(&["optimise", &path, "--out", out.to_str().unwrap()]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let results = read_csv(&out.join("results.csv"));
    let mla = results.iter().find(|r| r["problem"] == "MLA").unwrap();
    let rbm_clean = number(mla, "rbm_clean_nm");
    let front = read_csv(&out.join("pareto.csv"));
    let exact: Vec<_> = front.iter().filter(|r| r["method"] == "exact").collect();
    assert!(exact.len() >= 2, "a front with a trade-off");
    let model = format!("{ROOT}/sweeps/aircraft/uharw.toml");
    for row in &exact {
        let net = out.join(&row["net"]);
        let result = json(&[
            "trim",
            &model,
            "--flight-point",
            "3",
            "--manoeuvre",
            "M1b",
            "--region",
            &mla["region"],
            "--control-points",
            net.to_str().unwrap(),
            "--surface",
            "flap",
            "--json",
        ]);
        let ratio = result["section_loads"][0]["mx"].as_f64().unwrap().abs() / rbm_clean;
        assert_relative(
            ratio,
            number(row, "rbm_ratio"),
            0.0,
            "front vertex RBM ratio",
        );
    }
    for figure in [
        "fig9_hq_downwash_fp3.svg",
        "fig10_hq_span_loads.svg",
        "fig11_centres_of_pressure.svg",
        "fig13_mla_downwash_fp3.svg",
        "fig13_mla_span_loads.svg",
        "fig14_control_effectiveness.svg",
        "pareto_fronts.svg",
    ] {
        let text = std::fs::read_to_string(out.join("figures").join(figure))
            .unwrap_or_else(|e| panic!("{figure}: {e}"));
        common::figures::assert_trustworthy_figure(figure, &text);
    }
    let written = std::fs::read_dir(out.join("figures"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "svg")
        })
        .count();
    assert_eq!(written, 7, "every figure kind is checked above");
    let centres = read_csv(&out.join("figures/fig11_centres_of_pressure.csv"));
    assert_eq!(centres.len(), 1, "Fig. 11's data at the one flight point");
}

/// The paper's Fig. 11 and §5.1, as trends: the aileron part's centre of pressure moves inboard
/// as q rises (from 9.9 to 12.8 kPa, where no high-lift downwash is needed), and the flap part
/// (high lift) is used only at 6.3 kPa and below. `hinge_load = "control"`, the default, gives
/// both; `"total"` gives neither (docs/cli.md, "Which load the hinge moment counts").
#[test]
fn the_default_hinge_load_reproduces_the_papers_fig_11_trends() {
    let scratch = Scratch::new("optimise-fig11");
    let out = scratch.0.join("out");
    common::downwash_ok(&[
        "optimise",
        &format!("{ROOT}/sweeps/paper.toml"),
        "--out",
        out.to_str().unwrap(),
    ]);
    let mut rows = read_csv(&out.join("figures/fig11_centres_of_pressure.csv"));
    rows.sort_by(|a, b| number(a, "q_pa").total_cmp(&number(b, "q_pa")));
    let high_q: Vec<f64> = rows
        .iter()
        .filter(|r| number(r, "q_pa") >= 9900.0)
        .map(|r| number(r, "aileron_y_m"))
        .collect();
    assert_eq!(high_q.len(), 5, "flight points 4, 6, 5, 7, 8");
    assert!(
        high_q.windows(2).all(|w| w[1] < w[0]),
        "the aileron centre of pressure moves inboard as q rises: {high_q:?}"
    );
    for row in &rows {
        let uses_flap = !row["flap_y_m"].is_empty();
        let q = number(row, "q_pa");
        assert_eq!(uses_flap, q <= 6300.0, "high-lift downwash at {q} Pa");
    }
}

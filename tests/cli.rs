//! The command line as a user meets it: outputs with the documented keys and shapes, and one-line
//! errors with exit code 2 for bad input, naming the file, the key and the value.

mod common;

use common::{
    Scratch, TrimState, assert_input_error, assert_trimmed, downwash, forward_solve, json,
    region_coverage,
};
use downwash::model::Aircraft;
use std::process::Output;

const REFERENCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/aircraft/uharw.toml");

const SMALL_WING: &str = r#"
[reference]
area = 8.0
chord = 1.0
span = 8.0
moment_point = [0.25, 0.0, 0.0]

[[surface]]
name = "wing"
mirror = true
n_chord = 4

[[surface.section]]
leading_edge = [0.0, 0.0, 0.0]
chord = 1.0
twist_deg = 0.0
n_span = 8

[[surface.section]]
leading_edge = [0.0, 4.0, 0.0]
chord = 1.0
twist_deg = 0.0
"#;

/// [`assert_input_error`] for owned arguments.
fn assert_input_error_of(args: &[String], needles: &[&str]) {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    assert_input_error(&args, needles);
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|a| a.to_string()).collect()
}

/// `trim MODEL --flight-point 8 --manoeuvre M0`.
fn level_trim(path: &str) -> Vec<String> {
    strings(&["trim", path, "--flight-point", "8", "--manoeuvre", "M0"])
}

fn assert_model_error(name: &str, text: &str, needles: &[&str]) {
    let scratch = Scratch::new(name);
    let path = scratch.file("model.toml", text);
    let mut all = vec![path.as_str()];
    all.extend_from_slice(needles);
    assert_input_error(&["aero", &path, "--mach", "0.5", "--alpha-deg", "2"], &all);
}

#[test]
fn malformed_toml_names_the_file_and_line() {
    assert_model_error(
        "malformed",
        "[reference\narea = 1",
        &["not valid TOML", "line 1"],
    );
}

#[test]
fn unknown_key_is_rejected_by_name() {
    let text = SMALL_WING.replace("n_chord = 4", "n_chord = 4\nwingspan = 3.0");
    assert_model_error("unknown", &text, &["surface[0]", "wingspan"]);
}

#[test]
fn wrong_type_names_key_and_value() {
    let text = SMALL_WING.replacen("chord = 1.0\ntwist_deg", "chord = \"wide\"\ntwist_deg", 1);
    assert_model_error("type", &text, &["surface[0].section[0].chord", "\"wide\""]);
}

#[test]
fn zero_and_negative_chords_are_rejected() {
    let zero = SMALL_WING.replacen("chord = 1.0\ntwist_deg", "chord = 0.0\ntwist_deg", 1);
    assert_model_error(
        "zero-chord",
        &zero,
        &["surface[0].section[0].chord = 0", "positive"],
    );
    // The tip section: the second `chord = 1.0` followed by a twist.
    let tip = SMALL_WING.rfind("chord = 1.0\ntwist_deg").unwrap();
    let negative = format!(
        "{}chord = -2.5{}",
        &SMALL_WING[..tip],
        &SMALL_WING[tip + "chord = 1.0".len()..]
    );
    assert_model_error(
        "negative-chord",
        &negative,
        &["surface[0].section[1].chord = -2.5", "positive"],
    );
}

#[test]
fn zero_panels_are_rejected() {
    let no_chordwise = SMALL_WING.replace("n_chord = 4", "n_chord = 0");
    assert_model_error("n-chord", &no_chordwise, &["surface[0].n_chord = 0"]);
    let no_spanwise = SMALL_WING.replace("n_span = 8", "n_span = 0");
    assert_model_error(
        "n-span",
        &no_spanwise,
        &["surface[0].section[0].n_span = 0"],
    );
}

#[test]
fn sections_must_increase_in_span() {
    let text = SMALL_WING.replace(
        "leading_edge = [0.0, 4.0, 0.0]",
        "leading_edge = [0.0, -1.0, 0.0]",
    );
    assert_model_error(
        "order",
        &text,
        &[
            "surface[0].section[1].leading_edge[1] = -1",
            "increase in span",
        ],
    );
}

#[test]
fn nan_is_rejected() {
    let text = SMALL_WING.replace("area = 8.0", "area = nan");
    assert_model_error("nan", &text, &["reference.area = NaN", "finite"]);
}

#[test]
fn supersonic_mach_is_rejected() {
    assert_input_error(
        &["aero", REFERENCE, "--mach", "1.2", "--alpha-deg", "2"],
        &["--mach = 1.2", "subsonic"],
    );
    assert_input_error(
        &["aero", REFERENCE, "--mach", "1", "--alpha-deg", "2"],
        &["--mach = 1"],
    );
}

#[test]
fn missing_file_is_named() {
    assert_input_error(
        &[
            "aero",
            "no/such/model.toml",
            "--mach",
            "0.5",
            "--alpha-deg",
            "2",
        ],
        &["no/such/model.toml", "cannot read"],
    );
}

#[test]
fn unmirrored_surface_needs_the_full_model() {
    let scratch = Scratch::new("mirror");
    let path = scratch.file(
        "model.toml",
        &SMALL_WING.replace("mirror = true", "mirror = false"),
    );
    assert_input_error(&["mesh", &path], &["surface[0].mirror = false", "--full"]);
    let mesh = json(&["mesh", &path, "--full"]);
    assert_eq!(
        mesh["panels"].as_array().unwrap().len(),
        32,
        "an unmirrored surface appears once"
    );
}

#[test]
fn mesh_lists_panels_in_solver_order_with_the_documented_keys() {
    let half = json(&["mesh", REFERENCE]);
    let full = json(&["mesh", REFERENCE, "--full"]);
    let (half, full) = (
        half["panels"].as_array().unwrap(),
        full["panels"].as_array().unwrap(),
    );
    // Table 1: 1840 panels on wing and tail together; the half model solves half of them.
    assert_eq!(full.len(), 1840);
    assert_eq!(half.len(), 920);
    for key in ["surface", "corners", "l", "j", "k", "normal", "area"] {
        assert!(half[0].get(key).is_some(), "key {key} missing");
    }
    assert_eq!(
        half[..],
        full[..920],
        "the full model starts with the half model"
    );
    for (right, left) in half.iter().zip(&full[920..]) {
        let (r, l) = (
            right["j"].as_array().unwrap(),
            left["j"].as_array().unwrap(),
        );
        assert_eq!(
            l[1].as_f64().unwrap(),
            -r[1].as_f64().unwrap(),
            "port twin is the mirror image"
        );
        assert!(
            left["normal"][2].as_f64().unwrap() > 0.0,
            "normals point up on both halves"
        );
    }
    // Corners: 1 inboard LE, 2 inboard TE, 3 outboard TE, 4 outboard LE.
    let c = half[0]["corners"].as_array().unwrap();
    let x = |i: usize| c[i][0].as_f64().unwrap();
    let y = |i: usize| c[i][1].as_f64().unwrap();
    assert!(x(1) > x(0) && x(2) > x(3) && y(3) > y(0) && y(2) > y(1));
}

#[test]
fn mesh_writes_to_a_file() {
    let scratch = Scratch::new("out");
    let out = scratch.0.join("mesh.json");
    let output = downwash(&["mesh", REFERENCE, "--out", out.to_str().unwrap()]);
    assert!(output.status.success());
    let mesh: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(mesh["panels"].as_array().unwrap().len(), 920);
}

#[test]
fn aero_json_has_the_documented_keys_and_half_equals_full() {
    let half = json(&[
        "aero",
        REFERENCE,
        "--mach",
        "0.78",
        "--alpha-deg",
        "2",
        "--json",
    ]);
    let full = json(&[
        "aero",
        REFERENCE,
        "--mach",
        "0.78",
        "--alpha-deg",
        "2",
        "--json",
        "--full",
    ]);
    for key in ["CL", "CL_alpha", "Cm", "x_cp", "span_load", "dcp"] {
        assert!(half.get(key).is_some(), "key {key} missing");
    }
    assert_eq!(half["dcp"].as_array().unwrap().len(), 920);
    assert_eq!(full["dcp"].as_array().unwrap().len(), 1840);
    let strip = &half["span_load"][0];
    for key in ["y", "cl", "cl_c_cref"] {
        assert!(strip.get(key).is_some(), "span_load key {key} missing");
    }
    for key in ["CL", "CL_alpha", "Cm", "x_cp"] {
        let (h, f) = (half[key].as_f64().unwrap(), full[key].as_f64().unwrap());
        assert!((h - f).abs() <= 1e-10 * h.abs(), "{key}: half {h} full {f}");
    }
    // Linear theory with an untwisted lattice: CL = CL_alpha alpha.
    let (cl, cl_alpha) = (
        half["CL"].as_f64().unwrap(),
        half["CL_alpha"].as_f64().unwrap(),
    );
    assert!((cl - cl_alpha * 2f64.to_radians()).abs() <= 1e-12 * cl);
}

#[test]
fn aero_text_report_names_the_quantities() {
    let output = downwash(&["aero", REFERENCE, "--mach", "0.78", "--alpha-deg", "2"]);
    assert!(output.status.success());
    let text = String::from_utf8(output.stdout).unwrap();
    for needle in ["CL ", "CL_alpha", "Cm", "x_cp", "span load"] {
        assert!(text.contains(needle), "'{needle}' missing from:\n{text}");
    }
}

fn reference_with(from: &str, to: &str, name: &str) -> (Scratch, String) {
    let text = std::fs::read_to_string(REFERENCE).unwrap();
    assert!(text.contains(from), "'{from}' not in the reference model");
    let scratch = Scratch::new(name);
    let path = scratch.file("model.toml", &text.replacen(from, to, 1));
    (scratch, path)
}

#[test]
fn trim_json_has_the_documented_keys() {
    let r = json(&[
        "trim",
        REFERENCE,
        "--flight-point",
        "8",
        "--manoeuvre",
        "M1b",
        "--json",
    ]);
    for key in [
        "alpha_deg",
        "eta_deg",
        "n_z",
        "lift_n",
        "residuals",
        "tip_deflection_m",
        "tip_twist_deg",
        "section_loads",
    ] {
        assert!(r.get(key).is_some(), "key {key} missing");
    }
    assert_eq!(r["n_z"].as_f64().unwrap(), 2.5);
    let loads = r["section_loads"].as_array().unwrap();
    assert_eq!(loads.len(), 62, "31 stations on each wing");
    for key in ["y", "fz", "mx", "my"] {
        assert!(
            loads[0].get(key).is_some(),
            "section load key {key} missing"
        );
    }
    // The reported state, solved afresh on the full model, carries n_z m g and no moment.
    let aircraft = Aircraft::from_file(REFERENCE.as_ref()).unwrap();
    let state = TrimState::from_json(&r);
    let forward = forward_solve(&aircraft, 7, &state, &|_| 0.0);
    assert_trimmed(&aircraft, &state, &forward, "trim --json M1b");
}

#[test]
fn loads_writes_the_envelope_csv() {
    let scratch = Scratch::new("loads");
    let out = scratch.0.join("envelope.csv");
    let output = downwash(&["loads", REFERENCE, "--out", out.to_str().unwrap()]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[..8],
        &[
            "eta",
            "y_m",
            "fz_min_n",
            "fz_max_n",
            "mx_min_nm",
            "mx_max_nm",
            "my_min_nm",
            "my_max_nm"
        ]
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), 31);
    for row in &rows {
        let v: Vec<f64> = row[..8].iter().map(|s| s.parse().unwrap()).collect();
        assert!(
            v[2] <= v[3] && v[4] <= v[5] && v[6] <= v[7],
            "min <= max in {row:?}"
        );
    }
    // The root bending moment's maximum comes from the 2.5 g pull-up.
    assert!(
        rows[0][11].starts_with("M1b@"),
        "root Mx max from {}",
        rows[0][11]
    );
}

#[test]
fn effectiveness_and_divergence_json() {
    let e = json(&["effectiveness", REFERENCE, "--flight-point", "8", "--json"]);
    let (y, eps) = (e["y"].as_array().unwrap(), e["epsilon"].as_array().unwrap());
    assert_eq!(y.len(), eps.len());
    assert_eq!(y.len(), 72, "one value per wing strip");
    let d = json(&["divergence", REFERENCE, "--mach", "0.78", "--json"]);
    let q = d["q_divergence_pa"].as_f64().unwrap();
    assert!(
        q > 12800.0,
        "the reference aircraft flies below divergence, q_D = {q}"
    );
}

#[test]
fn flexible_aircraft_bad_input_is_named() {
    let run = |path: &str, needles: &[&str]| assert_input_error_of(&level_trim(path), needles);
    let (_s1, p) = reference_with("gj = 1.1716e+08", "gj = -1.1716e+08", "negative-gj");
    run(&p, &["structure.station[0].gj = -117160000", "positive"]);
    let (_s2, p) = reference_with("total = 110000.0", "total = 0.0", "zero-mass");
    run(&p, &["mass.total = 0", "positive"]);
    let (_s3, p) = reference_with(
        "foot = [23.07, 1.5, -3.5]",
        "foot = [23.07, 6.5, -3.5]",
        "foot",
    );
    run(
        &p,
        &[
            "structure.strut.foot = [23.07, 6.5, -3.5]",
            "outside the fuselage",
        ],
    );
    let text = std::fs::read_to_string(REFERENCE).unwrap();
    // Every torsional stiffness a thousand times lower: divergence far below the flight points.
    let soft: String = text
        .lines()
        .map(|l| match l.strip_prefix("gj = ") {
            Some(v) => format!("gj = {}", v.parse::<f64>().unwrap() * 1e-3),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let scratch = Scratch::new("divergent");
    let p = scratch.file("model.toml", &soft);
    run(&p, &["flight_point[7].q_pa = 12800", "divergence"]);
    assert_input_error(
        &[
            "trim",
            REFERENCE,
            "--flight-point",
            "8",
            "--manoeuvre",
            "M9",
        ],
        &["--manoeuvre = M9", "unknown manoeuvre"],
    );
    assert_input_error(
        &[
            "trim",
            REFERENCE,
            "--flight-point",
            "10",
            "--manoeuvre",
            "M0",
        ],
        &["--flight-point = 10"],
    );
}

/// A control net for the paper's region (Table 3: y1 0, y2 1, c_mov 0.2, dy_cp 3 m: 4 x 11 points).
fn paper_net(scratch: &Scratch, header: &str, value: impl Fn(usize, usize) -> String) -> String {
    let mut text = format!("{header}\n");
    for l in 0..11 {
        for i in 0..4 {
            text += &format!("{i},{l},{}\n", value(i, l));
        }
    }
    scratch.file("net.csv", &text)
}

const PAPER_REGION: &str = "y1=0,y2=1,c_mov=0.2,dy_cp=3";

/// The 2.5 g pull-up at flight point 8 of `model` with a flap net over `region`, and `extra`.
fn pull_up(model: &str, region: &str, net: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "trim",
        model,
        "--flight-point",
        "8",
        "--manoeuvre",
        "M1b",
        "--region",
        region,
        "--control-points",
        net,
    ];
    args.extend_from_slice(extra);
    let output = downwash(&args);
    assert!(
        output.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// `trim --json` of the 2.5 g pull-up at flight point 8 with a flap net over the paper's region.
fn pull_up_with_flap(net: &str) -> serde_json::Value {
    let output = pull_up(REFERENCE, PAPER_REGION, net, &["--json"]);
    serde_json::from_slice(&output.stdout).expect("valid JSON")
}

#[test]
fn field_json_has_the_documented_keys_and_plots() {
    let scratch = Scratch::new("field");
    let net = paper_net(&scratch, "i,l,value", |_, _| "0.2".into());
    let plot = scratch.0.join("field.svg");
    let f = json(&[
        "field",
        REFERENCE,
        "--region",
        PAPER_REGION,
        "--control-points",
        &net,
        "--json",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    for key in [
        "degree_u", "degree_v", "n_ctrl_u", "n_ctrl_v", "knots_u", "knots_v", "panels",
    ] {
        assert!(f.get(key).is_some(), "key {key} missing");
    }
    assert_eq!(
        (f["n_ctrl_u"].as_u64(), f["n_ctrl_v"].as_u64()),
        (Some(4), Some(11))
    );
    assert_eq!(f["knots_u"].as_array().unwrap().len(), 4 + 2 + 1);
    let panels = f["panels"].as_array().unwrap();
    // 72 strips x 2 panels aft of 80 % chord on the reference wing's 10 chordwise panels.
    assert_eq!(panels.len(), 144);
    for p in panels {
        let (coverage, w) = (p["coverage"].as_f64().unwrap(), p["w"].as_f64().unwrap());
        assert!(coverage > 0.0 && (w - 0.2 * coverage).abs() < 1e-12);
    }
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.matches("<polygon").count() >= 144);
    common::figures::assert_trustworthy_figure("field --plot", &svg);
}

#[test]
fn trim_with_a_region_reports_hinge_moments_and_discretises() {
    let scratch = Scratch::new("trim-region");
    // Downward downwash inboard only: the inboard half of a load-alleviating flap (Fig. 13).
    let net = paper_net(&scratch, "i,l,value", |_, l| {
        if l < 5 { "0.1".into() } else { "0.0".into() }
    });
    let r = pull_up_with_flap(&net);
    assert!(r["hinge_moment_total"].as_f64().unwrap() > 0.0);
    let result = scratch.file("result.json", &serde_json::to_string(&r).unwrap());
    let d = json(&["discretise", &result, "--movables", "4", "--json"]);
    let rows = d["discrete"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    let errors: Vec<f64> = rows
        .iter()
        .map(|r| r["fit_squared_error"].as_f64().unwrap())
        .collect();
    assert!(
        errors.windows(2).all(|p| p[1] <= p[0] + 1e-15),
        "{errors:?}"
    );
    // Two spanwise levels in the net: two movables already fit the distribution closely.
    assert!(errors[1] < 0.2 * errors[0], "{errors:?}");
    assert_eq!(rows[1]["movables"]["flap"].as_array().unwrap().len(), 2);
}

/// A constant control net of `n_v` spanwise by 4 chordwise points.
fn constant_net(scratch: &Scratch, n_v: usize, value: f64) -> String {
    let mut text = String::from("i,l,value\n");
    for l in 0..n_v {
        for i in 0..4 {
            text += &format!("{i},{l},{value}\n");
        }
    }
    scratch.file("constant.csv", &text)
}

#[test]
fn aileron_net_rolls_the_aircraft_and_counts_both_wings() {
    let scratch = Scratch::new("aileron");
    // y1 = 0.625 to the tip is 11.6 m: round(11.6 / 3) + 1 = 5 spanwise control points.
    let (y1, c_mov, w) = (0.625, 0.2, 0.1);
    let net = constant_net(&scratch, 5, w);
    let r = json(&[
        "trim",
        REFERENCE,
        "--flight-point",
        "8",
        "--manoeuvre",
        "M0",
        "--region",
        "y1=0.625,y2=1,c_mov=0.2,dy_cp=3",
        "--control-points",
        &net,
        "--surface",
        "aileron",
        "--json",
    ]);
    assert!(
        r["p_deg_s"].as_f64().unwrap() < 0.0,
        "a starboard-down aileron rolls to port"
    );
    let strips = r["hinge_moment_strips"].as_array().unwrap();
    assert!(
        strips.iter().any(|s| s["side"] == "left") && strips.iter().any(|s| s["side"] == "right")
    );
    // The roll rate the trim reports balances the aileron in a fresh forward solve; a constant
    // net gives its value times the coverage, opposite on the port wing.
    let aircraft = Aircraft::from_file(REFERENCE.as_ref()).unwrap();
    let state = TrimState::from_json(&r);
    let aileron = |p: &downwash::aero::Panel| {
        let on_wing = if p.surface == 0 { 1.0 } else { 0.0 };
        on_wing * p.side.parity() * w * region_coverage(p, y1, 1.0, c_mov)
    };
    let forward = forward_solve(&aircraft, 7, &state, &aileron);
    assert_trimmed(&aircraft, &state, &forward, "trim --surface aileron M0");
}

#[test]
fn hinge_moments_are_the_panel_forces_of_a_fresh_forward_solve_about_the_hinge() {
    // Eq. 11-12 by hand on a fresh forward solve: a constant flap net over the paper's region
    // covers the aft two of the ten chordwise panels of every strip; M_strip is their force
    // q A dcp times the chordwise arm from the hinge line at 80 % of the strip's mid chord.
    let scratch = Scratch::new("hinge");
    let (c_mov, w) = (0.2, 0.1);
    let net = constant_net(&scratch, 11, w);
    let output = pull_up(
        REFERENCE,
        PAPER_REGION,
        &net,
        &["--json", "--hinge-load", "total"],
    );
    let r: serde_json::Value = serde_json::from_slice(&output.stdout).expect("valid JSON");
    assert_eq!(r["hinge_load"], "total");
    let aircraft = Aircraft::from_file(REFERENCE.as_ref()).unwrap();
    let state = TrimState::from_json(&r);
    let flap = |p: &downwash::aero::Panel| {
        let on_wing = if p.surface == 0 { 1.0 } else { 0.0 };
        on_wing * w * region_coverage(p, 0.0, 1.0, c_mov)
    };
    let forward = forward_solve(&aircraft, 7, &state, &flap);
    check_strips_against(&r, &forward.dcp, &forward, c_mov);
    // The movable's own load (the default): by linearity, the same trimmed state's forward
    // solve with the flap less the one without it.
    let output = pull_up(REFERENCE, PAPER_REGION, &net, &["--json"]);
    let own: serde_json::Value = serde_json::from_slice(&output.stdout).expect("valid JSON");
    assert_eq!(own["hinge_load"], "control");
    let clean = forward_solve(&aircraft, 7, &state, &|_| 0.0);
    let difference: Vec<f64> = forward
        .dcp
        .iter()
        .zip(&clean.dcp)
        .map(|(a, b)| a - b)
        .collect();
    check_strips_against(&own, &difference, &forward, c_mov);
}

/// Eq. 11-12 by hand: every reported strip's moment from the panel pressures `dcp` of the aft
/// `c_mov` of its strip, about the hinge line, and their total.
fn check_strips_against(r: &serde_json::Value, dcp: &[f64], forward: &common::Forward, c_mov: f64) {
    let reported = r["hinge_moment_strips"].as_array().unwrap();
    assert_eq!(
        reported.len(),
        144,
        "one strip hinge moment per strip of both wings (the port wing mirrors a pull-up)"
    );
    let mut expected_total = 0.0;
    let scale = reported
        .iter()
        .map(|s| s["m"].as_f64().unwrap().abs())
        .fold(0.0, f64::max);
    for strip in reported {
        let y = strip["y"].as_f64().unwrap();
        let (mut m, mut panels) = (0.0, 0);
        for (p, dcp) in forward.lattice.panels.iter().zip(dcp) {
            let mid_y = 0.5 * (p.corners[0].y + p.corners[3].y);
            if p.surface != 0 || (mid_y - y).abs() > 1e-9 || p.chord_fraction[0] < 0.8 - 1e-12 {
                continue;
            }
            let leading_edge = p.corners[0].lerp(p.corners[3], 0.5);
            let trailing_edge = p.corners[1].lerp(p.corners[2], 0.5);
            let (le, te) = (leading_edge.x, trailing_edge.x);
            let chord = (te - le) / (p.chord_fraction[1] - p.chord_fraction[0]);
            let hinge = le - p.chord_fraction[0] * chord + (1.0 - c_mov) * chord;
            m += forward.q_pa * p.area * dcp * p.normal.z * (p.l.x - hinge);
            panels += 1;
        }
        assert_eq!(panels, 2, "strip at y = {y}: the aft 20 % is two panels");
        let value = strip["m"].as_f64().unwrap();
        assert!(
            (value - m).abs() <= 1e-8 * scale,
            "strip at y = {y}: reported {value}, forward solve {m}"
        );
        expected_total += m.abs();
    }
    let total = r["hinge_moment_total"].as_f64().unwrap();
    assert!(
        (total - expected_total).abs() <= 1e-8 * expected_total,
        "M_beta {total} vs {expected_total}"
    );
}

#[test]
fn movable_bad_input_is_named() {
    let scratch = Scratch::new("movable-errors");
    let net = paper_net(&scratch, "i,l,value", |_, _| "0.1".into());
    let field = |region: &str, net: &str| {
        vec![
            "field".to_string(),
            REFERENCE.into(),
            "--region".into(),
            region.into(),
            "--control-points".into(),
            net.into(),
        ]
    };
    let check = |args: Vec<String>, needles: &[&str]| assert_input_error_of(&args, needles);
    check(
        field("y1=0.6,y2=0.4,c_mov=0.2,dy_cp=3", &net),
        &["--region", "y2 = 0.4"],
    );
    check(field("y1=0,y2=1,c_mov=1.5,dy_cp=3", &net), &["c_mov = 1.5"]);
    check(field("y1=0,y2=1,c_mov=0,dy_cp=3", &net), &["c_mov = 0"]);
    let mut cubic = field("y1=0,y2=1,c_mov=0.2,dy_cp=80", &net);
    cubic.extend(["--degree-v".to_string(), "3".to_string()]);
    check(
        cubic,
        &["--region", "dy_cp = 80", "fewer than --degree-v + 1"],
    );
    // The net of the paper's region does not fit a region with other control points.
    check(
        field("y1=0,y2=1,c_mov=0.2,dy_cp=6", &net),
        &["net.csv", "outside 0..6"],
    );
    let short = scratch.file("short.csv", "i,l,value\n0,0,0.1\n");
    check(field(PAPER_REGION, &short), &["short.csv", "missing"]);
    let flaperon = field(PAPER_REGION, &net)
        .into_iter()
        .chain(["--surface".to_string(), "flaperon".to_string()])
        .collect();
    check(flaperon, &["header", "i,l,flap,aileron"]);
}

#[test]
fn review_findings_are_clear_errors() {
    let scratch = Scratch::new("review");
    let net = paper_net(&scratch, "i,l,value", |_, _| "0.1".into());
    let check = |args: &[&str], needles: &[&str]| assert_input_error(args, needles);
    check(
        &[
            "field",
            REFERENCE,
            "--region",
            "y1=0,y2=1,y1=0.2,c_mov=0.2,dy_cp=3",
            "--control-points",
            &net,
        ],
        &["y1 is given twice"],
    );
    check(
        &[
            "field",
            REFERENCE,
            "--region",
            "y1=0,y2=1,c_mov=0.2,dy_cp=1e-12",
            "--control-points",
            &net,
        ],
        &["more than 1000 spanwise control points"],
    );
    check(
        &[
            "field",
            REFERENCE,
            "--region",
            PAPER_REGION,
            "--chordwise-points",
            "100000",
            "--control-points",
            &net,
        ],
        &["chordwise control points"],
    );
    // A strut of no length: its foot at the wing attachment (x = 14 + 0.5 * 15.663 + 0.5 * 2.48).
    let (_s, strut) = reference_with(
        "foot = [23.07, 1.5, -3.5]",
        "foot = [23.0715, 15.5, 0.0]",
        "strut-length",
    );
    let text = std::fs::read_to_string(&strut)
        .unwrap()
        .replace("width = 4.0", "width = 40.0");
    std::fs::write(&strut, text).unwrap();
    check(
        &["trim", &strut, "--flight-point", "8", "--manoeuvre", "M0"],
        &["structure.strut.foot", "no length"],
    );
    let (_s2, unmirrored) = reference_with(
        "name = \"wing\"\nmirror = true",
        "name = \"wing\"\nmirror = false",
        "unmirrored-beam",
    );
    check(
        &[
            "trim",
            &unmirrored,
            "--flight-point",
            "8",
            "--manoeuvre",
            "M0",
            "--full",
        ],
        &["structure.surface", "mirrored"],
    );
    // A recorded result whose net no longer fits its region.
    let r = pull_up_with_flap(&net);
    let mut broken = r.clone();
    broken["movable"]["nets"]["flap"] = serde_json::json!([0.1]);
    let path = scratch.file("broken.json", &broken.to_string());
    check(
        &["discretise", &path, "--movables", "2"],
        &["movable.nets.flap", "1 values", "44 control points"],
    );
    broken["movable"]["nets"] = r["movable"]["nets"].clone();
    broken["movable"]["flight_point"] = 0.into();
    let path = scratch.file("broken2.json", &broken.to_string());
    check(
        &["discretise", &path, "--movables", "2"],
        &["movable.flight_point = 0"],
    );
}

#[test]
fn a_movable_aileron_rolls_an_aircraft_without_a_reference_aileron() {
    let scratch = Scratch::new("no-aileron");
    let text = std::fs::read_to_string(REFERENCE).unwrap();
    let start = text.find("[[control]]\nname = \"aileron\"").unwrap();
    let end = start
        + text[start..].find("max_deflection_deg = 20.0").unwrap()
        + "max_deflection_deg = 20.0".len();
    let model = scratch.file("model.toml", &format!("{}{}", &text[..start], &text[end..]));
    let net = paper_net(&scratch, "i,l,value", |_, l| {
        if l >= 7 { "0.1".into() } else { "0.0".into() }
    });
    let r = json(&[
        "trim",
        &model,
        "--flight-point",
        "8",
        "--manoeuvre",
        "M0",
        "--region",
        PAPER_REGION,
        "--control-points",
        &net,
        "--surface",
        "aileron",
        "--json",
    ]);
    assert!(r["p_deg_s"].as_f64().unwrap() < 0.0);
    assert_input_error(
        &["trim", &model, "--flight-point", "8", "--manoeuvre", "M2b"],
        &["aileron"],
    );
}

#[test]
fn a_lattice_too_large_for_memory_is_refused() {
    let (_s, path) = reference_with("n_span = 72", "n_span = 72000", "huge");
    assert_input_error(
        &["mesh", &path],
        &["surface = 1440400 panels", "more than 20000"],
    );
}

#[test]
fn issue_7_inputs_are_refused_on_the_key_at_fault() {
    let scratch = Scratch::new("issue-7");
    let trim = level_trim;
    let check = |args: Vec<String>, needles: &[&str]| assert_input_error_of(&args, needles);
    // Values beyond any physical range: refused by range, not solved into inf or NaN.
    let (_s1, p) = reference_with("total = 110000.0", "total = 1e300", "huge-mass");
    check(trim(&p), &["mass.total = 1e300", "must not exceed"]);
    let (_s2, p) = reference_with("twist_deg = 0.0 ", "twist_deg = 1e300 ", "huge-twist");
    check(trim(&p), &["surface[0].section[0].twist_deg = 1e300"]);
    let (_s3, p) = reference_with("ei_flap = 1.1066e+09", "ei_flap = 1e300", "huge-ei");
    check(trim(&p), &["structure.station[0].ei_flap = 1e300"]);
    // A strut node 5.4e-8 m from the beam node at eta = 16/31: a degenerate element.
    let (_s4, p) = reference_with("wing_eta = 0.5 ", "wing_eta = 0.516129034 ", "strut-node");
    check(
        trim(&p),
        &["structure.strut.wing_eta = 0.516129034", "degenerate"],
    );
    check(
        trim(REFERENCE)
            .into_iter()
            .chain(["--roll-rate-deg-s".to_string(), "5".to_string()])
            .collect(),
        &["--roll-rate-deg-s = 5", "only --manoeuvre roll"],
    );
    let strs = strings;
    check(
        strs(&["aero", REFERENCE, "--mach", "0.5", "--alpha-deg", "1e300"]),
        &["--alpha-deg = 1e300"],
    );
    // Negative values reach the range checks, one line each.
    check(
        strs(&["aero", REFERENCE, "--mach", "-0.1", "--alpha-deg", "2"]),
        &["--mach = -0.1", "subsonic"],
    );
    check(
        strs(&[
            "effectiveness",
            REFERENCE,
            "--flight-point",
            "8",
            "--chord-fraction",
            "-0.2",
        ]),
        &["--chord-fraction = -0.2"],
    );
    check(
        strs(&[
            "trim",
            REFERENCE,
            "--flight-point",
            "-1",
            "--manoeuvre",
            "M0",
        ]),
        &["--flight-point = -1", "counted from 1"],
    );
    // clap's own errors are one line too.
    check(
        strs(&["trim", REFERENCE, "--flight-pont", "8", "--manoeuvre", "M0"]),
        &["command line", "--flight-pont", "--flight-point"],
    );
    check(
        strs(&["trim", REFERENCE, "--manoeuvre", "M0"]),
        &["required", "--flight-point"],
    );
    // The flag that is wrong is the one named.
    let net = paper_net(&scratch, "i,l,value", |_, _| "0.1".into());
    let field = |extra: &[&str]| {
        let mut args = strs(&[
            "field",
            REFERENCE,
            "--region",
            PAPER_REGION,
            "--control-points",
        ]);
        args.push(net.clone());
        args.extend(strs(extra));
        args
    };
    check(
        field(&["--chordwise-points", "1"]),
        &["--chordwise-points = 1", "--degree-u + 1 = 3"],
    );
    check(field(&["--degree-u", "0"]), &["--degree-u = 0"]);
    // The output folder is checked before the envelope is computed (one line, no progress).
    let missing = scratch.0.join("no-such-folder").join("envelope.csv");
    check(
        strs(&["loads", REFERENCE, "--out", missing.to_str().unwrap()]),
        &["--out", "does not exist"],
    );
    // More movables than strips.
    let result = scratch.0.join("result.json");
    pull_up(
        REFERENCE,
        "y1=0,y2=0.25,c_mov=0.2,dy_cp=3",
        &constant_net(&scratch, 4, 0.1),
        &["--out", result.to_str().unwrap()],
    );
    check(
        strs(&["discretise", result.to_str().unwrap(), "--movables", "19"]),
        &["--movables = 19", "18 strips"],
    );
}

#[test]
fn a_trim_result_finds_its_model_after_the_folder_moves() {
    let scratch = Scratch::new("relative");
    let case = scratch.0.join("case");
    std::fs::create_dir_all(&case).unwrap();
    let model = case.join("model.toml");
    std::fs::copy(REFERENCE, &model).unwrap();
    let net = constant_net(&scratch, 11, 0.1);
    let result = case.join("result.json");
    pull_up(
        model.to_str().unwrap(),
        PAPER_REGION,
        &net,
        &["--out", result.to_str().unwrap()],
    );
    let recorded: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&result).unwrap()).unwrap();
    assert_eq!(recorded["movable"]["model"], "model.toml");
    let moved = scratch.0.join("elsewhere").join("deeper");
    std::fs::create_dir_all(moved.parent().unwrap()).unwrap();
    std::fs::rename(&case, &moved).unwrap();
    let moved_result = moved.join("result.json");
    let d = json(&[
        "discretise",
        moved_result.to_str().unwrap(),
        "--movables",
        "2",
        "--json",
    ]);
    assert_eq!(d["discrete"].as_array().unwrap().len(), 2);
    std::fs::remove_file(moved.join("model.toml")).unwrap();
    assert_input_error(
        &[
            "discretise",
            moved_result.to_str().unwrap(),
            "--movables",
            "2",
        ],
        &[
            "result.json",
            "movable.model = model.toml",
            "no such model file",
        ],
    );
}

/// Completion scripts name every subcommand and the sweep's flags; the bash one parses.
#[test]
fn completions_cover_every_command() {
    let commands = [
        "mesh",
        "aero",
        "field",
        "discretise",
        "trim",
        "loads",
        "divergence",
        "effectiveness",
        "optimise",
        "sweep",
        "export",
        "merge",
        "bench",
        "completions",
        "check",
        "schema",
    ];
    for shell in ["bash", "zsh", "fish"] {
        let run = common::downwash(&["completions", shell]);
        assert!(
            run.status.success(),
            "{shell}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let script = String::from_utf8(run.stdout).unwrap();
        for name in commands.iter().chain(&["resume", "shard", "backend"]) {
            assert!(script.contains(name), "{shell}: no {name}");
        }
        if shell == "bash" {
            let dir =
                std::env::temp_dir().join(format!("downwash-completions-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let path = dir.join("downwash.bash");
            std::fs::write(&path, &script).unwrap();
            let check = std::process::Command::new("bash")
                .arg("-n")
                .arg(&path)
                .output()
                .unwrap();
            assert!(
                check.status.success(),
                "bash -n: {}",
                String::from_utf8_lossy(&check.stderr)
            );
        }
    }
    common::assert_input_error(&["completions", "tcsh"], &["tcsh", "zsh"]);
}

/// `downwash check` reads each kind of file with the commands' loaders and reports what a run
/// would do: the model's panel count as `downwash mesh` writes it, a grid sweep's candidates
/// counted by hand, and a file of no known kind or a bad spec refused with exit code 2.
#[test]
fn check_reports_what_a_run_would_do() {
    let run = downwash(&["check", REFERENCE]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = String::from_utf8(run.stdout).unwrap();
    let mesh = json(&["mesh", REFERENCE]);
    let panels = mesh["panels"].as_array().unwrap().len();
    assert!(
        text.contains(&format!("lattice: {panels} panels on the half model")),
        "{text}"
    );
    assert!(text.contains("flight points: 9"), "{text}");
    let scratch = Scratch::new("check");
    // 2 x 2 x 2 grid, of which y1 = 0.6 > y2 = 0.5 is not a region: 6 regions x 3 weightings x
    // 2 flight points = 36 candidates.
    let spec = scratch.file(
        "sweep.toml",
        &format!(
            "aircraft = \"{REFERENCE}\"\nflight_points = [6, 8]\n[regions]\ny1 = [0.0, 0.6]\n\
             y2 = [0.5, 1.0]\nc_mov = [0.2, 0.3]\ndy_cp = 3.0\n[mla]\nload_factor = 2.5\n\
             weights = [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]\n"
        ),
    );
    let run = downwash(&["check", &spec]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = String::from_utf8(run.stdout).unwrap();
    for needle in [
        "regions: 6 (2 combinations left out",
        "candidates: 36 screened",
        "flight points: 6, 8",
    ] {
        assert!(text.contains(needle), "no {needle:?} in {text}");
    }
    let unknown = scratch.file("other.toml", "colour = \"blue\"\n");
    assert_input_error(
        &["check", &unknown],
        &[&unknown, "cannot tell what this file is"],
    );
    let bad = scratch.file(
        "bad.toml",
        &std::fs::read_to_string(&spec)
            .unwrap()
            .replace("load_factor = 2.5", "load_factor = -3.0"),
    );
    assert_input_error(&["check", &bad], &[&bad, "mla.load_factor"]);
}

/// `downwash modes --json` on the reference aircraft: ascending frequencies, one entry per
/// mode with every starboard beam node, the clamped root at rest; and its bad input.
#[test]
fn modes_json_lists_ascending_frequencies_with_their_shapes() {
    let model = REFERENCE;
    let value = common::json(&["modes", model, "--clamped", "--count", "6", "--json"]);
    let frequencies: Vec<f64> = value["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_f64().unwrap())
        .collect();
    assert_eq!(frequencies.len(), 6);
    assert!(frequencies[0] > 0.0 && frequencies.windows(2).all(|w| w[0] <= w[1]));
    let modes = value["modes"].as_array().unwrap();
    for (mode, f) in modes.iter().zip(&frequencies) {
        assert_eq!(mode["frequency_hz"].as_f64().unwrap(), *f);
        let nodes = mode["nodes"].as_array().unwrap();
        assert_eq!(nodes[0]["eta"].as_f64().unwrap(), 0.0);
        let root = nodes[0]["translation"].as_array().unwrap();
        assert!(root.iter().all(|v| v.as_f64() == Some(0.0)), "{root:?}");
        assert_eq!(nodes.last().unwrap()["eta"].as_f64().unwrap(), 1.0);
    }
    // The free aircraft: two rigid modes at zero frequency, each with the fuselage's plunge and
    // pitch, then the elastic ones.
    let free = common::json(&["modes", model, "--count", "4", "--json"]);
    let frequencies = free["frequencies_hz"].as_array().unwrap();
    assert!(frequencies[0].as_f64().unwrap() < 1e-4 && frequencies[1].as_f64().unwrap() < 1e-4);
    assert!(frequencies[2].as_f64().unwrap() > 0.1);
    assert_eq!(free["modes"][0]["rigid"].as_array().unwrap().len(), 2);
    common::assert_input_error(
        &["modes", model, "--clamped", "--count", "-1"],
        &["--count = -1"],
    );
}

/// `aero --reduced-frequency` on the reference aircraft's half lattice with `w = N_z` from
/// `mesh --json`: at k = 0 its CL is the steady analysis's CL_alpha (per rad, a separate code
/// path: the real VLM solve of `aero --alpha-deg`), with no imaginary part; at k = 0.5 the
/// same keys hold complex values and one dcp per panel.
#[test]
fn aero_with_a_reduced_frequency_solves_the_doublet_lattice_method() {
    let scratch = common::Scratch::new("aero-dlm");
    let model = format!("{}/sweeps/aircraft/uharw.toml", env!("CARGO_MANIFEST_DIR"));
    let mesh = common::json(&["mesh", &model]);
    let panels = mesh["panels"].as_array().unwrap();
    let mut csv = String::from("panel,re,im\n");
    for (i, p) in panels.iter().enumerate() {
        csv += &format!("{i},{},0\n", p["normal"][2].as_f64().unwrap());
    }
    let w = scratch.0.join("w.csv");
    std::fs::write(&w, csv).unwrap();
    let w = w.to_str().unwrap();
    let steady = common::json(&[
        "aero",
        &model,
        "--mach",
        "0.5",
        "--alpha-deg",
        "1",
        "--json",
    ]);
    let cl_alpha = steady["CL_alpha"].as_f64().unwrap();
    let at = |k: &str| {
        common::json(&[
            "aero",
            &model,
            "--mach",
            "0.5",
            "--reduced-frequency",
            k,
            "--downwash",
            w,
            "--json",
        ])
    };
    let zero = at("0");
    let cl = zero["CL"]["re"].as_f64().unwrap();
    assert!(
        (cl - cl_alpha).abs() <= 1e-9 * cl_alpha,
        "{cl} against {cl_alpha}"
    );
    assert!(zero["CL"]["im"].as_f64().unwrap().abs() <= 1e-12 * cl_alpha);
    let half = at("0.5");
    assert_eq!(half["dcp"].as_array().unwrap().len(), panels.len());
    assert_eq!(half["n_panels"].as_u64().unwrap() as usize, panels.len());
    assert!(half["CL"]["im"].as_f64().unwrap().abs() > 1e-3 * cl_alpha);
    for key in [
        "mach",
        "reduced_frequency",
        "omega_over_u_per_m",
        "Cm",
        "symmetry",
    ] {
        assert!(half.get(key).is_some(), "missing {key}");
    }
}

/// `gust --json --out` on the reference aircraft at 12.8 kPa, one gradient: the keys of the
/// issue, the down gust's increment the up gust's negated (linearity, so their peaks straddle
/// the 1 g state equally), the 1 g state that `trim --manoeuvre M0` reports, U_ds as
/// CS-25.341(a) gives it, the up gust critical, and the files and figures of `--out`.
#[test]
fn gust_json_holds_the_histories_peaks_and_the_critical_gust() {
    let scratch = common::Scratch::new("gust");
    let out = scratch.0.join("gust");
    let out = out.to_str().unwrap();
    let value = common::json(&[
        "gust",
        REFERENCE,
        "--flight-point",
        "8",
        "--gradient-m",
        "50",
        "--json",
        "--out",
        out,
    ]);
    assert_eq!(value["flight_point"].as_u64(), Some(8));
    assert_eq!(value["mach"].as_f64(), Some(0.78));
    let (speed, rho) = (
        value["velocity_m_s"].as_f64().unwrap(),
        value["density_kg_m3"].as_f64().unwrap(),
    );
    common::assert_close(
        0.5 * rho * speed * speed,
        12800.0,
        1e-12,
        "q from rho and V",
    );
    let gusts = value["gusts"].as_array().unwrap();
    assert_eq!(gusts.len(), 2);
    let (up, down) = (&gusts[0], &gusts[1]);
    assert_eq!(
        (up["sign"].as_f64(), down["sign"].as_f64()),
        (Some(1.0), Some(-1.0))
    );
    assert_eq!(up["gradient_m"].as_f64(), Some(50.0));
    // CS-25.341(a): U_ref 13.41 - 7.05 (9144 - 4572) / 13716 = 11.06 m/s EAS at 9144 m, F_g at
    // 9144 m of Z_mo 12500 m: F_gz = 1 - 12500 / 76200, F_gm = sqrt(103 / 110 tan(pi 106 / 440)),
    // F_g = F_gz + (1 - F_gz) 9144 / 12500 about F_gm's share; U_ds = U_ref F_g (50 / 107)^(1/6).
    let f_gz = 1.0 - 12500.0 / 76200.0;
    let f_gm = (103.0 / 110.0 * (std::f64::consts::PI * 106.0 / 440.0).tan()).sqrt();
    let f_g0 = 0.5 * (f_gz + f_gm);
    let f_g = f_g0 + (1.0 - f_g0) * 9144.0 / 12500.0;
    let u_ds = 11.06 * f_g * (50.0_f64 / 107.0).powf(1.0 / 6.0);
    common::assert_close(up["u_ds_eas_m_s"].as_f64().unwrap(), u_ds, 1e-3, "U_ds EAS");
    let series = |g: &serde_json::Value, key: &str| -> Vec<f64> {
        g[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let time = series(up, "time_s");
    assert_eq!(time[0], 0.0);
    assert!(time.windows(2).all(|w| w[1] > w[0]));
    for key in ["dn_z", "pitch_deg", "tip_deflection_m", "rbm_nm"] {
        assert_eq!(series(up, key).len(), time.len(), "{key}");
    }
    assert_eq!(
        up["peak_dn_z"].as_f64().unwrap(),
        -down["peak_dn_z"].as_f64().unwrap()
    );
    let trim = common::json(&[
        "trim",
        REFERENCE,
        "--flight-point",
        "8",
        "--manoeuvre",
        "M0",
        "--json",
    ]);
    let rbm_1g = trim["section_loads"][0]["mx"].as_f64().unwrap();
    common::assert_close(
        value["one_g"]["rbm_nm"].as_f64().unwrap(),
        rbm_1g,
        1e-12,
        "1 g RBM",
    );
    let (peak_up, peak_down) = (
        up["peak_rbm_nm"].as_f64().unwrap(),
        down["peak_rbm_nm"].as_f64().unwrap(),
    );
    common::assert_close(0.5 * (peak_up + peak_down), rbm_1g, 1e-9, "peaks about 1 g");
    assert!(
        peak_up > rbm_1g * 1.2,
        "an up gust of {u_ds} m/s adds under 20 %: {peak_up}"
    );
    // Before the gust arrives the wing carries its 1 g load.
    let before = (series(up, "rbm_nm")[0] - rbm_1g).abs();
    assert!(before < 1e-3 * (peak_up - rbm_1g), "{before} N m at t = 0");
    assert_eq!(value["critical"]["sign"].as_f64(), Some(1.0));
    assert_eq!(value["critical"]["peak_rbm_nm"].as_f64(), Some(peak_up));
    for name in ["peaks.csv", "gust_h50_up.csv", "gust_h50_down.csv"] {
        assert!(std::path::Path::new(out).join(name).is_file(), "{name}");
    }
    let history =
        std::fs::read_to_string(std::path::Path::new(out).join("gust_h50_up.csv")).unwrap();
    let header = history.lines().next().unwrap();
    assert!(
        header.starts_with("time_s,dn_z,pitch_deg,tip_deflection_m,dlift_n,fz_n_00,mx_nm_00"),
        "{header}"
    );
    assert_eq!(header.split(',').count(), 5 + 3 * 31);
    for figure in ["rbm_history.svg", "peak_rbm.svg"] {
        let svg = std::fs::read_to_string(std::path::Path::new(out).join(figure)).unwrap();
        common::figures::assert_trustworthy_figure(figure, &svg);
    }
}

/// `loads --gusts` holds the manoeuvre envelope (every gust case can only widen it) and names
/// the case that sets each bound. On a light variant of the reference aircraft (half its mass,
/// coarse lattice), Pratt's estimate of the gust load factor, `K_g rho U_ds V a / (2 W / S)`,
/// is about 1.6 to 1.8 at 4572 m and above: beyond the 2.5 g pull-up's 1.5 over 1 g, so gusts
/// must size the bending moment's maximum over most of the wing inboard of the strut, which the
/// manoeuvres size on the reference aircraft (measured: 16 of its 16 stations, by 2 % at the
/// root and 8 % at eta 0.23; the down gusts' rebound sets most of them).
#[test]
fn loads_with_gusts_widens_the_manoeuvre_envelope() {
    let scratch = common::Scratch::new("loads-gusts");
    let text = std::fs::read_to_string(REFERENCE)
        .unwrap()
        .replace("n_chord = 10 ", "n_chord = 4  ")
        .replace("total = 110000.0", "total = 55000.0")
        .replace("pitch_inertia = 7.9e6", "pitch_inertia = 3.95e6")
        .replace("max_landing_mass = 106000.0", "max_landing_mass = 53000.0")
        .replace(
            "max_zero_fuel_mass = 103000.0",
            "max_zero_fuel_mass = 51500.0",
        );
    let model = scratch.file("light.toml", &text);
    let read = |path: &std::path::Path| -> Vec<csv::StringRecord> {
        csv::Reader::from_path(path)
            .unwrap()
            .records()
            .map(|r| r.unwrap())
            .collect()
    };
    let manoeuvre = scratch.0.join("manoeuvre.csv");
    common::downwash_ok(&["loads", &model, "--out", manoeuvre.to_str().unwrap()]);
    let gusts = scratch.0.join("gusts.csv");
    let output =
        common::downwash_ok(&["loads", &model, "--out", gusts.to_str().unwrap(), "--gusts"]);
    let summary = String::from_utf8(output.stdout).unwrap();
    assert!(summary.contains("gusts size"), "{summary}");
    let (manoeuvre, gusts) = (read(&manoeuvre), read(&gusts));
    assert_eq!(manoeuvre.len(), gusts.len());
    for (m, g) in manoeuvre.iter().zip(&gusts) {
        for column in 2..8 {
            let (a, b): (f64, f64) = (m[column].parse().unwrap(), g[column].parse().unwrap());
            let widened = if column % 2 == 0 { b <= a } else { b >= a };
            assert!(
                widened,
                "station eta {}: column {column}: {b} against {a}",
                &m[0]
            );
            // A bound a gust did not move keeps its manoeuvre case.
            if a == b {
                assert_eq!(m[column + 6].to_string(), g[column + 6].to_string());
            } else {
                assert!(g[column + 6].starts_with('G'), "{}", &g[column + 6]);
            }
        }
    }
    // Mx max (column 5; its case in column 11) inboard of the strut at eta 0.5.
    let inboard: Vec<&csv::StringRecord> = gusts
        .iter()
        .filter(|r| r[0].parse::<f64>().unwrap() < 0.5)
        .collect();
    let sized = inboard.iter().filter(|r| r[11].starts_with('G')).count();
    assert!(
        2 * sized > inboard.len(),
        "gusts size Mx max at {sized} of {} stations",
        inboard.len()
    );
}

/// The `points` of every `<polyline>` of `svg`, as pixel pairs.
fn polylines(svg: &str) -> Vec<Vec<[f64; 2]>> {
    svg.split("<polyline")
        .skip(1)
        .map(|element| {
            let start = element.find("points=\"").unwrap() + "points=\"".len();
            let text = &element[start..start + element[start..].find('"').unwrap()];
            text.split_whitespace()
                .map(|pair| {
                    let (x, y) = pair.split_once(',').unwrap();
                    [x.parse().unwrap(), y.parse().unwrap()]
                })
                .collect()
        })
        .collect()
}

/// `downwash plot` draws each named column over the x column, its points sorted by x and an
/// empty cell left out; its axes are affine, so the pixels' ratios of differences are the
/// data's. A column that is not there, or a cell that is not a number, is an input error.
#[test]
fn plot_draws_each_column_over_x_in_order_and_names_bad_cells() {
    let scratch = Scratch::new("plot");
    let table = scratch.file(
        "study.csv",
        "vane_x_m,causal,ceiling,status\n9,97.0,99.0,optimal\n2,98.5,99.0,optimal\n14,,99.0,failed\n5,98.0,99.0,optimal\n",
    );
    let figure = scratch.0.join("study.svg");
    common::downwash_ok(&[
        "plot",
        &table,
        "--x",
        "vane_x_m",
        "--y",
        "causal=the causal controller,ceiling",
        "--title",
        "At flight point 8: the reduction [%] against the vane's position [m]",
        "--x-label",
        "x [m]",
        "--y-label",
        "reduced [%]",
        "--out",
        figure.to_str().unwrap(),
    ]);
    let svg = std::fs::read_to_string(&figure).unwrap();
    common::figures::assert_trustworthy_figure("plot", &svg);
    let texts = common::figures::texts(&svg);
    for label in ["the causal controller", "ceiling", "x [m]", "reduced [%]"] {
        assert!(texts.iter().any(|t| t == label), "{label:?} in {texts:?}");
    }
    let lines = polylines(&svg);
    assert_eq!(lines.len(), 2);
    let (causal, ceiling) = (&lines[0], &lines[1]);
    assert_eq!(causal.len(), 3, "the empty cell is left out");
    assert_eq!(ceiling.len(), 4);
    // Sorted by x: 2, 5, 9 (and 14 for the ceiling), so (x5 - x2) / (x9 - x2) = 3 / 7 in
    // pixels too; the causal line's y: (98.0 - 98.5) / (97.0 - 98.5) = 1 / 3.
    let ratio = |a: [f64; 2], b: [f64; 2], c: [f64; 2], axis: usize| {
        (b[axis] - a[axis]) / (c[axis] - a[axis])
    };
    assert!((ratio(causal[0], causal[1], causal[2], 0) - 3.0 / 7.0).abs() < 2e-3);
    assert!((ratio(causal[0], causal[1], causal[2], 1) - 1.0 / 3.0).abs() < 2e-3);
    assert!((ratio(ceiling[0], ceiling[2], ceiling[3], 0) - 7.0 / 12.0).abs() < 2e-3);
    assert!(
        ceiling.windows(2).all(|w| (w[0][1] - w[1][1]).abs() < 1e-9),
        "a constant column is a level line"
    );
    let plot = |table: &str, y: &str| {
        vec![
            "plot".to_string(),
            table.to_string(),
            "--x".into(),
            "vane_x_m".into(),
            "--y".into(),
            y.to_string(),
            "--title".into(),
            "fp 8".into(),
            "--out".into(),
            scratch.0.join("bad.svg").to_str().unwrap().to_string(),
        ]
    };
    assert_input_error_of(
        &plot(&table, "causal,gap"),
        &[
            "--y",
            "gap",
            "no such column",
            "vane_x_m, causal, ceiling, status",
        ],
    );
    assert_input_error_of(
        &plot(&table, "status"),
        &[
            "study.csv",
            "line 2 status",
            "optimal",
            "not a finite number",
        ],
    );
}

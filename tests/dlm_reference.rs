//! The doublet-lattice method (`aero::dlm`) against PanelAero's DLM (DLR, PyPI `panelaero`
//! 2025.8, `DLM.calc_Qjj` with `method = "quartic"`, Desmarais' approximation of I1 and I2)
//! on identical lattices, and against identities of the method itself.
//!
//! The PanelAero numbers are in `tests/fixtures/panelaero_dlm_*.json`, written by
//! `benches/peers/panelaero_dlm.py`'s lattice conversion from `downwash mesh --full` of
//! `tests/fixtures/dihedral_tail.toml` (a lattice no other test uses: dihedral, taper, sweep
//! and a tail above the wing, so every non-planar branch runs) and of the reference aircraft,
//! at Mach 0 and 0.78 and Nastran's k = 0.1, 0.5 and 1.0 (PanelAero's own k is omega / U =
//! 2 k / c_ref), for the downwash `w = N_z (1 + 0.3 i)`.

use downwash::aero::dlm::{Approximation, Oscillatory};
use downwash::aero::{Lattice, SteadyVlm, Symmetry};
use faer::c64;
use serde_json::Value;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The agreement asked of every panel's dcp, relative to the largest |dcp| of the case.
const AGREE: f64 = 1e-6;

fn aircraft(path: &str) -> downwash::model::Aircraft {
    downwash::model::Aircraft::from_file(std::path::Path::new(&format!("{ROOT}/{path}"))).unwrap()
}

fn downwash_of(lattice: &Lattice) -> Vec<c64> {
    lattice
        .panels
        .iter()
        .map(|p| c64::new(p.normal.z, 0.3 * p.normal.z))
        .collect()
}

/// Every case of `fixture` on the full lattice of `model`: the worst relative difference.
fn against_panelaero(model: &str, fixture: &str) {
    let aircraft = aircraft(model);
    let lattice = Lattice::new(&aircraft, true).unwrap();
    let text = std::fs::read_to_string(format!("{ROOT}/tests/fixtures/{fixture}")).unwrap();
    let reference: Value = serde_json::from_str(&text).unwrap();
    let c_ref = reference["c_ref"].as_f64().unwrap();
    assert_eq!(c_ref, aircraft.reference.chord);
    let w = downwash_of(&lattice);
    let cases = reference["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 6);
    for case in cases {
        let (mach, k) = (case["mach"].as_f64().unwrap(), case["k"].as_f64().unwrap());
        let a = Oscillatory::assemble(
            &lattice,
            mach,
            2.0 * k / c_ref,
            Symmetry::Symmetric,
            Approximation::Desmarais,
        )
        .unwrap();
        let dcp = a.dcp(&w);
        let panels = case["panels"].as_array().unwrap();
        let values = case["dcp"].as_array().unwrap();
        let theirs: Vec<(usize, c64)> = panels
            .iter()
            .zip(values)
            .map(|(i, v)| {
                (
                    i.as_u64().unwrap() as usize,
                    c64::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap()),
                )
            })
            .collect();
        let scale = theirs.iter().map(|(_, v)| v.norm()).fold(0.0, f64::max);
        let worst = theirs
            .iter()
            .map(|(i, v)| (dcp[*i] - v).norm() / scale)
            .fold(0.0, f64::max);
        eprintln!("{model}: Mach {mach}, k {k}: dcp within {worst:.1e} of PanelAero");
        assert!(
            worst <= AGREE,
            "{model}: Mach {mach}, k {k}: dcp {worst:.1e} (relative) from PanelAero"
        );
    }
}

#[test]
fn dcp_equals_panelaero_on_a_lattice_with_dihedral_and_a_tail() {
    against_panelaero(
        "tests/fixtures/dihedral_tail.toml",
        "panelaero_dlm_dihedral_tail.json",
    );
}

/// On the reference aircraft's 1840-panel full lattice (every 7th panel is stored).
#[test]
fn dcp_equals_panelaero_on_the_reference_aircraft() {
    against_panelaero("sweeps/aircraft/uharw.toml", "panelaero_dlm_reference.json");
}

/// At k = 0 the DLM is the steady VLM, to round-off.
#[test]
fn at_zero_frequency_the_dlm_is_the_steady_vlm() {
    let aircraft = aircraft("tests/fixtures/dihedral_tail.toml");
    let lattice = Lattice::new(&aircraft, false).unwrap();
    for mach in [0.0, 0.78] {
        let a = Oscillatory::assemble(
            &lattice,
            mach,
            0.0,
            Symmetry::Symmetric,
            Approximation::Desmarais,
        )
        .unwrap();
        let w: Vec<f64> = lattice.panels.iter().map(|p| p.normal.z).collect();
        let steady = SteadyVlm::new(&lattice, mach, Symmetry::Symmetric)
            .unwrap()
            .dcp(&w);
        let complex: Vec<c64> = w.iter().map(|v| c64::new(*v, 0.0)).collect();
        let dcp = a.dcp(&complex);
        let scale = steady.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for (d, s) in dcp.iter().zip(&steady) {
            assert!((d.re - s).abs() <= 1e-12 * scale && d.im.abs() <= 1e-12 * scale);
        }
    }
}

/// A pass over many frequencies (the gust tables' way, `assemble_many`: the kernel's
/// frequency-independent part shared) gives each frequency's matrix as assembling it alone
/// does, k = 0 (the steady matrix) among them, in the order asked.
#[test]
fn many_frequencies_in_one_pass_are_each_frequency_alone() {
    let aircraft = aircraft("tests/fixtures/dihedral_tail.toml");
    let lattice = Lattice::new(&aircraft, false).unwrap();
    let frequencies: Vec<f64> = [0.5, 0.0, 0.05, 1.5]
        .iter()
        .map(|k| 2.0 * k / aircraft.reference.chord)
        .collect();
    let fit = Approximation::Desmarais;
    let many =
        Oscillatory::assemble_many(&lattice, 0.78, &frequencies, Symmetry::Symmetric, fit).unwrap();
    assert_eq!(many.len(), frequencies.len());
    for (a, &frequency) in many.iter().zip(&frequencies) {
        assert_eq!(a.frequency, frequency);
        let alone =
            Oscillatory::assemble(&lattice, 0.78, frequency, Symmetry::Symmetric, fit).unwrap();
        let n = lattice.len();
        let scale = (0..n)
            .flat_map(|r| (0..n).map(move |c| (r, c)))
            .map(|(r, c)| alone.matrix[(r, c)].norm())
            .fold(0.0, f64::max);
        for r in 0..n {
            for c in 0..n {
                let difference = (a.matrix[(r, c)] - alone.matrix[(r, c)]).norm();
                assert!(
                    difference <= 1e-14 * scale,
                    "omega/U {frequency}: entry ({r}, {c}) differs by {difference:e}"
                );
            }
        }
    }
}

/// The half model with its mirror images equals the explicit full model, for a symmetric and
/// an antisymmetric downwash (the starboard panels' dcp; the port ones mirror them).
#[test]
fn the_half_model_with_images_equals_the_full_model() {
    let aircraft = aircraft("tests/fixtures/dihedral_tail.toml");
    let (half, full) = (
        Lattice::new(&aircraft, false).unwrap(),
        Lattice::new(&aircraft, true).unwrap(),
    );
    let frequency = 2.0 * 0.5 / aircraft.reference.chord;
    for (symmetry, parity) in [(Symmetry::Symmetric, 1.0), (Symmetry::Antisymmetric, -1.0)] {
        let a_half =
            Oscillatory::assemble(&half, 0.6, frequency, symmetry, Approximation::Desmarais)
                .unwrap();
        let a_full = Oscillatory::assemble(
            &full,
            0.6,
            frequency,
            Symmetry::Symmetric,
            Approximation::Desmarais,
        )
        .unwrap();
        let w_half = downwash_of(&half);
        // The full lattice's panels: starboard as the half model's, port mirrored; each port
        // panel gets its starboard twin's downwash times the parity.
        let w_full: Vec<c64> = full
            .panels
            .iter()
            .map(|p| {
                let twin = half
                    .panels
                    .iter()
                    .position(|h| {
                        (h.j.x - p.j.x).abs() < 1e-12
                            && (h.j.y - p.j.y.abs()).abs() < 1e-12
                            && (h.j.z - p.j.z).abs() < 1e-12
                    })
                    .expect("every full panel has a starboard twin");
                let sign = if p.j.y < 0.0 { parity } else { 1.0 };
                w_half[twin] * sign
            })
            .collect();
        let (dcp_half, dcp_full) = (a_half.dcp(&w_half), a_full.dcp(&w_full));
        let scale = dcp_half.iter().map(|v| v.norm()).fold(0.0, f64::max);
        for (p, d) in full.panels.iter().zip(&dcp_full) {
            if p.j.y > 0.0 {
                let twin = half
                    .panels
                    .iter()
                    .position(|h| (h.j - p.j).norm() < 1e-12)
                    .unwrap();
                assert!(
                    (dcp_half[twin] - d).norm() <= 1e-10 * scale,
                    "{symmetry:?}: half {} against full {d}",
                    dcp_half[twin]
                );
            }
        }
    }
}

/// A tail in the wing's plane whose receiving points lie on the extensions of the wing boxes'
/// edges (strips of 0.5 m on the wing, 1 m on the tail), where the kernel's finite part
/// diverges: refused, naming the two panels; shifted 0.1 m sideways off those edges, every dcp
/// is finite.
#[test]
fn coplanar_receivers_on_box_edges_are_refused_by_name() {
    let model = |tail_root_y: f64| {
        let text = format!(
            r#"
[reference]
area = 8.0
chord = 1.0
span = 8.0
moment_point = [0.25, 0.0, 0.0]

[[surface]]
name = "wing"
mirror = true
n_chord = 2

[[surface.section]]
leading_edge = [0.0, 0.0, 0.0]
chord = 1.0
twist_deg = 0.0
n_span = 8

[[surface.section]]
leading_edge = [0.0, 4.0, 0.0]
chord = 1.0
twist_deg = 0.0

[[surface]]
name = "htp"
mirror = true
n_chord = 2

[[surface.section]]
leading_edge = [3.0, {tail_root_y}, 0.0]
chord = 0.5
twist_deg = 0.0
n_span = 2

[[surface.section]]
leading_edge = [3.0, {tip}, 0.0]
chord = 0.5
twist_deg = 0.0
"#,
            tip = tail_root_y + 2.0
        );
        downwash::model::Aircraft::from_toml(&text, "coplanar").unwrap()
    };
    let assemble = |tail_root_y: f64| {
        let lattice = Lattice::new(&model(tail_root_y), false).unwrap();
        let a = Oscillatory::assemble(
            &lattice,
            0.5,
            1.0,
            Symmetry::Symmetric,
            Approximation::Desmarais,
        );
        (lattice, a)
    };
    let (_, on) = assemble(0.0);
    match on {
        Err(downwash::aero::AeroError::OnDoubletEdge { receiver, sender }) => {
            assert!(receiver != sender, "{receiver} {sender}")
        }
        other => panic!("expected OnDoubletEdge, got {:?}", other.map(|_| ())),
    }
    let (lattice, off) = assemble(0.1);
    let w: Vec<c64> = lattice
        .panels
        .iter()
        .map(|p| c64::new(p.normal.z, 0.0))
        .collect();
    let dcp = off.unwrap().dcp(&w);
    assert!(dcp.iter().all(|c| c.re.is_finite() && c.im.is_finite()));
}

/// Bessel functions of the first and second kind of order `n` (0 or 1) at `x > 0`, from their
/// integral representations (Watson 1944, §6.21; Abramowitz and Stegun 9.1.21-22), by the
/// composite Simpson rule: `J_n = (1/pi) int_0^pi cos(n t - x sin t) dt`,
/// `Y_n = (1/pi) int_0^pi sin(x sin t - n t) dt - (1/pi) int_0^inf (e^(n t) + (-1)^n e^(-n t))
/// e^(-x sinh t) dt`.
fn bessel(n: i32, x: f64) -> (f64, f64) {
    let simpson = |a: f64, b: f64, steps: usize, f: &dyn Fn(f64) -> f64| -> f64 {
        let h = (b - a) / steps as f64;
        (0..=steps)
            .map(|i| {
                let w = if i == 0 || i == steps {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * f(a + i as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0
    };
    let pi = std::f64::consts::PI;
    let n_f = n as f64;
    let j = simpson(0.0, pi, 4000, &|t| (n_f * t - x * t.sin()).cos()) / pi;
    let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
    let tail = simpson(0.0, 12.0, 48000, &|t| {
        ((n_f * t).exp() + sign * (-n_f * t).exp()) * (-x * t.sinh()).exp()
    });
    let y = (simpson(0.0, pi, 4000, &|t| (x * t.sin() - n_f * t).sin()) - tail) / pi;
    (j, y)
}

/// Theodorsen's function `C(k) = H1(k) / (H1(k) + i H0(k))`, `H_n = J_n - i Y_n` (Theodorsen
/// 1935, NACA Report 496), `k = omega b / U` on the half chord.
fn theodorsen(k: f64) -> c64 {
    let (j0, y0) = bessel(0, k);
    let (j1, y1) = bessel(1, k);
    let h0 = c64::new(j0, -y0);
    let h1 = c64::new(j1, -y1);
    h1 / (h1 + c64::new(0.0, 1.0) * h0)
}

/// The two-dimensional limit, against a published closed form: the mid-span strip of a
/// plunging rectangular wing of aspect ratio 200 at Mach 0 carries Theodorsen's lift
/// (NACA Report 496, 1935): per unit plunge `h / b`, `c_l = pi k^2 - 2 pi i k C(k)` (the
/// apparent mass and the circulatory lift of `alpha = -h' / U`), `e^(i omega t)`, lift and
/// plunge up. The Bessel functions are computed here from their integral representations, and
/// `C(k)` is checked first against Theodorsen's tabulated values (Bisplinghoff, Ashley and
/// Halfman 1955, Table 5-1: F + iG = 0.8319 - 0.1723i, 0.5979 - 0.1507i, 0.5394 - 0.1003i at
/// k = 0.1, 0.5, 1.0). The DLM, 12 boxes along the chord, is held to 2 % of |c_l| for the
/// finite span and the chordwise boxes (measured: 0.56 %, 0.87 % and 0.28 %).
#[test]
fn a_plunging_wing_of_very_high_aspect_ratio_carries_theodorsens_lift() {
    let text = r#"
[reference]
area = 200.0
chord = 1.0
span = 200.0
moment_point = [0.25, 0.0, 0.0]

[[surface]]
name = "wing"
mirror = true
n_chord = 12

[[surface.section]]
leading_edge = [0.0, 0.0, 0.0]
chord = 1.0
twist_deg = 0.0
n_span = 4

[[surface.section]]
leading_edge = [0.0, 2.0, 0.0]
chord = 1.0
twist_deg = 0.0
n_span = 49

[[surface.section]]
leading_edge = [0.0, 100.0, 0.0]
chord = 1.0
twist_deg = 0.0
"#;
    let aircraft = downwash::model::Aircraft::from_toml(text, "theodorsen.toml").unwrap();
    let lattice = Lattice::half(&aircraft).unwrap();
    let b = 0.5;
    for (k, table) in [
        (0.1, c64::new(0.8319, -0.1723)),
        (0.5, c64::new(0.5979, -0.1507)),
        (1.0, c64::new(0.5394, -0.1003)),
    ] {
        let c = theodorsen(k);
        assert!(
            (c - table).norm() < 2e-4,
            "C({k}) = {c} against the table's {table}"
        );
        // w / U = -i (omega / U) h N_z per unit h; omega / U = k / b.
        let frequency = k / b;
        let a = Oscillatory::assemble(
            &lattice,
            0.0,
            frequency,
            Symmetry::Symmetric,
            Approximation::Desmarais,
        )
        .unwrap();
        let w: Vec<c64> = lattice
            .panels
            .iter()
            .map(|p| c64::new(0.0, -frequency * b * p.normal.z))
            .collect();
        let dcp = a.dcp(&w);
        // The strip next to the plane of symmetry: sum dcp dx / c.
        let strip: Vec<usize> = (0..lattice.len())
            .filter(|&j| lattice.panels[j].k.y < 0.5)
            .collect();
        assert_eq!(strip.len(), 12);
        let c_l: c64 = strip
            .iter()
            .map(|&j| dcp[j] * (lattice.panels[j].area / 0.5))
            .sum();
        let expected = c64::new(std::f64::consts::PI * k * k, 0.0)
            - c64::new(0.0, 2.0 * std::f64::consts::PI * k) * c;
        let error = (c_l - expected).norm() / expected.norm();
        assert!(
            error < 2e-2,
            "k = {k}: c_l {c_l} against Theodorsen's {expected} ({error:.2e})"
        );
    }
}

//! The steady VLM against independent references: closed forms, a textbook example and
//! PanelAero's VLM (DLR, PyPI `panelaero` 2025.8) on identical lattices.

mod common;

use common::assert_close;
use downwash::aero::aic::normalwash_influence;
use downwash::aero::analysis::{alpha_downwash, lift_slope};
use downwash::aero::{Lattice, SteadyVlm, Symmetry};
use downwash::model::Aircraft;
use std::f64::consts::PI;

/// One mirrored trapezoidal wing from two sections.
#[allow(clippy::too_many_arguments)]
fn trapezoid(
    area: f64,
    root_le: [f64; 3],
    root_chord: f64,
    tip_le: [f64; 3],
    tip_chord: f64,
    n_chord: usize,
    n_span: usize,
) -> Aircraft {
    let text = format!(
        r#"
        [reference]
        area = {area}
        chord = 1.0
        span = {span}
        moment_point = [0.0, 0.0, 0.0]
        [[surface]]
        name = "wing"
        n_chord = {n_chord}
        [[surface.section]]
        leading_edge = {root_le:?}
        chord = {root_chord}
        n_span = {n_span}
        [[surface.section]]
        leading_edge = {tip_le:?}
        chord = {tip_chord}
        "#,
        span = 2.0 * tip_le[1],
    );
    Aircraft::from_toml(&text, "test").expect("valid test model")
}

fn cl_alpha(aircraft: &Aircraft, mach: f64) -> f64 {
    let lattice = Lattice::half(aircraft).unwrap();
    let vlm = SteadyVlm::new(&lattice, mach, Symmetry::Symmetric).unwrap();
    lift_slope(aircraft, &lattice, &vlm)
}

#[test]
fn rectangular_wing_matches_panelaero() {
    // Chord 1, span 8, 8 x 32 panels per half, Mach 0. PanelAero 2025.8 VLM on this lattice
    // (`downwash mesh --full`, `benches/peers/panelaero_vlm.py`): 4.629965602087069 per rad.
    let wing = trapezoid(8.0, [0.0, 0.0, 0.0], 1.0, [0.0, 4.0, 0.0], 1.0, 8, 32);
    assert_close(cl_alpha(&wing, 0.0), 4.629965602087069, 1e-8, "CL_alpha");
}

fn swept_tapered() -> Aircraft {
    // Semi-span 31 m, root chord 3 m, tip chord 1 m, quarter-chord sweep 26.2 deg, 10 x 60 per half.
    let tip_x = 31.0 * 26.2_f64.to_radians().tan() + 0.25 * (3.0 - 1.0);
    trapezoid(124.0, [0.0, 0.0, 0.0], 3.0, [tip_x, 31.0, 0.0], 1.0, 10, 60)
}

#[test]
fn swept_tapered_wing_matches_panelaero_incompressible() {
    // PanelAero 2025.8 VLM on this lattice: 5.3094309371471144 per rad.
    assert_close(
        cl_alpha(&swept_tapered(), 0.0),
        5.3094309371471144,
        1e-8,
        "CL_alpha at M 0",
    );
}

#[test]
fn swept_tapered_wing_matches_panelaero_at_mach_078() {
    // PanelAero 2025.8 VLM on this lattice (Prandtl-Glauert, Göthert's rule): 7.285512108514223.
    assert_close(
        cl_alpha(&swept_tapered(), 0.78),
        7.285512108514223,
        1e-8,
        "CL_alpha at M 0.78",
    );
}

#[test]
fn bertin_cummings_example_7_2() {
    // Bertin & Cummings, Aerodynamics for Engineers, Example 7.2: aspect ratio 5, 45 deg sweep,
    // taper 1, four horseshoes on the half span, one chordwise: CL = 0.0601 alpha (alpha in deg).
    // The book gives three digits, so the tolerance is their last one (5e-5 / 0.0601 < 1e-3).
    let wing = trapezoid(5.0, [0.0, 0.0, 0.0], 1.0, [2.5, 2.5, 0.0], 1.0, 1, 4);
    let per_degree = cl_alpha(&wing, 0.0) * PI / 180.0;
    assert_close(per_degree, 0.0601, 1e-3, "CL_alpha per degree");
}

/// An elliptic planform of span `b = 10` and aspect ratio 10 with a straight quarter-chord line,
/// its sections at cosine-spaced stations (denser at the tip), one strip between each pair.
fn elliptic_wing(n_strips: usize, n_chord: usize) -> Aircraft {
    let (semi_span, root_chord) = (5.0, 4.0 / PI);
    let mut text = String::from(
        "[reference]\narea = 10.0\nchord = 1.0\nspan = 10.0\nmoment_point = [0.0, 0.0, 0.0]\n\
         [[surface]]\nname = \"wing\"\n",
    );
    text += &format!("n_chord = {n_chord}\n");
    for m in 0..=n_strips {
        let y = semi_span * (0.5 * PI * m as f64 / n_strips as f64).sin();
        // The tip chord is zero on the ellipse; a sliver keeps the model valid (chord > 0) and
        // changes the area by less than 1e-5.
        let chord = (root_chord * (1.0 - (y / semi_span).powi(2)).max(0.0).sqrt()).max(1e-4);
        let le_x = 0.25 * (root_chord - chord);
        text +=
            &format!("[[surface.section]]\nleading_edge = [{le_x}, {y}, 0.0]\nchord = {chord}\n");
        if m < n_strips {
            text += "n_span = 1\n";
        }
    }
    Aircraft::from_toml(&text, "elliptic").unwrap()
}

#[test]
fn elliptic_wing_matches_helmbold() {
    let mut wing = elliptic_wing(60, 10);
    let area = 2.0 * wing.surfaces[0].projected_area();
    wing.reference.area = area;
    let aspect_ratio = 100.0 / area;
    // Helmbold's equation for elliptic wings: CL_alpha = 2 pi A / (2 + sqrt(A^2 + 4)) = 5.15.
    // It is an approximate lifting-surface theory, about 1.6 % above converged vortex lattices
    // (PanelAero shows the same), hence the wide tolerance; PanelAero is the exact check.
    let helmbold = 2.0 * PI * aspect_ratio / (2.0 + (aspect_ratio * aspect_ratio + 4.0).sqrt());
    let value = cl_alpha(&wing, 0.0);
    assert_close(value, helmbold, 3e-2, "CL_alpha against Helmbold");
    // PanelAero 2025.8 on this lattice (`downwash mesh --full`): 5.0711655491868415 as shipped,
    // whose absolute cut-off (|r1 x r2| < 1e-5 drops a segment) removes real influence on the
    // tip's sub-millimetre panels; with `benches/peers/panelaero_vlm.py --cutoff 1e-12` it gives
    // 5.071088975224827. The cut-off here is relative to each horseshoe, so it needs no change.
    assert_close(value, 5.071088975224827, 1e-8, "CL_alpha against PanelAero");
}

/// Half model with images against the explicit full model, for `w` given as a function of the
/// panel's collocation point and normal; `parity` is +1 for symmetric and -1 for antisymmetric.
fn assert_half_equals_full(
    aircraft: &Aircraft,
    mach: f64,
    symmetry: Symmetry,
    w: impl Fn(&downwash::aero::Panel) -> f64,
) {
    let half = Lattice::half(aircraft).unwrap();
    let full = Lattice::full(aircraft);
    let n = half.len();
    assert_eq!(full.len(), 2 * n);
    let dcp_half = SteadyVlm::new(&half, mach, symmetry)
        .unwrap()
        .dcp(&half.panels.iter().map(&w).collect::<Vec<_>>());
    let dcp_full = SteadyVlm::new(&full, mach, symmetry)
        .unwrap()
        .dcp(&full.panels.iter().map(&w).collect::<Vec<_>>());
    let parity = if symmetry == Symmetry::Symmetric {
        1.0
    } else {
        -1.0
    };
    let scale = dcp_half.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(scale > 0.0);
    for i in 0..n {
        let right = (dcp_full[i] - dcp_half[i]).abs() / scale;
        let left = (dcp_full[n + i] - parity * dcp_half[i]).abs() / scale;
        assert!(
            right <= 1e-10 && left <= 1e-10,
            "panel {i}: half {} full {} / {} (relative {right:.1e}, {left:.1e})",
            dcp_half[i],
            dcp_full[i],
            dcp_full[n + i]
        );
    }
}

/// Roll-rate normalwash `N . (0, z, -y)`: antisymmetric about y = 0, dihedral included.
fn roll_downwash(p: &downwash::aero::Panel) -> f64 {
    p.normal.y * p.j.z - p.normal.z * p.j.y
}

fn dihedral_wing() -> Aircraft {
    let (s, d) = (4.0, 10.0_f64.to_radians());
    trapezoid(
        8.0,
        [0.0, 0.0, 0.0],
        1.2,
        [1.0, s * d.cos(), s * d.sin()],
        0.6,
        6,
        20,
    )
}

#[test]
fn half_model_equals_full_model_with_dihedral() {
    let wing = dihedral_wing();
    assert_half_equals_full(&wing, 0.5, Symmetry::Symmetric, |p| p.normal.z);
    assert_half_equals_full(&wing, 0.5, Symmetry::Antisymmetric, roll_downwash);
}

#[test]
fn half_model_equals_full_model_on_the_reference_aircraft() {
    let aircraft = downwash::model::reference_aircraft().unwrap();
    assert_half_equals_full(&aircraft, 0.78, Symmetry::Symmetric, |p| p.normal.z);
    assert_half_equals_full(&aircraft, 0.78, Symmetry::Antisymmetric, roll_downwash);
}

#[test]
fn coplanar_tail_on_the_wing_wake_keeps_every_self_influence() {
    // The tail lies in the wing's plane and its collocation points sit exactly on the wing's
    // trailing legs (wing strip edges every 0.5 m, tail strip mid-points at 0.5, 1.5, ...).
    let text = r#"
        [reference]
        area = 10.0
        chord = 1.0
        span = 5.0
        moment_point = [0.0, 0.0, 0.0]
        [[surface]]
        name = "wing"
        n_chord = 2
        [[surface.section]]
        leading_edge = [0.0, 0.0, 0.0]
        chord = 1.0
        n_span = 10
        [[surface.section]]
        leading_edge = [0.0, 5.0, 0.0]
        chord = 1.0
        [[surface]]
        name = "tail"
        n_chord = 2
        [[surface.section]]
        leading_edge = [4.0, 0.0, 0.0]
        chord = 0.8
        n_span = 2
        [[surface.section]]
        leading_edge = [4.0, 2.0, 0.0]
        chord = 0.8
    "#;
    let aircraft = Aircraft::from_toml(text, "coplanar").unwrap();
    let lattice = Lattice::full(&aircraft);
    let n = lattice.len();
    let d = normalwash_influence(&lattice, 0.0, Symmetry::Symmetric).unwrap();
    assert!(d.iter().all(|v| v.is_finite()));
    // Closed form of a rectangular panel's own horseshoe at its collocation point, half a chord
    // behind the middle of the bound vortex (Katz & Plotkin §10.4 with unit circulation).
    for (i, p) in lattice.panels.iter().enumerate() {
        let (h, dist) = (0.5 * (p.vortex[1] - p.vortex[0]).norm(), 0.5 * p.chord);
        let bound = 2.0 * h / (4.0 * PI * dist * (dist * dist + h * h).sqrt());
        let legs = 2.0 * (1.0 + dist / (dist * dist + h * h).sqrt()) / (4.0 * PI * h);
        let own = -(bound + legs);
        // The diagonal holds only the panel's own horseshoe in the full model.
        assert_close(d[i * n + i], own, 1e-12, "self-influence");
    }
    let vlm = SteadyVlm::new(&lattice, 0.0, Symmetry::Symmetric).unwrap();
    let dcp = vlm.dcp(&alpha_downwash(&lattice));
    assert!(dcp.iter().all(|v| v.is_finite() && *v > 0.0));
}

#[test]
fn mach_one_is_refused() {
    let wing = trapezoid(8.0, [0.0, 0.0, 0.0], 1.0, [0.0, 4.0, 0.0], 1.0, 2, 4);
    let lattice = Lattice::half(&wing).unwrap();
    assert!(SteadyVlm::new(&lattice, 1.0, Symmetry::Symmetric).is_err());
}

#[test]
fn reference_aircraft_matches_panelaero() {
    // PanelAero 2025.8 `VLM.calc_Qjj` on the lattice of `downwash mesh --full` of the built-in
    // aircraft (wing and tail, 1840 panels), w = N_z, CL_alpha = sum(dcp A N_z) / S_ref, via
    // `benches/peers/panelaero_vlm.py`: 5.647381205 at Mach 0 and 7.642731626 at Mach 0.78.
    let aircraft = downwash::model::reference_aircraft().unwrap();
    assert_close(
        cl_alpha(&aircraft, 0.0),
        5.647381205,
        1e-8,
        "reference aircraft CL_alpha at M 0",
    );
    assert_close(
        cl_alpha(&aircraft, 0.78),
        7.642731626,
        1e-8,
        "reference aircraft CL_alpha at M 0.78",
    );
}

/// `||A||_1 ||A^-1||_1` of the assembled influence matrix, with the inverse formed densely: the
/// exact condition that the factorisation's estimate must approach.
fn exact_condition(lattice: &Lattice, mach: f64) -> f64 {
    let influence =
        downwash::aero::Influence::assemble(lattice, mach, Symmetry::Symmetric).unwrap();
    let a = influence.matrix();
    use faer::linalg::solvers::DenseSolveCore;
    let inverse = a.partial_piv_lu().inverse();
    let one_norm = |m: faer::MatRef<'_, f64>| {
        (0..m.ncols())
            .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    one_norm(a) * one_norm(inverse.as_ref())
}

#[test]
fn condition_estimate_matches_the_dense_inverse() {
    // Higham's estimate is a lower bound that is usually exact; a factor of 3 below the true
    // condition would still tell a sound lattice (about 1e2-1e3) from a singular one (1e16).
    for (name, aircraft, mach) in [
        (
            "rectangular 8 x 32",
            trapezoid(8.0, [0.0, 0.0, 0.0], 1.0, [0.0, 4.0, 0.0], 1.0, 8, 32),
            0.0,
        ),
        (
            "elliptic 10 x 60, cosine spaced",
            elliptic_wing(60, 10),
            0.0,
        ),
        ("swept tapered 10 x 60, M 0.78", swept_tapered(), 0.78),
    ] {
        let lattice = Lattice::half(&aircraft).unwrap();
        let vlm = SteadyVlm::new(&lattice, mach, Symmetry::Symmetric).unwrap();
        let exact = exact_condition(&lattice, mach);
        eprintln!(
            "{name}: condition estimate {:.6e}, exact {exact:.6e}",
            vlm.condition()
        );
        assert!(
            vlm.condition() <= exact * (1.0 + 1e-9),
            "{name}: above the exact value"
        );
        assert!(
            vlm.condition() >= exact / 3.0,
            "{name}: {} vs {exact}",
            vlm.condition()
        );
        assert!(vlm.condition() < downwash::aero::steady::MAX_CONDITION);
    }
    let aircraft = downwash::model::reference_aircraft().unwrap();
    let lattice = Lattice::half(&aircraft).unwrap();
    let vlm = SteadyVlm::new(&lattice, 0.78, Symmetry::Symmetric).unwrap();
    eprintln!(
        "reference aircraft, M 0.78: condition estimate {:.3e}",
        vlm.condition()
    );
}

#[test]
fn coincident_panels_are_refused_with_the_condition() {
    // Two surfaces on one planform, the second `gap` metres above the first: at gap 0 every
    // panel of one coincides with one of the other (pairs of equal rows and columns); at 1e-9
    // and 1e-7 m the pairs differ in the ninth and seventh digit. All three must be refused,
    // naming the condition and the coincident pair, rather than returning pressures; at 0.1 m
    // the biplane is sound.
    for gap in [0.0, 1e-9, 1e-7, 0.1] {
        let wing = |name: &str, z: f64| {
            format!(
                "[[surface]]\nname = \"{name}\"\nn_chord = 2\n\
                 [[surface.section]]\nleading_edge = [0.0, 0.0, {z}]\nchord = 1.0\nn_span = 4\n\
                 [[surface.section]]\nleading_edge = [0.0, 4.0, {z}]\nchord = 1.0\n"
            )
        };
        let text = format!(
            "[reference]\narea = 8.0\nchord = 1.0\nspan = 8.0\nmoment_point = [0.0, 0.0, 0.0]\n{}{}",
            wing("wing", 0.0),
            wing("copy", gap)
        );
        let aircraft = Aircraft::from_toml(&text, "coincident").unwrap();
        let lattice = Lattice::half(&aircraft).unwrap();
        let result = SteadyVlm::new(&lattice, 0.0, Symmetry::Symmetric);
        if gap == 0.1 {
            let condition = result.expect("a sound biplane").condition();
            eprintln!("gap {gap} m: condition {condition:.3e}");
            continue;
        }
        let error = result
            .err()
            .expect("a near-singular lattice must be refused");
        let message = error.to_string();
        eprintln!("gap {gap} m: {message}");
        assert!(
            message.contains("condition") && message.contains("coincident"),
            "{message}"
        );
        let (condition, closest) = match error {
            downwash::aero::AeroError::NearSingular { condition, closest } => (condition, closest),
            downwash::aero::AeroError::Singular { closest, .. } => (f64::INFINITY, closest),
            other => panic!("unexpected error {other}"),
        };
        assert!(
            condition > downwash::aero::steady::MAX_CONDITION,
            "{condition}"
        );
        let (_, _, distance) = closest.expect("the closest pair is named");
        assert!((distance - gap).abs() < 1e-12, "{distance}");
    }
}

//! Calibration targets, not validation: the completed reference aircraft shows what the paper
//! reports (issue 3, item 6), and its beam matches the wingbox its file states. The model's
//! stiffness and mass are estimates tuned to meet these targets, so they check the model file;
//! the code is validated against independent references in the other test files.

mod common;

use common::assert_close;
use downwash::aero::{Lattice, SteadyVlm, Symmetry};
use downwash::aeroelastic::{Coupling, FlexibleOperator, control_effectiveness};
use downwash::model::reference_aircraft;
use downwash::structure::Structure;
use downwash::trim::{Manoeuvre, TrimSetup, trim};

/// The wingbox of sweeps/aircraft/uharw.toml's comment, recomputed.
fn wingbox(eta: f64) -> [f64; 7] {
    let (e, g, rho, thickness_ratio) = (110e9, 6e9, 1580.0, 0.15);
    let piecewise = |root: f64, strut: f64, tip: f64| {
        if eta <= 0.5 {
            root + (strut - root) * eta / 0.5
        } else {
            strut + (tip - strut) * (eta - 0.5) / 0.5
        }
    };
    let c = 3.3 - 1.64 * eta;
    let (w, h) = (0.5 * c, 0.9 * thickness_ratio * c);
    let (ts, tw) = (
        piecewise(0.060, 0.050, 0.016),
        piecewise(0.016, 0.012, 0.005),
    );
    let ei_flap = e * (2.0 * w * ts * (h / 2.0).powi(2) + 2.0 * tw * h.powi(3) / 12.0);
    let ei_chord = e * (2.0 * ts * w.powi(3) / 12.0 + 2.0 * h * tw * (w / 2.0).powi(2));
    let gj = g * 4.0 * (w * h).powi(2) / (2.0 * w / ts + 2.0 * h / tw);
    let ea = e * (2.0 * w * ts + 2.0 * h * tw);
    let box_density = 1.5 * rho;
    let secondary = 14.0 * c;
    let mass = box_density * (2.0 * w * ts + 2.0 * h * tw) + secondary;
    // The box's centroid is on the elastic axis; the secondary mass spreads over the chord.
    let torsion_inertia = box_density
        * (2.0 * ts * w * (w * w / 12.0 + h * h / 4.0)
            + 2.0 * tw * h * (w * w / 4.0 + h * h / 12.0))
        + secondary * c * c * (1.0 / 12.0 + 0.1f64.powi(2));
    let cg_offset = secondary * 0.1 * c / mass;
    [ei_flap, ei_chord, gj, ea, mass, torsion_inertia, cg_offset]
}

#[test]
fn beam_stations_follow_the_stated_wingbox() {
    let aircraft = reference_aircraft().unwrap();
    for station in &aircraft.structure.as_ref().unwrap().stations {
        let expected = wingbox(station.eta);
        let actual = [
            station.ei_flap,
            station.ei_chord,
            station.gj,
            station.ea,
            station.mass_per_length,
            station.torsion_inertia_per_length,
            station.cg_offset,
        ];
        for (a, e) in actual.iter().zip(expected) {
            // The file gives five significant digits.
            assert_close(*a, e, 1e-3, &format!("station eta {}", station.eta));
        }
    }
}

#[test]
fn outboard_wing_reverses_at_12_8_kpa_while_the_strut_region_stays_effective() {
    let aircraft = reference_aircraft().unwrap();
    let index = aircraft
        .flight_points
        .iter()
        .position(|p| p.q_pa == 12800.0)
        .unwrap();
    let point = &aircraft.flight_points[index];
    let lattice = Lattice::half(&aircraft).unwrap();
    let structure = Structure::new(&aircraft, false).unwrap();
    let coupling = Coupling::new(&lattice, &structure);
    let vlm = SteadyVlm::new(&lattice, point.mach, Symmetry::Symmetric).unwrap();
    let operator = FlexibleOperator::new(vlm, &structure, &coupling, point.q_pa, true).unwrap();
    let e = control_effectiveness(&lattice, &operator, 0, 0.2);
    let strut_y = 0.5 * 31.0;
    let near_strut = (0..e.y.len())
        .min_by(|&a, &b| {
            (e.y[a] - strut_y)
                .abs()
                .total_cmp(&(e.y[b] - strut_y).abs())
        })
        .unwrap();
    let outboard_min = (0..e.y.len())
        .filter(|&i| e.y[i] > strut_y)
        .map(|i| e.epsilon[i])
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "epsilon at the strut {:.3}, outboard minimum {outboard_min:.3}",
        e.epsilon[near_strut]
    );
    assert!(
        outboard_min < 0.0,
        "no control reversal outboard of the strut: minimum epsilon {outboard_min}"
    );
    assert!(
        e.epsilon[near_strut] > 0.5,
        "effectiveness at the strut {}",
        e.epsilon[near_strut]
    );
}

#[test]
fn one_g_trim_needs_more_than_10_degrees_only_at_low_dynamic_pressure() {
    let aircraft = reference_aircraft().unwrap();
    let setup = TrimSetup::new(&aircraft, "reference", false, false).unwrap();
    for (index, point) in aircraft.flight_points.iter().enumerate() {
        let r = trim(
            &setup,
            &setup.flight_point(index).unwrap(),
            Manoeuvre::LevelFlight,
        )
        .unwrap();
        eprintln!("q {} Pa: alpha {:.2} deg", point.q_pa, r.alpha_deg);
        if point.q_pa <= 6300.0 {
            assert!(
                r.alpha_deg > 10.0,
                "q {} Pa: alpha {} deg should exceed 10 deg",
                point.q_pa,
                r.alpha_deg
            );
        }
        if point.q_pa >= 9400.0 {
            assert!(
                r.alpha_deg < 10.0,
                "q {} Pa: alpha {} deg should stay below 10 deg",
                point.q_pa,
                r.alpha_deg
            );
        }
    }
}

#[test]
fn pull_up_tip_deflection_is_5_to_15_percent_of_the_semi_span() {
    let aircraft = reference_aircraft().unwrap();
    let semi_span = 0.5 * aircraft.reference.span;
    let setup = TrimSetup::new(&aircraft, "reference", false, false).unwrap();
    for index in 0..aircraft.flight_points.len() {
        let r = trim(
            &setup,
            &setup.flight_point(index).unwrap(),
            Manoeuvre::PullUp,
        )
        .unwrap();
        let fraction = r.tip_deflection_m / semi_span;
        eprintln!(
            "flight point {}: 2.5 g tip deflection {:.2} m ({:.1} %)",
            index + 1,
            r.tip_deflection_m,
            100.0 * fraction
        );
        assert!(
            (0.05..=0.15).contains(&fraction),
            "flight point {}: {:.3}",
            index + 1,
            fraction
        );
    }
}

#[test]
fn roll_inertia_is_the_wings_beam_plus_the_rest_at_the_stated_radius() {
    let aircraft = reference_aircraft().unwrap();
    let mass = aircraft.mass.as_ref().unwrap();
    let stations = &aircraft.structure.as_ref().unwrap().stations;
    // The elastic axis at 40 % chord, from the root's and the tip's leading edges and chords.
    let semi_span: f64 = 31.0;
    let axis_sweep = ((29.663 + 0.4 * 1.66 - 14.0 - 0.4 * 3.3) / semi_span).atan();
    let mass_per_length = |eta: f64| {
        let upper = stations.iter().position(|s| s.eta >= eta).unwrap().max(1);
        let (a, b) = (&stations[upper - 1], &stations[upper]);
        a.mass_per_length
            + (b.mass_per_length - a.mass_per_length) * (eta - a.eta) / (b.eta - a.eta)
    };
    // Trapezoidal sums over one half; the mass is per length of the swept beam.
    let n = 3100;
    let (mut half_mass, mut half_inertia) = (0.0, 0.0);
    for i in 0..=n {
        let y = semi_span * i as f64 / n as f64;
        let end = if i == 0 || i == n { 0.5 } else { 1.0 };
        let dm = end * semi_span / n as f64 / axis_sweep.cos() * mass_per_length(y / semi_span);
        half_mass += dm;
        half_inertia += dm * y * y;
    }
    let rest = mass.total - 2.0 * half_mass;
    let expected = 2.0 * half_inertia + rest * 1.6f64.powi(2);
    // The file gives three significant digits.
    assert_close(mass.roll_inertia.unwrap(), expected, 5e-3, "roll_inertia");
}

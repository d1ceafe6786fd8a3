//! Trim identities on the reference aircraft: the trim equations hold to round-off, a very stiff
//! structure gives the rigid trim, and the half model with images gives the full model's trim.

mod common;

use common::assert_close;
use downwash::model::{Aircraft, STANDARD_GRAVITY, reference_aircraft};
use downwash::trim::{Manoeuvre, TrimResult, TrimSetup, trim};

fn trimmed(
    aircraft: &Aircraft,
    full: bool,
    rigid: bool,
    point: usize,
    manoeuvre: Manoeuvre,
) -> TrimResult {
    let setup = TrimSetup::new(aircraft, "test", full, rigid).unwrap();
    let point = setup.flight_point(point).unwrap();
    trim(&setup, &point, manoeuvre).unwrap()
}

#[test]
fn trim_equations_hold_to_round_off() {
    let aircraft = reference_aircraft().unwrap();
    let mass = aircraft.mass.as_ref().unwrap().total;
    let c_ref = aircraft.reference.chord;
    for manoeuvre in Manoeuvre::TABLE_5 {
        let r = trimmed(&aircraft, false, false, 7, manoeuvre);
        let weight = r.n_z * mass * STANDARD_GRAVITY;
        let scale = (mass * STANDARD_GRAVITY).max(weight.abs());
        assert!(
            r.residuals.lift_n.abs() <= 1e-9 * scale,
            "{manoeuvre}: lift residual {}",
            r.residuals.lift_n
        );
        assert!(
            r.residuals.pitch_moment_nm.abs() <= 1e-9 * scale * c_ref,
            "{manoeuvre}: pitching moment {}",
            r.residuals.pitch_moment_nm
        );
        assert!(
            r.residuals.roll_moment_nm.abs() <= 1e-9 * scale * c_ref,
            "{manoeuvre}: rolling moment"
        );
        if manoeuvre.load_factor() != 0.0 {
            assert_close(r.lift_n, weight, 1e-9, "lift = n_z m g");
        }
    }
}

/// The reference aircraft with every stiffness multiplied by `factor`.
fn stiffened(factor: f64) -> Aircraft {
    let mut aircraft = reference_aircraft().unwrap();
    let structure = aircraft.structure.as_mut().unwrap();
    for s in &mut structure.stations {
        s.ei_flap *= factor;
        s.ei_chord *= factor;
        s.gj *= factor;
        s.ea *= factor;
    }
    structure.strut.as_mut().unwrap().ea *= factor;
    aircraft
}

#[test]
fn a_very_stiff_structure_reproduces_the_rigid_trim() {
    let stiff = stiffened(1e8);
    for manoeuvre in [Manoeuvre::PullUp, Manoeuvre::RollAndPull] {
        let flexible = trimmed(&stiff, false, false, 7, manoeuvre);
        let rigid = trimmed(&stiff, false, true, 7, manoeuvre);
        assert_close(flexible.alpha_deg, rigid.alpha_deg, 1e-6, "alpha");
        assert_close(flexible.eta_deg, rigid.eta_deg, 1e-6, "elevator");
        if manoeuvre == Manoeuvre::RollAndPull {
            assert_close(
                flexible.p_deg_s,
                rigid.p_deg_s,
                1e-6,
                "roll rate at full aileron",
            );
        }
        let root = |r: &TrimResult| r.section_loads[0].mx;
        assert_close(root(&flexible), root(&rigid), 1e-6, "root bending moment");
    }
}

#[test]
fn half_model_trim_equals_full_model_trim() {
    let aircraft = reference_aircraft().unwrap();
    for manoeuvre in [Manoeuvre::PullUp, Manoeuvre::RollAndPull] {
        let half = trimmed(&aircraft, false, false, 7, manoeuvre);
        let full = trimmed(&aircraft, true, false, 7, manoeuvre);
        assert_close(half.alpha_deg, full.alpha_deg, 1e-8, "alpha");
        assert_close(half.eta_deg, full.eta_deg, 1e-8, "elevator");
        assert_close(
            half.tip_deflection_m,
            full.tip_deflection_m,
            1e-8,
            "tip deflection",
        );
        if manoeuvre == Manoeuvre::RollAndPull {
            assert_close(half.xi_deg, full.xi_deg, 1e-8, "aileron");
            assert_close(half.p_deg_s, full.p_deg_s, 1e-8, "roll rate");
        }
        assert_eq!(half.section_loads.len(), full.section_loads.len());
        let scale = half
            .section_loads
            .iter()
            .map(|l| l.mx.abs())
            .fold(0.0, f64::max);
        for (h, f) in half.section_loads.iter().zip(&full.section_loads) {
            assert_eq!((h.side, h.eta), (f.side, f.eta));
            for (a, b) in [(h.fz, f.fz), (h.mx, f.mx), (h.my, f.my)] {
                assert!(
                    (a - b).abs() <= 1e-8 * scale,
                    "{manoeuvre} {:?} eta {}: half {a} full {b}",
                    h.side,
                    h.eta
                );
            }
        }
    }
}

#[test]
fn rolling_manoeuvres_load_the_two_wings_differently() {
    let aircraft = reference_aircraft().unwrap();
    let r = trimmed(&aircraft, false, false, 7, Manoeuvre::RollAndPull);
    let n = r.section_loads.len() / 2;
    let (right, left) = (r.section_loads[0].mx, r.section_loads[n].mx);
    assert!(
        r.p_deg_s > 0.0 && r.xi_deg < 0.0,
        "starboard-down roll needs the starboard aileron up"
    );
    assert!(
        (right - left).abs() > 1e-3 * right.abs(),
        "right {right} left {left}"
    );
    // Symmetric manoeuvres load both wings alike (mirror-consistent components).
    let s = trimmed(&aircraft, false, false, 7, Manoeuvre::PullUp);
    assert_eq!(s.section_loads[0].mx, s.section_loads[n].mx);
}

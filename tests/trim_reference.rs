//! Trims of the reference aircraft checked by a second path: every trimmed state, movable
//! included, is trimmed in a fresh forward solve of the explicit full model; a very stiff
//! structure gives the rigid trim; the half model with images gives the full model's trim.

mod common;

use common::{TrimState, assert_close, assert_trimmed, forward_solve, region_coverage};
use downwash::aero::Panel;
use downwash::model::{Aircraft, reference_aircraft};
use downwash::movables::{ControlNets, Movable, Region, SplineSurface, SurfacePanels, SurfaceSpec};
use downwash::trim::{Manoeuvre, TrimResult, TrimSetup, trim, trim_with};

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
fn trimmed_states_are_trimmed_in_a_fresh_forward_solve() {
    let aircraft = reference_aircraft().unwrap();
    let setup = TrimSetup::new(&aircraft, "test", false, false).unwrap();
    for index in [0, 7] {
        let point = setup.flight_point(index).unwrap();
        let manoeuvres = Manoeuvre::TABLE_5
            .into_iter()
            .chain([Manoeuvre::SteadyRoll {
                p_rad_s: 10f64.to_radians(),
            }]);
        for manoeuvre in manoeuvres {
            let result = trim(&setup, &point, manoeuvre).unwrap();
            let state = TrimState::of(&result);
            let forward = forward_solve(&aircraft, index, &state, &|_| 0.0);
            assert_trimmed(
                &aircraft,
                &state,
                &forward,
                &format!("{manoeuvre} at flight point {}", index + 1),
            );
        }
    }
}

#[test]
fn a_trim_with_a_flaperon_is_trimmed_in_a_fresh_forward_solve() {
    // A constant net gives its value times the coverage (partition of unity), so the forward
    // solve can add the movable's downwash without the B-spline code.
    let aircraft = reference_aircraft().unwrap();
    let setup = TrimSetup::new(&aircraft, "test", false, false).unwrap();
    let (y1, y2, c_mov) = (0.3, 0.9, 0.25);
    let (flap, aileron) = (0.05, 0.03);
    let panels = SurfacePanels::new(setup.lattice(), 0);
    let region = Region {
        y1,
        y2,
        c_mov,
        dy_cp: 3.0,
    };
    let spline = SplineSurface::new(region, SurfaceSpec::default(), panels.span_m).unwrap();
    let n = spline.n_ctrl();
    let nets = ControlNets {
        flap: Some(vec![flap; n]),
        aileron: Some(vec![aileron; n]),
    };
    let movable = Movable::new(spline, panels, nets).unwrap();
    let point = setup.flight_point(7).unwrap();
    for manoeuvre in [
        Manoeuvre::LevelFlight,
        Manoeuvre::PullUp,
        Manoeuvre::RollAndPull,
    ] {
        let extra = movable.outputs(&setup, &point);
        let result = trim_with(&setup, &point, manoeuvre, Some(&extra)).unwrap();
        let state = TrimState::of(&result);
        let downwash = |p: &Panel| {
            if p.surface != 0 {
                return 0.0;
            }
            region_coverage(p, y1, y2, c_mov) * (flap + p.side.parity() * aileron)
        };
        let forward = forward_solve(&aircraft, 7, &state, &downwash);
        assert_trimmed(
            &aircraft,
            &state,
            &forward,
            &format!("{manoeuvre} with a flaperon"),
        );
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
    // The full model: the port wing's loads come from its own beam, not from the image.
    let aircraft = reference_aircraft().unwrap();
    let r = trimmed(&aircraft, true, false, 7, Manoeuvre::RollAndPull);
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
    // A symmetric manoeuvre loads the two beams alike (mirror-consistent components).
    let s = trimmed(&aircraft, true, false, 7, Manoeuvre::PullUp);
    let scale = s.section_loads[0].mx.abs();
    for (starboard, port) in s.section_loads[..n].iter().zip(&s.section_loads[n..]) {
        assert_eq!(
            (starboard.eta, port.side),
            (port.eta, downwash::geometry::Side::Left)
        );
        for (a, b) in [
            (starboard.fz, port.fz),
            (starboard.mx, port.mx),
            (starboard.my, port.my),
        ] {
            assert!(
                (a - b).abs() <= 1e-9 * scale,
                "eta {}: {a} vs {b}",
                starboard.eta
            );
        }
    }
}

//! The beam against closed forms of Euler-Bernoulli theory, the strut against the propped
//! cantilever, and the spline against the conservation of virtual work.

mod common;

use common::{Sequence, assert_close, uniform_beam_wing};
use downwash::aero::Lattice;
use downwash::aeroelastic::Coupling;
use downwash::geometry::Side;
use downwash::model::reference_aircraft;
use downwash::structure::Structure;

const STIFFNESS: [f64; 4] = [2.0e6, 9.0e6, 3.0e6, 5.0e8]; // EI_flap, EI_chord, GJ, EA

/// Static displacements of the tip under a load on one of its DOFs.
fn tip_response(span: f64, component: usize, load: f64) -> (Structure, Vec<f64>) {
    let aircraft = uniform_beam_wing(span, 12, STIFFNESS, "");
    let structure = Structure::new(&aircraft, false).unwrap();
    let beam = &structure.beams[0];
    let mut f = vec![0.0; structure.n_dof];
    f[beam.dof(beam.tip(), component).unwrap()] = load;
    let u = structure.solve_static(&f).unwrap();
    (structure, u)
}

#[test]
fn cantilever_tip_deflection_is_pl3_over_3ei() {
    let (span, p) = (7.5, 1200.0);
    let (s, u) = tip_response(span, 2, p);
    let beam = &s.beams[0];
    let deflection = u[beam.dof(beam.tip(), 2).unwrap()];
    assert_close(
        deflection,
        p * span.powi(3) / (3.0 * STIFFNESS[0]),
        1e-9,
        "flap bending",
    );
    let (s, u) = tip_response(span, 0, p);
    let beam = &s.beams[0];
    let deflection = u[beam.dof(beam.tip(), 0).unwrap()];
    assert_close(
        deflection,
        p * span.powi(3) / (3.0 * STIFFNESS[1]),
        1e-9,
        "chord bending",
    );
}

#[test]
fn cantilever_tip_twist_is_tl_over_gj() {
    let (span, t) = (7.5, 800.0);
    let (s, u) = tip_response(span, 4, t); // moment about y, the beam axis
    let beam = &s.beams[0];
    assert_close(
        u[beam.dof(beam.tip(), 4).unwrap()],
        t * span / STIFFNESS[2],
        1e-9,
        "tip twist",
    );
}

#[test]
fn cantilever_extension_is_pl_over_ea() {
    let (span, p) = (7.5, 5.0e4);
    let (s, u) = tip_response(span, 1, p);
    let beam = &s.beams[0];
    assert_close(
        u[beam.dof(beam.tip(), 1).unwrap()],
        p * span / STIFFNESS[3],
        1e-9,
        "extension",
    );
}

#[test]
fn propped_cantilever_strut_carries_five_halves_of_the_tip_load() {
    // Clamped at the root, a very stiff vertical strut under mid-span, a tip load P: the prop's
    // reaction is P (3L - a) / (2a) = 2.5 P for a = L/2 (compatibility of the two cantilever
    // deflections at a).
    let span = 10.0;
    let strut = r#"
[fuselage]
length = 10.0
width = 30.0
[structure.strut]
wing_eta = 0.5
wing_chord_fraction = 0.4
foot = [0.4, 5.0, -3.0]
ea = 1.0e15
"#;
    let aircraft = uniform_beam_wing(span, 12, STIFFNESS, strut);
    let structure = Structure::new(&aircraft, false).unwrap();
    let beam = &structure.beams[0];
    let p = 1000.0;
    let mut f = vec![0.0; structure.n_dof];
    f[beam.dof(beam.tip(), 2).unwrap()] = p;
    let u = structure.solve_static(&f).unwrap();
    let force = beam.strut_force(&u).unwrap();
    assert_close(force, 2.5 * p, 1e-6, "strut force (tension)");
}

#[test]
fn spline_conserves_virtual_work() {
    let aircraft = reference_aircraft().unwrap();
    let lattice = Lattice::half(&aircraft).unwrap();
    let structure = Structure::new(&aircraft, false).unwrap();
    let coupling = Coupling::new(&lattice, &structure);
    let mut random = Sequence::new(7);
    let u: Vec<f64> = (0..structure.n_dof).map(|_| 1e-3 * random.next()).collect();
    let dcp: Vec<f64> = lattice.panels.iter().map(|_| random.next()).collect();
    let wing = lattice
        .surface_names
        .iter()
        .position(|n| n == "wing")
        .unwrap();
    // Work of the panel forces A dcp N at the load points on the points' rigid-arm motion.
    let aero_work: f64 = lattice
        .panels
        .iter()
        .zip(&dcp)
        .filter(|(p, _)| p.surface == wing)
        .map(|(p, c)| {
            let attachment = structure.attach(p.l, Side::Right).unwrap();
            let (translation, _) = structure.point_motion(&attachment, &u);
            (p.normal * (p.area * c)).dot(translation)
        })
        .sum();
    // Work of the transferred nodal forces on the beam DOFs.
    let nodal: Vec<f64> = (0..structure.n_dof)
        .map(|d| {
            (0..lattice.len())
                .map(|j| coupling.force_to_nodes[(d, j)] * dcp[j])
                .sum()
        })
        .collect();
    let beam_work: f64 = nodal.iter().zip(&u).map(|(f, u)| f * u).sum();
    assert!(aero_work.abs() > 0.0);
    assert_close(beam_work, aero_work, 1e-12, "virtual work");
}

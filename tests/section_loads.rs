//! Section loads by free body (issue 7, item 1): the root station carries every load applied to
//! the wing, every station equals the free body of the nodal loads outboard of its cut, the
//! beam's inertia relieves the root shear by exactly `n_z g m_wing`, and with the strut the root
//! and the strut together carry the whole wing.
//!
//! The references are computed here from the lattice, the trimmed pressures and the element
//! stiffnesses, not from the section-load operator under test.

mod common;

use downwash::geometry::Vec3;
use downwash::model::{Aircraft, STANDARD_GRAVITY, reference_aircraft};
use downwash::structure::Beam;
use downwash::trim::{Manoeuvre, TrimResult, TrimSetup, trim};

const FLIGHT_POINT: usize = 7; // Table 2's Mach 0.78, q 12.8 kPa
const STATIONS: usize = 31;

/// The reference aircraft with `n_elements` beam elements, optionally without its strut, and
/// with every station's mass per length replaced by `mass_per_length`.
fn variant(n_elements: usize, strut: bool, mass_per_length: Option<f64>) -> Aircraft {
    let mut aircraft = reference_aircraft().unwrap();
    let structure = aircraft.structure.as_mut().unwrap();
    structure.n_elements = n_elements;
    if !strut {
        structure.strut = None;
    }
    if let Some(m) = mass_per_length {
        for station in &mut structure.stations {
            station.mass_per_length = m;
        }
    }
    aircraft
}

fn pull_up(aircraft: &Aircraft) -> (TrimSetup, TrimResult) {
    let setup = TrimSetup::new(aircraft, "test variant", false, false).unwrap();
    let point = setup.flight_point(FLIGHT_POINT).unwrap();
    let result = trim(&setup, &point, Manoeuvre::PullUp).unwrap();
    (setup, result)
}

/// The frame of a station's components: the shear, bending and torsion axes of `element`.
fn station_axes(beam: &Beam, element: usize) -> [Vec3; 3] {
    let e = beam.elements[element].axes;
    [e.e3, e.e1.cross(e.e3), e.e1]
}

fn components(axes: &[Vec3; 3], force: Vec3, moment: Vec3) -> [f64; 3] {
    [force.dot(axes[0]), moment.dot(axes[1]), moment.dot(axes[2])]
}

/// Force and moment about `point` of the starboard wing's trimmed panel forces `q A dcp N`.
fn wing_panel_forces(setup: &TrimSetup, result: &TrimResult, point: Vec3) -> (Vec3, Vec3) {
    let wing = setup
        .lattice()
        .surface_names
        .iter()
        .position(|n| n == "wing")
        .unwrap();
    let (mut force, mut moment) = (Vec3::default(), Vec3::default());
    for (panel, dcp) in setup.lattice().panels.iter().zip(&result.dcp_symmetric) {
        if panel.surface != wing {
            continue;
        }
        let f = panel.normal * (result.q_pa * panel.area * dcp);
        force = force + f;
        moment = moment + (panel.l - point).cross(f);
    }
    (force, moment)
}

fn loads(result: &TrimResult, station: usize) -> [f64; 3] {
    let l = &result.section_loads[station];
    [l.fz, l.mx, l.my]
}

fn assert_components(what: &str, value: [f64; 3], reference: [f64; 3], scale: [f64; 3]) {
    for (c, name) in ["Fz", "Mx", "My"].iter().enumerate() {
        let error = (value[c] - reference[c]).abs() / scale[c];
        eprintln!(
            "{what} {name}: {:.9e} vs {:.9e} ({error:.1e})",
            value[c], reference[c]
        );
        assert!(
            error <= 1e-9,
            "{what} {name}: {} vs {} (relative error {error:.2e})",
            value[c],
            reference[c]
        );
    }
}

#[test]
fn root_station_carries_every_panel_force_of_the_wing() {
    for n_elements in [31, 62] {
        let (setup, result) = pull_up(&variant(n_elements, false, Some(0.0)));
        let beam = &setup.structure().unwrap().beams[0];
        let axes = station_axes(beam, 0);
        let (force, moment) = wing_panel_forces(&setup, &result, beam.nodes[0]);
        let reference = components(&axes, force, moment);
        let scale = [reference[0].abs(), reference[1].abs(), reference[1].abs()];
        assert_components(
            &format!("{n_elements} elements, root"),
            loads(&result, 0),
            reference,
            scale,
        );
    }
}

/// Global nodal forces `K_e u_e` of the beam's elements (the strut's bar left out), per node.
fn element_nodal_forces(beam: &Beam, u: &[f64]) -> Vec<(Vec3, Vec3)> {
    let mut nodal = vec![(Vec3::default(), Vec3::default()); beam.nodes.len()];
    for element in &beam.elements {
        let ue: Vec<f64> = element
            .nodes
            .iter()
            .flat_map(|&n| (0..6).map(move |c| (n, c)))
            .map(|(n, c)| beam.dof(n, c).map_or(0.0, |d| u[d]))
            .collect();
        for (end, &node) in element.nodes.iter().enumerate() {
            let f = |c: usize| -> f64 {
                let row = &element.stiffness[6 * end + c];
                row.iter().zip(&ue).map(|(k, u)| k * u).sum()
            };
            let (force, moment) = &mut nodal[node];
            *force = *force + Vec3::new(f(0), f(1), f(2));
            *moment = *moment + Vec3::new(f(3), f(4), f(5));
        }
    }
    nodal
}

/// At every station but the root, the section loads equal the resultant of the element nodal
/// forces of all nodes outboard of the cut (the station's node included). With the elements in
/// equilibrium, that is the free body of the loads applied outboard, the strut's force included.
fn assert_free_body_of_outboard_nodes(aircraft: &Aircraft, what: &str) {
    let (setup, result) = pull_up(aircraft);
    let beam = &setup.structure().unwrap().beams[0];
    let nodal = element_nodal_forces(beam, &result.displacements_symmetric);
    let mut scale = [0.0_f64; 3];
    for s in 0..STATIONS {
        for (c, v) in loads(&result, s).iter().enumerate() {
            scale[c] = scale[c].max(v.abs());
        }
    }
    for s in 1..STATIONS {
        let eta = s as f64 / STATIONS as f64;
        let node = beam
            .eta
            .iter()
            .position(|e| (e - eta).abs() < 1e-12)
            .expect("stations lie on nodes when n_elements is a multiple of 31");
        let point = beam.nodes[node];
        let (mut force, mut moment) = (Vec3::default(), Vec3::default());
        for (&(f, m), at) in nodal.iter().zip(&beam.nodes).skip(node) {
            force = force + f;
            moment = moment + m + (*at - point).cross(f);
        }
        let axes = station_axes(beam, node - 1);
        assert_components(
            &format!("{what}, station {s}"),
            loads(&result, s),
            components(&axes, force, moment),
            scale,
        );
    }
}

#[test]
fn every_station_is_the_free_body_of_the_nodes_outboard_of_its_cut() {
    assert_free_body_of_outboard_nodes(&variant(31, false, Some(0.0)), "31 elements");
    assert_free_body_of_outboard_nodes(&variant(62, false, Some(0.0)), "62 elements");
    assert_free_body_of_outboard_nodes(&variant(31, true, None), "reference aircraft");
}

#[test]
fn beam_inertia_relieves_the_root_shear_by_n_z_g_m_wing() {
    let mass_per_length = 300.0;
    let (setup, result) = pull_up(&variant(31, false, Some(mass_per_length)));
    let beam = &setup.structure().unwrap().beams[0];
    // The elastic axis is straight: the beam's length is the distance from root to tip.
    let m_wing = mass_per_length * (beam.nodes[beam.tip()] - beam.nodes[0]).norm();
    let (force, _) = wing_panel_forces(&setup, &result, beam.nodes[0]);
    let expected = force.z - result.n_z * STANDARD_GRAVITY * m_wing;
    let root_fz = result.section_loads[0].fz;
    let error = (root_fz - expected).abs() / force.z.abs();
    eprintln!(
        "root Fz {root_fz:.9e}, lift - n_z g m_wing = {expected:.9e} (m_wing {m_wing:.3} kg, error {error:.1e})"
    );
    assert!(error <= 1e-9, "root Fz {root_fz} vs {expected}");
}

#[test]
fn root_and_strut_carry_the_whole_wing() {
    let aircraft = reference_aircraft().unwrap();
    let (setup, result) = pull_up(&aircraft);
    let beam = &setup.structure().unwrap().beams[0];
    let root = beam.nodes[0];
    let axes = station_axes(beam, 0);
    // Everything applied to the wing: its panel forces and the weight of its lumped masses.
    let (mut force, mut moment) = wing_panel_forces(&setup, &result, root);
    for (node, mass) in beam.nodes.iter().zip(&beam.node_mass) {
        let weight = Vec3::new(0.0, 0.0, -result.n_z * STANDARD_GRAVITY * mass);
        force = force + weight;
        moment = moment + (*node - root).cross(weight);
    }
    let applied = components(&axes, force, moment);
    // What the strut carries: its tension pulls the wing towards the foot.
    let bar = beam.strut.as_ref().unwrap();
    let tension = beam.strut_force(&result.displacements_symmetric).unwrap();
    assert!(
        tension.abs() > 0.1 * force.z.abs(),
        "the strut carries load"
    );
    let attachment = beam.nodes[bar.node] + bar.arm;
    let strut_on_wing = bar.direction * -tension;
    let strut = components(
        &axes,
        strut_on_wing,
        (attachment - root).cross(strut_on_wing),
    );
    let root_loads = loads(&result, 0);
    let carried: [f64; 3] = std::array::from_fn(|c| root_loads[c] - strut[c]);
    let scale = [applied[0].abs(), applied[1].abs(), applied[1].abs()];
    assert_components("root + strut", carried, applied, scale);
}

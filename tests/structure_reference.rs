//! The beam against closed forms of Euler-Bernoulli theory, the strut against the propped
//! cantilever, and the spline against rigid-body kinematics and a hand-lumped load case.

mod common;

use common::{assert_close, station, uniform_beam_wing};
use downwash::aero::Lattice;
use downwash::aeroelastic::Coupling;
use downwash::geometry::{Side, Vec3};
use downwash::model::Aircraft;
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

/// A swept, tapered wing from y = 0 to 20 m, written as two models: the beam's, from the root,
/// and the lattice's, from y = 2 m, so that no panel hangs on the clamped root element and the
/// whole lattice can move with the beam.
fn swept_beam_and_lattice() -> (Lattice, Structure) {
    let model = |root_y: f64, n_span: usize| {
        let (root_le, root_chord) = (0.5 * root_y, 3.0 - 0.1 * root_y);
        format!(
            r#"
[reference]
area = 40.0
chord = 2.0
span = 40.0
moment_point = [0.0, 0.0, 0.0]
[[surface]]
name = "wing"
n_chord = 5
[[surface.section]]
leading_edge = [{root_le}, {root_y}, 0.0]
chord = {root_chord}
n_span = {n_span}
[[surface.section]]
leading_edge = [10.0, 20.0, 0.0]
chord = 1.0
[structure]
elastic_axis = 0.4
n_elements = 20
{stations}
"#,
            stations = [station(0.0, STIFFNESS, 0.0), station(1.0, STIFFNESS, 0.0)].concat()
        )
    };
    let beam = Aircraft::from_toml(&model(0.0, 20), "beam").unwrap();
    let aero = Aircraft::from_toml(&model(2.0, 18), "lattice").unwrap();
    (
        Lattice::half(&aero).unwrap(),
        Structure::new(&beam, false).unwrap(),
    )
}

#[test]
fn rigid_beam_motions_move_every_aerodynamic_point_as_a_rigid_body() {
    let (lattice, structure) = swept_beam_and_lattice();
    let coupling = Coupling::new(&lattice, &structure);
    let beam = &structure.beams[0];
    let origin = Vec3::new(0.3, -0.4, 0.2);
    let motions = [
        (Vec3::new(0.01, -0.02, 0.03), Vec3::default()),
        (Vec3::default(), Vec3::new(1e-3, 0.0, 0.0)),
        (Vec3::default(), Vec3::new(0.0, 1e-3, 0.0)),
        (Vec3::default(), Vec3::new(0.0, 0.0, 1e-3)),
    ];
    for (translation, rotation) in motions {
        // Every free node moves with the rigid body: t + omega x (x - o), rotation omega.
        let mut u = vec![0.0; structure.n_dof];
        for (node, position) in beam.nodes.iter().enumerate() {
            let moved = translation + rotation.cross(*position - origin);
            for c in 0..3 {
                if let Some(d) = beam.dof(node, c) {
                    u[d] = moved.component(c);
                    u[d + 3] = rotation.component(c);
                }
            }
        }
        let scale = translation.norm() + rotation.norm() * 20.0;
        for (j, panel) in lattice.panels.iter().enumerate() {
            // The load point's motion as the coupling sees it: (T' S)' u is A N . u_l.
            let work: f64 = (0..structure.n_dof)
                .map(|d| coupling.force_to_nodes[(d, j)] * u[d])
                .sum();
            let rigid = translation + rotation.cross(panel.l - origin);
            let expected = panel.area * panel.normal.dot(rigid);
            assert!(
                (work - expected).abs() <= 1e-13 * panel.area * scale,
                "panel {j}: A N . u_l = {work} vs {expected}"
            );
            // The k point's rotation seen by the flow: w = omega . (N x x).
            let w: f64 = (0..structure.n_dof)
                .map(|d| coupling.rotation_to_downwash[(j, d)] * u[d])
                .sum();
            let expected = rotation.dot(panel.normal.cross(Vec3::new(1.0, 0.0, 0.0)));
            assert!(
                (w - expected).abs() <= 1e-15,
                "panel {j}: downwash {w} vs {expected}"
            );
            // And the rigid arm itself: the point moves as the body.
            let at = structure.attach(panel.l, Side::Right).unwrap();
            let (moved, turned) = structure.point_motion(&at, &u);
            assert!((moved - rigid).norm() <= 1e-15 * (1.0 + panel.l.norm()) + 1e-16);
            assert!((turned - rotation).norm() <= 1e-18);
        }
    }
}

#[test]
fn uniform_pressure_lumps_to_the_hand_computed_nodal_loads() {
    // Rectangular wing, chord c = 2 m, semi-span 4 m, 8 strips of 0.5 m and 4 chordwise panels;
    // beam on the 40 % chord line with 4 elements of 1 m. With dcp = 1 at q = 1 each strip
    // carries c w = 1 m^2 of force at mid-span, split 3/4 : 1/4 between the nodes around it, so
    // nodes 1..3 get c h = 2 and the tip c h / 2 = 1. The panels' load points lie at
    // c (i + 1/4) / 4, so a strip's nose-up moment about the axis is
    // -c w (c/2 - c/16 - 0.4 c) = -c^2 w (0.1 - 1/16): nodes 1..3 get -c^2 h (0.1 - 1/16) = -0.15.
    let mut aircraft = uniform_beam_wing(4.0, 4, STIFFNESS, "");
    aircraft.surfaces[0].sections[0].chord = 2.0;
    aircraft.surfaces[0].sections[1].chord = 2.0;
    aircraft.surfaces[0].sections[0].n_span = Some(8);
    let lattice = Lattice::half(&aircraft).unwrap();
    let structure = Structure::new(&aircraft, false).unwrap();
    let coupling = Coupling::new(&lattice, &structure);
    let beam = &structure.beams[0];
    let (c, h) = (2.0, 1.0);
    for node in 1..=4 {
        let share = if node == 4 { 0.5 } else { 1.0 };
        let mut expected = [0.0; 6];
        expected[2] = share * c * h;
        expected[4] = -share * c * c * h * (0.1 - 1.0 / 16.0);
        for (component, value) in expected.iter().enumerate() {
            let d = beam.dof(node, component).unwrap();
            let lumped: f64 = (0..lattice.len())
                .map(|j| coupling.force_to_nodes[(d, j)])
                .sum();
            assert!(
                (lumped - value).abs() <= 1e-12,
                "node {node}, component {component}: {lumped} vs {value}"
            );
        }
    }
}

/// The uniform straight wing of `span` with `[mass_per_length, torsion_inertia_per_length,
/// cg_offset]` at every station, on `n` elements.
fn massive_wing(span: f64, n: usize, [m, j, e]: [f64; 3]) -> Structure {
    let station = |eta: f64| {
        format!(
            "{}torsion_inertia_per_length = {j}\ncg_offset = {e}\n",
            common::station(eta, STIFFNESS, m)
        )
    };
    let aircraft = common::uniform_beam_wing_with_stations(span, n, &[station(0.0), station(1.0)]);
    Structure::new(&aircraft, false).unwrap()
}

/// The uniform cantilever's normal modes against Euler-Bernoulli's closed forms, at 31
/// elements: bending in both planes `omega_n = (beta_n L)^2 sqrt(EI / (m L^4))` with
/// `beta_n L = 1.8751, 4.6941, 7.8548`; torsion `omega_n = (2n - 1) pi / (2 L) sqrt(GJ / J)`
/// and stretching likewise with `EA / m`, n = 1, 2. Each closed-form frequency has a computed one within
/// 1e-3, and the lowest computed modes are exactly those (no spurious mode below them).
#[test]
fn uniform_cantilever_frequencies_are_euler_bernoulli_closed_forms() {
    let (span, m, j) = (20.0, 50.0, 2.0);
    let [ei_flap, ei_chord, gj, ea] = STIFFNESS;
    let structure = massive_wing(span, 31, [m, j, 0.0]);
    let modes = structure.clamped_modes(40).unwrap();
    let computed: Vec<f64> = modes.iter().map(|m| m.frequency_hz).collect();
    let hz = |omega: f64| omega / std::f64::consts::TAU;
    let mut expected = Vec::new();
    for beta_l in [1.8751_f64, 4.6941, 7.8548] {
        for ei in [ei_flap, ei_chord] {
            expected.push(hz(beta_l.powi(2) * (ei / (m * span.powi(4))).sqrt()));
        }
    }
    // Linear twist and stretch elements err by about (k l)^2 / 24 in frequency: 1e-4 and 1e-3
    // for the first two modes at 31 elements, 2.7e-3 for the third.
    for n in 1..=2 {
        let k = (2 * n - 1) as f64 * std::f64::consts::PI / (2.0 * span);
        expected.push(hz(k * (gj / j).sqrt()));
        expected.push(hz(k * (ea / m).sqrt()));
    }
    for f in &expected {
        let nearest = computed
            .iter()
            .min_by(|a, b| (*a - f).abs().total_cmp(&(*b - f).abs()))
            .unwrap();
        assert!(
            (nearest / f - 1.0).abs() <= 1e-3,
            "closed form {f:.6} Hz: nearest computed {nearest:.6} Hz"
        );
    }
    // Nothing below the lowest closed form, and the modes ascend.
    let lowest = expected.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((computed[0] / lowest - 1.0).abs() <= 1e-3, "{computed:?}");
    assert!(computed.windows(2).all(|w| w[0] <= w[1]));
    // Unit generalised mass.
    let mass = structure.mass_matrix();
    for mode in &modes[..5] {
        let phi = &mode.shape;
        let generalised: f64 = (0..phi.len())
            .map(|r| phi[r] * (0..phi.len()).map(|c| mass[(r, c)] * phi[c]).sum::<f64>())
            .sum();
        assert!((generalised - 1.0).abs() < 1e-9, "{generalised}");
    }
}

/// The consistent mass matrix holds the beam's mass: a unit translation of every free node, in
/// each direction, and a unit twist, carry the mass (torsional inertia) of all elements but the
/// root one, plus the root element's far-node self term (its root node is clamped).
#[test]
fn the_mass_matrix_holds_the_beams_mass_and_torsional_inertia() {
    let (span, m, j, n) = (20.0, 50.0, 2.0, 31);
    let structure = massive_wing(span, n, [m, j, 0.0]);
    let mass = structure.mass_matrix();
    let l = span / n as f64;
    // The wing lies along y: global x and z translations bend the beam, y stretches it and a
    // rotation about y twists it.
    for (component, density) in [(0, m), (1, m), (2, m), (4, j)] {
        let r: Vec<f64> = (0..structure.n_dof)
            .map(|k| if k % 6 == component { 1.0 } else { 0.0 })
            .collect();
        let total: f64 = (0..r.len())
            .map(|a| r[a] * (0..r.len()).map(|b| mass[(a, b)] * r[b]).sum::<f64>())
            .sum();
        // Linear shapes (stretch, twist) give m l / 3 + m l / 6 per element to the moving end
        // (l/2 of an element), Hermite bending 156/420 + 54/420 of m l (also l/2): each free
        // node carries m l except the tip's m l / 2, and the root element gives its far node's
        // self term only, m l / 3 (linear) or 156 m l / 420 (Hermite).
        let root = if component == 1 || component == 4 {
            1.0 / 3.0
        } else {
            156.0 / 420.0
        };
        let expected = density * (l * (n as f64 - 1.0) + root * l);
        assert!(
            (total / expected - 1.0).abs() < 1e-12,
            "component {component}: {total} against {expected}"
        );
    }
}

/// The centre-of-gravity offset's coupling in the mass matrix is the beam's static moment:
/// a unit plunge of every free node against a unit nose-up twist of every free node gives
/// `m e` times the mass's span, less the clamped root's share (the root element gives its far
/// node's Hermite-by-linear integral only, 7/20 of `m e l`); the twist of an aft centre of
/// gravity moves it down, so the product is negative.
#[test]
fn the_centre_of_gravity_offset_couples_plunge_and_twist_by_the_static_moment() {
    let (span, m, e, n) = (20.0, 50.0, 0.3, 31);
    let structure = massive_wing(span, n, [m, 2.0, e]);
    let mass = structure.mass_matrix();
    let unit = |component: usize| -> Vec<f64> {
        (0..structure.n_dof)
            .map(|k| if k % 6 == component { 1.0 } else { 0.0 })
            .collect()
    };
    let (plunge, twist) = (unit(2), unit(4));
    let product: f64 = (0..plunge.len())
        .map(|a| {
            plunge[a]
                * (0..twist.len())
                    .map(|b| mass[(a, b)] * twist[b])
                    .sum::<f64>()
        })
        .sum();
    let l = span / n as f64;
    // A rotation about +y (the span) by theta moves a point at x = +e (aft) by z = -e theta.
    let expected = -m * e * (l * (n as f64 - 1.0) + 7.0 / 20.0 * l);
    assert!(
        (product / expected - 1.0).abs() < 1e-12,
        "{product} against {expected}"
    );
    // The coupled mass matrix stays positive definite: the coupled modes come out, ascending.
    let modes = structure.clamped_modes(12).unwrap();
    assert_eq!(modes.len(), 12);
    assert!(
        modes
            .windows(2)
            .all(|w| w[0].frequency_hz <= w[1].frequency_hz)
    );
}

/// The free aircraft's symmetric modes against the free-free beam: with all the aircraft's
/// mass in its wings (`[mass] total` the two beams' mass, the pitch inertia their own), the
/// half model's symmetric modes are those of a uniform free-free beam of length 2L that are
/// symmetric about its middle: two rigid modes (plunge, pitch) at zero frequency; flap
/// bending `(beta 2L)^2 sqrt(EI / m (2L)^4)` with `beta 2L = 4.7300, 10.9956`; twist
/// `pi / L sqrt(GJ / J)`. (In-plane bending keeps its cantilever modes: the rigid body has
/// no fore-aft motion in these modes.)
#[test]
fn the_free_aircrafts_symmetric_modes_are_the_free_free_beams() {
    let (span, m, j, n) = (20.0, 50.0, 2.0, 31);
    let [ei_flap, _, gj, _] = STIFFNESS;
    let structure = massive_wing(span, n, [m, j, 0.0]);
    // The elastic axis is at 0.4 of the 1 m chord.
    let (total, inertia) = (2.0 * m * span, 2.0 * j * span);
    let modes = structure
        .free_modes(total, [0.4, 0.0, 0.0], inertia, 24)
        .unwrap();
    let frequencies: Vec<f64> = modes.iter().map(|m| m.frequency_hz).collect();
    assert!(
        frequencies[0] < 1e-4 && frequencies[1] < 1e-4,
        "{frequencies:?}"
    );
    // The rigid modes are rigid: one plunges, the other pitches, neither bends.
    for mode in &modes[..2] {
        let elastic = mode.elastic.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let rigid = mode.rigid[0].abs().max(mode.rigid[1].abs());
        assert!(
            elastic < 1e-6 * rigid,
            "{:?} bends by {elastic}",
            mode.rigid
        );
    }
    let hz = |omega: f64| omega / std::f64::consts::TAU;
    let length = 2.0 * span;
    let expected = [
        hz(4.730_040_7_f64.powi(2) * (ei_flap / (m * length.powi(4))).sqrt()),
        hz(10.995_607_8_f64.powi(2) * (ei_flap / (m * length.powi(4))).sqrt()),
        hz(std::f64::consts::PI / span * (gj / j).sqrt()),
    ];
    for f in expected {
        let nearest = frequencies[2..]
            .iter()
            .min_by(|a, b| (*a - f).abs().total_cmp(&(*b - f).abs()))
            .unwrap();
        assert!(
            (nearest / f - 1.0).abs() <= 1e-3,
            "closed form {f:.6} Hz: nearest {nearest:.6} Hz in {frequencies:?}"
        );
    }
    // A pitch inertia below the wings' own is refused.
    assert!(
        structure
            .free_modes(total, [0.4, 0.0, 0.0], 0.5 * inertia, 4)
            .is_err()
    );
}

/// The consistent mass matrix moved rigidly holds the wing's rigid-body mass exactly (a rigid
/// motion is linear along each element, which the shape functions reproduce): on the
/// reference aircraft's swept, tapered, strut-braced wing, and with torsional inertia and a CG offset on a
/// straight one, the plunge mass, the static moment and the pitch inertia about a point equal
/// the direct integrals over the elements' line masses at their sections' centres of gravity
/// (`int m ds`, `-int m dx ds`, `int m (dx^2 + dz^2) ds + int (J - m e^2) (e1.y)^2 ds`, with
/// `J` about the axis and `e` the CG's distance aft of it across the element), computed here
/// from the node positions alone.
#[test]
fn the_mass_matrix_holds_the_wings_rigid_body_mass_by_direct_integration() {
    let reference = downwash::model::reference_aircraft().unwrap();
    let cases = [
        (Structure::new(&reference, false).unwrap(), [22.3, 0.0, 0.0]),
        (massive_wing(20.0, 31, [50.0, 2.0, 0.1]), [-1.0, 0.0, 0.5]),
    ];
    for (structure, cg) in cases {
        let beam = &structure.beams[0];
        let (mut mass, mut moment, mut inertia) = (0.0, 0.0, 0.0);
        for e in &beam.elements {
            let (a, b) = (beam.nodes[e.nodes[0]], beam.nodes[e.nodes[1]]);
            let (m, l, offset) = (e.mass_per_length, e.length, e.cg_offset);
            // `cg_offset` is measured along x, so the section across the element has its
            // centre of gravity at `offset (x - (x . e1) e1)`: `offset cos(sweep)` aft of the
            // axis on a swept one.
            let along = [(b.x - a.x) / l, (b.y - a.y) / l, (b.z - a.z) / l];
            let aft = [
                1.0 - along[0] * along[0],
                -along[0] * along[1],
                -along[0] * along[2],
            ];
            let across = offset * aft.iter().map(|v| v * v).sum::<f64>().sqrt();
            let (dx, dz) = (offset * aft[0], offset * aft[2]);
            let (xa, xb) = (a.x - cg[0] + dx, b.x - cg[0] + dx);
            let (za, zb) = (a.z - cg[2] + dz, b.z - cg[2] + dz);
            // Integrals of a linear function and of its square along the element.
            let linear = |fa: f64, fb: f64| l * (fa + fb) / 2.0;
            let square = |fa: f64, fb: f64| l * (fa * fa + fa * fb + fb * fb) / 3.0;
            // The section's own inertia about its centre of gravity, turned by the pitch's
            // part along the element (the torsional inertia is about the axis).
            let own_inertia = e.torsion_inertia_per_length - m * across * across;
            mass += m * l;
            moment -= m * linear(xa, xb);
            inertia +=
                m * (square(xa, xb) + square(za, zb)) + own_inertia * l * along[1] * along[1];
        }
        let got = structure.wing_rigid_mass(cg);
        for (what, value, expected) in [
            ("mass", got[0][0], mass),
            ("static moment", got[0][1], moment),
            ("pitch inertia", got[1][1], inertia),
        ] {
            assert!(
                (value - expected).abs() <= 1e-10 * expected.abs().max(1.0),
                "{what}: {value} against {expected}"
            );
        }
        assert!((got[0][1] - got[1][0]).abs() <= 1e-12 * moment.abs().max(1.0));
    }
}

/// The free aircraft's two rigid modes carry the whole aircraft's mass and pitch inertia about
/// its CG, whatever the wing's own CG: their plunge and pitch amplitudes `R` (2 x 2, unit
/// generalised mass, no bending) satisfy `R R' = diag(2 / M, 2 / I)` in the half model. On the
/// reference aircraft the wing's CG is far from the aircraft's, so a body that did not balance
/// the wing's static moment would show here.
#[test]
fn the_free_aircrafts_rigid_modes_carry_its_mass_and_inertia_about_its_cg() {
    let reference = downwash::model::reference_aircraft().unwrap();
    let mass = reference.mass.clone().unwrap();
    let inertia = mass.pitch_inertia.unwrap();
    let structure = Structure::new(&reference, false).unwrap();
    assert!(
        structure.wing_rigid_mass(mass.cg)[0][1].abs() > 1e3,
        "the wing's static moment"
    );
    let modes = structure
        .free_modes(mass.total, mass.cg, inertia, 2)
        .unwrap();
    let r = [modes[0].rigid, modes[1].rigid];
    let product = |i: usize, j: usize| r[0][i] * r[0][j] + r[1][i] * r[1][j];
    let expected = [[2.0 / mass.total, 0.0], [0.0, 2.0 / inertia]];
    for i in 0..2 {
        for j in 0..2 {
            let scale = expected[i][i].max(expected[j][j]);
            assert!(
                (product(i, j) - expected[i][j]).abs() <= 1e-6 * scale,
                "R R'[{i}][{j}] = {} against {}",
                product(i, j),
                expected[i][j]
            );
        }
    }
}

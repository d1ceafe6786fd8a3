//! The flexible operator against the typical-section closed forms: a rigid, unswept wing on a
//! root torsion spring diverges at `q_D = K / (S e CL_alpha)` and its lift slope grows as
//! `1 / (1 - q / q_D)` (Bisplinghoff, Ashley & Halfman, Aeroelasticity, §8-2).

mod common;

use common::{assert_close, station};
use downwash::aero::loads::resultants;
use downwash::aero::{Lattice, SteadyVlm, Symmetry};
use downwash::aeroelastic::{Coupling, FlexibleOperator, divergence_q, pressure_per_displacement};
use downwash::geometry::Vec3;
use downwash::model::Aircraft;
use downwash::structure::Structure;
use faer::Mat;

const SPRING_GJ: f64 = 4.0e4; // N m^2 over the 0.5 m root element: K = 8e4 N m / rad
const STIFF: f64 = 1.0e14;

/// The structure spans y = 0 .. 10.5 with 21 elements of 0.5 m; only the first is compliant,
/// and only in torsion. The lattice covers y = 0.5 .. 10.5, so no panel sits on the spring.
fn typical_section() -> (Lattice, Structure) {
    let spring = [STIFF, STIFF, SPRING_GJ, STIFF];
    let stiff = [STIFF; 4];
    // The compliant element ends at eta = 1/21; the next station starts stiff just after it.
    let stations = [
        station(0.0, spring, 0.0),
        station(1.0 / 21.0, spring, 0.0),
        station(1.0 / 21.0 + 1e-15, stiff, 0.0),
        station(1.0, stiff, 0.0),
    ]
    .concat();
    let model = |root_y: f64, n_span: usize| {
        format!(
            r#"
[reference]
area = 20.0
chord = 1.0
span = 21.0
moment_point = [0.25, 0.0, 0.0]
[[surface]]
name = "wing"
n_chord = 6
[[surface.section]]
leading_edge = [0.0, {root_y}, 0.0]
chord = 1.0
n_span = {n_span}
[[surface.section]]
leading_edge = [0.0, 10.5, 0.0]
chord = 1.0
[structure]
elastic_axis = 0.45
n_elements = 21
{stations}
"#
        )
    };
    let beam_model = Aircraft::from_toml(&model(0.0, 21), "typical section (beam)").unwrap();
    let aero_model = Aircraft::from_toml(&model(0.5, 20), "typical section (lattice)").unwrap();
    (
        Lattice::half(&aero_model).unwrap(),
        Structure::new(&beam_model, false).unwrap(),
    )
}

/// Rigid lift and nose-up moment about the elastic axis per unit q and unit twist (w = 1).
fn rigid_lift_and_moment(lattice: &Lattice, vlm: &SteadyVlm) -> (f64, f64) {
    let dcp = vlm.dcp(&vec![1.0; lattice.len()]);
    let r = resultants(
        lattice,
        &dcp,
        Vec3::new(0.45, 0.0, 0.0),
        Symmetry::Symmetric,
    );
    // Both halves are in the resultants; the spring is one per half.
    (0.5 * r.force.z, 0.5 * r.moment.y)
}

#[test]
fn divergence_equals_the_typical_section_closed_form() {
    let (lattice, structure) = typical_section();
    let vlm = SteadyVlm::new(&lattice, 0.3, Symmetry::Symmetric).unwrap();
    let (_, moment) = rigid_lift_and_moment(&lattice, &vlm);
    assert!(
        moment > 0.0,
        "the aerodynamic centre lies ahead of the axis"
    );
    let spring = SPRING_GJ / 0.5;
    // q_D = K / (S e CL_alpha) with S e CL_alpha = dM/dtheta per unit q from the same VLM.
    let expected = spring / moment;
    let coupling = Coupling::new(&lattice, &structure);
    let qw = pressure_per_displacement(&vlm, &coupling);
    let q_divergence = divergence_q(&structure, (&coupling.force_to_nodes * &qw).as_ref())
        .unwrap()
        .unwrap();
    assert_close(q_divergence, expected, 1e-4, "divergence dynamic pressure");
}

#[test]
fn flexible_lift_slope_grows_as_one_over_one_minus_q_over_qd() {
    let (lattice, structure) = typical_section();
    let vlm = SteadyVlm::new(&lattice, 0.3, Symmetry::Symmetric).unwrap();
    let (lift_rigid, moment) = rigid_lift_and_moment(&lattice, &vlm);
    let q_divergence = SPRING_GJ / 0.5 / moment;
    let coupling = Coupling::new(&lattice, &structure);
    for ratio in [0.3, 0.6] {
        let vlm = SteadyVlm::new(&lattice, 0.3, Symmetry::Symmetric).unwrap();
        let operator =
            FlexibleOperator::new(vlm, &structure, &coupling, ratio * q_divergence, true).unwrap();
        let w = Mat::from_fn(lattice.len(), 1, |_, _| 1.0);
        let response = operator.respond(w.as_ref(), Mat::zeros(structure.n_dof, 1).as_ref());
        let dcp: Vec<f64> = (0..lattice.len()).map(|i| response.dcp[(i, 0)]).collect();
        let r = resultants(
            &lattice,
            &dcp,
            Vec3::new(0.45, 0.0, 0.0),
            Symmetry::Symmetric,
        );
        assert_close(
            0.5 * r.force.z / lift_rigid,
            1.0 / (1.0 - ratio),
            1e-4,
            "flexible / rigid lift slope",
        );
    }
}

#[test]
fn a_flight_point_past_divergence_is_refused() {
    let (lattice, structure) = typical_section();
    let vlm = SteadyVlm::new(&lattice, 0.3, Symmetry::Symmetric).unwrap();
    let (_, moment) = rigid_lift_and_moment(&lattice, &vlm);
    let q_divergence = SPRING_GJ / 0.5 / moment;
    let coupling = Coupling::new(&lattice, &structure);
    let result = FlexibleOperator::new(vlm, &structure, &coupling, 1.01 * q_divergence, true);
    assert!(matches!(
        result,
        Err(downwash::aeroelastic::AeroelasticError::Divergence { .. })
    ));
}

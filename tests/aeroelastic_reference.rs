//! The flexible operator against the typical-section closed forms: a rigid, unswept wing on a
//! root torsion spring diverges at `q_D = K / (S e CL_alpha)` and its lift slope grows as
//! `1 / (1 - q / q_D)` (Bisplinghoff, Ashley & Halfman, Aeroelasticity, §8-2), and a flap on it
//! loses and reverses its lift as `(1 - q / q_R) / (1 - q / q_D)` (Hodges & Pierce, §5.2).

mod common;

use common::{assert_close, station};
use downwash::aero::loads::resultants;
use downwash::aero::{Lattice, SteadyVlm, Symmetry};
use downwash::aeroelastic::{
    Coupling, FlexibleAircraft, FlexibleOperator, divergence_q, pressure_per_displacement,
};
use downwash::geometry::Vec3;
use downwash::model::{Aircraft, FlightPoint};
use downwash::structure::Structure;
use faer::Mat;

const SPRING_GJ: f64 = 4.0e4; // N m^2 over the 0.5 m root element: K = 8e4 N m / rad
/// Stiff enough that the outer wing's twist is 1e-7 of the spring's, soft enough that the
/// torsion rows (2e13 beside 8e4) lose no more than 1e-7 to cancellation in the solve.
const STIFF: f64 = 1.0e13;
const ELASTIC_AXIS: f64 = 0.45;

/// The structure spans y = 0 .. 10.5 with 21 elements of 0.5 m; only the first is compliant,
/// and only in torsion. The lattice covers y = 0.5 .. 10.5, so no panel sits on the spring.
fn typical_section(elastic_axis: f64) -> (Lattice, Structure) {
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
elastic_axis = {elastic_axis}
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
    rigid_response(lattice, vlm, &vec![1.0; lattice.len()], ELASTIC_AXIS)
}

/// Rigid lift and nose-up moment about `axis` (chord fraction of the unit chord), per half and
/// per unit q, of downwash `w`. Both halves are in the resultants; the spring is one per half.
fn rigid_response(lattice: &Lattice, vlm: &SteadyVlm, w: &[f64], axis: f64) -> (f64, f64) {
    let dcp = vlm.dcp(w);
    let r = resultants(
        lattice,
        &dcp,
        Vec3::new(axis, 0.0, 0.0),
        Symmetry::Symmetric,
    );
    (0.5 * r.force.z, 0.5 * r.moment.y)
}

#[test]
fn divergence_equals_the_typical_section_closed_form() {
    let (lattice, structure) = typical_section(ELASTIC_AXIS);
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
    assert_close(q_divergence, expected, 1e-7, "divergence dynamic pressure");
}

#[test]
fn flexible_lift_slope_grows_as_one_over_one_minus_q_over_qd() {
    let (lattice, structure) = typical_section(ELASTIC_AXIS);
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
            Vec3::new(ELASTIC_AXIS, 0.0, 0.0),
            Symmetry::Symmetric,
        );
        assert_close(
            0.5 * r.force.z / lift_rigid,
            1.0 / (1.0 - ratio),
            1e-6,
            "flexible / rigid lift slope",
        );
    }
}

#[test]
fn a_flight_point_past_divergence_is_refused() {
    let (lattice, structure) = typical_section(ELASTIC_AXIS);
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

#[test]
fn control_effectiveness_follows_the_typical_section_reversal_closed_form() {
    // A flap on the rigid wing on a root torsion spring K (Hodges & Pierce, Introduction to
    // Structural Dynamics and Aeroelasticity, §5.2): with the lift and nose-up moment about the
    // elastic axis per unit twist (L_t, M_t) and per unit flap downwash (L_f, M_f), moment balance
    // K theta = q (M_t theta + M_f) gives the lift effectiveness
    // (1 - q / q_R) / (1 - q / q_D), q_D = K / M_t, q_R = K / (M_t - L_t M_f / L_f).
    // The axis at 35 % chord puts divergence well above every strip's reversal (q_R does not
    // depend on the axis, q_D grows as it moves forward).
    let axis = 0.35;
    let (lattice, structure) = typical_section(axis);
    let mach = 0.3;
    let vlm = SteadyVlm::new(&lattice, mach, Symmetry::Symmetric).unwrap();
    let (lift_twist, moment_twist) =
        rigid_response(&lattice, &vlm, &vec![1.0; lattice.len()], axis);
    let spring = SPRING_GJ / 0.5;
    let q_divergence = spring / moment_twist;
    let chord_fraction = 0.3;
    let strips: Vec<_> = lattice.strips.iter().collect();
    let q_reversal: Vec<f64> = strips
        .iter()
        .map(|strip| {
            let w: Vec<f64> = (0..lattice.len())
                .map(|i| {
                    if strip.panels.contains(&i) {
                        lattice.panels[i].coverage([0.0, 1.0], [1.0 - chord_fraction, 1.0])
                    } else {
                        0.0
                    }
                })
                .collect();
            let (lift_flap, moment_flap) = rigid_response(&lattice, &vlm, &w, axis);
            spring / (moment_twist - lift_twist * moment_flap / lift_flap)
        })
        .collect();
    let lowest = q_reversal.iter().cloned().fold(f64::INFINITY, f64::min);
    let highest = q_reversal.iter().cloned().fold(0.0, f64::max);
    eprintln!("q_D = {q_divergence:.1} Pa, q_R from {lowest:.1} to {highest:.1} Pa");
    assert!(
        lowest > 0.0 && highest < q_divergence,
        "every strip's flap reverses before the wing diverges"
    );
    let flexible = FlexibleAircraft::from_parts(lattice.clone(), Some(structure));
    let mut signs = [false; 2];
    let mut worst: f64 = 0.0;
    for q_pa in [0.5 * lowest, 0.5 * (highest + q_divergence)] {
        let flight = FlightPoint {
            mach,
            altitude_m: 0.0,
            q_pa,
            design_speed: Default::default(),
        };
        let e = flexible.effectiveness(&flight, chord_fraction).unwrap();
        assert_eq!(e.epsilon.len(), strips.len());
        for (epsilon, q_reversal) in e.epsilon.iter().zip(&q_reversal) {
            let expected = (1.0 - q_pa / q_reversal) / (1.0 - q_pa / q_divergence);
            assert!(
                (epsilon - expected).abs() <= 1e-6,
                "q {q_pa:.1} Pa: effectiveness {epsilon} vs closed form {expected}"
            );
            signs[usize::from(*epsilon < 0.0)] = true;
            worst = worst.max((epsilon - expected).abs());
        }
        eprintln!(
            "q {q_pa:.1} Pa: effectiveness from {:.6} to {:.6}",
            e.epsilon.iter().cloned().fold(f64::INFINITY, f64::min),
            e.epsilon.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        );
    }
    eprintln!("largest difference from the closed form: {worst:.1e}");
    assert_eq!(
        signs,
        [true, true],
        "effective below q_R and reversed above"
    );
}

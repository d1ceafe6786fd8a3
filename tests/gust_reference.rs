//! The CS-25.341(a) discrete gusts against the regulation's published numbers and hand
//! computations of its formulas (the values below were worked out with a calculator from the
//! rule's text, not from `downwash`).

use downwash::gust::cs25::{
    self, DesignSpeed, DiscreteGust, GustError, alleviation_factor, design_velocity_eas,
    reference_velocity_eas,
};
use downwash::model::GustData;

/// CS-25.341(a)(5)(i): 17.07 m/s EAS at sea level, 13.41 at 4572 m, 6.36 at 18288 m, linear
/// between; (ii): half of these at V_D.
#[test]
fn the_reference_gust_velocity_is_the_published_table() {
    let cases = [
        (0.0, 17.07),
        (4_572.0, 13.41),
        (18_288.0, 6.36),
        // Midpoints of the two linear pieces.
        (2_286.0, 0.5 * (17.07 + 13.41)),
        (11_430.0, 0.5 * (13.41 + 6.36)),
        // 15000 ft is 4572 m, 30000 ft 9144 m: 13.41 - (7.05 / 13716) 4572 = 11.06 m/s.
        (9_144.0, 11.06),
    ];
    for (altitude, expected) in cases {
        let u = reference_velocity_eas(altitude, DesignSpeed::Cruise);
        assert!(
            (u - expected).abs() < 1e-9,
            "{altitude} m: {u} against {expected}"
        );
        let dive = reference_velocity_eas(altitude, DesignSpeed::Dive);
        assert!((dive - 0.5 * expected).abs() < 1e-9);
    }
}

/// CS-25.341(a)(6) by hand for MTOW 100 t, MLW 80 t, MZFW 70 t, Z_mo 12000 m:
/// F_gm = sqrt(0.7 tan(0.2 pi)) = 0.71314779, F_gz = 1 - 12000 / 76200 = 0.84251969,
/// F_g = 0.77783374 at sea level, 0.88891687 at 6000 m, 1 at and above Z_mo.
#[test]
fn the_flight_profile_alleviation_factor_by_hand() {
    let data = GustData {
        max_landing_mass: 80_000.0,
        max_zero_fuel_mass: 70_000.0,
        max_operating_altitude_m: 12_000.0,
    };
    for (altitude, expected) in [
        (0.0, 0.777_833_737_246_904_4),
        (6_000.0, 0.888_916_868_623_452_2),
        (12_000.0, 1.0),
        (15_000.0, 1.0),
    ] {
        let f = alleviation_factor(&data, 100_000.0, altitude);
        assert!(
            (f - expected).abs() < 1e-12,
            "{altitude} m: {f} against {expected}"
        );
    }
}

/// CS-25.341(a)(4): U_ds = U_ref F_g (H / 107)^(1/6); (9 / 107)^(1/6) = 0.66192653.
#[test]
fn the_design_gust_velocity_scales_with_the_sixth_root_of_the_gradient() {
    assert!((design_velocity_eas(17.07, 0.8, 107.0) - 17.07 * 0.8).abs() < 1e-12);
    let short = design_velocity_eas(17.07, 0.8, 9.0);
    assert!((short - 17.07 * 0.8 * 0.661_926_531_030_114_3).abs() < 1e-12);
}

/// CS-25.341(a)(2): the 1 - cos shape peaks at U_ds at s = H, is 0 at 0 and 2H and outside,
/// is symmetric about H, and carries U_ds H over its length (its mean is U_ds / 2).
#[test]
fn the_one_minus_cosine_shape() {
    let aircraft = downwash::model::reference_aircraft().unwrap();
    let point = &aircraft.flight_points[7];
    for gradient in [cs25::GRADIENT_MIN_M, 40.0, cs25::GRADIENT_MAX_M] {
        for sign in [1.0, -1.0] {
            let gust = DiscreteGust::at(&aircraft, point, gradient, sign).unwrap();
            let u = gust.design_tas_m_s;
            assert!((gust.velocity_at(gradient) - sign * u).abs() < 1e-12);
            for s in [-1.0, 0.0, 2.0 * gradient, 2.0 * gradient + 1.0] {
                assert!(gust.velocity_at(s).abs() < 1e-12, "s = {s}");
            }
            for s in [0.1, 0.37, 0.8] {
                let (a, b) = (
                    gust.velocity_at(s * gradient),
                    gust.velocity_at((2.0 - s) * gradient),
                );
                assert!((a - b).abs() < 1e-12);
            }
            let n = 20_000;
            let ds = gust.length_m() / n as f64;
            let area: f64 = (0..n)
                .map(|i| gust.velocity_at((i as f64 + 0.5) * ds) * ds)
                .sum();
            assert!((area - sign * u * gradient).abs() < 1e-6 * u * gradient);
        }
    }
}

/// At the reference aircraft's 12.8 kPa point (Mach 0.78, 9144 m) with its [gust] table
/// (MLW 106 t, MZFW 103 t, MTOW 110 t, Z_mo 12500 m) the longest gust is, by hand:
/// F_gm = sqrt(0.93636 tan(0.24091 pi)) = 0.94040, F_gz = 0.83596, F_g(0) = 0.88818,
/// F_g(9144) = 0.88818 + 0.11182 (9144 / 12500) = 0.96998, U_ds = 11.06 x 0.96998 = 10.728 m/s
/// EAS; in TAS through the ISA density at 9144 m, 0.45831 kg/m^3 (sqrt(1.225 / 0.45831) =
/// 1.63489): 17.539 m/s, to the 0.2 % by which Table 2's rounded q differs from ISA.
#[test]
fn the_reference_aircraft_s_longest_gust_at_12_8_kpa() {
    let aircraft = downwash::model::reference_aircraft().unwrap();
    let gust = DiscreteGust::at(&aircraft, &aircraft.flight_points[7], 107.0, 1.0).unwrap();
    assert!(
        (gust.design_eas_m_s - 10.728).abs() < 1e-3,
        "{}",
        gust.design_eas_m_s
    );
    assert!(
        (gust.design_tas_m_s - 17.539).abs() < 2e-3 * 17.539,
        "{}",
        gust.design_tas_m_s
    );
    assert_eq!(
        DiscreteGust::at(&aircraft, &aircraft.flight_points[7], 8.0, 1.0),
        Err(GustError::Gradient)
    );
}

/// CS-25.341(a)(1) and (a)(5)(ii): at V_D the reference gust velocity is half V_C's, so the
/// same flight point flown at V_D (`design_speed = "dive"` in the model) meets U_ds =
/// 10.728 / 2 = 5.364 m/s EAS in its longest gust (the hand computation above).
#[test]
fn a_flight_point_at_v_d_meets_half_the_gust() {
    let path = format!("{}/sweeps/aircraft/uharw.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap();
    let marked = text.replacen(
        "q_pa = 12800.0",
        "q_pa = 12800.0\ndesign_speed = \"dive\"",
        1,
    );
    assert_ne!(marked, text, "the model has a flight point at 12.8 kPa");
    let aircraft = downwash::model::Aircraft::from_toml(&marked, "dive.toml").unwrap();
    let dive = aircraft
        .flight_points
        .iter()
        .position(|p| p.design_speed == DesignSpeed::Dive)
        .unwrap();
    let gust = DiscreteGust::at(&aircraft, &aircraft.flight_points[dive], 107.0, 1.0).unwrap();
    assert!(
        (gust.design_eas_m_s - 10.728 / 2.0).abs() < 1e-3,
        "{}",
        gust.design_eas_m_s
    );
    let bad = text.replacen("q_pa = 12800.0", "q_pa = 12800.0\ndesign_speed = \"VD\"", 1);
    let error = downwash::model::Aircraft::from_toml(&bad, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("bad.toml") && error.contains("design_speed") && error.contains("VD"),
        "{error}"
    );
}

/// The ISA density the gusts use where a flight point's speed is 0, against the ICAO table
/// (Doc 7488): 0.7361 kg/m^3 at 5000 m, 0.3639 at 11000 m, 0.08803 at 20000 m (4 digits).
#[test]
fn the_isa_density_is_the_standard_atmosphere_table() {
    for (altitude, table) in [
        (0.0, 1.225),
        (5_000.0, 0.7361),
        (11_000.0, 0.3639),
        (20_000.0, 0.08803),
    ] {
        let rho = cs25::isa_density(altitude);
        assert!(
            (rho - table).abs() < 5e-4 * table,
            "{altitude} m: {rho} against {table}"
        );
    }
}

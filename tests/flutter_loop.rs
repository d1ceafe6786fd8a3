//! GLA's load-factor law closed around the free aircraft in the p-k equation (issue 35 §3),
//! against paths the p-k solver does not share:
//!
//! - at a closed-loop flutter point, the loop's transfer function `L(i omega)` from the gust
//!   response's transfer functions (a fresh DLM table on the gust's output rows, the frequency
//!   response solved at the crossing's frequency) satisfies the characteristic equation
//!   `1 - L = 0`;
//! - a law with zero gain leaves the structure's roots as they were and adds its lag's root,
//!   `p = -1 / tau`, exactly (the state matrix is block-triangular).
//!
//! The case: the Goland wing (`sweeps/aircraft/goland.toml`) on a fuselage free to plunge and
//! pitch, at Mach 0.3 and sea level; the movable the outboard half's aft quarter chord, its
//! downwash a plain input and its rate term a flap's (each panel's distance behind the hinge).

mod common;

use downwash::aeroelastic::FlexibleAircraft;
use downwash::flutter::{ControlLoop, FlutterAnalysis, FlutterModel, PkSettings};
use downwash::gust::controller::Law;
use downwash::gust::gaf::AeroTables;
use downwash::gust::modal::Freedom;
use downwash::gust::response::{ControlColumns, DN_Z, TransferFunctions, output_rows};
use faer::{Mat, c64};
use std::f64::consts::TAU;

const GOLAND: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/aircraft/goland.toml");
const CHORD_M: f64 = 1.8288;
const MACH: f64 = 0.3;
const DENSITY_KG_M3: f64 = 1.225;
const HINGE_M: f64 = 0.75 * CHORD_M;

struct Case {
    aircraft: downwash::model::Aircraft,
    flexible: FlexibleAircraft,
    model: FlutterModel,
    controls: ControlColumns,
    speeds_m_s: Vec<f64>,
}

fn case() -> Case {
    let text = std::fs::read_to_string(GOLAND).unwrap()
        + "\n[mass]\ntotal = 2000.0\ncg = [0.3, 0.0, 0.0]\npitch_inertia = 5000.0\n";
    let aircraft = downwash::model::Aircraft::from_toml(&text, "free_goland.toml").unwrap();
    let flexible = FlexibleAircraft::new(&aircraft, false).unwrap();
    let speeds_m_s: Vec<f64> = (0..31).map(|i| 60.0 + 7.0 * f64::from(i)).collect();
    let model = FlutterModel::for_sweep(
        &flexible,
        aircraft.mass.as_ref(),
        CHORD_M,
        MACH,
        Freedom::Flexible,
        40.0,
        &speeds_m_s,
    )
    .unwrap();
    let panels = &flexible.lattice.panels;
    let on = |j: usize| panels[j].j.x > HINGE_M && panels[j].k.y > 3.0;
    let controls = ControlColumns {
        downwash: Mat::from_fn(panels.len(), 1, |j, _| f64::from(u8::from(on(j)))),
        rate_m: Mat::from_fn(panels.len(), 1, |j, _| {
            if on(j) { panels[j].j.x - HINGE_M } else { 0.0 }
        }),
    };
    Case {
        aircraft,
        flexible,
        model,
        controls,
        speeds_m_s,
    }
}

fn analyse(case: &Case, law: Option<Law>) -> FlutterAnalysis {
    let movables = case.model.movables(&case.controls);
    let control = law
        .map(|law| ControlLoop::load_factor_law(law, &[1.0], &case.model.modal.plunge, &movables));
    case.model
        .analyse_with(
            &case.speeds_m_s,
            DENSITY_KG_M3,
            PkSettings::default(),
            control.as_ref(),
        )
        .unwrap()
}

/// The gust response's own DLM table of the case's coordinates: a fresh solve, on the gust's
/// output rows, at the flutter tables' `k`.
fn gust_tables(case: &Case) -> AeroTables {
    let modal = &case.model.modal;
    let rows = output_rows(&case.flexible, modal, &[]);
    AeroTables::compute(
        &case.flexible.lattice,
        MACH,
        CHORD_M,
        &case.model.tables.reduced_frequencies,
        &rows,
        modal,
    )
    .unwrap()
}

/// `1 - L(i omega)` at `speed_m_s`, `L = C(i omega) T(i omega)` with the law's
/// `C = -K / (1 + i omega tau)` and `T` the load factor's transfer function from the movable,
/// from the gust response (its own DLM table, on the gust's output rows).
fn return_difference(case: &Case, law: Law, speed_m_s: f64, omega: f64) -> c64 {
    let modal = &case.model.modal;
    let tables = gust_tables(case);
    let q = 0.5 * DENSITY_KG_M3 * speed_m_s * speed_m_s;
    let transfer = TransferFunctions::at_frequencies(
        &case.flexible,
        modal,
        &tables,
        [CHORD_M, speed_m_s, q],
        &case.controls,
        vec![omega],
    );
    let controller = c64::new(-law.gain, 0.0) / c64::new(1.0, omega * law.lag_s);
    c64::new(1.0, 0.0) - controller * transfer.control_at(0, DN_Z, 0)
}

/// Issue 35 §3's test: on the closed-loop flutter boundary the root is `p = i omega` and every
/// term of the state-space loop is exact, so the characteristic equation of the loop closed on
/// the gust response's own transfer functions, `1 - L(i omega) = 0`, holds there (1e-6; the
/// crossing's speed is bisected to 1e-9 and its frequency interpolated between roots that
/// close). The gain moves the flutter speed by several per cent, and `1 - L` at the open
/// loop's flutter point is far from zero, so the test sees the controller.
#[test]
fn on_the_closed_loop_flutter_boundary_the_loops_return_difference_vanishes() {
    let case = case();
    assert!(case.aircraft.mass.is_some());
    let open = analyse(&case, None)
        .flutter
        .expect("the free Goland wing flutters in the sweep");
    let law = Law {
        gain: 0.2,
        lag_s: 0.05,
    };
    let closed_analysis = analyse(&case, Some(law));
    let closed = closed_analysis
        .flutter
        .expect("the closed loop flutters in the sweep");
    assert!(closed.settled, "{closed:?}");
    let shift = closed.velocity_m_s / open.velocity_m_s - 1.0;
    common::say(&format!(
        "free Goland: open loop {:.3} m/s at {:.3} Hz, with the law {:.3} m/s at {:.3} Hz (mode {}), {:+.2} %",
        open.velocity_m_s,
        open.frequency_hz,
        closed.velocity_m_s,
        closed.frequency_hz,
        closed.mode + 1,
        100.0 * shift
    ));
    assert!(shift.abs() > 0.02, "the law moves flutter: {shift}");
    let at_crossing = return_difference(&case, law, closed.velocity_m_s, TAU * closed.frequency_hz);
    let at_open = return_difference(&case, law, open.velocity_m_s, TAU * open.frequency_hz);
    common::say(&format!(
        "|1 - L|: {:.3e} at the closed-loop crossing, {:.3e} at the open loop's",
        at_crossing.norm(),
        at_open.norm()
    ));
    assert!(at_crossing.norm() < 1e-6, "{at_crossing}");
    assert!(at_open.norm() > 0.1, "{at_open}");
}

/// A zero gain feeds nothing back: the structure's roots are the open loop's (1e-9 of `|p|`),
/// and the law's own root is its lag's, `p = -1 / tau` (1e-9), a real root with `k = 0`.
#[test]
fn a_law_with_zero_gain_leaves_the_open_loop_and_adds_its_lags_root() {
    let case = case();
    let lag_s = 0.05;
    let open = analyse(&case, None);
    let closed = analyse(&case, Some(Law { gain: 0.0, lag_s }));
    let n = open.sweep.tracks.len();
    assert_eq!(closed.sweep.tracks.len(), n + 1);
    for (m, (a, b)) in open
        .sweep
        .tracks
        .iter()
        .zip(&closed.sweep.tracks)
        .enumerate()
    {
        for (ra, rb) in a.roots.iter().zip(&b.roots) {
            let gap = (ra.p - rb.p).norm();
            assert!(
                gap <= 1e-9 * ra.p.norm().max(1.0),
                "mode {m}: {} against {}",
                ra.p,
                rb.p
            );
        }
    }
    for root in &closed.sweep.tracks[n].roots {
        assert!(
            (root.p - c64::new(-1.0 / lag_s, 0.0)).norm() < 1e-9 / lag_s,
            "{}",
            root.p
        );
        assert_eq!(root.k, 0.0);
    }
    assert_eq!(open.flutter.map(|c| c.mode), closed.flutter.map(|c| c.mode));
    let (a, b) = (open.flutter.unwrap(), closed.flutter.unwrap());
    common::assert_close(b.velocity_m_s, a.velocity_m_s, 1e-9, "the flutter speed");
}

/// The law's first instability against the gust response's own test of stability: the
/// periodic response in the frequency domain ([`downwash::gust::controller::Tuning::respond`])
/// is causal (quiet before the gust arrives) while every closed-loop root decays, and turns
/// acausal when one grows, as it runs backwards through the window. Just below the p-k's
/// lowest closed-loop instability the response is causal and just above it is not (10 %
/// either side of a flutter point, 3 % of a divergence), for a small gain, whose instability is the wing's flutter, and a larger one, whose
/// is the law's own lag turning into a growing real root (divergence of the controller's
/// track: no track of the structure would see it).
#[test]
fn the_laws_first_instability_is_where_the_gust_response_stops_being_causal() {
    use downwash::gust::controller::Tuning;
    use downwash::gust::response::LIFT_N;
    let case = case();
    let modal = &case.model.modal;
    let tables = gust_tables(&case);
    let causal_at = |law: Law, speed_m_s: f64| {
        let q = 0.5 * DENSITY_KG_M3 * speed_m_s * speed_m_s;
        let transfer = TransferFunctions::with_controls(
            &case.flexible,
            modal,
            &tables,
            CHORD_M,
            speed_m_s,
            q,
            &case.controls,
        );
        let tuning = Tuning {
            transfer: &transfer,
            shape: vec![1.0],
            budgets: vec![[-1.0, 1.0]],
            rate_per_s: 1e3,
            rbm_channel: LIFT_N,
            rbm_one_g: 0.0,
            gusts: vec![(30.0, 10.0)],
        };
        tuning.respond(law, 30.0, 10.0).causal
    };
    let neutral = PkSettings::default().neutral_g;
    // A flutter root just past its crossing grows slowly (g of order 1e-3 at 3 % past it) and
    // its backwards growth stays under the causality test's 1e-2 of the response; the law's
    // real root grows fast.
    for (gain, kind, bracket) in [(0.01, "flutter", 0.1), (0.05, "divergence", 0.03)] {
        let law = Law { gain, lag_s: 0.05 };
        let closed = analyse(&case, Some(law));
        assert_eq!(closed.sweep.undamped_at_first_speed(neutral), None);
        let (speed, found) = match (closed.flutter, closed.divergence) {
            (Some(f), Some(d)) if d.velocity_m_s < f.velocity_m_s => (d.velocity_m_s, "divergence"),
            (Some(f), _) => (f.velocity_m_s, "flutter"),
            (None, Some(d)) => (d.velocity_m_s, "divergence"),
            (None, None) => panic!("gain {gain}: no instability in the sweep"),
        };
        let (below, above) = ((1.0 - bracket) * speed, (1.0 + bracket) * speed);
        let (quiet, loud) = (causal_at(law, below), causal_at(law, above));
        common::say(&format!(
            "gain {gain}: {found} at {speed:.2} m/s; gust response causal at {below:.1} m/s {quiet}, at {above:.1} m/s {loud}"
        ));
        assert_eq!(found, kind, "gain {gain}");
        assert!(quiet, "gain {gain}: stable below");
        assert!(!loud, "gain {gain}: unstable above");
    }
}

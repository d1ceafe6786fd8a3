//! The gust response (`downwash::gust`) against references it cannot reach: a one-degree-of-
//! freedom solution built here from the DLM's lift at every frequency (no tables, no
//! interpolation, no FFT, the gust's transform by quadrature), the steady VLM's lift for a very
//! long gust, and Pratt's gust alleviation factor (NACA TN 2964, 1953).

use downwash::aero::dlm::{Approximation, Oscillatory};
use downwash::aero::{Lattice, SteadyVlm, Symmetry, analysis::lift_slope};
use downwash::aeroelastic::FlexibleAircraft;
use downwash::gust::FlightPointGusts;
use downwash::gust::gaf::DEFAULT_REDUCED_FREQUENCIES;
use downwash::gust::modal::Freedom;
use downwash::gust::response::{DN_Z, LIFT_N};
use downwash::model::{Aircraft, STANDARD_GRAVITY};
use faer::c64;
use std::f64::consts::TAU;

/// A rectangular wing of aspect ratio 10 (chord 1 m, 40 panels on the half), alone, at Mach 0.2
/// at sea level, with mass `mass_kg`.
fn wing(mass_kg: f64) -> Aircraft {
    let speed = 0.2 * 340.294_1;
    let q = 0.5 * 1.225 * speed * speed;
    let text = format!(
        r#"
[reference]
area = 10.0
chord = 1.0
span = 10.0
moment_point = [0.25, 0.0, 0.0]

[[surface]]
name = "wing"
mirror = true
n_chord = 4

[[surface.section]]
leading_edge = [0.0, 0.0, 0.0]
chord = 1.0
twist_deg = 0.0
n_span = 10

[[surface.section]]
leading_edge = [0.0, 5.0, 0.0]
chord = 1.0
twist_deg = 0.0

[mass]
total = {mass_kg}
cg = [0.25, 0.0, 0.0]

[[flight_point]]
mach = 0.2
altitude_m = 0.0
q_pa = {q}
"#
    );
    Aircraft::from_toml(&text, "wing.toml").unwrap()
}

/// The wing's steady lift slope per radian (on `S_ref`).
fn cl_alpha(aircraft: &Aircraft) -> f64 {
    let lattice = Lattice::half(aircraft).unwrap();
    let vlm = SteadyVlm::new(&lattice, 0.2, Symmetry::Symmetric).unwrap();
    lift_slope(aircraft, &lattice, &vlm)
}

fn gusts(aircraft: &Aircraft, freedom: Freedom) -> FlightPointGusts {
    let flexible = FlexibleAircraft::new(aircraft, false).unwrap();
    FlightPointGusts::new(
        &flexible,
        aircraft.mass.as_ref().unwrap(),
        aircraft.reference.chord,
        &aircraft.flight_points[0],
        freedom,
        &DEFAULT_REDUCED_FREQUENCIES,
    )
    .unwrap()
}

/// `int_0^T w(t) exp(-i omega t) dt` of the `1 - cos` gust by composite Simpson (2000 steps).
fn gust_transform(omega: f64, duration: f64, amplitude: f64) -> c64 {
    let steps = 2000;
    let h = duration / steps as f64;
    (0..=steps)
        .map(|i| {
            let t = i as f64 * h;
            let weight = if i == 0 || i == steps {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let w = 0.5 * amplitude * (1.0 - (TAU * t / duration).cos());
            c64::new((omega * t).cos(), -(omega * t).sin()) * (w * weight * h / 3.0)
        })
        .sum()
}

/// The rigid wing in plunge, solved here: at each frequency of a 40 s window up to k = 2, the
/// DLM's lift per unit plunge and per unit gust (each panel's gust delayed by its own `x / U`)
/// from a fresh `A(k)`, the one-degree-of-freedom equation `-omega^2 m / 2 h = L_h h + L_g W`,
/// and the inverse transform summed directly at the times asked for. Returns the load factor's
/// increment at `times`.
fn one_dof_load_factor(
    aircraft: &Aircraft,
    gradient_m: f64,
    amplitude: f64,
    times: &[f64],
) -> Vec<f64> {
    let lattice = Lattice::half(aircraft).unwrap();
    let point = &aircraft.flight_points[0];
    let (speed, q) = (point.speed_m_s(), point.q_pa);
    let half_mass = 0.5 * aircraft.mass.as_ref().unwrap().total;
    let chord = aircraft.reference.chord;
    let window = 40.0;
    let d_omega = TAU / window;
    let omega_max = 2.0 * speed * 2.0 / chord;
    let duration = 2.0 * gradient_m / speed;
    let x0 = lattice
        .panels
        .iter()
        .map(|p| p.k.x)
        .fold(f64::INFINITY, f64::min);
    let lift = |dcp: &[c64]| -> c64 {
        lattice
            .panels
            .iter()
            .zip(dcp)
            .map(|(p, d)| *d * (q * p.area * p.normal.z))
            .sum()
    };
    let mut spectrum = Vec::new();
    let mut n = 1;
    while n as f64 * d_omega <= omega_max {
        let omega = n as f64 * d_omega;
        let a = Oscillatory::assemble(
            &lattice,
            point.mach,
            omega / speed,
            Symmetry::Symmetric,
            Approximation::Desmarais,
        )
        .unwrap();
        let plunge: Vec<c64> = lattice
            .panels
            .iter()
            .map(|p| c64::new(0.0, -omega / speed * p.normal.z))
            .collect();
        let gust: Vec<c64> = lattice
            .panels
            .iter()
            .map(|p| {
                let phase = -omega * (p.k.x - x0) / speed;
                c64::new(phase.cos(), phase.sin()) * (p.normal.z / speed)
            })
            .collect();
        let (l_h, l_g) = (lift(&a.dcp(&plunge)), lift(&a.dcp(&gust)));
        let h = l_g * gust_transform(omega, duration, amplitude)
            / (c64::new(-omega * omega * half_mass, 0.0) - l_h);
        spectrum.push((omega, h * (-omega * omega / STANDARD_GRAVITY)));
        n += 1;
    }
    // The zero frequency carries no load factor (the wing follows a steady updraft).
    times
        .iter()
        .map(|&t| {
            2.0 / window
                * spectrum
                    .iter()
                    .map(|(w, y)| (*y * c64::new((w * t).cos(), (w * t).sin())).re)
                    .sum::<f64>()
        })
        .collect()
}

/// The rigid wing in plunge (`Freedom::Heave`) equals the one-degree-of-freedom solution above
/// to 1e-3 in peak load factor (the issue's bar), for a short and a long gust; and the response
/// is linear in the gust velocity.
#[test]
fn rigid_heave_equals_an_independent_one_degree_of_freedom_solution() {
    // Mass ratio about 30 for this wing.
    let aircraft = wing(1200.0);
    let response = gusts(&aircraft, Freedom::Heave);
    for gradient_m in [3.0, 12.5] {
        let amplitude = 10.0;
        let history = response.transfer.history(gradient_m, amplitude);
        let peak = history.extremes(DN_Z);
        let around: Vec<f64> = (-200..=200)
            .map(|i| peak.time_of_max_s + i as f64 * 2e-4)
            .collect();
        let reference = one_dof_load_factor(&aircraft, gradient_m, amplitude, &around)
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max);
        let error = (peak.max - reference).abs() / reference;
        assert!(
            error < 1e-3,
            "H = {gradient_m} m: peak dn_z {} against {reference} ({error:.2e})",
            peak.max
        );
        let doubled = response
            .transfer
            .history(gradient_m, 2.0 * amplitude)
            .extremes(DN_Z);
        assert!((doubled.max - 2.0 * peak.max).abs() < 1e-12 * peak.max.abs());
        assert!((doubled.min - 2.0 * peak.min).abs() < 1e-12 * peak.max.abs());
    }
}

/// Held in place (`Freedom::Fixed`), a gust a thousand chords long gives, at its peak, the
/// steady VLM's lift at the angle `U_ds / U` (an independent path: the steady solver, no
/// frequencies), to 0.5 %.
#[test]
fn a_very_long_gust_gives_the_steady_lift() {
    let aircraft = wing(1200.0);
    let response = gusts(&aircraft, Freedom::Fixed);
    let amplitude = 5.0;
    let history = response.transfer.history(1000.0, amplitude);
    let peak = history.extremes(LIFT_N).max;
    let point = &aircraft.flight_points[0];
    let steady =
        point.q_pa * aircraft.reference.area * cl_alpha(&aircraft) * amplitude / point.speed_m_s();
    let error = (peak - steady).abs() / steady;
    assert!(
        error < 5e-3,
        "peak lift {peak} N against the steady {steady} N ({error:.2e})"
    );
    // Nothing happens before the gust arrives (t < 0 wraps to the window's end).
    let n = history.time_s.len();
    let before = history.channels[LIFT_N][n - n / 64..]
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(before < 1e-3 * peak, "lift before the gust: {before} N");
}

/// Pratt's gust alleviation factor (NACA TN 2964, 1953; CS-25.341(a) and CS-25.335(d) carry
/// it as `K_g = 0.88 mu / (5.3 + mu)`, `mu = 2 (W / S) / (rho c a g)`): the peak load factor of
/// a rigid aircraft in plunge in a `1 - cos` gust 25 chords long (H = 12.5 c), over the
/// quasi-steady `rho U V a / (2 W / S)`. Pratt fitted the formula to factors computed with
/// two-dimensional unsteady lift (Küssner's and Wagner's functions) scaled by the wing's lift
/// slope; the band tested is 5 <= mu <= 200, which holds the transport aircraft his formula is
/// used for (the reference aircraft's mu is 72 to 260). Measured with the DLM on this wing of
/// aspect ratio 10: 0.424, 0.589, 0.728, 0.788, 0.845, 0.893, 0.919 at mu = 5, 10, 20, 30, 50,
/// 100, 200, against Pratt's 0.427, 0.575, 0.696, 0.748, 0.796, 0.836, 0.857: within 0.8 to
/// 7.2 %, and above the formula from mu = 10 on, as a finite wing's lift builds up faster than
/// the two-dimensional functions say (Zbrozek, ARC R&M 2970, 1953, shows the factor rising as
/// the aspect ratio falls). The test holds both: within 8 %, and never more than 1 % below.
#[test]
fn the_heave_response_follows_pratts_gust_alleviation_factor() {
    let a = cl_alpha(&wing(1.0));
    let mut previous = 0.0;
    for mu in [5.0, 10.0, 20.0, 30.0, 50.0, 100.0, 200.0] {
        let (rho, chord, area) = (1.225, 1.0, 10.0);
        // mu = 2 m / (rho S c a)
        let mass = mu * rho * area * chord * a / 2.0;
        let aircraft = wing(mass);
        let response = gusts(&aircraft, Freedom::Heave);
        let amplitude = 1.0;
        let peak = response
            .transfer
            .history(12.5 * chord, amplitude)
            .extremes(DN_Z)
            .max;
        let speed = aircraft.flight_points[0].speed_m_s();
        let wing_loading = mass * STANDARD_GRAVITY / area;
        let quasi_steady = rho * amplitude * speed * a / (2.0 * wing_loading);
        let k_g = peak / quasi_steady;
        let pratt = 0.88 * mu / (5.3 + mu);
        let error = (k_g - pratt) / pratt;
        let what = format!(
            "mu = {mu}: K_g {k_g:.4} against Pratt's {pratt:.4} ({:+.1} %)",
            100.0 * error
        );
        assert!(error.abs() < 0.08 && error > -0.01, "{what}");
        assert!(
            k_g > previous,
            "{what}: not above the lighter wing's {previous:.4}"
        );
        previous = k_g;
    }
}

/// Halving every interval of the reduced-frequency table (and adding points at low k) moves
/// the free wing's peak load factor by under 2e-3: the interpolation in k has converged.
#[test]
fn the_reduced_frequency_table_has_converged() {
    let aircraft = wing(1200.0);
    let flexible = FlexibleAircraft::new(&aircraft, false).unwrap();
    let mut dense: Vec<f64> = DEFAULT_REDUCED_FREQUENCIES
        .windows(2)
        .flat_map(|w| [w[0], 0.5 * (w[0] + w[1])])
        .collect();
    dense.push(*DEFAULT_REDUCED_FREQUENCIES.last().unwrap());
    let peak = |grid: &[f64]| {
        FlightPointGusts::new(
            &flexible,
            aircraft.mass.as_ref().unwrap(),
            1.0,
            &aircraft.flight_points[0],
            Freedom::Heave,
            grid,
        )
        .unwrap()
        .transfer
        .history(3.0, 10.0)
        .extremes(DN_Z)
        .max
    };
    let (default, fine) = (peak(&DEFAULT_REDUCED_FREQUENCIES), peak(&dense));
    assert!(
        (default - fine).abs() < 2e-3 * fine,
        "{default} against {fine}"
    );
}

/// The DLM tables interpolated between their reduced frequencies (`gust::gaf`'s Lagrange
/// cubics, the gust's per-panel delay applied exactly) against tables solved directly at those
/// frequencies, on the reference aircraft with its tail, 30 m behind the wing root, at flight
/// point 8 (Mach 0.78): the gust's pressure rows `P(k) g(k)` (the modes' generalised forces,
/// the lift and every station's section loads) and the motion's `P(k) slope` and `P(k)
/// heave`, at the middle of every interval of the default grid. The error is measured against
/// each output row's largest value over the mid-points (and over the coordinates for `Q_hh`).
///
/// Measured: the wing's section loads 3.7e-3 (gust), 3.5e-3 (slope) and 1.1e-2 (heave), held
/// to 2e-2. The modal forces and the lift, which hold the tail's pressures, 0.18, 0.27 and
/// 0.11, held to 0.35: the tail sits in the wing's wake, and the wake's delay from each wing
/// panel to the tail, `exp(-i omega (x_tail - x_j) / U)`, is inside the tables and turns by
/// several radians between grid points above k = 0.2, which no interpolation of the tables
/// follows. With the tail removed every row is within 1.1e-2. (`gust::gaf`'s docs say what
/// this costs the responses.)
#[test]
fn interpolated_tables_equal_direct_solves_between_the_grid() {
    use downwash::gust::gaf::AeroTables;
    use downwash::gust::modal::{MAX_MODE_FREQUENCY_HZ, ModalModel};
    use downwash::gust::response::output_rows;
    let path = format!("{}/sweeps/aircraft/uharw.toml", env!("CARGO_MANIFEST_DIR"));
    let aircraft = Aircraft::from_file(std::path::Path::new(&path)).unwrap();
    let flexible = FlexibleAircraft::new(&aircraft, false).unwrap();
    let modal = ModalModel::new(
        &flexible,
        aircraft.mass.as_ref().unwrap(),
        Freedom::Flexible,
        MAX_MODE_FREQUENCY_HZ,
    )
    .unwrap();
    let rows = output_rows(&flexible, &modal, &[]);
    let point = &aircraft.flight_points[7];
    let c_ref = aircraft.reference.chord;
    let grid = DEFAULT_REDUCED_FREQUENCIES;
    let mids: Vec<f64> = grid.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let tables = |ks: &[f64]| {
        AeroTables::compute(&flexible.lattice, point.mach, c_ref, ks, &rows, &modal).unwrap()
    };
    let (tabulated, direct) = (tables(&grid), tables(&mids));
    let panels = &flexible.lattice.panels;
    let x0 = panels.iter().map(|p| p.k.x).fold(f64::INFINITY, f64::min);
    let wing_to_tail = panels
        .iter()
        .map(|p| p.k.x)
        .fold(f64::NEG_INFINITY, f64::max)
        - x0;
    assert!(wing_to_tail > 25.0, "the tail's delay is in the check");
    // Per unit gust velocity: N_z e^(-i omega (x - x0) / U) / U, with omega / U = 2 k / c_ref.
    let gust = |k: f64| -> Vec<c64> {
        panels
            .iter()
            .map(|p| {
                let phase = -2.0 * k / c_ref * (p.k.x - x0);
                c64::new(phase.cos(), phase.sin()) * (p.normal.z / point.speed_m_s())
            })
            .collect()
    };
    let apply = |p: &faer::Mat<c64>, g: &[c64]| -> Vec<c64> {
        (0..p.nrows())
            .map(|r| (0..p.ncols()).map(|j| p[(r, j)] * g[j]).sum())
            .collect()
    };
    // [quantity][row]: the largest direct value over the mid-points, and the largest error.
    let n_rows = rows.nrows();
    let n_modes = modal.len();
    let mut scale = vec![vec![0.0_f64; n_rows]; 3];
    let mut error = scale.clone();
    for (m, &k) in mids.iter().enumerate() {
        let weights = tabulated.weights(k);
        let g = gust(k);
        let mut interpolated = vec![c64::new(0.0, 0.0); n_rows];
        for &(i, w) in &weights {
            for (v, p) in interpolated
                .iter_mut()
                .zip(apply(tabulated.pressure(i), &g))
            {
                *v += p * w;
            }
        }
        let exact = apply(direct.pressure(m), &g);
        let (slope, heave) = tabulated.motion_with(&weights);
        let (slope_direct, heave_direct) = direct.motion_with(&[(m, 1.0)]);
        for r in 0..n_rows {
            scale[0][r] = scale[0][r].max(exact[r].norm());
            error[0][r] = error[0][r].max((interpolated[r] - exact[r]).norm());
            // A row of Q_hh over every coordinate: its small entries are measured against its
            // largest.
            for c in 0..n_modes {
                scale[1][r] = scale[1][r].max(slope_direct[(r, c)].norm());
                error[1][r] = error[1][r].max((slope[(r, c)] - slope_direct[(r, c)]).norm());
                scale[2][r] = scale[2][r].max(heave_direct[(r, c)].norm());
                error[2][r] = error[2][r].max((heave[(r, c)] - heave_direct[(r, c)]).norm());
            }
        }
    }
    // The rows by what they hold: the modes' generalised forces and the lift (wing and tail),
    // and the wing's section loads.
    let whole = |r: usize| r <= n_modes;
    for (q, name) in ["gust P g", "P slope", "P heave"].iter().enumerate() {
        let worst = |keep: &dyn Fn(usize) -> bool| {
            (0..n_rows)
                .filter(|&r| scale[q][r] > 0.0 && keep(r))
                .map(|r| error[q][r] / scale[q][r])
                .fold(0.0_f64, f64::max)
        };
        let (forces, sections) = (worst(&|r| whole(r)), worst(&|r| !whole(r)));
        eprintln!(
            "{name}: largest interpolation error, of the row's largest value: modal forces and lift {forces:.3e}, section loads {sections:.3e}"
        );
        assert!(
            sections < SECTION_TOLERANCE,
            "{name}: section loads {sections:.3e}"
        );
        assert!(
            forces < WHOLE_AIRCRAFT_TOLERANCE,
            "{name}: modal forces and lift {forces:.3e}"
        );
    }
}

/// See `interpolated_tables_equal_direct_solves_between_the_grid`.
const SECTION_TOLERANCE: f64 = 2e-2;
const WHOLE_AIRCRAFT_TOLERANCE: f64 = 0.35;

/// The sensors of the causal controller (`downwash::gust::sensors`) against the channels and
/// the kinematics they stand for, on the rigid wing in heave (no pitch): the CG's accelerometer
/// is the load-factor channel; the vane reads the gust at its own position and the plunge's
/// velocity, `alpha = w(X) / U - dh/dt / U` with `h = -n_z g / omega^2`; with nothing free it
/// reads the gust alone, `exp(-i omega (X - x_0) / U) / U` per unit `W`.
#[test]
fn the_sensors_read_what_the_aircraft_does() {
    use downwash::gust::FlightPointTables;
    use downwash::gust::response::ControlColumns;
    use downwash::gust::sensors::Sensor;
    let aircraft = wing(2000.0);
    let flexible = FlexibleAircraft::new(&aircraft, false).unwrap();
    let point = &aircraft.flight_points[0];
    let speed = point.speed_m_s();
    let x0 = flexible
        .lattice
        .panels
        .iter()
        .map(|p| p.k.x)
        .fold(f64::INFINITY, f64::min);
    let vane_x = -3.0;
    let sensors = [Sensor::NzCg, Sensor::Vane { x_m: vane_x }];
    for freedom in [Freedom::Heave, Freedom::Fixed] {
        let tables = FlightPointTables::new(
            &flexible,
            aircraft.mass.as_ref().unwrap(),
            aircraft.reference.chord,
            point,
            freedom,
            &DEFAULT_REDUCED_FREQUENCIES,
        )
        .unwrap();
        let transfer = tables
            .transfer_with_sensors(&ControlColumns::none(flexible.lattice.len()), &sensors, &[])
            .unwrap();
        for (b, &w) in transfer.omega.iter().enumerate().skip(1) {
            let nz = transfer.at(DN_Z, b);
            assert!((transfer.sensor_at(0, b) - nz).norm() <= 1e-12 * nz.norm().max(1e-30));
            let phase = -w * (vane_x - x0) / speed;
            let gust = c64::new(phase.cos(), phase.sin()) / speed;
            let plunge = c64::new(0.0, STANDARD_GRAVITY / (w * speed)) * nz;
            let want = gust + plunge;
            let got = transfer.sensor_at(1, b);
            assert!(
                (got - want).norm() <= 1e-9 * want.norm(),
                "{freedom:?} bin {b}: vane {got} against {want}"
            );
        }
    }
    assert!(
        "nz_wing:0.5"
            .parse::<Sensor>()
            .unwrap()
            .row(
                &downwash::gust::modal::ModalModel::new(
                    &flexible,
                    aircraft.mass.as_ref().unwrap(),
                    Freedom::Heave,
                    40.0
                )
                .unwrap(),
                speed
            )
            .unwrap_err()
            .contains("[structure]"),
        "a wing accelerometer needs the beam"
    );
}

//! The causal controller's LP (issue 34, §1) on plants small enough to reason about by hand: a
//! rigid aircraft in heave alone, written here in the frequency domain from its equation of
//! motion, with a gust vane ahead of it and an accelerometer.
//!
//! The plant: `m h'' + c h' = a w(t) + b u(t)`, and the output is the net vertical force
//! `z = a w + b u - c h'`, so per unit force `z = m s / (m s + c)`. The vane at preview `T`
//! reads `w(t + T)` (it sees neither the motion nor the control); the accelerometer reads
//! `z / m`.

use downwash::gust::response::{gust_spectrum, hat_spectrum, synthesise};
use downwash::optimise::gla::Gust;
use downwash::optimise::gla_causal::{self, CausalOutcome, CausalProblem, Design, Plant, Realised};
use downwash::optimise::lp::{Family, Lp, LpSolver, Sense};
use downwash::optimise::problem::Weights;
use faer::{Mat, c64};
use std::f64::consts::TAU;

const MASS: f64 = 1.0;
const DAMPING: f64 = 4.0;
const GUST_FORCE: f64 = 1.0;
const CONTROL_FORCE: f64 = 2.0;
const WINDOW_S: f64 = 4.0;
const SAMPLES: usize = 256;
const SPEED_M_S: f64 = 100.0;

fn dt() -> f64 {
    WINDOW_S / SAMPLES as f64
}

#[derive(Clone, Copy)]
enum Sensor {
    /// A vane reading the gust `preview_s` before it reaches the aircraft.
    Vane {
        preview_s: f64,
    },
    Accelerometer,
}

/// The heave plant with `sensors`, on every bin below the Nyquist frequency.
fn plant(sensors: &[Sensor]) -> Plant {
    let d_omega = TAU / WINDOW_S;
    let omega: Vec<f64> = (0..SAMPLES / 2 - 1)
        .map(|b| {
            if b == 0 {
                1e-3 * d_omega
            } else {
                b as f64 * d_omega
            }
        })
        .collect();
    let net = |w: f64| c64::new(0.0, MASS * w) / c64::new(DAMPING, MASS * w);
    let bins = |f: &dyn Fn(f64) -> c64| omega.iter().map(|&w| f(w)).collect::<Vec<c64>>();
    let sensor_gust = sensors
        .iter()
        .map(|s| match *s {
            Sensor::Vane { preview_s } => bins(&|w| {
                let phase = w * preview_s;
                c64::new(phase.cos(), phase.sin())
            }),
            Sensor::Accelerometer => bins(&|w| net(w) * (GUST_FORCE / MASS)),
        })
        .collect();
    let sensor_control = sensors
        .iter()
        .map(|s| match *s {
            Sensor::Vane { .. } => vec![bins(&|_| c64::new(0.0, 0.0))],
            Sensor::Accelerometer => vec![bins(&|w| net(w) * (CONTROL_FORCE / MASS))],
        })
        .collect();
    Plant {
        window_s: WINDOW_S,
        samples: SAMPLES,
        speed_m_s: SPEED_M_S,
        output_gust: vec![bins(&|w| net(w) * GUST_FORCE)],
        output_control: vec![vec![bins(&|w| net(w) * CONTROL_FORCE)]],
        sensor_gust,
        sensor_control,
        omega,
    }
}

fn gusts() -> Vec<Gust> {
    [(30.0, 1.0), (30.0, -1.0), (60.0, 0.8), (60.0, -0.8)]
        .into_iter()
        .map(|(gradient_m, amplitude_m_s)| Gust {
            gradient_m,
            amplitude_m_s,
        })
        .collect()
}

fn problem<'a>(plant: &'a Plant, design: Design, budget: f64) -> CausalProblem<'a> {
    CausalProblem {
        plant,
        gusts: gusts(),
        rbm_one_g: 0.0,
        monitors: Vec::new(),
        budgets: vec![[-budget, budget]],
        rate_per_s: 1e3,
        hinges: Vec::new(),
        hinge_scale_nm: 1.0,
        weights: Weights {
            hinge: 0.0,
            rbm: 1.0,
        },
        design,
        max_rounds: 60,
    }
}

fn design(n_taps: usize, taps_per_step: usize) -> Design {
    Design {
        n_taps,
        tap_spacing_s: taps_per_step as f64 * dt(),
        actuator_bandwidth_hz: None,
    }
}

fn solve(problem: &CausalProblem) -> CausalOutcome {
    let outcome = gla_causal::solve(problem, |_, _| {}).expect("a program");
    assert!(outcome.solution.is_optimal(), "{}", outcome.solution.status);
    outcome
}

/// The largest clean `|z|` of the gusts: the epigraph's scale.
fn clean_scale(plant: &Plant) -> f64 {
    gusts()
        .iter()
        .map(|g| {
            let duration = 2.0 * g.gradient_m / SPEED_M_S;
            let spectrum: Vec<c64> = (0..plant.omega.len())
                .map(|b| {
                    plant.output_gust[0][b]
                        * gust_spectrum(plant.omega[b], duration, g.amplitude_m_s)
                })
                .collect();
            synthesise(SAMPLES, WINDOW_S, &spectrum)
                .iter()
                .fold(0.0_f64, |m, v| m.max(v.abs()))
        })
        .fold(0.0, f64::max)
}

/// With a vane one computation sample plus `j` tap spacings ahead, the force can be cancelled:
/// `u(t) = -(a / b) w(t)` is the tap `j` alone, `q_j = -a / b = -0.5`, and `z = 0`, but for
/// the first-order hold's smoothing of the command between samples (its transform is
/// `sinc^2(omega dt / 2)`, under `(omega dt)^2 / 12` of the gust's content at `omega`: about
/// 5e-3 of the peak for these gusts, 0.6 s and 1.2 s long, at 15.6 ms). The optimum does a
/// little better by sharpening around tap `j` (taps of alternating sign beside it, which the
/// hold's low-pass leaves nearly unseen), so: tap `j` carries almost all of the cancelling
/// gain, the taps sum to `-a / b` within 2e-3, and the peak is no worse than the single
/// tap's.
#[test]
fn a_vane_with_preview_cancels_the_gust_around_one_tap() {
    let j = 3;
    let step = 2;
    let n_taps = 8;
    let preview_s = dt() + (j * step) as f64 * dt();
    let plant = plant(&[Sensor::Vane { preview_s }]);
    let design = design(n_taps, step);
    let outcome = solve(&problem(&plant, design, 10.0));
    let taps = &outcome.taps.as_ref().expect("taps")[0][0];
    let want = -GUST_FORCE / CONTROL_FORCE;
    let dc: f64 = taps.iter().sum();
    assert!(
        (dc - want).abs() < 2e-3 * want.abs(),
        "zero-frequency gain {dc} against {want} ({taps:?})"
    );
    for (k, q) in taps.iter().enumerate().filter(|(k, _)| *k != j) {
        assert!(10.0 * q.abs() < taps[j].abs(), "tap {k}: {q} ({taps:?})");
    }
    let mut single = vec![0.0; n_taps];
    single[j] = want;
    let realised = Realised::new(&plant, &design, &[vec![single]]);
    let scale = clean_scale(&plant);
    let single_ratio = gusts()
        .iter()
        .map(|g| realised.closed_loop_peaks(g)[0] / scale)
        .fold(0.0, f64::max);
    let ratio = outcome.solution.x[n_taps];
    assert!(
        single_ratio < 5e-3,
        "the single tap's residual {single_ratio}"
    );
    assert!(
        ratio <= single_ratio + 1e-9,
        "{ratio} against the single tap's {single_ratio}"
    );
}

/// The realised controller `K = Q (I + P_yu Q)^-1` closed around the plant by `u = K y`,
/// per bin (a path that never forms the affine map in `Q`), gives the program's peaks; with an
/// accelerometer `P_yu` is not zero, so `K` is not `Q`.
#[test]
fn the_realised_controller_reproduces_the_programs_peaks() {
    let plant = plant(&[Sensor::Accelerometer, Sensor::Vane { preview_s: 0.05 }]);
    let design = Design {
        actuator_bandwidth_hz: Some(8.0),
        ..design(10, 3)
    };
    let outcome = solve(&problem(&plant, design, 0.5));
    let realised = Realised::new(&plant, &design, outcome.taps.as_ref().expect("taps"));
    let differs = (0..plant.omega.len()).any(|b| {
        (realised.k[b][(0, 0)] - realised.q[b][(0, 0)]).norm() > 1e-3 * realised.q[b][(0, 0)].norm()
    });
    assert!(differs, "the accelerometer's loop makes K differ from Q");
    for (g, gust) in gusts().iter().enumerate() {
        let peak = realised.closed_loop_peaks(gust)[0];
        let lp = outcome.rbm_causal_peak_nm[g].expect("a peak").abs();
        assert!(
            (peak - lp).abs() <= 1e-6 * lp,
            "gust {g}: closed loop {peak} against the program's {lp}"
        );
    }
    // The disk margin by its definition, with the accelerometer's loop alone (the vane's
    // row of P_yu is zero): 1 / max |1 + P_yu Q_acc| over the bins.
    let largest = (0..plant.omega.len())
        .map(|b| {
            let d = Mat::from_fn(2, 2, |r, c| {
                let p: c64 = plant.sensor_control[r][0][b] * realised.q[b][(0, c)];
                if r == c { p + 1.0 } else { p }
            });
            d.singular_values().unwrap()[0]
        })
        .fold(0.0, f64::max);
    let margin = realised.disk_margin();
    assert!(
        (margin - 1.0 / largest).abs() < 1e-12,
        "{margin} against {}",
        1.0 / largest
    );
    assert!(
        margin < 1.0,
        "the accelerometer's loop takes some of it: {margin}"
    );
}

/// A loop with no feedback (a vane sees neither motion nor control) has the whole margin, and
/// the margins of `alpha = 1/2` are the textbook ones: gains 1/1.5 and 2, phase 2 asin(1/4).
#[test]
fn a_loop_without_feedback_has_the_whole_disk_margin() {
    let plant = plant(&[Sensor::Vane { preview_s: 0.05 }]);
    let taps = vec![vec![vec![-0.3, 0.1, 0.05]]];
    let realised = Realised::new(&plant, &design(3, 2), &taps);
    assert!((realised.disk_margin() - 1.0).abs() < 1e-12);
    let ([low, high], phase) = gla_causal::margins(0.5);
    assert!(
        (low - 20.0 * (1.0_f64 / 1.5).log10()).abs() < 1e-12,
        "{low}"
    );
    assert!((high - 20.0 * 2.0_f64.log10()).abs() < 1e-12, "{high}");
    assert!(
        (phase - 2.0 * 0.25_f64.asin().to_degrees()).abs() < 1e-12,
        "{phase}"
    );
}

/// Each program's family holds the other's solutions: a second sensor (its taps 0) and twice
/// the taps at the same spacing (the new ones 0). So neither can give a worse optimum.
#[test]
fn more_information_never_hurts() {
    let late = Sensor::Vane { preview_s: -0.1 };
    let ahead = Sensor::Vane { preview_s: 0.04 };
    let one = plant(&[late]);
    let two = plant(&[late, ahead]);
    let base = solve(&problem(&one, design(6, 2), 0.5)).solution.objective;
    let more_sensors = solve(&problem(&two, design(6, 2), 0.5)).solution.objective;
    let more_taps = solve(&problem(&one, design(12, 2), 0.5)).solution.objective;
    let tol = 1e-7;
    assert!(more_sensors <= base + tol, "{more_sensors} > {base}");
    assert!(more_taps <= base + tol, "{more_taps} > {base}");
    assert!(
        more_sensors < 0.9 * base,
        "the vane ahead should help: {more_sensors} against {base}"
    );
}

/// The preview ceiling on the family that holds every causal controller's commands (a value
/// at every sample, linear between: the causal command is `u_n = sum_k Q_k e(t_{n-1} - k D)`
/// on the same hold), solved here with every row written out, each gust with its own
/// schedule and one shared epigraph: the causal optimum can never beat it.
#[test]
fn the_causal_optimum_never_beats_the_preview_on_its_family() {
    let plant = plant(&[Sensor::Accelerometer]);
    let budget = 0.3;
    let causal = solve(&problem(&plant, design(10, 2), budget))
        .solution
        .objective;
    let scale = clean_scale(&plant);
    let mut lp = Lp::default();
    let n = SAMPLES;
    let r = lp.variable("r", 1.0);
    // The response of z to a unit hat at sample 0.
    let hat: Vec<f64> = synthesise(
        n,
        WINDOW_S,
        &(0..plant.omega.len())
            .map(|b| plant.output_control[0][0][b] * hat_spectrum(plant.omega[b], dt(), dt()))
            .collect::<Vec<c64>>(),
    );
    for gust in gusts() {
        let first = lp.variables.len();
        for s in 0..n {
            let v = lp.variable(format!("u[{s}]"), 0.0);
            lp.push_range(
                vec![(v, 1.0)],
                [-budget, budget],
                Family::Deflection,
                "budget",
            );
        }
        let duration = 2.0 * gust.gradient_m / SPEED_M_S;
        let clean = synthesise(
            n,
            WINDOW_S,
            &(0..plant.omega.len())
                .map(|b| {
                    plant.output_gust[0][b]
                        * gust_spectrum(plant.omega[b], duration, gust.amplitude_m_s)
                })
                .collect::<Vec<c64>>(),
        );
        for t in 0..n {
            let terms: Vec<(usize, f64)> = (0..n)
                .map(|m| (first + m, hat[(t + n - m) % n] / scale))
                .collect();
            for sign in [1.0, -1.0] {
                let mut row: Vec<(usize, f64)> =
                    terms.iter().map(|&(v, a)| (v, sign * a)).collect();
                row.push((r, -1.0));
                lp.push(
                    Sense::AtMost,
                    row,
                    -sign * clean[t] / scale,
                    Family::Epigraph,
                    "|z|",
                );
            }
        }
    }
    let preview = LpSolver::new(lp).expect("a solver").solve();
    assert!(preview.is_optimal(), "{}", preview.status);
    assert!(
        preview.objective <= causal + 1e-7,
        "preview {} against causal {causal}",
        preview.objective
    );
    assert!(preview.objective < causal, "the preview knows more");
}

/// A first-order load-factor law `u = -K / (1 + tau s) n_z`, as `crate::gust::controller`'s,
/// is a causal controller: its `Q = K_law (I - P_yu K_law)^-1` sampled on the taps (the
/// delay line's taps are `D q(k D)` of its impulse response, shifted by the computation
/// sample) is a point of the program's family. With budgets that do not bind, the program's
/// optimum is no worse than that point's peak ratio, which the realised controller gives.
#[test]
fn a_load_factor_law_is_a_point_of_the_causal_family() {
    let plant = plant(&[Sensor::Accelerometer]);
    let (gain, lag) = (0.3, 0.05);
    let n_taps = 40;
    let design = design(n_taps, 2);
    let spacing = 2.0 * dt();
    // The law's Q per bin, and its impulse response by the inverse transform.
    let q: Vec<c64> = (0..plant.omega.len())
        .map(|b| {
            let w = plant.omega[b];
            let law = c64::new(-gain, 0.0) / c64::new(1.0, w * lag);
            law / (c64::new(1.0, 0.0) - plant.sensor_control[0][0][b] * law)
        })
        .collect();
    let impulse = synthesise(SAMPLES, WINDOW_S, &q);
    let taps: Vec<f64> = (0..n_taps)
        .map(|k| spacing * impulse[(k * 2 + 1) % SAMPLES])
        .collect();
    let taps = vec![vec![taps]];
    let realised = Realised::new(&plant, &design, &taps);
    let scale = clean_scale(&plant);
    let law_ratio = gusts()
        .iter()
        .map(|g| realised.closed_loop_peaks(g)[0] / scale)
        .fold(0.0, f64::max);
    // The law itself, closed per bin: u = C n_z, n_z = P_yw w / (1 - P_yu C).
    let law_alone = gusts()
        .iter()
        .map(|g| {
            let duration = 2.0 * g.gradient_m / SPEED_M_S;
            let z: Vec<c64> = (0..plant.omega.len())
                .map(|b| {
                    let w = plant.omega[b];
                    let c = c64::new(-gain, 0.0) / c64::new(1.0, w * lag);
                    let gust = gust_spectrum(w, duration, g.amplitude_m_s);
                    let nz = plant.sensor_gust[0][b] * gust
                        / (c64::new(1.0, 0.0) - plant.sensor_control[0][0][b] * c);
                    plant.output_gust[0][b] * gust + plant.output_control[0][0][b] * c * nz
                })
                .collect();
            let peak = synthesise(SAMPLES, WINDOW_S, &z)
                .iter()
                .fold(0.0_f64, |m, v| m.max(v.abs()));
            peak / scale
        })
        .fold(0.0, f64::max);
    // The taps' truncation (40 taps over 1.25 s, against a lag of 0.05 s in a loop whose
    // slowest pole is the heave's, m / c = 0.25 s) and the hold: a few per cent.
    assert!(
        (law_ratio - law_alone).abs() < 0.05 * law_alone,
        "the law on the taps {law_ratio} against the law itself {law_alone}"
    );
    let optimum = solve(&problem(&plant, design, 100.0)).solution.objective;
    assert!(
        optimum <= law_ratio + 1e-7,
        "the optimum {optimum} against the law's point {law_ratio}"
    );
    assert!(law_ratio < 1.0, "the law reduces the peak: {law_ratio}");
}

//! The causal controller's files that `downwash gla` writes ([`crate::optimise::gla_causal`]), when the
//! spec's `[gla]` names sensors:
//!
//! - `causal.csv`, one row per flight point: the sensors and the FIR family, the status, the
//!   worst peak RBM of the clean aircraft, the tuned law, the causal controller and the preview
//!   ceiling, with their reductions and the share of the law-to-ceiling gap the causal
//!   controller closes, and the loop's margins;
//! - `causal/fp{n}_taps.csv`: `control,sensor,tap,delay_s,value`, the FIR taps (downwash per
//!   sensor unit: g for an accelerometer, rad for a vane);
//! - `causal/fp{n}_controller.csv`: the realised `K = Q (I + P_yu Q)^-1` per frequency up to
//!   [`RESPONSE_TOP_HZ`], magnitude and phase;
//! - `figures/fp{n}_causal_controller.svg`: `|K|` of each control against frequency.

use super::output::{folder_error, not_written, write_csv};
use super::plot::{Plot, Series, line_plot};
use crate::optimise::gla_causal::margins;
use crate::optimise::gla_study::{CausalResult, GlaPointOutcome};
use serde::Serialize;
use std::path::Path;

/// The realised controller's frequency response is written up to here [Hz]: above the wing's
/// modes that matter for the root's loads.
pub const RESPONSE_TOP_HZ: f64 = 20.0;

/// One row of `causal.csv`.
#[derive(Debug, Clone, Serialize)]
pub struct CausalRow {
    pub flight_point: usize,
    pub sensors: String,
    pub n_taps: usize,
    pub tap_spacing_s: f64,
    pub actuator_bandwidth_hz: Option<f64>,
    pub causal_status: String,
    /// The engine's own word on the program solved last.
    pub solver: String,
    pub worst_clean_peak_nm: f64,
    pub worst_controller_peak_nm: Option<f64>,
    pub worst_causal_peak_nm: Option<f64>,
    pub worst_preview_peak_nm: Option<f64>,
    pub reduction_controller_pct: Option<f64>,
    pub reduction_causal_pct: Option<f64>,
    pub reduction_preview_pct: Option<f64>,
    /// `(causal - law) / (preview - law)` of the worst-gust reductions [%].
    pub gap_closed_pct: Option<f64>,
    /// The least singular value of the return difference, and the gain and phase margins it
    /// guarantees.
    pub disk_margin: Option<f64>,
    pub gain_margin_low_db: Option<f64>,
    pub gain_margin_high_db: Option<f64>,
    pub phase_margin_deg: Option<f64>,
    pub lp_variables: usize,
    pub lp_rows: usize,
    pub lp_rounds: usize,
    pub lp_seconds: f64,
}

/// The flight point's row of `causal.csv`: worst over the gusts, by `|dRBM|`.
pub fn summary_row(n: usize, gla: &GlaPointOutcome, causal: &CausalResult) -> CausalRow {
    let o = &causal.outcome;
    let worst = gla.worst_gusts();
    let one_g = worst.rbm_one_g_nm;
    let [r_law, r_causal, r_preview] =
        [worst.law, worst.causal, worst.preview].map(|w| worst.reduction_pct(w));
    let signed = |w: Option<crate::optimise::gla_study::Worst>| w.map(|w| one_g + w.increment_nm);
    let gap = match (r_law, r_causal, r_preview) {
        (Some(l), Some(c), Some(p)) if p - l > 1e-9 => Some(100.0 * (c - l) / (p - l)),
        _ => None,
    };
    let m = causal.disk_margin.map(margins);
    CausalRow {
        flight_point: n,
        sensors: causal
            .sensors
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(";"),
        n_taps: causal.design.n_taps,
        tap_spacing_s: o.tap_spacing_s,
        actuator_bandwidth_hz: causal.design.actuator_bandwidth_hz,
        causal_status: crate::optimise::study::PointOutcome::status(Some(&o.solution)),
        solver: o.solution.solver_status.clone(),
        worst_clean_peak_nm: one_g + worst.clean.increment_nm,
        worst_controller_peak_nm: signed(worst.law),
        worst_causal_peak_nm: signed(worst.causal),
        worst_preview_peak_nm: signed(worst.preview),
        reduction_controller_pct: r_law,
        reduction_causal_pct: r_causal,
        reduction_preview_pct: r_preview,
        gap_closed_pct: gap,
        disk_margin: causal.disk_margin,
        gain_margin_low_db: m.map(|(g, _)| g[0]),
        gain_margin_high_db: m.map(|(g, _)| g[1]),
        phase_margin_deg: m.map(|(_, p)| p),
        lp_variables: o.variables,
        lp_rows: o.rows,
        lp_rounds: o.rounds,
        lp_seconds: o.seconds,
    }
}

#[derive(Serialize)]
struct TapRow {
    control: usize,
    sensor: String,
    tap: usize,
    delay_s: f64,
    value: f64,
}

#[derive(Serialize)]
struct ResponseRow {
    frequency_hz: f64,
    control: usize,
    sensor: String,
    magnitude: f64,
    phase_deg: f64,
}

/// The taps, the frequency response and its figure of flight point `n`.
pub fn write_causal(folder: &Path, n: usize, causal: &CausalResult) -> anyhow::Result<()> {
    let Some(taps) = &causal.outcome.taps else {
        return Ok(());
    };
    let dir = folder.join("causal");
    std::fs::create_dir_all(&dir).map_err(|e| folder_error(&dir, e))?;
    let names: Vec<String> = causal.sensors.iter().map(ToString::to_string).collect();
    let spacing = causal.outcome.tap_spacing_s;
    let dt = causal.outcome.dt_s;
    let mut rows = Vec::new();
    for (g, per_sensor) in taps.iter().enumerate() {
        for (s, values) in per_sensor.iter().enumerate() {
            for (k, v) in values.iter().enumerate() {
                rows.push(TapRow {
                    control: g,
                    sensor: names[s].clone(),
                    tap: k,
                    // One sample's computation delay before the first tap.
                    delay_s: dt + k as f64 * spacing,
                    value: *v,
                });
            }
        }
    }
    write_csv(&dir.join(format!("fp{n}_taps.csv")), &rows, "taps")?;
    let bins: Vec<usize> = (0..causal.frequency_hz.len())
        .filter(|&b| causal.frequency_hz[b] <= RESPONSE_TOP_HZ)
        .collect();
    let mut response = Vec::new();
    for &b in &bins {
        for (g, per_sensor) in causal.controller[b].iter().enumerate() {
            for (s, k) in per_sensor.iter().enumerate() {
                response.push(ResponseRow {
                    frequency_hz: causal.frequency_hz[b],
                    control: g,
                    sensor: names[s].clone(),
                    magnitude: k.norm(),
                    phase_deg: k.arg().to_degrees(),
                });
            }
        }
    }
    write_csv(
        &dir.join(format!("fp{n}_controller.csv")),
        &response,
        "controller response",
    )?;
    let controls = causal.controller.first().map_or(0, Vec::len);
    let series: Vec<Series> = (0..controls)
        .flat_map(|g| (0..names.len()).map(move |s| (g, s)))
        .map(|(g, s)| Series {
            label: format!("control {g}, {}", names[s]),
            points: bins
                .iter()
                .map(|&b| [causal.frequency_hz[b], causal.controller[b][g][s].norm()])
                .collect(),
            dashed: s % 2 == 1,
            markers: false,
            colour: g / 2,
        })
        .collect();
    let svg = line_plot(&Plot {
        title: format!("realised causal controller |K| [downwash per sensor unit] against frequency [Hz], flight point {n}"),
        x_label: "frequency [Hz]".into(),
        y_label: "|K| [downwash per sensor unit]".into(),
        series,
    })
    .map_err(not_written("the causal controller figure"))?;
    let path = folder.join(format!("figures/fp{n}_causal_controller.svg"));
    std::fs::write(&path, svg).map_err(|e| folder_error(&path, e))?;
    Ok(())
}

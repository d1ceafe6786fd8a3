//! What `downwash flutter` writes (issue 35 §1): the JSON of a sweep, its CSV (one row per mode
//! and speed) and the V-g and V-f diagrams with the crossings marked.
//!
//! Modes are numbered from 1 in the tracks' order: the in-vacuo frequencies, lowest first (the
//! free aircraft's rigid coordinates first: plunge and pitch, or the roll). A root without a frequency (a rigid mode, a
//! divergence) reports `k = 0` and Nastran's convention for its damping, `2 Re(p) b / U`
//! ([`crate::flutter`]); the V-g diagram leaves out values below [`V_G_FLOOR`], where the free
//! aircraft's heavily damped rigid roots would flatten every other line.

use super::finite::NonFinite;
use super::plot::{Plot, Series, line_plot};
use crate::flutter::{Crossing, FlutterAnalysis, PkRoot};
use serde::Serialize;

/// The lowest damping the V-g diagram shows.
pub const V_G_FLOOR: f64 = -0.5;

/// The case a sweep belongs to, as its outputs name it.
#[derive(Debug, Clone, Serialize)]
pub struct FlutterCase {
    pub model: String,
    /// `clamped`, `symmetric` or `antisymmetric`.
    pub symmetry: String,
    /// Where the Mach number and density come from: `flight point N` or `ISA H m`.
    pub condition: String,
    /// How the sweep is matched: `mach-only` (Nastran's PK: one Mach number's tables and one
    /// density at every speed) or `matched-point` (every speed at one altitude: its density,
    /// and the Mach number `U / a` between the tables' Mach numbers).
    pub matching: String,
    /// The condition's Mach number (a matched point's speeds each have their own).
    pub mach: f64,
    /// The Mach numbers of the tables.
    pub table_machs: Vec<f64>,
    pub density_kg_m3: f64,
    /// The tables' last reduced frequency.
    pub max_reduced_frequency: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct ModeJson {
    pub mode: usize,
    pub in_vacuo_hz: f64,
    pub velocity_m_s: Vec<f64>,
    pub damping_g: Vec<f64>,
    pub frequency_hz: Vec<f64>,
    pub reduced_frequency: Vec<f64>,
    /// The speeds at which the root did not settle on one `k` ([`crate::flutter::PkRoot`]).
    pub unsettled_velocity_m_s: Vec<f64>,
}

/// A crossing with its mode numbered from 1.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct CrossingJson {
    pub velocity_m_s: f64,
    pub frequency_hz: f64,
    pub mode: usize,
    /// `dg/dU` over the sweep's interval that holds it [s/m].
    pub slope: f64,
    /// Whether the roots that bracket it settled on their `k`.
    pub settled: bool,
}

impl From<Crossing> for CrossingJson {
    fn from(c: Crossing) -> Self {
        Self {
            velocity_m_s: c.velocity_m_s,
            frequency_hz: c.frequency_hz,
            mode: c.mode + 1,
            slope: c.slope,
            settled: c.settled,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct FlutterJson {
    #[serde(flatten)]
    pub case: FlutterCase,
    pub modes: Vec<ModeJson>,
    pub flutter: Option<CrossingJson>,
    pub divergence: Option<CrossingJson>,
}

/// The JSON document of `analysis`.
pub fn json(case: &FlutterCase, analysis: &FlutterAnalysis) -> FlutterJson {
    let sweep = &analysis.sweep;
    FlutterJson {
        case: case.clone(),
        modes: sweep
            .tracks
            .iter()
            .zip(&sweep.in_vacuo_hz)
            .enumerate()
            .map(|(m, (track, &in_vacuo_hz))| ModeJson {
                mode: m + 1,
                in_vacuo_hz,
                velocity_m_s: sweep.speeds_m_s.clone(),
                damping_g: track.damping_g(),
                frequency_hz: track.frequency_hz(),
                reduced_frequency: track.roots.iter().map(|r| r.k).collect(),
                unsettled_velocity_m_s: track
                    .roots
                    .iter()
                    .zip(&sweep.speeds_m_s)
                    .filter(|(r, _)| !r.settled)
                    .map(|(_, &u)| u)
                    .collect(),
            })
            .collect(),
        flutter: analysis.flutter.map(Into::into),
        divergence: analysis.divergence.map(Into::into),
    }
}

/// One row of the CSV.
#[derive(Debug, Clone, Serialize)]
pub struct CsvRow {
    pub mode: usize,
    pub in_vacuo_hz: f64,
    pub velocity_m_s: f64,
    pub damping_g: f64,
    pub frequency_hz: f64,
    pub reduced_frequency: f64,
}

/// The CSV's rows: every mode at every speed, mode by mode.
pub fn csv_rows(analysis: &FlutterAnalysis) -> Vec<CsvRow> {
    let sweep = &analysis.sweep;
    let mut rows = Vec::new();
    for (m, (track, &in_vacuo_hz)) in sweep.tracks.iter().zip(&sweep.in_vacuo_hz).enumerate() {
        for (root, &velocity_m_s) in track.roots.iter().zip(&sweep.speeds_m_s) {
            rows.push(CsvRow {
                mode: m + 1,
                in_vacuo_hz,
                velocity_m_s,
                damping_g: root.damping_g,
                frequency_hz: root.frequency_hz,
                reduced_frequency: root.k,
            });
        }
    }
    rows
}

/// The V-g and the V-f diagrams, in that order.
pub fn figures(case: &FlutterCase, analysis: &FlutterAnalysis) -> Result<[String; 2], NonFinite> {
    let sweep = &analysis.sweep;
    let line = |m: usize, points: Vec<[f64; 2]>| Series {
        label: format!("mode {} ({:.2} Hz)", m + 1, sweep.in_vacuo_hz[m]),
        points,
        dashed: m >= 8,
        markers: false,
        colour: m,
    };
    let marks = |value: &dyn Fn(&Crossing) -> f64| {
        [
            ("flutter", analysis.flutter),
            ("divergence", analysis.divergence),
        ]
        .into_iter()
        .filter_map(|(name, crossing)| {
            let c = crossing?;
            Some(Series {
                label: format!("{name} {:.1} m/s, {:.2} Hz", c.velocity_m_s, c.frequency_hz),
                points: vec![[c.velocity_m_s, value(&c)]],
                dashed: false,
                markers: true,
                colour: c.mode,
            })
        })
        .collect::<Vec<_>>()
    };
    let title = |what: &str| {
        format!(
            "{}: {what}, {} ({}, Mach {}, {:.4} kg/m^3)",
            case.model, case.symmetry, case.condition, case.mach, case.density_kg_m3
        )
    };
    // One line per mode of `value` over the speeds, its points left out where it is `None`.
    let lines = |value: &dyn Fn(&PkRoot) -> Option<f64>| -> Vec<Series> {
        sweep
            .tracks
            .iter()
            .enumerate()
            .map(|(m, track)| {
                let points = track
                    .roots
                    .iter()
                    .zip(&sweep.speeds_m_s)
                    .filter_map(|(r, &u)| Some([u, value(r)?]))
                    .collect();
                line(m, points)
            })
            .filter(|s| !s.points.is_empty())
            .collect()
    };
    let mut damping = lines(&|r| (r.damping_g >= V_G_FLOOR).then_some(r.damping_g));
    damping.extend(marks(&|_| 0.0));
    let mut frequency = lines(&|r| Some(r.frequency_hz));
    frequency.extend(marks(&|c| c.frequency_hz));
    let v_g = line_plot(&Plot {
        title: title("V-g, damping g [-] against speed [m/s]"),
        x_label: "true air speed [m/s]".into(),
        y_label: format!("damping g [-] (from {V_G_FLOOR})"),
        series: damping,
    })?;
    let v_f = line_plot(&Plot {
        title: title("V-f, frequency [Hz] against speed [m/s]"),
        x_label: "true air speed [m/s]".into(),
        y_label: "frequency [Hz]".into(),
        series: frequency,
    })?;
    Ok([v_g, v_f])
}

/// Writes `flutter.json` (the JSON `text`), `flutter.csv`, `v_g.svg` and `v_f.svg` into
/// `folder`, created.
pub fn write_folder(
    folder: &std::path::Path,
    text: &str,
    case: &FlutterCase,
    analysis: &crate::flutter::FlutterAnalysis,
) -> anyhow::Result<()> {
    use super::output::{folder_error, not_written, write_csv};
    std::fs::create_dir_all(folder).map_err(|e| folder_error(folder, e))?;
    let [v_g, v_f] = figures(case, analysis).map_err(not_written(folder.display()))?;
    write_csv(&folder.join("flutter.csv"), &csv_rows(analysis), "flutter")?;
    for (name, content) in [("flutter.json", text), ("v_g.svg", &v_g), ("v_f.svg", &v_f)] {
        let path = folder.join(name);
        std::fs::write(&path, content).map_err(|e| folder_error(&path, e))?;
    }
    Ok(())
}

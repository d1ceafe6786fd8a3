//! The folder `downwash gla` writes for a study's gust load alleviation
//! ([`crate::optimise::gla_study`]):
//!
//! - `results.csv`, one row per flight point and gust: the clean, bound and controller peaks of
//!   `|RBM|` (1 g included, over the same samples), the reductions, the hinge moment, the status
//!   and binding families, and the schedule's file;
//! - `schedules/fp{n}_h{H}_{up|down}.csv`: `time_s,i,l,value`, the control net's format with
//!   the knot's time, every control point of every knot;
//! - `controller.csv`: the tuned law per flight point, with its stability: the lowest flutter
//!   or divergence of the p-k sweep at the flight point (a quarter to twice its speed), open
//!   loop and with the law in the loop, against CS-25.629's 1.15 V_D
//!   ([`crate::optimise::gla_flutter`]); a law that is not clear marks every row of its flight
//!   point in `results.csv` (`status` gains "; law unstable below 1.15 V_D", so the row is not
//!   `optimal`);
//! - `hinge.csv`, one row per flight point, gust and starboard strip: the strip's peak hinge
//!   moment from the unsteady pressures on its movable panels under the spec's `hinge_load`,
//!   clean (the gust alone; 0 under `control`) and under the bound's schedule;
//! - `figures/`: per flight point the RBM against time in its critical gust (clean, bound,
//!   controller), the schedule's downwash over the region at its largest, and the peak RBM
//!   against the gradient.

use super::output::{folder_error, not_written, write_csv, write_text};
use super::plot::{Plot, Series, line_plot};
use crate::optimise::gla_study::{GlaCase, GlaPointOutcome};
use crate::optimise::spec::LoadedSpec;
use crate::optimise::study::PointOutcome;
use serde::Serialize;
use std::path::Path;

/// One row of `hinge.csv`: a strip's peak hinge moment in one gust (module docs).
#[derive(Debug, Serialize)]
struct HingeRow {
    flight_point: usize,
    gradient_m: f64,
    direction: &'static str,
    strip: usize,
    /// Mid-span of the strip [m].
    y_m: f64,
    hinge_load: &'static str,
    /// The 1 g trim's moment, in every peak (0 under `control`) [N m].
    one_g_nm: f64,
    clean_peak_nm: Option<f64>,
    bound_peak_nm: Option<f64>,
}

/// One row of `results.csv` (the columns first).
#[derive(Debug, Clone, Serialize)]
pub struct GlaRow {
    pub flight_point: usize,
    pub gradient_m: f64,
    pub sign: i32,
    pub status: String,
    pub rbm_clean_peak_nm: f64,
    /// The preview ceiling: the best schedule with the whole gust known in advance.
    pub rbm_preview_peak_nm: Option<f64>,
    pub rbm_controller_peak_nm: Option<f64>,
    pub reduction_preview_pct: Option<f64>,
    pub reduction_controller_pct: Option<f64>,
    /// The best causal controller from the spec's sensors (one for every gust).
    pub rbm_causal_peak_nm: Option<f64>,
    pub reduction_causal_pct: Option<f64>,
    pub causal_status: String,
    /// The causal controller closed around the open-loop transfer functions by `u = K y`.
    pub rbm_causal_resimulated_peak_nm: Option<f64>,
    /// The lowest flutter or divergence speed with the tuned law in the loop, within the
    /// flight point's sweep (controller.csv says more) [m/s].
    pub law_instability_m_s: Option<f64>,
    pub hinge_peak_nm: Option<f64>,
    pub region: String,
    /// The spec's `surface` (GLA deflects it alike on both wings: a flaperon's flap part).
    pub surface: String,
    pub schedule: String,
    /// The bound's schedule through a fresh forward response [N m].
    pub rbm_resimulated_peak_nm: Option<f64>,
    /// `reduction_preview_pct - reduction_controller_pct`.
    pub gap_points: Option<f64>,
    pub binding: String,
    /// The program's objective (Eqs. 13-14) and its RBM and hinge terms.
    pub objective: Option<f64>,
    pub objective_rbm: Option<f64>,
    pub objective_hinge: Option<f64>,
    pub knots: usize,
    /// The knots' spacing while the gust is on the aircraft [s].
    pub knot_spacing_s: f64,
    /// The knots' spacing after the gust has left the aircraft [s].
    pub settle_knot_spacing_s: f64,
    pub lp_variables: usize,
    pub lp_rows: usize,
    pub lp_nonzeros: usize,
    pub lp_rounds: usize,
    pub lp_seconds: f64,
}

#[derive(Debug, Clone, Serialize)]
struct ControllerRow {
    flight_point: usize,
    gain: Option<f64>,
    lag_s: Option<f64>,
    worst_clean_peak_nm: f64,
    worst_bound_peak_nm: Option<f64>,
    worst_controller_peak_nm: Option<f64>,
    factor_s: f64,
    bounds_s: f64,
    tuning_s: f64,
    /// The lowest flutter or divergence of the p-k sweep at the flight point, open loop and
    /// with the law in the loop, and CS-25.629's 1.15 V_D (crate::optimise::gla_flutter).
    open_loop_instability_m_s: Option<f64>,
    law_instability_m_s: Option<f64>,
    law_instability_hz: Option<f64>,
    clearance_m_s: Option<f64>,
    /// `clear`, `NOT CLEAR`, or why it was not computed.
    law_stability: String,
    flutter_s: Option<f64>,
}

/// The law's stability in words, and whether it is clear (`None`: not computed).
pub fn law_stability(gla: &GlaPointOutcome) -> (String, Option<bool>) {
    use crate::optimise::gla_flutter::Instability;
    let words = |i: Option<Instability>, structural: usize, highest: f64| match i {
        Some(i) => format!(
            "{} at {:.1} m/s ({:.2} Hz, {})",
            i.kind,
            i.velocity_m_s,
            i.frequency_hz,
            if i.mode < structural {
                format!("mode {}", i.mode + 1)
            } else {
                "the law's own root".to_string()
            }
        ),
        None => format!("none up to {highest:.1} m/s"),
    };
    match &gla.law_flutter {
        None => ("no law".to_string(), None),
        Some(Err(e)) => (format!("not computed: {e}"), None),
        Some(Ok(f)) => {
            let clear = f.clear();
            let text = format!(
                "{} against 1.15 V_D = {:.1} m/s with the law in the loop ({} open loop): {}",
                words(f.closed_loop, f.structural_modes, f.highest_speed_m_s),
                f.clearance_m_s,
                words(f.open_loop, f.structural_modes, f.highest_speed_m_s),
                if clear { "clear" } else { "NOT CLEAR" }
            );
            (text, Some(clear))
        }
    }
}

fn sign_word(amplitude: f64) -> &'static str {
    if amplitude > 0.0 { "up" } else { "down" }
}

/// Every row, schedule and figure of the study's GLA.
pub fn write_gla(
    folder: &Path,
    loaded: &LoadedSpec,
    lattice: &crate::aero::Lattice,
    points: &[PointOutcome],
) -> anyhow::Result<Vec<GlaRow>> {
    for sub in ["schedules", "figures"] {
        std::fs::create_dir_all(folder.join(sub)).map_err(|e| folder_error(folder, e))?;
    }
    let region = super::optimise::region_text(&loaded.spec.region);
    let mut rows = Vec::new();
    let mut controllers = Vec::new();
    let mut causals = Vec::new();
    let mut hinges = Vec::new();
    for point in points {
        let n = point.flight_point;
        let Some(gla) = &point.gla else {
            // No HQ optimum: no budgets, no GLA problem.
            for &h in &loaded
                .spec
                .gla
                .as_ref()
                .map_or(vec![], |g| g.gradients_m.clone())
            {
                rows.push(unsolved_row(n, h, &region, &loaded.spec.surface, point));
            }
            continue;
        };
        for case in &gla.cases {
            let b = &case.bound;
            for (j, strip) in gla.hinges.iter().enumerate() {
                hinges.push(HingeRow {
                    flight_point: n,
                    gradient_m: b.gust.gradient_m,
                    direction: b.gust.direction(),
                    strip: j,
                    y_m: strip.y_m,
                    hinge_load: gla.hinge_load.name(),
                    one_g_nm: strip.one_g,
                    clean_peak_nm: b.hinge_clean_peaks_nm.get(j).copied(),
                    bound_peak_nm: b.hinge_bound_peaks_nm.get(j).copied(),
                });
            }
        }
        let (stability, clear) = law_stability(gla);
        let flutter = gla.law_flutter.as_ref().and_then(|f| f.as_ref().ok());
        for (g, case) in gla.cases.iter().enumerate() {
            let mut row = case_row(folder, point, gla, case, &region, &loaded.spec.surface)?;
            row.law_instability_m_s = flutter.and_then(|f| f.closed_loop.map(|i| i.velocity_m_s));
            if clear == Some(false) {
                // A law that is unstable within the envelope's margin is no answer.
                row.status += "; law unstable below 1.15 V_D";
            }
            if let Some(causal) = &gla.causal {
                let o = &causal.outcome;
                row.causal_status = PointOutcome::status(Some(&o.solution));
                row.rbm_causal_peak_nm = o.rbm_causal_peak_nm[g];
                row.reduction_causal_pct =
                    o.rbm_causal_peak_nm[g].map(|p| case.bound.reduction_pct(p));
                row.rbm_causal_resimulated_peak_nm = causal.resimulated_peak_nm[g];
            }
            rows.push(row);
        }
        if let Some(causal) = &gla.causal {
            super::gla_causal::write_causal(folder, n, causal)?;
            causals.push(super::gla_causal::summary_row(n, gla, causal));
        }
        let worst = |f: &dyn Fn(&GlaCase) -> Option<f64>| -> Option<f64> {
            gla.cases
                .iter()
                .map(f)
                .try_fold(0.0_f64, |m, v| Some(m.max(v?)))
        };
        controllers.push(ControllerRow {
            flight_point: n,
            gain: gla.law.map(|l| l.gain),
            lag_s: gla.law.map(|l| l.lag_s),
            worst_clean_peak_nm: worst(&|c| Some(c.bound.rbm_clean_peak_nm)).unwrap_or(0.0),
            worst_bound_peak_nm: worst(&|c| c.bound.rbm_bound_peak_nm),
            worst_controller_peak_nm: worst(&|c| c.controller_peak_nm),
            factor_s: gla.factor_s,
            bounds_s: gla.bounds_s,
            tuning_s: gla.tuning_s,
            open_loop_instability_m_s: flutter.and_then(|f| f.open_loop.map(|i| i.velocity_m_s)),
            law_instability_m_s: flutter.and_then(|f| f.closed_loop.map(|i| i.velocity_m_s)),
            law_instability_hz: flutter.and_then(|f| f.closed_loop.map(|i| i.frequency_hz)),
            clearance_m_s: flutter.map(|f| f.clearance_m_s),
            law_stability: stability,
            flutter_s: flutter.map(|f| f.tables_s + f.sweeps_s),
        });
        write_figures(folder, lattice, point, gla)?;
    }
    write_csv(&folder.join("results.csv"), &rows, "results")?;
    write_csv(&folder.join("controller.csv"), &controllers, "controller")?;
    write_csv(&folder.join("hinge.csv"), &hinges, "hinge")?;
    if !causals.is_empty() {
        write_csv(&folder.join("causal.csv"), &causals, "causal")?;
    }
    Ok(rows)
}

fn unsolved_row(n: usize, h: f64, region: &str, surface: &str, point: &PointOutcome) -> GlaRow {
    GlaRow {
        flight_point: n,
        gradient_m: h,
        sign: 0,
        status: format!("not solved (HQ {})", point.hq.status()),
        rbm_clean_peak_nm: 0.0,
        rbm_preview_peak_nm: None,
        rbm_controller_peak_nm: None,
        reduction_preview_pct: None,
        reduction_controller_pct: None,
        rbm_causal_peak_nm: None,
        reduction_causal_pct: None,
        causal_status: String::new(),
        rbm_causal_resimulated_peak_nm: None,
        law_instability_m_s: None,
        hinge_peak_nm: None,
        region: region.to_string(),
        surface: surface.to_string(),
        schedule: String::new(),
        rbm_resimulated_peak_nm: None,
        gap_points: None,
        binding: String::new(),
        objective: None,
        objective_rbm: None,
        objective_hinge: None,
        knots: 0,
        knot_spacing_s: 0.0,
        settle_knot_spacing_s: 0.0,
        lp_variables: 0,
        lp_rows: 0,
        lp_nonzeros: 0,
        lp_rounds: 0,
        lp_seconds: 0.0,
    }
}

fn case_row(
    folder: &Path,
    point: &PointOutcome,
    gla: &GlaPointOutcome,
    case: &GlaCase,
    region: &str,
    surface: &str,
) -> anyhow::Result<GlaRow> {
    let b = &case.bound;
    let n = point.flight_point;
    let word = b.gust.direction();
    let mut schedule_file = String::new();
    if let Some(s) = &b.schedule {
        schedule_file = format!("schedules/fp{n}_h{}_{word}.csv", b.gust.gradient_m);
        write_schedule(
            &folder.join(&schedule_file),
            &gla.stations.per_point(s),
            point.model.spline.n_ctrl_u(),
        )?;
    }
    let reduction = |p: Option<f64>| p.map(|p| b.reduction_pct(p));
    let (bound, controller) = (
        reduction(b.rbm_bound_peak_nm),
        reduction(case.controller_peak_nm),
    );
    let mut families: Vec<&str> = b.solution.binding.iter().map(|x| x.family.name()).collect();
    families.sort_unstable();
    families.dedup();
    Ok(GlaRow {
        flight_point: n,
        gradient_m: b.gust.gradient_m,
        sign: if b.gust.amplitude_m_s > 0.0 { 1 } else { -1 },
        status: PointOutcome::status(Some(&b.solution)),
        rbm_clean_peak_nm: b.rbm_clean_peak_nm,
        rbm_preview_peak_nm: b.rbm_bound_peak_nm,
        rbm_controller_peak_nm: case.controller_peak_nm,
        reduction_preview_pct: bound,
        reduction_controller_pct: controller,
        rbm_causal_peak_nm: None,
        reduction_causal_pct: None,
        causal_status: String::new(),
        rbm_causal_resimulated_peak_nm: None,
        law_instability_m_s: None,
        hinge_peak_nm: b.hinge_peak_nm,
        region: region.to_string(),
        surface: surface.to_string(),
        schedule: schedule_file,
        rbm_resimulated_peak_nm: b.rbm_resimulated_peak_nm,
        gap_points: bound.zip(controller).map(|(a, c)| a - c),
        binding: families.join(";"),
        objective: b.objective_rbm.map(|_| b.solution.objective),
        objective_rbm: b.objective_rbm,
        objective_hinge: b.objective_rbm.map(|r| b.solution.objective - r),
        knots: b.schedule.as_ref().map_or(0, |s| s.values[0].len()),
        knot_spacing_s: b.spacings_s[0],
        settle_knot_spacing_s: b.spacings_s[1],
        lp_variables: b.variables,
        lp_rows: b.rows,
        lp_nonzeros: b.nonzeros,
        lp_rounds: b.rounds,
        lp_seconds: b.seconds,
    })
}

/// `time_s,i,l,value`: every control point at every knot, exact decimal values.
pub fn write_schedule(
    path: &Path,
    schedule: &crate::gust::response::Schedule,
    n_u: usize,
) -> anyhow::Result<()> {
    let mut text = String::from("time_s,i,l,value\n");
    let knots = schedule.values.first().map_or(0, Vec::len);
    for k in 0..knots {
        let t = schedule.times_s[k];
        for (c, values) in schedule.values.iter().enumerate() {
            text += &format!("{t},{},{},{}\n", c % n_u, c / n_u, values[k]);
        }
    }
    std::fs::write(path, text).map_err(|e| folder_error(path, e))?;
    Ok(())
}

/// The figures of one flight point (module docs).
fn write_figures(
    folder: &Path,
    lattice: &crate::aero::Lattice,
    point: &PointOutcome,
    gla: &GlaPointOutcome,
) -> anyhow::Result<()> {
    let n = point.flight_point;
    let Some(critical) = gla.cases.iter().max_by(|a, b| {
        a.bound
            .rbm_clean_peak_nm
            .total_cmp(&b.bound.rbm_clean_peak_nm)
    }) else {
        return Ok(());
    };
    let t = &critical.traces;
    let series = |label: &str, values: &[f64], colour: usize, dashed: bool| Series {
        label: label.to_string(),
        points: values
            .iter()
            .enumerate()
            .map(|(s, v)| [s as f64 * t.dt_s, *v])
            .collect(),
        dashed,
        markers: false,
        colour,
    };
    let mut lines = vec![series("clean", &t.clean, 0, false)];
    if !t.bound.is_empty() {
        lines.push(series("bound (best schedule)", &t.bound, 1, false));
    }
    if !t.controller.is_empty() {
        lines.push(series("load-factor law", &t.controller, 2, true));
    }
    let gust = critical.bound.gust;
    let svg = line_plot(&Plot {
        title: format!(
            "root bending moment [N m], H {} m {} gust, flight point {n} (1 g included)",
            gust.gradient_m,
            gust.direction()
        ),
        x_label: "time [s]".into(),
        y_label: "root bending moment [N m]".into(),
        series: lines,
    })
    .map_err(not_written("the RBM history figure"))?;
    write_text(&folder.join(format!("figures/fp{n}_rbm_history.svg")), &svg)?;
    if let Some(schedule) = &critical.bound.schedule {
        // The schedule's downwash per station against time: the map over span and time.
        let lines: Vec<Series> = (0..schedule.values.len())
            .map(|g| Series {
                label: format!("station {g}"),
                points: schedule.values[g]
                    .iter()
                    .enumerate()
                    .map(|(k, v)| [schedule.times_s[k], *v])
                    .collect(),
                dashed: g % 2 == 1,
                markers: false,
                colour: g / 2,
            })
            .collect();
        let svg = line_plot(&Plot {
            title: format!(
                "bound's schedule per spanwise station, downwash [rad], H {} m {}, flight point {n}",
                gust.gradient_m,
                gust.direction()
            ),
            x_label: "time [s]".into(),
            y_label: "downwash [rad]".into(),
            series: lines,
        })
        .map_err(not_written("the schedule figure"))?;
        write_text(&folder.join(format!("figures/fp{n}_schedule.svg")), &svg)?;
        write_map(folder, lattice, point, gla, schedule)?;
    }
    let peaks =
        |label: &str, f: &dyn Fn(&GlaCase) -> Option<f64>, colour: usize, sign: f64| Series {
            label: format!("{label} ({})", sign_word(sign)),
            points: gla
                .cases
                .iter()
                .filter(|c| c.bound.gust.amplitude_m_s * sign > 0.0)
                .filter_map(|c| f(c).map(|v| [c.bound.gust.gradient_m, v]))
                .collect(),
            dashed: sign < 0.0,
            markers: true,
            colour,
        };
    let mut lines = Vec::new();
    for sign in [1.0, -1.0] {
        lines.push(peaks(
            "clean",
            &|c| Some(c.bound.rbm_clean_peak_nm),
            0,
            sign,
        ));
        lines.push(peaks("bound", &|c| c.bound.rbm_bound_peak_nm, 1, sign));
        lines.push(peaks("law", &|c| c.controller_peak_nm, 2, sign));
    }
    lines.retain(|s| !s.points.is_empty());
    let svg = line_plot(&Plot {
        title: format!(
            "peak root bending moment [N m] against the gust gradient H [m], flight point {n}"
        ),
        x_label: "gradient H [m]".into(),
        y_label: "peak root bending moment [N m]".into(),
        series: lines,
    })
    .map_err(not_written("the peak figure"))?;
    write_text(&folder.join(format!("figures/fp{n}_peak_rbm.svg")), &svg)?;
    Ok(())
}

/// The schedule's downwash on the region's panels at its knot of largest magnitude.
fn write_map(
    folder: &Path,
    lattice: &crate::aero::Lattice,
    point: &PointOutcome,
    gla: &GlaPointOutcome,
    schedule: &crate::gust::response::Schedule,
) -> anyhow::Result<()> {
    let knots = schedule.values.first().map_or(0, Vec::len);
    let Some(k) = (0..knots).max_by(|&a, &b| {
        let most = |k: usize| {
            schedule
                .values
                .iter()
                .fold(0.0_f64, |m, v| m.max(v[k].abs()))
        };
        most(a).total_cmp(&most(b))
    }) else {
        return Ok(());
    };
    let per_point = gla.stations.per_point(schedule);
    let net: Vec<f64> = per_point.values.iter().map(|v| v[k]).collect();
    let model = &point.model;
    let downwash = model.basis.row_downwash(&net);
    let svg = super::movables::region_map(
        &format!(
            "bound's downwash w [rad] at t {:.3} s (its largest), flight point {}",
            schedule.times_s[k], point.flight_point
        ),
        lattice,
        model.panels.surface,
        &model.basis,
        &downwash,
    )
    .map_err(not_written("the downwash map"))?;
    write_text(
        &folder.join(format!("figures/fp{}_downwash_map.svg", point.flight_point)),
        &svg,
    )
}

//! What a finished sweep writes, from its store alone (so that a run, a resumed run, a merge
//! and `downwash export` write the same bytes): `results.csv` (one row per region x weighting x
//! flight point, then the refined rows), `pareto.csv` (each front point once), `pareto_gust.csv`
//! with `[gla]`, `nets/` (the exact and refined rows' MLA nets, for `downwash trim`),
//! `discretised.csv`, `figures/`, `summary.json` and `report.txt`.
//!
//! `results.csv` is streamed from the store, one row at a time, so its size is not bounded by
//! memory; only the exact and refined rows (a few per weighting) are held. Every file is
//! listed in the folder's manifest before it is written ([`Manifest`]), so a kill while the
//! outputs are written leaves a folder that `--resume` takes back and writes again.
//!
//! Nothing here prints: [`write_report`] returns the text of `report.txt`, which the CLI
//! prints.

use super::finite;
use super::folder::Manifest;
use super::output::{folder_error, not_written, region_text, write_net};
use crate::sweep::execute::{self, Row, Stage};
use crate::sweep::spec::LoadedSweep;
use crate::sweep::store::{Store, StoreError};
use serde::Serialize;
use std::path::Path;

/// One row of `results.csv` and `pareto.csv`.
#[derive(Debug, Clone, Serialize)]
struct CsvRow {
    y1: f64,
    y2: f64,
    c_mov: f64,
    dy_cp: f64,
    w_hinge: f64,
    w_rbm: f64,
    flight_point: usize,
    q_pa: f64,
    objective: Option<f64>,
    rbm_reduction_pct: Option<f64>,
    hinge_roll_nm: Option<f64>,
    hinge_mla_nm: Option<f64>,
    hinge_all_nm: Option<f64>,
    feasible: bool,
    status: String,
    stage: &'static str,
    /// Refined rows: why the refinement stopped (`converged`, `at a bound`, `at a kink`,
    /// `out of trials`, `no gradient`).
    refine_stop: String,
    region: String,
    surface: &'static str,
    manoeuvre: &'static str,
    net: String,
    /// The region's GLA answers over the `[gla]` gusts (exact rows; empty without `[gla]`):
    /// the preview ceiling, the tuned law and the causal controller (empty without sensors).
    gust_rbm_clean_nm: Option<f64>,
    gust_rbm_preview_nm: Option<f64>,
    gust_reduction_preview_pct: Option<f64>,
    gust_rbm_law_nm: Option<f64>,
    gust_reduction_law_pct: Option<f64>,
    gust_rbm_causal_nm: Option<f64>,
    gust_reduction_causal_pct: Option<f64>,
    gust_causal_status: String,
    gust_hinge_nm: Option<f64>,
    gust_status: String,
    /// The largest GLA objective over the gusts, and the MLA objective plus it (the combined
    /// objective of HQ + MLA + GLA: the programs share only the HQ budgets).
    gust_objective: Option<f64>,
    combined_objective: Option<f64>,
}

fn net_path(row: &Row) -> String {
    format!(
        "nets/fp{}_r{}_w{}{}.csv",
        row.flight_point,
        row.region_index,
        row.weighting + 1,
        if row.stage == Stage::Refined {
            "_refined"
        } else {
            ""
        }
    )
}

fn csv_row(row: &Row) -> CsvRow {
    let exact = row.net.is_some();
    CsvRow {
        y1: row.region.y1,
        y2: row.region.y2,
        c_mov: row.region.c_mov,
        dy_cp: row.region.dy_cp,
        w_hinge: row.weights[0],
        w_rbm: row.weights[1],
        flight_point: row.flight_point,
        q_pa: row.q_pa,
        objective: row.objective,
        rbm_reduction_pct: row.rbm_reduction_pct,
        hinge_roll_nm: row.hinge_roll_nm,
        hinge_mla_nm: row.hinge_mla_nm,
        hinge_all_nm: row.hinge_all_nm,
        feasible: row.feasible,
        status: row.status.clone(),
        stage: row.stage.name(),
        refine_stop: row.refine_stop.clone().unwrap_or_default(),
        region: if exact {
            region_text(&row.region)
        } else {
            String::new()
        },
        surface: if exact { "flap" } else { "" },
        manoeuvre: if exact { "M1b" } else { "" },
        net: if exact { net_path(row) } else { String::new() },
        gust_rbm_clean_nm: row.gust.as_ref().map(|g| g.rbm_clean_nm),
        gust_rbm_preview_nm: row.gust.as_ref().and_then(|g| g.rbm_preview_nm),
        gust_reduction_preview_pct: row.gust.as_ref().and_then(|g| g.reduction_preview_pct),
        gust_rbm_law_nm: row.gust.as_ref().and_then(|g| g.rbm_law_nm),
        gust_reduction_law_pct: row.gust.as_ref().and_then(|g| g.reduction_law_pct),
        gust_rbm_causal_nm: row.gust.as_ref().and_then(|g| g.rbm_causal_nm),
        gust_reduction_causal_pct: row.gust.as_ref().and_then(|g| g.reduction_causal_pct),
        gust_causal_status: row
            .gust
            .as_ref()
            .and_then(|g| g.causal_status.clone())
            .unwrap_or_default(),
        gust_hinge_nm: row.gust.as_ref().and_then(|g| g.hinge_nm),
        gust_status: row
            .gust
            .as_ref()
            .map_or_else(String::new, |g| g.status.clone()),
        gust_objective: row.gust.as_ref().and_then(|g| g.objective),
        combined_objective: row
            .objective
            .zip(row.gust.as_ref().and_then(|g| g.objective))
            .map(|(mla, gla)| mla + gla),
    }
}

/// A CSV of rows that must all be finite, as bytes.
fn csv_bytes(rows: &[CsvRow], what: &str) -> anyhow::Result<Vec<u8>> {
    finite::check(rows).map_err(|found| {
        anyhow::anyhow!("{what}: a non-finite number, {found}; nothing was written")
    })?;
    let mut writer = csv::Writer::from_writer(Vec::new());
    for row in rows {
        writer.serialize(row)?;
    }
    Ok(writer.into_inner()?)
}

/// What [`write_tables`] found in the store.
pub struct Tables {
    /// The exact and refined rows, in row order (what the fronts and the best layouts are
    /// made of).
    pub solved: Vec<Row>,
    pub screened: usize,
    pub exact: usize,
    pub refined: usize,
    pub pareto: usize,
}

/// Writes `results.csv` (streamed), `nets/`, `pareto.csv`, `pareto_gust.csv` (with gust
/// columns) and `figures/pareto_fronts.svg` of the store's rows at `flight_points` (from 1).
pub fn write_tables(
    manifest: &mut Manifest,
    folder: &Path,
    store: &Store,
    flight_points: &[usize],
) -> anyhow::Result<Tables> {
    use std::io::Write;
    let results = folder.join("results.csv");
    manifest
        .announce(&["results.csv"])
        .map_err(|e| folder_error(folder, e))?;
    let file = std::fs::File::create(&results).map_err(|e| folder_error(&results, e))?;
    let mut writer = csv::Writer::from_writer(std::io::BufWriter::new(file));
    let mut tables = Tables {
        solved: Vec::new(),
        screened: 0,
        exact: 0,
        refined: 0,
        pareto: 0,
    };
    for &fp in flight_points {
        store
            .for_each_reported_row(fp, |row| {
                let line = csv_row(row);
                finite::check(std::slice::from_ref(&line)).map_err(|found| {
                    StoreError::Refused(format!(
                        "results.csv: a non-finite number, {found}; the file is incomplete"
                    ))
                })?;
                writer
                    .serialize(line)
                    .map_err(|e| StoreError::Refused(format!("results.csv: {e}")))?;
                match row.stage {
                    Stage::Screen => {}
                    Stage::Exact => tables.exact += 1,
                    Stage::Refined => tables.refined += 1,
                }
                if row.stage != Stage::Screen {
                    tables.solved.push(row.clone());
                }
                Ok(())
            })
            .map_err(|e| anyhow::anyhow!("{}: {e}", results.display()))?;
    }
    writer
        .into_inner()
        .map_err(|e| anyhow::anyhow!("{}: {e}", results.display()))?
        .flush()
        .map_err(|e| folder_error(&results, e))?;
    tables.screened = store.row_count(Stage::Screen)?;
    let nets: Vec<(String, &Row)> = tables
        .solved
        .iter()
        .filter(|r| r.net.is_some())
        .map(|r| (net_path(r), r))
        .collect();
    manifest
        .announce(&nets.iter().map(|(p, _)| p.as_str()).collect::<Vec<_>>())
        .map_err(|e| folder_error(folder, e))?;
    std::fs::create_dir_all(folder.join("nets")).map_err(|e| folder_error(folder, e))?;
    for (path, row) in &nets {
        if let Some(net) = &row.net {
            write_net(folder, path, row.n_ctrl_u, &[net])?;
        }
    }
    let pareto = execute::pareto(&tables.solved);
    tables.pareto = pareto.len();
    let front: Vec<CsvRow> = pareto.iter().copied().map(csv_row).collect();
    let write = |manifest: &mut Manifest, name: &str, bytes: &[u8]| -> anyhow::Result<()> {
        manifest
            .write(name, bytes)
            .map_err(|e| folder_error(&folder.join(name), e).into())
    };
    write(manifest, "pareto.csv", &csv_bytes(&front, "pareto.csv")?)?;
    if tables.solved.iter().any(|r| r.gust.is_some()) {
        let gust: Vec<CsvRow> = execute::pareto_gust(&tables.solved)
            .into_iter()
            .map(csv_row)
            .collect();
        write(
            manifest,
            "pareto_gust.csv",
            &csv_bytes(&gust, "pareto_gust.csv")?,
        )?;
    }
    if let Some(svg) = super::sweep::fronts(&pareto).map_err(not_written("figures"))? {
        write(manifest, "figures/pareto_fronts.svg", svg.as_bytes())?;
    }
    Ok(tables)
}

/// `discretised.csv`: every Pareto row as K = 0 (continuous) ..= `outputs.discretise_k_max`
/// rigid flaps, re-trimmed in the pull-up; returns how many front rows it holds. Nothing when
/// `discretise_k_max` is 0, or when the MLA case is not the pull-up M1b that `trim` knows.
pub fn write_discretised(
    manifest: &mut Manifest,
    folder: &Path,
    sweep: &LoadedSweep,
    solved: &[Row],
) -> anyhow::Result<usize> {
    let k_max = sweep.spec.outputs.discretise_k_max;
    let pull_up = crate::trim::Manoeuvre::PullUp.load_factor();
    if k_max == 0 || sweep.spec.mla.load_factor != pull_up {
        return Ok(0);
    }
    let front = execute::pareto(solved);
    let table = crate::sweep::discretise::discretise_front(sweep, &front, k_max)?;
    let mut writer = csv::Writer::from_writer(Vec::new());
    finite::check(&table).map_err(|found| {
        anyhow::anyhow!("discretised.csv: a non-finite number, {found}; nothing was written")
    })?;
    for row in &table {
        writer.serialize(row)?;
    }
    manifest
        .write("discretised.csv", writer.into_inner()?)
        .map_err(|e| folder_error(&folder.join("discretised.csv"), e))?;
    Ok(front.len())
}

/// The best feasible exact or refined row of every flight point (from 1) and weighting
/// (`None` where none is).
pub type Best<'a> = Vec<(usize, usize, Option<&'a Row>)>;

pub fn best_rows<'a>(sweep: &LoadedSweep, solved: &'a [Row]) -> Best<'a> {
    let mut out = Vec::new();
    for &i in &sweep.flight_points {
        for k in 0..sweep.spec.mla.weights.len() {
            let best = solved
                .iter()
                .filter(|r| r.flight_point == i + 1 && r.weighting == k && r.feasible)
                .min_by(|a, b| {
                    let value = |r: &Row| r.objective.unwrap_or(f64::INFINITY);
                    value(a).total_cmp(&value(b))
                });
            out.push((i + 1, k, best));
        }
    }
    out
}

/// `value` with `decimals` decimals, or `-` where it does not exist (never `NaN` in a report).
fn fixed(value: Option<f64>, decimals: usize) -> String {
    match value {
        Some(v) if v.is_finite() => format!("{v:.decimals$}"),
        _ => "-".to_string(),
    }
}

/// `figures/best_fp{n}_w{k}.svg`: the downwash of every best layout on the lattice, its roll
/// (HQ) net above its pull-up (MLA) net, each with its own colour scale, the region outlined.
/// The journal keeps only the MLA net, so the roll is solved again for the maps
/// ([`execute::roll_states`]).
pub fn best_maps(
    manifest: &mut Manifest,
    folder: &Path,
    sweep: &LoadedSweep,
    best: &Best,
) -> anyhow::Result<()> {
    use super::{MapPane, PanelPatch, downwash_maps};
    use crate::movables::{
        BasisMatrix, SplineSurface, SurfacePanels, SurfaceSpec, lifting_surface,
    };
    let aircraft = &sweep.aircraft;
    let file = sweep.aircraft_path.display().to_string();
    let lattice =
        crate::aero::Lattice::new(aircraft, false).map_err(|e| e.into_input_error(&file))?;
    let (surface, _) = lifting_surface(
        aircraft,
        sweep.spec.lifting_surface.as_deref(),
        &file,
        "lifting_surface",
    )?;
    let panels = SurfacePanels::new(&lattice, surface);
    let outline: Vec<[[f64; 2]; 4]> = lattice
        .panels
        .iter()
        .filter(|p| p.surface == surface)
        .map(|p| p.corners.map(|c| [c.x, c.y]))
        .collect();
    let shown: Vec<(usize, usize, &Row)> = best
        .iter()
        .filter_map(|&(n, k, row)| Some((n, k, row.filter(|r| r.net.is_some())?)))
        .collect();
    let rows: Vec<&Row> = shown.iter().map(|s| s.2).collect();
    let rolls = execute::roll_states(sweep, &rows)?;
    for ((n, k, row), roll) in shown.into_iter().zip(rolls) {
        let spline = SplineSurface::new(row.region, SurfaceSpec::default(), panels.span_m)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let basis = BasisMatrix::build(&spline, &panels).map_err(|e| anyhow::anyhow!("{e}"))?;
        let patches = |net: &[f64]| -> Vec<PanelPatch> {
            basis
                .rows
                .iter()
                .zip(basis.row_downwash(net))
                .map(|(r, w)| PanelPatch {
                    corners: lattice.panels[r.panel].corners.map(|c| [c.x, c.y]),
                    w,
                })
                .collect()
        };
        let mut panes = Vec::new();
        if let Some(roll) = roll {
            // The starboard wing's flaperon: its flap net plus its aileron net.
            let starboard: Vec<f64> = roll
                .flap
                .iter()
                .zip(&roll.aileron)
                .map(|(f, a)| f + a)
                .collect();
            panes.push(MapPane {
                heading: format!(
                    "HQ net: the {} deg/s roll at 1 g (flap + aileron, starboard)",
                    sweep.spec.hq.roll_rate_deg_s
                ),
                patches: patches(&starboard),
            });
        }
        panes.push(MapPane {
            heading: format!(
                "MLA net: the {} g pull-up, RBM reduced {}",
                sweep.spec.mla.load_factor,
                row.rbm_reduction_pct
                    .map_or("-".to_string(), |r| format!("{r:.1} %"))
            ),
            patches: patches(row.net.as_deref().unwrap_or_default()),
        });
        let title = format!(
            "Downwash w [rad] of the best layout, fp {n}, w = [{}, {}]: {} (outlined)",
            row.weights[0],
            row.weights[1],
            region_text(&row.region)
        );
        let name = format!("figures/best_fp{n}_w{}.svg", k + 1);
        let region = panels.region_outline(&row.region);
        let svg = downwash_maps(&title, &outline, &region, &panes).map_err(not_written(&name))?;
        manifest
            .write(&name, svg)
            .map_err(|e| folder_error(&folder.join(&name), e))?;
    }
    Ok(())
}

/// The timings and counts of the run that wrote a folder (they differ between a run, a resumed
/// run and a merge of the same sweep; `summary.json` keeps them under `run`).
#[derive(Debug, Clone, Copy, Default)]
pub struct RunTimes {
    pub screened_now: usize,
    pub setup_s: f64,
    pub screen_s: f64,
    pub exact_s: f64,
    pub refine_s: f64,
}

/// The best layout of every flight point and weighting, written to `report.txt`; returns its
/// text (for the CLI to print).
pub fn write_report(
    manifest: &mut Manifest,
    sweep: &LoadedSweep,
    (tables, times): (&Tables, &RunTimes),
    best: &Best,
    folder: &Path,
) -> anyhow::Result<String> {
    use std::fmt::Write as _;
    let mut text = String::new();
    writeln!(
        text,
        "sweep {}: {} regions x {} weightings: {} candidates screened ({} in this run, in {:.1} s: {:.0}/s), {} solved exactly in {:.1} s, {} layouts refined in {:.1} s",
        sweep.source(),
        sweep.candidates.regions.len(),
        sweep.spec.mla.weights.len(),
        tables.screened,
        times.screened_now,
        times.screen_s,
        times.screened_now as f64 / times.screen_s.max(1e-9),
        tables.exact,
        times.exact_s,
        tables.refined,
        times.refine_s
    )?;
    for &(n, k, row) in best {
        let w = sweep.spec.mla.weights[k];
        match row {
            Some(r) => writeln!(
                text,
                "  fp {n} w {w:?}: best ({}) {} objective {}, RBM reduced {} %, hinge {} N m",
                r.stage.name(),
                region_text(&r.region),
                fixed(r.objective, 4),
                // A reduction that rounds to zero reads "0.0", not "-0.0".
                fixed(
                    r.rbm_reduction_pct
                        .map(|v| if v.abs() < 0.05 { 0.0 } else { v }),
                    1
                ),
                fixed(r.hinge_all_nm, 0)
            )
            .and_then(|()| match &r.gust {
                Some(g) => writeln!(
                    text,
                    "    gusts: design RBM {} N m clean, {} N m preview ceiling (increment reduced {} %), law {} %, causal {} %, hinge {} N m, {}{}",
                    fixed(Some(g.rbm_clean_nm), 0),
                    fixed(g.rbm_preview_nm, 0),
                    fixed(g.reduction_preview_pct, 1),
                    fixed(g.reduction_law_pct, 1),
                    fixed(g.reduction_causal_pct, 1),
                    fixed(g.hinge_nm, 0),
                    g.status,
                    match &g.causal_status {
                        Some(status) if status != &g.status => format!(" (causal {status})"),
                        _ => String::new(),
                    }
                ),
                None => Ok(()),
            })?,
            None => writeln!(text, "  fp {n} w {w:?}: no feasible exact layout")?,
        }
    }
    manifest
        .write("report.txt", &text)
        .map_err(|e| folder_error(&folder.join("report.txt"), e))?;
    Ok(text)
}

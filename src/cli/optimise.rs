//! `downwash optimise SPEC.toml [SPEC2.toml] --out DIR [--dump-problems DIR2]`: reads the
//! specs, runs the study of [`crate::optimise::study`] and writes what it found: results,
//! control nets, binding constraints, fronts, a summary, figures (and Table 6 for two specs).

use super::finite_json;
use crate::model::InputError;
use crate::movables::Region;
use crate::optimise::export::Exporter;
use crate::optimise::pareto::FrontPoint;
use crate::optimise::spec::{self, LoadedSpec};
use crate::optimise::study::{self, PointOutcome, StudyResult};
use crate::optimise::{OptimiseError, Solution};
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct OptimiseArgs {
    /// One or more optimisation specs (`sweeps/paper.toml`); with two, Table 6 compares them.
    #[arg(required = true)]
    pub specs: Vec<PathBuf>,
    /// Output folder (created); with several specs, one sub-folder per spec.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write every LP solved in clarabel's JSON format, with an index.csv.
    #[arg(long)]
    pub dump_problems: Option<PathBuf>,
    /// Write into `--out` even if it holds files downwash did not write.
    #[arg(long)]
    pub force: bool,
}

/// One row of `results.csv`.
#[derive(Debug, Clone, Serialize)]
pub struct ResultRow {
    pub flight_point: usize,
    pub mach: f64,
    pub q_pa: f64,
    pub problem: &'static str,
    pub w_hinge: Option<f64>,
    pub w_rbm: Option<f64>,
    pub status: String,
    pub objective: Option<f64>,
    pub alpha_deg: Option<f64>,
    pub eta_deg: Option<f64>,
    pub p_deg_s: Option<f64>,
    pub rbm_nm: Option<f64>,
    pub rbm_clean_nm: f64,
    pub rbm_ratio: Option<f64>,
    pub rbm_reduction_pct: Option<f64>,
    pub hinge_roll_nm: Option<f64>,
    pub hinge_mla_nm: Option<f64>,
    pub hinge_all_nm: Option<f64>,
    pub hinge_max_nm: Option<f64>,
    pub region: String,
    pub surface: &'static str,
    pub net: String,
    pub manoeuvre: &'static str,
}

#[derive(Debug, Clone, Serialize)]
struct BindingRow {
    flight_point: usize,
    problem: String,
    family: &'static str,
    constraint: String,
    dual: f64,
}

#[derive(Debug, Clone, Serialize)]
struct ParetoRow {
    flight_point: usize,
    method: &'static str,
    rbm_reduction_pct: f64,
    rbm_ratio: f64,
    hinge_all_nm: f64,
    w_hinge: f64,
    w_rbm: f64,
    epsilon: Option<f64>,
    net: String,
}

/// The `--region` text of a region.
pub fn region_text(r: &Region) -> String {
    format!(
        "y1={},y2={},c_mov={},dy_cp={}",
        r.y1, r.y2, r.c_mov, r.dy_cp
    )
}

/// Claims an output folder ([`crate::report::folder`]): one holding a file downwash did not
/// write is bad input (exit code 2), naming the file.
pub(crate) fn claim_output(folder: &Path, working: &[&str], force: bool) -> anyhow::Result<()> {
    use crate::report::folder::{self, FolderError};
    folder::claim(folder, working, force).map_err(|e| match e {
        FolderError::Foreign(_) => InputError::flag(
            "--out",
            folder.display(),
            format!("{e}: choose another --out, or add --force to write there anyway"),
        )
        .into(),
        FolderError::Locked(_) => InputError::flag("--out", folder.display(), e.to_string()).into(),
        FolderError::Io(io) => folder_error(folder, io).into(),
    })
}

pub(crate) fn folder_error(path: &Path, e: impl std::fmt::Display) -> InputError {
    InputError::new(
        "command line",
        "--out",
        path.display(),
        format!("cannot write: {e}"),
    )
}

/// Writes a CSV of rows that must all be finite.
pub(crate) fn write_csv<T: Serialize>(path: &Path, rows: &[T], what: &str) -> anyhow::Result<()> {
    crate::report::finite::check(rows).map_err(|found| {
        anyhow::anyhow!("{what}: a non-finite number, {found}; nothing was written")
    })?;
    let mut writer = csv::Writer::from_writer(Vec::new());
    for row in rows {
        writer.serialize(row)?;
    }
    let text = String::from_utf8(writer.into_inner()?)?;
    std::fs::write(path, text).map_err(|e| folder_error(path, e))?;
    Ok(())
}

/// Writes the net file `folder/name`: `i,l,value` or `i,l,flap,aileron`, every control point
/// once; refused, naming the file and the control point, if a value is not finite.
pub(crate) fn write_net(
    folder: &Path,
    name: &str,
    n_u: usize,
    columns: &[&[f64]],
) -> anyhow::Result<()> {
    let labels: &[&str] = if columns.len() == 2 {
        &["flap", "aileron"]
    } else {
        &["value"]
    };
    for (column, label) in columns.iter().zip(labels) {
        crate::report::finite::check_all(column.iter().copied(), || label.to_string())
            .map_err(super::not_written(name))?;
    }
    let mut text = format!("i,l,{}\n", labels.join(","));
    for c in 0..columns[0].len() {
        let values: Vec<String> = columns.iter().map(|v| format!("{}", v[c])).collect();
        text += &format!("{},{},{}\n", c % n_u, c / n_u, values.join(","));
    }
    let path = folder.join(name);
    std::fs::write(&path, text).map_err(|e| folder_error(&path, e))?;
    Ok(())
}

/// Writes a study's GLA outputs into a folder (`downwash gla`'s writer, handed in by the
/// command table so that the two commands do not import each other).
pub type GlaWriter<'a> = &'a dyn Fn(&Path, &LoadedSpec, &StudyResult) -> anyhow::Result<()>;

pub fn run(
    args: &OptimiseArgs,
    write_gla: GlaWriter<'_>,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let specs: Vec<LoadedSpec> = args
        .specs
        .iter()
        .map(|p| spec::load(p))
        .collect::<Result<_, _>>()?;
    claim_output(&args.out, &[], args.force)?;
    let mut tables = Vec::new();
    for loaded in &specs {
        let folder = if specs.len() == 1 {
            args.out.clone()
        } else {
            let stem = loaded
                .path
                .file_stem()
                .map_or("spec".into(), |s| s.to_string_lossy().into_owned());
            args.out.join(stem)
        };
        let dump = match &args.dump_problems {
            None => None,
            Some(d) if specs.len() == 1 => Some(d.clone()),
            Some(d) => Some(d.join(folder.file_name().unwrap_or_default())),
        };
        let exporter = dump
            .as_ref()
            .map(|d| {
                Exporter::new(d).map_err(|e| {
                    InputError::new(
                        "command line",
                        "--dump-problems",
                        d.display(),
                        format!("cannot write: {e}"),
                    )
                })
            })
            .transpose()?;
        let result = study::run(loaded, exporter.as_ref()).map_err(|e| explain(e, loaded))?;
        let rows = write_study(&folder, loaded, &result)?;
        if loaded.spec.gla.is_some() {
            // HQ + MLA + GLA: the budgets HQ leaves bound both (`downwash gla`'s outputs).
            let gla = folder.join("gla");
            write_gla(&gla, loaded, &result)?;
            writeln!(out, "GLA results written to {}", gla.display())?;
        }
        if let (Some(exporter), Some(d)) = (&exporter, &dump) {
            let n = exporter.finish().map_err(|e| anyhow::anyhow!(e))?;
            writeln!(out, "{n} problems written to {}", d.display())?;
        }
        print_summary(out, loaded, &result, &rows, &folder)?;
        tables.push((loaded.clone(), rows));
    }
    if tables.len() == 2 {
        let path = args.out.join("table6.csv");
        write_csv(&path, &table6(&tables[0].1, &tables[1].1), "table6")?;
        writeln!(out, "Table 6 written to {}", path.display())?;
    }
    crate::report::folder::record(&args.out).map_err(|e| folder_error(&args.out, e))?;
    Ok(())
}

/// Bad input in the error: the spec's own errors as they are, a flight point's trim failure
/// explained as `downwash trim` explains it (divergence, stiffness, zero speed...).
pub(super) fn explain(error: OptimiseError, spec: &LoadedSpec) -> anyhow::Error {
    match error {
        OptimiseError::Input(e) => e.into(),
        OptimiseError::FlightPoint(n, e) => {
            super::trim::explain(e, &spec.aircraft_path, (n > 0).then_some(n))
        }
        OptimiseError::GustLoads(e) => {
            let inertia = crate::model::Aircraft::from_file(&spec.aircraft_path)
                .ok()
                .and_then(|a| a.mass?.pitch_inertia);
            super::explain_gust_loads(e, &spec.aircraft_path, inertia)
        }
        other => other.into(),
    }
}

/// Table 6: RBM reduction per flight point of two specs (the first weighting's MLA rows).
#[derive(Debug, Clone, Serialize)]
struct Table6Row {
    flight_point: usize,
    q_pa: f64,
    first_reduction_pct: Option<f64>,
    second_reduction_pct: Option<f64>,
    paper_full_te_pct: Option<f64>,
    paper_partial_te_pct: Option<f64>,
}

fn table6(first: &[ResultRow], second: &[ResultRow]) -> Vec<Table6Row> {
    // Paper Table 6 at q = 9.4, 11.7 and 12.8 kPa.
    let paper = |q: f64| match (q / 100.0).round() as i64 {
        94 => (Some(7.6), Some(8.5)),
        117 => (Some(23.6), Some(23.4)),
        128 => (Some(30.5), Some(29.1)),
        _ => (None, None),
    };
    let mla = |rows: &[ResultRow], n: usize| {
        rows.iter()
            .find(|r| r.problem == "MLA" && r.flight_point == n)
            .and_then(|r| r.rbm_reduction_pct)
    };
    first
        .iter()
        .filter(|r| r.problem == "HQ")
        .map(|r| {
            let (full, partial) = paper(r.q_pa);
            Table6Row {
                flight_point: r.flight_point,
                q_pa: r.q_pa,
                first_reduction_pct: mla(first, r.flight_point),
                second_reduction_pct: mla(second, r.flight_point),
                paper_full_te_pct: full,
                paper_partial_te_pct: partial,
            }
        })
        .collect()
}

fn binding_rows(point: usize, problem: &str, solution: Option<&Solution>) -> Vec<BindingRow> {
    solution.map_or_else(Vec::new, |s| {
        s.binding
            .iter()
            .map(|b| BindingRow {
                flight_point: point,
                problem: problem.to_string(),
                family: b.family.name(),
                constraint: b.label.clone(),
                dual: b.dual,
            })
            .collect()
    })
}

/// A row with only what every row of a flight point has.
fn blank_row(point: &PointOutcome, region: &str) -> ResultRow {
    ResultRow {
        flight_point: point.flight_point,
        mach: point.model.mach,
        q_pa: point.model.q_pa,
        problem: "HQ",
        w_hinge: None,
        w_rbm: None,
        status: String::new(),
        objective: None,
        alpha_deg: None,
        eta_deg: None,
        p_deg_s: None,
        rbm_nm: None,
        rbm_clean_nm: point.rbm_clean_1g_nm,
        rbm_ratio: None,
        rbm_reduction_pct: None,
        hinge_roll_nm: None,
        hinge_mla_nm: None,
        hinge_all_nm: None,
        hinge_max_nm: None,
        region: region.to_string(),
        surface: "flaperon",
        net: String::new(),
        manoeuvre: "M0",
    }
}

/// The HQ row of a flight point, its net written.
fn hq_row(folder: &Path, point: &PointOutcome, region: &str) -> anyhow::Result<ResultRow> {
    let row = ResultRow {
        status: point.hq.status(),
        ..blank_row(point, region)
    };
    let Some(s) = &point.hq.state else {
        return Ok(row);
    };
    let net = format!("nets/fp{}_hq.csv", point.flight_point);
    let n_u = point.model.spline.n_ctrl_u();
    write_net(folder, &net, n_u, &[&s.flap, &s.aileron])?;
    let ratio = s.rbm_nm.abs() / point.rbm_clean_1g_nm;
    Ok(ResultRow {
        objective: Some(s.hinge_nm),
        alpha_deg: Some(s.alpha.to_degrees()),
        eta_deg: Some(s.eta.to_degrees()),
        p_deg_s: Some(s.p.to_degrees()),
        rbm_nm: Some(s.rbm_nm),
        rbm_ratio: Some(ratio),
        rbm_reduction_pct: Some(100.0 * (1.0 - ratio)),
        hinge_roll_nm: Some(s.hinge_nm),
        hinge_all_nm: Some(s.hinge_nm),
        net,
        ..row
    })
}

/// The MLA row of weighting `k` of a flight point, its net written.
fn mla_row(
    folder: &Path,
    point: &PointOutcome,
    region: &str,
    k: usize,
) -> anyhow::Result<ResultRow> {
    let mla = &point.mla[k];
    let roll = point.hq.state.as_ref().map(|s| s.hinge_nm);
    let row = ResultRow {
        problem: "MLA",
        w_hinge: Some(mla.weights.hinge),
        w_rbm: Some(mla.weights.rbm),
        status: PointOutcome::status(mla.solution.as_ref()),
        rbm_clean_nm: point.rbm_clean_nm,
        surface: "flap",
        manoeuvre: "M1b",
        hinge_roll_nm: roll,
        hinge_max_nm: point.hinge_max_nm,
        ..blank_row(point, region)
    };
    let (Some(s), Some(roll)) = (&mla.state, roll) else {
        return Ok(row);
    };
    let net = format!("nets/fp{}_mla_w{}.csv", point.flight_point, k + 1);
    let n_u = point.model.spline.n_ctrl_u();
    write_net(folder, &net, n_u, &[&s.net])?;
    Ok(ResultRow {
        objective: mla.objective,
        alpha_deg: Some(s.alpha.to_degrees()),
        eta_deg: Some(s.eta.to_degrees()),
        p_deg_s: Some(0.0),
        rbm_nm: Some(s.rbm_nm),
        rbm_ratio: Some(s.rbm_ratio),
        rbm_reduction_pct: Some(100.0 * (1.0 - s.rbm_ratio)),
        hinge_mla_nm: Some(s.hinge_nm),
        hinge_all_nm: Some(roll + s.hinge_nm),
        net,
        ..row
    })
}

fn write_study(
    folder: &Path,
    spec: &LoadedSpec,
    result: &StudyResult,
) -> anyhow::Result<Vec<ResultRow>> {
    let nets = folder.join("nets");
    std::fs::create_dir_all(&nets).map_err(|e| folder_error(folder, e))?;
    let region = region_text(&spec.spec.region);
    let mut rows = Vec::new();
    let mut binding = Vec::new();
    let mut pareto = Vec::new();
    for point in &result.points {
        let n = point.flight_point;
        rows.push(hq_row(folder, point, &region)?);
        binding.extend(binding_rows(n, "HQ", Some(&point.hq.solution)));
        for k in 0..point.mla.len() {
            rows.push(mla_row(folder, point, &region, k)?);
            let label = format!("MLA w{}", k + 1);
            binding.extend(binding_rows(n, &label, point.mla[k].solution.as_ref()));
        }
        for (k, p) in point.front.points.iter().enumerate() {
            pareto.push(pareto_row(folder, n, point.model.spline.n_ctrl_u(), k, p)?);
        }
    }
    write_csv(&folder.join("results.csv"), &rows, "results")?;
    write_csv(&folder.join("binding.csv"), &binding, "binding")?;
    if spec.spec.pareto.is_some() {
        write_csv(&folder.join("pareto.csv"), &pareto, "pareto")?;
    }
    let summary = summary(spec, result, &rows);
    let text = finite_json(&summary, "summary")?;
    std::fs::write(folder.join("summary.json"), text + "\n")
        .map_err(|e| folder_error(folder, e))?;
    write_figures(folder, result)?;
    Ok(rows)
}

/// The study's figures in `DIR/figures`, refused whole if any number in one is not finite.
fn write_figures(folder: &Path, result: &StudyResult) -> anyhow::Result<()> {
    let figures = crate::report::study::figures(result).map_err(super::not_written("figures"))?;
    let dir = folder.join("figures");
    std::fs::create_dir_all(&dir).map_err(|e| folder_error(&dir, e))?;
    for (name, svg) in figures {
        std::fs::write(dir.join(&name), svg).map_err(|e| folder_error(&dir, e))?;
    }
    let centres = crate::report::study::centres_of_pressure(result);
    write_csv(
        &dir.join("fig11_centres_of_pressure.csv"),
        &centres,
        "centres of pressure",
    )
}

fn pareto_row(
    folder: &Path,
    n: usize,
    n_u: usize,
    k: usize,
    p: &FrontPoint,
) -> anyhow::Result<ParetoRow> {
    let net = format!("nets/fp{n}_pareto_{}_{k}.csv", p.method.name());
    write_net(folder, &net, n_u, &[&p.state.net])?;
    Ok(ParetoRow {
        flight_point: n,
        method: p.method.name(),
        rbm_reduction_pct: 100.0 * (1.0 - p.state.rbm_ratio),
        rbm_ratio: p.state.rbm_ratio,
        hinge_all_nm: p.hinge_all_nm,
        w_hinge: p.weights.hinge,
        w_rbm: p.weights.rbm,
        epsilon: p.epsilon,
        net,
    })
}

fn summary(spec: &LoadedSpec, result: &StudyResult, rows: &[ResultRow]) -> serde_json::Value {
    let count = |problem: &str, optimal: bool| {
        rows.iter()
            .filter(|r| r.problem == problem && (r.status == "optimal") == optimal)
            .count()
    };
    let points: Vec<serde_json::Value> = result
        .points
        .iter()
        .map(|p| {
            serde_json::json!({
                "flight_point": p.flight_point,
                "q_pa": p.model.q_pa,
                "n_control_points": p.model.n_ctrl(),
                "n_strips": p.model.strips.len(),
                "hq_status": p.hq.status(),
                "hq_iterations": p.hq.solution.iterations,
                "hinge_max_nm": p.hinge_max_nm,
                "least_rbm_ratio": p.front.least_rbm_ratio,
                "front_vertices": p.front.points.iter().filter(|f| f.method == crate::optimise::pareto::Method::Exact).count(),
                "front_lps": p.front.solves,
                "front_error": p.front.error.as_ref().map(|e| format!("{}: {}", e.what, e.status)),
                "seconds": p.seconds,
            })
        })
        .collect();
    serde_json::json!({
        "spec": spec.path,
        "aircraft": spec.aircraft_path,
        "region": spec.spec.region,
        "rows": rows.len(),
        "hq_optimal": count("HQ", true),
        "hq_not_optimal": count("HQ", false),
        "mla_optimal": count("MLA", true),
        "mla_not_optimal": count("MLA", false),
        "statuses": rows.iter().map(|r| format!("{} {} fp{}: {}", r.problem, r.w_hinge.map_or(String::new(), |w| format!("w_hinge {w} w_rbm {}", r.w_rbm.unwrap_or(0.0))), r.flight_point, r.status)).collect::<Vec<_>>(),
        "seconds": {
            "flight_point_setups": result.setup_s,
            "envelope": result.envelope_s,
            "total": result.total_s,
        },
        "points": points,
    })
}

fn print_summary(
    out: &mut dyn std::io::Write,
    spec: &LoadedSpec,
    result: &StudyResult,
    rows: &[ResultRow],
    folder: &Path,
) -> anyhow::Result<()> {
    let show =
        |v: Option<f64>, digits: usize| v.map_or("-".to_string(), |v| format!("{v:.digits$}"));
    writeln!(
        out,
        "{}: {} flight points in {:.2} s",
        spec.path.display(),
        result.points.len(),
        result.total_s
    )?;
    writeln!(
        out,
        "  {:>3} {:>8} {:>4} {:>8} {:>8} {:>8} {:>10} {:>12}  status",
        "fp", "q [Pa]", "", "alpha", "eta", "p", "RBM red.", "hinge [Nm]"
    )?;
    for r in rows {
        writeln!(
            out,
            "  {:>3} {:>8.0} {:>4} {:>8} {:>8} {:>8} {:>9}% {:>12}  {}",
            r.flight_point,
            r.q_pa,
            r.problem,
            show(r.alpha_deg, 2),
            show(r.eta_deg, 2),
            show(r.p_deg_s, 2),
            show(r.rbm_reduction_pct, 1),
            show(r.hinge_all_nm, 0),
            r.status
        )?;
    }
    writeln!(out, "  written to {}", folder.display())?;
    Ok(())
}

//! The folder `downwash optimise` writes for a study ([`crate::optimise::study`]):
//! `results.csv` (one row per flight point and problem), the control nets in `nets/`,
//! `binding.csv` (the binding constraints and their duals), `pareto.csv`, `summary.json`, the
//! figures of [`super::study`], and Table 6 when two specs are compared.

pub use super::output::region_text;
use super::output::{finite_json, folder_error, not_written, write_csv, write_net};
use crate::optimise::Solution;
use crate::optimise::pareto::FrontPoint;
use crate::optimise::spec::LoadedSpec;
use crate::optimise::study::{PointOutcome, StudyResult};
use serde::Serialize;
use std::path::Path;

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

/// Table 6: RBM reduction per flight point of two specs (the first weighting's MLA rows).
#[derive(Debug, Clone, Serialize)]
pub struct Table6Row {
    flight_point: usize,
    q_pa: f64,
    first_reduction_pct: Option<f64>,
    second_reduction_pct: Option<f64>,
    paper_full_te_pct: Option<f64>,
    paper_partial_te_pct: Option<f64>,
}

pub fn table6(first: &[ResultRow], second: &[ResultRow]) -> Vec<Table6Row> {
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

/// Writes the study's files into `folder` and returns its rows of `results.csv`.
pub fn write_study(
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
    let figures = crate::report::study::figures(result).map_err(not_written("figures"))?;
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

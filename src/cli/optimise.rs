//! `downwash optimise SPEC.toml [SPEC2.toml] --out DIR [--dump-problems DIR2]`: reads the
//! specs, runs the study of [`crate::optimise::study`] and writes what it found: results,
//! control nets, binding constraints, fronts, a summary, figures (and Table 6 for two specs).

use crate::model::InputError;
use crate::optimise::OptimiseError;
use crate::optimise::export::Exporter;
use crate::optimise::spec::{self, LoadedSpec};
use crate::optimise::study::{self, StudyResult};
use crate::report::optimise::{ResultRow, table6, write_study};
use clap::Args;
use std::path::{Path, PathBuf};

pub use crate::report::optimise::region_text;
pub(crate) use crate::report::output::{folder_error, write_csv};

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

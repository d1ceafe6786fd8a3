//! `downwash gla SPEC --out DIR [--dump-problems DIR2]`: gust load alleviation on an optimise
//! spec with a `[gla]` table ([`crate::optimise::gla`], [`crate::optimise::gla_study`]). The
//! study runs HQ first at every flight point (its budgets bound the schedules), then, per gust,
//! the bound and the tuned load-factor law; [`crate::report::gla`] writes its results,
//! schedules, controllers, hinge moments and figures, and this prints their table.

use super::optimise::{claim_output, folder_error};
use crate::model::InputError;
use crate::optimise::export::Exporter;
use crate::optimise::spec;
use crate::optimise::study;
use crate::report::gla::law_stability;
use clap::Args;
use std::path::PathBuf;

pub use crate::report::gla::{GlaRow, write_gla};

#[derive(Debug, Args)]
pub struct GlaArgs {
    /// An optimisation spec with a [gla] table (`sweeps/paper_gla.toml`).
    pub spec: PathBuf,
    /// Output folder (created).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write every LP solved (the last program of each gust) in clarabel's JSON format,
    /// with an index.csv.
    #[arg(long)]
    pub dump_problems: Option<PathBuf>,
    /// Write into `--out` even if it holds files downwash did not write.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &GlaArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let loaded = spec::load(&args.spec)?;
    if loaded.spec.gla.is_none() {
        return Err(InputError::new(
            loaded.source(),
            "gla",
            "(missing)",
            "downwash gla needs a [gla] table (gradients, sign, rate, knots, weights)",
        )
        .into());
    }
    claim_output(&args.out, &[], args.force)?;
    let exporter = args
        .dump_problems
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
    let result =
        study::run(&loaded, exporter.as_ref()).map_err(|e| super::optimise::explain(e, &loaded))?;
    let rows = write_gla(&args.out, &loaded, result.setup.lattice(), &result.points)?;
    if let (Some(exporter), Some(d)) = (&exporter, &args.dump_problems) {
        let n = exporter.finish().map_err(|e| anyhow::anyhow!(e))?;
        writeln!(out, "{n} problems written to {}", d.display())?;
    }
    print_table(out, &rows)?;
    for point in &result.points {
        if let Some(gla) = &point.gla {
            let (text, _) = law_stability(gla);
            writeln!(out, "  fp {:>2} law stability: {text}", point.flight_point)?;
        }
    }
    writeln!(
        out,
        "results, schedules and figures written to {} ({:.1} s)",
        args.out.display(),
        result.total_s
    )?;
    crate::report::folder::record(&args.out).map_err(|e| folder_error(&args.out, e))?;
    Ok(())
}

fn print_table(out: &mut dyn std::io::Write, rows: &[GlaRow]) -> anyhow::Result<()> {
    writeln!(
        out,
        "  fp   H [m]  sign  clean peak [N m]  preview [N m]  controller [N m]  law %  causal %  preview %  LP s  status"
    )?;
    let show = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |v| format!("{v:.*}", p));
    for r in rows {
        writeln!(
            out,
            "  {:>2}  {:>6.1}  {:>+4}  {:>16.4e}  {:>13}  {:>16}  {:>5}  {:>8}  {:>9}  {:>4.2}  {}",
            r.flight_point,
            r.gradient_m,
            r.sign,
            r.rbm_clean_peak_nm,
            r.rbm_preview_peak_nm
                .map_or("-".into(), |v| format!("{v:.4e}")),
            r.rbm_controller_peak_nm
                .map_or("-".into(), |v| format!("{v:.4e}")),
            show(r.reduction_controller_pct, 1),
            show(r.reduction_causal_pct, 1),
            show(r.reduction_preview_pct, 2),
            r.lp_seconds,
            if r.causal_status.is_empty() || r.causal_status == r.status {
                r.status.clone()
            } else {
                format!("{} (causal {})", r.status, r.causal_status)
            }
        )?;
    }
    Ok(())
}

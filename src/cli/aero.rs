//! `downwash aero`: CL, CL_alpha, Cm, centre of pressure and span loads of the rigid aircraft;
//! with `--reduced-frequency`, the doublet-lattice pressures of a complex downwash
//! ([`crate::aero::dlm`]).

use super::{finite_flag, finite_json, load_lattice, mach_flag};
use crate::aero::{LatticeModel, steady_analysis};
use crate::model::InputError;
use crate::report::aero::oscillatory_json;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct AeroArgs {
    /// Aircraft model (TOML).
    pub model: PathBuf,
    /// Free-stream Mach number, 0 <= M < 1.
    #[arg(long, allow_negative_numbers = true)]
    pub mach: f64,
    /// Angle of attack [deg] (the steady analysis).
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "reduced_frequency"
    )]
    pub alpha_deg: Option<f64>,
    /// Nastran's reduced frequency `k = omega c_ref / (2 U)`: solve the doublet-lattice method
    /// for `--downwash` instead of the steady analysis.
    #[arg(
        long,
        requires = "downwash",
        conflicts_with = "alpha_deg",
        allow_negative_numbers = true
    )]
    pub reduced_frequency: Option<f64>,
    /// A complex downwash per panel, normalised by U: CSV `panel,re,im`, panels in the order
    /// of `downwash mesh` (of the same model, half or `--full`).
    #[arg(long, requires = "reduced_frequency")]
    pub downwash: Option<PathBuf>,
    /// Solve the explicit full model instead of the half model with images.
    #[arg(long)]
    pub full: bool,
    /// Print one JSON object instead of the text report.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &AeroArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let mach = mach_flag(args.mach)?;
    if let Some(k) = args.reduced_frequency {
        return oscillatory(args, mach, k, out);
    }
    let alpha_deg = finite_flag("--alpha-deg", args.alpha_deg.unwrap_or_default())?;
    if alpha_deg.abs() > 90.0 {
        return Err(InputError::flag(
            "--alpha-deg",
            alpha_deg,
            "must lie within +-90 deg (and the linear VLM means little beyond +-15)",
        )
        .into());
    }
    let (aircraft, lattice) = load_lattice(&args.model, args.full)?;
    let result = steady_analysis(&aircraft, &lattice, mach, alpha_deg).map_err(|e| {
        super::explain_aero(&e, &args.model.display().to_string())
            .map_or_else(|| anyhow::Error::from(e), Into::into)
    })?;
    if args.json {
        let mut value = serde_json::to_value(&result)?;
        value["model"] = serde_json::to_value(lattice.model)?;
        value["n_panels"] = lattice.len().into();
        writeln!(out, "{}", finite_json(&value, "aero")?)?;
        return Ok(());
    }
    finite_json(&result, "aero")?;
    let model = match lattice.model {
        LatticeModel::Half => "half model with symmetric images",
        LatticeModel::Full => "explicit full model",
    };
    writeln!(
        out,
        "{}: {} panels, {model}",
        args.model.display(),
        lattice.len()
    )?;
    writeln!(out, "Mach {mach:.3}, alpha {alpha_deg:.3} deg")?;
    let c = &result.coefficients;
    writeln!(out, "  CL        {:>10.5}", c.cl)?;
    writeln!(out, "  CL_alpha  {:>10.5} per rad", result.cl_alpha)?;
    writeln!(
        out,
        "  Cm        {:>10.5}   about x = {:.3} m",
        c.cm, aircraft.reference.moment_point[0]
    )?;
    match c.x_cp {
        Some(x_cp) => writeln!(out, "  x_cp      {x_cp:>10.4} m")?,
        None => writeln!(out, "  x_cp      undefined (CL = 0)")?,
    }
    writeln!(out, "span load:")?;
    writeln!(
        out,
        "  {:<10} {:>5} {:>9} {:>9} {:>11}",
        "surface", "side", "y [m]", "c_l", "c_l c/c_ref"
    )?;
    for s in &result.span_load {
        let side = match s.side {
            crate::aero::Side::Right => "right",
            crate::aero::Side::Left => "left",
        };
        writeln!(
            out,
            "  {:<10} {:>5} {:>9.4} {:>9.5} {:>11.5}",
            s.surface, side, s.y, s.cl, s.cl_c_cref
        )?;
    }
    Ok(())
}

/// `--reduced-frequency`: the DLM pressures of a complex downwash, and CL and Cm (complex).
fn oscillatory(
    args: &AeroArgs,
    mach: f64,
    k: f64,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    use crate::aero::{Symmetry, dlm};
    if !k.is_finite() || k < 0.0 {
        return Err(
            InputError::flag("--reduced-frequency", k, "must be a finite number >= 0").into(),
        );
    }
    let (aircraft, lattice) = load_lattice(&args.model, args.full)?;
    let path = args.downwash.as_ref().expect("clap requires --downwash");
    let w = crate::aero::downwash_csv::read_downwash(super::open_csv(path)?, lattice.len())?;
    let frequency = 2.0 * k / aircraft.reference.chord;
    let unsteady = dlm::Oscillatory::assemble(
        &lattice,
        mach,
        frequency,
        Symmetry::Symmetric,
        dlm::Approximation::Desmarais,
    )
    .map_err(|e| {
        super::explain_aero(&e, &args.model.display().to_string())
            .map_or_else(|| anyhow::Error::from(e), Into::into)
    })?;
    let dcp = unsteady.dcp(&w);
    // serde_json writes a non-finite number as null: refuse it here, by panel.
    if let Some(i) = dcp
        .iter()
        .position(|c| !c.re.is_finite() || !c.im.is_finite())
    {
        anyhow::bail!(
            "aero: the pressure of panel {i} is not a finite number; nothing was written (is a receiving point on another box's edge?)"
        );
    }
    let (value, re, im) = oscillatory_json(&aircraft, &lattice, mach, k, &dcp);
    let value = finite_json(&value, "aero")?;
    if args.json {
        writeln!(out, "{value}")?;
    } else {
        writeln!(
            out,
            "{}: {} panels, doublet-lattice method, Mach {mach:.3}, k = {k} (omega / U = {frequency:.5} 1/m)",
            args.model.display(),
            lattice.len()
        )?;
        writeln!(out, "  CL  {:>12.6} {:+.6}i", re.cl, im.cl)?;
        writeln!(out, "  Cm  {:>12.6} {:+.6}i", re.cm, im.cm)?;
    }
    Ok(())
}

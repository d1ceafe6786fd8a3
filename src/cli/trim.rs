//! `downwash trim`, `downwash loads`, `downwash divergence` and `downwash effectiveness`: the
//! flexible aircraft at its flight points.

use super::{emit, mach_flag};
use crate::aero::{SteadyVlm, Symmetry};
use crate::aeroelastic::{
    AeroelasticError, Coupling, FlexibleOperator, control_effectiveness, divergence_q,
    pressure_per_displacement,
};
use crate::model::{Aircraft, InputError};
use crate::movables::SurfaceSpec;
use crate::structure::Structure;
use crate::trim::{Manoeuvre, TrimError, TrimSetup, limit_loads, trim_with};
use clap::Args;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct TrimArgs {
    /// Aircraft model (TOML).
    pub model: PathBuf,
    /// Flight point, counted from 1 in file order.
    #[arg(long)]
    pub flight_point: usize,
    /// M0 (1 g), M1a (-1 g), M1b (2.5 g), M2a (roll and push), M2b (roll and pull), or roll.
    #[arg(long)]
    pub manoeuvre: String,
    /// Roll rate for `--manoeuvre roll` [deg/s], starboard wing down positive.
    #[arg(long, allow_negative_numbers = true)]
    pub roll_rate_deg_s: Option<f64>,
    /// Rigid aerodynamics: the structure deforms under the loads but does not feed back.
    #[arg(long)]
    pub rigid: bool,
    /// Solve the explicit full model instead of the half model with images.
    #[arg(long)]
    pub full: bool,
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub movable: super::movables::MovableArgs,
}

#[derive(Debug, Args)]
pub struct LoadsArgs {
    pub model: PathBuf,
    /// CSV file for the envelope.
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long)]
    pub rigid: bool,
}

#[derive(Debug, Args)]
pub struct DivergenceArgs {
    pub model: PathBuf,
    #[arg(long)]
    pub mach: f64,
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct EffectivenessArgs {
    pub model: PathBuf,
    #[arg(long)]
    pub flight_point: usize,
    /// Chord fraction of the movable part of each strip that gets the downwash increment.
    #[arg(long, default_value_t = 0.2)]
    pub chord_fraction: f64,
    #[arg(long)]
    pub json: bool,
}

/// Turns a trim failure into an input error where the model or the flags are at fault.
fn explain(error: TrimError, path: &Path, flight_point: Option<usize>) -> anyhow::Error {
    let file = path.display().to_string();
    match &error {
        TrimError::Aeroelastic(AeroelasticError::Divergence { q_pa, .. }) => match flight_point {
            Some(n) => InputError::new(
                file,
                format!("flight_point[{}].q_pa", n - 1),
                q_pa,
                error.to_string(),
            )
            .into(),
            None => InputError::new(file, "flight_point", q_pa, error.to_string()).into(),
        },
        TrimError::NoFlightPoint(_) => InputError::flag(
            "--flight-point",
            flight_point.unwrap_or(0),
            error.to_string(),
        )
        .into(),
        TrimError::ZeroSpeed(i) => InputError::new(
            file,
            format!("flight_point[{i}].mach"),
            0,
            error.to_string(),
        )
        .into(),
        TrimError::NoAileron => {
            InputError::new(file, "control", "(no aileron)", error.to_string()).into()
        }
        _ => error.into(),
    }
}

fn flight_point_flag(n: usize, aircraft: &Aircraft) -> Result<usize, InputError> {
    if n == 0 || n > aircraft.flight_points.len() {
        return Err(InputError::flag(
            "--flight-point",
            n,
            format!(
                "the model has {} flight points, counted from 1",
                aircraft.flight_points.len()
            ),
        ));
    }
    Ok(n)
}

pub fn run_trim(args: &TrimArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let roll_rate = args
        .roll_rate_deg_s
        .map(|p| super::finite_flag("--roll-rate-deg-s", p))
        .transpose()?;
    let manoeuvre =
        Manoeuvre::parse(&args.manoeuvre, roll_rate.map(f64::to_radians)).ok_or_else(|| {
            if args.manoeuvre.eq_ignore_ascii_case("roll") {
                InputError::flag(
                    "--manoeuvre",
                    &args.manoeuvre,
                    "a steady roll needs --roll-rate-deg-s",
                )
            } else {
                InputError::flag(
                    "--manoeuvre",
                    &args.manoeuvre,
                    "unknown manoeuvre; expected M0, M1a, M1b, M2a, M2b or roll",
                )
            }
        })?;
    let aircraft = Aircraft::from_file(&args.model)?;
    let n = flight_point_flag(args.flight_point, &aircraft)?;
    let setup = TrimSetup::new(
        &aircraft,
        &args.model.display().to_string(),
        args.full,
        args.rigid,
    )?;
    let file = args.model.display().to_string();
    let movable =
        super::movables::Movable::from_args(&aircraft, &setup.lattice, &args.movable, &file)?;
    let point = setup
        .flight_point(n - 1)
        .map_err(|e| explain(e, &args.model, Some(n)))?;
    let extra = movable.as_ref().map(|(m, _)| m.outputs(&setup, &point));
    let result = trim_with(&setup, &point, manoeuvre, extra.as_ref())
        .map_err(|e| explain(e, &args.model, Some(n)))?;
    let hinge = movable
        .as_ref()
        .map(|(m, _)| m.hinge_moments(&setup, &result));
    if args.json {
        let mut value = serde_json::to_value(&result)?;
        if let (Some((m, surface_name)), Some(strips)) = (&movable, &hinge) {
            value["hinge_moment_total"] = crate::movables::hinge::total(strips).into();
            value["hinge_moment_strips"] = serde_json::to_value(strips)?;
            let case = super::movables::MovableCase {
                model: std::fs::canonicalize(&args.model).unwrap_or_else(|_| args.model.clone()),
                flight_point: n,
                manoeuvre: manoeuvre.id().to_string(),
                roll_rate_deg_s: roll_rate,
                full: args.full,
                rigid: args.rigid,
                lifting_surface: surface_name.clone(),
                region: m.region,
                spec: Some(SurfaceSpec {
                    degree_u: m.spline.knots_u.degree,
                    degree_v: m.spline.knots_v.degree,
                    n_ctrl_u: m.spline.n_ctrl_u(),
                }),
                nets: m.nets.clone(),
            };
            value["movable"] = serde_json::to_value(case)?;
        }
        writeln!(out, "{value}")?;
        return Ok(());
    }
    writeln!(
        out,
        "{}: {} at flight point {} (Mach {}, q {} Pa, U {:.1} m/s), {}",
        args.model.display(),
        result.manoeuvre,
        n,
        result.mach,
        result.q_pa,
        result.speed_m_s,
        if args.rigid {
            "rigid aerodynamics"
        } else {
            "flexible"
        }
    )?;
    writeln!(out, "  n_z              {:>12.4}", result.n_z)?;
    writeln!(out, "  alpha            {:>12.4} deg", result.alpha_deg)?;
    writeln!(out, "  elevator eta     {:>12.4} deg", result.eta_deg)?;
    writeln!(out, "  aileron xi       {:>12.4} deg", result.xi_deg)?;
    writeln!(out, "  roll rate p      {:>12.4} deg/s", result.p_deg_s)?;
    writeln!(out, "  pitch rate q     {:>12.4} deg/s", result.q_deg_s)?;
    writeln!(out, "  lift             {:>12.1} N", result.lift_n)?;
    writeln!(
        out,
        "  residuals        lift {:.3e} N, pitch {:.3e} N m, roll {:.3e} N m",
        result.residuals.lift_n, result.residuals.pitch_moment_nm, result.residuals.roll_moment_nm
    )?;
    writeln!(
        out,
        "  tip deflection   {:>12.4} m",
        result.tip_deflection_m
    )?;
    writeln!(out, "  tip twist        {:>12.4} deg", result.tip_twist_deg)?;
    if let (Some((m, _)), Some(strips)) = (&movable, &hinge) {
        writeln!(
            out,
            "  movable          {} over {}",
            m.nets.kind().name(),
            m.region
        )?;
        writeln!(
            out,
            "  hinge moment     {:>12.1} N m (sum of |M_strip| over {} strips)",
            crate::movables::hinge::total(strips),
            strips.len()
        )?;
    }
    writeln!(
        out,
        "section loads (local beam frame; My nose up positive):"
    )?;
    writeln!(
        out,
        "  {:<5} {:>6} {:>8} {:>12} {:>13} {:>12}",
        "side", "eta", "y [m]", "Fz [N]", "Mx [N m]", "My [N m]"
    )?;
    for l in &result.section_loads {
        writeln!(
            out,
            "  {:<5} {:>6.3} {:>8.3} {:>12.1} {:>13.1} {:>12.1}",
            l.side.name(),
            l.eta,
            l.y,
            l.fz,
            l.mx,
            l.my
        )?;
    }
    Ok(())
}

pub fn run_loads(args: &LoadsArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let aircraft = Aircraft::from_file(&args.model)?;
    let setup = TrimSetup::new(
        &aircraft,
        &args.model.display().to_string(),
        false,
        args.rigid,
    )?;
    if setup.structure.is_none() {
        return Err(InputError::new(
            args.model.display().to_string(),
            "structure",
            "(missing)",
            "limit loads need a [structure]",
        )
        .into());
    }
    let mut failing_point = None;
    let envelope = limit_loads(&setup, |done, total| {
        failing_point = Some(done + 1);
        eprintln!("downwash loads: flight point {done} of {total} done");
    })
    .map_err(|e| explain(e, &args.model, failing_point.or(Some(1))))?;
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record([
        "eta",
        "y_m",
        "fz_min_n",
        "fz_max_n",
        "mx_min_nm",
        "mx_max_nm",
        "my_min_nm",
        "my_max_nm",
        "fz_min_case",
        "fz_max_case",
        "mx_min_case",
        "mx_max_case",
        "my_min_case",
        "my_max_case",
    ])?;
    for s in &envelope {
        let numbers = [
            s.eta,
            s.y,
            s.fz[0].value,
            s.fz[1].value,
            s.mx[0].value,
            s.mx[1].value,
            s.my[0].value,
            s.my[1].value,
        ];
        let mut record: Vec<String> = numbers.iter().map(|v| format!("{v:.6e}")).collect();
        for b in [&s.fz[0], &s.fz[1], &s.mx[0], &s.mx[1], &s.my[0], &s.my[1]] {
            record.push(b.case.clone());
        }
        writer.write_record(&record)?;
    }
    let text = String::from_utf8(writer.into_inner()?)?;
    emit(Some(&args.out), &text, out)?;
    writeln!(
        out,
        "limit-load envelope of {} stations written to {}",
        envelope.len(),
        args.out.display()
    )?;
    Ok(())
}

pub fn run_divergence(args: &DivergenceArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let mach = mach_flag(args.mach)?;
    let (aircraft, lattice) = super::load_lattice(&args.model, false)?;
    let file = args.model.display().to_string();
    let structure = Structure::new(&aircraft, false).ok_or_else(|| {
        InputError::new(
            &file,
            "structure",
            "(missing)",
            "divergence needs a [structure]",
        )
    })?;
    let coupling = Coupling::new(&lattice, &structure);
    let mut q = [None, None];
    for (slot, symmetry) in q
        .iter_mut()
        .zip([Symmetry::Symmetric, Symmetry::Antisymmetric])
    {
        let vlm = SteadyVlm::new(&lattice, mach, symmetry)?;
        let qw = pressure_per_displacement(&vlm, &coupling);
        *slot = divergence_q(&structure, (&coupling.force_to_nodes * &qw).as_ref())?;
    }
    let lowest = q
        .iter()
        .flatten()
        .copied()
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))));
    if args.json {
        let value = serde_json::json!({
            "mach": mach,
            "q_divergence_pa": lowest,
            "q_divergence_symmetric_pa": q[0],
            "q_divergence_antisymmetric_pa": q[1],
        });
        writeln!(out, "{value}")?;
        return Ok(());
    }
    let show = |v: Option<f64>| {
        v.map_or("none (no static divergence)".to_string(), |v| {
            format!("{v:.1} Pa")
        })
    };
    writeln!(
        out,
        "{}: static divergence at Mach {mach}",
        args.model.display()
    )?;
    writeln!(out, "  symmetric      {}", show(q[0]))?;
    writeln!(out, "  antisymmetric  {}", show(q[1]))?;
    Ok(())
}

pub fn run_effectiveness(
    args: &EffectivenessArgs,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let (aircraft, lattice) = super::load_lattice(&args.model, false)?;
    let file = args.model.display().to_string();
    let n = flight_point_flag(args.flight_point, &aircraft)?;
    if !(args.chord_fraction > 0.0 && args.chord_fraction <= 1.0) {
        return Err(InputError::flag(
            "--chord-fraction",
            args.chord_fraction,
            "must lie in (0, 1]",
        )
        .into());
    }
    let structure = Structure::new(&aircraft, false).ok_or_else(|| {
        InputError::new(
            &file,
            "structure",
            "(missing)",
            "control effectiveness needs a [structure]",
        )
    })?;
    let coupling = Coupling::new(&lattice, &structure);
    let point = &aircraft.flight_points[n - 1];
    let vlm = SteadyVlm::new(&lattice, point.mach, Symmetry::Symmetric)?;
    let operator = FlexibleOperator::new(vlm, &structure, &coupling, point.q_pa, true)
        .map_err(|e| explain(e.into(), &args.model, Some(n)))?;
    let surface = lattice
        .surface_names
        .iter()
        .position(|s| *s == structure.surface)
        .expect("validated");
    let result = control_effectiveness(&lattice, &operator, surface, args.chord_fraction);
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&result)?)?;
        return Ok(());
    }
    writeln!(
        out,
        "{}: control effectiveness at flight point {n} (Mach {}, q {} Pa)",
        args.model.display(),
        point.mach,
        point.q_pa
    )?;
    writeln!(
        out,
        "  {:>8} {:>10} {:>14} {:>14}",
        "y [m]", "epsilon", "dL flex [N]", "dL rigid [N]"
    )?;
    for i in 0..result.y.len() {
        writeln!(
            out,
            "  {:>8.3} {:>10.4} {:>14.1} {:>14.1}",
            result.y[i], result.epsilon[i], result.lift_flexible_n[i], result.lift_rigid_n[i]
        )?;
    }
    Ok(())
}

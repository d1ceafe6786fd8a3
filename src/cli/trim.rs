//! `downwash trim`, `downwash loads`, `downwash divergence` and `downwash effectiveness`: the
//! flexible aircraft at its flight points.

use super::movables::{MovableArgs, movable_from_args};
use super::{emit, finite_json, mach_flag, output_path};
use crate::aeroelastic::{AeroelasticError, FlexibleAircraft};
use crate::gust::envelope::widen_with_gusts;
use crate::gust::modal::Freedom;
use crate::model::{Aircraft, InputError};
use crate::movables::{Movable, MovableCase, SurfaceSpec, hinge};
use crate::report::trim::{envelope_csv, model_relative_to, trim_json};
use crate::trim::{EnvelopeStation, Manoeuvre, TrimError, TrimResult, TrimSetup, limit_loads};
use clap::Args;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct TrimArgs {
    /// Aircraft model (TOML).
    pub model: PathBuf,
    /// Flight point, counted from 1 in file order.
    #[arg(long, allow_negative_numbers = true)]
    pub flight_point: i64,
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
    /// Write the JSON result to this file (its `movable.model` is then relative to the file).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub movable: MovableArgs,
}

#[derive(Debug, Args)]
pub struct LoadsArgs {
    pub model: PathBuf,
    /// CSV file for the envelope.
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long)]
    pub rigid: bool,
    /// Add the CS-25 discrete gusts (ten gradients from 9 to 107 m, up and down) at every flight
    /// point; the model needs [gust] and [mass] pitch_inertia.
    #[arg(long)]
    pub gusts: bool,
}

#[derive(Debug, Args)]
pub struct DivergenceArgs {
    pub model: PathBuf,
    #[arg(long, allow_negative_numbers = true)]
    pub mach: f64,
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct EffectivenessArgs {
    pub model: PathBuf,
    #[arg(long, allow_negative_numbers = true)]
    pub flight_point: i64,
    /// Chord fraction of the movable part of each strip that gets the downwash increment.
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    pub chord_fraction: f64,
    #[arg(long)]
    pub json: bool,
}

/// Turns an aeroelastic failure into an input error where the model is at fault.
fn explain_aeroelastic(
    error: &AeroelasticError,
    file: &str,
    flight_point: Option<usize>,
) -> Option<InputError> {
    Some(match error {
        AeroelasticError::Divergence { q_pa, .. }
        | AeroelasticError::NearDivergence { q_pa, .. } => {
            let key = flight_point.map_or("flight_point".to_string(), |n| {
                format!("flight_point[{}].q_pa", n - 1)
            });
            InputError::new(file, key, q_pa, error.to_string())
        }
        AeroelasticError::Structure => InputError::new(
            file,
            "structure",
            "(stiffness)",
            "the beam's stiffness matrix is not positive definite: check the stations' stiffnesses and the strut",
        ),
        AeroelasticError::NoStructure => {
            InputError::new(file, "structure", "(missing)", error.to_string())
        }
        AeroelasticError::Aero(e) => return super::explain_aero(e, file),
        _ => return None,
    })
}

/// Turns a trim failure into an input error where the model or the flags are at fault.
pub(super) fn explain(error: TrimError, path: &Path, flight_point: Option<usize>) -> anyhow::Error {
    let file = path.display().to_string();
    let input = match &error {
        TrimError::Aeroelastic(e) => explain_aeroelastic(e, &file, flight_point),
        TrimError::NoFlightPoint(_) => Some(InputError::flag(
            "--flight-point",
            flight_point.unwrap_or(0),
            error.to_string(),
        )),
        TrimError::ZeroSpeed(i) => Some(InputError::new(
            file,
            format!("flight_point[{i}].mach"),
            0,
            error.to_string(),
        )),
        TrimError::NoAileron => Some(InputError::new(
            file,
            "control",
            "(no aileron)",
            error.to_string(),
        )),
        _ => None,
    };
    input.map_or_else(|| error.into(), Into::into)
}

/// A 1-based flight point of the model.
pub(super) fn flight_point_flag(n: i64, aircraft: &Aircraft) -> Result<usize, InputError> {
    let count = aircraft.flight_points.len();
    match usize::try_from(n) {
        Ok(n) if (1..=count).contains(&n) => Ok(n),
        _ => Err(InputError::flag(
            "--flight-point",
            n,
            format!("the model has {count} flight points, counted from 1"),
        )),
    }
}

/// The manoeuvre of `--manoeuvre`, with `--roll-rate-deg-s` where (and only where) it applies.
fn manoeuvre_flag(name: &str, roll_rate_deg_s: Option<f64>) -> Result<Manoeuvre, InputError> {
    let roll_rate = roll_rate_deg_s
        .map(|p| super::finite_flag("--roll-rate-deg-s", p))
        .transpose()?;
    let is_roll = name.eq_ignore_ascii_case("roll");
    if let (Some(p), false) = (roll_rate, is_roll) {
        return Err(InputError::flag(
            "--roll-rate-deg-s",
            p,
            format!(
                "only --manoeuvre roll takes a roll rate, not {name} (M2a and M2b roll at full aileron)"
            ),
        ));
    }
    if let Some(p) = roll_rate
        && p.abs() > 360.0
    {
        return Err(InputError::flag(
            "--roll-rate-deg-s",
            p,
            "must lie within +-360 deg/s",
        ));
    }
    Manoeuvre::parse(name, roll_rate.map(f64::to_radians)).ok_or_else(|| {
        let reason = if is_roll {
            "a steady roll needs --roll-rate-deg-s"
        } else {
            "unknown manoeuvre; expected M0, M1a, M1b, M2a, M2b or roll"
        };
        InputError::flag("--manoeuvre", name, reason)
    })
}

pub fn run_trim(args: &TrimArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let manoeuvre = manoeuvre_flag(&args.manoeuvre, args.roll_rate_deg_s)?;
    if let Some(path) = &args.out {
        output_path(path, "--out")?;
    }
    let aircraft = Aircraft::from_file(&args.model)?;
    let n = flight_point_flag(args.flight_point, &aircraft)?;
    let file = args.model.display().to_string();
    let setup = TrimSetup::new(&aircraft, &file, args.full, args.rigid)?;
    let movable = movable_from_args(&aircraft, setup.lattice(), &args.movable, &file)?;
    let point = setup
        .flight_point(n - 1)
        .map_err(|e| explain(e, &args.model, Some(n)))?;
    let extra = movable.as_ref().map(|(m, _)| m.outputs(&setup, &point));
    let result = crate::trim::trim_with(&setup, &point, manoeuvre, extra.as_ref())
        .map_err(|e| explain(e, &args.model, Some(n)))?;
    if args.json || args.out.is_some() {
        let recorded = model_relative_to(&args.model, args.out.as_ref());
        let movable = movable.as_ref().map(|(m, surface_name)| {
            let extra = extra.as_ref().expect("the movable's outputs");
            let case = MovableCase {
                model: recorded,
                flight_point: n,
                manoeuvre: manoeuvre.id().to_string(),
                roll_rate_deg_s: args.roll_rate_deg_s,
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
            (m, extra, case)
        });
        let value = trim_json(&setup, &result, args.movable.hinge_load(), movable)?;
        let text = finite_json(&value, "trim")? + "\n";
        if let Some(path) = &args.out {
            emit(Some(path), "--out", &text, out)?;
            writeln!(out, "trim result written to {}", path.display())?;
            return Ok(());
        }
        return Ok(out.write_all(text.as_bytes())?);
    }
    finite_json(&result, "trim")?;
    print_trim(
        args,
        n,
        &setup,
        &result,
        movable.as_ref().map(|(m, _)| m).zip(extra.as_ref()),
        out,
    )
}

fn print_trim(
    args: &TrimArgs,
    n: usize,
    setup: &TrimSetup,
    result: &TrimResult,
    movable: Option<(&Movable, &crate::trim::ExtraOutputs)>,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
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
    let r = &result.residuals;
    writeln!(
        out,
        "  residuals        lift {:.3e} N, pitch {:.3e} N m, roll {:.3e} N m",
        r.lift_n, r.pitch_moment_nm, r.roll_moment_nm
    )?;
    writeln!(
        out,
        "  tip deflection   {:>12.4} m",
        result.tip_deflection_m
    )?;
    writeln!(out, "  tip twist        {:>12.4} deg", result.tip_twist_deg)?;
    if let Some((m, extra)) = movable {
        let load = args.movable.hinge_load();
        let strips = m.hinge_moments(setup, result, load, extra);
        writeln!(
            out,
            "  movable          {} over {}",
            m.nets.kind().name(),
            m.region
        )?;
        writeln!(
            out,
            "  hinge moment     {:>12.1} N m (sum of |M_strip| over {} strips, {} load)",
            hinge::total(&strips),
            strips.len(),
            load.name()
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
    output_path(&args.out, "--out")?;
    let aircraft = Aircraft::from_file(&args.model)?;
    let file = args.model.display().to_string();
    let setup = TrimSetup::new(&aircraft, &file, false, args.rigid)?;
    if setup.structure().is_none() {
        return Err(InputError::new(
            file,
            "structure",
            "(missing)",
            "limit loads need a [structure]",
        )
        .into());
    }
    let mut failing_point = None;
    let mut envelope = limit_loads(&setup, |done, total| {
        failing_point = Some(done + 1);
        eprintln!("downwash loads: flight point {done} of {total} done");
    })
    .map_err(|e| explain(e, &args.model, failing_point.or(Some(1))))?;
    if args.gusts {
        let freedom = if args.rigid {
            Freedom::HeavePitch
        } else {
            Freedom::Flexible
        };
        let total = setup.aircraft.flight_points.len();
        for index in 0..total {
            let point = setup
                .flight_point(index)
                .map_err(|e| explain(e, &args.model, Some(index + 1)))?;
            widen_with_gusts(&mut envelope, &setup, &point, freedom)
                .map_err(|e| super::explain_gust_loads(e, &args.model, setup.mass.pitch_inertia))?;
            eprintln!(
                "downwash loads: gusts at flight point {} of {total} done",
                index + 1
            );
        }
    }
    finite_json(&envelope, "loads")?;
    emit(Some(&args.out), "--out", &envelope_csv(&envelope)?, out)?;
    writeln!(
        out,
        "limit-load envelope of {} stations written to {}",
        envelope.len(),
        args.out.display()
    )?;
    if args.gusts {
        out.write_all(gust_sized(&envelope).as_bytes())?;
    }
    Ok(())
}

/// Which bounds the gusts set: per component, the stations (by eta) whose bound is a gust case.
fn gust_sized(envelope: &[EnvelopeStation]) -> String {
    let mut text = String::new();
    type Component = fn(&EnvelopeStation) -> &[crate::trim::envelope::Bound; 2];
    let components: [(&str, Component); 3] =
        [("Fz", |s| &s.fz), ("Mx", |s| &s.mx), ("My", |s| &s.my)];
    let mut total = 0;
    for (name, bounds) in components {
        for (side, which) in [("min", 0), ("max", 1)] {
            let sized: Vec<&EnvelopeStation> = envelope
                .iter()
                .filter(|s| bounds(s)[which].case.starts_with('G'))
                .collect();
            total += sized.len();
            if sized.is_empty() {
                text.push_str(&format!("  {name} {side}: no station sized by a gust\n"));
                continue;
            }
            let etas: Vec<String> = sized.iter().map(|s| format!("{:.3}", s.eta)).collect();
            let worst = sized.iter().map(|s| bounds(s)[which].case.clone()).fold(
                std::collections::BTreeMap::<String, usize>::new(),
                |mut m, c| {
                    *m.entry(c).or_default() += 1;
                    m
                },
            );
            let cases: Vec<String> = worst
                .into_iter()
                .map(|(c, k)| format!("{c} ({k})"))
                .collect();
            text.push_str(&format!(
                "  {name} {side}: gusts size {} of {} stations, eta {}; cases {}\n",
                sized.len(),
                envelope.len(),
                etas.join(" "),
                cases.join(", ")
            ));
        }
    }
    format!(
        "gusts size {total} of {} bounds:\n{text}",
        6 * envelope.len()
    )
}

/// The flexible aircraft of a model file that must have a structure.
pub(super) fn flexible_aircraft(
    path: &Path,
    what: &str,
) -> anyhow::Result<(Aircraft, FlexibleAircraft)> {
    let aircraft = Aircraft::from_file(path)?;
    let file = path.display().to_string();
    let flexible =
        FlexibleAircraft::new(&aircraft, false).map_err(|e| e.into_input_error(&file))?;
    if flexible.structure().is_none() {
        return Err(InputError::new(
            file,
            "structure",
            "(missing)",
            format!("{what} needs a [structure]"),
        )
        .into());
    }
    Ok((aircraft, flexible))
}

pub fn run_divergence(args: &DivergenceArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let mach = mach_flag(args.mach)?;
    let (_, flexible) = flexible_aircraft(&args.model, "divergence")?;
    let file = args.model.display().to_string();
    let q = flexible.divergence(mach).map_err(|e| {
        explain_aeroelastic(&e, &file, None).map_or_else(|| anyhow::Error::from(e), Into::into)
    })?;
    let value = serde_json::json!({
        "mach": mach,
        "q_divergence_pa": q.lowest(),
        "q_divergence_symmetric_pa": q.symmetric,
        "q_divergence_antisymmetric_pa": q.antisymmetric,
    });
    let text = finite_json(&value, "divergence")?;
    if args.json {
        writeln!(out, "{text}")?;
        return Ok(());
    }
    let show = |v: Option<f64>| {
        v.map_or("none (no static divergence)".to_string(), |v| {
            format!("{v:.1} Pa")
        })
    };
    writeln!(out, "{file}: static divergence at Mach {mach}")?;
    writeln!(out, "  symmetric      {}", show(q.symmetric))?;
    writeln!(out, "  antisymmetric  {}", show(q.antisymmetric))?;
    Ok(())
}

pub fn run_effectiveness(
    args: &EffectivenessArgs,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    if !(args.chord_fraction > 0.0 && args.chord_fraction <= 1.0) {
        return Err(InputError::flag(
            "--chord-fraction",
            args.chord_fraction,
            "must lie in (0, 1]",
        )
        .into());
    }
    let (aircraft, flexible) = flexible_aircraft(&args.model, "control effectiveness")?;
    let n = flight_point_flag(args.flight_point, &aircraft)?;
    let point = &aircraft.flight_points[n - 1];
    let file = args.model.display().to_string();
    let result = flexible
        .effectiveness(point, args.chord_fraction)
        .map_err(|e| {
            explain_aeroelastic(&e, &file, Some(n))
                .map_or_else(|| anyhow::Error::from(e), Into::into)
        })?;
    let text = finite_json(&result, "effectiveness")?;
    if args.json {
        writeln!(out, "{text}")?;
        return Ok(());
    }
    writeln!(
        out,
        "{file}: control effectiveness at flight point {n} (Mach {}, q {} Pa)",
        point.mach, point.q_pa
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

//! `downwash flutter`: the p-k flutter and divergence speeds of the clamped wing or the free
//! aircraft over a sweep of speeds ([`crate::flutter::FlutterModel`]), as a table or JSON, with
//! the V-g and V-f diagrams and a CSV in `--out` ([`crate::report::flutter`]).
//!
//! The Mach number and the density are a flight point's (`--flight-point`, the first by
//! default) or the ISA's at `--altitude-m` with `--mach`: the sweep is matched in Mach only,
//! as Nastran's PK. With `--matched` it is a matched point instead: every speed at the
//! condition's altitude, with the ISA's density there and the Mach number `U / a`
//! ([`crate::flutter::matched_sweep_at`]). Without `--velocities` the speeds run from a quarter
//! to twice the condition's own true air speed, 40 of them (a matched point's stop at Mach
//! 0.95).

use super::trim::{flexible_aircraft, flight_point_flag};
use super::{emit, finite_json};
use crate::flutter::sweep_case::{Matching, sweep};
use crate::flutter::{
    FlutterModelError, MAX_MATCHED_MACH, default_speeds, default_speeds_below, speed_of_sound_m_s,
};
use crate::gust::cs25;
use crate::gust::modal::{Freedom, ModalError};
use crate::model::InputError;
use crate::report::flutter::{FlutterCase, json};
use crate::structure::dynamics::ModesError;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct FlutterArgs {
    /// Aircraft model (TOML) with a [structure].
    pub model: PathBuf,
    /// The flight point whose Mach number and density the sweep takes (from 1; default 1).
    #[arg(long, conflicts_with = "mach", allow_negative_numbers = true)]
    pub flight_point: Option<i64>,
    /// The Mach number of the tables, with --altitude-m for the ISA density.
    #[arg(long, requires = "altitude_m")]
    pub mach: Option<f64>,
    /// The ISA altitude whose density the sweep takes [m], with --mach.
    #[arg(long, requires = "mach", allow_negative_numbers = true)]
    pub altitude_m: Option<f64>,
    /// The speeds `FIRST:LAST:COUNT` [m/s, true air speed], evenly spaced.
    #[arg(long)]
    pub velocities: Option<String>,
    /// A matched point: every speed flown at the condition's ISA altitude, its density and the
    /// Mach number `U / a` (tables every 0.05 in Mach, up to Mach 0.95), instead of one Mach
    /// number and density for all.
    #[arg(long)]
    pub matched: bool,
    /// `clamped` (the wing on a wall), `sym` (the free aircraft's symmetric modes, which need
    /// `[mass] pitch_inertia`) or `anti` (its antisymmetric modes with the roll, which need
    /// `[mass] roll_inertia`).
    #[arg(long, default_value = "sym")]
    pub symmetry: String,
    /// The highest elastic mode kept [Hz].
    #[arg(long, default_value_t = crate::gust::modal::MAX_MODE_FREQUENCY_HZ)]
    pub max_frequency_hz: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// A folder for `flutter.json`, `flutter.csv`, `v_g.svg` and `v_f.svg`.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The most speeds a sweep takes.
const MAX_SPEEDS: usize = 10_000;

/// `FIRST:LAST:COUNT` as the speeds it names.
fn velocities_flag(text: &str) -> Result<Vec<f64>, InputError> {
    let bad = |why: &str| InputError::flag("--velocities", text, why);
    let parts: Vec<&str> = text.split(':').collect();
    let [first, last, count] = parts[..] else {
        return Err(bad("must be FIRST:LAST:COUNT, as 50:250:41"));
    };
    let number = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    let (Some(first), Some(last), Ok(count)) =
        (number(first), number(last), count.trim().parse::<usize>())
    else {
        return Err(bad("must be FIRST:LAST:COUNT with numbers, as 50:250:41"));
    };
    if !(first > 0.0 && last > first && (2..=MAX_SPEEDS).contains(&count)) {
        return Err(bad("needs 0 < FIRST < LAST and COUNT >= 2 speeds [m/s]"));
    }
    Ok((0..count)
        .map(|i| first + (last - first) * i as f64 / (count - 1) as f64)
        .collect())
}

fn freedom_flag(text: &str) -> Result<Freedom, InputError> {
    match text {
        "clamped" => Ok(Freedom::Clamped),
        "sym" => Ok(Freedom::Flexible),
        "anti" => Ok(Freedom::Antisymmetric),
        _ => Err(InputError::flag(
            "--symmetry",
            text,
            "must be clamped, sym or anti",
        )),
    }
}

pub fn run(args: &FlutterArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let freedom = freedom_flag(&args.symmetry)?;
    if !(args.max_frequency_hz > 0.0 && args.max_frequency_hz <= 1e4) {
        return Err(InputError::flag(
            "--max-frequency-hz",
            args.max_frequency_hz,
            "must be a positive frequency up to 10000 Hz",
        )
        .into());
    }
    let (aircraft, flexible) = flexible_aircraft(&args.model, "a flutter analysis")?;
    let file = args.model.display().to_string();
    let (mach, density, speed, condition, altitude_m) = condition_flags(args, &aircraft)?;
    let speeds = match &args.velocities {
        Some(text) => velocities_flag(text)?,
        None if speed > 0.0 && args.matched => {
            default_speeds_below(speed, MAX_MATCHED_MACH * speed_of_sound_m_s(altitude_m))
        }
        None if speed > 0.0 => default_speeds(speed),
        None => {
            return Err(InputError::flag(
                "--velocities",
                "(missing)",
                "the condition is at Mach 0, so it names no speed: give the sweep's speeds",
            )
            .into());
        }
    };
    let matching = if args.matched {
        Matching::Matched { altitude_m }
    } else {
        Matching::MachOnly {
            mach,
            density_kg_m3: density,
        }
    };
    let (model, table_machs, analysis) = sweep(
        (&flexible, aircraft.mass.as_ref(), aircraft.reference.chord),
        matching,
        freedom,
        args.max_frequency_hz,
        &speeds,
    )
    .map_err(|e| explain(e, &file, args, &speeds))?;
    let case = FlutterCase {
        model: file.clone(),
        symmetry: match freedom {
            Freedom::Clamped => "clamped",
            Freedom::Antisymmetric => "antisymmetric",
            _ => "symmetric",
        }
        .into(),
        condition,
        matching: if args.matched {
            "matched-point"
        } else {
            "mach-only"
        }
        .into(),
        mach,
        table_machs,
        density_kg_m3: density,
        max_reduced_frequency: model.tables.max_reduced_frequency(),
    };
    let document = json(&case, &analysis);
    let mut text = finite_json(&document, "flutter")?;
    text.push('\n');
    if let Some(folder) = &args.out {
        crate::report::flutter::write_folder(folder, &text, &case, &analysis)?;
    }
    if args.json {
        return emit(None, "--out", &text, out);
    }
    table(&document, out)
}

/// The condition of the sweep: its Mach number, density, true air speed, name and altitude,
/// from `--mach` and `--altitude-m` or from a flight point.
fn condition_flags(
    args: &FlutterArgs,
    aircraft: &crate::model::Aircraft,
) -> anyhow::Result<(f64, f64, f64, String, f64)> {
    Ok(match (args.mach, args.altitude_m) {
        (Some(mach), Some(altitude_m)) => {
            let mach = super::mach_flag(mach)?;
            if !(-1000.0..=20000.0).contains(&altitude_m) {
                return Err(InputError::flag(
                    "--altitude-m",
                    altitude_m,
                    "must lie in the ISA's -1000 to 20000 m",
                )
                .into());
            }
            let point = crate::model::FlightPoint {
                mach,
                altitude_m,
                q_pa: 1.0,
                design_speed: Default::default(),
            };
            (
                mach,
                cs25::isa_density(altitude_m),
                point.speed_m_s(),
                format!("ISA {altitude_m} m"),
                altitude_m,
            )
        }
        _ => {
            let n = flight_point_flag(args.flight_point.unwrap_or(1), aircraft)?;
            let point = &aircraft.flight_points[n - 1];
            (
                point.mach,
                if args.matched {
                    cs25::isa_density(point.altitude_m)
                } else {
                    cs25::density(point)
                },
                point.speed_m_s(),
                format!("flight point {n}"),
                point.altitude_m,
            )
        }
    })
}

/// A failure of the flutter model as bad input where the model or the flags are at fault.
fn explain(e: FlutterModelError, file: &str, args: &FlutterArgs, speeds: &[f64]) -> anyhow::Error {
    match e {
        FlutterModelError::Modal(ModalError::NoRollInertia) => InputError::new(
            file,
            "mass.roll_inertia",
            "(missing)",
            "the free aircraft's antisymmetric modes need [mass] total, cg and roll_inertia; or give --symmetry clamped",
        )
        .into(),
        FlutterModelError::Modal(ModalError::NoPitchInertia) => InputError::new(
            file,
            "mass.pitch_inertia",
            "(missing)",
            "the free aircraft's symmetric modes need [mass] total, cg and pitch_inertia; or give --symmetry clamped",
        )
        .into(),
        FlutterModelError::NoModes { .. } => InputError::flag(
            "--max-frequency-hz",
            args.max_frequency_hz,
            e.to_string(),
        )
        .into(),
        FlutterModelError::TooHighReducedFrequency { .. } => InputError::flag(
            "--velocities",
            format!("{:.4e}", speeds[0]),
            format!("{e}: start the sweep at a higher speed, or lower --max-frequency-hz"),
        )
        .into(),
        FlutterModelError::Modal(ModalError::Modes(ModesError::RollBody { .. })) => {
            InputError::new(file, "mass.roll_inertia", "(too small)", e.to_string()).into()
        }
        FlutterModelError::Modal(ModalError::Modes(ModesError::RigidBody { .. })) => {
            InputError::new(file, "mass.pitch_inertia", "(too small)", e.to_string()).into()
        }
        FlutterModelError::Supersonic { .. } => InputError::flag(
            "--velocities",
            format!("{:.4}", speeds.last().copied().unwrap_or(0.0)),
            format!("{e}: end the matched sweep at a lower speed"),
        )
        .into(),
        FlutterModelError::BeyondTable { .. } => InputError::flag(
            "--velocities",
            format!("{:.4}", speeds[0]),
            format!("{e}: start the sweep at a higher speed"),
        )
        .into(),
        other => InputError::new(file, "structure", "(flutter)", other.to_string()).into(),
    }
}

fn table(
    document: &crate::report::flutter::FlutterJson,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let case = &document.case;
    writeln!(
        out,
        "{}: p-k flutter, {} ({}, {}, {:.4} kg/m^3), {} modes, {} speeds from {:.1} to {:.1} m/s",
        case.model,
        case.symmetry,
        case.condition,
        match (case.table_machs.first(), case.table_machs.last()) {
            (Some(first), Some(last)) if case.matching == "matched-point" => format!(
                "matched point, Mach {first:.3} to {last:.3} in {} tables",
                case.table_machs.len()
            ),
            _ => format!("Mach {}", case.mach),
        },
        case.density_kg_m3,
        document.modes.len(),
        document.modes.first().map_or(0, |m| m.velocity_m_s.len()),
        document
            .modes
            .first()
            .and_then(|m| m.velocity_m_s.first())
            .copied()
            .unwrap_or(0.0),
        document
            .modes
            .first()
            .and_then(|m| m.velocity_m_s.last())
            .copied()
            .unwrap_or(0.0),
    )?;
    writeln!(out, "  mode  in vacuo [Hz]  highest g  at [m/s]")?;
    for mode in &document.modes {
        let (g, u) = mode.damping_g.iter().zip(&mode.velocity_m_s).fold(
            (f64::NEG_INFINITY, 0.0),
            |best, (g, u)| {
                if *g > best.0 { (*g, *u) } else { best }
            },
        );
        writeln!(
            out,
            "  {:>4}  {:>13.4}  {:>8.4}  {:>9.1}",
            mode.mode, mode.in_vacuo_hz, g, u
        )?;
    }
    let show = |name: &str, c: &Option<crate::report::flutter::CrossingJson>| match c {
        Some(c) => format!(
            "  {name:<10} {:.2} m/s at {:.3} Hz (mode {}, dg/dU {:.3e} s/m)",
            c.velocity_m_s, c.frequency_hz, c.mode, c.slope
        ),
        None => format!("  {name:<10} none in the sweep"),
    };
    let unsettled: usize = document
        .modes
        .iter()
        .map(|m| m.unsettled_velocity_m_s.len())
        .sum();
    if unsettled > 0 {
        writeln!(
            out,
            "  {unsettled} roots did not settle on one reduced frequency (a pair turning real): the JSON's unsettled_velocity_m_s"
        )?;
    }
    writeln!(out, "{}", show("flutter", &document.flutter))?;
    writeln!(out, "{}", show("divergence", &document.divergence))?;
    Ok(())
}

//! `downwash gust`: the CS-25 discrete gusts at one flight point ([`crate::gust`]): time
//! histories of the load factor, pitch, tip deflection and section loads over the 1 g trimmed
//! state, their peaks, and the critical gust ([`crate::gust::cases`]), as a table or JSON,
//! with a CSV per gust, `peaks.csv` and the figures in `--out` ([`crate::report::gust`]).
//!
//! Without `--gradient-m` the gradients are
//! [`DEFAULT_GRADIENTS_M`](crate::gust::envelope::DEFAULT_GRADIENTS_M), ten from CS-25's 9 m to
//! 107 m, each up and down.
//!
//! With `--region` and `--schedule` the region's starboard strips' hinge moments are channels
//! too (issue 34, section 3); the JSON gives each strip's peak over the samples, of the whole
//! pressure and of the schedule's own (what `downwash gla` counts under `hinge_load =
//! "control"`).

use super::trim::{explain, flight_point_flag};
use super::{emit, finite_json};
use crate::aeroelastic::FlexibleAircraft;
use crate::gust::cases::{GustJson, OneG, critical, gust_cases, region_controls};
use crate::gust::cs25::{DiscreteGust, GRADIENT_MAX_M, GRADIENT_MIN_M, density};
use crate::gust::envelope::DEFAULT_GRADIENTS_M as GRADIENTS_M;
use crate::gust::gaf::DEFAULT_REDUCED_FREQUENCIES;
use crate::gust::modal::Freedom;
use crate::gust::response::{ControlColumns, Schedule};
use crate::gust::{FlightPointGusts, ResponseError};
use crate::model::{Aircraft, FlightPoint, InputError};
use crate::movables::Region;
use crate::movables::hinge::StripWeights;
use crate::trim::{Manoeuvre, TrimSetup, trim};
use clap::Args;
use std::path::{Path, PathBuf};

pub use crate::gust::schedule_csv::read_schedule;

#[derive(Debug, Args)]
pub struct GustArgs {
    /// Aircraft model (TOML), with [mass] (and pitch_inertia unless --rigid heave) and [gust].
    pub model: PathBuf,
    /// 1-based flight point.
    #[arg(long, allow_negative_numbers = true)]
    pub flight_point: i64,
    /// One gust gradient H [m] (9 to 107), up and down; without it, ten from 9 to 107 m.
    #[arg(long, allow_negative_numbers = true)]
    pub gradient_m: Option<f64>,
    /// A rigid aircraft: `heave` (plunge only), `heave-pitch`, or `fixed` (held in place).
    #[arg(long)]
    pub rigid: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write a CSV per gust, peaks.csv and the figures into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// A movable region (as `downwash field --region`) whose downwash follows `--schedule`.
    #[arg(long, allow_hyphen_values = true)]
    pub region: Option<String>,
    /// What the schedule drives: only `flap` (alike on both wings, as a symmetric gust needs).
    #[arg(long, default_value = "flap")]
    pub surface: String,
    /// A control schedule `time_s,i,l,value` (what `downwash gla` writes): every control point
    /// at each knot's time (the knots may be unevenly spaced), linear in between. Needs
    /// --region and --gradient-m; its peaks are then the largest samples, as the GLA programs'
    /// rows are.
    #[arg(long)]
    pub schedule: Option<PathBuf>,
    /// The lifting surface that carries the region (default: the structure's).
    #[arg(long)]
    pub lifting_surface: Option<String>,
}

/// The movable of `--region` and its `--schedule`: the control inputs (one per control point:
/// its downwash and rate term, `n_panels x n_ctrl`), the schedule, checked, and its starboard
/// strips' hinge weights at dynamic pressure `q_pa` ([`crate::movables::hinge`]).
fn scheduled_movable(
    args: &GustArgs,
    aircraft: &Aircraft,
    lattice: &crate::aero::Lattice,
    (file, q_pa): (&str, f64),
) -> anyhow::Result<Option<(ControlColumns, Schedule, Vec<StripWeights>)>> {
    let (region_text, path) = match (&args.region, &args.schedule) {
        (None, None) => return Ok(None),
        (Some(_), None) => {
            return Err(InputError::flag("--region", "", "needs --schedule FILE").into());
        }
        (None, Some(p)) => {
            return Err(InputError::flag("--schedule", p.display(), "needs --region").into());
        }
        (Some(r), Some(p)) => (r, p),
    };
    if args.gradient_m.is_none() {
        return Err(InputError::flag(
            "--schedule",
            path.display(),
            "a schedule is one gust's: give --gradient-m",
        )
        .into());
    }
    if args.surface != "flap" {
        return Err(InputError::flag(
            "--surface",
            &args.surface,
            "a symmetric gust's schedule drives a flap (alike on both wings)",
        )
        .into());
    }
    let bad_region =
        |e: crate::movables::MovableError| InputError::flag("--region", region_text, e.to_string());
    let region = Region::parse(region_text).map_err(bad_region)?;
    let (surface, _) = crate::movables::lifting_surface(
        aircraft,
        args.lifting_surface.as_deref(),
        file,
        "--lifting-surface",
    )?;
    let (columns, [n_u, n_v], strips) =
        region_controls(lattice, surface, region, q_pa).map_err(bad_region)?;
    let schedule = read_schedule(path, n_u, n_v)?;
    Ok(Some((columns, schedule, strips)))
}

/// The gradients of `--gradient-m`: the one given, or CS-25's ten.
fn gradients_flag(gradient_m: Option<f64>) -> Result<Vec<f64>, InputError> {
    match gradient_m {
        Some(h) if !(GRADIENT_MIN_M..=GRADIENT_MAX_M).contains(&h) || !h.is_finite() => {
            Err(InputError::flag(
                "--gradient-m",
                h,
                format!("must be from {GRADIENT_MIN_M} to {GRADIENT_MAX_M} m (CS-25.341(a)(3))"),
            ))
        }
        Some(h) => Ok(vec![h]),
        None => Ok(GRADIENTS_M.to_vec()),
    }
}

/// `--out`, created if it is not a folder yet.
fn out_folder(out: Option<&PathBuf>) -> Result<(), InputError> {
    if let Some(dir) = out
        && !dir.is_dir()
    {
        std::fs::create_dir_all(dir).map_err(|e| {
            InputError::new(
                "command line",
                "--out",
                dir.display(),
                format!("cannot create: {e}"),
            )
        })?;
    }
    Ok(())
}

/// Every gust's design velocity at `point`, so that a model without [gust] fails before the
/// work.
fn designs(
    aircraft: &Aircraft,
    point: &FlightPoint,
    gradients: &[f64],
    file: &str,
) -> Result<Vec<DiscreteGust>, InputError> {
    gradients
        .iter()
        .map(|&h| {
            DiscreteGust::at(aircraft, point, h, 1.0)
                .map_err(|e| InputError::new(file, "gust", "(missing)", e.to_string()))
        })
        .collect()
}

fn freedom_flag(value: Option<&str>) -> Result<Freedom, InputError> {
    match value {
        None => Ok(Freedom::Flexible),
        Some("heave") => Ok(Freedom::Heave),
        Some("heave-pitch") => Ok(Freedom::HeavePitch),
        Some("fixed") => Ok(Freedom::Fixed),
        Some(other) => Err(InputError::flag(
            "--rigid",
            other,
            "use heave, heave-pitch or fixed (or leave it out for the flexible aircraft)",
        )),
    }
}

pub fn run(args: &GustArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let freedom = freedom_flag(args.rigid.as_deref())?;
    out_folder(args.out.as_ref())?;
    let gradients = gradients_flag(args.gradient_m)?;
    let aircraft = Aircraft::from_file(&args.model)?;
    let file = args.model.display().to_string();
    let n = flight_point_flag(args.flight_point, &aircraft)?;
    let point = aircraft.flight_points[n - 1].clone();
    let point_key = format!("flight_point[{}]", n - 1);
    if point.speed_m_s() <= 0.0 {
        return Err(InputError::new(
            &file,
            format!("{point_key}.mach"),
            point.mach,
            ResponseError::ZeroSpeed.to_string(),
        )
        .into());
    }
    let mass = aircraft.mass.clone().ok_or_else(|| {
        InputError::new(
            &file,
            "mass",
            "(missing)",
            "a gust response needs [mass] total and cg",
        )
    })?;
    let designs = designs(&aircraft, &point, &gradients, &file)?;
    let flexible =
        FlexibleAircraft::new(&aircraft, false).map_err(|e| e.into_input_error(&file))?;
    if freedom == Freedom::Flexible && flexible.structure().is_none() {
        return Err(InputError::new(
            &file,
            "structure",
            "(missing)",
            "the flexible aircraft's gust response needs a [structure]; give --rigid heave, heave-pitch or fixed for a rigid one",
        )
        .into());
    }
    let scheduled = scheduled_movable(args, &aircraft, &flexible.lattice, (&file, point.q_pa))?;
    let one_g = match flexible.structure() {
        Some(_) => Some(one_g_state(
            &aircraft,
            &args.model,
            n,
            freedom != Freedom::Flexible,
        )?),
        None => None,
    };
    let none = ControlColumns::none(flexible.lattice.len());
    let controls = scheduled.as_ref().map_or(&none, |(c, _, _)| c);
    let hinge_rows: Vec<Vec<(usize, f64)>> = scheduled.as_ref().map_or_else(Vec::new, |s| {
        s.2.iter().map(|strip| strip.weights.clone()).collect()
    });
    let gusts = FlightPointGusts::with_controls(
        &flexible,
        &mass,
        aircraft.reference.chord,
        &point,
        freedom,
        &DEFAULT_REDUCED_FREQUENCIES,
        controls,
        &hinge_rows,
    )
    .map_err(|e| super::explain_response(e, &file, &point_key, mass.pitch_inertia))?;
    let speed = point.speed_m_s();
    let has_sections = gusts.transfer.n_stations > 0;
    let schedule = scheduled.as_ref().map(|(_, s, _)| s);
    let cases = gust_cases(
        &gusts,
        &designs,
        speed,
        schedule,
        hinge_rows.len(),
        one_g.as_ref(),
    );
    let json = GustJson {
        model: file.clone(),
        flight_point: n,
        mach: point.mach,
        velocity_m_s: speed,
        density_kg_m3: density(&point),
        freedom: freedom.id(),
        frequencies_hz: gusts.modal.frequencies_hz.clone(),
        reduced_frequencies: gusts.reduced_frequencies.clone(),
        peaks: if schedule.is_some() {
            "samples"
        } else {
            "refined"
        },
        schedule: args.schedule.as_ref().map(|p| p.display().to_string()),
        one_g,
        hinge_strips_y_m: scheduled
            .as_ref()
            .map_or_else(Vec::new, |s| s.2.iter().map(|strip| strip.y).collect()),
        critical: critical(&cases),
        gusts: cases,
    };
    let text = finite_json(&json, "gust")?;
    if let Some(dir) = &args.out {
        for (name, content) in crate::report::gust::files(&json, has_sections)? {
            emit(
                Some(&dir.join(name)),
                "--out",
                &content,
                &mut std::io::sink(),
            )?;
        }
    }
    if args.json {
        out.write_all(text.as_bytes())?;
        out.write_all(b"\n")?;
    } else {
        out.write_all(table(&json).as_bytes())?;
    }
    Ok(())
}

/// The 1 g trimmed state's root bending moment and tip deflection (rigid aerodynamics for a
/// rigid freedom).
fn one_g_state(aircraft: &Aircraft, model: &Path, n: usize, rigid: bool) -> anyhow::Result<OneG> {
    let file = model.display().to_string();
    let setup = TrimSetup::new(aircraft, &file, false, rigid)?;
    let point = setup
        .flight_point(n - 1)
        .map_err(|e| explain(e, model, Some(n)))?;
    let result =
        trim(&setup, &point, Manoeuvre::LevelFlight).map_err(|e| explain(e, model, Some(n)))?;
    Ok(OneG::of_trim(&result))
}

/// One line per gust.
fn table(json: &GustJson) -> String {
    let mut text = format!(
        "CS-25 discrete gusts at flight point {} (Mach {}, {:.1} m/s, rho {:.4} kg/m^3), {} aircraft, {} coordinates\n  H [m]  sign  U_ds [m/s TAS]   peak dn_z   peak pitch [deg]   peak RBM [N m]\n",
        json.flight_point,
        json.mach,
        json.velocity_m_s,
        json.density_kg_m3,
        json.freedom,
        json.frequencies_hz.len()
    );
    for c in &json.gusts {
        let rbm = c
            .peak_rbm_nm
            .map_or("-".to_string(), |v| format!("{v:.4e}"));
        text.push_str(&format!(
            "  {:>5.1}  {:>+4}  {:>14.3}  {:>10.4}  {:>17.4}  {rbm:>15}\n",
            c.gradient_m, c.sign as i32, c.u_ds_m_s, c.peak_dn_z, c.peak_pitch_deg
        ));
    }
    let rbm = json
        .critical
        .peak_rbm_nm
        .map_or(String::new(), |v| format!(", peak RBM {v:.4e} N m"));
    text.push_str(&format!(
        "critical: H = {} m, {} gust: peak dn_z {:.4}{rbm}\n",
        json.critical.gradient_m,
        if json.critical.sign > 0.0 {
            "up"
        } else {
            "down"
        },
        json.critical.peak_dn_z
    ));
    text
}

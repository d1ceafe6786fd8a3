//! `downwash gust`: the CS-25 discrete gusts at one flight point ([`crate::gust`]): time
//! histories of the load factor, pitch, tip deflection and section loads over the 1 g trimmed
//! state, their peaks, and the critical gust.
//!
//! Without `--gradient-m` the gradients are
//! [`DEFAULT_GRADIENTS_M`](crate::gust::envelope::DEFAULT_GRADIENTS_M), ten from CS-25's 9 m to
//! 107 m, each up and down. The down
//! gust's increment is the up gust's negated (the response is linear), so each gradient is
//! computed once. A gust's peak is the extreme of its increment: the largest magnitude, with
//! its sign; `peak_rbm_nm` is the root bending moment at that instant, 1 g included. The
//! critical gust is the one with the largest `|peak_rbm_nm|` (the largest `|peak_dn_z|` for a
//! model without a structure). Histories are written from the gust's arrival at the foremost
//! panel until 4 s after it has left the tail.
//!
//! With `--region` and `--schedule` the region's starboard strips' hinge moments are channels
//! too (issue 34, section 3: the whole unsteady pressure on each strip's movable panels,
//! [`crate::gust::response`]); the JSON gives each strip's peak over the samples, of the whole
//! pressure and of the schedule's own (what `downwash gla` counts under `hinge_load =
//! "control"`).

use super::trim::{explain, flight_point_flag};
use super::{emit, finite_json};
use crate::aeroelastic::FlexibleAircraft;
use crate::gust::cs25::{DiscreteGust, GRADIENT_MAX_M, GRADIENT_MIN_M, density};
use crate::gust::envelope::DEFAULT_GRADIENTS_M as GRADIENTS_M;
use crate::gust::gaf::DEFAULT_REDUCED_FREQUENCIES;
use crate::gust::modal::Freedom;
use crate::gust::response::{
    ControlColumns, DN_Z, History, LIFT_N, PITCH_DEG, SECTIONS, Schedule, TIP_M,
};
use crate::gust::{FlightPointGusts, ResponseError};
use crate::model::{Aircraft, InputError};
use crate::movables::hinge::{StripWeights, starboard_strip_weights};
use crate::optimise::gla::largest_magnitude;
use crate::report::plot::{Plot, Series, line_plot};
use crate::trim::{Manoeuvre, TrimSetup, trim};
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Seconds written after the gust has left the aircraft.
const SETTLE_S: f64 = 4.0;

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
    use crate::movables::{BasisMatrix, Region, SplineSurface, SurfacePanels, SurfaceSpec};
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
    let panels = SurfacePanels::new(lattice, surface);
    let spline =
        SplineSurface::new(region, SurfaceSpec::default(), panels.span_m).map_err(bad_region)?;
    let basis = BasisMatrix::build(&spline, &panels).map_err(bad_region)?;
    let columns = ControlColumns::of_points(&basis, &panels, lattice.len());
    let schedule = read_schedule(path, spline.n_ctrl_u(), spline.n_ctrl_v())?;
    let area: Vec<f64> = lattice.panels.iter().map(|p| p.area).collect();
    let mut strips = starboard_strip_weights(&basis, &panels, 1.0 - region.c_mov, &area);
    for strip in &mut strips {
        strip.weights.iter_mut().for_each(|(_, w)| *w *= q_pa);
    }
    Ok(Some((columns, schedule, strips)))
}

/// Reads `time_s,i,l,value`: knots from `t = 0` in increasing time (not necessarily evenly
/// spaced), every control point at each.
pub fn read_schedule(path: &Path, n_u: usize, n_v: usize) -> Result<Schedule, InputError> {
    let source = path.display().to_string();
    let bad = |line: usize, value: String, reason: &str| {
        InputError::new(&source, format!("line {line}"), value, reason.to_string())
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::file(path, format!("cannot read the schedule: {e}")))?;
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, header)) if header.trim() == "time_s,i,l,value" => {}
        other => {
            return Err(bad(
                1,
                other.map_or(String::new(), |(_, h)| h.to_string()),
                "expected the header time_s,i,l,value",
            ));
        }
    }
    let mut times: Vec<f64> = Vec::new();
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); n_u * n_v];
    for (k, line) in lines {
        let n = k + 1;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let [t, i, l, v] = fields[..] else {
            return Err(bad(
                n,
                line.to_string(),
                "expected four fields: time_s,i,l,value",
            ));
        };
        let t: f64 = t
            .parse()
            .map_err(|_| bad(n, t.to_string(), "time_s is not a number"))?;
        let v: f64 = v
            .parse()
            .map_err(|_| bad(n, v.to_string(), "value is not a number"))?;
        let (Ok(i), Ok(l)) = (i.parse::<usize>(), l.parse::<usize>()) else {
            return Err(bad(
                n,
                format!("{i},{l}"),
                "i and l are control-point indices",
            ));
        };
        if i >= n_u || l >= n_v {
            return Err(bad(
                n,
                format!("{i},{l}"),
                &format!("the region has {n_u} x {n_v} control points (i, l counted from 0)"),
            ));
        }
        if !(t.is_finite() && v.is_finite()) {
            return Err(bad(n, line.to_string(), "time and value must be finite"));
        }
        if times.last().is_none_or(|&last| t > last) {
            times.push(t);
        }
        let knot = times.len() - 1;
        if (t - times[knot]).abs() > 1e-12 * (1.0 + t.abs()) {
            return Err(bad(n, t.to_string(), "knots must come in increasing time"));
        }
        let c = i + n_u * l;
        if values[c].len() != knot {
            return Err(bad(
                n,
                format!("{i},{l}"),
                "each control point once per knot, from the first knot on",
            ));
        }
        values[c].push(v);
    }
    if times.len() < 2 || times[0].abs() > 1e-12 {
        return Err(InputError::new(
            &source,
            "time_s",
            times.first().copied().unwrap_or(f64::NAN),
            "a schedule starts at t = 0 and has at least two knots",
        ));
    }
    if let Some(c) = values.iter().position(|v| v.len() != times.len()) {
        return Err(InputError::new(
            &source,
            "i,l",
            format!("{},{}", c % n_u, c / n_u),
            "missing at some knots: every control point needs a value at every knot",
        ));
    }
    Ok(Schedule {
        times_s: times,
        values,
    })
}

#[derive(Serialize)]
struct GustJson {
    model: String,
    flight_point: usize,
    mach: f64,
    velocity_m_s: f64,
    density_kg_m3: f64,
    freedom: &'static str,
    /// The coordinates' frequencies [Hz] (0 for rigid-body ones).
    frequencies_hz: Vec<f64>,
    reduced_frequencies: Vec<f64>,
    /// How peaks are taken: `"refined"` (a parabola through the samples around each extreme)
    /// or, with a schedule, `"samples"` (the largest sample, as the GLA programs' rows).
    peaks: &'static str,
    /// The control schedule applied, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    schedule: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    one_g: Option<OneG>,
    /// With a schedule, the mid-span of each starboard strip of its region [m].
    #[serde(skip_serializing_if = "Vec::is_empty")]
    hinge_strips_y_m: Vec<f64>,
    gusts: Vec<GustCase>,
    critical: Critical,
}

#[derive(Serialize, Clone)]
struct OneG {
    rbm_nm: f64,
    tip_deflection_m: f64,
    /// The starboard stations' `Fz, Mx, My`, three per station.
    #[serde(skip)]
    sections: Vec<f64>,
}

#[derive(Serialize)]
struct GustCase {
    gradient_m: f64,
    sign: f64,
    /// U_ds, true airspeed [m/s] (what the aircraft meets) and equivalent airspeed.
    u_ds_m_s: f64,
    u_ds_eas_m_s: f64,
    peak_dn_z: f64,
    peak_pitch_deg: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    peak_rbm_nm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    peak_tip_deflection_m: Option<f64>,
    time_s: Vec<f64>,
    dn_z: Vec<f64>,
    pitch_deg: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tip_deflection_m: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rbm_nm: Option<Vec<f64>>,
    /// With a schedule, per starboard strip of its region (`hinge_strips_y_m`), the peak
    /// `|M_j|` over the samples, increments over 1 g: from the whole unsteady pressure on the
    /// strip's movable panels, and from the schedule's own (the gust left out) [N m].
    #[serde(skip_serializing_if = "Vec::is_empty")]
    peak_hinge_nm: Vec<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    peak_hinge_control_nm: Vec<f64>,
    #[serde(skip)]
    history: History,
    #[serde(skip)]
    written: usize,
}

#[derive(Serialize)]
struct Critical {
    gradient_m: f64,
    sign: f64,
    peak_dn_z: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    peak_rbm_nm: Option<f64>,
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

/// The sample of `channel` of largest magnitude, with its sign (what a GLA program's rows see).
fn sampled(history: &History, channel: usize) -> f64 {
    history.channels[channel]
        .iter()
        .fold(0.0, |m: f64, &v| if v.abs() > m.abs() { v } else { m })
}

/// The refined extreme of `channel` of largest magnitude, with its sign.
fn largest(history: &History, channel: usize) -> f64 {
    let e = history.extremes(channel);
    if e.max.abs() >= e.min.abs() {
        e.max
    } else {
        e.min
    }
}

pub fn run(args: &GustArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let freedom = freedom_flag(args.rigid.as_deref())?;
    if let Some(dir) = &args.out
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
    let gradients = match args.gradient_m {
        Some(h) if !(GRADIENT_MIN_M..=GRADIENT_MAX_M).contains(&h) || !h.is_finite() => {
            return Err(InputError::flag(
                "--gradient-m",
                h,
                format!("must be from {GRADIENT_MIN_M} to {GRADIENT_MAX_M} m (CS-25.341(a)(3))"),
            )
            .into());
        }
        Some(h) => vec![h],
        None => GRADIENTS_M.to_vec(),
    };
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
    // Every gust's design velocity first, so that a model without [gust] fails before the work.
    let designs = gradients
        .iter()
        .map(|&h| {
            DiscreteGust::at(&aircraft, &point, h, 1.0)
                .map_err(|e| InputError::new(&file, "gust", "(missing)", e.to_string()))
        })
        .collect::<Result<Vec<_>, _>>()?;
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
    let n_stations = gusts.transfer.n_stations;
    let mut cases = Vec::new();
    let schedule = scheduled.as_ref().map(|(_, s, _)| s);
    let hinge_channels: Vec<usize> = (0..hinge_rows.len())
        .map(|j| gusts.transfer.hinge_channel(j))
        .collect();
    for design in &designs {
        let up = gusts
            .transfer
            .history(design.gradient_m, design.design_tas_m_s);
        let written_s = (gusts.transfer.extent_m + 2.0 * design.gradient_m) / speed + SETTLE_S;
        for sign in [1.0, -1.0] {
            if let Some(schedule) = schedule {
                // The schedule acts as it is in both gusts (it is not mirrored with the gust).
                let mut history = gusts.transfer.history_with(
                    design.gradient_m,
                    sign * design.design_tas_m_s,
                    Some(schedule),
                );
                // The strips' hinge moments (issue 34, section 3): all of the pressure, and
                // the schedule's own (its history without the gust).
                let own = gusts.transfer.channels_with(
                    design.gradient_m,
                    0.0,
                    Some(schedule),
                    &hinge_channels,
                );
                let all: Vec<Vec<f64>> = history.channels.split_off(SECTIONS + 3 * n_stations);
                let mut gust_case = case(design, sign, history, written_s, one_g.as_ref(), true);
                gust_case.peak_hinge_nm = all.iter().map(|h| largest_magnitude(h)).collect();
                gust_case.peak_hinge_control_nm =
                    own.iter().map(|h| largest_magnitude(h)).collect();
                cases.push(gust_case);
                continue;
            }
            let history = History {
                time_s: up.time_s.clone(),
                channels: up
                    .channels
                    .iter()
                    .map(|c| c.iter().map(|v| sign * v).collect())
                    .collect(),
            };
            cases.push(case(
                design,
                sign,
                history,
                written_s,
                one_g.as_ref(),
                false,
            ));
        }
    }
    let critical = cases
        .iter()
        .max_by(|a, b| {
            let key = |c: &GustCase| c.peak_rbm_nm.map_or(c.peak_dn_z.abs(), f64::abs);
            key(a).total_cmp(&key(b))
        })
        .map(|c| Critical {
            gradient_m: c.gradient_m,
            sign: c.sign,
            peak_dn_z: c.peak_dn_z,
            peak_rbm_nm: c.peak_rbm_nm,
        })
        .expect("at least one gust");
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
        gusts: cases,
        critical,
    };
    let text = finite_json(&json, "gust")?;
    if let Some(dir) = &args.out {
        write_outputs(dir, &json, has_sections)?;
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
    Ok(OneG {
        rbm_nm: result.section_loads[0].mx,
        tip_deflection_m: result.tip_deflection_m,
        sections: result
            .section_loads
            .iter()
            .filter(|l| l.side == crate::geometry::Side::Right)
            .flat_map(|l| [l.fz, l.mx, l.my])
            .collect(),
    })
}

fn case(
    design: &DiscreteGust,
    sign: f64,
    history: History,
    written_s: f64,
    one_g: Option<&OneG>,
    samples: bool,
) -> GustCase {
    let largest = |history: &History, channel: usize| {
        if samples {
            sampled(history, channel)
        } else {
            largest(history, channel)
        }
    };
    let written = history
        .time_s
        .iter()
        .take_while(|&&t| t <= written_s)
        .count();
    let take = |c: usize| history.channels[c][..written].to_vec();
    let peak_dn_z = largest(&history, DN_Z);
    let peak_pitch_deg = largest(&history, PITCH_DEG);
    let rbm = SECTIONS + 1;
    let sections = one_g.filter(|_| history.channels.len() > rbm);
    // With a schedule, the GLA programs' peak: the largest |increment| over the samples, in
    // the gust's direction (an optimum's increments reach it with both signs).
    let peak_rbm_nm = sections.map(|g| {
        if samples {
            g.rbm_nm + sign * crate::optimise::gla::largest_magnitude(&history.channels[rbm])
        } else {
            g.rbm_nm + largest(&history, rbm)
        }
    });
    let peak_tip = sections.map(|g| g.tip_deflection_m + largest(&history, TIP_M));
    // Only the written part is kept (the window holds up to 2^15 samples per channel).
    let kept = History {
        time_s: history.time_s[..written].to_vec(),
        channels: (0..history.channels.len()).map(take).collect(),
    };
    GustCase {
        gradient_m: design.gradient_m,
        sign,
        u_ds_m_s: design.design_tas_m_s,
        u_ds_eas_m_s: design.design_eas_m_s,
        peak_dn_z,
        peak_pitch_deg,
        peak_rbm_nm,
        peak_tip_deflection_m: peak_tip,
        time_s: kept.time_s.clone(),
        dn_z: kept.channels[DN_Z].clone(),
        pitch_deg: kept.channels[PITCH_DEG].clone(),
        tip_deflection_m: sections.map(|g| {
            kept.channels[TIP_M]
                .iter()
                .map(|v| v + g.tip_deflection_m)
                .collect()
        }),
        rbm_nm: sections.map(|g| kept.channels[rbm].iter().map(|v| v + g.rbm_nm).collect()),
        history: kept,
        written,
        peak_hinge_nm: Vec::new(),
        peak_hinge_control_nm: Vec::new(),
    }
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

/// A CSV per gust (every channel, 1 g included for the tip and the sections), peaks.csv, and
/// the figures.
fn write_outputs(dir: &Path, json: &GustJson, has_sections: bool) -> anyhow::Result<()> {
    let one_g = json.one_g.as_ref();
    let n_stations = json
        .gusts
        .first()
        .map_or(0, |c| (c.history.channels.len() - SECTIONS) / 3);
    for c in &json.gusts {
        let mut writer = csv::Writer::from_writer(Vec::new());
        let mut header = vec![
            "time_s".to_string(),
            "dn_z".into(),
            "pitch_deg".into(),
            "tip_deflection_m".into(),
            "dlift_n".into(),
        ];
        for s in 0..n_stations {
            header.extend(["fz_n", "mx_nm", "my_nm"].map(|k| format!("{k}_{s:02}")));
        }
        writer.write_record(&header)?;
        let tip_1g = one_g.map_or(0.0, |g| g.tip_deflection_m);
        for t in 0..c.written {
            let h = &c.history.channels;
            let mut record = vec![
                format!("{:.6e}", c.history.time_s[t]),
                format!("{:.6e}", h[DN_Z][t]),
                format!("{:.6e}", h[PITCH_DEG][t]),
                format!("{:.6e}", h[TIP_M][t] + tip_1g),
                format!("{:.6e}", h[LIFT_N][t]),
            ];
            let section_1g = |s: usize| {
                one_g
                    .and_then(|g| g.sections.get(s))
                    .copied()
                    .unwrap_or(0.0)
            };
            record.extend(
                (0..3 * n_stations).map(|s| format!("{:.6e}", h[SECTIONS + s][t] + section_1g(s))),
            );
            writer.write_record(&record)?;
        }
        let name = case_file(c.gradient_m, c.sign);
        emit(
            Some(&dir.join(name)),
            "--out",
            &String::from_utf8(writer.into_inner()?)?,
            &mut std::io::sink(),
        )?;
    }
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record([
        "gradient_m",
        "sign",
        "u_ds_m_s",
        "u_ds_eas_m_s",
        "peak_dn_z",
        "peak_pitch_deg",
        "peak_rbm_nm",
        "peak_tip_deflection_m",
        "history",
    ])?;
    for c in &json.gusts {
        let optional = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.6e}"));
        writer.write_record([
            format!("{}", c.gradient_m),
            format!("{}", c.sign as i32),
            format!("{:.6e}", c.u_ds_m_s),
            format!("{:.6e}", c.u_ds_eas_m_s),
            format!("{:.6e}", c.peak_dn_z),
            format!("{:.6e}", c.peak_pitch_deg),
            optional(c.peak_rbm_nm),
            optional(c.peak_tip_deflection_m),
            case_file(c.gradient_m, c.sign),
        ])?;
    }
    emit(
        Some(&dir.join("peaks.csv")),
        "--out",
        &String::from_utf8(writer.into_inner()?)?,
        &mut std::io::sink(),
    )?;
    let (channel, what, label, offset) = if has_sections {
        (
            "rbm",
            "root bending moment",
            "root bending moment [N m]",
            one_g.map_or(0.0, |g| g.rbm_nm),
        )
    } else {
        ("dn_z", "load factor", "load factor increment", 0.0)
    };
    let history = |c: &GustCase| -> Vec<[f64; 2]> {
        let values = if has_sections {
            &c.history.channels[SECTIONS + 1]
        } else {
            &c.history.channels[DN_Z]
        };
        (0..c.written)
            .map(|t| [c.history.time_s[t], values[t] + offset])
            .collect()
    };
    // The shortest, a middle and the longest gradient, and the critical one: four colours.
    let shown: Vec<f64> = {
        let mut h: Vec<f64> = json.gusts.iter().map(|c| c.gradient_m).collect();
        h.dedup();
        let mut pick = vec![
            h[0],
            h[h.len() / 2],
            h[h.len() - 1],
            json.critical.gradient_m,
        ];
        pick.sort_by(f64::total_cmp);
        pick.dedup();
        pick
    };
    let series: Vec<Series> = json
        .gusts
        .iter()
        .filter(|c| shown.contains(&c.gradient_m))
        .enumerate()
        .map(|(i, c)| Series {
            label: format!(
                "H {} m {}",
                c.gradient_m,
                if c.sign > 0.0 { "up" } else { "down" }
            ),
            points: history(c),
            dashed: c.sign < 0.0,
            markers: false,
            colour: i / 2,
        })
        .collect();
    let svg = line_plot(&Plot {
        title: format!(
            "{what} in CS-25 gusts, flight point {} ({}, 1 g included)",
            json.flight_point, json.freedom
        ),
        x_label: "time [s]".into(),
        y_label: label.into(),
        series,
    })
    .map_err(super::not_written("the history figure"))?;
    emit(
        Some(&dir.join(format!("{channel}_history.svg"))),
        "--out",
        &svg,
        &mut std::io::sink(),
    )?;
    let peaks = |sign: f64| Series {
        label: if sign > 0.0 {
            "up gusts".into()
        } else {
            "down gusts".into()
        },
        points: json
            .gusts
            .iter()
            .filter(|c| c.sign == sign)
            .map(|c| {
                [
                    c.gradient_m,
                    if has_sections {
                        c.peak_rbm_nm.unwrap_or(0.0)
                    } else {
                        c.peak_dn_z
                    },
                ]
            })
            .collect(),
        dashed: sign < 0.0,
        markers: true,
        colour: usize::from(sign < 0.0),
    };
    let svg = line_plot(&Plot {
        title: format!(
            "peak {what} against the gust gradient, flight point {}",
            json.flight_point
        ),
        x_label: "gradient H [m]".into(),
        y_label: label.into(),
        series: vec![peaks(1.0), peaks(-1.0)],
    })
    .map_err(super::not_written("the peak figure"))?;
    emit(
        Some(&dir.join(format!("peak_{channel}.svg"))),
        "--out",
        &svg,
        &mut std::io::sink(),
    )?;
    Ok(())
}

fn case_file(gradient_m: f64, sign: f64) -> String {
    format!(
        "gust_h{gradient_m}_{}.csv",
        if sign > 0.0 { "up" } else { "down" }
    )
}

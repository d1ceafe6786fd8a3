//! `downwash check FILE`: reads a model, a sweep spec or an optimise spec with the loaders the
//! commands use, and prints what a run would do (panels, elements, masses, flight points and
//! their CS-25 design gust velocities,
//! regions, control points, candidates, solves and an estimate of the time) without running
//! it. The kind of file is told by its top-level tables: a model has `[reference]`, a sweep
//! spec `[regions]`, an optimise spec `[region]`.
//!
//! The time estimate scales the rates measured on the development machine (2 cores of an AMD
//! EPYC with AVX-512: about 6e3 screened candidates/s per core, 3.3 ms per region solved
//! exactly, 0.45 s per refinement, 0.7 s of set-up) by the number of threads here; it says so.

use crate::gust::cs25;
use crate::model::{Aircraft, InputError};
use crate::movables::{SurfacePanels, lifting_surface};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// A model (`sweeps/aircraft/uharw.toml`), a sweep spec or an optimise spec.
    pub file: PathBuf,
}

/// Screened candidates per second and thread, seconds per exact region and per refinement,
/// and set-up seconds, as measured on the development machine.
const SCREEN_PER_THREAD: f64 = 6.0e3;
const EXACT_REGION_S: f64 = 3.3e-3;
const REFINEMENT_S: f64 = 0.45;
const SETUP_S: f64 = 0.7;

pub fn run(args: &CheckArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let path = &args.file;
    let source = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::file(path, format!("cannot read: {e}")))?;
    let table: toml::Table = crate::model::parse::from_toml(&text, &source)?;
    let report = if table.contains_key("reference") {
        model_report(path)?
    } else if table.contains_key("regions") {
        sweep_report(path)?
    } else if table.contains_key("region") {
        optimise_report(path)?
    } else {
        return Err(InputError::new(
            &source,
            "",
            "",
            "cannot tell what this file is: a model has [reference], a sweep spec [regions], an optimise spec [region]",
        )
        .into());
    };
    write!(out, "{report}")?;
    Ok(())
}

fn model_report(path: &Path) -> anyhow::Result<String> {
    let (aircraft, lattice) = super::load_lattice(path, false)?;
    let mut text = String::new();
    writeln!(text, "{}: an aircraft model, valid", path.display())?;
    writeln!(
        text,
        "  lattice: {} panels on the half model ({} with the explicit full model)",
        lattice.panels.len(),
        full_panels(&aircraft, lattice.panels.len())
    )?;
    for (k, surface) in aircraft.surfaces.iter().enumerate() {
        let panels = lattice.panels.iter().filter(|p| p.surface == k).count();
        writeln!(text, "    {}: {panels} panels", surface.name)?;
    }
    match &aircraft.structure {
        Some(s) => writeln!(
            text,
            "  structure: {} beam elements on {}, {} stations, {}",
            s.n_elements,
            s.surface,
            s.stations.len(),
            if s.strut.is_some() {
                "with a strut"
            } else {
                "no strut"
            }
        )?,
        None => writeln!(text, "  structure: none (a rigid aircraft)")?,
    }
    if let Some(m) = &aircraft.mass {
        writeln!(
            text,
            "  mass: {} kg, centre of gravity at {:?} m",
            m.total, m.cg
        )?;
    }
    let controls: Vec<&str> = aircraft.controls.iter().map(|c| c.name.as_str()).collect();
    writeln!(text, "  controls: {}", controls.join(", "))?;
    if let Some(g) = &aircraft.gust {
        writeln!(
            text,
            "  gusts (CS-25.341(a)): MLW {} kg, MZFW {} kg, Z_mo {} m; U_ds at H = {} m and each point's design speed below",
            g.max_landing_mass,
            g.max_zero_fuel_mass,
            g.max_operating_altitude_m,
            cs25::GRADIENT_MAX_M
        )?;
    }
    writeln!(text, "  flight points: {}", aircraft.flight_points.len())?;
    for (i, p) in aircraft.flight_points.iter().enumerate() {
        write!(
            text,
            "    {}: Mach {}, {} m, q = {} Pa",
            i + 1,
            p.mach,
            p.altitude_m,
            p.q_pa
        )?;
        match cs25::DiscreteGust::at(&aircraft, p, cs25::GRADIENT_MAX_M, 1.0) {
            Ok(gust) => writeln!(
                text,
                ", gust U_ds {:.2} m/s EAS ({:.2} m/s TAS) at {}",
                gust.design_eas_m_s,
                gust.design_tas_m_s,
                p.design_speed.symbol()
            )?,
            Err(_) => writeln!(text)?,
        }
    }
    flutter_margins(&aircraft, &mut text)?;
    Ok(text)
}

/// CS-25.629's freedom from aeroelastic instability up to 1.15 V_D at each flight point flown
/// at V_D ([`crate::flutter::margin`]), one line per point and freedom.
fn flutter_margins(aircraft: &Aircraft, text: &mut String) -> anyhow::Result<()> {
    use crate::flutter::margin::{Verdict, dive_margins};
    let factor = crate::optimise::gla_flutter::FLUTTER_MARGIN;
    let Some(margins) = dive_margins(aircraft, factor)? else {
        return Ok(());
    };
    if margins.is_empty() {
        writeln!(
            text,
            "  flutter margin: no flight point is flown at V_D (design_speed = \"dive\"), so there is no 1.15 V_D to check"
        )?;
        return Ok(());
    }
    for margin in margins {
        let (v_d, required) = (margin.v_d_m_s, margin.required_m_s);
        write!(
            text,
            "  flutter margin at flight point {} ({}, V_D {v_d:.1} m/s, 1.15 V_D {required:.1} m/s): ",
            margin.flight_point + 1,
            margin.freedom.id()
        )?;
        match margin.verdict {
            Verdict::ZeroSpeed => {
                writeln!(text, "not computed: the point is at Mach 0, so V_D is 0")?
            }
            Verdict::Failed(e) => writeln!(text, "not computed: {e}")?,
            Verdict::UndampedAtFirstSpeed { mode, speed_m_s } => writeln!(
                text,
                "mode {} is undamped from the sweep's first speed, {speed_m_s:.1} m/s: NOT CLEAR",
                mode + 1
            )?,
            Verdict::Lowest {
                name,
                crossing: c,
                clear,
            } => writeln!(
                text,
                "{name} at {:.1} m/s ({:.2} Hz, mode {}), {:.3} x 1.15 V_D: {}",
                c.velocity_m_s,
                c.frequency_hz,
                c.mode + 1,
                c.velocity_m_s / required,
                if clear { "clear" } else { "NOT CLEAR" }
            )?,
            Verdict::NoneUpTo { speed_m_s } => writeln!(
                text,
                "no flutter or divergence up to {speed_m_s:.1} m/s: clear"
            )?,
        }
    }
    Ok(())
}

/// Panels of the explicit full model: mirrored surfaces twice.
fn full_panels(aircraft: &Aircraft, half: usize) -> usize {
    match crate::aero::Lattice::new(aircraft, true) {
        Ok(full) => full.panels.len(),
        Err(_) => half,
    }
}

/// The aircraft and its lifting surface's span in metres (for the spanwise control-point
/// counts).
fn surface_span(
    aircraft_path: &Path,
    name: Option<&str>,
    source: &str,
) -> anyhow::Result<(Aircraft, f64)> {
    let (aircraft, lattice) = super::load_lattice(aircraft_path, false)?;
    let (surface, _) = lifting_surface(&aircraft, name, source, "lifting_surface")?;
    let span_m = SurfacePanels::new(&lattice, surface).span_m;
    Ok((aircraft, span_m))
}

fn sweep_report(path: &Path) -> anyhow::Result<String> {
    let sweep = crate::sweep::spec::load(path)?;
    let source = sweep.source();
    let (_, span_m) = surface_span(
        &sweep.aircraft_path,
        sweep.spec.lifting_surface.as_deref(),
        &source,
    )?;
    let regions = &sweep.candidates.regions;
    let controls: Vec<usize> = regions
        .iter()
        .map(|r| crate::movables::SurfaceSpec::default().n_ctrl_u * r.n_ctrl_v(span_m))
        .collect();
    let (weightings, points) = (sweep.spec.mla.weights.len(), sweep.flight_points.len());
    let candidates = regions.len() * weightings * points;
    let exact_regions = (sweep.top_k() * weightings).min(regions.len()) * points;
    let refinements = if sweep.spec.refinement.sqp {
        weightings * points
    } else {
        0
    };
    let threads = rayon::current_num_threads() as f64;
    let estimate = SETUP_S
        + candidates as f64 / (SCREEN_PER_THREAD * threads)
        + exact_regions as f64 * EXACT_REGION_S / threads
        + refinements as f64 * REFINEMENT_S / threads;
    let mut text = String::new();
    writeln!(text, "{source}: a sweep spec, valid")?;
    writeln!(text, "  aircraft: {}", sweep.aircraft_path.display())?;
    let listed: Vec<String> = sweep
        .flight_points
        .iter()
        .map(|i| (i + 1).to_string())
        .collect();
    writeln!(text, "  flight points: {}", listed.join(", "))?;
    writeln!(
        text,
        "  regions: {} ({} combinations left out: not regions)",
        regions.len(),
        sweep.candidates.left_out
    )?;
    writeln!(
        text,
        "  control points per region: {} to {}",
        controls.iter().min().unwrap_or(&0),
        controls.iter().max().unwrap_or(&0)
    )?;
    writeln!(text, "  weightings: {weightings}")?;
    writeln!(
        text,
        "  candidates: {candidates} screened (regions x weightings x flight points), at most {exact_regions} regions solved exactly, {refinements} refinements"
    )?;
    writeln!(
        text,
        "  estimated time: {estimate:.0} s on the CPU with {threads} threads (rates measured on a 2-core AVX-512 machine, scaled)"
    )?;
    Ok(text)
}

fn optimise_report(path: &Path) -> anyhow::Result<String> {
    let loaded = crate::optimise::spec::load(path)?;
    let source = path.display().to_string();
    let spec = &loaded.spec;
    let (aircraft, span_m) = surface_span(
        &loaded.aircraft_path,
        spec.lifting_surface.as_deref(),
        &source,
    )?;
    let points = spec
        .flight_points
        .resolve(&source, aircraft.flight_points.len())?;
    let n_ctrl = crate::movables::SurfaceSpec::default().n_ctrl_u * spec.region.n_ctrl_v(span_m);
    let mut text = String::new();
    writeln!(text, "{source}: an optimise spec, valid")?;
    writeln!(text, "  aircraft: {}", loaded.aircraft_path.display())?;
    writeln!(text, "  region: {} ({n_ctrl} control points)", spec.region)?;
    writeln!(
        text,
        "  flight points: {}; per flight point 2 HQ LPs and {} MLA LPs{}",
        points.len(),
        spec.mla.weights.len(),
        if spec.pareto.is_some() {
            ", and the Pareto points"
        } else {
            ""
        }
    )?;
    Ok(text)
}

//! `downwash field`, the movable options of `downwash trim`, and `downwash discretise`: flags and
//! files in, the library's movables ([`crate::movables`]) in between, text out; the JSON and
//! the map come from [`crate::report::movables`], a recorded case is rebuilt by
//! [`crate::movables::rebuild`].

use super::{emit, int_flag, output_path};
use crate::aero::Lattice;
use crate::model::{Aircraft, InputError};
use crate::movables::discretise::{Discretisation, discretise};
use crate::movables::hinge::HingeLoad;
use crate::movables::rebuild::{read_case, rebuild};
use crate::movables::{
    Movable, MovableCase, MovableError, MovableKind, Region, SplineSurface, SurfacePanels,
    SurfaceSpec, lifting_surface, nets, within_limits,
};
use crate::report::movables::{basis_json, field_json, field_plot};
use clap::Args;
use std::path::PathBuf;

pub use crate::report::movables::region_map;

/// The movable options shared by `field` and `trim`.
#[derive(Debug, Clone, Args)]
pub struct MovableArgs {
    /// Movable region: y1=..,y2=..,c_mov=..,dy_cp=.. (y1, y2 fractions of the semi-span, c_mov a
    /// chord fraction, dy_cp in metres).
    #[arg(long, allow_hyphen_values = true)]
    pub region: Option<String>,
    /// Control-net CSV (`i,l,value` or `i,l,flap,aileron`).
    #[arg(long)]
    pub control_points: Option<PathBuf>,
    /// What the net drives: flap (symmetric), aileron (antisymmetric) or flaperon (both nets).
    #[arg(long, default_value = "flap")]
    pub surface: String,
    /// The lifting surface that carries the region (default: the structure's, or "wing").
    #[arg(long)]
    pub lifting_surface: Option<String>,
    /// Chordwise B-spline degree.
    #[arg(long, default_value_t = 2, allow_negative_numbers = true)]
    pub degree_u: i64,
    /// Spanwise B-spline degree.
    #[arg(long, default_value_t = 2, allow_negative_numbers = true)]
    pub degree_v: i64,
    /// Chordwise control points (4 can model a reflex).
    #[arg(long, default_value_t = 4, allow_negative_numbers = true)]
    pub chordwise_points: i64,
    /// What the hinge moments count: the force due to the movable's own downwash (control, the
    /// paper's Eq. 6) or the panels' whole trimmed force (total).
    #[arg(long, default_value = "control", value_parser = ["control", "total"])]
    pub hinge_load: String,
}

impl MovableArgs {
    /// The `--hinge-load` asked for (clap has checked the word).
    pub fn hinge_load(&self) -> HingeLoad {
        HingeLoad::parse(&self.hinge_load).unwrap_or_default()
    }

    fn spec(&self) -> Result<SurfaceSpec, InputError> {
        Ok(SurfaceSpec {
            degree_u: int_flag("--degree-u", self.degree_u, 1)?,
            degree_v: int_flag("--degree-v", self.degree_v, 1)?,
            n_ctrl_u: int_flag("--chordwise-points", self.chordwise_points, 1)?,
        })
    }
}

#[derive(Debug, Args)]
pub struct FieldArgs {
    pub model: PathBuf,
    #[command(flatten)]
    pub movable: MovableArgs,
    /// Draw the downwash seen from above as SVG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[arg(long)]
    pub json: bool,
    /// Write the region's basis matrix (paper Eq. 10) as JSON instead: for every covered
    /// panel its control points and weights. Needs --region only.
    #[arg(long, conflicts_with_all = ["control_points", "plot"])]
    pub basis: bool,
}

#[derive(Debug, Args)]
pub struct DiscretiseArgs {
    /// A result written by `downwash trim --region ... --json`.
    pub result: PathBuf,
    /// The largest number of rigid movables; every K = 1..=K is reported.
    #[arg(long, allow_negative_numbers = true)]
    pub movables: i64,
    #[arg(long)]
    pub json: bool,
    /// What the hinge moments count (as `downwash trim --hinge-load`).
    #[arg(long, default_value = "control", value_parser = ["control", "total"])]
    pub hinge_load: String,
}

/// A movable error as bad input, blamed on the flag that sets what is wrong.
fn movable_error(args: &MovableArgs, region_text: &str, error: MovableError) -> InputError {
    match error {
        MovableError::Degree { direction, degree } => {
            let flag = if direction == "chordwise" {
                "--degree-u"
            } else {
                "--degree-v"
            };
            InputError::flag(flag, degree, "must lie in 1..=7")
        }
        MovableError::TooFewControlPoints {
            direction: "chordwise",
            n,
            degree,
        } => InputError::flag(
            "--chordwise-points",
            n,
            format!("fewer than --degree-u + 1 = {}", degree + 1),
        ),
        MovableError::TooFewControlPoints { n, degree, .. } => {
            let dy_cp = Region::parse(region_text).map_or(f64::NAN, |r| r.dy_cp);
            InputError::flag(
                "--region",
                region_text,
                format!(
                    "dy_cp = {dy_cp} leaves {n} spanwise control points, fewer than --degree-v + 1 = {}",
                    degree + 1
                ),
            )
        }
        MovableError::TooManyControlPoints {
            direction: "chordwise",
            max,
        } => InputError::flag(
            "--chordwise-points",
            args.chordwise_points,
            format!("more than {max} chordwise control points"),
        ),
        other => InputError::flag("--region", region_text, other.to_string()),
    }
}

/// The movable that `--region` and `--control-points` describe, with the name of its lifting
/// surface; `None` when neither is given.
pub fn movable_from_args(
    aircraft: &Aircraft,
    lattice: &Lattice,
    args: &MovableArgs,
    file: &str,
) -> Result<Option<(Movable, String)>, InputError> {
    let (Some(region_text), net_path) = (&args.region, &args.control_points) else {
        if args.control_points.is_some() {
            return Err(InputError::flag("--control-points", "", "needs --region"));
        }
        return Ok(None);
    };
    let net_path = net_path.as_ref().ok_or_else(|| {
        InputError::flag("--region", region_text, "needs --control-points NET.csv")
    })?;
    let kind = MovableKind::parse(&args.surface).ok_or_else(|| {
        InputError::flag(
            "--surface",
            &args.surface,
            "expected flap, aileron or flaperon",
        )
    })?;
    let (spline, panels, name) = spline_from_args(aircraft, lattice, args, region_text, file)?;
    let nets = nets::read_csv(net_path, kind, spline.n_ctrl_u(), spline.n_ctrl_v())?;
    let movable =
        Movable::new(spline, panels, nets).map_err(|e| movable_error(args, region_text, e))?;
    Ok(Some((movable, name)))
}

/// The B-spline surface of `--region` (its text `region_text`) on its lifting surface, with
/// that surface's panels and name.
fn spline_from_args(
    aircraft: &Aircraft,
    lattice: &Lattice,
    args: &MovableArgs,
    region_text: &str,
    file: &str,
) -> Result<(SplineSurface, SurfacePanels, String), InputError> {
    let blame = |e: MovableError| movable_error(args, region_text, e);
    let region = Region::parse(region_text).map_err(blame)?;
    let (surface, name) = lifting_surface(
        aircraft,
        args.lifting_surface.as_deref(),
        file,
        "--lifting-surface",
    )?;
    let panels = SurfacePanels::new(lattice, surface);
    let spline = SplineSurface::new(region, args.spec()?, panels.span_m).map_err(blame)?;
    Ok((spline, panels, name))
}

/// `downwash field --basis`: the basis matrix of the region (paper Eq. 10) as JSON, one entry
/// per covered panel with its control points (`i + n_ctrl_u l`) and weights.
fn write_basis(
    aircraft: &Aircraft,
    lattice: &Lattice,
    args: &FieldArgs,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let file = args.model.display().to_string();
    let region_text = args
        .movable
        .region
        .as_deref()
        .ok_or_else(|| InputError::flag("--basis", "", "needs --region"))?;
    let (spline, panels, name) =
        spline_from_args(aircraft, lattice, &args.movable, region_text, &file)?;
    let basis = crate::movables::BasisMatrix::build(&spline, &panels)
        .map_err(|e| movable_error(&args.movable, region_text, e))?;
    let value = basis_json(&spline, &name, lattice.len(), &basis);
    writeln!(out, "{}", super::finite_json(&value, "field --basis")?)?;
    Ok(())
}

pub fn run_field(args: &FieldArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let file = args.model.display().to_string();
    if let Some(plot) = &args.plot {
        output_path(plot, "--plot")?;
    }
    let (aircraft, lattice) = super::load_lattice(&args.model, false)?;
    if args.basis {
        return write_basis(&aircraft, &lattice, args, out);
    }
    let (movable, _) =
        movable_from_args(&aircraft, &lattice, &args.movable, &file)?.ok_or_else(|| {
            InputError::flag("--region", "", "field needs --region and --control-points")
        })?;
    let w = movable.downwash.total();
    if let Some(path) = &args.plot {
        emit(
            Some(path),
            "--plot",
            &field_plot(&lattice, &movable, &w).map_err(super::not_written("--plot"))?,
            out,
        )?;
    }
    let within = aircraft
        .movable_limits
        .as_ref()
        .map(|l| within_limits(l, &movable.nets));
    if args.json {
        let value = field_json(&movable, &w, within);
        writeln!(out, "{}", super::finite_json(&value, "field")?)?;
        return Ok(());
    }
    print_field(args, &movable, &w, within, out)
}

fn print_field(
    args: &FieldArgs,
    movable: &Movable,
    w: &[f64],
    within: Option<bool>,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let s = &movable.spline;
    writeln!(
        out,
        "{}: region {}, {} surface",
        args.model.display(),
        movable.region,
        movable.nets.kind().name()
    )?;
    writeln!(
        out,
        "  degrees {} x {}, control points {} x {} (chordwise x spanwise)",
        s.knots_u.degree,
        s.knots_v.degree,
        s.n_ctrl_u(),
        s.n_ctrl_v()
    )?;
    writeln!(out, "  knots u {:?}", s.knots_u.knots)?;
    writeln!(out, "  knots v {:?}", s.knots_v.knots)?;
    writeln!(
        out,
        "  {} panels covered; downwash from {:.4} to {:.4}",
        movable.basis.rows.len(),
        w.iter().cloned().fold(f64::INFINITY, f64::min),
        w.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
    )?;
    if let Some(within) = within {
        writeln!(out, "  within the model's movable_limits: {within}")?;
    }
    if let Some(path) = &args.plot {
        writeln!(out, "  plot written to {}", path.display())?;
    }
    Ok(())
}

/// Re-trims a recorded case with K = 1..=k_max rigid movables and reports what each costs.
pub fn run_discretise(args: &DiscretiseArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let k_max = int_flag("--movables", args.movables, 1)?;
    let case = read_case(&args.result)?;
    let (setup, flight_point, manoeuvre, movable) = rebuild(&args.result, &case)?;
    let n_strips = movable.n_strips();
    if k_max > n_strips {
        return Err(InputError::flag(
            "--movables",
            k_max,
            format!(
                "the region covers {n_strips} strips of the starboard wing, so at most {n_strips} movables"
            ),
        )
        .into());
    }
    let point = setup.flight_point(flight_point - 1)?;
    let load = HingeLoad::parse(&args.hinge_load).unwrap_or_default();
    let result = discretise(&setup, &point, manoeuvre, &movable, k_max, load)?;
    if args.json {
        writeln!(out, "{}", super::finite_json(&result, "discretise")?)?;
        return Ok(());
    }
    super::finite_json(&result, "discretise")?;
    print_discretisation(&case, &result, out)
}

fn print_discretisation(
    case: &MovableCase,
    result: &Discretisation,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    writeln!(
        out,
        "{}: {} at flight point {}, region {}",
        case.model.display(),
        case.manoeuvre,
        case.flight_point,
        case.region
    )?;
    writeln!(
        out,
        "{:>4} {:>14} {:>10} {:>16} {:>10} {:>16} {:>10}",
        "K", "fit error", "alpha", "root Mx [N m]", "dRBM %", "M_beta [N m]", "p [deg/s]"
    )?;
    let c = &result.continuous;
    writeln!(
        out,
        "{:>4} {:>14} {:>10.4} {:>16.1} {:>10} {:>16.1} {:>10.3}",
        "cont", "", c.alpha_deg, c.root_bending_moment_nm, "", c.hinge_moment_total, c.p_deg_s
    )?;
    for row in &result.discrete {
        let t = &row.trim;
        writeln!(
            out,
            "{:>4} {:>14.6e} {:>10.4} {:>16.1} {:>10.3} {:>16.1} {:>10.3}",
            row.k,
            row.fit_squared_error,
            t.alpha_deg,
            t.root_bending_moment_nm,
            100.0 * (t.root_bending_moment_nm - c.root_bending_moment_nm)
                / c.root_bending_moment_nm,
            t.hinge_moment_total,
            t.p_deg_s
        )?;
    }
    let Some(last) = result.discrete.last() else {
        return Ok(());
    };
    writeln!(out, "movables for K = {}:", last.k)?;
    let parts = [
        ("flap", &last.movables.flap),
        ("aileron", &last.movables.aileron),
    ];
    for (part, list) in parts {
        for (n, m) in list.iter().flatten().enumerate() {
            writeln!(
                out,
                "  {part} {}: y {:.2} to {:.2} m, chord {:.3} m ({} c), w {:.4}, deflection {:.2} deg",
                n + 1,
                m.y_m[0],
                m.y_m[1],
                m.chord_m,
                m.chord_fraction,
                m.w,
                m.deflection_deg
            )?;
        }
    }
    Ok(())
}

//! `downwash field`, the movable options of `downwash trim`, and `downwash discretise`: control
//! nets from CSV, the B-spline downwash on the lattice, its plot, hinge moments and the step to
//! K rigid movables.
//!
//! Control-net CSV: header `i,l,value` (one surface) or `i,l,flap,aileron` (a flaperon), with
//! `i` chordwise from 0 at the hinge line and `l` spanwise from 0 at `y1`; every control point
//! exactly once.

use super::emit;
use crate::aero::{Lattice, LatticeModel};
use crate::geometry::Side;
use crate::model::{Aircraft, InputError};
use crate::movables::discrete::{fit, segment_row_downwash, spanwise_samples};
use crate::movables::hinge::{self, StripMoment};
use crate::movables::{
    BasisMatrix, ControlNets, MovableDownwash, MovableKind, Region, SplineSurface, SurfacePanels,
    SurfaceSpec, within_limits,
};
use crate::report::{PanelPatch, downwash_map};
use crate::trim::{ExtraOutputs, FlightPointSetup, Manoeuvre, TrimResult, TrimSetup, trim_with};
use clap::Args;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The movable options shared by `field` and `trim`.
#[derive(Debug, Clone, Args)]
pub struct MovableArgs {
    /// Movable region: y1=..,y2=..,c_mov=..,dy_cp=.. (y1, y2 fractions of the semi-span, c_mov a
    /// chord fraction, dy_cp in metres).
    #[arg(long)]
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
    #[arg(long, default_value_t = 2)]
    pub degree_u: usize,
    /// Spanwise B-spline degree.
    #[arg(long, default_value_t = 2)]
    pub degree_v: usize,
    /// Chordwise control points (4 can model a reflex).
    #[arg(long, default_value_t = 4)]
    pub chordwise_points: usize,
}

impl MovableArgs {
    fn spec(&self) -> SurfaceSpec {
        SurfaceSpec {
            degree_u: self.degree_u,
            degree_v: self.degree_v,
            n_ctrl_u: self.chordwise_points,
        }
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
}

#[derive(Debug, Args)]
pub struct DiscretiseArgs {
    /// A result written by `downwash trim --region ... --json`.
    pub result: PathBuf,
    /// The largest number of rigid movables; every K = 1..=K is reported.
    #[arg(long)]
    pub movables: usize,
    #[arg(long)]
    pub json: bool,
}

/// A region on a lattice with its nets, ready to give downwash.
pub struct Movable {
    pub region: Region,
    pub spline: SplineSurface,
    pub panels: SurfacePanels,
    pub basis: BasisMatrix,
    pub nets: ControlNets,
    pub downwash: MovableDownwash,
}

/// What a `trim --region` result records so that `discretise` can redo it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MovableCase {
    pub model: PathBuf,
    pub flight_point: usize,
    pub manoeuvre: String,
    pub roll_rate_deg_s: Option<f64>,
    pub full: bool,
    pub rigid: bool,
    pub lifting_surface: String,
    pub region: Region,
    #[serde(default)]
    pub spec: Option<SurfaceSpec>,
    pub nets: ControlNets,
}

fn region_error(text: &str, e: crate::movables::MovableError) -> InputError {
    InputError::flag("--region", text, e.to_string())
}

/// Which lifting surface carries the region.
pub fn lifting_surface(
    aircraft: &Aircraft,
    requested: Option<&str>,
    file: &str,
) -> Result<(usize, String), InputError> {
    let name = requested
        .map(str::to_string)
        .or_else(|| aircraft.structure.as_ref().map(|s| s.surface.clone()))
        .unwrap_or_else(|| "wing".to_string());
    let index = aircraft
        .surfaces
        .iter()
        .position(|s| s.name == name)
        .ok_or_else(|| {
            InputError::new(file, "--lifting-surface", &name, "no surface has this name")
        })?;
    Ok((index, name))
}

/// Reads a control net for a spline of `n_u x n_v` points.
pub fn read_nets(
    path: &Path,
    kind: MovableKind,
    n_u: usize,
    n_v: usize,
) -> Result<ControlNets, InputError> {
    let file = path.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| InputError::file(path, format!("cannot read the control net: {e}")))?;
    let headers: Vec<String> = reader
        .headers()
        .map_err(|e| InputError::file(path, e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let expected: &[&str] = if kind == MovableKind::Flaperon {
        &["i", "l", "flap", "aileron"]
    } else {
        &["i", "l", "value"]
    };
    if headers != expected {
        return Err(InputError::new(
            &file,
            "header",
            headers.join(","),
            format!(
                "expected {} for --surface {}",
                expected.join(","),
                kind.name()
            ),
        ));
    }
    let columns = expected.len() - 2;
    let mut values = vec![vec![f64::NAN; n_u * n_v]; columns];
    for (line, record) in reader.records().enumerate() {
        let row = line + 2;
        let record =
            record.map_err(|e| InputError::new(&file, format!("row {row}"), "", e.to_string()))?;
        let field = |c: usize| record.get(c).unwrap_or("");
        let index = |c: usize, n: usize, name: &str| -> Result<usize, InputError> {
            let text = field(c);
            let value: usize = text.parse().map_err(|_| {
                InputError::new(
                    &file,
                    format!("row {row}, {name}"),
                    text,
                    "not a control-point index",
                )
            })?;
            if value >= n {
                return Err(InputError::new(
                    &file,
                    format!("row {row}, {name}"),
                    value,
                    format!("outside 0..{n} for this region"),
                ));
            }
            Ok(value)
        };
        let (i, l) = (index(0, n_u, "i")?, index(1, n_v, "l")?);
        for (c, target) in values.iter_mut().enumerate() {
            let text = field(2 + c);
            let value: f64 = text.parse().map_err(|_| {
                InputError::new(
                    &file,
                    format!("row {row}, {}", expected[2 + c]),
                    text,
                    "not a number",
                )
            })?;
            if !value.is_finite() {
                return Err(InputError::new(
                    &file,
                    format!("row {row}, {}", expected[2 + c]),
                    text,
                    "must be finite",
                ));
            }
            if !target[i + n_u * l].is_nan() {
                return Err(InputError::new(
                    &file,
                    format!("row {row}"),
                    format!("i = {i}, l = {l}"),
                    "this control point is given twice",
                ));
            }
            target[i + n_u * l] = value;
        }
    }
    if let Some(missing) = values[0].iter().position(|v| v.is_nan()) {
        return Err(InputError::new(
            &file,
            "control points",
            format!("i = {}, l = {}", missing % n_u, missing / n_u),
            format!(
                "missing: the region has {n_u} x {n_v} control points (chordwise x spanwise), every one needs a value"
            ),
        ));
    }
    let mut columns = values.into_iter();
    Ok(match kind {
        MovableKind::Flap => ControlNets {
            flap: columns.next(),
            aileron: None,
        },
        MovableKind::Aileron => ControlNets {
            flap: None,
            aileron: columns.next(),
        },
        MovableKind::Flaperon => ControlNets {
            flap: columns.next(),
            aileron: columns.next(),
        },
    })
}

impl Movable {
    /// Builds the region's basis on `lattice` and reads its nets.
    pub fn from_args(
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
        let region = Region::parse(region_text).map_err(|e| region_error(region_text, e))?;
        let (surface, name) = lifting_surface(aircraft, args.lifting_surface.as_deref(), file)?;
        let panels = SurfacePanels::new(lattice, surface);
        let spline = SplineSurface::new(region, args.spec(), panels.span_m)
            .map_err(|e| region_error(region_text, e))?;
        let basis =
            BasisMatrix::build(&spline, &panels).map_err(|e| region_error(region_text, e))?;
        let nets = read_nets(net_path, kind, spline.n_ctrl_u(), spline.n_ctrl_v())?;
        Ok(Some((
            Movable::new(region, spline, panels, basis, nets),
            name,
        )))
    }

    pub fn new(
        region: Region,
        spline: SplineSurface,
        panels: SurfacePanels,
        basis: BasisMatrix,
        nets: ControlNets,
    ) -> Self {
        let downwash = MovableDownwash::new(&basis, &panels, &nets);
        Self {
            region,
            spline,
            panels,
            basis,
            nets,
            downwash,
        }
    }

    /// Its outputs at a flight point, for `trim_with`.
    pub fn outputs(&self, setup: &TrimSetup, point: &FlightPointSetup) -> ExtraOutputs {
        let antisymmetric = self
            .nets
            .aileron
            .as_ref()
            .map(|_| self.downwash.antisymmetric.as_slice());
        setup.extra_outputs(point, &self.downwash.symmetric, antisymmetric)
    }

    /// Strip hinge moments of a trimmed state: the starboard wing, and the port wing too when
    /// the case has an antisymmetric part (paper Eq. 12 over both wings).
    pub fn hinge_moments(&self, setup: &TrimSetup, result: &TrimResult) -> Vec<StripMoment> {
        let lattice = &setup.lattice;
        let q = result.q_pa;
        let hinge_fraction = 1.0 - self.region.c_mov;
        let antisymmetric = !result.dcp_antisymmetric.is_empty();
        let force = |parity: f64| -> Vec<f64> {
            lattice
                .panels
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let anti = if antisymmetric {
                        result.dcp_antisymmetric[i]
                    } else {
                        0.0
                    };
                    q * p.area * (result.dcp_symmetric[i] + parity * anti)
                })
                .collect()
        };
        let mut moments = hinge::strip_moments(
            &self.basis,
            &self.panels,
            hinge_fraction,
            &force(1.0),
            &[Side::Right],
        );
        if antisymmetric {
            match lattice.model {
                LatticeModel::Full => moments.extend(hinge::strip_moments(
                    &self.basis,
                    &self.panels,
                    hinge_fraction,
                    &force(1.0),
                    &[Side::Left],
                )),
                LatticeModel::Half => {
                    let port = hinge::strip_moments(
                        &self.basis,
                        &self.panels,
                        hinge_fraction,
                        &force(-1.0),
                        &[Side::Right],
                    );
                    moments.extend(port.into_iter().map(|m| StripMoment {
                        side: Side::Left,
                        y: -m.y,
                        ..m
                    }));
                }
            }
        }
        moments
    }
}

pub fn run_field(args: &FieldArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let file = args.model.display().to_string();
    let (aircraft, lattice) = super::load_lattice(&args.model, false)?;
    let (movable, _) =
        Movable::from_args(&aircraft, &lattice, &args.movable, &file)?.ok_or_else(|| {
            InputError::flag("--region", "", "field needs --region and --control-points")
        })?;
    let w = movable.downwash.total();
    if let Some(path) = &args.plot {
        let outline: Vec<[[f64; 2]; 4]> = lattice
            .panels
            .iter()
            .filter(|p| p.surface == movable.panels.surface)
            .map(|p| p.corners.map(|c| [c.x, c.y]))
            .collect();
        let patches: Vec<PanelPatch> = movable
            .basis
            .rows
            .iter()
            .map(|r| PanelPatch {
                corners: lattice.panels[r.panel].corners.map(|c| [c.x, c.y]),
                w: w[r.panel],
            })
            .collect();
        let title = format!("downwash, region {}", movable.region);
        emit(Some(path), &downwash_map(&title, &outline, &patches), out)?;
    }
    let within = aircraft
        .movable_limits
        .as_ref()
        .map(|l| within_limits(l, &movable.nets));
    if args.json {
        let panels: Vec<serde_json::Value> = movable
            .basis
            .rows
            .iter()
            .map(|r| serde_json::json!({"index": r.panel, "u": r.u, "v": r.v, "coverage": r.coverage, "w": w[r.panel]}))
            .collect();
        let value = serde_json::json!({
            "region": movable.region,
            "surface": movable.nets.kind(),
            "degree_u": movable.spline.knots_u.degree,
            "degree_v": movable.spline.knots_v.degree,
            "n_ctrl_u": movable.spline.n_ctrl_u(),
            "n_ctrl_v": movable.spline.n_ctrl_v(),
            "knots_u": movable.spline.knots_u.knots,
            "knots_v": movable.spline.knots_v.knots,
            "within_limits": within,
            "panels": panels,
        });
        writeln!(out, "{value}")?;
        return Ok(());
    }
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
    let file = args.result.display().to_string();
    let text = std::fs::read_to_string(&args.result)
        .map_err(|e| InputError::file(&args.result, format!("cannot read: {e}")))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| InputError::file(&args.result, format!("not JSON: {e}")))?;
    let case: MovableCase =
        serde_json::from_value(value.get("movable").cloned().unwrap_or_default()).map_err(|e| {
            InputError::new(
                &file,
                "movable",
                "",
                format!("not a result of `downwash trim --region ... --json`: {e}"),
            )
        })?;
    if args.movables == 0 {
        return Err(InputError::flag("--movables", 0, "needs at least one movable").into());
    }
    let aircraft = Aircraft::from_file(&case.model)?;
    let model_file = case.model.display().to_string();
    let setup = TrimSetup::new(&aircraft, &model_file, case.full, case.rigid)?;
    let manoeuvre = Manoeuvre::parse(&case.manoeuvre, case.roll_rate_deg_s.map(f64::to_radians))
        .ok_or_else(|| {
            InputError::new(
                &file,
                "movable.manoeuvre",
                &case.manoeuvre,
                "unknown manoeuvre",
            )
        })?;
    let (surface, _) = lifting_surface(&aircraft, Some(&case.lifting_surface), &model_file)?;
    let panels = SurfacePanels::new(&setup.lattice, surface);
    let spline = SplineSurface::new(case.region, case.spec.unwrap_or_default(), panels.span_m)
        .map_err(|e| InputError::new(&file, "movable.region", "", e.to_string()))?;
    let basis = BasisMatrix::build(&spline, &panels)
        .map_err(|e| InputError::new(&file, "movable.region", "", e.to_string()))?;
    for (name, net) in [("flap", &case.nets.flap), ("aileron", &case.nets.aileron)] {
        if let Some(net) = net
            && net.len() != spline.n_ctrl()
        {
            return Err(InputError::new(
                &file,
                format!("movable.nets.{name}"),
                format!("{} values", net.len()),
                format!("the region on {} has {} control points (has the model changed since the trim?)", model_file, spline.n_ctrl()),
            )
            .into());
        }
    }
    if case.flight_point == 0 || case.flight_point > aircraft.flight_points.len() {
        return Err(InputError::new(
            &file,
            "movable.flight_point",
            case.flight_point,
            format!(
                "{} has {} flight points, counted from 1",
                model_file,
                aircraft.flight_points.len()
            ),
        )
        .into());
    }
    let point = setup.flight_point(case.flight_point - 1)?;
    let continuous = Movable::new(case.region, spline, panels, basis, case.nets.clone());
    let evaluate = |movable: &Movable| -> anyhow::Result<(TrimResult, f64)> {
        let extra = movable.outputs(&setup, &point);
        let result = trim_with(&setup, &point, manoeuvre, Some(&extra))?;
        let m_beta = hinge::total(&movable.hinge_moments(&setup, &result));
        Ok((result, m_beta))
    };
    let (reference, reference_m_beta) = evaluate(&continuous)?;
    let areas: Vec<f64> = setup.lattice.panels.iter().map(|p| p.area).collect();
    // Equivalent rigid deflection of a constant downwash: w = delta cos(Lambda_hinge).
    let slopes: Vec<f64> = continuous
        .basis
        .rows
        .iter()
        .map(|r| crate::trim::downwash::hinge_slope(&setup.lattice.panels[r.panel]))
        .collect();
    let hinge_slope = slopes.iter().sum::<f64>() / slopes.len() as f64;
    let n_strips = continuous
        .basis
        .rows
        .iter()
        .filter(|r| continuous.panels.strips[r.strip].side == Side::Right)
        .map(|r| r.strip)
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    let k_max = args.movables.min(n_strips);
    let mut rows = Vec::new();
    for k in 1..=k_max {
        // Fit each part of the movable (flap, aileron) with k segments; the rows' downwash of
        // the fit replaces the continuous one.
        let mut discrete = continuous.downwash.clone();
        let mut error = 0.0;
        let mut segments = serde_json::Map::new();
        for (name, net, target, antisymmetric) in [
            ("flap", &case.nets.flap, &mut discrete.symmetric, false),
            (
                "aileron",
                &case.nets.aileron,
                &mut discrete.antisymmetric,
                true,
            ),
        ] {
            let Some(net) = net else { continue };
            let row_w = continuous.basis.row_downwash(net);
            let samples = spanwise_samples(&continuous.basis, &continuous.panels, &areas, &row_w);
            let best = fit(&samples, k);
            error += best.squared_error;
            for (row, w) in continuous.basis.rows.iter().zip(segment_row_downwash(
                &continuous.basis,
                &continuous.panels,
                &samples,
                &best,
            )) {
                let parity =
                    if antisymmetric && continuous.panels.strips[row.strip].side == Side::Left {
                        -1.0
                    } else {
                        1.0
                    };
                target[row.panel] = parity * w;
            }
            let semi_span = continuous.panels.span_m;
            let listed: Vec<serde_json::Value> = best
                .segments
                .iter()
                .map(|g| {
                    // Mean movable chord over the segment's strips.
                    let chords: Vec<f64> = samples[g.first..g.end]
                        .iter()
                        .filter_map(|x| {
                            continuous
                                .panels
                                .strips
                                .iter()
                                .find(|s| s.side == Side::Right && s.eta == x.eta)
                        })
                        .map(|s| case.region.c_mov * s.chord)
                        .collect();
                    let chord_m = chords.iter().sum::<f64>() / chords.len().max(1) as f64;
                    serde_json::json!({
                        "eta": g.eta,
                        "y_m": [g.eta[0] * semi_span, g.eta[1] * semi_span],
                        "chord_fraction": case.region.c_mov,
                        "chord_m": chord_m,
                        "w": g.w,
                        "deflection_deg": (g.w / hinge_slope).to_degrees(),
                    })
                })
                .collect();
            segments.insert(name.to_string(), listed.into());
        }
        let mut movable = Movable::new(
            case.region,
            continuous.spline.clone(),
            continuous.panels.clone(),
            continuous.basis.clone(),
            case.nets.clone(),
        );
        movable.downwash = discrete;
        let (result, m_beta) = evaluate(&movable)?;
        let rbm = result.section_loads.first().map_or(0.0, |l| l.mx);
        rows.push(serde_json::json!({
            "k": k,
            "fit_squared_error": error,
            "alpha_deg": result.alpha_deg,
            "root_bending_moment_nm": rbm,
            "hinge_moment_total": m_beta,
            "p_deg_s": result.p_deg_s,
            "movables": segments,
        }));
    }
    let reference_rbm = reference.section_loads.first().map_or(0.0, |l| l.mx);
    if args.json {
        let value = serde_json::json!({
            "continuous": {"alpha_deg": reference.alpha_deg, "root_bending_moment_nm": reference_rbm, "hinge_moment_total": reference_m_beta, "p_deg_s": reference.p_deg_s},
            "discrete": rows,
        });
        writeln!(out, "{value}")?;
        return Ok(());
    }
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
        "{:>3} {:>14} {:>10} {:>16} {:>10} {:>16} {:>10}",
        "K", "fit error", "alpha", "root Mx [N m]", "dRBM %", "M_beta [N m]", "p [deg/s]"
    )?;
    writeln!(
        out,
        "{:>3} {:>14} {:>10.4} {:>16.1} {:>10} {:>16.1} {:>10.3}",
        "cont", "", reference.alpha_deg, reference_rbm, "", reference_m_beta, reference.p_deg_s
    )?;
    for row in &rows {
        let rbm = row["root_bending_moment_nm"].as_f64().unwrap_or(0.0);
        writeln!(
            out,
            "{:>3} {:>14.6e} {:>10.4} {:>16.1} {:>10.3} {:>16.1} {:>10.3}",
            row["k"],
            row["fit_squared_error"].as_f64().unwrap_or(0.0),
            row["alpha_deg"].as_f64().unwrap_or(0.0),
            rbm,
            100.0 * (rbm - reference_rbm) / reference_rbm,
            row["hinge_moment_total"].as_f64().unwrap_or(0.0),
            row["p_deg_s"].as_f64().unwrap_or(0.0)
        )?;
    }
    if let Some(last) = rows.last() {
        writeln!(out, "movables for K = {}:", last["k"])?;
        for (part, list) in last["movables"].as_object().into_iter().flatten() {
            for (n, m) in list.as_array().into_iter().flatten().enumerate() {
                writeln!(
                    out,
                    "  {part} {}: y {:.2} to {:.2} m, chord {:.3} m ({} c), w {:.4}, deflection {:.2} deg",
                    n + 1,
                    m["y_m"][0].as_f64().unwrap_or(0.0),
                    m["y_m"][1].as_f64().unwrap_or(0.0),
                    m["chord_m"].as_f64().unwrap_or(0.0),
                    m["chord_fraction"],
                    m["w"].as_f64().unwrap_or(0.0),
                    m["deflection_deg"].as_f64().unwrap_or(0.0)
                )?;
            }
        }
    }
    Ok(())
}

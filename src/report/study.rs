//! The figures of an optimisation study, of the paper's kinds: Fig. 9 (HQ downwash seen from
//! above, both wings), Fig. 10 (HQ span loads: the movable's part and the total), Fig. 11
//! (spanwise centres of pressure of the aileron part, the flap part and the whole movable
//! against q), Fig. 13 (MLA downwash and span loads against the clean pull-up), Fig. 14
//! (control effectiveness, Eq. 17) and the Pareto fronts. Each figure re-trims the optimum's
//! nets through the movable (the path of `downwash trim`), so a figure shows the trimmed state.

use super::plot::{Plot, Series, line_plot};
use super::{PanelPatch, downwash_map};
use crate::aero::Lattice;
use crate::geometry::Side;
use crate::movables::{ControlNets, Movable};
use crate::optimise::pareto::Method;
use crate::optimise::study::{PointOutcome, StudyResult};
use crate::trim::{ExtraOutputs, Manoeuvre, TrimResult, trim, trim_with};

/// A figure: its file name and SVG text.
pub type Figure = (String, String);

/// Lift per unit span [N/m] of every strip of `surface` on both wings, port first; `parity`
/// combines the antisymmetric part on the port wing (half model).
fn span_lift(
    lattice: &Lattice,
    surface: usize,
    q_pa: f64,
    symmetric: &[f64],
    antisymmetric: &[f64],
) -> Vec<[f64; 2]> {
    let mut points = Vec::new();
    for strip in lattice
        .strips
        .iter()
        .filter(|s| s.surface == surface && s.side == Side::Right)
    {
        let lift = |parity: f64| -> f64 {
            strip
                .panels
                .clone()
                .map(|i| {
                    let anti = antisymmetric.get(i).copied().unwrap_or(0.0);
                    q_pa * lattice.panels[i].area
                        * (symmetric[i] + parity * anti)
                        * lattice.panels[i].normal.z
                })
                .sum::<f64>()
                / strip.width
        };
        points.push([strip.y, lift(1.0)]);
        points.push([-strip.y, lift(-1.0)]);
    }
    points.sort_by(|a, b| a[0].total_cmp(&b[0]));
    points
}

/// The spanwise centre of pressure of a lift distribution's starboard half.
fn centre_of_pressure(points: &[[f64; 2]]) -> Option<f64> {
    let (moment, lift) = points
        .iter()
        .filter(|p| p[0] > 0.0)
        .fold((0.0, 0.0), |(m, l), p| (m + p[0] * p[1], l + p[1]));
    (lift.abs() > 1e-9 * points.iter().map(|p| p[1].abs()).sum::<f64>().max(1e-300))
        .then(|| moment / lift)
}

/// Downwash on both wings from above: starboard `symmetric + antisymmetric`, port the difference.
fn map(result: &StudyResult, movable: &Movable, title: &str) -> String {
    let lattice = result.setup.lattice();
    let surface = movable.panels.surface;
    let mirror = |c: [f64; 2]| [c[0], -c[1]];
    let mut outline = Vec::new();
    for p in lattice.panels.iter().filter(|p| p.surface == surface) {
        let corners = p.corners.map(|c| [c.x, c.y]);
        outline.push(corners);
        outline.push(corners.map(mirror));
    }
    let mut patches = Vec::new();
    for row in &movable.basis.rows {
        let corners = lattice.panels[row.panel].corners.map(|c| [c.x, c.y]);
        let (s, a) = (
            movable.downwash.symmetric[row.panel],
            movable.downwash.antisymmetric[row.panel],
        );
        patches.push(PanelPatch { corners, w: s + a });
        patches.push(PanelPatch {
            corners: corners.map(mirror),
            w: s - a,
        });
    }
    downwash_map(title, &outline, &patches)
}

struct Trimmed {
    movable: Movable,
    extra: ExtraOutputs,
    result: TrimResult,
}

fn retrim(
    result: &StudyResult,
    point: &PointOutcome,
    nets: ControlNets,
    manoeuvre: Manoeuvre,
) -> Option<Trimmed> {
    let model = &point.model;
    let movable = Movable::new(model.spline.clone(), model.panels.clone(), nets).ok()?;
    let setup_point = &result.flight_points[point.flight_point - 1];
    let extra = movable.outputs(&result.setup, setup_point);
    let trimmed = trim_with(&result.setup, setup_point, manoeuvre, Some(&extra)).ok()?;
    Some(Trimmed {
        movable,
        extra,
        result: trimmed,
    })
}

fn kpa(point: &PointOutcome) -> String {
    format!("{:.1} kPa", point.model.q_pa / 1000.0)
}

/// Every figure of the study.
pub fn figures(result: &StudyResult) -> Vec<Figure> {
    let lattice = result.setup.lattice();
    let mut figures = Vec::new();
    let mut span_hq = Vec::new();
    let mut span_mla = Vec::new();
    let (mut cp_aileron, mut cp_flap, mut cp_all) = (Vec::new(), Vec::new(), Vec::new());
    let mut effectiveness = Vec::new();
    let mut hq_points = Vec::new();
    for (k, point) in result.points.iter().enumerate() {
        let n = point.flight_point;
        let surface = point.model.panels.surface;
        let q = point.model.q_pa;
        if let Some(state) = &point.hq.state {
            hq_points.push(n.to_string());
            let nets = ControlNets {
                flap: Some(state.flap.clone()),
                aileron: Some(state.aileron.clone()),
            };
            if let Some(t) = retrim(result, point, nets, Manoeuvre::LevelFlight) {
                let title = format!(
                    "Fig. 9: HQ flaperon downwash, flight point {n}, q {}, p {:.1} deg/s",
                    kpa(point),
                    t.result.p_deg_s
                );
                figures.push((
                    format!("fig9_hq_downwash_fp{n}.svg"),
                    map(result, &t.movable, &title),
                ));
                let anti = t
                    .extra
                    .antisymmetric
                    .as_ref()
                    .map_or(&[][..], |a| &a.dcp[..]);
                let movable_part = span_lift(lattice, surface, q, &t.extra.symmetric.dcp, anti);
                let total = span_lift(
                    lattice,
                    surface,
                    q,
                    &t.result.dcp_symmetric,
                    &t.result.dcp_antisymmetric,
                );
                span_hq.push(Series {
                    label: format!("fp {n} downwash"),
                    points: movable_part,
                    dashed: false,
                    markers: false,
                    colour: k,
                });
                span_hq.push(Series {
                    label: format!("fp {n} total"),
                    points: total,
                    dashed: true,
                    markers: false,
                    colour: k,
                });
                let flap = span_lift(lattice, surface, q, &t.extra.symmetric.dcp, &[]);
                let zero = vec![0.0; t.extra.symmetric.dcp.len()];
                let aileron = span_lift(lattice, surface, q, &zero, anti);
                let both = span_lift(lattice, surface, q, &t.extra.symmetric.dcp, anti);
                // Without high-lift downwash the flap part's centre of pressure is noise.
                let uses_flap = state.flap.iter().any(|f| f.abs() > 1e-6);
                let parts = [
                    (&mut cp_aileron, aileron, true),
                    (&mut cp_flap, flap, uses_flap),
                    (&mut cp_all, both, true),
                ];
                for (series, lift, _) in parts.into_iter().filter(|p| p.2) {
                    if let Some(y) = centre_of_pressure(&lift) {
                        series.push([q / 1000.0, y]);
                    }
                }
            }
        }
        let Some(mla) = point.mla.first().and_then(|m| m.state.as_ref()) else {
            continue;
        };
        let nets = ControlNets {
            flap: Some(mla.net.clone()),
            aileron: None,
        };
        let setup_point = &result.flight_points[n - 1];
        if let (Some(t), Ok(clean)) = (
            retrim(result, point, nets, Manoeuvre::PullUp),
            trim(&result.setup, setup_point, Manoeuvre::PullUp),
        ) {
            let title = format!(
                "Fig. 13a: MLA downwash, flight point {n}, q {}, RBM -{:.1} %",
                kpa(point),
                100.0 * (1.0 - mla.rbm_ratio)
            );
            figures.push((
                format!("fig13_mla_downwash_fp{n}.svg"),
                map(result, &t.movable, &title),
            ));
            let starboard = |points: Vec<[f64; 2]>| {
                points
                    .into_iter()
                    .filter(|p| p[0] > 0.0)
                    .collect::<Vec<_>>()
            };
            span_mla.push(Series {
                label: format!("fp {n} clean"),
                points: starboard(span_lift(lattice, surface, q, &clean.dcp_symmetric, &[])),
                dashed: true,
                markers: false,
                colour: k,
            });
            span_mla.push(Series {
                label: format!("fp {n} MLA"),
                points: starboard(span_lift(lattice, surface, q, &t.result.dcp_symmetric, &[])),
                dashed: false,
                markers: false,
                colour: k,
            });
        }
        if let Ok(e) = result
            .setup
            .flexible
            .effectiveness(&setup_point.flight, point.model.spline.region.c_mov)
        {
            let points =
                e.y.iter()
                    .zip(&e.epsilon)
                    .map(|(y, eps)| [*y, *eps])
                    .collect();
            effectiveness.push(Series {
                label: format!("fp {n}, {}", kpa(point)),
                points,
                dashed: false,
                markers: false,
                colour: k,
            });
        }
    }
    let plots = [
        (
            "fig10_hq_span_loads.svg",
            "Fig. 10: HQ span loads, 15 deg/s roll at 1 g (solid: downwash part, dashed: total)",
            "y [m]",
            "lift per span [N/m]",
            span_hq,
        ),
        (
            "fig13_mla_span_loads.svg",
            "Fig. 13b: MLA span loads at 2.5 g (dashed: clean, solid: with MLA)",
            "y [m]",
            "lift per span [N/m]",
            span_mla,
        ),
        (
            "fig14_control_effectiveness.svg",
            "Fig. 14: control effectiveness (Eq. 17) of the aft chord fraction",
            "y [m]",
            "epsilon [-]",
            effectiveness,
        ),
    ];
    for (file, title, x_label, y_label, series) in plots {
        if !series.is_empty() {
            figures.push((
                file.to_string(),
                line_plot(&Plot {
                    title: title.to_string(),
                    x_label: x_label.to_string(),
                    y_label: y_label.to_string(),
                    series,
                }),
            ));
        }
    }
    let cp = [
        ("aileron part", cp_aileron, 0),
        ("flap part", cp_flap, 1),
        ("all movables", cp_all, 2),
    ]
    .into_iter()
    .filter(|(_, p, _)| !p.is_empty())
    .map(|(label, mut points, colour)| {
        points.sort_by(|a, b| a[0].total_cmp(&b[0]));
        Series {
            label: label.to_string(),
            points,
            dashed: false,
            markers: true,
            colour,
        }
    })
    .collect::<Vec<_>>();
    if !cp.is_empty() {
        figures.push((
            "fig11_centres_of_pressure.svg".to_string(),
            line_plot(&Plot {
                title: format!(
                    "Fig. 11: centre of pressure of the HQ downwash loads (starboard), flight points {}",
                    hq_points.join(", ")
                ),
                x_label: "q [kPa]".to_string(),
                y_label: "y_cp [m]".to_string(),
                series: cp,
            }),
        ));
    }
    let fronts: Vec<Series> = result
        .points
        .iter()
        .enumerate()
        .filter_map(|(k, p)| {
            let points: Vec<[f64; 2]> = p
                .front
                .points
                .iter()
                .filter(|f| f.method == Method::Exact)
                .map(|f| [100.0 * (1.0 - f.state.rbm_ratio), f.hinge_all_nm])
                .collect();
            (!points.is_empty()).then(|| Series {
                label: format!("fp {}, {}", p.flight_point, kpa(p)),
                points,
                dashed: false,
                markers: true,
                colour: k,
            })
        })
        .collect();
    if !fronts.is_empty() {
        figures.push((
            "pareto_fronts.svg".to_string(),
            line_plot(&Plot {
                title: "Exact Pareto fronts: RBM reduction against total hinge moment".to_string(),
                x_label: "RBM reduction [%]".to_string(),
                y_label: "M_beta,all [N m]".to_string(),
                series: fronts,
            }),
        ));
    }
    figures
}

//! The figures of an optimisation study, of the paper's kinds: Fig. 9 (HQ downwash seen from
//! above, both wings), Fig. 10 (HQ span loads: the movable's part and the total), Fig. 11
//! (spanwise centres of pressure of the aileron part, the flap part and the whole movable
//! against q), Fig. 13 (MLA downwash and span loads against the clean pull-up), Fig. 14
//! (control effectiveness, Eq. 17) and the Pareto fronts. Each figure re-trims the optimum's
//! nets through the movable (the path of `downwash trim`), so a figure shows the trimmed state.

use super::finite::NonFinite;
use super::plot::{Plot, Series, line_plot};
use super::{PanelPatch, downwash_map};
use crate::aero::Lattice;
use crate::geometry::Side;
use crate::movables::{ControlNets, Movable};
use crate::optimise::outcome::HqState;
use crate::optimise::pareto::Method;
use crate::optimise::study::{PointOutcome, StudyResult};
use crate::trim::{ExtraOutputs, Manoeuvre, TrimResult, trim, trim_with};

/// A figure: its file name and SVG text.
pub type Figure = (String, String);

/// A figure as drawn: its file name and its SVG text, or the non-finite number that stopped it.
type Drawn = (String, Result<String, NonFinite>);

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
fn map(result: &StudyResult, movable: &Movable, title: &str) -> Result<String, NonFinite> {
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

impl Trimmed {
    /// The pressures of the movable's own downwash: its symmetric (flap) and antisymmetric
    /// (aileron) parts, the latter empty in a symmetric case.
    fn own_parts(&self) -> (&[f64], &[f64]) {
        let aileron = self
            .extra
            .antisymmetric
            .as_ref()
            .map_or(&[][..], |a| &a.dcp[..]);
        (&self.extra.symmetric.dcp, aileron)
    }
}

/// The span lift of pressures `(symmetric, antisymmetric)` on the region's surface at a flight
/// point.
fn lift_at<'a>(
    result: &'a StudyResult,
    point: &'a PointOutcome,
) -> impl Fn(&[f64], &[f64]) -> Vec<[f64; 2]> + 'a {
    let lattice = result.setup.lattice();
    let (surface, q) = (point.model.panels.surface, point.model.q_pa);
    move |symmetric, antisymmetric| span_lift(lattice, surface, q, symmetric, antisymmetric)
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

impl Series {
    fn line(label: String, points: Vec<[f64; 2]>, dashed: bool, colour: usize) -> Self {
        Self {
            label,
            points,
            dashed,
            markers: false,
            colour,
        }
    }
}

fn plot(
    file: &str,
    title: String,
    x_label: &str,
    y_label: &str,
    series: Vec<Series>,
) -> Option<Drawn> {
    (!series.is_empty()).then(|| {
        let plot = Plot {
            title,
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            series,
        };
        (file.to_string(), line_plot(&plot))
    })
}

/// What the figures collect from the flight points, one after the other.
#[derive(Default)]
struct Collector {
    figures: Vec<Drawn>,
    span_hq: Vec<Series>,
    span_mla: Vec<Series>,
    /// Centres of pressure against q: aileron part, flap part, whole movable.
    centres: [Vec<[f64; 2]>; 3],
    effectiveness: Vec<Series>,
    /// The flight points drawn in the HQ span loads, the MLA span loads and the effectiveness.
    hq_points: Vec<usize>,
    mla_points: Vec<usize>,
    effectiveness_points: Vec<usize>,
}

/// `flight point 8`, `flight points 2-9` or `flight points 3, 6, 8`: the points a figure draws,
/// for its title.
fn flight_points(points: &[usize]) -> String {
    let mut sorted = points.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    let mut runs: Vec<String> = Vec::new();
    let mut k = 0;
    while k < sorted.len() {
        let mut end = k;
        while end + 1 < sorted.len() && sorted[end + 1] == sorted[end] + 1 {
            end += 1;
        }
        runs.push(match end - k {
            0 => sorted[k].to_string(),
            1 => format!("{}, {}", sorted[k], sorted[end]),
            _ => format!("{}-{}", sorted[k], sorted[end]),
        });
        k = end + 1;
    }
    match sorted.len() {
        1 => format!("flight point {}", runs[0]),
        _ => format!("flight points {}", runs.join(", ")),
    }
}

impl Collector {
    fn hq(&mut self, result: &StudyResult, k: usize, point: &PointOutcome) {
        let Some(state) = &point.hq.state else { return };
        let n = point.flight_point;
        self.hq_points.push(n);
        let nets = ControlNets {
            flap: Some(state.flap.clone()),
            aileron: Some(state.aileron.clone()),
        };
        let Some(t) = retrim(result, point, nets, Manoeuvre::LevelFlight) else {
            return;
        };
        let title = format!(
            "Fig. 9: HQ flaperon downwash w [rad], flight point {n}, q {}, p {:.1} deg/s",
            kpa(point),
            t.result.p_deg_s
        );
        self.figures.push((
            format!("fig9_hq_downwash_fp{n}.svg"),
            map(result, &t.movable, &title),
        ));
        let lift = lift_at(result, point);
        let (flap_part, aileron_part) = t.own_parts();
        self.span_hq.push(Series::line(
            format!("fp {n} downwash"),
            lift(flap_part, aileron_part),
            false,
            k,
        ));
        let total = lift(&t.result.dcp_symmetric, &t.result.dcp_antisymmetric);
        self.span_hq
            .push(Series::line(format!("fp {n} total"), total, true, k));
        for (series, y) in self
            .centres
            .iter_mut()
            .zip(hq_centres(result, point, &t, state))
        {
            if let Some(y) = y {
                series.push([point.model.q_pa / 1000.0, y]);
            }
        }
    }

    fn mla(&mut self, result: &StudyResult, k: usize, point: &PointOutcome) {
        let Some(mla) = point.mla.first().and_then(|m| m.state.as_ref()) else {
            return;
        };
        let n = point.flight_point;
        let nets = ControlNets {
            flap: Some(mla.net.clone()),
            aileron: None,
        };
        let setup_point = &result.flight_points[n - 1];
        let (lattice, surface, q) = (
            result.setup.lattice(),
            point.model.panels.surface,
            point.model.q_pa,
        );
        if let (Some(t), Ok(clean)) = (
            retrim(result, point, nets, Manoeuvre::PullUp),
            trim(&result.setup, setup_point, Manoeuvre::PullUp),
        ) {
            let title = format!(
                "Fig. 13a: MLA downwash w [rad], flight point {n}, q {}, RBM -{:.1} %",
                kpa(point),
                100.0 * (1.0 - mla.rbm_ratio)
            );
            self.figures.push((
                format!("fig13_mla_downwash_fp{n}.svg"),
                map(result, &t.movable, &title),
            ));
            let starboard = |dcp: &[f64]| {
                let points = span_lift(lattice, surface, q, dcp, &[]);
                points
                    .into_iter()
                    .filter(|p| p[0] > 0.0)
                    .collect::<Vec<_>>()
            };
            self.mla_points.push(n);
            self.span_mla.push(Series::line(
                format!("fp {n} clean"),
                starboard(&clean.dcp_symmetric),
                true,
                k,
            ));
            self.span_mla.push(Series::line(
                format!("fp {n} MLA"),
                starboard(&t.result.dcp_symmetric),
                false,
                k,
            ));
        }
        let c_mov = point.model.spline.region.c_mov;
        if let Ok(e) = result
            .setup
            .flexible
            .effectiveness(&setup_point.flight, c_mov)
        {
            let points =
                e.y.iter()
                    .zip(&e.epsilon)
                    .map(|(y, eps)| [*y, *eps])
                    .collect();
            self.effectiveness_points.push(n);
            self.effectiveness.push(Series::line(
                format!("fp {n}, {}", kpa(point)),
                points,
                false,
                k,
            ));
        }
    }

    fn finish(self, result: &StudyResult) -> Vec<Drawn> {
        let mut figures = self.figures;
        let labels = ["aileron part", "flap part", "all movables"];
        let centres: Vec<Series> = self
            .centres
            .into_iter()
            .zip(labels)
            .enumerate()
            .filter(|(_, (p, _))| !p.is_empty())
            .map(|(colour, (mut points, label))| {
                points.sort_by(|a, b| a[0].total_cmp(&b[0]));
                Series {
                    markers: true,
                    ..Series::line(label.to_string(), points, false, colour)
                }
            })
            .collect();
        let lift = "lift per span [N/m]";
        let (front_series, front_points) = fronts(result);
        figures.extend(
            [
                plot(
                    "fig10_hq_span_loads.svg",
                    format!(
                        "Fig. 10: HQ span loads [N/m], 15 deg/s roll at 1 g, {} (solid: downwash part, dashed: total)",
                        flight_points(&self.hq_points)
                    ),
                    "y [m]",
                    lift,
                    self.span_hq,
                ),
                plot(
                    "fig11_centres_of_pressure.svg",
                    format!(
                        "Fig. 11: centre of pressure y_cp [m] of the HQ downwash loads (starboard) against q [kPa], {}",
                        flight_points(&self.hq_points)
                    ),
                    "q [kPa]",
                    "y_cp [m]",
                    centres,
                ),
                plot(
                    "fig13_mla_span_loads.svg",
                    format!(
                        "Fig. 13b: MLA span loads [N/m] at 2.5 g, {} (dashed: clean, solid: with MLA)",
                        flight_points(&self.mla_points)
                    ),
                    "y [m]",
                    lift,
                    self.span_mla,
                ),
                plot(
                    "fig14_control_effectiveness.svg",
                    format!(
                        "Fig. 14: control effectiveness epsilon [-] (Eq. 17) of the aft chord fraction, {}",
                        flight_points(&self.effectiveness_points)
                    ),
                    "y [m]",
                    "epsilon [-]",
                    self.effectiveness,
                ),
                plot(
                    "pareto_fronts.svg",
                    format!(
                        "Exact Pareto fronts: RBM reduction [%] against total hinge moment [N m], {}",
                        flight_points(&front_points)
                    ),
                    "RBM reduction [%]",
                    "M_beta,all [N m]",
                    front_series,
                ),
            ]
            .into_iter()
            .flatten(),
        );
        figures
    }
}

/// The exact front of every flight point that has one, and those flight points.
fn fronts(result: &StudyResult) -> (Vec<Series>, Vec<usize>) {
    result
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
            (!points.is_empty()).then(|| {
                let series = Series {
                    markers: true,
                    ..Series::line(
                        format!("fp {}, {}", p.flight_point, kpa(p)),
                        points,
                        false,
                        k,
                    )
                };
                (series, p.flight_point)
            })
        })
        .unzip()
}

/// The spanwise centres of pressure [m] of the HQ downwash loads on the starboard wing: the
/// aileron part, the flap part (`None` without high-lift downwash, where it is noise) and the
/// whole movable (paper Fig. 11).
fn hq_centres(
    result: &StudyResult,
    point: &PointOutcome,
    t: &Trimmed,
    state: &HqState,
) -> [Option<f64>; 3] {
    let lift = lift_at(result, point);
    let (flap_part, aileron_part) = t.own_parts();
    let zero = vec![0.0; flap_part.len()];
    let uses_flap = state.flap.iter().any(|f| f.abs() > 1e-6);
    [
        centre_of_pressure(&lift(&zero, aileron_part)),
        centre_of_pressure(&lift(flap_part, &[])).filter(|_| uses_flap),
        centre_of_pressure(&lift(flap_part, aileron_part)),
    ]
}

/// One flight point of Fig. 11.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CentreRow {
    pub flight_point: usize,
    pub q_pa: f64,
    pub aileron_y_m: Option<f64>,
    pub flap_y_m: Option<f64>,
    pub all_y_m: Option<f64>,
}

/// Fig. 11's data: the centres of pressure of every flight point with an HQ optimum, its net
/// re-trimmed by the full flexible trim.
pub fn centres_of_pressure(result: &StudyResult) -> Vec<CentreRow> {
    let mut rows = Vec::new();
    for point in &result.points {
        let Some(state) = &point.hq.state else {
            continue;
        };
        let nets = ControlNets {
            flap: Some(state.flap.clone()),
            aileron: Some(state.aileron.clone()),
        };
        let Some(t) = retrim(result, point, nets, Manoeuvre::LevelFlight) else {
            continue;
        };
        let [aileron_y_m, flap_y_m, all_y_m] = hq_centres(result, point, &t, state);
        rows.push(CentreRow {
            flight_point: point.flight_point,
            q_pa: point.model.q_pa,
            aileron_y_m,
            flap_y_m,
            all_y_m,
        });
    }
    rows
}

/// Every figure of the study, or the first non-finite number in one, named by its file.
pub fn figures(result: &StudyResult) -> Result<Vec<Figure>, NonFinite> {
    let mut collector = Collector::default();
    for (k, point) in result.points.iter().enumerate() {
        collector.hq(result, k, point);
        collector.mla(result, k, point);
    }
    collector
        .finish(result)
        .into_iter()
        .map(|(name, svg)| match svg {
            Ok(svg) => Ok((name, svg)),
            Err(found) => Err(found.within(&name)),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::flight_points;

    #[test]
    fn a_title_names_its_flight_points_compactly() {
        assert_eq!(flight_points(&[8]), "flight point 8");
        assert_eq!(
            flight_points(&[9, 2, 3, 4, 5, 6, 7, 8]),
            "flight points 2-9"
        );
        assert_eq!(flight_points(&[3, 6, 8]), "flight points 3, 6, 8");
        assert_eq!(flight_points(&[1, 2, 4, 5, 6]), "flight points 1, 2, 4-6");
    }
}

//! GLA at one flight point of a study (issue 21): the gust response with the region's stations
//! as controls, the bound of every gust of the `[gla]` table ([`super::gla`]) within the
//! budgets HQ leaves (Eq. 16), and the load-factor law tuned against the same gusts
//! ([`crate::gust::controller`]).
//!
//! The flight point's gust response is factored once ([`GlaFlightPoint`]: the coordinates and
//! the DLM tables, [`crate::gust::FlightPointTables`]), whatever the region; a region's stations
//! then add one control column each ([`GlaFlightPoint::bounds`]: 0.5 s against the tables' 8.6 s on the
//! reference aircraft, `downwash bench gla`), and its gusts are solved in parallel. `downwash sweep` reuses one
//! [`GlaFlightPoint`] for every region of its exact stage. The controller's
//! peaks are taken over the same samples as the bound's, so that the gap between them, in
//! percentage points of RBM reduction, compares like with like.

use super::OptimiseError;
use super::affine::AffineModel;
use super::gla::{self, GlaOutcome, GlaPoint, Gust, Stations};
use super::gla_causal::{self, CausalOutcome, CausalProblem, Design, Plant, Realised};
use super::gla_flutter::{LawFlutter, law_flutter};
use super::lp::{LpSolver, Solution};
use super::problem::{Chordwise, Weights};
use super::spec::GlaSpec;
use crate::gust::FlightPointTables;
use crate::gust::controller::{Law, Tuning};
use crate::gust::cs25::DiscreteGust;
use crate::gust::gaf::DEFAULT_REDUCED_FREQUENCIES;
use crate::gust::modal::Freedom;
use crate::gust::response::SECTIONS;
use crate::gust::response::TransferFunctions;
use crate::gust::sensors::Sensor;
use crate::movables::SurfacePanels;
use crate::movables::hinge::{HingeLoad, panels_aft_of};
use crate::trim::{EnvelopeStation, FlightPointSetup, Manoeuvre, TrimSetup, trim};
use faer::c64;
use rayon::prelude::*;

/// One gust of a flight point: the bound and the tuned law's response.
#[derive(Debug, Clone)]
pub struct GlaCase {
    pub bound: GlaOutcome,
    /// The tuned law's peak RBM in this gust (1 g plus its increment of largest magnitude)
    /// [N m], when a law was admissible.
    pub controller_peak_nm: Option<f64>,
    /// `RBM(t)` on the bound's samples: clean, bound, controller (1 g included) [N m].
    pub traces: Traces,
}

/// Root bending moment histories for the figures, from the gust's arrival until it has left
/// the aircraft and settled.
#[derive(Debug, Clone, Default)]
pub struct Traces {
    pub dt_s: f64,
    pub clean: Vec<f64>,
    pub bound: Vec<f64>,
    pub controller: Vec<f64>,
}

/// GLA at one flight point.
#[derive(Debug, Clone)]
pub struct GlaPointOutcome {
    pub stations: Stations,
    /// The starboard strips' hinge channels (the order of each bound's strip peaks).
    pub hinges: Vec<gla::HingeChannel>,
    pub hinge_load: HingeLoad,
    /// Per station, the C_defl interval (the HQ budgets).
    pub budgets: Vec<[f64; 2]>,
    pub cases: Vec<GlaCase>,
    pub law: Option<Law>,
    /// Per station, the law's spanwise share ([`crate::gust::controller`]).
    pub law_shape: Vec<f64>,
    /// The law's stability in the p-k sweep at the flight point ([`super::gla_flutter`]), when
    /// there is a law and the study asked for it (`downwash gla` does; the sweep's exact stage
    /// does not); an error's text where the sweep failed.
    pub law_flutter: Option<Result<LawFlutter, String>>,
    /// The best causal controller from the spec's sensors, when it names any.
    pub causal: Option<CausalResult>,
    /// Seconds to factor the gust response (its tables, then the region's controls), to solve
    /// every bound, to tune the law.
    pub factor_s: f64,
    pub controls_s: f64,
    pub bounds_s: f64,
    pub tuning_s: f64,
}

/// One answer's design-gust loads over the gusts of a flight point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Worst {
    /// The largest `|peak RBM|` (1 g included) [N m].
    pub peak_nm: f64,
    /// The largest `|peak RBM - RBM_1g|` [N m].
    pub increment_nm: f64,
}

/// The design gust of every answer at a flight point ([`GlaPointOutcome::worst_gusts`]):
/// clean, the preview ceiling, the tuned law and the causal controller, each `None` unless it
/// has a peak in every gust.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorstGusts {
    pub rbm_one_g_nm: f64,
    pub clean: Worst,
    pub preview: Option<Worst>,
    pub law: Option<Worst>,
    pub causal: Option<Worst>,
}

impl WorstGusts {
    /// The reduction of the largest increment, `100 (1 - max |dRBM| / max |dRBM_clean|)` [%].
    pub fn reduction_pct(&self, answer: Option<Worst>) -> Option<f64> {
        let clean = self.clean.increment_nm;
        answer
            .filter(|_| clean > 0.0)
            .map(|a| 100.0 * (1.0 - a.increment_nm / clean))
    }
}

impl GlaPointOutcome {
    /// Every answer's design gust over the flight point's gusts (a preview peak counts only
    /// where its program is optimal).
    pub fn worst_gusts(&self) -> WorstGusts {
        let rbm_one_g_nm = self.cases.first().map_or(0.0, |c| c.bound.rbm_one_g_nm);
        let worst = |peaks: &mut dyn Iterator<Item = Option<f64>>| -> Option<Worst> {
            let mut out = Worst {
                peak_nm: 0.0,
                increment_nm: 0.0,
            };
            let mut any = false;
            for peak in peaks {
                let peak = peak?;
                out.peak_nm = out.peak_nm.max(peak.abs());
                out.increment_nm = out.increment_nm.max((peak - rbm_one_g_nm).abs());
                any = true;
            }
            any.then_some(out)
        };
        let clean = worst(&mut self.cases.iter().map(|c| Some(c.bound.rbm_clean_peak_nm)));
        WorstGusts {
            rbm_one_g_nm,
            clean: clean.unwrap_or(Worst {
                peak_nm: 0.0,
                increment_nm: 0.0,
            }),
            preview: worst(&mut self.cases.iter().map(|c| {
                let b = &c.bound;
                b.solution
                    .is_optimal()
                    .then(|| b.rbm_bound_peak_nm.unwrap_or(b.rbm_clean_peak_nm))
            })),
            law: worst(&mut self.cases.iter().map(|c| c.controller_peak_nm)),
            causal: self
                .causal
                .as_ref()
                .and_then(|c| worst(&mut c.outcome.rbm_causal_peak_nm.iter().copied())),
        }
    }
}

/// The best causal controller at a flight point ([`super::gla_causal`]) and its checks.
#[derive(Debug, Clone)]
pub struct CausalResult {
    pub sensors: Vec<Sensor>,
    pub design: Design,
    pub outcome: CausalOutcome,
    /// Per gust (the order of [`GlaPointOutcome::cases`]): the peak RBM of the realised
    /// controller closed around the open-loop transfer functions ([`Realised`]) [N m].
    pub resimulated_peak_nm: Vec<Option<f64>>,
    /// The loop's disk margin ([`Realised::disk_margin`]).
    pub disk_margin: Option<f64>,
    /// The realised controller's frequency response: per bin, `[Hz]` and `K[control][sensor]`.
    pub frequency_hz: Vec<f64>,
    pub controller: Vec<Vec<Vec<c64>>>,
}

/// Everything GLA needs at a flight point besides the spec.
pub struct GlaInputs<'a> {
    pub setup: &'a TrimSetup,
    pub point: &'a FlightPointSetup,
    pub region: GlaRegion<'a>,
}

/// A region at a flight point, as GLA takes it: its affine model, the HQ budgets of its
/// control points (Eq. 16), the envelope's stations and the flight point's one hinge scale.
#[derive(Clone, Copy)]
pub struct GlaRegion<'a> {
    pub model: &'a AffineModel,
    pub chordwise: Chordwise,
    pub budgets: &'a [[f64; 2]],
    pub envelope: &'a [EnvelopeStation],
    pub hinge_scale_nm: f64,
}

/// The stations nearest `etas`, by index into `envelope`.
fn nearest(envelope: &[EnvelopeStation], etas: &[f64]) -> Vec<usize> {
    let mut out: Vec<usize> = etas
        .iter()
        .map(|&eta| {
            (0..envelope.len())
                .min_by(|&a, &b| {
                    (envelope[a].eta - eta)
                        .abs()
                        .total_cmp(&(envelope[b].eta - eta).abs())
                })
                .unwrap_or(0)
        })
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// What GLA needs at a flight point whatever the region: the gust response's coordinates and
/// DLM tables (factored once: a sweep reuses them for every region), the 1 g section loads,
/// the monitored stations and the gusts of the `[gla]` table.
pub struct GlaFlightPoint<'a> {
    tables: FlightPointTables<'a>,
    /// `[Fz, Mx, My]` of every envelope station at 1 g.
    sections: Vec<f64>,
    /// The 1 g trim's `dcp` on every panel (for the hinge moments under `total`).
    one_g_dcp: Vec<f64>,
    hinge_load: HingeLoad,
    monitored: Vec<usize>,
    pub gusts: Vec<Gust>,
    /// Seconds to factor the tables.
    pub tables_s: f64,
    /// The flight point's index.
    index: usize,
}

/// One region's bounds at a flight point: its stations, their budgets, the transfer functions
/// with its controls and one outcome per gust.
pub struct RegionBounds {
    pub stations: Stations,
    /// The region's plant for the causal controller (outputs: the RBM, then the monitors),
    /// when the spec names sensors.
    pub plant: Option<Plant>,
    pub monitors: Vec<gla::Monitor>,
    /// The strips' hinge moments as channels of `transfer`.
    pub hinges: Vec<gla::HingeChannel>,
    pub budgets: Vec<[f64; 2]>,
    pub transfer: TransferFunctions,
    pub outcomes: Vec<GlaOutcome>,
    /// Seconds to build the controls' transfer functions and to solve every gust.
    pub transfer_s: f64,
    pub bounds_s: f64,
}

impl<'a> GlaFlightPoint<'a> {
    /// The flight point's tables, with the `dcp` of the panels a movable of chord fraction up
    /// to `c_mov_max` on `panels` can cover, for hinge moments counting `hinge_load`.
    pub fn new(
        setup: &'a TrimSetup,
        point: &FlightPointSetup,
        envelope: &[EnvelopeStation],
        spec: &GlaSpec,
        (panels, c_mov_max, hinge_load): (&SurfacePanels, f64, HingeLoad),
    ) -> Result<Self, OptimiseError> {
        let n = point.index + 1;
        let clock = std::time::Instant::now();
        let tables = FlightPointTables::with_hinge_panels(
            &setup.flexible,
            &setup.mass,
            setup.aircraft.reference.chord,
            &point.flight,
            Freedom::Flexible,
            &DEFAULT_REDUCED_FREQUENCIES,
            &panels_aft_of(panels, c_mov_max),
        )
        .map_err(|e| OptimiseError::GustResponse(n, e))?;
        let tables_s = clock.elapsed().as_secs_f64();
        let one_g = trim(setup, point, Manoeuvre::LevelFlight)
            .map_err(|e| OptimiseError::FlightPoint(n, e))?;
        let sections: Vec<f64> = one_g
            .section_loads
            .iter()
            .take(envelope.len())
            .flat_map(|l| [l.fz, l.mx, l.my])
            .collect();
        let mut gusts = Vec::new();
        for &h in &spec.gradients_m {
            let design = DiscreteGust::at(&setup.aircraft, &point.flight, h, 1.0)
                .map_err(|e| OptimiseError::Gust(n, e))?;
            for sign in spec.signs() {
                gusts.push(Gust {
                    gradient_m: h,
                    amplitude_m_s: sign * design.design_tas_m_s,
                });
            }
        }
        Ok(Self {
            tables,
            sections,
            one_g_dcp: one_g.dcp_symmetric,
            hinge_load,
            // C_loads at every station of the envelope unless the spec names some: a
            // schedule that unloads the root may load the span outboard, and a channel costs
            // its columns only once it binds (`gla::responses::Responses`).
            monitored: match &spec.load_stations {
                Some(etas) => nearest(envelope, etas),
                None => (0..envelope.len()).collect(),
            },
            gusts,
            tables_s,
            index: point.index,
        })
    }

    /// The 1 g root bending moment [N m].
    pub fn rbm_one_g_nm(&self) -> f64 {
        self.sections[1]
    }

    /// The preview ceiling of every gust for `region` within its control points' HQ budgets
    /// (Eq. 16); `record` sees every program solved last.
    pub fn bounds(
        &self,
        region: &GlaRegion,
        spec: &GlaSpec,
        record: &(dyn Fn(&str, &LpSolver, &Solution) + Sync),
    ) -> Result<RegionBounds, OptimiseError> {
        let GlaRegion {
            model,
            chordwise,
            budgets,
            envelope,
            hinge_scale_nm,
        } = *region;
        let clock = std::time::Instant::now();
        let stations = Stations::new(model, chordwise);
        let controls = stations.controls(model, self.tables.n_panels());
        let sensors = spec
            .sensors
            .iter()
            .map(|s| s.parse::<Sensor>())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| OptimiseError::Sensor(self.index + 1, e))?;
        let hinge_rows: Vec<Vec<(usize, f64)>> =
            model.strips.iter().map(|s| s.weights.clone()).collect();
        let mut transfer = self
            .tables
            .transfer_with_sensors(&controls, &sensors, &hinge_rows)
            .map_err(|e| OptimiseError::Sensor(self.index + 1, e))?;
        let hinges: Vec<gla::HingeChannel> = model
            .strips
            .iter()
            .enumerate()
            .map(|(j, strip)| gla::HingeChannel {
                channel: transfer.hinge_channel(j),
                y_m: strip.y,
                one_g: match self.hinge_load {
                    HingeLoad::Total => strip
                        .weights
                        .iter()
                        .map(|&(panel, w)| w * self.one_g_dcp[panel])
                        .sum(),
                    HingeLoad::Control => 0.0,
                },
            })
            .collect();
        if self.hinge_load == HingeLoad::Control {
            // The control's own load: the gust's and the motion's pressures do not count, in
            // the preview program, the causal plant and the reported peaks alike.
            let channels: Vec<usize> = hinges.iter().map(|h| h.channel).collect();
            transfer.without_gust_part(&channels);
        }
        let monitors = gla::monitors(&self.monitored, envelope, &self.sections);
        let plant = (!sensors.is_empty()).then(|| {
            let channels: Vec<usize> = std::iter::once(RBM_CHANNEL)
                .chain(monitors.iter().map(|m| m.channel))
                .chain(hinges.iter().map(|h| h.channel))
                .collect();
            let shortest = spec
                .gradients_m
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            Plant::of_transfer(&transfer, &channels, shortest)
        });
        let transfer_s = clock.elapsed().as_secs_f64();
        let budgets = stations.budgets(budgets);
        let glapoint = GlaPoint {
            transfer: &transfer,
            hinges: hinges.clone(),
            budgets: budgets.clone(),
            rbm_channel: RBM_CHANNEL,
            rbm_one_g: self.rbm_one_g_nm(),
            monitors: monitors.clone(),
            hinge_scale_nm,
            rate_per_s: spec.downwash_rate_per_s,
            knot_spacing_s: spec.knot_spacing_s,
            knots_per_gust: spec.knots_per_gust,
            settle_s: spec.settle_s,
            max_rounds: spec.max_rounds,
            weights: Weights {
                hinge: spec.weights[0],
                rbm: spec.weights[1],
            },
            stations: stations.clone(),
        };
        let clock = std::time::Instant::now();
        let outcomes: Vec<GlaOutcome> = if spec.worst() {
            gla::solve_worst(&glapoint, &self.gusts, |solver, solution| {
                record("GLA worst", solver, solution)
            })
            .map_err(OptimiseError::Solver)?
        } else {
            self.gusts
                .par_iter()
                .map(|&gust| {
                    let label = gust.label();
                    gla::solve(&glapoint, gust, |solver, solution| {
                        record(&label, solver, solution)
                    })
                    .map_err(OptimiseError::Solver)
                })
                .collect::<Result<_, _>>()?
        };
        let bounds_s = clock.elapsed().as_secs_f64();
        Ok(RegionBounds {
            hinges,
            stations,
            plant,
            monitors,
            budgets,
            transfer,
            outcomes,
            transfer_s,
            bounds_s,
        })
    }
}

/// The root bending moment's channel (the first station's `Mx`).
const RBM_CHANNEL: usize = SECTIONS + 1;

/// GLA at one flight point, with the tuned law's stability ([`super::gla_flutter`]); `record`
/// sees every program solved last (one per gust).
pub fn run_point(
    inputs: &GlaInputs,
    spec: &GlaSpec,
    record: &(dyn Fn(&str, &LpSolver, &Solution) + Sync),
) -> Result<GlaPointOutcome, OptimiseError> {
    let model = inputs.region.model;
    let at = GlaFlightPoint::new(
        inputs.setup,
        inputs.point,
        inputs.region.envelope,
        spec,
        (&model.panels, model.spline.region.c_mov, model.hinge_load()),
    )?;
    let mut outcome = at.study(&inputs.region, spec, record)?;
    if let Some(law) = outcome.law {
        outcome.law_flutter = Some(
            law_flutter(
                inputs.setup,
                inputs.point,
                model,
                &outcome.stations,
                (law, &outcome.law_shape),
            )
            .map_err(|e| e.to_string()),
        );
    }
    Ok(outcome)
}

impl GlaFlightPoint<'_> {
    /// The three answers for `region` at this flight point, in every gust of the `[gla]`
    /// table: the preview ceiling, the best causal controller from the spec's sensors (when it
    /// names any) and the tuned load-factor law. `downwash gla` and the sweep's exact stage
    /// both come here, so their numbers are one computation's.
    pub fn study(
        &self,
        region: &GlaRegion,
        spec: &GlaSpec,
        record: &(dyn Fn(&str, &LpSolver, &Solution) + Sync),
    ) -> Result<GlaPointOutcome, OptimiseError> {
        let model = region.model;
        let RegionBounds {
            stations,
            plant,
            monitors,
            hinges,
            budgets,
            transfer,
            outcomes: bounds,
            transfer_s,
            bounds_s,
        } = self.bounds(region, spec, record)?;
        let factor_s = self.tables_s + transfer_s;
        let causal = match &plant {
            Some(plant) => Some(causal_at(
                plant,
                self,
                CausalParts {
                    monitors,
                    budgets: budgets.clone(),
                    hinges: hinges.clone(),
                    hinge_scale_nm: region.hinge_scale_nm,
                },
                spec,
                record,
            )?),
            None => None,
        };
        let rbm_channel = RBM_CHANNEL;
        let rbm_one_g = self.rbm_one_g_nm();
        let list = self.gusts.clone();
        let clock = std::time::Instant::now();
        // The law's spanwise shape: each station's steady RBM per unit downwash, largest 1
        // (crate::gust::controller).
        let effect: Vec<f64> = (0..stations.count)
            .map(|g| {
                (0..model.n_ctrl())
                    .filter(|&c| stations.of_point[c] == g)
                    .map(|c| model.symmetric[(model.rbm_row(), 2 + c)])
                    .sum()
            })
            .collect();
        // A linear law moves a station both ways (up and down gusts); one whose budget is
        // one-sided (HQ uses all of the other side) stays at rest.
        let effect: Vec<f64> = effect
            .iter()
            .zip(&budgets)
            .map(|(e, [lo, hi])| if *lo < -1e-6 && *hi > 1e-6 { *e } else { 0.0 })
            .collect();
        let largest = effect.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let tuning = Tuning {
            transfer: &transfer,
            shape: effect
                .iter()
                .map(|v| if largest > 0.0 { v / largest } else { 0.0 })
                .collect(),
            budgets: budgets.clone(),
            rate_per_s: spec.downwash_rate_per_s,
            rbm_channel,
            rbm_one_g,
            gusts: list
                .iter()
                .map(|g| (g.gradient_m, g.amplitude_m_s))
                .collect(),
        };
        let law = tuning.tune().map(|(law, _)| law);
        let law_shape = tuning.shape.clone();
        let cases = bounds
            .into_iter()
            .map(|bound| {
                let gust = bound.gust;
                let controlled =
                    law.map(|l| tuning.respond(l, gust.gradient_m, gust.amplitude_m_s));
                let written = ((transfer.extent_m + 2.0 * gust.gradient_m) / transfer.speed_m_s
                    + spec.settle_s
                    + 2.0)
                    / bound.dt_s;
                let written = written.ceil() as usize;
                let keep = |v: &[f64]| -> Vec<f64> {
                    v.iter().take(written).map(|x| x + rbm_one_g).collect()
                };
                let traces = Traces {
                    dt_s: bound.dt_s,
                    clean: keep(&bound.clean_increments),
                    bound: keep(&bound.bound_increments),
                    controller: controlled.as_ref().map_or_else(Vec::new, |r| {
                        r.rbm_nm.iter().take(written).copied().collect()
                    }),
                };
                GlaCase {
                    controller_peak_nm: controlled.map(|r| r.peak_rbm_nm),
                    bound,
                    traces,
                }
            })
            .collect();
        Ok(GlaPointOutcome {
            stations,
            hinges,
            hinge_load: model.hinge_load(),
            budgets,
            cases,
            law,
            law_shape,
            law_flutter: None,
            causal,
            factor_s,
            controls_s: transfer_s,
            bounds_s,
            tuning_s: clock.elapsed().as_secs_f64(),
        })
    }
}

/// What the causal program takes from the region besides the plant.
struct CausalParts {
    monitors: Vec<gla::Monitor>,
    budgets: Vec<[f64; 2]>,
    hinges: Vec<gla::HingeChannel>,
    hinge_scale_nm: f64,
}

/// The best causal controller of the region on `plant` at the flight point `at`, with its
/// checks; `record` sees its program as `GLA causal`.
fn causal_at(
    plant: &Plant,
    at: &GlaFlightPoint,
    parts: CausalParts,
    spec: &GlaSpec,
    record: &(dyn Fn(&str, &LpSolver, &Solution) + Sync),
) -> Result<CausalResult, OptimiseError> {
    let design = Design {
        n_taps: spec.n_taps,
        tap_spacing_s: spec.tap_spacing_s,
        actuator_bandwidth_hz: spec.actuator_bandwidth_hz,
    };
    let problem = CausalProblem {
        plant,
        gusts: at.gusts.clone(),
        rbm_one_g: at.rbm_one_g_nm(),
        monitors: parts.monitors,
        budgets: parts.budgets,
        rate_per_s: spec.downwash_rate_per_s,
        hinges: parts.hinges,
        hinge_scale_nm: parts.hinge_scale_nm,
        weights: Weights {
            hinge: spec.weights[0],
            rbm: spec.weights[1],
        },
        design,
        max_rounds: spec.max_rounds,
    };
    let outcome = gla_causal::solve(&problem, |solver, solution| {
        record("GLA causal", solver, solution)
    })
    .map_err(OptimiseError::Solver)?;
    let sensors = spec
        .sensors
        .iter()
        .filter_map(|s| s.parse::<Sensor>().ok())
        .collect();
    let mut result = CausalResult {
        sensors,
        design,
        resimulated_peak_nm: vec![None; at.gusts.len()],
        disk_margin: None,
        frequency_hz: Vec::new(),
        controller: Vec::new(),
        outcome,
    };
    if let Some(taps) = &result.outcome.taps {
        let realised = Realised::new(plant, &design, taps);
        for (g, gust) in at.gusts.iter().enumerate() {
            let peak = realised.closed_loop_peaks(gust)[0];
            result.resimulated_peak_nm[g] =
                Some(problem.rbm_one_g + gust.amplitude_m_s.signum() * peak);
        }
        result.disk_margin = Some(realised.disk_margin());
        result.frequency_hz = plant
            .omega
            .iter()
            .map(|w| w / std::f64::consts::TAU)
            .collect();
        result.controller = realised
            .k
            .iter()
            .map(|k| {
                (0..k.nrows())
                    .map(|g| (0..k.ncols()).map(|s| k[(g, s)]).collect())
                    .collect()
            })
            .collect();
    }
    Ok(result)
}

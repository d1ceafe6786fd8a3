//! The refinement stage: the best exact layout of every flight point and weighting moved by
//! the SQP of [`crate::sweep::refine`] over `(y1, y2, c_mov)`, its value the exact MLA optimum
//! of the layout and its gradient the envelope theorem's (the MLA program's duals).
//!
//! [`LayoutProbe`] gives one flight point's layouts to library users (the Python package's
//! OpenMDAO component): the value and gradient the refinement sees, and the outputs of a
//! sweep row with their derivatives ([`LayoutProbe::output_jacobian`]). Those outputs are not
//! all optimal values, so their derivatives follow the optimum with its active set held
//! (the envelope theorem is the objective's special case); and they are taken at the
//! vertices of the HQ and MLA optima rather than at the interior-point solutions near them,
//! which makes them smooth to rounding between switches of the active sets. Measured at the
//! layout of `tests/sweep_refine.rs`: the HQ tie-break's vertex switches about every 1e-5 in
//! `y1`, each a jump of about 1e-7 of the roll's hinge moment, which is why the refinement's
//! own one-sided gradient (step 1e-5, unpolished HQ re-solves) can be a few percent off there.

use super::exact::Programs;
use super::{Context, Progress, Row, Stage, best_exact, context};
use crate::movables::Region;
use crate::optimise::OptimiseError;
use crate::optimise::lp::{LpSolver, Solution};
use crate::optimise::operator::SurfaceOperator;
use crate::sweep::SweepError;
use crate::sweep::refine::{self, Constraints, Objective};
use crate::sweep::spec::LoadedSweep;
use crate::sweep::store::Journal;
use crate::trim::FlightPointSetup;
use rayon::prelude::*;

/// The step of the differences of the data map, in fractions of span and chord: far
/// below a panel strip's width, far above the solver's tolerance.
const DATA_STEP: f64 = 1e-5;

/// The exact value of one layout's MLA program as a function of `(y1, y2, c_mov)`.
struct Layout<'a> {
    context: &'a Context<'a>,
    point: &'a FlightPointSetup,
    operator: &'a SurfaceOperator,
    start: &'a Row,
    /// The last point evaluated, its programs and its MLA solution.
    last: Option<([f64; refine::N], Programs, Solution)>,
    /// The best row so far.
    best: Option<Row>,
    /// Whether the HQ and MLA optima are taken at their vertices (`Lp::through_active`), so
    /// that the outputs are smooth in the region to rounding; the refinement does not need it.
    polish: bool,
}

impl Layout<'_> {
    fn region(&self, theta: &[f64; refine::N]) -> Region {
        Region {
            y1: theta[0],
            y2: theta[1],
            c_mov: theta[2],
            dy_cp: self.start.region.dy_cp,
        }
    }

    /// The programs at `theta` with the weighting's objective set, if there are any.
    fn programs(&self, theta: &[f64; refine::N]) -> Option<(Programs, f64)> {
        let mut programs = self
            .context
            .programs_with(self.point, self.operator, self.region(theta), self.polish)
            .ok()?
            .ok()?;
        let (objective, constant) = self.context.objective(&programs, self.start.weights);
        programs.lp.objective = objective;
        Some((programs, constant))
    }
}

impl Objective for Layout<'_> {
    fn value(&mut self, theta: &[f64; refine::N]) -> Option<f64> {
        self.last = None;
        let (programs, _) = self.programs(theta)?;
        let mut solver = LpSolver::new(programs.lp.clone()).ok()?;
        let mut solution = solver.solve();
        if self.polish && solution.is_optimal() {
            let lp = &programs.lp;
            solution.x =
                lp.through_active(&lp.active_rows(&solution.x, &solution.duals), &solution.x)?;
        }
        let blank = Row {
            stage: Stage::Refined,
            n_ctrl_u: programs.model.spline.n_ctrl_u(),
            ..self.context.blank(
                self.point,
                (self.start.region_index, self.region(theta)),
                self.start.weights,
            )
        };
        let row = self.context.exact_row(blank, &programs, &solution);
        let value = row.objective?;
        if self
            .best
            .as_ref()
            .is_none_or(|b| b.objective.is_some_and(|v| value < v))
        {
            self.best = Some(row);
        }
        self.last = Some((*theta, programs, solution));
        Some(value)
    }

    fn gradient(&mut self, theta: &[f64; refine::N]) -> Option<[f64; refine::N]> {
        if self.last.as_ref().is_none_or(|(t, _, _)| t != theta) {
            self.value(theta)?;
        }
        let (_, base, solution) = self.last.as_ref()?;
        let (x, y) = (&solution.x, &solution.duals);
        let (_, constant) = self.context.objective(base, self.start.weights);
        let value = base.lp.lagrangian(x, y) + constant;
        refine::envelope_gradient(theta, DATA_STEP, value, |t| {
            let (moved, constant) = self.programs(t)?;
            base.lp
                .same_shape(&moved.lp)
                .then(|| moved.lp.lagrangian(x, y) + constant)
        })
    }
}

impl Context<'_> {
    /// Where the refinement of `start` may go: the candidates' ranges, and the spans at which
    /// the region keeps its number of spanwise control points at its `dy_cp`.
    fn constraints(&self, start: &Region) -> Constraints {
        let span_m = self.panels.span_m;
        let spacing = start.dy_cp / span_m;
        let count = ((start.y2 - start.y1) / spacing).round();
        // `n_ctrl_v = max(3, count + 1)`: the band of spans with the same `count`.
        let margin = 1e-9;
        let span = if count <= 2.0 {
            [1e-3, 2.5 * spacing - margin]
        } else {
            [
                (count - 0.5) * spacing + margin,
                (count + 0.5) * spacing - margin,
            ]
        };
        Constraints {
            lower: self.bounds.map(|b| b[0]),
            upper: self.bounds.map(|b| b[1]),
            span,
        }
    }

    /// The refinement of `start` (an exact row): the best layout the SQP found, never worse.
    fn refine(&self, point: &FlightPointSetup, operator: &SurfaceOperator, start: &Row) -> Row {
        let mut layout = Layout {
            context: self,
            point,
            operator,
            start,
            last: None,
            best: None,
            polish: false,
        };
        let theta = [start.region.y1, start.region.y2, start.region.c_mov];
        let constraints = self.constraints(&start.region);
        let outcome = layout.value(&theta).map(|value| {
            refine::minimise(
                &mut layout,
                theta,
                value,
                &constraints,
                self.sweep.spec.refinement.max_iter,
            )
        });
        let moved = outcome.is_some_and(|o| o.steps > 0);
        let mut row = match layout.best.take() {
            Some(best) if moved && best.objective <= start.objective => best,
            _ => Row {
                stage: Stage::Refined,
                ..start.clone()
            },
        };
        row.status = match outcome {
            Some(o) => format!(
                "optimal (refined from region {}: {} steps, {} trials)",
                start.region_index, o.steps, o.trials
            ),
            None => format!(
                "optimal (not refined: no value at region {})",
                start.region_index
            ),
        };
        row
    }

    /// Refines the best exact layout of every weighting at `point` (journal batch: the
    /// weighting's index); returns the refined rows in weighting order.
    pub(super) fn refine_best(
        &self,
        point: &FlightPointSetup,
        operator: &SurfaceOperator,
        rows: &[Row],
        journal: &mut dyn Journal,
        progress: &dyn Progress,
    ) -> Result<Vec<Row>, SweepError> {
        if !self.sweep.spec.refinement.sqp {
            return Ok(Vec::new());
        }
        let fp = point.index + 1;
        let starts: Vec<(usize, &Row)> = (0..self.weights.len())
            .filter_map(|w_i| best_exact(rows, fp, w_i).map(|r| (w_i, r)))
            .collect();
        progress.start(&format!("refine fp {fp}"), starts.len());
        let mut out = Vec::with_capacity(starts.len());
        let mut todo = Vec::new();
        for &(w_i, start) in &starts {
            match journal.done(fp, Stage::Refined, w_i)? {
                Some(done) => {
                    if done.iter().any(|r| r.region_index != start.region_index) {
                        return Err(crate::sweep::store::StoreError::Refused(format!(
                            "the journal's refinement of weighting {} at flight point {fp} started from another region than this run's best: the store is not this run's",
                            w_i + 1
                        ))
                        .into());
                    }
                    out.extend(done);
                    progress.advance(1);
                }
                None => todo.push((w_i, start)),
            }
        }
        if progress.stop_requested() {
            return Err(SweepError::Interrupted);
        }
        // All at once, so that work stealing balances refinements of very different lengths.
        let fresh: Vec<(usize, Row)> = todo
            .par_iter()
            .map(|&(w_i, start)| (w_i, self.refine(point, operator, start)))
            .collect();
        for (w_i, row) in fresh {
            journal.record(fp, Stage::Refined, w_i, std::slice::from_ref(&row))?;
            out.push(row);
            progress.advance(1);
        }
        progress.finish();
        out.sort_by_key(|r| r.weighting);
        Ok(out)
    }
}

/// One flight point's exact layouts, for library use and tests: the exact value of a layout
/// for a weighting and its gradient in `(y1, y2, c_mov)` from the duals, as the refinement
/// sees them.
pub struct LayoutProbe<'a> {
    context: Context<'a>,
    point: FlightPointSetup,
    operator: SurfaceOperator,
}

impl<'a> LayoutProbe<'a> {
    /// The probe of flight point `flight_point` (from 1) of `sweep`'s aircraft.
    pub fn new(sweep: &'a LoadedSweep, flight_point: usize) -> Result<Self, SweepError> {
        let (context, mut points) = context(sweep)?;
        if !(1..=points.len()).contains(&flight_point) {
            return Err(OptimiseError::Solver(format!(
                "flight point {flight_point} of {}",
                points.len()
            ))
            .into());
        }
        let point = points.swap_remove(flight_point - 1);
        let operator = SurfaceOperator::new(&context.setup, &point, context.surface);
        Ok(Self {
            context,
            point,
            operator,
        })
    }

    fn layout<'b>(&'b self, start: &'b Row, polish: bool) -> Layout<'b> {
        Layout {
            context: &self.context,
            point: &self.point,
            operator: &self.operator,
            start,
            last: None,
            best: None,
            polish,
        }
    }

    fn start(&self, region: Region, weights: [f64; 2]) -> Row {
        self.context.blank(&self.point, (0, region), weights)
    }

    /// The exact objective of `region` for `weights` (the row objective), if it has one.
    pub fn value(&self, region: Region, weights: [f64; 2]) -> Option<f64> {
        let start = self.start(region, weights);
        self.layout(&start, false)
            .value(&[region.y1, region.y2, region.c_mov])
    }

    /// The envelope-theorem gradient of [`Self::value`] in `(y1, y2, c_mov)`.
    pub fn gradient(&self, region: Region, weights: [f64; 2]) -> Option<[f64; refine::N]> {
        let start = self.start(region, weights);
        self.layout(&start, false)
            .gradient(&[region.y1, region.y2, region.c_mov])
    }
}

/// What a layout gives at its MLA optimum, as the sweep's row of it reports: the weighted
/// objective, the RBM ratio (`1 - rbm_reduction_pct / 100`), the hinge moment of roll and pull
/// together and that of the HQ roll alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayoutOutputs {
    pub objective: f64,
    pub rbm_ratio: f64,
    pub hinge_all_nm: f64,
    pub hinge_roll_nm: f64,
}

impl LayoutOutputs {
    /// The number of outputs, in the order of [`Self::as_array`].
    pub const COUNT: usize = 4;

    fn from_row(row: &Row) -> Option<Self> {
        Some(Self {
            objective: row.objective?,
            rbm_ratio: 1.0 - row.rbm_reduction_pct? / 100.0,
            hinge_all_nm: row.hinge_all_nm?,
            hinge_roll_nm: row.hinge_roll_nm?,
        })
    }

    pub fn as_array(&self) -> [f64; Self::COUNT] {
        [
            self.objective,
            self.rbm_ratio,
            self.hinge_all_nm,
            self.hinge_roll_nm,
        ]
    }
}

impl LayoutProbe<'_> {
    /// The outputs of `region`'s MLA optimum for `weights`, as `downwash sweep` reports them.
    pub fn outputs(&self, region: Region, weights: [f64; 2]) -> Option<LayoutOutputs> {
        let start = self.start(region, weights);
        let mut layout = self.layout(&start, true);
        layout.value(&[region.y1, region.y2, region.c_mov])?;
        LayoutOutputs::from_row(layout.best.as_ref()?)
    }

    /// The derivatives of [`Self::outputs`] in `(y1, y2, c_mov)`: `jacobian[o][k]`.
    ///
    /// Sensitivity analysis of the two optima, solved once each: where the active sets hold,
    /// the HQ optimum at a moved region is the point of the HQ program built there on which
    /// the same rows are equalities, and the MLA optimum likewise in the MLA program built
    /// from that roll ([`crate::optimise::lp::Lp::through_active`]). Each output is evaluated
    /// there, by central differences of step `step` in the programs' data, so no program is
    /// solved at a moved region. For the objective this is the envelope theorem's derivative
    /// (a stationary Lagrangian); the other outputs are not optimal values and follow the
    /// optimum itself. A side whose programs have another shape falls back to the one-sided
    /// difference.
    pub fn output_jacobian(
        &self,
        region: Region,
        weights: [f64; 2],
        step: f64,
    ) -> Option<[[f64; refine::N]; LayoutOutputs::COUNT]> {
        let theta = [region.y1, region.y2, region.c_mov];
        let start = self.start(region, weights);
        let mut layout = self.layout(&start, true);
        layout.value(&theta)?;
        let (_, base, solution) = layout.last.as_ref()?;
        let centre = LayoutOutputs::from_row(layout.best.as_ref()?)?.as_array();
        let active = base.lp.active_rows(&solution.x, &solution.duals);
        let hq = base.hq.as_ref()?;
        let at = |t: &[f64; refine::N]| -> Option<[f64; LayoutOutputs::COUNT]> {
            let moved =
                self.context
                    .programs_along(&self.point, &self.operator, layout.region(t), hq)?;
            if !base.lp.same_shape(&moved.lp) {
                return None;
            }
            let x = moved.lp.through_active(&active, &solution.x)?;
            let moved_solution = Solution {
                x,
                ..solution.clone()
            };
            let blank = Row {
                stage: Stage::Refined,
                n_ctrl_u: moved.model.spline.n_ctrl_u(),
                ..self.start(layout.region(t), weights)
            };
            let row = self.context.exact_row(blank, &moved, &moved_solution);
            LayoutOutputs::from_row(&row).map(|o| o.as_array())
        };
        let sides: Vec<[f64; LayoutOutputs::COUNT]> = (0..refine::N)
            .into_par_iter()
            .map(|k| {
                let moved = |s: f64| {
                    let mut t = theta;
                    t[k] += s;
                    t
                };
                match (at(&moved(step)), at(&moved(-step))) {
                    (Some(p), Some(m)) => {
                        Some(std::array::from_fn(|o| (p[o] - m[o]) / (2.0 * step)))
                    }
                    (Some(p), None) => Some(std::array::from_fn(|o| (p[o] - centre[o]) / step)),
                    (None, Some(m)) => Some(std::array::from_fn(|o| (centre[o] - m[o]) / step)),
                    (None, None) => None,
                }
            })
            .collect::<Option<_>>()?;
        Some(std::array::from_fn(|o| {
            std::array::from_fn(|k| sides[k][o])
        }))
    }
}

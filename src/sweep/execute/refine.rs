//! The refinement stage: the best exact layout of every flight point and weighting moved by
//! the SQP of [`crate::sweep::refine`] over `(y1, y2, c_mov)`, its value the row objective at
//! the layout's polished optima and its slopes from the programs' data along their active sets
//! ([`super::layout`], the code path the OpenMDAO component's derivatives take too).
//!
//! Each refined row is recorded in the journal as soon as its SQP ends (journal batch: the
//! weighting's index), so a killed run keeps every finished one. Its `refine_stop` says why the
//! SQP ended ([`crate::sweep::refine::Stop`]). A refinement that found no layout better than
//! the exact row it started from by more than the noise keeps that row's layout and numbers
//! (the front lists such a point once, [`super::pareto`]).

use super::layout::{Layouts, ProgramCache, Solved};
use super::{Context, Progress, Row, Stage, best_exact};
use crate::optimise::operator::SurfaceOperator;
use crate::sweep::SweepError;
use crate::sweep::refine::{self, Constraints, Derivative, Gradient, Objective, Stop};
use crate::sweep::store::Journal;
use crate::trim::FlightPointSetup;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// The exact value of one layout's programs as a function of `(y1, y2, c_mov)`.
struct Layout<'a> {
    layouts: Layouts<'a>,
    /// The last point solved.
    last: Option<Solved>,
    /// The best row so far.
    best: Option<Row>,
}

impl Objective for Layout<'_> {
    fn value(&mut self, theta: &[f64; refine::N]) -> Option<f64> {
        self.last = self.layouts.solve(theta);
        let solved = self.last.as_ref()?;
        let value = solved.row.objective?;
        if self
            .best
            .as_ref()
            .is_none_or(|b| b.objective.is_some_and(|v| value < v))
        {
            self.best = Some(solved.row.clone());
        }
        Some(value)
    }

    fn gradient(&mut self, theta: &[f64; refine::N]) -> Option<Gradient> {
        if self.last.as_ref().is_none_or(|s| &s.theta != theta) {
            self.value(theta)?;
        }
        let solved = self.last.as_ref()?;
        let slopes = self.layouts.slopes(solved, super::layout::DATA_STEP)?;
        Some(slopes.map(|slope| {
            let (backward, forward) = slope.sides(0);
            match slope {
                super::layout::Slope::Smooth(d) => Derivative::Smooth(d[0]),
                super::layout::Slope::Kink { .. } => Derivative::Kink { backward, forward },
            }
        }))
    }
}

impl Context<'_> {
    /// Where the refinement of `start` may go: the candidates' ranges, and the spans at which
    /// the region keeps its number of spanwise control points at its `dy_cp`.
    fn constraints(&self, start: &crate::movables::Region) -> Constraints {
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

    /// The refinement of `start` (an exact row): the best layout the SQP found, or `start`'s
    /// own where it found none better by more than the noise, with why it stopped.
    fn refine(
        &self,
        point: &FlightPointSetup,
        operator: &SurfaceOperator,
        start: &Row,
        cache: &ProgramCache,
    ) -> Row {
        let mut layout = Layout {
            layouts: Layouts {
                context: self,
                point,
                operator,
                template: start,
                cache,
            },
            last: None,
            best: None,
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
        let noise = refine::NOISE * start.objective.unwrap_or_default().abs();
        let better = layout.best.take().filter(|best| {
            outcome.is_some_and(|o| o.steps > 0)
                && best
                    .objective
                    .zip(start.objective)
                    .is_some_and(|(b, s)| b < s - noise)
        });
        let (steps, trials, stop) =
            outcome.map_or((0, 0, Stop::NoGradient), |o| (o.steps, o.trials, o.stop));
        Row {
            stage: Stage::Refined,
            status: format!(
                "optimal (refined from region {}: {}, {steps} steps, {trials} trials)",
                start.region_index,
                stop.name()
            ),
            refine_stop: Some(stop.name().to_string()),
            // A refined row carries no gust columns (a moved layout would need its own gust
            // programs); its exact row has them.
            gust: None,
            ..better.unwrap_or_else(|| start.clone())
        }
    }

    /// Refines the best exact layout of every weighting at `point` (journal batch: the
    /// weighting's index, each recorded as soon as it is done); returns the refined rows in
    /// weighting order.
    pub(super) fn refine_best(
        &self,
        point: &FlightPointSetup,
        operator: &SurfaceOperator,
        starts: &[(usize, &Row)],
        journal: &mut (dyn Journal + Send),
        progress: &dyn Progress,
    ) -> Result<Vec<Row>, SweepError> {
        let fp = point.index + 1;
        progress.start(&format!("refine fp {fp}"), starts.len());
        let mut out = Vec::with_capacity(starts.len());
        let mut todo = Vec::new();
        for &(w_i, start) in starts {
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
        // All at once on the pool, so that work stealing balances refinements of very
        // different lengths; each recorded here, on the calling thread, as it arrives.
        let stop = AtomicBool::new(false);
        let cache = ProgramCache::default();
        let (sender, finished) = std::sync::mpsc::channel();
        let recorded = std::thread::scope(|scope| -> Result<(), SweepError> {
            let (stop, todo, cache) = (&stop, &todo, &cache);
            scope.spawn(move || {
                todo.par_iter()
                    .for_each_with(sender, |sender, &(w_i, start)| {
                        if !stop.load(Ordering::Relaxed) {
                            let _ = sender.send((w_i, self.refine(point, operator, start, cache)));
                        }
                    });
            });
            let result = (|| {
                for (w_i, row) in finished.iter() {
                    journal.record(fp, Stage::Refined, w_i, std::slice::from_ref(&row))?;
                    out.push(row);
                    progress.advance(1);
                    if progress.stop_requested() {
                        return Err(SweepError::Interrupted);
                    }
                }
                Ok(())
            })();
            if result.is_err() {
                stop.store(true, Ordering::Relaxed);
            }
            result
        });
        recorded?;
        progress.finish();
        out.sort_by_key(|r| r.weighting);
        Ok(out)
    }

    /// The best exact row of every weighting at flight point `fp` of `rows`, with the
    /// weighting's index: where the refinement starts.
    pub(super) fn refinement_starts<'r>(
        &self,
        rows: &'r [Row],
        fp: usize,
    ) -> Vec<(usize, &'r Row)> {
        if !self.sweep.spec.refinement.sqp {
            return Vec::new();
        }
        (0..self.weights.len())
            .filter_map(|w_i| best_exact(rows, fp, w_i).map(|r| (w_i, r)))
            .collect()
    }
}

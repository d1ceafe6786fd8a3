//! One layout's exact optimum as a function of its region `theta = (y1, y2, c_mov)` (`dy_cp`
//! held), and its derivatives: what the refinement ([`super::refine`]) and the Python package's
//! OpenMDAO component ([`LayoutProbe`]) both use, by one code path.
//!
//! **Polished optima.** A layout is solved as the exact stage solves it (HQ in two stages, then
//! the weighting's MLA program), and both optima are then taken at their vertices: the point of
//! each program on which its active rows hold as equalities ([`crate::optimise::lp::Lp::vertex`]),
//! rather than the interior-point solution within the solver's tolerance of it. The value is
//! then a function of the region to rounding wherever the active sets hold, not to the
//! tolerance (1e-7), which is what differences of it need.
//!
//! **Derivatives.** At a moved region, the optimum is the vertex of the same active rows in the
//! programs built there: the HQ vertex in the HQ program with the rows its lazy rounds grew
//! (frozen), then the MLA vertex in the MLA program built from that roll. No program is solved
//! at a moved region. Each output is evaluated there, and its derivative is the central
//! difference of step [`DATA_STEP`] of those evaluations: a difference of the programs' data
//! only, smooth to rounding (for the objective this is the envelope theorem's derivative, and
//! for the other outputs the derivative of the optimum itself; Fiacco, *Introduction to
//! Sensitivity and Stability Analysis in Nonlinear Programming*, 1983, Thm. 3.4.1).
//!
//! **Kinks.** Where an active set switches within the step, the value has a kink, and a
//! difference across it would average two slopes. Each side is judged: the moved vertices must
//! still be optima there (every row of the whole programs feasible, the multipliers of the
//! active inequalities still of their sign, [`super::exact::still_optimal`]). Where a side is
//! not, or its programs have another shape (a panel strip entering the region), that side is
//! solved afresh; if its active sets are the centre's after all, nothing switched; if not, the
//! slope on that side is the derivative of that side's own piece (its own active sets, at the
//! side), and the component is a [`Slope::Kink`] with both one-sided derivatives, neither
//! averaged with the other. What is left undetected: a kink of the programs' data alone (the
//! region's edge crossing a panel's edge inside a strip, with no change of shape or active
//! set), which a central difference meets only within [`DATA_STEP`] of it.

use super::exact::Programs;
use super::{Context, Row, Stage};
use crate::movables::Region;
use crate::optimise::lp::{FEASIBLE, Lp, LpSolver, Solution, Vertex};
use crate::optimise::operator::SurfaceOperator;
use crate::sweep::refine::N;
use crate::trim::FlightPointSetup;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// The step of the differences of the programs' data, in fractions of span and chord: far
/// below a panel strip's width (1e-2), far above the rounding of a polished vertex.
pub const DATA_STEP: f64 = 1e-6;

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

/// [`LayoutOutputs`] as an array, in the order of [`LayoutOutputs::as_array`].
pub type Outputs = [f64; LayoutOutputs::COUNT];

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

    pub fn as_array(&self) -> Outputs {
        [
            self.objective,
            self.rbm_ratio,
            self.hinge_all_nm,
            self.hinge_roll_nm,
        ]
    }
}

/// The derivative of the outputs in one parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Slope {
    /// Both sides of the step keep the centre's active sets: the central difference.
    Smooth(Outputs),
    /// An active set switches (or a strip enters the region) within the step: the derivative
    /// on each side, from that side's own piece; `None` for a side with no optimum (no roll,
    /// no trim, off the surface).
    Kink {
        backward: Option<Outputs>,
        forward: Option<Outputs>,
    },
}

impl Slope {
    /// The derivative as one number per output: the central one, or at a kink the forward
    /// one (the backward one where there is no forward side).
    pub fn one(&self) -> Option<Outputs> {
        match *self {
            Slope::Smooth(d) => Some(d),
            Slope::Kink { backward, forward } => forward.or(backward),
        }
    }

    /// Output `o` of each side: `(backward, forward)`, equal where the slope is smooth.
    pub fn sides(&self, o: usize) -> (Option<f64>, Option<f64>) {
        match *self {
            Slope::Smooth(d) => (Some(d[o]), Some(d[o])),
            Slope::Kink { backward, forward } => (backward.map(|d| d[o]), forward.map(|d| d[o])),
        }
    }
}

/// A layout's outputs and their slopes in `(y1, y2, c_mov)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensitivity {
    pub outputs: LayoutOutputs,
    pub slopes: [Slope; N],
}

/// The active sets of a layout's two optima: equal at two regions when neither optimum's vertex
/// switched between them.
#[derive(Debug, Clone, PartialEq)]
pub struct ActiveSets {
    /// The HQ program's rows (by family and label, the lazily added ones included), its
    /// objective (which tie-break stage) and active rows.
    pub hq_rows: Vec<String>,
    pub hq_objective: Vec<f64>,
    pub hq_active: Vec<usize>,
    /// The MLA program's active rows.
    pub mla_active: Vec<usize>,
    /// Rows of the MLA program (its shape: the strips in the region).
    pub mla_rows: usize,
}

/// A layout solved and polished: the point the derivatives start from.
pub(super) struct Solved {
    pub theta: [f64; N],
    /// The region's programs (the MLA program without the weighting's objective), shared
    /// with every weighting that meets the same region ([`ProgramCache`]).
    pub programs: Arc<Programs>,
    /// The MLA program with the weighting's objective.
    pub lp: Lp,
    /// The MLA solution, its `x` at the vertex of `mla_active`.
    pub solution: Solution,
    pub mla_active: Vec<usize>,
    pub mla_vertex: Vertex,
    /// How far the vertex breaks each row of `lp` (a degenerate vertex's active rows may not
    /// all hold at once, [`Lp::polish`]): a moved vertex must break none by more than that.
    pub mla_violations: Vec<f64>,
    pub row: Row,
}

impl Solved {
    pub fn outputs(&self) -> Option<LayoutOutputs> {
        LayoutOutputs::from_row(&self.row)
    }

    pub fn active_sets(&self) -> Option<ActiveSets> {
        let hq = self.programs.hq.as_ref()?;
        Some(ActiveSets {
            hq_rows: hq
                .lp
                .rows
                .iter()
                .map(|r| format!("{}: {}", r.family.name(), r.label))
                .collect(),
            hq_objective: hq.lp.objective.clone(),
            hq_active: hq.active.clone(),
            mla_active: self.mla_active.clone(),
            mla_rows: self.lp.rows.len(),
        })
    }
}

/// Where the programs' data have kinks in each parameter: where a region's edge meets a panel's
/// edge (a strip's spanwise edge for `y1` and `y2`, a chordwise panel edge for the hinge line
/// at `1 - c_mov`), the coverage of the panel beyond it starts to grow and the data's slope
/// jumps (the data are continuous there, [`crate::movables::BasisMatrix`]). Grid candidates
/// often lie on them (`c_mov = 0.2` on a lattice of ten chordwise panels, `y2 = 1` at the tip).
#[derive(Debug, Clone, PartialEq, Default)]
pub(super) struct DataKinks {
    /// Strip edges, fractions of the span, sorted.
    span: Vec<f64>,
    /// `1 - ` chordwise panel edges, sorted.
    chord: Vec<f64>,
}

impl DataKinks {
    pub fn new(panels: &crate::movables::SurfacePanels) -> Self {
        let sorted = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
            v
        };
        let span = panels.strips.iter().flat_map(|s| s.eta).collect();
        let chord = panels
            .strips
            .iter()
            .flat_map(|s| s.panels.iter().flat_map(|(_, c)| c.map(|c| 1.0 - c)))
            .collect();
        Self {
            span: sorted(span),
            chord: sorted(chord),
        }
    }

    /// The kink of parameter `k` within `step` of `value` (the nearest), if there is one.
    fn near(&self, k: usize, value: f64, step: f64) -> Option<f64> {
        let edges = if k < 2 { &self.span } else { &self.chord };
        edges
            .iter()
            .copied()
            .filter(|e| (e - value).abs() <= step)
            .min_by(|a, b| (a - value).abs().total_cmp(&(b - value).abs()))
    }
}

/// The weighting-independent programs of the regions a flight point's refinements meet: their
/// HQ optimum and MLA program (without its objective) depend on the region alone, and the
/// refinements of several weightings often start from one region and take the same
/// differences there. The values are pure functions of their keys, so sharing them changes
/// no result.
#[derive(Default)]
pub(super) struct ProgramCache {
    solved: Cached<Key, Programs>,
    along: Cached<(Key, Key), (Programs, bool)>,
}

/// A map of shared values, `None` for a key without one.
type Cached<K, V> = Mutex<HashMap<K, Option<Arc<V>>>>;

/// The most regions a [`ProgramCache`] map holds.
const CACHED: usize = 64;

/// A region by the bits of its parameters.
type Key = [u64; 4];

fn key(region: &Region) -> Key {
    [region.y1, region.y2, region.c_mov, region.dy_cp].map(f64::to_bits)
}

impl ProgramCache {
    /// The value of `key` in `map`, made by `make` if it has none (outside the lock, so that
    /// other threads go on meanwhile).
    fn get<K: std::hash::Hash + Eq + Copy, V>(
        map: &Cached<K, V>,
        key: K,
        make: impl FnOnce() -> Option<V>,
    ) -> Option<Arc<V>> {
        if let Some(found) = map.lock().ok()?.get(&key) {
            return found.clone();
        }
        let made = make().map(Arc::new);
        let mut map = map.lock().ok()?;
        // A region's programs are needed by the refinements near it only: a bounded cache.
        if map.len() >= CACHED {
            map.clear();
        }
        map.insert(key, made.clone());
        made
    }
}

/// One flight point's layouts for one weighting: what a layout's row and derivatives need.
pub(super) struct Layouts<'a> {
    pub context: &'a Context<'a>,
    pub point: &'a FlightPointSetup,
    pub operator: &'a SurfaceOperator,
    /// The row a layout's row is made from (its region index, weights, flight point).
    pub template: &'a Row,
    pub cache: &'a ProgramCache,
}

/// The evaluation at a moved region along a solved layout's active sets.
struct Moved {
    outputs: Outputs,
    /// Whether the moved vertices are still the optima there.
    holds: bool,
}

/// `theta` with parameter `k` moved by `step`.
fn shifted(theta: &[f64; N], k: usize, step: f64) -> [f64; N] {
    let mut t = *theta;
    t[k] += step;
    t
}

/// The difference of `minus` and `plus` about `centre`, `step` apart: central where both sides
/// exist, one-sided where one does.
fn difference(
    minus: Option<&Outputs>,
    centre: &Outputs,
    plus: Option<&Outputs>,
    step: f64,
) -> Option<Outputs> {
    Some(match (minus, plus) {
        (Some(m), Some(p)) => std::array::from_fn(|o| (p[o] - m[o]) / (2.0 * step)),
        (Some(m), None) => std::array::from_fn(|o| (centre[o] - m[o]) / step),
        (None, Some(p)) => std::array::from_fn(|o| (p[o] - centre[o]) / step),
        (None, None) => return None,
    })
}

impl Layouts<'_> {
    pub fn region(&self, theta: &[f64; N]) -> Region {
        Region {
            y1: theta[0],
            y2: theta[1],
            c_mov: theta[2],
            dy_cp: self.template.region.dy_cp,
        }
    }

    /// The row of the layout at `theta`, before its optimum fills it: no gust columns (a moved
    /// layout would need its own gust programs).
    fn blank(&self, theta: &[f64; N]) -> Row {
        Row {
            region: self.region(theta),
            stage: Stage::Refined,
            gust: None,
            ..self.template.clone()
        }
    }

    /// The layout at `theta` solved and polished; `None` where it has no MLA optimum, or its
    /// optima have no vertex to polish.
    pub fn solve(&self, theta: &[f64; N]) -> Option<Solved> {
        let region = self.region(theta);
        let programs = ProgramCache::get(&self.cache.solved, key(&region), || {
            let programs = self
                .context
                .programs_with(self.point, self.operator, region, true)
                .ok()?
                .ok()?;
            programs.hq.is_some().then_some(programs)
        })?;
        let mut lp = programs.lp.clone();
        lp.objective = self.context.objective(&programs, self.template.weights).0;
        let mut solution = LpSolver::with_engine(lp.clone(), super::SWEEP_ENGINE)
            .ok()?
            .solve();
        if !solution.is_optimal() {
            return None;
        }
        let (mla_active, mla_vertex) = lp.polish(&solution.x, &solution.duals)?;
        solution.x.clone_from(&mla_vertex.x);
        let mla_violations = (0..lp.rows.len())
            .map(|i| lp.violation(i, &mla_vertex.x))
            .collect();
        let blank = Row {
            n_ctrl_u: programs.model.spline.n_ctrl_u(),
            ..self.blank(theta)
        };
        let row = self.context.exact_row(blank, &programs, &solution);
        row.objective?;
        Some(Solved {
            theta: *theta,
            programs,
            lp,
            solution,
            mla_active,
            mla_vertex,
            mla_violations,
            row,
        })
    }

    /// The outputs at `theta` along `base`'s active sets, and whether they are still optima.
    fn moved(&self, base: &Solved, theta: &[f64; N]) -> Option<Moved> {
        let hq = base.programs.hq.as_ref()?;
        let region = self.region(theta);
        let along = ProgramCache::get(
            &self.cache.along,
            (key(&self.region(&base.theta)), key(&region)),
            || {
                self.context
                    .programs_along(self.point, self.operator, region, hq)
            },
        )?;
        let (programs, hq_holds) = (&along.0, along.1);
        if !base.lp.same_shape(&programs.lp) {
            return None;
        }
        let mut lp = programs.lp.clone();
        lp.objective = self.context.objective(programs, self.template.weights).0;
        let vertex = lp.vertex_from(&base.mla_active, &base.mla_vertex)?;
        let holds = hq_holds
            && super::exact::still_optimal(
                &lp,
                &base.mla_active,
                &base.mla_vertex,
                &vertex,
                FEASIBLE,
            )
            && base
                .mla_violations
                .iter()
                .enumerate()
                .all(|(i, before)| lp.violation(i, &vertex.x) <= before + FEASIBLE);
        let solution = Solution {
            x: vertex.x,
            ..base.solution.clone()
        };
        let blank = Row {
            n_ctrl_u: programs.model.spline.n_ctrl_u(),
            ..self.blank(theta)
        };
        let row = self.context.exact_row(blank, programs, &solution);
        Some(Moved {
            outputs: LayoutOutputs::from_row(&row)?.as_array(),
            holds,
        })
    }

    /// The derivative in parameter `k` of the piece of `base`'s own active sets, at `base`:
    /// central for `side` 0, else one-sided towards the sign of `side` (not across a data
    /// kink at `base`).
    fn piece(&self, base: &Solved, k: usize, step: f64, side: f64) -> Option<Outputs> {
        let centre = base.outputs()?.as_array();
        let at = |s: f64| {
            self.moved(base, &shifted(&base.theta, k, s))
                .map(|m| m.outputs)
        };
        let (minus, plus) = match side {
            s if s < 0.0 => (at(-step), None),
            s if s > 0.0 => (None, at(step)),
            _ => (at(-step), at(step)),
        };
        difference(minus.as_ref(), &centre, plus.as_ref(), step)
    }

    /// The slopes of `base`'s outputs (see the module docs).
    pub fn slopes(&self, base: &Solved, step: f64) -> Option<[Slope; N]> {
        let slopes: Vec<Option<Slope>> = (0..N)
            .into_par_iter()
            .map(|k| match self.context.kinks.near(k, base.theta[k], step) {
                Some(at) => self.slope_at_data_kink(base, k, at, step),
                None => self.slope(base, k, step),
            })
            .collect();
        slopes
            .into_iter()
            .collect::<Option<Vec<Slope>>>()?
            .try_into()
            .ok()
    }

    /// The slope in parameter `k` where the data are smooth within the step.
    fn slope(&self, base: &Solved, k: usize, step: f64) -> Option<Slope> {
        let centre = base.outputs()?.as_array();
        let [minus, plus] = [-step, step].map(|s| self.moved(base, &shifted(&base.theta, k, s)));
        let own = difference(
            minus.as_ref().map(|m| &m.outputs),
            &centre,
            plus.as_ref().map(|p| &p.outputs),
            step,
        );
        let (back_holds, backward) = self.side(base, &base.theta, k, step, -1.0, &minus, own);
        let (fore_holds, forward) = self.side(base, &base.theta, k, step, 1.0, &plus, own);
        Some(match (back_holds && fore_holds, own) {
            (true, Some(d)) => Slope::Smooth(d),
            _ => Slope::Kink { backward, forward },
        })
    }

    /// The slope in parameter `k` at a data kink at `at` within the step of `base`: each side
    /// one-sided from the kink, along `base`'s active sets where they hold there.
    fn slope_at_data_kink(&self, base: &Solved, k: usize, at: f64, step: f64) -> Option<Slope> {
        let mut theta = base.theta;
        theta[k] = at;
        // On the edge itself the programs may have another shape (a strip whose coverage is
        // zero there): then the edge is no kink of `base`'s own piece, and its slope serves.
        let Some(centre) = self.moved(base, &theta) else {
            return self.slope(base, k, step);
        };
        let [minus, plus] = [-step, step].map(|s| self.moved(base, &shifted(&theta, k, s)));
        let one_sided = |moved: &Option<Moved>, sign: f64| {
            moved
                .as_ref()
                .map(|m| std::array::from_fn(|o| sign * (m.outputs[o] - centre.outputs[o]) / step))
        };
        let (_, backward) = self.side(base, &theta, k, step, -1.0, &minus, one_sided(&minus, -1.0));
        let (_, forward) = self.side(base, &theta, k, step, 1.0, &plus, one_sided(&plus, 1.0));
        Some(Slope::Kink { backward, forward })
    }

    /// The side of sign `sign` of the step about `theta` in parameter `k`: whether `base`'s
    /// active sets hold there (`moved`, the evaluation along them), and the slope on that
    /// side: `own` where they hold, else that of the side's own piece (the side solved afresh,
    /// and differenced away from `theta`; `own` after all where its active sets are `base`'s).
    #[allow(clippy::too_many_arguments)]
    fn side(
        &self,
        base: &Solved,
        theta: &[f64; N],
        k: usize,
        step: f64,
        sign: f64,
        moved: &Option<Moved>,
        own: Option<Outputs>,
    ) -> (bool, Option<Outputs>) {
        if moved.as_ref().is_some_and(|m| m.holds) {
            return (true, own);
        }
        let Some(fresh) = self.solve(&shifted(theta, k, sign * step)) else {
            return (false, None);
        };
        if fresh.active_sets().is_some() && fresh.active_sets() == base.active_sets() {
            return (true, own);
        }
        (false, self.piece(&fresh, k, step, sign))
    }
}

/// One flight point's exact layouts, for library use and tests: a layout's outputs at its
/// polished optima, as a sweep row reports them, and their slopes in `(y1, y2, c_mov)`, as the
/// refinement sees them.
pub struct LayoutProbe<'a> {
    context: Context<'a>,
    point: FlightPointSetup,
    operator: SurfaceOperator,
}

impl<'a> LayoutProbe<'a> {
    /// The probe of flight point `flight_point` (from 1) of `sweep`'s aircraft.
    pub fn new(
        sweep: &'a crate::sweep::spec::LoadedSweep,
        flight_point: usize,
    ) -> Result<Self, crate::sweep::SweepError> {
        let (context, mut points) = super::context(sweep)?;
        if !(1..=points.len()).contains(&flight_point) {
            return Err(crate::optimise::OptimiseError::Solver(format!(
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

    /// `then` of the layouts of `weights` at this flight point and `region`'s solved optimum.
    fn with_solved<T>(
        &self,
        region: Region,
        weights: [f64; 2],
        then: impl FnOnce(&Layouts, Solved) -> Option<T>,
    ) -> Option<T> {
        let template = self.context.blank(&self.point, (0, region), weights);
        let cache = ProgramCache::default();
        let layouts = Layouts {
            context: &self.context,
            point: &self.point,
            operator: &self.operator,
            template: &template,
            cache: &cache,
        };
        let solved = layouts.solve(&[region.y1, region.y2, region.c_mov])?;
        then(&layouts, solved)
    }

    /// The outputs of `region`'s MLA optimum for `weights`, as `downwash sweep` reports them
    /// (at the optima's vertices).
    pub fn outputs(&self, region: Region, weights: [f64; 2]) -> Option<LayoutOutputs> {
        self.with_solved(region, weights, |_, solved| solved.outputs())
    }

    /// The active sets of `region`'s optima for `weights`.
    pub fn active_sets(&self, region: Region, weights: [f64; 2]) -> Option<ActiveSets> {
        self.with_solved(region, weights, |_, solved| solved.active_sets())
    }

    /// The outputs and their slopes in `(y1, y2, c_mov)`, by differences of step `step` of the
    /// programs' data ([`DATA_STEP`] is the refinement's).
    pub fn sensitivity(&self, region: Region, weights: [f64; 2], step: f64) -> Option<Sensitivity> {
        self.with_solved(region, weights, |layouts, solved| {
            Some(Sensitivity {
                outputs: solved.outputs()?,
                slopes: layouts.slopes(&solved, step)?,
            })
        })
    }

    /// The derivatives of [`Self::outputs`] in `(y1, y2, c_mov)`: `jacobian[o][k]`, each
    /// [`Slope::one`] of [`Self::sensitivity`] (at a kink, the forward side's).
    pub fn output_jacobian(
        &self,
        region: Region,
        weights: [f64; 2],
        step: f64,
    ) -> Option<[[f64; N]; LayoutOutputs::COUNT]> {
        let sensitivity = self.sensitivity(region, weights, step)?;
        let columns: Vec<Outputs> = sensitivity
            .slopes
            .iter()
            .map(Slope::one)
            .collect::<Option<_>>()?;
        Some(std::array::from_fn(|o| {
            std::array::from_fn(|k| columns[k][o])
        }))
    }
}

//! Gust load alleviation as a linear program (issue 21): the least peak root bending moment
//! that any downwash history of a movable region can reach in one CS-25 gust, with the hinge
//! moment beside it as in Eqs. 13-14.
//!
//! **Why it is an LP.** The aircraft is linear ([`crate::gust::response`]): the section loads in
//! a gust over the 1 g trim are `L(t) = L_1g + L_gust(t) + sum_g (h_g * u_g)(t)`, affine in the
//! control histories `u_g`. So a peak is an epigraph, and the program is exact: its optimum is
//! what the best schedule achieves when the whole gust is known in advance (a preview ceiling,
//! not a controller: every row holds the clean response to the whole gust, and the outboard
//! stations, aft of the root's collocation point, act before the gust reaches them). It is
//! the least objective, hinge term included, over the schedules of this family (piecewise
//! linear on these knots, zero after `settle_s`) within C_defl, C_rate and C_loads; a causal
//! controller such as [`crate::gust::controller`]'s law, which C_loads do not constrain, is
//! not one of them, so no theorem orders the two; the best causal controller
//! ([`super::gla_causal`]) is the number that usually lies between them (on a common family
//! of schedules the preview bounds it; these knots are coarser, so it is observed, not owed).
//!
//! **Parameterisation: a degree-1 B-spline in time.** The paper describes the movables by a
//! B-spline over the span; here each spanwise control-point station (each control point with
//! free chordwise points) also follows a B-spline in time, of degree 1: a hat at each knot
//! ([`Schedule`]), the knots close while the gust is on the aircraft and further apart after it
//! ([`Knots`]). Degree 1 because every limit of a piecewise-linear
//! history holds everywhere exactly when it holds at the knots: C_defl (the HQ budgets of
//! Eq. 16, as for MLA) and the rate limit `|u_{k+1} - u_k| <= r h` (C_rate). A degree-2
//! spline would need conservative convex-hull rows for both.
//! The first and last knots are 0: the schedule starts from the trim when the gust front
//! reaches the aircraft's foremost panel (`t = 0`) and returns to it after the gust.
//!
//! **Rows.** The window is periodic and the knots lie on its samples, so the response to a
//! knot is that of a hat with the same distances to its neighbours at `t = 0`, shifted by the
//! knot's samples: one inverse FFT per station, channel and hat shape (close, the change, far)
//! gives every column ([`TransferFunctions::hat_response`]). The peak is taken over the
//! samples of the whole window: `|RBM(t_s)| <= r |RBM_clean|` and C_loads (`Fz`, `Mx`, `My`
//! within the clean limit-load envelope) at the monitoring stations (by default every station
//! of the envelope: a schedule that unloads the root may load the span outboard; a station's
//! columns are built only once one of its rows is taken in, and until then its histories come
//! from one forward response per round). Only the rows that bind are needed, so they are added
//! lazily: the program starts with the RBM rows at the knots and, after each solve, takes in
//! the rows of every local maximum of the violation over all the window's samples (and of
//! those nearly binding), until no sample breaks a row. The program solved last is the whole
//! program's optimum; it is what `--dump-problems` writes. After `[gla] max_rounds` rounds
//! (default [`DEFAULT_MAX_ROUNDS`]) a program whose optimum still breaks rows is reported
//! [`Status::NotConverged`] with how many and the worst, and carries no bound.
//!
//! [`Status::NotConverged`]: super::lp::Status::NotConverged
//!
//! **Hinge moment** (issue 34, §3). Each strip's hinge moment is a channel of the transfer
//! functions: its covered panels' unsteady pressures times their arms from the hinge line
//! (`coverage q A r`, as the steady Eqs. 11-12 weigh them), from the DLM tables' panel rows,
//! under the spec's `hinge_load` as in the steady problems: `total` counts the gust's, the
//! motion's and the control's pressures over the 1 g trim's; `control` only the control's own,
//! with its unsteady and elastic response (the control's columns: the caller drops the
//! channels' gust part, [`TransferFunctions::without_gust_part`]). The hinge term is
//! `MLA_WINGS * sum_j max_t |M_j(t)| / M_beta,max` (the strip-wise peak over every sample of
//! the window, both wings), with epigraph rows `|M_j(t_s)| <= t_j` taken in lazily as the RBM's
//! are (at most [`HINGE_ROWS_PER_ROUND`] per strip and round). A strip's hat columns are many
//! (every station, every knot), so they are kept only over the delays the schedule's span
//! needs (`Responses`), and its histories come from forward responses.
//!
//! **Convergence.** The knots set N. A schedule that cancels a gust must change as fast as the
//! gust does, so while the gust is on the aircraft the knots follow its length `2 H / V`
//! ([`DEFAULT_KNOTS_PER_GUST`] over it, never further apart than the spacing after it,
//! [`DEFAULT_KNOT_SPACING_S`]): one spacing for every gradient left the short gusts'
//! bounds unconverged (at 0.1 s, halving it moved the 9 m gust's peak RBM by 2 %). The defaults
//! are where doubling the knots over the gust, or halving the spacing after it, moves the
//! bound's peak RBM by under 0.5 % on the reference aircraft (docs/gla.md, "Convergence in N").
//!
//! **The envelope** ([`solve_worst`], `mode = "worst"`): the gusts' programs in one, each
//! with its own schedule, sharing the RBM epigraph (scaled by the largest clean increment of
//! them all) and the strips' hinge epigraphs; its lazy rows are taken in per gust. Clarabel
//! solves it unless `--lp-engine` names the simplex: a program of several gusts has several
//! times the rows and variables of one, and the simplex's pivots cost their product.

use super::affine::AffineModel;
use super::lp::{LpSolver, Solution};
use super::problem::{Chordwise, Weights};
use crate::gust::response::{ControlColumns, SECTIONS, Schedule, TransferFunctions};
use crate::trim::EnvelopeStation;

mod breaches;
mod program;
mod responses;
mod rounds;

pub(crate) use breaches::violation_peaks;
use rounds::solve_gusts;

/// The default knot spacing of the schedules [s] (module docs).
pub const DEFAULT_KNOT_SPACING_S: f64 = 0.1;

/// The default number of knots over a gust's length `2 H / V` while it is on the aircraft
/// (module docs, "Convergence").
pub const DEFAULT_KNOTS_PER_GUST: f64 = 4.0;

/// The default actuator rate [downwash per second]: 60 deg/s of a plain flap, whose downwash
/// follows its deflection one for one.
pub const DEFAULT_DOWNWASH_RATE_PER_S: f64 = 1.047;

/// Seconds the schedule may act after the gust has left the aircraft (the first bending
/// mode's rebound is within a period and a half of 1.3 Hz).
pub const DEFAULT_SETTLE_S: f64 = 1.5;

/// Rows added per round and channel, at most: the largest local maxima of the violation.
const ROWS_PER_ROUND: usize = 400;

/// Hinge rows added per round and strip, at most: a strip's history rings with many local
/// maxima, and its epigraph binds at one or two of them.
pub const HINGE_ROWS_PER_ROUND: usize = 4;

/// Rounds of adding rows before giving up (`[gla] max_rounds`): the last round's optimum then
/// has the status [`Status::NotConverged`], with the rows it still breaks.
///
/// [`Status::NotConverged`]: super::lp::Status::NotConverged
pub const DEFAULT_MAX_ROUNDS: usize = 40;

/// Once a channel has a broken row, its rows within this fraction of the epigraph `r` of
/// binding come in with it: the next solve would otherwise push them over one round at a time.
const NEAR: f64 = 0.1;

/// The same margin for C_loads, as a fraction of the envelope's bound.
const NEAR_LOADS: f64 = 1e-2;

/// A violation below this fraction of a row's scale is not one.
const VIOLATION: f64 = 1e-9;

/// Coefficients below this fraction of a row's largest are dropped (the periodic response's
/// round-off before a hat starts).
const DROP: f64 = 1e-12;

/// How the control points of a region are grouped into schedules.
#[derive(Debug, Clone, PartialEq)]
pub struct Stations {
    /// The schedule of each control point.
    pub of_point: Vec<usize>,
    pub count: usize,
}

impl Stations {
    /// One schedule per spanwise station (`Rigid`: its chordwise points alike) or per control
    /// point (`Free`).
    pub fn new(model: &AffineModel, chordwise: Chordwise) -> Self {
        let n = model.n_ctrl();
        let n_u = model.spline.n_ctrl_u();
        let group = match chordwise {
            Chordwise::Free => 1,
            Chordwise::Rigid => n_u,
        };
        Self {
            of_point: (0..n).map(|c| c / group).collect(),
            count: n / group,
        }
    }

    /// Each schedule's control input on the lattice's panels (`n_panels x count`): the sum
    /// of its control points' basis columns and rate terms (Eq. 7).
    pub fn controls(&self, model: &AffineModel, n_panels: usize) -> ControlColumns {
        ControlColumns::of_points(&model.basis, &model.panels, n_panels)
            .grouped(&self.of_point, self.count)
    }

    /// The tightest of each schedule's control points' budgets.
    pub fn budgets(&self, budgets: &[[f64; 2]]) -> Vec<[f64; 2]> {
        let mut out = vec![[f64::NEG_INFINITY, f64::INFINITY]; self.count];
        for (c, b) in budgets.iter().enumerate() {
            let g = &mut out[self.of_point[c]];
            g[0] = g[0].max(b[0]);
            g[1] = g[1].min(b[1]);
        }
        out
    }

    /// A schedule per control point from one per station (the control net's form).
    pub fn per_point(&self, schedule: &Schedule) -> Schedule {
        Schedule {
            times_s: schedule.times_s.clone(),
            values: self
                .of_point
                .iter()
                .map(|&g| schedule.values[g].clone())
                .collect(),
        }
    }
}

/// A monitored load: a history channel and its envelope bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Monitor {
    pub channel: usize,
    pub name: String,
    /// The 1 g trim's value.
    pub one_g: f64,
    pub bounds: [f64; 2],
}

/// The monitored loads of `stations` (indices of the starboard stations): `Fz`, `Mx` and
/// `My`, with the envelope's bounds and the 1 g values (three per station, as the channels).
pub fn monitors(
    stations: &[usize],
    envelope: &[EnvelopeStation],
    one_g_sections: &[f64],
) -> Vec<Monitor> {
    let mut out = Vec::new();
    for &s in stations {
        let e = &envelope[s];
        for (c, (name, bounds)) in [("Fz", &e.fz), ("Mx", &e.mx), ("My", &e.my)]
            .into_iter()
            .enumerate()
        {
            out.push(Monitor {
                channel: SECTIONS + 3 * s + c,
                name: format!("{name} at eta {:.3}", e.eta),
                one_g: one_g_sections[3 * s + c],
                bounds: [bounds[0].value, bounds[1].value],
            });
        }
    }
    out
}

/// A strip's hinge moment as a channel of the transfer functions (module docs, "Hinge
/// moment").
#[derive(Debug, Clone, PartialEq)]
pub struct HingeChannel {
    pub channel: usize,
    /// Mid-span of the strip [m].
    pub y_m: f64,
    /// The 1 g trim's moment [N m]; 0 when the hinge load is the control's own.
    pub one_g: f64,
}

/// Everything the GLA programs of one flight point share.
pub struct GlaPoint<'a> {
    /// Built with one control per schedule ([`Stations::controls`]).
    pub transfer: &'a TransferFunctions,
    pub stations: Stations,
    /// Per schedule, the C_defl interval (the HQ budgets of Eq. 16).
    pub budgets: Vec<[f64; 2]>,
    /// The starboard strips' hinge moments (the channel of strip `j` is the program's channel
    /// `1 + monitors.len() + j`, [`Self::strip_of`]).
    pub hinges: Vec<HingeChannel>,
    /// The root bending moment's channel and 1 g value.
    pub rbm_channel: usize,
    pub rbm_one_g: f64,
    /// C_loads.
    pub monitors: Vec<Monitor>,
    /// The scale of the hinge term (`M_beta,max`) [N m].
    pub hinge_scale_nm: f64,
    pub rate_per_s: f64,
    pub knot_spacing_s: f64,
    /// Knots over the gust's length `2 H / V` while it is on the aircraft ([`Knots`]).
    pub knots_per_gust: f64,
    pub settle_s: f64,
    pub weights: Weights,
    /// Rounds of lazy rows before the program is reported not converged.
    pub max_rounds: usize,
}

impl GlaPoint<'_> {
    /// The strip whose hinge moment is the program's channel `c` (0 the RBM, then the
    /// monitors, then the strips), if it is one.
    pub fn strip_of(&self, c: usize) -> Option<usize> {
        c.checked_sub(1 + self.monitors.len())
    }
}

/// One gust: its gradient and its signed design velocity (negative: a down gust).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gust {
    pub gradient_m: f64,
    pub amplitude_m_s: f64,
}

impl Gust {
    /// `"up"` or `"down"`.
    pub fn direction(&self) -> &'static str {
        if self.amplitude_m_s > 0.0 {
            "up"
        } else {
            "down"
        }
    }

    /// `H50 up`: the gust's name in the rows of a program of several gusts.
    pub fn name(&self) -> String {
        format!("H{} {}", self.gradient_m, self.direction())
    }

    /// `GLA H50 up`: the gust's name in program labels and statuses.
    pub fn label(&self) -> String {
        format!("GLA {}", self.name())
    }
}

/// The variables of a GLA program.
#[derive(Debug, Clone, PartialEq)]
pub struct GlaIndex {
    /// `u[g][k]` for the free knots `k = 1..knots - 1` of schedule g (knots 0 and `knots` are 0).
    pub first: usize,
    pub free_knots: usize,
    pub n_schedules: usize,
    pub rbm: usize,
    pub hinge: std::ops::Range<usize>,
}

impl GlaIndex {
    fn u(&self, g: usize, k: usize) -> usize {
        self.first + g * self.free_knots + (k - 1)
    }

    /// The schedule of a solution on knots `times_s`: every knot of every station, the fixed
    /// ends included.
    pub fn schedule(&self, x: &[f64], times_s: Vec<f64>) -> Schedule {
        Schedule {
            times_s,
            values: (0..self.n_schedules)
                .map(|g| {
                    let mut v = vec![0.0];
                    v.extend((1..=self.free_knots).map(|k| x[self.u(g, k)]));
                    v.push(0.0);
                    v
                })
                .collect(),
        }
    }
}

/// The outcome of one gust's program.
#[derive(Debug, Clone)]
pub struct GlaOutcome {
    pub gust: Gust,
    pub solution: Solution,
    /// The 1 g trim's root bending moment [N m].
    pub rbm_one_g_nm: f64,
    /// The clean aircraft's peak RBM: 1 g plus the largest `|dRBM|` over the window's
    /// samples, in the gust's direction [N m].
    pub rbm_clean_peak_nm: f64,
    /// The program's peak RBM: 1 g plus its epigraph `r |dRBM_clean|` in the gust's
    /// direction (an optimum's increments reach `r` with both signs, so the direction is the
    /// gust's, not a sample's) [N m], at an optimum.
    pub rbm_bound_peak_nm: Option<f64>,
    /// The schedule's peak RBM from a fresh forward response of the whole schedule
    /// ([`TransferFunctions::history_with`]): 1 g plus its largest `|dRBM|` in the gust's
    /// direction [N m].
    pub rbm_resimulated_peak_nm: Option<f64>,
    /// `MLA_WINGS sum_j max_t |M_j(t)|` of the schedule, from a fresh forward response [N m].
    pub hinge_peak_nm: Option<f64>,
    /// Per strip (the order of [`GlaPoint::hinges`]), `max_t |M_j(t)|`, clean and with the
    /// schedule (empty without an optimum) [N m].
    pub hinge_clean_peaks_nm: Vec<f64>,
    pub hinge_bound_peaks_nm: Vec<f64>,
    /// The objective's RBM term `w_rbm r` at an optimum (the rest is the hinge term's); the
    /// program's, shared by every gust in the `worst` mode.
    pub objective_rbm: Option<f64>,
    pub schedule: Option<Schedule>,
    /// `dRBM` over the 1 g trim at every sample of the window: clean, and with the schedule
    /// (from the forward response, empty without an optimum) [N m].
    pub clean_increments: Vec<f64>,
    pub bound_increments: Vec<f64>,
    /// The knots' spacings while the gust is on the aircraft and after it, and the sample
    /// step [s].
    pub spacings_s: [f64; 2],
    pub dt_s: f64,
    pub rounds: usize,
    /// The engine's pivots (the simplex) or iterations (clarabel) over every round.
    pub pivots: u64,
    /// The size of the program solved last.
    pub variables: usize,
    pub rows: usize,
    pub nonzeros: usize,
    pub seconds: f64,
}

impl GlaOutcome {
    /// The reduction of the peak RBM increment by a peak RBM `peak_nm` [%].
    pub fn reduction_pct(&self, peak_nm: f64) -> f64 {
        100.0
            * (1.0
                - (peak_nm - self.rbm_one_g_nm).abs()
                    / (self.rbm_clean_peak_nm - self.rbm_one_g_nm).abs())
    }
}

/// The knots of one gust's schedules, on its grid's samples: every `fine` samples while the
/// gust is on the aircraft (its front from the nose to the tail, plus its length), every
/// `coarse` samples after it, until `settle_s` past it. The fine spacing follows the gust: a
/// short gust is over in a few hundredths of a second, and a schedule that cancels it must
/// change as fast (docs/gla.md, "Convergence in N").
#[derive(Debug, Clone, PartialEq)]
pub struct Knots {
    /// Knot `k` at sample `at[k]`; the first and the last are fixed at the trim.
    pub at: Vec<usize>,
    pub dt_s: f64,
    /// The spacings while the gust is on the aircraft and after it [s].
    pub spacings_s: [f64; 2],
}

impl Knots {
    pub fn new(point: &GlaPoint, gust: &Gust) -> Self {
        let (_, dt) = point.transfer.grid(gust.gradient_m);
        let samples = |seconds: f64| ((seconds / dt).round() as usize).max(1);
        let coarse = samples(point.knot_spacing_s);
        let length_s = 2.0 * gust.gradient_m / point.transfer.speed_m_s;
        let fine = samples(length_s / point.knots_per_gust).min(coarse);
        let passage_s =
            (point.transfer.extent_m + 2.0 * gust.gradient_m) / point.transfer.speed_m_s;
        let on = (passage_s / (fine as f64 * dt)).ceil() as usize * fine;
        let end = ((passage_s + point.settle_s) / dt).ceil() as usize;
        let mut at: Vec<usize> = (0..=on).step_by(fine).collect();
        while at.len() < 3 || *at.last().unwrap_or(&0) < end {
            let last = *at.last().unwrap_or(&0);
            at.push(last + coarse);
        }
        Self {
            at,
            dt_s: dt,
            spacings_s: [fine as f64 * dt, coarse as f64 * dt],
        }
    }

    pub fn times_s(&self) -> Vec<f64> {
        self.at.iter().map(|&a| a as f64 * self.dt_s).collect()
    }

    /// Knot `k`'s distances to its neighbours in samples (`0 < k < last`).
    fn widths(&self, k: usize) -> [usize; 2] {
        [self.at[k] - self.at[k - 1], self.at[k + 1] - self.at[k]]
    }

    fn free(&self) -> usize {
        self.at.len() - 2
    }
}

/// The least peak RBM of one gust (module docs); `record` sees the program solved last.
pub fn solve(
    point: &GlaPoint,
    gust: Gust,
    record: impl FnMut(&LpSolver, &Solution),
) -> Result<GlaOutcome, String> {
    let mut outcomes = solve_gusts(point, &[gust], record)?;
    Ok(outcomes.remove(0))
}

/// The `worst` mode: one schedule per gust, all in one program whose objective is the
/// envelope's, `w_rbm max_gusts |dRBM| / max_gusts |dRBM_clean| + w_hinge sum_j max_gusts
/// max_t |M_j| / M_beta,max` (the actuator sized by its worst gust). Each gust's outcome holds
/// its own peak under its schedule; the envelope's is the largest of them. `record` sees the
/// program solved last.
pub fn solve_worst(
    point: &GlaPoint,
    gusts: &[Gust],
    record: impl FnMut(&LpSolver, &Solution),
) -> Result<Vec<GlaOutcome>, String> {
    if gusts.is_empty() {
        return Ok(Vec::new());
    }
    solve_gusts(point, gusts, record)
}

/// The largest magnitude of `values`.
pub fn largest_magnitude(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

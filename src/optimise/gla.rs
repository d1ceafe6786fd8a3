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
//! bound's peak RBM by under 0.5 % on the reference aircraft (README, "Convergence in N").
//!
//! **The envelope** ([`solve_worst`], `mode = "worst"`): the gusts' programs in one, each
//! with its own schedule, sharing the RBM epigraph (scaled by the largest clean increment of
//! them all) and the strips' hinge epigraphs; its lazy rows are taken in per gust. Clarabel
//! solves it unless `--lp-engine` names the simplex: a program of several gusts has several
//! times the rows and variables of one, and the simplex's pivots cost their product.

use super::affine::AffineModel;
use super::lp::{Engine, Family, Lp, LpSolver, Sense, Solution, Status, default_engine};
use super::problem::{Chordwise, HINGE_UNIT_NM, MLA_WINGS, Weights};
use crate::gust::response::{ControlColumns, SECTIONS, Schedule, TransferFunctions};
use crate::trim::EnvelopeStation;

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
/// change as fast (README, "Convergence in N").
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

/// The responses of the program's channels: the clean history and, once a channel has rows,
/// per schedule and hat shape (a knot's distances to its neighbours) the hat's at `t = 0`
/// (`hats[c][g][shape][m]`). A channel without rows needs no hats: its history under a
/// schedule is one forward response ([`Block::increments`]), so C_loads can watch every
/// station of the envelope and pay for the columns of the few that bind. A strip's hinge
/// channel keeps its hats only over the delays `-L..2 L` (`L` the last knot's sample), where
/// the rows of the schedule's span need them; a row later than that is evaluated from the
/// spectrum ([`TransferFunctions::hat_value`]), and its histories always come from forward
/// responses (module docs, "Hinge moment").
struct Responses {
    channels: Vec<usize>,
    clean: Vec<Vec<f64>>,
    hats: Vec<Option<Vec<Vec<Vec<f64>>>>>,
    /// Per channel: the delay of its hats' first entry (`-L` for a span, 0 for the window).
    first_delay: Vec<isize>,
    /// The first hinge channel, and the last knot's sample `L`.
    first_hinge: usize,
    last_knot: usize,
    /// The hat shapes' widths in samples.
    shapes: Vec<[usize; 2]>,
    /// Per free knot `k = 1..`, its shape and its sample (`[k - 1]`).
    shape: Vec<(usize, usize)>,
    samples: usize,
    gradient_m: f64,
    dt_s: f64,
}

impl Responses {
    fn new(point: &GlaPoint, gust: &Gust, knots: &Knots) -> Self {
        let mut channels = vec![point.rbm_channel];
        channels.extend(point.monitors.iter().map(|mo| mo.channel));
        channels.extend(point.hinges.iter().map(|h| h.channel));
        let clean =
            point
                .transfer
                .channels_with(gust.gradient_m, gust.amplitude_m_s, None, &channels);
        let mut shapes: Vec<[usize; 2]> = Vec::new();
        let shape = (1..=knots.free())
            .map(|k| {
                let w = knots.widths(k);
                let id = shapes.iter().position(|&s| s == w).unwrap_or_else(|| {
                    shapes.push(w);
                    shapes.len() - 1
                });
                (id, knots.at[k])
            })
            .collect();
        let mut responses = Self {
            samples: clean[0].len(),
            hats: vec![None; channels.len()],
            first_delay: vec![0; channels.len()],
            first_hinge: 1 + point.monitors.len(),
            last_knot: *knots.at.last().unwrap_or(&0),
            channels,
            clean,
            shapes,
            shape,
            gradient_m: gust.gradient_m,
            dt_s: knots.dt_s,
        };
        responses.ensure(point, 0);
        responses
    }

    fn is_hinge(&self, c: usize) -> bool {
        c >= self.first_hinge
    }

    /// Channel `c`'s hats, built the first time it takes rows.
    fn ensure(&mut self, point: &GlaPoint, c: usize) {
        if self.hats[c].is_some() {
            return;
        }
        let channel = self.channels[c];
        let dt_s = self.dt_s;
        let seconds = |w: [usize; 2]| w.map(|a| a as f64 * dt_s);
        let n = self.samples;
        let span = self.is_hinge(c).then(|| {
            let l = self.last_knot as isize;
            (-l, 3 * l.max(1))
        });
        self.first_delay[c] = span.map_or(0, |(first, _)| first);
        self.hats[c] = Some(
            (0..point.stations.count)
                .map(|g| {
                    self.shapes
                        .iter()
                        .map(|&w| {
                            let full = point.transfer.hat_response(
                                self.gradient_m,
                                g,
                                channel,
                                seconds(w),
                            );
                            match span {
                                None => full,
                                Some((first, len)) => (0..len)
                                    .map(|i| full[(first + i).rem_euclid(n as isize) as usize])
                                    .collect(),
                            }
                        })
                        .collect()
                })
                .collect(),
        );
    }

    /// Channel `c`'s hats (it has rows).
    fn hats(&self, c: usize) -> &[Vec<Vec<f64>>] {
        self.hats[c]
            .as_deref()
            .expect("a channel's hats are built before its first row")
    }

    /// Whether channel `c`'s histories come from its hats (the whole window's).
    fn watched(&self, c: usize) -> bool {
        self.hats[c].is_some() && !self.is_hinge(c)
    }

    /// The coefficients of channel `c` (index into `channels`) at sample `s` on the free knots.
    fn terms(
        &self,
        point: &GlaPoint,
        index: &GlaIndex,
        (c, s): (usize, usize),
        scale: f64,
    ) -> Vec<(usize, f64)> {
        let n = self.samples;
        let hats = self.hats(c);
        let first = self.first_delay[c];
        let mut terms = Vec::with_capacity(index.n_schedules * index.free_knots);
        for (g, hats) in hats.iter().enumerate().take(index.n_schedules) {
            for k in 1..=index.free_knots {
                let (shape, at) = self.shape[k - 1];
                let y = &hats[shape];
                let delay = (s as isize - at as isize).rem_euclid(n as isize);
                let value = if first == 0 {
                    y[delay as usize]
                } else {
                    let signed = s as isize - at as isize;
                    match usize::try_from(signed - first).ok().and_then(|i| y.get(i)) {
                        Some(&v) => v,
                        None => point.transfer.hat_value(
                            self.gradient_m,
                            g,
                            self.channels[c],
                            self.shapes[shape].map(|a| a as f64 * self.dt_s),
                            delay as usize,
                        ),
                    }
                };
                terms.push((index.u(g, k), value * scale));
            }
        }
        let largest = terms.iter().fold(0.0_f64, |a, (_, v)| a.max(v.abs()));
        terms.retain(|(_, v)| v.abs() > DROP * largest);
        terms
    }

    /// Channel `c`'s increment over the clean history at every sample, for the knot values
    /// `x`, from its hats (the whole window's): the program's own columns.
    fn controlled(&self, index: &GlaIndex, c: usize, x: &[f64]) -> Vec<f64> {
        let n = self.samples;
        let hats = self.hats(c);
        let mut y = self.clean[c].clone();
        for (g, hats) in hats.iter().enumerate().take(index.n_schedules) {
            for k in 1..=index.free_knots {
                let u = x[index.u(g, k)];
                if u == 0.0 {
                    continue;
                }
                let (shape, at) = self.shape[k - 1];
                let hat = &hats[shape];
                let shift = at % n;
                for (s, v) in y.iter_mut().enumerate() {
                    *v += u * hat[(s + n - shift) % n];
                }
            }
        }
        y
    }
}

/// One gust's part of a program: its knots, its channels' responses, its variables and the
/// samples whose rows are in.
struct Block {
    gust: Gust,
    knots: Knots,
    responses: Responses,
    index: GlaIndex,
    /// The largest `|dRBM|` of the clean aircraft in this gust [N m].
    clean_increment: f64,
    /// Prefixes its rows' labels in a program of several gusts.
    tag: String,
    active: std::collections::HashSet<(usize, usize)>,
}

/// The program of `gusts` sharing the RBM epigraph and the strips' hinge epigraphs (one gust:
/// its own program; several: the envelope's, [`solve_worst`]), with C_defl, C_rate and the hinge
/// rows of each gust and its first RBM rows: at every knot, half-way between knots and at the
/// clean peak. The RBM rows are scaled by the largest clean increment of all the gusts.
fn program(point: &GlaPoint, gusts: &[Gust]) -> (Lp, Vec<Block>, f64) {
    let mut lp = Lp::default();
    let n_g = point.stations.count;
    let several = gusts.len() > 1;
    let mut parts = Vec::with_capacity(gusts.len());
    for (b, &gust) in gusts.iter().enumerate() {
        let knots = Knots::new(point, &gust);
        let responses = Responses::new(point, &gust, &knots);
        let first = lp.variables.len();
        let tag = if several {
            format!("[{b}]")
        } else {
            String::new()
        };
        for g in 0..n_g {
            for k in 1..=knots.free() {
                lp.variable(format!("u{tag}[{g}][{k}]"), 0.0);
            }
        }
        parts.push((gust, knots, responses, first));
    }
    let rbm = lp.variable("rbm_ratio", point.weights.rbm);
    let n_strips = point.hinges.len();
    let hinge_cost = point.weights.hinge * MLA_WINGS * HINGE_UNIT_NM / point.hinge_scale_nm;
    let hinge_start = lp.variables.len();
    for j in 0..n_strips {
        lp.variable(format!("t[{j}]"), hinge_cost);
    }
    // The strips' rows come in lazily; until one does, its epigraph is only non-negative.
    for j in 0..n_strips {
        lp.push(
            Sense::AtMost,
            vec![(hinge_start + j, -1.0)],
            0.0,
            Family::Epigraph,
            format!("t[{j}] >= 0"),
        );
    }
    let scale = parts
        .iter()
        .map(|p| largest_magnitude(&p.2.clean[0]))
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let blocks = parts
        .into_iter()
        .map(|(gust, knots, responses, first)| {
            let index = GlaIndex {
                first,
                free_knots: knots.free(),
                n_schedules: n_g,
                rbm,
                hinge: hinge_start..hinge_start + n_strips,
            };
            let mut block = Block {
                gust,
                clean_increment: largest_magnitude(&responses.clean[0]),
                tag: if several {
                    format!("{}: ", gust.name())
                } else {
                    String::new()
                },
                knots,
                responses,
                index,
                active: std::collections::HashSet::new(),
            };
            block.static_rows(&mut lp, point);
            let clean = &block.responses.clean[0];
            let clean_peak = (0..clean.len())
                .max_by(|&a, &b| clean[a].abs().total_cmp(&clean[b].abs()))
                .unwrap_or(0);
            // Every knot and every half-way point, the last knot and half a step past it too
            // (the schedule's end, where the structure is still moving).
            let at = &block.knots.at;
            let last = at[at.len() - 1];
            let past = last + (last - at[at.len() - 2]) / 2;
            let start: Vec<(usize, usize)> = at
                .windows(2)
                .flat_map(|w| [w[0], (w[0] + w[1]) / 2])
                .chain([last, past, clean_peak])
                .map(|s| (0, s % block.responses.samples))
                .collect();
            block.take_in(&mut lp, point, &start, scale);
            block
        })
        .collect();
    (lp, blocks, scale)
}

impl Block {
    /// C_defl and C_rate.
    fn static_rows(&self, lp: &mut Lp, point: &GlaPoint) {
        let (index, knots, tag) = (&self.index, &self.knots, &self.tag);
        for g in 0..index.n_schedules {
            let [lo, hi] = point.budgets[g];
            for k in 1..=index.free_knots {
                lp.push_range(
                    vec![(index.u(g, k), 1.0)],
                    [lo, hi],
                    Family::Deflection,
                    &format!("{tag}budget station {g} knot {k}"),
                );
            }
            for k in 0..=index.free_knots {
                let step = point.rate_per_s * (knots.at[k + 1] - knots.at[k]) as f64 * knots.dt_s;
                let mut terms = Vec::with_capacity(2);
                if k < index.free_knots {
                    terms.push((index.u(g, k + 1), 1.0));
                }
                if k >= 1 {
                    terms.push((index.u(g, k), -1.0));
                }
                lp.push_range(
                    terms,
                    [-step, step],
                    Family::Rate,
                    &format!("{tag}rate station {g} knots {k}-{}", k + 1),
                );
            }
        }
    }

    /// The histories of the program's channels `cs` (indices into its channels) under
    /// `schedule`, from one forward response each.
    fn forward(&self, point: &GlaPoint, schedule: &Schedule, cs: &[usize]) -> Vec<Vec<f64>> {
        let channels: Vec<usize> = cs.iter().map(|&c| self.responses.channels[c]).collect();
        point.transfer.channels_with(
            self.gust.gradient_m,
            self.gust.amplitude_m_s,
            Some(schedule),
            &channels,
        )
    }

    /// The rows of every `(channel, sample)` of `keys` not yet in.
    fn take_in(&mut self, lp: &mut Lp, point: &GlaPoint, keys: &[(usize, usize)], rbm_scale: f64) {
        let dt = self.knots.dt_s;
        for &key in keys {
            if self.active.insert(key) {
                self.responses.ensure(point, key.0);
                sample_rows(lp, point, self, key, rbm_scale, dt);
            }
        }
    }

    /// Every channel's increment over the 1 g trim at every sample for the knot values `x`:
    /// from the hats where a channel has rows (what the program sees), and from one forward
    /// response of the schedule for the channels without (the same history to round-off).
    fn increments(&self, point: &GlaPoint, x: &[f64]) -> Vec<Vec<f64>> {
        let responses = &self.responses;
        let unwatched: Vec<usize> = (0..responses.channels.len())
            .filter(|&c| !responses.watched(c))
            .collect();
        let mut forward = if unwatched.is_empty() {
            Vec::new()
        } else {
            let schedule = self.index.schedule(x, self.knots.times_s());
            self.forward(point, &schedule, &unwatched)
        }
        .into_iter();
        (0..responses.channels.len())
            .map(|c| {
                if responses.watched(c) {
                    responses.controlled(&self.index, c, x)
                } else {
                    forward.next().unwrap_or_default()
                }
            })
            .collect()
    }
}

/// The rows one sample of one channel adds: the RBM epigraph (channel 0) or C_loads.
fn sample_rows(
    lp: &mut Lp,
    point: &GlaPoint,
    block: &Block,
    (c, s): (usize, usize),
    rbm_scale: f64,
    dt: f64,
) {
    let (responses, index, tag) = (&block.responses, &block.index, &block.tag);
    let clean = responses.clean[c][s];
    let time = s as f64 * dt;
    if c == 0 {
        let base = clean / rbm_scale;
        let terms = responses.terms(point, index, (0, s), 1.0 / rbm_scale);
        for sign in [1.0, -1.0] {
            let mut row: Vec<(usize, f64)> = terms.iter().map(|&(v, a)| (v, sign * a)).collect();
            row.push((index.rbm, -1.0));
            lp.push(
                Sense::AtMost,
                row,
                -sign * base,
                Family::Epigraph,
                format!("{tag}|RBM| / |RBM_clean| at t {time:.4} s"),
            );
        }
    } else if point.strip_of(c).is_none() {
        let monitor = &point.monitors[c - 1];
        let base = monitor.one_g + clean;
        let [lo, hi] = monitor.bounds;
        lp.push_range(
            responses.terms(point, index, (c, s), 1.0),
            [lo - base, hi - base],
            Family::Loads,
            &format!("{tag}{} - clean part at t {time:.4} s", monitor.name),
        );
    } else {
        let j = point.strip_of(c).expect("a strip's channel");
        let base = point.hinges[j].one_g + clean;
        let terms = responses.terms(point, index, (c, s), 1.0);
        for sign in [1.0, -1.0] {
            let mut row: Vec<(usize, f64)> = terms.iter().map(|&(v, a)| (v, sign * a)).collect();
            row.push((index.hinge.start + j, -HINGE_UNIT_NM));
            lp.push(
                Sense::AtMost,
                row,
                -sign * base,
                Family::Epigraph,
                format!("{tag}|M_strip {j}| at t {time:.4} s"),
            );
        }
    }
}

/// The scale of a strip's hinge rows: its share of `M_beta,max` [N m].
fn hinge_row_scale(point: &GlaPoint) -> f64 {
    (point.hinge_scale_nm / (MLA_WINGS * point.hinges.len().max(1) as f64)).max(1.0)
}

/// Channel `c`'s violation of its rows at every sample of the window, for its increments `y`
/// under the knot values `x`, as a fraction of the row's scale (the RBM epigraph's
/// `|dRBM_clean|`, or the envelope's larger bound): positive where `x` breaks the row.
fn violation(
    point: &GlaPoint,
    index: &GlaIndex,
    c: usize,
    y: &[f64],
    x: &[f64],
    rbm_scale: f64,
) -> Vec<f64> {
    if c == 0 {
        let r = x[index.rbm];
        y.iter().map(|v| v.abs() / rbm_scale - r).collect()
    } else if point.strip_of(c).is_some() {
        let j = point.strip_of(c).expect("a strip's channel");
        let (one_g, t) = (
            point.hinges[j].one_g,
            x[index.hinge.start + j] * HINGE_UNIT_NM,
        );
        let scale = hinge_row_scale(point);
        y.iter().map(|v| ((one_g + v).abs() - t) / scale).collect()
    } else {
        let m = &point.monitors[c - 1];
        let scale = m.bounds[0].abs().max(m.bounds[1].abs()).max(1.0);
        y.iter()
            .map(|v| {
                let total = m.one_g + v;
                (total - m.bounds[1]).max(m.bounds[0] - total) / scale
            })
            .collect()
    }
}

/// The samples of each channel whose rows `x` breaks: the largest local maxima of the
/// violation, at most [`ROWS_PER_ROUND`] per channel and side; with them, in a channel that has
/// any, the local maxima within [`NEAR`] of binding (on the reference aircraft's 50 m gust at
/// flight point 8 this took 7 rounds instead of 9). Nothing when no row is broken.
fn broken(point: &GlaPoint, block: &Block, x: &[f64], rbm_scale: f64) -> Vec<(usize, usize)> {
    let (index, active) = (&block.index, &block.active);
    let mut out = Vec::new();
    for (c, y) in block.increments(point, x).iter().enumerate() {
        if point.strip_of(c).is_some() && point.weights.hinge == 0.0 {
            // Without a hinge term a strip's epigraph is free: its rows would bind nothing.
            continue;
        }
        let violation = violation(point, index, c, y, x, rbm_scale);
        // A strip's epigraph binds at its one largest sample: no near rows.
        let near = if c == 0 {
            -NEAR * x[index.rbm]
        } else if point.strip_of(c).is_some() {
            0.0
        } else {
            -NEAR_LOADS
        };
        let peaks = violation_peaks(&violation, near, |s| active.contains(&(c, s)));
        let most = if point.strip_of(c).is_some() {
            HINGE_ROWS_PER_ROUND
        } else {
            ROWS_PER_ROUND
        };
        out.extend(peaks.into_iter().take(most).map(|(_, s)| (c, s)));
    }
    out
}

/// The local maxima of a periodic `violation` above `near` (or [`VIOLATION`]) at samples not
/// `taken`, the largest first; none when no sample breaks its row by more than [`VIOLATION`].
pub(crate) fn violation_peaks(
    violation: &[f64],
    near: f64,
    taken: impl Fn(usize) -> bool,
) -> Vec<(f64, usize)> {
    let n = violation.len();
    let mut peaks: Vec<(f64, usize)> = (0..n)
        .filter(|&s| {
            let v = violation[s];
            v > near.min(VIOLATION)
                && v >= violation[(s + n - 1) % n]
                && v >= violation[(s + 1) % n]
                && !taken(s)
        })
        .map(|s| (violation[s], s))
        .collect();
    if !peaks.iter().any(|(v, _)| *v > VIOLATION) {
        return Vec::new();
    }
    peaks.sort_by(|a, b| b.0.total_cmp(&a.0));
    peaks
}

/// Every row outside the program that `x` breaks, over all the window's samples of every
/// channel (not only the local maxima [`broken`] takes in): how many, and the worst violation
/// as a fraction of its row's scale.
fn breaches(point: &GlaPoint, block: &Block, x: &[f64], rbm_scale: f64) -> (usize, f64) {
    let mut count = 0;
    let mut worst = 0.0_f64;
    for (c, y) in block.increments(point, x).iter().enumerate() {
        if point.strip_of(c).is_some() && point.weights.hinge == 0.0 {
            continue;
        }
        let violations = violation(point, &block.index, c, y, x, rbm_scale);
        for (s, v) in violations.into_iter().enumerate() {
            // A row in the program holds to the solver's tolerance, not to VIOLATION.
            if v > VIOLATION && !block.active.contains(&(c, s)) {
                count += 1;
                worst = worst.max(v);
            }
        }
    }
    (count, worst)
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

fn solve_gusts(
    point: &GlaPoint,
    gusts: &[Gust],
    mut record: impl FnMut(&LpSolver, &Solution),
) -> Result<Vec<GlaOutcome>, String> {
    let clock = std::time::Instant::now();
    let (mut lp, mut blocks, rbm_scale) = program(point, gusts);
    let mut rounds = 0;
    let mut pivots = 0u64;
    // One solver for every round: the simplex takes each round's new rows as cuts from the
    // last round's basis. The envelope of several gusts goes to clarabel unless the user
    // named an engine: at flight point 8, 50 m up and down (513 variables, 10318 rows at the
    // end), the simplex took 46 s over its rounds against clarabel's 22.6 s, as its pivots
    // each cost in proportion to rows times variables; one gust's program (293 variables,
    // 4156 rows) is the other way round, 3.4-3.7 s against 6.1-6.5 s (`bench gla`).
    let engine = match default_engine() {
        Engine::Auto if gusts.len() > 1 => Engine::InteriorPoint,
        named => named,
    };
    let mut solver = LpSolver::with_engine(lp.clone(), engine)?.cold_by_simplex();
    let solution = loop {
        rounds += 1;
        let seen = solver.lp().rows.len();
        solver.add_rows(&lp.rows[seen..]);
        let solution = solver.solve();
        pivots += u64::from(solution.iterations);
        // A round that stops just short of clarabel's tolerances (`AlmostSolved`, refused by
        // the checks) is near its optimum: the rows its iterate breaks are the ones the next
        // round needs anyway, and that round is another program (on the reference aircraft,
        // 1 of 160 first attempts at flight point 2, 9 m up).
        let nearly = solution.solver_status == "AlmostSolved";
        if !(solution.is_optimal() || nearly) {
            break solution;
        }
        if rounds >= point.max_rounds {
            // The same test as a round's (`broken`), so a program whose last allowed round
            // converges is optimal; a round that stopped short of the solver's tolerances
            // keeps its own status.
            let mut solution = solution;
            let open = blocks
                .iter()
                .any(|block| !broken(point, block, &solution.x, rbm_scale).is_empty());
            if solution.is_optimal() && open {
                let (mut count, mut worst) = (0, 0.0_f64);
                for block in &blocks {
                    let (n, w) = breaches(point, block, &solution.x, rbm_scale);
                    count += n;
                    worst = worst.max(w);
                }
                solution.status = Status::NotConverged {
                    broken: count,
                    worst,
                };
            }
            break solution;
        }
        let mut added = false;
        for block in &mut blocks {
            let more = broken(point, block, &solution.x, rbm_scale);
            added |= !more.is_empty();
            block.take_in(&mut lp, point, &more, rbm_scale);
        }
        if !added {
            break solution;
        }
    };
    record(&solver, &solution);
    let nonzeros = lp.rows.iter().map(|r| r.coefficients.len()).sum();
    let seconds = clock.elapsed().as_secs_f64();
    let several = blocks.len() > 1;
    Ok(blocks
        .into_iter()
        .map(|block| {
            let gust = block.gust;
            let direction = gust.amplitude_m_s.signum();
            let mut outcome = GlaOutcome {
                gust,
                rbm_one_g_nm: point.rbm_one_g,
                rbm_clean_peak_nm: point.rbm_one_g + direction * block.clean_increment,
                rbm_bound_peak_nm: None,
                rbm_resimulated_peak_nm: None,
                hinge_peak_nm: None,
                hinge_clean_peaks_nm: Vec::new(),
                hinge_bound_peaks_nm: Vec::new(),
                objective_rbm: None,
                schedule: None,
                clean_increments: block.responses.clean[0].clone(),
                bound_increments: Vec::new(),
                spacings_s: block.knots.spacings_s,
                dt_s: block.knots.dt_s,
                rounds,
                pivots,
                variables: lp.variables.len(),
                rows: lp.rows.len(),
                nonzeros,
                seconds,
                solution: solution.clone(),
            };
            let first_hinge = 1 + point.monitors.len();
            let hinge_peaks = |increments: &[Vec<f64>]| -> Vec<f64> {
                point
                    .hinges
                    .iter()
                    .zip(increments)
                    .map(|(h, y)| y.iter().fold(0.0_f64, |m, v| m.max((h.one_g + v).abs())))
                    .collect()
            };
            outcome.hinge_clean_peaks_nm = hinge_peaks(&block.responses.clean[first_hinge..]);
            if solution.is_optimal() {
                let x = &solution.x;
                let schedule = block.index.schedule(x, block.knots.times_s());
                let mut cs: Vec<usize> = vec![0];
                cs.extend(first_hinge..first_hinge + point.hinges.len());
                let mut forward = block.forward(point, &schedule, &cs);
                let hinge_increments = forward.split_off(1);
                let forward = forward.remove(0);
                // Alone, the gust's peak is the epigraph; among several, only the worst
                // gust's is, and each gust's own is its largest sample on the program's
                // columns.
                let peak = if several {
                    largest_magnitude(&block.responses.controlled(&block.index, 0, x))
                } else {
                    x[block.index.rbm] * rbm_scale
                };
                outcome.rbm_bound_peak_nm = Some(point.rbm_one_g + direction * peak);
                outcome.objective_rbm = Some(point.weights.rbm * x[block.index.rbm]);
                outcome.rbm_resimulated_peak_nm =
                    Some(point.rbm_one_g + direction * largest_magnitude(&forward));
                outcome.bound_increments = forward;
                outcome.hinge_bound_peaks_nm = hinge_peaks(&hinge_increments);
                outcome.hinge_peak_nm =
                    Some(MLA_WINGS * outcome.hinge_bound_peaks_nm.iter().sum::<f64>());
                outcome.schedule = Some(schedule);
            }
            outcome
        })
        .collect())
}

/// The largest magnitude of `values`.
pub fn largest_magnitude(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

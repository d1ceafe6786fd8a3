//! The best causal linear gust load alleviation controller of a region from named sensors, as
//! one exact LP per flight point (issue 34, §1).
//!
//! **Why it is an LP: the Youla parameterisation.** The open-loop aircraft is stable from its
//! controls to what its sensors and loads read (accelerations, the vane's angle, section
//! loads: the free plunge's integrator is in none of them), so every stabilising controller
//! `u = K y` is `K = Q (I + P_yu Q)^-1` for a stable `Q`, and the closed loop is then affine
//! in `Q`: the controller sees the innovation `e = y - P_yu u = P_yw w`, which is the sensors'
//! open-loop response to the gust, `u = Q e`, and every output is
//! `z = P_zw w + P_zu Q P_yw w`. So peaks, limits and the hinge term are linear rows in `Q`.
//!
//! **The controller family.** `Q` is a digital FIR filter: `n_taps` matrices `Q_k` (controls x
//! sensors) at delays `k D`, `D` the tap spacing as a whole number of the window's samples
//! (`tap_spacing_s` rounded; the spacing used is reported). The command's samples are
//! `u_n = sum_k Q_k e(t_{n-1} - k D)`: one sample's computation delay, so that `u_n` is known
//! at `t_{n-1}`, and between samples the command is linear (a first-order hold). An optional
//! first-order actuator lag `1 / (1 + s / (2 pi f_a))` (`actuator_bandwidth_hz`) turns the
//! command into the movable's downwash. The command is then exactly a schedule of the preview
//! family with a hat at every sample, which is what the nesting test needs: on that family the
//! preview ceiling can never be beaten by a causal controller.
//!
//! **One controller for every gust.** The rows hold for every gust of the `[gla]` table (each
//! gradient, both signs) at once, with the same taps, so no gust is known in advance. The
//! objective is the preview's envelope (`mode = "worst"`, [`super::gla::solve_worst`]):
//! `w_rbm r + w_hinge MLA_WINGS sum_j t_j HINGE_UNIT / M_beta,max`, `|dRBM_i(t_n)| <= r S` with
//! `S` the largest clean increment of all the gusts, and `|M_j| <= t_j` over every gust.
//!
//! **The rows**, at every sample of every gust, taken in lazily as in the preview program (the
//! local maxima of each family's violation, until none is broken or `max_rounds` is reached,
//! then [`Status::NotConverged`]): the RBM epigraph; C_loads at every monitored station;
//! C_defl and C_rate on the command's samples (a first-order lag's output is a convex
//! combination of its input's past, so its downwash and rate stay within the command's
//! bounds); and the strips' hinge moments, outputs of the plant like the RBM (the whole
//! unsteady pressure on each strip's movable panels, [`super::gla`]'s "Hinge moment": under
//! `hinge_load = "control"` the transfer functions' hinge channels carry no gust part,
//! [`TransferFunctions::without_gust_part`], so the program counts the control's own load
//! through `P_zu Q P_yw w` alone).
//!
//! **Checks** ([`CausalOutcome`]): the realised controller `K` closed around the open-loop
//! transfer functions per bin, `y = (I - P_yu K)^-1 P_yw w`, a path that never forms the
//! affine map in `Q`, re-simulates every gust's peak; the loop's margins come from the least
//! singular value of the return difference `I - P_yu K` over the bins (a disk margin).

use super::gla::{Gust, HingeChannel, Monitor, largest_magnitude, violation_peaks};
use super::lp::{Family, Lp, LpSolver, Sense, Solution, Status, default_engine};
use super::problem::{HINGE_UNIT_NM, MLA_WINGS, Weights};
use crate::gust::response::{TransferFunctions, gust_spectrum, hat_spectrum, synthesise};
use faer::{Mat, c64};
use std::collections::HashSet;
use std::f64::consts::TAU;

/// Default taps of the FIR filter.
pub const DEFAULT_TAPS: usize = 24;

/// Default tap spacing [s]: 24 taps at 0.03 s remember 0.72 s, about one period of the wing's
/// first bending mode on the reference aircraft.
pub const DEFAULT_TAP_SPACING_S: f64 = 0.03;

/// Rows taken in per round, family and gust, at most, and per round in all (the most broken
/// first): each row is dense in the taps, so a round that takes in every local maximum of a
/// first guess's violation is a program many times the size of the converged one.
const ROWS_PER_FAMILY: usize = 3;
const ROWS_PER_ROUND: usize = 1500;

/// A violation below this fraction of a row's scale is not one.
const VIOLATION: f64 = 1e-9;

/// Rows within this fraction of the RBM epigraph come in with a broken one.
const NEAR: f64 = 0.05;

/// A stable plant on the bins of a periodic window: outputs (0 the objective's, the root
/// bending moment; then the monitored loads) and sensors, from the gust (per unit `W(omega)`)
/// and from each control, `[channel][bin]` and `[channel][control][bin]`.
#[derive(Debug, Clone)]
pub struct Plant {
    pub window_s: f64,
    pub samples: usize,
    pub speed_m_s: f64,
    pub omega: Vec<f64>,
    pub output_gust: Vec<Vec<c64>>,
    pub output_control: Vec<Vec<Vec<c64>>>,
    pub sensor_gust: Vec<Vec<c64>>,
    pub sensor_control: Vec<Vec<Vec<c64>>>,
}

impl CausalProblem<'_> {
    /// The strip whose hinge moment is the plant's output `c`, if it is one.
    fn strip_of(&self, c: usize) -> Option<usize> {
        c.checked_sub(1 + self.monitors.len())
    }
}

impl Plant {
    /// The plant of `transfer` (built with sensors) with outputs `channels`, on the sample
    /// grid of its shortest gust `gradient_m`.
    pub fn of_transfer(transfer: &TransferFunctions, channels: &[usize], gradient_m: f64) -> Self {
        let bins = transfer.omega.len();
        let controls = transfer.n_controls();
        let of = |f: &dyn Fn(usize) -> c64| (0..bins).map(f).collect::<Vec<c64>>();
        Self {
            window_s: transfer.window_s,
            samples: transfer.grid(gradient_m).0,
            speed_m_s: transfer.speed_m_s,
            omega: transfer.omega.clone(),
            output_gust: channels
                .iter()
                .map(|&c| of(&|b| transfer.at(c, b)))
                .collect(),
            output_control: channels
                .iter()
                .map(|&c| {
                    (0..controls)
                        .map(|g| of(&|b| transfer.control_at(g, c, b)))
                        .collect()
                })
                .collect(),
            sensor_gust: (0..transfer.n_sensors())
                .map(|s| of(&|b| transfer.sensor_at(s, b)))
                .collect(),
            sensor_control: (0..transfer.n_sensors())
                .map(|s| {
                    (0..controls)
                        .map(|g| of(&|b| transfer.sensor_control_at(g, s, b)))
                        .collect()
                })
                .collect(),
        }
    }

    pub fn n_controls(&self) -> usize {
        self.output_control.first().map_or(0, Vec::len)
    }

    pub fn n_sensors(&self) -> usize {
        self.sensor_gust.len()
    }

    pub fn dt_s(&self) -> f64 {
        self.window_s / self.samples as f64
    }

    /// `exp(-i omega_b n dt)` on the bin's exact frequency (bin 0's evaluation point is only
    /// near 0, and a shift of the periodic samples leaves the mean as it is).
    fn shift(&self, b: usize, samples: usize) -> c64 {
        let phase = -TAU * (b * samples) as f64 / self.samples as f64;
        c64::new(phase.cos(), phase.sin())
    }
}

/// The controller family (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    pub n_taps: usize,
    pub tap_spacing_s: f64,
    pub actuator_bandwidth_hz: Option<f64>,
}

/// Everything the causal program of one flight point needs.
pub struct CausalProblem<'a> {
    pub plant: &'a Plant,
    pub gusts: Vec<Gust>,
    pub rbm_one_g: f64,
    /// C_loads: monitor `i` is the plant's output `i + 1`.
    pub monitors: Vec<Monitor>,
    /// Per control, the C_defl interval.
    pub budgets: Vec<[f64; 2]>,
    pub rate_per_s: f64,
    /// The strips' hinge moments: strip `j` is the plant's output `1 + monitors.len() + j`
    /// ([`Self::strip_of`]).
    pub hinges: Vec<HingeChannel>,
    pub hinge_scale_nm: f64,
    pub weights: Weights,
    pub design: Design,
    pub max_rounds: usize,
}

/// What the causal program gives.
#[derive(Debug, Clone)]
pub struct CausalOutcome {
    pub solution: Solution,
    /// The taps `q[control][sensor][tap]` at an optimum.
    pub taps: Option<Vec<Vec<Vec<f64>>>>,
    /// The spacing used, a whole number of samples [s].
    pub tap_spacing_s: f64,
    pub dt_s: f64,
    /// Per gust: 1 g plus the largest `|dRBM|` in the gust's direction, clean and closed-loop
    /// (from the program's columns) [N m].
    pub rbm_clean_peak_nm: Vec<f64>,
    pub rbm_causal_peak_nm: Vec<Option<f64>>,
    /// `MLA_WINGS sum_j max_{gusts, t} |M_j|` of the command [N m].
    pub hinge_peak_nm: Option<f64>,
    pub rounds: usize,
    pub variables: usize,
    pub rows: usize,
    pub seconds: f64,
}

/// A row family of one gust at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Key {
    /// Plant output `c` (0: the RBM epigraph; then C_loads).
    Output(usize),
    Budget(usize),
    Rate(usize),
}

/// One gradient's signals at unit amplitude on the grid: the sensors' innovation samples, the
/// outputs' clean samples, and, per output once it has rows, the response of each
/// `(control, sensor)` pair's first tap.
struct Signals {
    gradient_m: f64,
    innovation: Vec<Vec<f64>>,
    clean: Vec<Vec<f64>>,
    columns: Vec<Option<Vec<Vec<f64>>>>,
    spectrum: Vec<c64>,
}

/// The program's variables: the taps, then the RBM ratio, then the strips' hinge epigraphs.
struct Index {
    n_sensors: usize,
    n_taps: usize,
    rbm: usize,
    hinge: usize,
}

impl Index {
    fn tap(&self, g: usize, s: usize, k: usize) -> usize {
        (g * self.n_sensors + s) * self.n_taps + k
    }
}

struct Program<'a> {
    problem: &'a CausalProblem<'a>,
    index: Index,
    step: usize,
    /// The command's spectrum per unit of a first tap's input: the hold, the delay, the lag.
    hold: Vec<c64>,
    signals: Vec<Signals>,
    /// Per gust: its gradient's signals and its amplitude.
    of_gust: Vec<(usize, f64)>,
    scale: f64,
    /// Per sensor, its innovation's largest magnitude over the gusts: the taps are solved per
    /// unit of it, so that a vane's radians and an accelerometer's g weigh alike in the
    /// program (a tap's physical value is the variable over this).
    sensor_scale: Vec<f64>,
    active: Vec<HashSet<(Key, usize)>>,
}

impl<'a> Program<'a> {
    fn new(problem: &'a CausalProblem<'a>) -> Self {
        let plant = problem.plant;
        let dt = plant.dt_s();
        let step = ((problem.design.tap_spacing_s / dt).round() as usize).max(1);
        let hold: Vec<c64> = (0..plant.omega.len())
            .map(|b| {
                let w = plant.omega[b];
                let lag = problem
                    .design
                    .actuator_bandwidth_hz
                    .map_or(c64::new(1.0, 0.0), |f| {
                        c64::new(1.0, 0.0) / c64::new(1.0, w / (TAU * f))
                    });
                hat_spectrum(w, dt, dt) / dt * plant.shift(b, 1) * lag
            })
            .collect();
        let mut signals: Vec<Signals> = Vec::new();
        let mut of_gust = Vec::new();
        for gust in &problem.gusts {
            let at = match signals.iter().position(|s| s.gradient_m == gust.gradient_m) {
                Some(i) => i,
                None => {
                    signals.push(Signals::new(plant, gust.gradient_m));
                    signals.len() - 1
                }
            };
            of_gust.push((at, gust.amplitude_m_s));
        }
        let scale = of_gust
            .iter()
            .map(|&(i, a)| a.abs() * largest_magnitude(&signals[i].clean[0]))
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let mut sensor_scale: Vec<f64> = (0..plant.n_sensors())
            .map(|s| {
                of_gust
                    .iter()
                    .map(|&(i, a)| a.abs() * largest_magnitude(&signals[i].innovation[s]))
                    .fold(0.0, f64::max)
            })
            .collect();
        // A sensor that reads (next to) nothing in these gusts leaves its taps free of cost and
        // of effect: scaled by the others' largest, they stay where the solver puts them
        // instead of being divided by round-off.
        let floor = 1e-12 * sensor_scale.iter().copied().fold(0.0, f64::max);
        for v in &mut sensor_scale {
            *v = v.max(floor).max(f64::MIN_POSITIVE);
        }
        let index = Index {
            n_sensors: plant.n_sensors(),
            n_taps: problem.design.n_taps,
            rbm: plant.n_controls() * plant.n_sensors() * problem.design.n_taps,
            hinge: plant.n_controls() * plant.n_sensors() * problem.design.n_taps + 1,
        };
        Self {
            problem,
            index,
            step,
            hold,
            signals,
            scale,
            sensor_scale,
            active: vec![HashSet::new(); of_gust.len()],
            of_gust,
        }
    }

    fn variables(&self) -> Lp {
        let p = self.problem;
        let mut lp = Lp::default();
        for g in 0..p.plant.n_controls() {
            for s in 0..self.index.n_sensors {
                for k in 0..self.index.n_taps {
                    lp.variable(format!("q[{g}][{s}][{k}]"), 0.0);
                }
            }
        }
        lp.variable("rbm_ratio", p.weights.rbm);
        let hinge_cost = p.weights.hinge * MLA_WINGS * HINGE_UNIT_NM / p.hinge_scale_nm;
        for j in 0..p.hinges.len() {
            lp.variable(format!("t[{j}]"), hinge_cost);
        }
        lp
    }

    /// Tap `k` of control `g` and sensor `s` in physical units, from the program's `x`.
    fn tap(&self, x: &[f64], g: usize, s: usize, k: usize) -> f64 {
        x[self.index.tap(g, s, k)] / self.sensor_scale[s]
    }

    /// Output `c`'s first-tap columns of signals `i`, once.
    fn ensure(&mut self, i: usize, c: usize) {
        if self.signals[i].columns[c].is_some() {
            return;
        }
        let plant = self.problem.plant;
        let signals = &self.signals[i];
        let mut columns = Vec::new();
        for g in 0..plant.n_controls() {
            for s in 0..plant.n_sensors() {
                let spectrum: Vec<c64> = (0..plant.omega.len())
                    .map(|b| {
                        plant.output_control[c][g][b]
                            * self.hold[b]
                            * plant.sensor_gust[s][b]
                            * signals.spectrum[b]
                    })
                    .collect();
                columns.push(synthesise(plant.samples, plant.window_s, &spectrum));
            }
        }
        self.signals[i].columns[c] = Some(columns);
    }

    /// The command of control `g` at sample `n` of gust `gust`: its coefficients.
    fn command_terms(&self, gust: usize, g: usize, n: usize) -> Vec<(usize, f64)> {
        let (i, a) = self.of_gust[gust];
        let samples = self.problem.plant.samples;
        let mut out = Vec::new();
        for s in 0..self.index.n_sensors {
            let e = &self.signals[i].innovation[s];
            for k in 0..self.index.n_taps {
                let at = wrap(n as i64 - 1 - (k * self.step) as i64, samples);
                out.push((self.index.tap(g, s, k), a * e[at] / self.sensor_scale[s]));
            }
        }
        out
    }

    /// Output `c` at sample `n` of gust `gust`: its clean value and its coefficients.
    fn output_terms(&mut self, gust: usize, c: usize, n: usize) -> (f64, Vec<(usize, f64)>) {
        let (i, a) = self.of_gust[gust];
        self.ensure(i, c);
        let samples = self.problem.plant.samples;
        let signals = &self.signals[i];
        let columns = signals.columns[c].as_ref().expect("ensured");
        let mut out = Vec::new();
        for g in 0..self.problem.plant.n_controls() {
            for s in 0..self.index.n_sensors {
                let column = &columns[g * self.index.n_sensors + s];
                for k in 0..self.index.n_taps {
                    let at = wrap(n as i64 - (k * self.step) as i64, samples);
                    out.push((
                        self.index.tap(g, s, k),
                        a * column[at] / self.sensor_scale[s],
                    ));
                }
            }
        }
        (a * signals.clean[c][n], out)
    }

    /// The rows of `key` at sample `n` of gust `gust`, once.
    fn take_in(&mut self, lp: &mut Lp, gust: usize, key: Key, n: usize) {
        if !self.active[gust].insert((key, n)) {
            return;
        }
        let p = self.problem;
        let name = p.gusts[gust].name();
        let time = n as f64 * p.plant.dt_s();
        match key {
            Key::Output(0) => {
                let (clean, terms) = self.output_terms(gust, 0, n);
                for sign in [1.0, -1.0] {
                    let mut row: Vec<(usize, f64)> = terms
                        .iter()
                        .map(|&(v, a)| (v, sign * a / self.scale))
                        .collect();
                    row.push((self.index.rbm, -1.0));
                    lp.push(
                        Sense::AtMost,
                        row,
                        -sign * clean / self.scale,
                        Family::Epigraph,
                        format!("{name}: |RBM| / S at t {time:.4} s"),
                    );
                }
            }
            Key::Output(c) if p.strip_of(c).is_some() => {
                let j = p.strip_of(c).expect("a strip's output");
                let (clean, terms) = self.output_terms(gust, c, n);
                let base = p.hinges[j].one_g + clean;
                for sign in [1.0, -1.0] {
                    let mut row: Vec<(usize, f64)> =
                        terms.iter().map(|&(v, a)| (v, sign * a)).collect();
                    row.push((self.index.hinge + j, -HINGE_UNIT_NM));
                    lp.push(
                        Sense::AtMost,
                        row,
                        -sign * base,
                        Family::Epigraph,
                        format!("{name}: |M_strip {j}| at t {time:.4} s"),
                    );
                }
            }
            Key::Output(c) => {
                let (clean, terms) = self.output_terms(gust, c, n);
                let monitor = &p.monitors[c - 1];
                let base = monitor.one_g + clean;
                let [lo, hi] = monitor.bounds;
                lp.push_range(
                    terms,
                    [lo - base, hi - base],
                    Family::Loads,
                    &format!("{name}: {} - clean part at t {time:.4} s", monitor.name),
                );
            }
            Key::Budget(g) => lp.push_range(
                self.command_terms(gust, g, n),
                p.budgets[g],
                Family::Deflection,
                &format!("{name}: command {g} at t {time:.4} s"),
            ),
            Key::Rate(g) => {
                let before = (n + p.plant.samples - 1) % p.plant.samples;
                let mut terms = self.command_terms(gust, g, n);
                for (t, (_, a)) in terms.iter_mut().zip(self.command_terms(gust, g, before)) {
                    t.1 -= a;
                }
                let step = p.rate_per_s * p.plant.dt_s();
                lp.push_range(
                    terms,
                    [-step, step],
                    Family::Rate,
                    &format!("{name}: rate of command {g} at t {time:.4} s"),
                );
            }
        }
    }

    /// The spectrum of each control's command per unit amplitude of gradient `i`'s gust, for
    /// the taps of `x` (before the hold).
    fn command_spectra(&self, i: usize, x: &[f64]) -> Vec<Vec<c64>> {
        let plant = self.problem.plant;
        (0..plant.n_controls())
            .map(|g| {
                (0..plant.omega.len())
                    .map(|b| {
                        let mut u = c64::new(0.0, 0.0);
                        for s in 0..self.index.n_sensors {
                            let mut q = c64::new(0.0, 0.0);
                            for k in 0..self.index.n_taps {
                                q += plant.shift(b, k * self.step) * self.tap(x, g, s, k);
                            }
                            u += q * plant.sensor_gust[s][b] * self.signals[i].spectrum[b];
                        }
                        u
                    })
                    .collect()
            })
            .collect()
    }

    /// Every family's values at every sample of gust `gust` under `x`, from one forward
    /// response (the program's columns are the same linear map, so a row in the program
    /// holds these values to round-off): each output's increment, each command, each strip's
    /// hinge moment.
    fn histories(&self, gust: usize, x: &[f64]) -> Vec<(Key, Vec<f64>)> {
        let plant = self.problem.plant;
        let (i, a) = self.of_gust[gust];
        let commands = self.command_spectra(i, x);
        let mut out = Vec::new();
        for c in 0..plant.output_gust.len() {
            let spectrum: Vec<c64> = (0..plant.omega.len())
                .map(|b| {
                    let mut y = plant.output_gust[c][b] * self.signals[i].spectrum[b];
                    for (g, u) in commands.iter().enumerate() {
                        y += plant.output_control[c][g][b] * self.hold[b] * u[b];
                    }
                    y * a
                })
                .collect();
            out.push((
                Key::Output(c),
                synthesise(plant.samples, plant.window_s, &spectrum),
            ));
        }
        let samples = plant.samples;
        let knots: Vec<Vec<f64>> = commands
            .iter()
            .map(|u| {
                let spectrum: Vec<c64> = (0..plant.omega.len())
                    .map(|b| u[b] * plant.shift(b, 1) * a)
                    .collect();
                synthesise(samples, plant.window_s, &spectrum)
            })
            .collect();
        for (g, u) in knots.iter().enumerate() {
            out.push((Key::Budget(g), u.clone()));
            let rate = (0..samples)
                .map(|n| (u[n] - u[(n + samples - 1) % samples]) / plant.dt_s())
                .collect();
            out.push((Key::Rate(g), rate));
        }
        out
    }

    /// Whether `key` is a strip's hinge moment in a program without a hinge term: its
    /// epigraph is free, and its rows would bind nothing.
    fn unweighed(&self, key: Key) -> bool {
        let p = self.problem;
        matches!(key, Key::Output(c) if p.strip_of(c).is_some()) && p.weights.hinge == 0.0
    }

    /// A family's violation at every sample, as a fraction of its row's scale.
    fn violation(&self, key: Key, y: &[f64], x: &[f64]) -> Vec<f64> {
        let p = self.problem;
        match key {
            Key::Output(0) => {
                let r = x[self.index.rbm];
                y.iter().map(|v| v.abs() / self.scale - r).collect()
            }
            Key::Output(c) if p.strip_of(c).is_some() => {
                let j = p.strip_of(c).expect("a strip's output");
                let (one_g, t) = (p.hinges[j].one_g, x[self.index.hinge + j] * HINGE_UNIT_NM);
                let scale = (p.hinge_scale_nm / (MLA_WINGS * p.hinges.len() as f64)).max(1.0);
                y.iter().map(|v| ((one_g + v).abs() - t) / scale).collect()
            }
            Key::Output(c) => {
                let m = &p.monitors[c - 1];
                let scale = m.bounds[0].abs().max(m.bounds[1].abs()).max(1.0);
                y.iter()
                    .map(|v| {
                        let total = m.one_g + v;
                        (total - m.bounds[1]).max(m.bounds[0] - total) / scale
                    })
                    .collect()
            }
            Key::Budget(g) => {
                let [lo, hi] = p.budgets[g];
                let scale = lo.abs().max(hi.abs()).max(1e-3);
                y.iter().map(|v| (v - hi).max(lo - v) / scale).collect()
            }
            Key::Rate(_) => y
                .iter()
                .map(|v| (v.abs() - p.rate_per_s) / p.rate_per_s)
                .collect(),
        }
    }

    /// The rows `x` breaks: per gust and family, the largest local maxima of the violation
    /// (with the RBM rows near binding once one is broken); and how many samples break a row
    /// outside the program, with the worst.
    fn broken(&self, x: &[f64]) -> (Vec<(usize, Key, usize)>, usize, f64) {
        let mut out = Vec::new();
        let (mut count, mut worst) = (0, 0.0_f64);
        for gust in 0..self.of_gust.len() {
            let active = &self.active[gust];
            for (key, y) in self.histories(gust, x) {
                if self.unweighed(key) {
                    continue;
                }
                let violation = self.violation(key, &y, x);
                for (s, v) in violation.iter().enumerate() {
                    if *v > VIOLATION && !active.contains(&(key, s)) {
                        count += 1;
                        worst = worst.max(*v);
                    }
                }
                let near = match key {
                    Key::Output(0) => -NEAR * x[self.index.rbm],
                    _ => VIOLATION,
                };
                let peaks = violation_peaks(&violation, near, |s| active.contains(&(key, s)));
                out.extend(
                    peaks
                        .into_iter()
                        .take(ROWS_PER_FAMILY)
                        .map(|(v, s)| (v, gust, key, s)),
                );
            }
        }
        if out.is_empty() && count > 0 {
            // Every broken sample sits beside a row already in the program that is broken by
            // more (held only to the solver's tolerance): take the broken samples themselves.
            out = self.broken_samples(x);
        }
        out.sort_by(|a, b| b.0.total_cmp(&a.0));
        let out = out
            .into_iter()
            .take(ROWS_PER_ROUND)
            .map(|(_, gust, key, s)| (gust, key, s))
            .collect();
        (out, count, worst)
    }

    /// Every broken sample outside the program, with its violation.
    fn broken_samples(&self, x: &[f64]) -> Vec<(f64, usize, Key, usize)> {
        let mut out = Vec::new();
        for gust in 0..self.of_gust.len() {
            for (key, y) in self.histories(gust, x) {
                if self.unweighed(key) {
                    continue;
                }
                for (s, v) in self.violation(key, &y, x).into_iter().enumerate() {
                    if v > VIOLATION && !self.active[gust].contains(&(key, s)) {
                        out.push((v, gust, key, s));
                    }
                }
            }
        }
        out
    }

    /// The first rows: each gust's RBM at its clean peak, and the commands' budgets every tap
    /// spacing while the gust is on the aircraft and settles, so that no tap is free.
    fn first_rows(&mut self, lp: &mut Lp) {
        let plant = self.problem.plant;
        let dt = plant.dt_s();
        // A strip's epigraph is a peak magnitude: never below 0, before any of its rows.
        for j in 0..self.problem.hinges.len() {
            lp.push(
                Sense::AtMost,
                vec![(self.index.hinge + j, -1.0)],
                0.0,
                Family::Epigraph,
                format!("|M_strip {j}| >= 0"),
            );
        }
        for gust in 0..self.of_gust.len() {
            let (i, _) = self.of_gust[gust];
            let clean = &self.signals[i].clean[0];
            let peak = (0..clean.len())
                .max_by(|&a, &b| clean[a].abs().total_cmp(&clean[b].abs()))
                .unwrap_or(0);
            self.take_in(lp, gust, Key::Output(0), peak);
            let span = 2.0 * self.problem.gusts[gust].gradient_m / plant.speed_m_s
                + (self.index.n_taps * self.step) as f64 * dt;
            let last = ((span / dt) as usize).min(plant.samples - 1);
            for n in (0..=last).step_by(self.step) {
                self.take_in(lp, gust, Key::Output(0), n);
                for g in 0..plant.n_controls() {
                    self.take_in(lp, gust, Key::Budget(g), n);
                }
            }
        }
    }
}

impl Signals {
    fn new(plant: &Plant, gradient_m: f64) -> Self {
        let duration = 2.0 * gradient_m / plant.speed_m_s;
        let spectrum: Vec<c64> = plant
            .omega
            .iter()
            .map(|&w| gust_spectrum(w, duration, 1.0))
            .collect();
        let synthesis = |f: &[c64]| -> Vec<f64> {
            let s: Vec<c64> = f.iter().zip(&spectrum).map(|(a, b)| a * b).collect();
            synthesise(plant.samples, plant.window_s, &s)
        };
        Self {
            gradient_m,
            innovation: plant.sensor_gust.iter().map(|f| synthesis(f)).collect(),
            clean: plant.output_gust.iter().map(|f| synthesis(f)).collect(),
            columns: vec![None; plant.output_gust.len()],
            spectrum,
        }
    }
}

/// The best causal controller of `problem` (module docs); `record` sees the program solved
/// last.
pub fn solve(
    problem: &CausalProblem,
    mut record: impl FnMut(&LpSolver, &Solution),
) -> Result<CausalOutcome, String> {
    let clock = std::time::Instant::now();
    let mut program = Program::new(problem);
    let mut lp = program.variables();
    program.first_rows(&mut lp);
    // The engine's own choice (the simplex up to its size limit): each round adds a few
    // hundred dense rows as cuts from the last basis, where clarabel starts again; at flight
    // point 8 with three gradients both ways and `nz_cg` (337 variables, 26k rows at the end)
    // the simplex's 26 rounds took 166 s, clarabel's first ten 339 s.
    let engine = default_engine();
    let mut solver = LpSolver::with_engine(lp.clone(), engine)?.cold_by_simplex();
    let mut rounds = 0;
    let solution = loop {
        rounds += 1;
        let seen = solver.lp().rows.len();
        solver.add_rows(&lp.rows[seen..]);
        let mut solution = solver.solve();
        // A round that stops just short of clarabel's tolerances (also after the simplex gave
        // up on it) is near its optimum: the rows it breaks are the next round's anyway.
        let nearly = solution.solver_status.starts_with("AlmostSolved");
        if !(solution.is_optimal() || nearly) {
            break solution;
        }
        let (more, count, worst) = program.broken(&solution.x);
        if more.is_empty() {
            break solution;
        }
        if rounds >= problem.max_rounds {
            if solution.is_optimal() {
                solution.status = Status::NotConverged {
                    broken: count,
                    worst,
                };
            }
            break solution;
        }
        for (gust, key, n) in more {
            program.take_in(&mut lp, gust, key, n);
        }
    };
    record(&solver, &solution);
    let dt = problem.plant.dt_s();
    let mut outcome = CausalOutcome {
        solution: solution.clone(),
        taps: None,
        tap_spacing_s: program.step as f64 * dt,
        dt_s: dt,
        rbm_clean_peak_nm: (0..problem.gusts.len())
            .map(|gust| {
                let (i, a) = program.of_gust[gust];
                problem.rbm_one_g
                    + a.signum() * a.abs() * largest_magnitude(&program.signals[i].clean[0])
            })
            .collect(),
        rbm_causal_peak_nm: vec![None; problem.gusts.len()],
        hinge_peak_nm: None,
        rounds,
        variables: lp.variables.len(),
        rows: lp.rows.len(),
        seconds: 0.0,
    };
    if solution.is_optimal() {
        let x = &solution.x;
        let mut hinge = vec![0.0_f64; problem.hinges.len()];
        for gust in 0..problem.gusts.len() {
            let a = program.of_gust[gust].1;
            for (key, y) in program.histories(gust, x) {
                match key {
                    Key::Output(0) => {
                        outcome.rbm_causal_peak_nm[gust] =
                            Some(problem.rbm_one_g + a.signum() * largest_magnitude(&y));
                    }
                    Key::Output(c) if problem.strip_of(c).is_some() => {
                        let j = problem.strip_of(c).expect("a strip's output");
                        let one_g = problem.hinges[j].one_g;
                        let peak = y.iter().fold(0.0_f64, |m, v| m.max((one_g + v).abs()));
                        hinge[j] = hinge[j].max(peak);
                    }
                    _ => {}
                }
            }
        }
        outcome.hinge_peak_nm = Some(MLA_WINGS * hinge.iter().sum::<f64>());
        let index = &program.index;
        outcome.taps = Some(
            (0..problem.plant.n_controls())
                .map(|g| {
                    (0..index.n_sensors)
                        .map(|s| (0..index.n_taps).map(|k| program.tap(x, g, s, k)).collect())
                        .collect()
                })
                .collect(),
        );
    }
    outcome.seconds = clock.elapsed().as_secs_f64();
    Ok(outcome)
}

/// The realised controller of taps `taps` (`[control][sensor][tap]`) on `plant`: per bin, the
/// filter `Q` from the innovation to the movables' downwash (hold, delay and lag included), and
/// `K = Q (I + P_yu Q)^-1` from the sensors.
pub struct Realised<'a> {
    pub plant: &'a Plant,
    /// Per bin, `n_controls x n_sensors`.
    pub q: Vec<Mat<c64>>,
    pub k: Vec<Mat<c64>>,
}

impl<'a> Realised<'a> {
    pub fn new(plant: &'a Plant, design: &Design, taps: &[Vec<Vec<f64>>]) -> Self {
        let dt = plant.dt_s();
        let step = ((design.tap_spacing_s / dt).round() as usize).max(1);
        let (n_c, n_s) = (plant.n_controls(), plant.n_sensors());
        let mut q = Vec::with_capacity(plant.omega.len());
        let mut k = Vec::with_capacity(plant.omega.len());
        for b in 0..plant.omega.len() {
            let w = plant.omega[b];
            let lag = design
                .actuator_bandwidth_hz
                .map_or(c64::new(1.0, 0.0), |f| {
                    c64::new(1.0, 0.0) / c64::new(1.0, w / (TAU * f))
                });
            let hold = hat_spectrum(w, dt, dt) / dt * plant.shift(b, 1) * lag;
            let qb = Mat::from_fn(n_c, n_s, |g, s| {
                taps[g][s]
                    .iter()
                    .enumerate()
                    .map(|(j, v)| plant.shift(b, j * step) * *v)
                    .sum::<c64>()
                    * hold
            });
            let p_yu = Mat::from_fn(n_s, n_c, |s, g| plant.sensor_control[s][g][b]);
            let sensitivity_inverse = Mat::<c64>::identity(n_s, n_s) + &p_yu * &qb;
            // K = Q (I + P_yu Q)^-1, as (I + P_yu Q)^-T Q^T transposed.
            let kb = {
                use faer::linalg::solvers::Solve;
                let lu = sensitivity_inverse.transpose().to_owned().partial_piv_lu();
                lu.solve(qb.transpose().to_owned()).transpose().to_owned()
            };
            q.push(qb);
            k.push(kb);
        }
        Self { plant, q, k }
    }

    /// The closed loop `u = K y` around the plant's open-loop transfer functions in the gust
    /// `gust` (module docs, "Checks"): the peak `|increment|` of each output over the samples.
    pub fn closed_loop_peaks(&self, gust: &Gust) -> Vec<f64> {
        use faer::linalg::solvers::Solve;
        let plant = self.plant;
        let (n_c, n_s) = (plant.n_controls(), plant.n_sensors());
        let duration = 2.0 * gust.gradient_m / plant.speed_m_s;
        let mut outputs =
            vec![vec![c64::new(0.0, 0.0); plant.omega.len()]; plant.output_gust.len()];
        for b in 0..plant.omega.len() {
            let w = gust_spectrum(plant.omega[b], duration, gust.amplitude_m_s);
            let p_yu = Mat::from_fn(n_s, n_c, |s, g| plant.sensor_control[s][g][b]);
            let loop_matrix = Mat::<c64>::identity(n_s, n_s) - &p_yu * &self.k[b];
            let p_yw = Mat::from_fn(n_s, 1, |s, _| plant.sensor_gust[s][b] * w);
            let y = loop_matrix.partial_piv_lu().solve(&p_yw);
            let u = &self.k[b] * &y;
            for (c, out) in outputs.iter_mut().enumerate() {
                out[b] = plant.output_gust[c][b] * w
                    + (0..n_c)
                        .map(|g| plant.output_control[c][g][b] * u[(g, 0)])
                        .sum::<c64>();
            }
        }
        outputs
            .iter()
            .map(|s| largest_magnitude(&synthesise(plant.samples, plant.window_s, s)))
            .collect()
    }

    /// The disk margin `alpha`: the least singular value over the bins of the return
    /// difference `I - P_yu K` at the sensors, which is `(I + P_yu Q)^-1`, so `alpha = 1 /
    /// max_b sigma_max(I + P_yu Q)` without inverting anything. The loop keeps its stability
    /// for gains in `[1 / (1 + alpha), 1 / (1 - alpha)]` and phases within `2 asin(alpha / 2)`
    /// applied simultaneously and independently in each sensor channel. Evaluated on the
    /// window's bins only (1 / window apart, up to the tables' last `k`); a bin whose singular
    /// values cannot be computed gives 0.
    pub fn disk_margin(&self) -> f64 {
        let plant = self.plant;
        let (n_c, n_s) = (plant.n_controls(), plant.n_sensors());
        let mut largest = 0.0_f64;
        for b in 0..plant.omega.len() {
            let p_yu = Mat::from_fn(n_s, n_c, |s, g| plant.sensor_control[s][g][b]);
            let d = Mat::<c64>::identity(n_s, n_s) + &p_yu * &self.q[b];
            let top = d
                .singular_values()
                .ok()
                .and_then(|v| v.into_iter().reduce(f64::max))
                .filter(|v| v.is_finite());
            match top {
                Some(v) => largest = largest.max(v),
                None => return 0.0,
            }
        }
        if largest > 0.0 { 1.0 / largest } else { 0.0 }
    }
}

/// `n` on a periodic grid of `samples`.
fn wrap(n: i64, samples: usize) -> usize {
    n.rem_euclid(samples as i64) as usize
}

/// The gain margins `[low, high]` [dB] and the phase margin [deg] of a disk margin `alpha`.
pub fn margins(alpha: f64) -> ([f64; 2], f64) {
    let db = |v: f64| 20.0 * v.log10();
    let high = if alpha < 1.0 {
        db(1.0 / (1.0 - alpha))
    } else {
        f64::INFINITY
    };
    let phase = 2.0 * (alpha.min(2.0) / 2.0).asin().to_degrees();
    ([db(1.0 / (1.0 + alpha)), high], phase)
}

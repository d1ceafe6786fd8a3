//! The causal program as built (module docs of [`super`], "The controller family" and "The
//! rows"): the variables (the taps, the RBM ratio, the strips' hinge epigraphs), each
//! gradient's signals on the grid, the terms of a command and of a plant output in the taps,
//! and the rows of one family at one sample of one gust.

use super::{CausalProblem, Plant};
use crate::gust::response::{gust_spectrum, hat_spectrum, synthesise};
use crate::optimise::gla::largest_magnitude;
use crate::optimise::lp::{Family, Lp, Sense};
use crate::optimise::problem::{HINGE_UNIT_NM, MLA_WINGS};
use faer::c64;
use std::collections::HashSet;
use std::f64::consts::TAU;

/// A row family of one gust at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(super) enum Key {
    /// Plant output `c` (0: the RBM epigraph; then C_loads).
    Output(usize),
    Budget(usize),
    Rate(usize),
}

/// One gradient's signals at unit amplitude on the grid: the sensors' innovation samples, the
/// outputs' clean samples, and, per output once it has rows, the response of each
/// `(control, sensor)` pair's first tap.
pub(super) struct Signals {
    pub(super) gradient_m: f64,
    pub(super) innovation: Vec<Vec<f64>>,
    pub(super) clean: Vec<Vec<f64>>,
    pub(super) columns: Vec<Option<Vec<Vec<f64>>>>,
    pub(super) spectrum: Vec<c64>,
}

/// The program's variables: the taps, then the RBM ratio, then the strips' hinge epigraphs.
pub(super) struct Index {
    pub(super) n_sensors: usize,
    pub(super) n_taps: usize,
    pub(super) rbm: usize,
    pub(super) hinge: usize,
}

impl Index {
    pub(super) fn tap(&self, g: usize, s: usize, k: usize) -> usize {
        (g * self.n_sensors + s) * self.n_taps + k
    }
}

pub(super) struct Program<'a> {
    pub(super) problem: &'a CausalProblem<'a>,
    pub(super) index: Index,
    pub(super) step: usize,
    /// The command's spectrum per unit of a first tap's input: the hold, the delay, the lag.
    pub(super) hold: Vec<c64>,
    pub(super) signals: Vec<Signals>,
    /// Per gust: its gradient's signals and its amplitude.
    pub(super) of_gust: Vec<(usize, f64)>,
    pub(super) scale: f64,
    /// Per sensor, its innovation's largest magnitude over the gusts: the taps are solved per
    /// unit of it, so that a vane's radians and an accelerometer's g weigh alike in the
    /// program (a tap's physical value is the variable over this).
    sensor_scale: Vec<f64>,
    pub(super) active: Vec<HashSet<(Key, usize)>>,
}

impl<'a> Program<'a> {
    pub(super) fn new(problem: &'a CausalProblem<'a>) -> Self {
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

    pub(super) fn variables(&self) -> Lp {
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
    pub(super) fn tap(&self, x: &[f64], g: usize, s: usize, k: usize) -> f64 {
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
    pub(super) fn take_in(&mut self, lp: &mut Lp, gust: usize, key: Key, n: usize) {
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

    /// The first rows: each gust's RBM at its clean peak, and the commands' budgets every tap
    /// spacing while the gust is on the aircraft and settles, so that no tap is free.
    pub(super) fn first_rows(&mut self, lp: &mut Lp) {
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
    pub(super) fn new(plant: &Plant, gradient_m: f64) -> Self {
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

/// `n` on a periodic grid of `samples`.
fn wrap(n: i64, samples: usize) -> usize {
    n.rem_euclid(samples as i64) as usize
}

//! The rows a program's taps break (module docs of [`super`], "The rows"): the commands'
//! spectra and every family's history for the taps, each family's violation over the window's
//! samples, and the local maxima a round takes in.

use super::program::{Key, Program};
use super::{NEAR, ROWS_PER_FAMILY, ROWS_PER_ROUND, VIOLATION};
use crate::gust::response::synthesise;
use crate::optimise::gla::violation_peaks;
use crate::optimise::problem::{HINGE_UNIT_NM, MLA_WINGS};
use faer::c64;

impl Program<'_> {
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
    pub(super) fn histories(&self, gust: usize, x: &[f64]) -> Vec<(Key, Vec<f64>)> {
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
    pub(super) fn violation(&self, key: Key, y: &[f64], x: &[f64]) -> Vec<f64> {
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
    pub(super) fn broken(&self, x: &[f64]) -> (Vec<(usize, Key, usize)>, usize, f64) {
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
}

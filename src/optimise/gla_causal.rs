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

use super::gla::{Gust, HingeChannel, Monitor, largest_magnitude};
use super::lp::{LpSolver, Solution, Status, default_engine};
use super::problem::{MLA_WINGS, Weights};
use crate::gust::response::TransferFunctions;
use faer::c64;
use std::f64::consts::TAU;

mod breaches;
mod program;
mod realised;

use program::{Key, Program};
pub use realised::{Realised, margins};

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

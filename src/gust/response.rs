//! The response to a `1 - cos` gust, in the frequency domain (issue 20, §4).
//!
//! **Why the frequency domain.** The DLM is a frequency-domain method: solving there uses its
//! tables as they are, with no rational-function fit (Roger's) and its fitting error between
//! the tabulated `k`, and the gust's arrival at each panel `x_j / U` later is an exact factor
//! `exp(-i omega x_j / U)`, where a time-domain model would need lag states per delay. The
//! price is periodicity: the response must die out within the window (32 s here, or eight
//! times the longest gust's passage over the aircraft at a slow flight point; the
//! aerodynamic decay of the free aircraft's plunge takes about `mu c / (2 U)`, under 2 s on the
//! reference aircraft), and the rigid plunge has no stiffness, so the zero frequency is
//! evaluated at a thousandth of the first bin, where every load and acceleration has its limit.
//!
//! **Equations**, per frequency `omega`, for the generalised coordinates `xi` of
//! [`super::modal`] at dynamic pressure `q` and speed `U`:
//! `(-omega^2 M + i omega C + K - q Q_hh(k)) xi = q Q_hg(k) W(omega)`, with
//! `Q_hh = P (slope + i omega / U heave)` and `Q_hg = P g`, `g_j = N_zj exp(-i omega (x_j - x_0)
//! / U) / U` the gust's downwash per unit vertical velocity ([`super::gaf`]); `x_0` is the
//! foremost collocation point, which the gust front reaches at `t = 0`. The gust is added to
//! the 1 g trimmed state by linearity (the caller adds the trim); the elevator is fixed.
//! `W(omega)` is the gust's Fourier transform, in closed form:
//! `W = U_ds T / 2 exp(-i omega T / 2) sin(pi r) / (pi r (1 - r^2))`, `T = 2 H / U`,
//! `r = omega T / (2 pi)`.
//!
//! **Outputs** (channels): the load-factor increment at the CG `-omega^2 h / g`, the pitch
//! [deg], the tip's deflection relative to the fuselage, the lift of both halves, and the
//! section loads at the stations: the pressures' (`q P` on the total downwash), the beam's
//! inertia (`-omega^2` times the coordinates' inertia loads) and the strut's, then the hinge
//! moments of the strips a caller names ([`Self::with_sensors`]'s `hinges`: each a sum of the
//! movable panels' unsteady pressures times their arms, gust, motion and control alike, from
//! the tables' panel rows, [`output_rows`]; the movable's own inertia is left out). Histories come
//! from an inverse FFT (rustfft); the frequencies above the tables' last `k` are left out (a
//! low-pass: the CS-25 gusts have under 1 % of their spectrum there). Peaks are refined by a
//! parabola through the three samples around each extreme.

use super::gaf::AeroTables;
use super::modal::ModalModel;
use super::sensors::SensorRow;
use crate::aeroelastic::FlexibleAircraft;
use faer::{Mat, c64};
use std::f64::consts::TAU;

mod solve;
mod spectra;

use spectra::Synthesis;
pub use spectra::{Schedule, gust_spectrum, hat_spectrum, synthesise};

/// Channels of a history, then three per station (`Fz`, `Mx`, `My`).
pub const DN_Z: usize = 0;
pub const PITCH_DEG: usize = 1;
pub const TIP_M: usize = 2;
pub const LIFT_N: usize = 3;
pub const SECTIONS: usize = 4;

/// The shortest window of the periodic solution [s] (module docs); a slow flight point gets
/// eight times the time the longest CS-25 gust takes to pass the aircraft, if that is longer.
pub const WINDOW_S: f64 = 32.0;

/// The control inputs of a gust response (paper Eq. 7): per input, the normalwash `D` per
/// unit of its history `u` and the rate term's `R` [m] per unit of `(du/dt) / U`, both
/// `n_panels x n_controls` ([`TransferFunctions::with_controls`]).
#[derive(Debug, Clone)]
pub struct ControlColumns {
    pub downwash: Mat<f64>,
    pub rate_m: Mat<f64>,
}

impl ControlColumns {
    /// No control input.
    pub fn none(n_panels: usize) -> Self {
        Self {
            downwash: Mat::zeros(n_panels, 0),
            rate_m: Mat::zeros(n_panels, 0),
        }
    }

    /// Each control point of a movable's basis `basis` on `panels` as an input (its column of
    /// `B` and its rate term).
    pub fn of_points(
        basis: &crate::movables::BasisMatrix,
        panels: &crate::movables::SurfacePanels,
        n_panels: usize,
    ) -> Self {
        Self {
            downwash: basis.panel_columns(n_panels),
            rate_m: basis.panel_rate_columns(panels, n_panels),
        }
    }

    /// The inputs summed into groups: input `g` of the result is the sum of the inputs `c`
    /// with `group[c] == g` (a station's control points moving as one).
    pub fn grouped(&self, group: &[usize], count: usize) -> Self {
        let sum = |m: &Mat<f64>| {
            let mut out = Mat::<f64>::zeros(m.nrows(), count);
            for (c, &g) in group.iter().enumerate() {
                for j in 0..m.nrows() {
                    out[(j, g)] += m[(j, c)];
                }
            }
            out
        };
        Self {
            downwash: sum(&self.downwash),
            rate_m: sum(&self.rate_m),
        }
    }

    pub fn n_controls(&self) -> usize {
        self.downwash.ncols()
    }
}

/// A flight point's transfer functions from the gust's spectrum to every channel, at the
/// FFT's frequencies: everything a gust of any gradient needs.
pub struct TransferFunctions {
    pub speed_m_s: f64,
    pub q_pa: f64,
    /// The window [s]: [`WINDOW_S`], or longer at a low speed.
    pub window_s: f64,
    /// From the foremost to the aftmost collocation point [m].
    pub extent_m: f64,
    /// `omega` of the bins [rad/s]; bin `b` is `b / window_s` Hz (bin 0 evaluated just above 0).
    pub omega: Vec<f64>,
    /// `n_channels x n_bins`, per unit `W(omega)` [channel unit per (m/s s)].
    transfer: Mat<c64>,
    /// Per control input, `n_channels x n_bins`, per unit of the transform of its `u(t)`.
    control: Vec<Mat<c64>>,
    /// `n_sensors x n_bins` from the gust, and per control input ([`super::sensors`]).
    sensor: Mat<c64>,
    sensor_control: Vec<Mat<c64>>,
    pub n_stations: usize,
    /// The hinge channels follow the stations' ([`Self::hinge_channel`]).
    pub n_hinges: usize,
}

/// From the foremost to the aftmost collocation point of `flexible`'s lattice [m].
fn extent_m(flexible: &FlexibleAircraft) -> f64 {
    let xs = flexible.lattice.panels.iter().map(|p| p.k.x);
    xs.clone().fold(f64::NEG_INFINITY, f64::max) - xs.fold(f64::INFINITY, f64::min)
}

/// One strip's hinge moment in the tables' panel rows: `M = sum w dcp_r` over its `(row, w)`,
/// `w` in N m per unit `dcp` (`coverage q A r`, as [`crate::movables::hinge`] weighs a panel).
pub type HingeRow = Vec<(usize, f64)>;

/// The time histories of every channel.
pub struct History {
    pub time_s: Vec<f64>,
    /// `channels[c][t]`.
    pub channels: Vec<Vec<f64>>,
}

/// The extremes of one channel, parabola-refined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremes {
    pub min: f64,
    pub max: f64,
    pub time_of_min_s: f64,
    pub time_of_max_s: f64,
}

impl TransferFunctions {
    /// The transfer functions of `modal` on the half model `flexible` at speed `speed_m_s` and
    /// dynamic pressure `q_pa`, from `tables` (which hold the rows of [`output_rows`]).
    pub fn new(
        flexible: &FlexibleAircraft,
        modal: &ModalModel,
        tables: &AeroTables,
        c_ref: f64,
        speed_m_s: f64,
        q_pa: f64,
    ) -> Self {
        Self::with_controls(
            flexible,
            modal,
            tables,
            c_ref,
            speed_m_s,
            q_pa,
            &ControlColumns::none(flexible.lattice.len()),
        )
    }

    /// [`Self::new`] with the transfer functions of control inputs as well: each input's
    /// normalwash follows a history `u(t)` as `w / U = D u + R (du/dt) / U` (paper Eq. 7:
    /// `D` a movable's basis column, [`crate::movables::BasisMatrix`], and `R` its rate term,
    /// [`crate::movables::BasisMatrix::panel_rate_columns`]; [`ControlColumns`]), so at
    /// frequency `omega` it is `(D + i omega / U R) u`; [`Self::control_at`] is per unit of
    /// `u`'s transform. A control's downwash has no delay across the aircraft: it acts where it
    /// is, when it is commanded.
    pub fn with_controls(
        flexible: &FlexibleAircraft,
        modal: &ModalModel,
        tables: &AeroTables,
        c_ref: f64,
        speed_m_s: f64,
        q_pa: f64,
        controls: &ControlColumns,
    ) -> Self {
        Self::with_sensors(
            flexible,
            modal,
            tables,
            [c_ref, speed_m_s, q_pa],
            controls,
            &[],
            &[],
        )
    }

    /// [`Self::with_controls`] with the transfer functions of `sensors` as well, from the gust
    /// ([`Self::sensor_at`]) and from each control ([`Self::sensor_control_at`]), and the
    /// strips' hinge moments `hinges` as channels ([`Self::hinge_channel`]; their rows must be
    /// the tables' panel rows).
    pub fn with_sensors(
        flexible: &FlexibleAircraft,
        modal: &ModalModel,
        tables: &AeroTables,
        [c_ref, speed_m_s, q_pa]: [f64; 3],
        controls: &ControlColumns,
        sensors: &[SensorRow],
        hinges: &[HingeRow],
    ) -> Self {
        let extent = extent_m(flexible);
        let passage = (extent + 2.0 * super::cs25::GRADIENT_MAX_M) / speed_m_s;
        let window_s = WINDOW_S.max(8.0 * passage);
        let d_omega = TAU / window_s;
        let omega_max = 2.0 * speed_m_s * tables.max_reduced_frequency() / c_ref;
        let n_bins = (omega_max / d_omega).floor() as usize + 1;
        let omega: Vec<f64> = (0..n_bins)
            .map(|b| {
                if b == 0 {
                    1e-3 * d_omega
                } else {
                    b as f64 * d_omega
                }
            })
            .collect();
        Self::solve(
            flexible,
            modal,
            tables,
            [c_ref, speed_m_s, q_pa, window_s, extent],
            controls,
            (sensors, hinges),
            omega,
        )
    }

    /// The transfer functions of [`Self::with_controls`] at the angular frequencies `omega`
    /// [rad/s] instead of the FFT's bins (bin `b` is `omega[b]`): for evaluating the response
    /// where a caller needs it, as at a flutter point ([`crate::flutter`]). Their histories
    /// mean nothing, as the bins are not the window's.
    pub fn at_frequencies(
        flexible: &FlexibleAircraft,
        modal: &ModalModel,
        tables: &AeroTables,
        [c_ref, speed_m_s, q_pa]: [f64; 3],
        controls: &ControlColumns,
        omega: Vec<f64>,
    ) -> Self {
        Self::solve(
            flexible,
            modal,
            tables,
            [c_ref, speed_m_s, q_pa, WINDOW_S, extent_m(flexible)],
            controls,
            (&[], &[]),
            omega,
        )
    }

    /// Drops the gust's part of `channels` (a hinge moment that counts the control's own load,
    /// `hinge_load = "control"`): their responses are then the controls' alone.
    pub fn without_gust_part(&mut self, channels: &[usize]) {
        for &c in channels {
            for b in 0..self.transfer.ncols() {
                self.transfer[(c, b)] = c64::new(0.0, 0.0);
            }
        }
    }

    /// The channel of hinge row `h` of [`Self::with_sensors`]'s `hinges`.
    pub fn hinge_channel(&self, h: usize) -> usize {
        SECTIONS + 3 * self.n_stations + h
    }

    /// The number of sensors.
    pub fn n_sensors(&self) -> usize {
        self.sensor.nrows()
    }

    /// The transfer function of sensor `s` from the gust at bin `b` (per unit `W(omega)`).
    pub fn sensor_at(&self, s: usize, b: usize) -> c64 {
        self.sensor[(s, b)]
    }

    /// The transfer function of sensor `s` from control `input` at bin `b`.
    pub fn sensor_control_at(&self, input: usize, s: usize, b: usize) -> c64 {
        self.sensor_control[input][(s, b)]
    }

    /// Number of channels.
    pub fn n_channels(&self) -> usize {
        self.transfer.nrows()
    }

    /// The transfer function of `channel` at bin `b`.
    pub fn at(&self, channel: usize, b: usize) -> c64 {
        self.transfer[(channel, b)]
    }

    /// The number of control inputs.
    pub fn n_controls(&self) -> usize {
        self.control.len()
    }

    /// The transfer function of `channel` from control `input` at bin `b`.
    pub fn control_at(&self, input: usize, channel: usize, b: usize) -> c64 {
        self.control[input][(channel, b)]
    }

    /// The sampling of a gust of gradient `gradient_m`: `(samples, dt)` over the whole window,
    /// 40 per gust length or 8 per period of the highest frequency kept, whichever is finer,
    /// rounded to a power of two.
    pub fn grid(&self, gradient_m: f64) -> (usize, f64) {
        let duration = 2.0 * gradient_m / self.speed_m_s;
        let top_hz = self.omega.last().copied().unwrap_or(0.0) / TAU;
        let dt_wanted = (duration / 40.0).min(1.0 / (8.0 * top_hz.max(1e-9)));
        let samples = ((self.window_s / dt_wanted).ceil() as usize)
            .max(2 * self.omega.len() + 2)
            .next_power_of_two();
        (samples, self.window_s / samples as f64)
    }

    /// The histories of a gust of gradient `gradient_m` and design velocity `amplitude_m_s`
    /// (signed: negative for a down gust) on [`Self::grid`], over the whole window.
    pub fn history(&self, gradient_m: f64, amplitude_m_s: f64) -> History {
        self.history_with(gradient_m, amplitude_m_s, None)
    }

    /// [`Self::history`] with the controls following `schedule` as well (linearity: the
    /// gust's response plus each control's).
    ///
    /// # Panics
    /// When the schedule has another number of controls than these transfer functions.
    pub fn history_with(
        &self,
        gradient_m: f64,
        amplitude_m_s: f64,
        schedule: Option<&Schedule>,
    ) -> History {
        let all: Vec<usize> = (0..self.n_channels()).collect();
        let (samples, dt) = self.grid(gradient_m);
        History {
            time_s: (0..samples).map(|t| t as f64 * dt).collect(),
            channels: self.channels_with(gradient_m, amplitude_m_s, schedule, &all),
        }
    }

    /// The histories of `channels` only, as [`Self::history_with`] gives them: each channel
    /// is one inverse FFT, so a caller that needs few of them need not pay for all.
    ///
    /// # Panics
    /// When the schedule has another number of controls than these transfer functions.
    pub fn channels_with(
        &self,
        gradient_m: f64,
        amplitude_m_s: f64,
        schedule: Option<&Schedule>,
        channels: &[usize],
    ) -> Vec<Vec<f64>> {
        let duration = 2.0 * gradient_m / self.speed_m_s;
        let (samples, _) = self.grid(gradient_m);
        if let Some(s) = schedule {
            assert_eq!(s.values.len(), self.n_controls(), "one history per control");
        }
        let gust: Vec<c64> = self
            .omega
            .iter()
            .map(|&w| gust_spectrum(w, duration, amplitude_m_s))
            .collect();
        let commands: Vec<Vec<c64>> = schedule.map_or_else(Vec::new, |s| {
            s.values
                .iter()
                .map(|u| self.omega.iter().map(|&w| s.spectrum(u, w)).collect())
                .collect()
        });
        let mut synthesis = Synthesis::new(samples, self.window_s);
        channels
            .iter()
            .map(|&c| {
                synthesis.run(self.omega.len(), |b| {
                    let mut y = self.transfer[(c, b)] * gust[b];
                    for (k, u) in commands.iter().enumerate() {
                        y += self.control[k][(c, b)] * u[b];
                    }
                    y
                })
            })
            .collect()
    }

    /// The response of `channel` to a unit hat of control `input` centred at `t = 0`, rising
    /// over `left_s` and falling over `right_s` (one knot of a [`Schedule`]), on the grid of a
    /// gust of gradient `gradient_m`. The window is periodic, so the response to a knot at
    /// `t_k` with the same neighbours' distances is this one shifted by `t_k`, exactly when
    /// `t_k` is a whole number of samples.
    pub fn hat_response(
        &self,
        gradient_m: f64,
        input: usize,
        channel: usize,
        [left_s, right_s]: [f64; 2],
    ) -> Vec<f64> {
        let (samples, _) = self.grid(gradient_m);
        let mut synthesis = Synthesis::new(samples, self.window_s);
        synthesis.run(self.omega.len(), |b| {
            self.control[input][(channel, b)] * hat_spectrum(self.omega[b], left_s, right_s)
        })
    }

    /// One sample of [`Self::hat_response`]: its value `sample` samples after the hat's
    /// centre, from the spectrum's sum (no FFT), for the rare row that needs one value.
    pub fn hat_value(
        &self,
        gradient_m: f64,
        input: usize,
        channel: usize,
        [left_s, right_s]: [f64; 2],
        sample: usize,
    ) -> f64 {
        let (samples, _) = self.grid(gradient_m);
        let turn = TAU * (sample % samples) as f64 / samples as f64;
        let sum: f64 = (0..self.omega.len())
            .map(|b| {
                let y = self.control[input][(channel, b)]
                    * hat_spectrum(self.omega[b], left_s, right_s);
                let phase = turn * b as f64;
                // A real history's bins b and samples - b are conjugates (Synthesis::run).
                let both = if b == 0 { 1.0 } else { 2.0 };
                both * (y * c64::new(phase.cos(), phase.sin())).re
            })
            .sum();
        sum / self.window_s
    }
}

impl History {
    /// The extremes of `channel` over the window (module docs).
    pub fn extremes(&self, channel: usize) -> Extremes {
        let y = &self.channels[channel];
        let dt = self.time_s.get(1).copied().unwrap_or(1.0);
        let refine = |i: usize| -> (f64, f64) {
            if i == 0 || i + 1 >= y.len() {
                return (y[i], i as f64 * dt);
            }
            let (a, b, c) = (y[i - 1], y[i], y[i + 1]);
            let curvature = a - 2.0 * b + c;
            if curvature == 0.0 {
                return (b, i as f64 * dt);
            }
            let offset = 0.5 * (a - c) / curvature;
            (b - 0.25 * (a - c) * offset, (i as f64 + offset) * dt)
        };
        let arg = |better: fn(f64, f64) -> bool| {
            (1..y.len()).fold(0, |best, i| if better(y[i], y[best]) { i } else { best })
        };
        let (min, time_of_min_s) = refine(arg(|a, b| a < b));
        let (max, time_of_max_s) = refine(arg(|a, b| a > b));
        Extremes {
            min,
            max,
            time_of_min_s,
            time_of_max_s,
        }
    }
}

/// The output rows of the tables for `modal` on `flexible` (`n_rows x n_panels`, per unit
/// `dcp` at unit dynamic pressure): the coordinates' generalised forces, the half model's lift,
/// the section loads at every station (none without a structure), then the `dcp` of each of
/// `panels` (for hinge moments, [`HingeRow`]).
pub fn output_rows(flexible: &FlexibleAircraft, modal: &ModalModel, panels: &[usize]) -> Mat<f64> {
    let lattice = &flexible.lattice;
    let n = modal.len();
    let sections = flexible.pressure_to_sections();
    let n_sections = sections.map_or(0, |s| s.nrows());
    let first_panel_row = n + 1 + n_sections;
    Mat::from_fn(first_panel_row + panels.len(), lattice.len(), |r, j| {
        if r < n {
            modal.force[(r, j)]
        } else if r == n {
            lattice.panels[j].area * lattice.panels[j].normal.z
        } else if r < first_panel_row {
            sections.expect("rows past the lift are sections")[(r - n - 1, j)]
        } else if panels[r - first_panel_row] == j {
            1.0
        } else {
            0.0
        }
    })
}

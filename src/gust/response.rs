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
use crate::model::STANDARD_GRAVITY;
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, c64};
use std::f64::consts::{PI, TAU};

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

    /// The solve of [`Self::with_sensors`] at the frequencies `omega`.
    fn solve(
        flexible: &FlexibleAircraft,
        modal: &ModalModel,
        tables: &AeroTables,
        [c_ref, speed_m_s, q_pa, window_s, extent]: [f64; 5],
        controls: &ControlColumns,
        (sensors, hinges): (&[SensorRow], &[HingeRow]),
        omega: Vec<f64>,
    ) -> Self {
        let n = modal.len();
        let lattice = &flexible.lattice;
        let n_panels = lattice.len();
        let n_controls = controls.n_controls();
        let n_bins = omega.len();
        let reduced = |w: f64| w * c_ref / (2.0 * speed_m_s);
        let weights: Vec<Vec<(usize, f64)>> =
            omega.iter().map(|&w| tables.weights(reduced(w))).collect();
        let x0 = lattice
            .panels
            .iter()
            .map(|p| p.k.x)
            .fold(f64::INFINITY, f64::min);
        // The gust's pressure rows, P(k) g(omega), one tabulated P_i at a time over the bins
        // whose stencil holds it.
        let n_rows = tables.pressure(0).nrows();
        let mut gust = Mat::<c64>::zeros(n_rows, n_bins);
        for i in 0..tables.reduced_frequencies.len() {
            let bins: Vec<(usize, f64)> = weights
                .iter()
                .enumerate()
                .filter_map(|(b, w)| w.iter().find(|(j, _)| *j == i).map(|&(_, v)| (b, v)))
                .filter(|(_, v)| *v != 0.0)
                .collect();
            if bins.is_empty() {
                continue;
            }
            let downwash = Mat::from_fn(n_panels, bins.len(), |j, c| {
                let (b, w) = bins[c];
                let panel = &lattice.panels[j];
                let phase = -omega[b] * (panel.k.x - x0) / speed_m_s;
                c64::new(phase.cos(), phase.sin()) * (w * panel.normal.z / speed_m_s)
            });
            let product = tables.pressure(i) * &downwash;
            for (c, &(b, _)) in bins.iter().enumerate() {
                for r in 0..n_rows {
                    gust[(r, b)] += product[(r, c)];
                }
            }
        }
        // The controls' pressure rows at every tabulated k, `P_i D` and `P_i R`, interpolated
        // per bin.
        let pressure_of = |columns: MatRef<'_, f64>| -> Vec<Mat<c64>> {
            (0..tables.reduced_frequencies.len())
                .map(|i| {
                    let p = tables.pressure(i);
                    Mat::from_fn(n_rows, n_controls, |r, c| {
                        (0..n_panels)
                            .filter(|&j| columns[(j, c)] != 0.0)
                            .map(|j| p[(r, j)] * columns[(j, c)])
                            .sum()
                    })
                })
                .collect()
        };
        let control_tables = pressure_of(controls.downwash.as_ref());
        let rate_tables = pressure_of(controls.rate_m.as_ref());
        let n_stations = modal.inertia_sections.as_ref().map_or(0, |m| m.nrows() / 3);
        let n_channels = SECTIONS + 3 * n_stations + hinges.len();
        let mut transfer = Mat::<c64>::zeros(n_channels, n_bins);
        let mut control = vec![Mat::<c64>::zeros(n_channels, n_bins); n_controls];
        let mut sensor = Mat::<c64>::zeros(sensors.len(), n_bins);
        let mut sensor_control = vec![Mat::<c64>::zeros(sensors.len(), n_bins); n_controls];
        let i = c64::new(0.0, 1.0);
        for b in 0..n_bins {
            let w = omega[b];
            let (slope, heave) = tables.motion_with(&weights[b]);
            let motion = Mat::from_fn(n_rows, n, |r, c| {
                slope[(r, c)] + heave[(r, c)] * (i * (w / speed_m_s))
            });
            let system = Mat::from_fn(n, n, |r, c| {
                c64::new(
                    modal.stiffness[(r, c)] - w * w * modal.mass[(r, c)],
                    w * modal.damping[(r, c)],
                ) - motion[(r, c)] * q_pa
            });
            // Column 0 the gust's pressure rows, then each control's, its rate term at
            // i omega / U.
            let rate = i * (w / speed_m_s);
            let inputs = Mat::from_fn(n_rows, 1 + n_controls, |r, c| {
                if c == 0 {
                    gust[(r, b)]
                } else {
                    weights[b]
                        .iter()
                        .map(|&(k, v)| {
                            (control_tables[k][(r, c - 1)] + rate * rate_tables[k][(r, c - 1)]) * v
                        })
                        .sum()
                }
            });
            let rhs = Mat::from_fn(n, 1 + n_controls, |r, c| inputs[(r, c)] * q_pa);
            let xi = if n > 0 {
                system.partial_piv_lu().solve(&rhs)
            } else {
                rhs
            };
            let acceleration = -w * w;
            for input in 0..=n_controls {
                let column = if input == 0 {
                    &mut transfer
                } else {
                    &mut control[input - 1]
                };
                let dot = |v: &[f64]| (0..n).map(|m| xi[(m, input)] * v[m]).sum::<c64>();
                let sensed = if input == 0 {
                    &mut sensor
                } else {
                    &mut sensor_control[input - 1]
                };
                for (s, row) in sensors.iter().enumerate() {
                    let mut y = dot(&row.displacement)
                        + dot(&row.velocity) * (i * w)
                        + dot(&row.acceleration) * acceleration;
                    if let (0, Some(x)) = (input, row.gust_at_x_m) {
                        let phase = -w * (x - x0) / speed_m_s;
                        y += c64::new(phase.cos(), phase.sin()) / speed_m_s;
                    }
                    sensed[(s, b)] = y;
                }
                column[(DN_Z, b)] = dot(&modal.plunge) * (acceleration / STANDARD_GRAVITY);
                column[(PITCH_DEG, b)] = dot(&modal.pitch) * (180.0 / PI);
                column[(TIP_M, b)] = dot(&modal.tip);
                // A row's pressures on the total downwash, at dynamic pressure q.
                let aero = |r: usize| -> c64 {
                    (inputs[(r, input)]
                        + (0..n).map(|m| motion[(r, m)] * xi[(m, input)]).sum::<c64>())
                        * q_pa
                };
                // The half model's lift, both halves.
                column[(LIFT_N, b)] = aero(n) * 2.0;
                if let (Some(inertia), Some(strut)) =
                    (&modal.inertia_sections, &modal.strut_sections)
                {
                    for s in 0..3 * n_stations {
                        let structural: c64 = (0..n)
                            .map(|m| {
                                xi[(m, input)] * (inertia[(s, m)] * acceleration + strut[(s, m)])
                            })
                            .sum();
                        column[(SECTIONS + s, b)] = aero(n + 1 + s) + structural;
                    }
                }
                // A panel row's value is its dcp per unit dynamic pressure, and the hinge
                // weights carry q.
                for (h, row) in hinges.iter().enumerate() {
                    column[(SECTIONS + 3 * n_stations + h, b)] = row
                        .iter()
                        .map(|&(r, weight)| aero(r) * (weight / q_pa))
                        .sum();
                }
            }
        }
        Self {
            speed_m_s,
            q_pa,
            window_s,
            extent_m: extent,
            omega,
            transfer,
            control,
            sensor,
            sensor_control,
            n_stations,
            n_hinges: hinges.len(),
        }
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

/// Histories from one-sided spectra by an inverse FFT: a real signal's spectrum is Hermitian,
/// so bin `b` and bin `samples - b` are conjugates.
struct Synthesis {
    fft: std::sync::Arc<dyn rustfft::Fft<f64>>,
    buffer: Vec<rustfft::num_complex::Complex<f64>>,
    window_s: f64,
}

impl Synthesis {
    fn new(samples: usize, window_s: f64) -> Self {
        let mut planner = rustfft::FftPlanner::<f64>::new();
        Self {
            fft: planner.plan_fft_inverse(samples),
            buffer: vec![rustfft::num_complex::Complex::new(0.0, 0.0); samples],
            window_s,
        }
    }

    /// The history of the spectrum `bin(b)` over bins `0..n_bins` (fewer than half the
    /// samples, as [`TransferFunctions::grid`] makes them).
    fn run(&mut self, n_bins: usize, bin: impl Fn(usize) -> c64) -> Vec<f64> {
        let samples = self.buffer.len();
        self.buffer
            .iter_mut()
            .for_each(|v| *v = rustfft::num_complex::Complex::new(0.0, 0.0));
        for b in 0..n_bins {
            let y = bin(b);
            self.buffer[b] = rustfft::num_complex::Complex::new(y.re, y.im);
            if b > 0 {
                self.buffer[samples - b] = rustfft::num_complex::Complex::new(y.re, -y.im);
            }
        }
        self.fft.process(&mut self.buffer);
        self.buffer.iter().map(|v| v.re / self.window_s).collect()
    }
}

/// The history of a one-sided spectrum over the first `spectrum.len()` bins, `samples` long
/// over a window of `window_s`.
pub fn synthesise(samples: usize, window_s: f64, spectrum: &[c64]) -> Vec<f64> {
    Synthesis::new(samples, window_s).run(spectrum.len(), |b| spectrum[b])
}

/// Piecewise-linear control histories on knots shared by every control: linear between the
/// knots and, outside them, back to zero over one more interval of the same length as the
/// first's (or the last's). So knot `k`'s value is the height of a hat rising from `t_{k-1}`
/// and falling to `t_{k+1}`, and a limit on the value or on its rate holds everywhere exactly
/// when it holds at the knots. The knots need not be evenly spaced: the GLA programs put them
/// close while the gust is on the aircraft and further apart after it.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// The knots' times, increasing [s].
    pub times_s: Vec<f64>,
    /// `values[control][knot]`.
    pub values: Vec<Vec<f64>>,
}

impl Schedule {
    /// Knot `k`'s distances to its neighbours `[t_k - t_{k-1}, t_{k+1} - t_k]` (at the ends,
    /// the one interval there is taken on both sides).
    pub fn widths(&self, k: usize) -> [f64; 2] {
        let t = &self.times_s;
        let n = t.len();
        if n < 2 {
            return [1.0, 1.0];
        }
        let left = if k == 0 { t[1] - t[0] } else { t[k] - t[k - 1] };
        let right = if k + 1 == n {
            t[n - 1] - t[n - 2]
        } else {
            t[k + 1] - t[k]
        };
        [left, right]
    }

    /// The transform of one control's history `knots` at `omega`.
    pub fn spectrum(&self, knots: &[f64], omega: f64) -> c64 {
        knots
            .iter()
            .enumerate()
            .filter(|(_, u)| **u != 0.0)
            .map(|(k, u)| {
                let [left, right] = self.widths(k);
                let phase = -omega * self.times_s[k];
                c64::new(phase.cos(), phase.sin()) * hat_spectrum(omega, left, right) * *u
            })
            .sum()
    }
}

/// The transform of a unit hat centred at `t = 0` that rises over `left` and falls over
/// `right`: `a phi(i omega a) + b phi(-i omega b)` with `phi(z) = (e^z - 1 - z) / z^2`, the
/// integral of each linear side; for `a = b = h` it is `h (sin(omega h / 2) / (omega h / 2))^2`.
pub fn hat_spectrum(omega: f64, left: f64, right: f64) -> c64 {
    fn phi(z: c64) -> c64 {
        if z.norm() < 1e-3 {
            // The series, where the closed form cancels.
            c64::new(0.5, 0.0) + z / 6.0 + z * z / 24.0 + z * z * z / 120.0
        } else {
            (z.exp() - 1.0 - z) / (z * z)
        }
    }
    phi(c64::new(0.0, omega * left)) * left + phi(c64::new(0.0, -omega * right)) * right
}

/// The Fourier transform `int w(t) exp(-i omega t) dt` of a `1 - cos` gust of duration
/// `duration` and peak `amplitude` (module docs).
pub fn gust_spectrum(omega: f64, duration: f64, amplitude: f64) -> c64 {
    let r = omega * duration / TAU;
    let shape = if r.abs() < 1e-9 {
        1.0
    } else if (r.abs() - 1.0).abs() < 1e-7 {
        0.5
    } else {
        (PI * r).sin() / (PI * r * (1.0 - r * r))
    };
    let phase = -omega * duration / 2.0;
    c64::new(phase.cos(), phase.sin()) * (0.5 * amplitude * duration * shape)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `int f(t) exp(-i omega t) dt` by the composite Simpson rule on `[a, b]`.
    fn quadrature(f: impl Fn(f64) -> f64, [a, b]: [f64; 2], omega: f64) -> c64 {
        let n = 20_000;
        let h = (b - a) / n as f64;
        (0..=n)
            .map(|i| {
                let t = a + i as f64 * h;
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                c64::new((omega * t).cos(), -(omega * t).sin()) * (w * f(t) * h / 3.0)
            })
            .sum()
    }

    #[test]
    fn an_even_hat_is_the_squared_sinc() {
        for (omega, h) in [
            (0.0, 0.1),
            (1e-6, 0.1),
            (3.0, 0.05),
            (40.0, 0.1),
            (400.0, 0.02),
        ] {
            let x: f64 = 0.5 * omega * h;
            let sinc = if x == 0.0 { 1.0 } else { x.sin() / x };
            let want = h * sinc * sinc;
            let got = hat_spectrum(omega, h, h);
            assert!(
                (got.re - want).abs() < 1e-14 && got.im.abs() < 1e-14,
                "{got} {want}"
            );
        }
    }

    #[test]
    fn an_uneven_hat_is_its_integral() {
        for (omega, a, b) in [
            (0.0, 0.02, 0.1),
            (0.01, 0.02, 0.1),
            (7.0, 0.1, 0.03),
            (90.0, 0.02, 0.1),
        ] {
            let hat = |t: f64| if t < 0.0 { 1.0 + t / a } else { 1.0 - t / b };
            let want = quadrature(hat, [-a, 0.0], omega) + quadrature(hat, [0.0, b], omega);
            let got = hat_spectrum(omega, a, b);
            assert!(
                (got - want).norm() < 1e-12,
                "omega {omega}: {got} against {want}"
            );
        }
    }

    #[test]
    fn a_schedule_on_uneven_knots_is_its_interpolant() {
        let schedule = Schedule {
            times_s: vec![0.0, 0.02, 0.04, 0.1, 0.2, 0.3],
            values: vec![vec![0.0, 0.3, -0.2, 0.5, 0.1, 0.0]],
        };
        let t = &schedule.times_s;
        let u = &schedule.values[0];
        let interpolant = |s: f64| {
            (0..t.len() - 1)
                .find(|&k| s >= t[k] && s <= t[k + 1])
                .map_or(0.0, |k| {
                    u[k] + (u[k + 1] - u[k]) * (s - t[k]) / (t[k + 1] - t[k])
                })
        };
        for omega in [0.0, 0.5, 12.0, 150.0] {
            let want = quadrature(interpolant, [0.0, 0.3], omega);
            let got = schedule.spectrum(u, omega);
            assert!(
                (got - want).norm() < 1e-12,
                "omega {omega}: {got} against {want}"
            );
        }
    }
}

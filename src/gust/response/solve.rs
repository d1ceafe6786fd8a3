//! The solve of the transfer functions (module docs of [`super`], "Equations" and "Outputs"):
//! the inputs' pressure rows (the gust's `P g` and the controls' `P D`, `P R` at the tabulated
//! `k`), then per frequency `(-omega^2 M + i omega C + K - q Q_hh(k)) xi = q Q_hg(k) W(omega)`
//! with a column per control, and every channel and sensor from `xi`.

use super::{ControlColumns, SensorRow};
use super::{DN_Z, HingeRow, LIFT_N, PITCH_DEG, SECTIONS, TIP_M, TransferFunctions};
use crate::aero::Lattice;
use crate::aeroelastic::FlexibleAircraft;
use crate::gust::gaf::AeroTables;
use crate::gust::modal::ModalModel;
use crate::model::STANDARD_GRAVITY;
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, c64};
use std::f64::consts::PI;

/// The responses per input (the gust, then each control) at every bin: the channels' and the
/// sensors'.
struct Responses {
    transfer: Mat<c64>,
    control: Vec<Mat<c64>>,
    sensor: Mat<c64>,
    sensor_control: Vec<Mat<c64>>,
}

/// What every bin's solve reads: the coordinates, the tables' interpolation weights per bin,
/// the inputs' pressure rows, the outputs asked for and the flight point.
struct Bins<'a> {
    modal: &'a ModalModel,
    tables: &'a AeroTables,
    weights: Vec<Vec<(usize, f64)>>,
    /// The gust's pressure rows per bin, and the controls' `P_i D` and `P_i R` per tabulated k.
    gust: Mat<c64>,
    control_tables: Vec<Mat<c64>>,
    rate_tables: Vec<Mat<c64>>,
    sensors: &'a [SensorRow],
    hinges: &'a [HingeRow],
    n_rows: usize,
    n_controls: usize,
    n_stations: usize,
    speed_m_s: f64,
    q_pa: f64,
    /// The foremost collocation point [m].
    x0: f64,
}

/// One bin's solve: the motion's pressure rows, the inputs' and the coordinates per input.
struct BinSolution {
    motion: Mat<c64>,
    inputs: Mat<c64>,
    xi: Mat<c64>,
}

impl TransferFunctions {
    /// The solve of [`Self::with_sensors`] at the frequencies `omega`.
    pub(super) fn solve(
        flexible: &FlexibleAircraft,
        modal: &ModalModel,
        tables: &AeroTables,
        [c_ref, speed_m_s, q_pa, window_s, extent]: [f64; 5],
        controls: &ControlColumns,
        (sensors, hinges): (&[SensorRow], &[HingeRow]),
        omega: Vec<f64>,
    ) -> Self {
        let lattice = &flexible.lattice;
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
        let n_rows = tables.pressure(0).nrows();
        let gust = gust_pressures(lattice, tables, &weights, &omega, speed_m_s, x0);
        let control_tables = control_pressures(
            tables,
            controls.downwash.as_ref(),
            [n_rows, lattice.len(), n_controls],
        );
        let rate_tables = control_pressures(
            tables,
            controls.rate_m.as_ref(),
            [n_rows, lattice.len(), n_controls],
        );
        let n_stations = modal.inertia_sections.as_ref().map_or(0, |m| m.nrows() / 3);
        let n_channels = SECTIONS + 3 * n_stations + hinges.len();
        let mut out = Responses {
            transfer: Mat::<c64>::zeros(n_channels, n_bins),
            control: vec![Mat::<c64>::zeros(n_channels, n_bins); n_controls],
            sensor: Mat::<c64>::zeros(sensors.len(), n_bins),
            sensor_control: vec![Mat::<c64>::zeros(sensors.len(), n_bins); n_controls],
        };
        let bins = Bins {
            modal,
            tables,
            weights,
            gust,
            control_tables,
            rate_tables,
            sensors,
            hinges,
            n_rows,
            n_controls,
            n_stations,
            speed_m_s,
            q_pa,
            x0,
        };
        for (b, &w) in omega.iter().enumerate() {
            let solution = bins.solve_bin(b, w);
            for input in 0..=n_controls {
                bins.record(b, w, input, &solution, &mut out);
            }
        }
        Self {
            speed_m_s,
            q_pa,
            window_s,
            extent_m: extent,
            omega,
            transfer: out.transfer,
            control: out.control,
            sensor: out.sensor,
            sensor_control: out.sensor_control,
            n_stations,
            n_hinges: hinges.len(),
        }
    }
}

/// The gust's pressure rows, `P(k) g(omega)` at every bin, one tabulated `P_i` at a time over
/// the bins whose stencil holds it.
fn gust_pressures(
    lattice: &Lattice,
    tables: &AeroTables,
    weights: &[Vec<(usize, f64)>],
    omega: &[f64],
    speed_m_s: f64,
    x0: f64,
) -> Mat<c64> {
    let n_panels = lattice.len();
    let n_rows = tables.pressure(0).nrows();
    let mut gust = Mat::<c64>::zeros(n_rows, omega.len());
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
    gust
}

/// The controls' pressure rows at every tabulated k, `P_i columns` (the downwash `D` or the
/// rate term `R`), interpolated per bin by the caller.
fn control_pressures(
    tables: &AeroTables,
    columns: MatRef<'_, f64>,
    [n_rows, n_panels, n_controls]: [usize; 3],
) -> Vec<Mat<c64>> {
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
}

impl Bins<'_> {
    /// The coordinates at bin `b`, `omega = w`, for the gust (column 0) and each control.
    fn solve_bin(&self, b: usize, w: f64) -> BinSolution {
        let (modal, n, n_rows) = (self.modal, self.modal.len(), self.n_rows);
        let (speed_m_s, q_pa) = (self.speed_m_s, self.q_pa);
        let i = c64::new(0.0, 1.0);
        let (slope, heave) = self.tables.motion_with(&self.weights[b]);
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
        let inputs = Mat::from_fn(n_rows, 1 + self.n_controls, |r, c| {
            if c == 0 {
                self.gust[(r, b)]
            } else {
                self.weights[b]
                    .iter()
                    .map(|&(k, v)| {
                        (self.control_tables[k][(r, c - 1)]
                            + rate * self.rate_tables[k][(r, c - 1)])
                            * v
                    })
                    .sum()
            }
        });
        let rhs = Mat::from_fn(n, 1 + self.n_controls, |r, c| inputs[(r, c)] * q_pa);
        let xi = if n > 0 {
            system.partial_piv_lu().solve(&rhs)
        } else {
            rhs
        };
        BinSolution { motion, inputs, xi }
    }

    /// Input `input`'s sensors and channels at bin `b` from its coordinates.
    fn record(&self, b: usize, w: f64, input: usize, solution: &BinSolution, out: &mut Responses) {
        let (modal, n, q_pa) = (self.modal, self.modal.len(), self.q_pa);
        let BinSolution { motion, inputs, xi } = solution;
        let i = c64::new(0.0, 1.0);
        let acceleration = -w * w;
        let column = if input == 0 {
            &mut out.transfer
        } else {
            &mut out.control[input - 1]
        };
        let dot = |v: &[f64]| (0..n).map(|m| xi[(m, input)] * v[m]).sum::<c64>();
        let sensed = if input == 0 {
            &mut out.sensor
        } else {
            &mut out.sensor_control[input - 1]
        };
        for (s, row) in self.sensors.iter().enumerate() {
            let mut y = dot(&row.displacement)
                + dot(&row.velocity) * (i * w)
                + dot(&row.acceleration) * acceleration;
            if let (0, Some(x)) = (input, row.gust_at_x_m) {
                let phase = -w * (x - self.x0) / self.speed_m_s;
                y += c64::new(phase.cos(), phase.sin()) / self.speed_m_s;
            }
            sensed[(s, b)] = y;
        }
        column[(DN_Z, b)] = dot(&modal.plunge) * (acceleration / STANDARD_GRAVITY);
        column[(PITCH_DEG, b)] = dot(&modal.pitch) * (180.0 / PI);
        column[(TIP_M, b)] = dot(&modal.tip);
        // A row's pressures on the total downwash, at dynamic pressure q.
        let aero = |r: usize| -> c64 {
            (inputs[(r, input)] + (0..n).map(|m| motion[(r, m)] * xi[(m, input)]).sum::<c64>())
                * q_pa
        };
        // The half model's lift, both halves.
        column[(LIFT_N, b)] = aero(n) * 2.0;
        if let (Some(inertia), Some(strut)) = (&modal.inertia_sections, &modal.strut_sections) {
            for s in 0..3 * self.n_stations {
                let structural: c64 = (0..n)
                    .map(|m| xi[(m, input)] * (inertia[(s, m)] * acceleration + strut[(s, m)]))
                    .sum();
                column[(SECTIONS + s, b)] = aero(n + 1 + s) + structural;
            }
        }
        // A panel row's value is its dcp per unit dynamic pressure, and the hinge
        // weights carry q.
        let n_stations = self.n_stations;
        for (h, row) in self.hinges.iter().enumerate() {
            column[(SECTIONS + 3 * n_stations + h, b)] = row
                .iter()
                .map(|&(r, weight)| aero(r) * (weight / q_pa))
                .sum();
        }
    }
}

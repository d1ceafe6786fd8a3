//! A controller closed around the coordinates in the p-k state vector (issue 35 §3): its
//! states, its sensors' accelerations and its movables' rate terms are exact in `p`, and only
//! the movables' aerodynamic forces are taken at the root's `k`, as the motion's are.
//!
//! **The loop.** A linear controller with states `z` reads sensors that see the coordinates'
//! displacement, velocity and acceleration, `y = S_x x + S_v x' + S_a x''`, and commands the
//! movables' inputs `u = C z` through `z' = A z + B y` (strictly proper: a law that feeds an
//! acceleration straight through to a downwash would make the movables' rate term a third
//! derivative). The movables load the coordinates with `q F(k) u`, `F(k)` per unit input and
//! unit dynamic pressure: for downwash inputs, the DLM's generalised forces of the input's
//! normalwash `D + i (k / b) R` (paper Eq. 7's downwash and rate terms, [`DlmMovables`]). The
//! p-k split takes `F`'s in-phase part as a stiffness on `u` and its quadrature part, divided by
//! `omega`, as a damping on `u' = C z'`; so the state vector is `[x, x', z]`, and
//!
//! `M x'' - q b / (U k) Im F C z' = -K_pk x - B_pk x' + q Re F C z`,
//! `-B S_a x'' + z' = B S_x x + B S_v x' + A z`,
//!
//! solved for `[x'', z']` at each `k` ([`super::PkProblem`]). On the flutter boundary
//! (`p = i omega`) every term is exact, so the closed loop's characteristic equation
//! `det(Z(i omega)) (1 - L(i omega)) = 0` holds at the crossing, `L` the loop's transfer
//! function: `tests/flutter_loop.rs` takes `L` from the gust response's transfer functions at the
//! crossing and finds `|1 - L|` at round-off. Off it, the controller's own lag and the
//! acceleration it reads stay exact even for a root with no frequency, where a controller taken
//! as forces at `p = i omega` ([`super::Feedback`]) loses them.
//!
//! **Tracks.** The controller's roots start from the eigenvalues of `A` (with `Im >= 0`), the
//! structure's from the in-vacuo modes, and all are followed by the correlation of their
//! `[x, z]` vectors; the controller's tracks come after the structure's.
//!
//! **GLA's law.** [`ControlLoop::load_factor_law`] writes [`crate::gust::controller`]'s
//! `u_g = -K shape_g / (1 + tau s) dn_z` in this form: one state, `A = -1 / tau`,
//! `B = -K / tau`, `C = shape`, and the load factor at the CG `dn_z = plunge . x'' / g`.

use crate::gust::controller::Law;
use crate::gust::gaf::AeroTables;
use crate::gust::response::ControlColumns;
use crate::model::STANDARD_GRAVITY;
use faer::{Mat, c64};

/// The movables' generalised forces for harmonic inputs `u e^(i omega t)`.
pub trait MovableForces: Sync {
    /// `F(k)`, `n_coordinates x n_inputs`: per unit input and unit dynamic pressure at the
    /// reduced frequency `k`.
    fn forces(&self, k: f64) -> Mat<c64>;
}

/// A linear controller in state space with its sensors and movables (module docs).
pub struct ControlLoop<'a> {
    /// `A`, `n_states x n_states`.
    pub dynamics: Mat<f64>,
    /// `B`, `n_states x n_sensors`.
    pub input: Mat<f64>,
    /// `C`, `n_inputs x n_states`: the movables' commands.
    pub output: Mat<f64>,
    /// `S_x`, `S_v`, `S_a`, each `n_sensors x n_coordinates`.
    pub displacement: Mat<f64>,
    pub velocity: Mat<f64>,
    pub acceleration: Mat<f64>,
    pub movables: &'a dyn MovableForces,
}

impl<'a> ControlLoop<'a> {
    pub fn states(&self) -> usize {
        self.dynamics.nrows()
    }

    /// Whether every matrix fits `coordinates` coordinates and the movables' forces at `k`
    /// (`forces`, from the caller) fit the inputs.
    fn fits(&self, coordinates: usize, forces: &Mat<c64>) -> bool {
        let (states, sensors, inputs) = (
            self.dynamics.nrows(),
            self.input.ncols(),
            self.output.nrows(),
        );
        let sensor_maps = [&self.displacement, &self.velocity, &self.acceleration];
        self.dynamics.ncols() == states
            && self.input.nrows() == states
            && self.output.ncols() == states
            && sensor_maps
                .iter()
                .all(|s| s.nrows() == sensors && s.ncols() == coordinates)
            && forces.nrows() == coordinates
            && forces.ncols() == inputs
    }

    /// Writes the loop's terms into the p-k system `lhs [x''; z'] = rhs [x; x'; z]` of
    /// `coordinates` coordinates (module docs), whose structural blocks the caller has filled:
    /// the movables' forces `(in-phase, quadrature)` at the root's `k`, at dynamic pressure
    /// `q`, their rate term scaled by `rate_scale = q b / (U k)`. False where the matrices do
    /// not fit.
    pub(super) fn close_around(
        &self,
        coordinates: usize,
        (in_phase, quadrature): &(Mat<c64>, Mat<c64>),
        [q, rate_scale]: [f64; 2],
        lhs: &mut Mat<f64>,
        rhs: &mut Mat<f64>,
    ) -> bool {
        let n = coordinates;
        let states = self.states();
        if !self.fits(n, in_phase) || !self.fits(n, quadrature) {
            return false;
        }
        let c = &self.output;
        for i in 0..n {
            for z in 0..states {
                let (mut on_state, mut on_rate) = (0.0, 0.0);
                for u in 0..c.nrows() {
                    on_state += in_phase[(i, u)].re * c[(u, z)];
                    on_rate += quadrature[(i, u)].im * c[(u, z)];
                }
                rhs[(i, 2 * n + z)] = q * on_state;
                lhs[(i, n + z)] = -rate_scale * on_rate;
            }
        }
        let sensed = |map: &Mat<f64>| &self.input * map;
        let (on_x, on_v, on_a) = (
            sensed(&self.displacement),
            sensed(&self.velocity),
            sensed(&self.acceleration),
        );
        for z in 0..states {
            lhs[(n + z, n + z)] = 1.0;
            for j in 0..n {
                lhs[(n + z, j)] = -on_a[(z, j)];
                rhs[(n + z, j)] = on_x[(z, j)];
                rhs[(n + z, n + j)] = on_v[(z, j)];
            }
            for w in 0..states {
                rhs[(n + z, 2 * n + w)] = self.dynamics[(z, w)];
            }
        }
        true
    }

    /// GLA's load-factor law ([`crate::gust::controller`]) on coordinates whose CG plunge is
    /// `plunge` (per coordinate, [`crate::gust::modal::ModalModel::plunge`]), the movables'
    /// inputs being the law's stations with their spanwise `shape` (module docs).
    ///
    /// # Panics
    /// When the law's lag is not positive (the tuned laws' are, [`crate::gust::controller::LAGS_S`]).
    pub fn load_factor_law(
        law: Law,
        shape: &[f64],
        plunge: &[f64],
        movables: &'a dyn MovableForces,
    ) -> Self {
        assert!(law.lag_s > 0.0, "the law's lag must be positive");
        let n = plunge.len();
        Self {
            dynamics: Mat::from_fn(1, 1, |_, _| -1.0 / law.lag_s),
            input: Mat::from_fn(1, 1, |_, _| -law.gain / law.lag_s),
            output: Mat::from_fn(shape.len(), 1, |g, _| shape[g]),
            displacement: Mat::zeros(1, n),
            velocity: Mat::zeros(1, n),
            acceleration: Mat::from_fn(1, n, |_, j| plunge[j] / STANDARD_GRAVITY),
            movables,
        }
    }
}

/// The DLM's forces of downwash inputs on a modal model's coordinates: per tabulated `k_i`,
/// the coordinates' rows of `P_i` applied to the inputs' downwash and rate columns, then the
/// tables' interpolation in `k` (the gust response's controls, [`crate::gust::response`]).
pub struct DlmMovables<'a> {
    tables: &'a AeroTables,
    /// Per `k_i`: `P_i D` and `P_i R`, `n_coordinates x n_inputs`.
    downwash: Vec<Mat<c64>>,
    rate: Vec<Mat<c64>>,
    semi_chord_m: f64,
}

impl<'a> DlmMovables<'a> {
    /// The forces of `controls` (their columns on the lattice's panels) on the first
    /// `coordinates` rows of `tables`, whose `k` is on the semi-chord `semi_chord_m`.
    pub fn new(
        tables: &'a AeroTables,
        coordinates: usize,
        controls: &ControlColumns,
        semi_chord_m: f64,
    ) -> Self {
        let apply = |columns: &Mat<f64>| -> Vec<Mat<c64>> {
            (0..tables.reduced_frequencies.len())
                .map(|i| {
                    let p = tables.pressure(i);
                    Mat::from_fn(coordinates, columns.ncols(), |r, c| {
                        (0..columns.nrows())
                            .filter(|&j| columns[(j, c)] != 0.0)
                            .map(|j| p[(r, j)] * columns[(j, c)])
                            .sum()
                    })
                })
                .collect()
        };
        Self {
            tables,
            downwash: apply(&controls.downwash),
            rate: apply(&controls.rate_m),
            semi_chord_m,
        }
    }
}

impl MovableForces for DlmMovables<'_> {
    fn forces(&self, k: f64) -> Mat<c64> {
        let rate = c64::new(0.0, k / self.semi_chord_m);
        let first = &self.downwash[0];
        let mut out = Mat::<c64>::zeros(first.nrows(), first.ncols());
        for (i, w) in self.tables.weights(k) {
            let (d, r) = (&self.downwash[i], &self.rate[i]);
            for c in 0..out.ncols() {
                for j in 0..out.nrows() {
                    out[(j, c)] += (d[(j, c)] + r[(j, c)] * rate) * w;
                }
            }
        }
        out
    }
}

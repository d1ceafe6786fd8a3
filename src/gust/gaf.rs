//! Generalised aerodynamic forces over reduced frequency, and their interpolation in `k`
//! (issue 20, §4).
//!
//! At each tabulated reduced frequency `k_i` (Nastran's `k = omega c_ref / (2 U)`) the DLM's
//! `A(k_i)` ([`crate::aero::dlm::Oscillatory`], symmetric images of the half model) is factored
//! once and its left solve gives the pressure map `P_i = -F A(k_i)^-1`: for every output row of
//! `F` (the generalised forces of the coordinates, the lift, the section loads at the stations,
//! all per unit `dcp` at unit dynamic pressure) the value per unit downwash `w / U` at every
//! panel. The motion's own downwash is known per coordinate (`slope + i (omega / U) heave`,
//! [`super::modal`]), so `P_i slope` and `P_i heave` are kept as well; together they are the
//! `Q_hh(k)` of the literature, and `P_i` applied to the gust's delayed downwash is `Q_hg(k)`.
//!
//! **Interpolation.** Between the tabulated `k` every table is interpolated by the Lagrange
//! cubic through the four nearest points (three at the ends), entry by entry. The gust's
//! per-panel delay `exp(-i omega x_j / U)` is not in the tables: it is applied exactly at each
//! frequency, because its phase across the aircraft (30 m of wing-to-tail distance, 24 rad at
//! k = 1) would defeat any interpolation. What the tables keep varies with the retardation
//! inside the lattice only. That retardation holds one delay of the same kind: the tail sits
//! in the wing's wake, and a wing panel's pressure reaches it `(x_tail - x_j) / U` later, so
//! the tail's entries turn by several radians between grid points above k = 0.2.
//! `tests/gust_response.rs` checks the interpolated tables against tables solved directly at
//! the middle of every interval, on the reference aircraft: the wing's section loads within
//! 1.1e-2 of each row's largest value, but the modal forces and the lift, which hold the
//! tail's pressures, only within 0.27 (1.1e-2 with the tail removed). The gust responses
//! feel little of it, as the gusts' spectra are small where it is large: halving every
//! interval of the grid above k = 0.1 moved the reference aircraft's peak load factor and
//! root bending moment by under 7e-4 ([`DEFAULT_REDUCED_FREQUENCIES`]). Interpolating the
//! tail's rows with the wake's delay taken out, as the gust's is, would remove it.

use super::modal::ModalModel;
use crate::aero::dlm::{Approximation, Oscillatory};
use crate::aero::{AeroError, Lattice, Symmetry};
use faer::linalg::solvers::SolveCore;
use faer::{Mat, c64};

/// The default reduced frequencies: dense at low `k`, where the response lives and where the
/// tables bend fastest (the `k log k` of Theodorsen's function), to k = 2, beyond which the
/// CS-25 gusts carry under 1 % of their spectrum's peak on the reference chord (a 9 m
/// gradient's first zero is at `k = pi c_ref / H`). On the reference aircraft at 12.8 kPa,
/// 31 points (every interval halved above k = 0.1) move the peak load factor and root bending
/// moment by under 7e-4 of their values, and the response before the gust arrives is below
/// 2e-5 of its peak (with a coarser grid at low `k` it was 2e-3: interpolation is not causal).
pub const DEFAULT_REDUCED_FREQUENCIES: [f64; 20] = [
    0.0, 0.005, 0.01, 0.02, 0.035, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.65, 0.8, 1.0,
    1.25, 1.5, 1.75, 2.0,
];

/// How many reduced frequencies are assembled in one pass over the panels' pairs: 10 matrices
/// of the reference aircraft's 920 panels take 140 MB, and the default table's 19 oscillating
/// frequencies (k = 0 is the steady matrix) take two passes.
const FREQUENCIES_PER_ASSEMBLY: usize = 10;

/// The weights of the Lagrange polynomial through the (up to) four points of the increasing
/// `grid` nearest `x` (three at the ends; `x` clamped to the grid): `f(x) = sum w_i f(grid_i)`.
pub fn lagrange_weights(grid: &[f64], x: f64) -> Vec<(usize, f64)> {
    let n = grid.len();
    if n == 1 {
        return vec![(0, 1.0)];
    }
    let x = x.clamp(grid[0], grid[n - 1]);
    let interval = grid.windows(2).position(|w| x <= w[1]).unwrap_or(n - 2);
    let first = interval.saturating_sub(1);
    let last = (interval + 2).min(n - 1);
    (first..=last)
        .map(|i| {
            let w = (first..=last)
                .filter(|&j| j != i)
                .map(|j| (x - grid[j]) / (grid[i] - grid[j]))
                .product::<f64>();
            (i, w)
        })
        .collect()
}

/// The aerodynamic tables of one Mach number (module docs).
pub struct AeroTables {
    pub reduced_frequencies: Vec<f64>,
    /// Per `k_i`: `P_i`, `n_rows x n_panels`.
    pressure: Vec<Mat<c64>>,
    /// Per `k_i`: `P_i slope` and `P_i heave`, `n_rows x n_coordinates`.
    slope: Vec<Mat<c64>>,
    heave: Vec<Mat<c64>>,
}

impl AeroTables {
    /// The tables for the output rows `rows` (`n_rows x n_panels`, real: per unit `dcp` at unit
    /// dynamic pressure) at Mach `mach`, reference chord `c_ref`.
    ///
    /// # Panics
    /// When `reduced_frequencies` is empty, not finite and non-negative, or not strictly
    /// increasing (the library's own tables are).
    pub fn compute(
        lattice: &Lattice,
        mach: f64,
        c_ref: f64,
        reduced_frequencies: &[f64],
        rows: &Mat<f64>,
        modal: &ModalModel,
    ) -> Result<Self, AeroError> {
        Self::compute_with(
            lattice,
            mach,
            c_ref,
            reduced_frequencies,
            rows,
            modal,
            Symmetry::Symmetric,
        )
    }

    /// [`Self::compute`] with the half model's images of `symmetry`: antisymmetric for the free
    /// aircraft's antisymmetric modes ([`crate::flutter`]).
    pub fn compute_with(
        lattice: &Lattice,
        mach: f64,
        c_ref: f64,
        reduced_frequencies: &[f64],
        rows: &Mat<f64>,
        modal: &ModalModel,
        symmetry: Symmetry,
    ) -> Result<Self, AeroError> {
        assert!(
            !reduced_frequencies.is_empty()
                && reduced_frequencies
                    .iter()
                    .all(|k| k.is_finite() && *k >= 0.0)
                && reduced_frequencies.windows(2).all(|w| w[1] > w[0]),
            "the reduced frequencies must be finite, non-negative and strictly increasing"
        );
        let mut tables = Self {
            reduced_frequencies: reduced_frequencies.to_vec(),
            pressure: Vec::new(),
            slope: Vec::new(),
            heave: Vec::new(),
        };
        let complex =
            |m: &Mat<f64>| Mat::from_fn(m.nrows(), m.ncols(), |i, j| c64::new(m[(i, j)], 0.0));
        let (slope, heave) = (complex(&modal.slope), complex(&modal.heave));
        // The kernel's frequency-independent part is shared within a chunk
        // (Oscillatory::assemble_many); chunks bound the memory the matrices take at once.
        for chunk in reduced_frequencies.chunks(FREQUENCIES_PER_ASSEMBLY) {
            let frequencies: Vec<f64> = chunk.iter().map(|k| 2.0 * k / c_ref).collect();
            let matrices = Oscillatory::assemble_many(
                lattice,
                mach,
                &frequencies,
                symmetry,
                Approximation::Desmarais,
            )?;
            // The tables of a chunk are factored side by side: at 920 unknowns one LU gains
            // little from a second core (bench aero), ten of them gain nearly 2x.
            use rayon::prelude::*;
            let factored: Vec<(Mat<c64>, Mat<c64>, Mat<c64>)> = matrices
                .into_par_iter()
                .map(|a| {
                    let lu = a.matrix.partial_piv_lu();
                    // P A = -F, solved as A' P' = -F'.
                    let mut p = Mat::from_fn(rows.nrows(), rows.ncols(), |i, j| {
                        c64::new(-rows[(i, j)], 0.0)
                    });
                    lu.solve_transpose_in_place_with_conj(
                        faer::Conj::No,
                        p.as_mut().transpose_mut(),
                    );
                    (&p * &slope, &p * &heave, p)
                })
                .collect();
            for (slope, heave, pressure) in factored {
                tables.slope.push(slope);
                tables.heave.push(heave);
                tables.pressure.push(pressure);
            }
        }
        Ok(tables)
    }

    /// The largest tabulated reduced frequency.
    pub fn max_reduced_frequency(&self) -> f64 {
        *self.reduced_frequencies.last().expect("at least one k")
    }

    /// Lagrange weights of the (up to) four tabulated points nearest `k` (module docs);
    /// `k` is clamped to the table.
    pub fn weights(&self, k: f64) -> Vec<(usize, f64)> {
        lagrange_weights(&self.reduced_frequencies, k)
    }

    /// `(P slope, P heave)` with the interpolation weights of [`Self::weights`].
    pub fn motion_with(&self, weights: &[(usize, f64)]) -> (Mat<c64>, Mat<c64>) {
        (
            Self::combine(&self.slope, weights),
            Self::combine(&self.heave, weights),
        )
    }

    /// The tabulated `P_i`.
    pub fn pressure(&self, i: usize) -> &Mat<c64> {
        &self.pressure[i]
    }

    fn combine(tables: &[Mat<c64>], weights: &[(usize, f64)]) -> Mat<c64> {
        let first = &tables[weights[0].0];
        let mut out = Mat::<c64>::zeros(first.nrows(), first.ncols());
        for &(i, w) in weights {
            let t = &tables[i];
            for c in 0..out.ncols() {
                for r in 0..out.nrows() {
                    out[(r, c)] += t[(r, c)] * w;
                }
            }
        }
        out
    }
}

//! The doublet-lattice method (DLM, issue 20; DESIGN.md §4b): the oscillatory kernel of the
//! subsonic lifting-surface integral equation, whose increment over the steady kernel the DLM
//! adds to the vortex lattice (the steady part stays the VLM's horseshoes), integrated along
//! each box's doublet line ([`increment`]) and assembled into `A(k) = A_VLM + A_inc(k)`
//! ([`Oscillatory`], `A(k) dcp = -w`, the VLM's convention).
//!
//! **The kernel**, in Landahl's closed form (Landahl 1967, "Kernel function for
//! nonplanar oscillating surfaces in a subsonic flow", AIAA J. 5(5); as written in Rodden,
//! Giesing and Kálmán 1972, AGARD-CP-80, and Rodden, Taylor and McIntosh 1998, J. Aircraft
//! 35(5)). For a receiving point at `(x0, y0, z0)` from a sending point, with `r1 = sqrt(y0^2 +
//! z0^2)`, `beta^2 = 1 - M^2`, `R = sqrt(x0^2 + beta^2 r1^2)`, `k1 = omega r1 / U` and
//! `u1 = (M R - x0) / (beta^2 r1)`, the kernel is
//! `K = exp(-i omega x0 / U) (K1 T1 / r1^2 + K2 T2 / r1^4)` with
//!
//! - `K1 = I1 + M r1 e^(-i k1 u1) / (R sqrt(1 + u1^2))`,
//! - `K2 = -3 I2 - i k1 M^2 r1^2 e^(-i k1 u1) / (R^2 sqrt(1 + u1^2)) - (M r1 / R) e^(-i k1 u1)
//!   ((1 + u1^2) beta^2 r1^2 / R^2 + 2 + M r1 u1 / R) / (1 + u1^2)^(3/2)`,
//! - `I1 = int_u1^inf e^(-i k1 u) (1 + u^2)^(-3/2) du`, `I2` the same with the power `-5/2`,
//!
//! and `T1`, `T2` the dihedral factors of the two boxes. At `omega = 0` it is the steady kernel,
//! `K10 = 1 + x0 / R`, `K20 = -2 - (x0 / R)(2 + beta^2 r1^2 / R^2)`.
//!
//! **I1 and I2.** Integrating by parts twice reduces both to
//! `I0 = int_u1^inf e^(-i k1 u) f(u) du` and `J0 = int_u1^inf u e^(-i k1 u) f(u) du` with
//! `f = 1 - u / sqrt(1 + u^2)` (derived in the comments of `integrals_ahead`), and `f` is replaced
//! by a sum of exponentials ([`Approximation`]: Desmarais' twelve, which Rodden, Taylor and
//! McIntosh 1998 adopted and PanelAero's quartic DLM uses, error below 2.6e-5; or Laschka's
//! eleven, 1.35e-3), which integrate in closed form. For `u1 < 0`, the evenness of
//! `(1 + u^2)^(-p)` gives `I(u1) = 2 Re I(0) - conj I(-u1)`.
//!
//! **The box integral** (Rodden, Taylor and McIntosh 1998): the numerators
//! `P1 = (K1 e^(-i omega x0 / U) - K10) T1` and `P2 = (K2 e^(-i omega x0 / U) - K20) T2` are
//! fitted by quartics through five points of the doublet line (its ends, quarter points and
//! middle), whose integrals against `1 / r1^2` and `1 / r1^4` are taken in closed form near the
//! line, as finite parts within the box's plane (`|z| <= 1e-3 e`, where the non-planar term
//! vanishes), and by 16-point Gauss-Legendre beyond two half-widths, where the closed forms'
//! recurrences would cancel (both integrate the same quartic). `A_inc = c_box / (8 pi) (int P1 /
//! r1^2 + int P2 / r1^4)`, with the sign that makes `A(k)` continuous with the VLM's `A`;
//! `tests/dlm_reference.rs` checks it against PanelAero to 1e-6 (measured 1e-10).
//!
//! **Evaluation.** [`Oscillatory::assemble_many`] evaluates the kernel a SIMD vector of
//! receivers at a time ([`lanes`], issue 33: the same equations, about 10x faster on one table
//! and 6x on passes of ten), and [`increments`] one receiver at a time: the reference the
//! vector kernel is tested against, and [`Kernel::Scalar`] for `bench dlm`.
//!
//! The sign convention is `e^(+i omega t)`: a quantity `A e^(i omega t)`, so the kernel's
//! retardation is `e^(-i omega x0 / U)`. Frequencies here are `omega / U` [1/m]; the CLI's
//! reduced frequency is Nastran's `k = omega c_ref / (2 U)`.

mod doublet;
mod kernel;
mod lanes;

pub use doublet::{DoubletLine, Receiver, increment, increments};
pub use kernel::{Approximation, KernelFactors, integrals, kernel};

use super::lattice::{Lattice, LatticeModel};
use super::{AeroError, Symmetry};
use faer::c64;

/// How the kernel's increments are evaluated: both give the same matrix to round-off
/// (`lanes::tests`), and `bench dlm` times them side by side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// A SIMD vector of receivers at a time ([`lanes`]): the default.
    Lanes,
    /// One receiver at a time through [`increments`]: the reference, and the code before
    /// issue 33.
    Scalar,
}

/// The oscillatory influence matrix at one reduced frequency: `A(k) = A_VLM + A_inc(k)`
/// (complex, column-major), with the half model's images as the VLM takes them.
pub struct Oscillatory {
    pub matrix: faer::Mat<c64>,
    /// `omega / U` [1/m].
    pub frequency: f64,
    pub mach: f64,
}

impl Oscillatory {
    /// Assembles `A(k)` for `frequency = omega / U` [1/m]: the steady matrix of
    /// [`super::Influence`] plus [`increment`] for every pair, columns in parallel. At
    /// `frequency = 0` the increment is zero (`K1 = K10`, `K2 = K20`) and is not computed.
    pub fn assemble(
        lattice: &Lattice,
        mach: f64,
        frequency: f64,
        symmetry: Symmetry,
        fit: Approximation,
    ) -> Result<Self, AeroError> {
        let mut one = Self::assemble_many(lattice, mach, &[frequency], symmetry, fit)?;
        Ok(one.remove(0))
    }

    /// [`Self::assemble`] at every frequency of `frequencies`, in one pass over the pairs of
    /// panels: what does not depend on the frequency (the geometry, the kernel's exponentials,
    /// the steady matrix) is computed once for all of them, a SIMD vector of receivers at a
    /// time ([`Kernel::Lanes`]).
    pub fn assemble_many(
        lattice: &Lattice,
        mach: f64,
        frequencies: &[f64],
        symmetry: Symmetry,
        fit: Approximation,
    ) -> Result<Vec<Self>, AeroError> {
        Self::assemble_many_with(lattice, mach, frequencies, symmetry, fit, Kernel::Lanes)
    }

    /// [`Self::assemble_many`] with the kernel evaluated by `kernel`.
    pub fn assemble_many_with(
        lattice: &Lattice,
        mach: f64,
        frequencies: &[f64],
        symmetry: Symmetry,
        fit: Approximation,
        kernel: Kernel,
    ) -> Result<Vec<Self>, AeroError> {
        use rayon::prelude::*;
        let steady = super::Influence::assemble(lattice, mach, symmetry)?;
        let n = lattice.len();
        let receivers: Vec<Receiver> = lattice.panels.iter().map(Receiver::of).collect();
        let receiver_lanes = lanes::ReceiverLanes::new(&receivers);
        let image = match (lattice.model, symmetry) {
            (LatticeModel::Full, _) => None,
            (LatticeModel::Half, Symmetry::Symmetric) => Some(1.0),
            (LatticeModel::Half, Symmetry::Antisymmetric) => Some(-1.0),
        };
        let oscillating: Vec<f64> = frequencies.iter().copied().filter(|f| *f != 0.0).collect();
        let m = oscillating.len();
        let arch = pulp::Arch::new();
        // Per sending panel: its column's increments, frequency-major (`[f * n + receiver]`).
        let columns: Vec<Vec<c64>> = lattice
            .panels
            .par_iter()
            .enumerate()
            .map(|(sender, panel)| {
                let mut column = vec![c64::new(0.0, 0.0); m * n];
                if m == 0 {
                    return Ok(column);
                }
                let mut lines = vec![(DoubletLine::of(panel, false), 1.0)];
                if let Some(sign) = image {
                    lines.push((DoubletLine::of(panel, true), sign));
                }
                let edge = |receiver| AeroError::OnDoubletEdge { receiver, sender };
                match kernel {
                    Kernel::Lanes => arch
                        .dispatch(lanes::Column {
                            receivers: &receiver_lanes,
                            lines: &lines,
                            frequencies: &oscillating,
                            mach,
                            fit,
                            column: &mut column,
                        })
                        .map_err(edge)?,
                    Kernel::Scalar => {
                        let mut one = vec![c64::new(0.0, 0.0); m];
                        for (receiver, r) in receivers.iter().enumerate() {
                            for (line, sign) in &lines {
                                one.fill(c64::new(0.0, 0.0));
                                increments(r, line, &oscillating, mach, fit, &mut one)
                                    .ok_or_else(|| edge(receiver))?;
                                for (f, value) in one.iter().enumerate() {
                                    column[f * n + receiver] += *value * *sign;
                                }
                            }
                        }
                    }
                }
                Ok(column)
            })
            .collect::<Result<_, AeroError>>()?;
        let a = steady.matrix();
        let mut next = 0;
        Ok(frequencies
            .iter()
            .map(|&frequency| {
                let matrix = if frequency == 0.0 {
                    faer::Mat::from_fn(n, n, |r, c| c64::new(a[(r, c)], 0.0))
                } else {
                    let f = next;
                    next += 1;
                    faer::Mat::from_fn(n, n, |r, c| {
                        c64::new(a[(r, c)], 0.0) + columns[c][f * n + r]
                    })
                };
                Self {
                    matrix,
                    frequency,
                    mach,
                }
            })
            .collect())
    }

    /// `dcp = -A(k)^-1 w` for one complex downwash per panel.
    ///
    /// # Panics
    /// When `w` does not have one value per panel (the CLI checks the file first).
    pub fn dcp(&self, w: &[c64]) -> Vec<c64> {
        use faer::linalg::solvers::Solve;
        assert_eq!(w.len(), self.matrix.nrows(), "one downwash per panel");
        let rhs = faer::Mat::from_fn(w.len(), 1, |i, _| -w[i]);
        let x = self.matrix.partial_piv_lu().solve(&rhs);
        (0..w.len()).map(|i| x[(i, 0)]).collect()
    }
}

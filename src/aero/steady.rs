//! The steady VLM solver: the LU factorisation of `A = D diag(c / 2)` and pressure solves.
//!
//! `dcp = Qjj w = -A^-1 w` (paper Eq. 2). `Qjj` itself is never formed: one solve costs two
//! triangular sweeps. The factorisation is done in place in the buffer the matrix was assembled
//! in, so a flight point costs one `n x n` f64 matrix of memory.

use super::aic::assemble_into;
use super::condition::{inverse_one_norm, one_norm};
use super::lattice::Lattice;
use super::{AeroError, Symmetry};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{Mat, MatMut, MatRef, Par};

/// The influence matrix of one lattice at one Mach number and symmetry, assembled, not factored.
pub struct Influence {
    n: usize,
    matrix: Vec<f64>,
    pub mach: f64,
    pub symmetry: Symmetry,
}

/// A factored influence matrix: maps any downwash to pressure coefficients.
pub struct SteadyVlm {
    n: usize,
    lu: Vec<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    condition: f64,
    pub mach: f64,
    pub symmetry: Symmetry,
}

/// The largest 1-norm condition number of an influence matrix that is solved. Sound lattices
/// are far below it (the reference aircraft's is 2.0e2, a cosine-spaced elliptic wing's with
/// sub-millimetre tip panels 1.6e2, a biplane with a 0.1 m gap 1e2-1e3: `tests/vlm_reference.rs`);
/// two coincident panels give two equal rows and a condition of 1e16 or more, at which no digit
/// of the pressures can be trusted.
pub const MAX_CONDITION: f64 = 1e12;

impl Influence {
    pub fn assemble(lattice: &Lattice, mach: f64, symmetry: Symmetry) -> Result<Self, AeroError> {
        let n = lattice.len();
        let mut matrix = vec![0.0; n * n];
        assemble_into(lattice, mach, symmetry, &mut matrix)?;
        Ok(Self {
            n,
            matrix,
            mach,
            symmetry,
        })
    }

    /// `A = D diag(c / 2)`, column-major.
    pub fn matrix(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.matrix, self.n, self.n)
    }

    /// LU with partial pivoting, in place, refused when the matrix is singular or its
    /// condition exceeds [`MAX_CONDITION`].
    pub fn factor(mut self, par: Par) -> Result<SteadyVlm, AeroError> {
        let n = self.n;
        let norm = one_norm(n, &self.matrix);
        let mut perm = vec![0usize; n];
        let mut perm_inv = vec![0usize; n];
        let params = Default::default();
        let mut scratch =
            MemBuffer::new(factor::lu_in_place_scratch::<usize, f64>(n, n, par, params));
        let a = MatMut::from_column_major_slice_mut(&mut self.matrix, n, n);
        factor::lu_in_place(
            a,
            &mut perm,
            &mut perm_inv,
            par,
            MemStack::new(&mut scratch),
            params,
        );
        let lu = self.matrix;
        if let Some(index) = (0..n).find(|&i| {
            let pivot = lu[i * n + i];
            pivot == 0.0 || !pivot.is_finite()
        }) {
            return Err(AeroError::Singular {
                index,
                closest: None,
            });
        }
        let condition = norm * factored_inverse_one_norm(n, &lu, &perm, &perm_inv);
        if condition.is_nan() || condition > MAX_CONDITION {
            return Err(AeroError::NearSingular {
                condition,
                closest: None,
            });
        }
        Ok(SteadyVlm {
            n,
            lu,
            perm,
            perm_inv,
            condition,
            mach: self.mach,
            symmetry: self.symmetry,
        })
    }
}

impl SteadyVlm {
    /// Assembles and factors in one go, in parallel on the global rayon pool.
    /// A singular or near-singular matrix's error names the two panels whose collocation
    /// points are closest, the usual cause.
    pub fn new(lattice: &Lattice, mach: f64, symmetry: Symmetry) -> Result<Self, AeroError> {
        Influence::assemble(lattice, mach, symmetry)?
            .factor(super::faer_par())
            .map_err(|mut e| {
                if let AeroError::Singular { closest, .. }
                | AeroError::NearSingular { closest, .. } = &mut e
                {
                    *closest = closest_collocation_points(lattice);
                }
                e
            })
    }

    /// The estimated 1-norm condition number of the influence matrix (see
    /// [`super::condition`]).
    pub fn condition(&self) -> f64 {
        self.condition
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// `dcp = Qjj w` for one downwash vector.
    pub fn dcp(&self, w: &[f64]) -> Vec<f64> {
        let mut columns = Mat::from_fn(self.n, 1, |i, _| w[i]);
        self.dcp_in_place(columns.as_mut(), Par::Seq);
        columns.col(0).iter().copied().collect()
    }

    /// Overwrites each column of `w` with its `dcp = Qjj w`.
    pub fn dcp_in_place(&self, mut w: MatMut<'_, f64>, par: Par) {
        assert_eq!(w.nrows(), self.n, "downwash has the wrong length");
        let n = self.n;
        let lu = MatRef::from_column_major_slice(&self.lu, n, n);
        let perm = PermRef::new_checked(&self.perm, &self.perm_inv, n);
        let mut scratch = MemBuffer::new(solve::solve_in_place_scratch::<usize, f64>(
            n,
            w.ncols(),
            par,
        ));
        solve::solve_in_place(lu, lu, perm, w.as_mut(), par, MemStack::new(&mut scratch));
        for j in 0..w.ncols() {
            for i in 0..n {
                w[(i, j)] = -w[(i, j)];
            }
        }
    }
}

/// The two panels whose collocation points are closest, and their distance [m].
fn closest_collocation_points(lattice: &Lattice) -> Option<(usize, usize, f64)> {
    let panels = &lattice.panels;
    let mut closest: Option<(usize, usize, f64)> = None;
    for a in 0..panels.len() {
        for b in a + 1..panels.len() {
            let d = (panels[a].j - panels[b].j).norm();
            if closest.is_none_or(|(_, _, best)| d < best) {
                closest = Some((a, b, d));
            }
        }
    }
    closest
}

/// A lower bound on `||A^-1||_1` from a few solves with the LU factors of `A`.
fn factored_inverse_one_norm(n: usize, lu: &[f64], perm: &[usize], perm_inv: &[usize]) -> f64 {
    let lu = MatRef::from_column_major_slice(lu, n, n);
    let perm = PermRef::new_checked(perm, perm_inv, n);
    let mut scratch = MemBuffer::new(solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq));
    let mut transpose_scratch = MemBuffer::new(
        solve::solve_transpose_in_place_scratch::<usize, f64>(n, 1, Par::Seq),
    );
    inverse_one_norm(
        n,
        |x| {
            let rhs = MatMut::from_column_major_slice_mut(x, n, 1);
            solve::solve_in_place(lu, lu, perm, rhs, Par::Seq, MemStack::new(&mut scratch));
        },
        |x| {
            let rhs = MatMut::from_column_major_slice_mut(x, n, 1);
            solve::solve_transpose_in_place(
                lu,
                lu,
                perm,
                rhs,
                Par::Seq,
                MemStack::new(&mut transpose_scratch),
            );
        },
    )
}

//! CPU twin of the `influence` kernel: `G = H[:, rows] B` for each region. The columns of `H`
//! that the region covers are gathered into a dense block and multiplied by the dense `B`
//! with faer's f32 GEMM: `B` has at most 9 of its 12-60 entries per row set, but a
//! vectorised GEMM on the zeros still beats a sparse product here (the sparse axpys of
//! `rows(H) x nnz(B)` ran at 8 GFLOP/s, the GEMM at 60-80). Regions in parallel, each GEMM on
//! one thread.

use crate::backend::{BackendError, DenseF32, SparseBasis};
use faer::{Accum, Mat, Par};
use rayon::prelude::*;

pub fn influence(
    operator: &DenseF32,
    bases: &[SparseBasis],
) -> Result<Vec<DenseF32>, BackendError> {
    bases
        .par_iter()
        .map(|basis| {
            let k = basis.n_rows();
            for &column in &basis.row_column {
                if column as usize >= operator.columns {
                    return Err(BackendError::Shape {
                        column: column as usize,
                        columns: operator.columns,
                    });
                }
            }
            let h = Mat::<f32>::from_fn(operator.rows, k, |r, c| {
                operator.get(r, basis.row_column[c] as usize)
            });
            let mut b = Mat::<f32>::zeros(k, basis.n_ctrl);
            for r in 0..k {
                for e in basis.row_start[r] as usize..basis.row_start[r + 1] as usize {
                    b[(r, basis.columns[e] as usize)] += basis.values[e];
                }
            }
            let mut g = Mat::<f32>::zeros(operator.rows, basis.n_ctrl);
            faer::linalg::matmul::matmul(
                g.as_mut(),
                Accum::Replace,
                h.as_ref(),
                b.as_ref(),
                1.0,
                Par::Seq,
            );
            let mut out = DenseF32::zeros(operator.rows, basis.n_ctrl);
            for c in 0..basis.n_ctrl {
                for (r, v) in out.column_mut(c).iter_mut().enumerate() {
                    *v = g[(r, c)];
                }
            }
            Ok(out)
        })
        .collect()
}

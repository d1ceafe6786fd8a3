//! CPU twin of the `influence` kernel: `G = H[:, rows] B` for each region, as axpys of `H`'s
//! contiguous f32 columns (`G[:, c] += B[r, c] H[:, column(r)]`), which is `rows(H) x nnz(B)`
//! multiply-adds: the useful work of the product, without the zeros of a dense `B`. Regions in
//! parallel.

use crate::backend::{BackendError, DenseF32, SparseBasis};
use rayon::prelude::*;

pub fn influence(
    operator: &DenseF32,
    bases: &[SparseBasis],
) -> Result<Vec<DenseF32>, BackendError> {
    bases
        .par_iter()
        .map(|basis| {
            let mut g = DenseF32::zeros(operator.rows, basis.n_ctrl);
            for r in 0..basis.n_rows() {
                let column = basis.row_column[r] as usize;
                if column >= operator.columns {
                    return Err(BackendError::Shape {
                        column,
                        columns: operator.columns,
                    });
                }
                let h = operator.column(column);
                for k in basis.row_start[r] as usize..basis.row_start[r + 1] as usize {
                    let v = basis.values[k];
                    let target = g.column_mut(basis.columns[k] as usize);
                    for (t, x) in target.iter_mut().zip(h) {
                        *t += v * x;
                    }
                }
            }
            Ok(g)
        })
        .collect()
}

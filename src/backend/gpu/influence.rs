//! Host side of the `influence` kernel: `H` uploaded once per call, every basis turned into
//! columns (the panels and values of each control point), and the batch cut into chunks whose
//! `G` fits the largest storage binding.

use super::device::{Gpu, grid};
use crate::backend::{BackendError, DenseF32, SparseBasis};

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    rows: u32,
    columns: u32,
    pad: [u32; 2],
}

/// Control point `c` of a basis as `(H column, value)` entries, for every `c`.
fn by_column(basis: &SparseBasis) -> Vec<Vec<(u32, f32)>> {
    let mut columns = vec![Vec::new(); basis.n_ctrl];
    for (k, &panel) in basis.row_column.iter().enumerate() {
        for e in basis.row_start[k] as usize..basis.row_start[k + 1] as usize {
            columns[basis.columns[e] as usize].push((panel, basis.values[e]));
        }
    }
    columns
}

pub fn influence(
    gpu: &Gpu,
    operator: &DenseF32,
    bases: &[SparseBasis],
) -> Result<Vec<DenseF32>, BackendError> {
    for basis in bases {
        if let Some(&column) = basis
            .row_column
            .iter()
            .find(|&&c| c as usize >= operator.columns)
        {
            return Err(BackendError::Shape {
                column: column as usize,
                columns: operator.columns,
            });
        }
    }
    let rows = operator.rows as u64;
    if 4 * rows * operator.columns as u64 > gpu.max_binding() {
        return Err(BackendError::Device(format!(
            "the operator ({} x {}) is larger than the adapter's largest storage binding",
            operator.rows, operator.columns
        )));
    }
    let h = gpu.upload("influence.h", bytemuck::cast_slice(&operator.data), false);
    let max_columns = (gpu.max_binding() / (4 * rows.max(1))).min(1 << 24);
    let mut out = Vec::with_capacity(bases.len());
    let mut start = 0;
    while start < bases.len() {
        let (mut end, mut columns) = (start, 0u64);
        while end < bases.len()
            && (end == start || columns + (bases[end].n_ctrl as u64) <= max_columns)
        {
            columns += bases[end].n_ctrl as u64;
            end += 1;
        }
        let (mut column_start, mut panel, mut value) = (vec![0u32], Vec::new(), Vec::new());
        for basis in &bases[start..end] {
            for entries in by_column(basis) {
                for (p, v) in entries {
                    panel.push(p);
                    value.push(v);
                }
                column_start.push(panel.len() as u32);
            }
        }
        let params = Params {
            rows: operator.rows as u32,
            columns: columns as u32,
            pad: [0; 2],
        };
        let bytes = 4 * rows * columns;
        let g = gpu.output("influence.g", bytes);
        let limit = gpu.limits.max_compute_workgroups_per_dimension;
        let [y, z, _] = grid(columns as u32, limit);
        let read = gpu.run(
            &gpu.pipelines.influence,
            &[
                &gpu.upload("influence.params", bytemuck::bytes_of(&params), true),
                &h,
                &gpu.upload(
                    "influence.start",
                    bytemuck::cast_slice(&column_start),
                    false,
                ),
                &gpu.upload("influence.panel", bytemuck::cast_slice(&panel), false),
                &gpu.upload("influence.value", bytemuck::cast_slice(&value), false),
                &g,
            ],
            [(operator.rows as u32).div_ceil(64), y, z],
            &[(&g, bytes)],
        )?;
        let g: &[f32] = bytemuck::cast_slice(&read[0]);
        let mut offset = 0;
        for basis in &bases[start..end] {
            let n = operator.rows * basis.n_ctrl;
            out.push(DenseF32 {
                rows: operator.rows,
                columns: basis.n_ctrl,
                data: g[offset..offset + n].to_vec(),
            });
            offset += n;
        }
        start = end;
    }
    Ok(out)
}

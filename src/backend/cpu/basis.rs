//! CPU twin of the `basis` kernel: each region's basis built in f64 by
//! [`crate::movables::BasisMatrix`] (the one definition of the coverage weighting), then stored
//! in f32 with the surface's panel columns as row indices. Regions in parallel.

use crate::backend::{BackendError, SparseBasis, surface_columns};
use crate::movables::{BasisMatrix, Region, SplineSurface, SurfacePanels, SurfaceSpec};
use rayon::prelude::*;

pub fn basis(
    panels: &SurfacePanels,
    regions: &[Region],
    spec: SurfaceSpec,
) -> Result<Vec<SparseBasis>, BackendError> {
    let column_of = surface_columns(panels);
    regions
        .par_iter()
        .enumerate()
        .map_init(BasisMatrix::default, |scratch, (index, region)| {
            let spline = SplineSurface::new(*region, spec, panels.span_m)
                .map_err(|error| BackendError::Region { index, error })?;
            scratch.build_into(&spline, panels);
            let mut out = SparseBasis {
                n_ctrl: scratch.n_ctrl,
                row_column: Vec::with_capacity(scratch.rows.len()),
                row_start: Vec::with_capacity(scratch.rows.len() + 1),
                columns: Vec::with_capacity(scratch.columns.len()),
                values: Vec::with_capacity(scratch.values.len()),
            };
            for row in &scratch.rows {
                out.row_column.push(column_of[row.panel]);
                out.row_start.push(out.columns.len() as u32);
                let range = row.start as usize..row.end as usize;
                out.columns
                    .extend_from_slice(&scratch.columns[range.clone()]);
                out.values
                    .extend(scratch.values[range].iter().map(|v| *v as f32));
            }
            out.row_start.push(out.columns.len() as u32);
            Ok(out)
        })
        .collect()
}

//! Host side of the `basis` kernel: the surface's panels in the CPU twin's row order (strips
//! root to tip, each from the trailing edge forward), the regions' knot vectors, one
//! invocation per (region, panel), and the compaction of the covered panels into
//! [`SparseBasis`] rows.

use super::device::{Gpu, grid};
use crate::backend::{BackendError, SparseBasis, cpu, surface_columns};
use crate::movables::{Region, SplineSurface, SurfacePanels, SurfaceSpec};

/// The highest degree the kernel evaluates (its `MAX_DEGREE`): the movables layer's, so that
/// every basis a region can have runs on the GPU.
const MAX_DEGREE: usize = crate::movables::knots::MAX_DEGREE;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    regions: u32,
    panels: u32,
    degree_u: u32,
    degree_v: u32,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct RegionData {
    y1: f32,
    y2: f32,
    c_mov: f32,
    knots_u: u32,
    knots_v: u32,
    n_ctrl_u: u32,
    n_ctrl_v: u32,
    pad: u32,
}

pub fn bases(
    gpu: &Gpu,
    panels: &SurfacePanels,
    regions: &[Region],
    spec: SurfaceSpec,
) -> Result<Vec<SparseBasis>, BackendError> {
    if spec.degree_u > MAX_DEGREE || spec.degree_v > MAX_DEGREE {
        return cpu::basis::basis(panels, regions, spec);
    }
    let column_of = surface_columns(panels);
    let order: Vec<(usize, [f32; 4])> = panels
        .strips
        .iter()
        .flat_map(|s| {
            s.panels.iter().rev().map(|&(panel, [c0, c1])| {
                let data = [s.eta[0], s.eta[1], c0, c1].map(|v| v as f32);
                (panel, data)
            })
        })
        .collect();
    let surfaces: Vec<SplineSurface> = regions
        .iter()
        .enumerate()
        .map(|(index, region)| {
            SplineSurface::new(*region, spec, panels.span_m)
                .map_err(|error| BackendError::Region { index, error })
        })
        .collect::<Result<_, _>>()?;
    let values_per_panel = (spec.degree_u + 1) * (spec.degree_v + 1);
    let bytes_per_region = (order.len() * values_per_panel * 4).max(order.len() * 16) as u64;
    let per_chunk = (gpu.max_binding() / bytes_per_region.max(1)).clamp(1, 1 << 16) as usize;
    let panel_data: Vec<[f32; 4]> = order.iter().map(|(_, d)| *d).collect();
    let panel_buffer = gpu.upload("basis.panels", bytemuck::cast_slice(&panel_data), false);
    let mut out = Vec::with_capacity(regions.len());
    for chunk in surfaces.chunks(per_chunk) {
        let (mut knots, mut data) = (Vec::new(), Vec::with_capacity(chunk.len()));
        for s in chunk {
            let (knots_u, knots_v) = (
                knots.len() as u32,
                (knots.len() + s.knots_u.knots.len()) as u32,
            );
            knots.extend(
                s.knots_u
                    .knots
                    .iter()
                    .chain(&s.knots_v.knots)
                    .map(|k| *k as f32),
            );
            data.push(RegionData {
                y1: s.region.y1 as f32,
                y2: s.region.y2 as f32,
                c_mov: s.region.c_mov as f32,
                knots_u,
                knots_v,
                n_ctrl_u: s.n_ctrl_u() as u32,
                n_ctrl_v: s.knots_v.n_basis() as u32,
                pad: 0,
            });
        }
        let n = (chunk.len() * order.len()) as u64;
        let params = Params {
            regions: chunk.len() as u32,
            panels: order.len() as u32,
            degree_u: spec.degree_u as u32,
            degree_v: spec.degree_v as u32,
        };
        let first = gpu.output("basis.first", 16 * n);
        let values = gpu.output("basis.values", 4 * n * values_per_panel as u64);
        let read = gpu.run(
            &gpu.pipelines.basis,
            &[
                &gpu.upload("basis.params", bytemuck::bytes_of(&params), true),
                &panel_buffer,
                &gpu.upload("basis.regions", bytemuck::cast_slice(&data), false),
                &gpu.upload("basis.knots", bytemuck::cast_slice(&knots), false),
                &first,
                &values,
            ],
            grid(
                (n as u32).div_ceil(64),
                gpu.limits.max_compute_workgroups_per_dimension,
            ),
            &[(&first, 16 * n), (&values, 4 * n * values_per_panel as u64)],
        )?;
        let first: &[[u32; 4]] = bytemuck::cast_slice(&read[0]);
        let values: &[f32] = bytemuck::cast_slice(&read[1]);
        for (k, surface) in chunk.iter().enumerate() {
            out.push(compact(
                surface,
                spec,
                &order,
                &column_of,
                &first[k * order.len()..],
                &values[k * order.len() * values_per_panel..],
            ));
        }
    }
    Ok(out)
}

/// The covered panels of one region as compressed rows.
fn compact(
    surface: &SplineSurface,
    spec: SurfaceSpec,
    order: &[(usize, [f32; 4])],
    column_of: &[u32],
    first: &[[u32; 4]],
    values: &[f32],
) -> SparseBasis {
    let n_u = surface.n_ctrl_u();
    let values_per_panel = (spec.degree_u + 1) * (spec.degree_v + 1);
    let mut basis = SparseBasis {
        n_ctrl: surface.n_ctrl(),
        ..SparseBasis::default()
    };
    for (j, (panel, _)) in order.iter().enumerate() {
        let [iu, iv, covered, _] = first[j];
        if covered == 0 {
            continue;
        }
        basis.row_column.push(column_of[*panel]);
        basis.row_start.push(basis.columns.len() as u32);
        for b in 0..=spec.degree_v {
            for a in 0..=spec.degree_u {
                basis
                    .columns
                    .push(((iu as usize + a) + n_u * (iv as usize + b)) as u32);
                basis
                    .values
                    .push(values[j * values_per_panel + a + (spec.degree_u + 1) * b]);
            }
        }
    }
    basis.row_start.push(basis.columns.len() as u32);
    basis
}

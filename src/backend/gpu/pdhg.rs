//! Host side of the `pdhg` kernel: each problem put in the kernel's row order (objective rows
//! first) and preconditioned as the CPU twin does ([`precondition`]), packed into flat arrays,
//! screened by one workgroup per (problem, block of 16 weightings), and each returned point
//! scored in f64 by [`ScreenProblem::evaluate`].
//!
//! The kernel keeps its iterates in a storage buffer, so no row or column count is too large
//! for it. One limit is left, and only where a dispatch's loop trips are capped (lavapipe): a
//! problem whose one iteration and one restart check need more than [`TRIPS_PER_DISPATCH`]
//! trips (about 1000 rows by 100 columns) is screened by the CPU twin, and
//! [`device_of`] says so, so that the reports count it on the CPU.

use super::device::{Gpu, grid};
use crate::backend::cpu::SimdLevel;
use crate::backend::cpu::pdhg as cpu_pdhg;
use crate::backend::scaling::{Scaled, precondition};
use crate::backend::screen::{RowKind, ScreenProblem, Screened};
use crate::backend::{BackendError, Device};
use rayon::prelude::*;

/// The kernel's `LANES` and restart period (the CPU twin's).
const LANES: usize = 16;
const RESTART: u32 = 64;
const WORKGROUP: usize = 128;
/// Loop trips one dispatch may run per invocation: lavapipe (Mesa 22.3) ends any loop nest
/// after 65535.
const TRIPS_PER_DISPATCH: usize = 60_000;
/// Infinite bounds enter the kernel as this (WGSL may assume floats are finite).
const HUGE: f32 = 1e30;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    problems: u32,
    weightings: u32,
    chunks: u32,
    iterations: u32,
    restart: u32,
    first: u32,
    last: u32,
    pad: u32,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Header {
    matrix: u32,
    row: u32,
    column: u32,
    rows: u32,
    columns: u32,
    objective_rows: u32,
    step: f32,
    best: u32,
    state: u32,
    pad: [u32; 3],
}

/// What the kernel reads of a batch of problems.
#[derive(Default)]
struct Packed {
    headers: Vec<Header>,
    matrix: Vec<f32>,
    row_step: Vec<[f32; 4]>,
    row_score: Vec<[f32; 4]>,
    column_data: Vec<[f32; 4]>,
    best_len: usize,
    state_len: usize,
    /// The largest loop trips of one iteration, and of one restart check, over the problems.
    trips: [usize; 2],
}

fn finite(v: f32) -> f32 {
    v.clamp(-HUGE, HUGE)
}

impl Packed {
    fn push(&mut self, problem: &ScreenProblem, scaled: &Scaled, weightings: usize, chunks: usize) {
        let objective_rows = problem.objective_rows();
        self.headers.push(Header {
            matrix: self.matrix.len() as u32,
            row: self.row_step.len() as u32,
            column: self.column_data.len() as u32,
            rows: scaled.rows as u32,
            columns: scaled.columns as u32,
            objective_rows: objective_rows as u32,
            step: scaled.step,
            best: self.best_len as u32,
            state: self.state_len as u32,
            pad: [0; 3],
        });
        // The points, then each weighting's dual penalty.
        self.best_len += weightings * (scaled.columns + 1);
        let (n_x, n_y) = (LANES * scaled.columns, LANES * scaled.rows);
        self.state_len += chunks * (4 * n_x + 2 * n_y + 2 * LANES + 1);
        let trips = trips(scaled.rows, scaled.columns);
        self.trips = [self.trips[0].max(trips[0]), self.trips[1].max(trips[1])];
        self.matrix.extend_from_slice(&scaled.by_row);
        for (r, kind) in problem.kinds.iter().enumerate() {
            let (d, s) = (scaled.offset[r], scaled.row_scale[r]);
            match *kind {
                RowKind::Objective { group } => {
                    self.row_step.push([d, 1.0 / s, 0.0, 0.0]);
                    self.row_score.push([0.0, 0.0, 0.0, f32::from(group)]);
                }
                RowKind::Interval { lo, hi } => {
                    let magnitude = |v: f32| if v.is_finite() { v.abs() } else { 0.0 };
                    let scale = magnitude(lo).max(magnitude(hi)).max(1e-30);
                    self.row_step
                        .push([d, 1.0 / s, finite(lo * s - d), finite(hi * s - d)]);
                    self.row_score
                        .push([finite(lo), finite(hi), 1.0 / scale, 2.0]);
                }
            }
        }
        for c in 0..scaled.columns {
            self.column_data.push([
                finite(scaled.lower[c]),
                finite(scaled.upper[c]),
                scaled.column_scale[c],
                0.0,
            ]);
        }
    }

    fn bytes(&self) -> u64 {
        4 * (self.matrix.len() + 4 * (self.row_step.len() + self.column_data.len())) as u64
    }
}

/// The kernel's loop trips for a problem of `rows` and `columns`: of one iteration, and of one
/// restart check.
fn trips(rows: usize, columns: usize) -> [usize; 2] {
    let (x_count, y_count) = (
        (LANES * columns).div_ceil(WORKGROUP),
        (LANES * rows).div_ceil(WORKGROUP),
    );
    let iteration = x_count * (rows + 1) + y_count * (columns + 1) + 1;
    let check = 4 * y_count * (columns + 1) + 9 * x_count + 4 * y_count + 4 * LANES;
    [iteration, check]
}

/// Where [`screen`] screens `problem`: the kernel, unless one iteration and one check of it
/// would not fit one dispatch (see the module docs).
pub(super) fn device_of(problem: &ScreenProblem) -> Device {
    let [iteration, check] = trips(problem.n_rows(), problem.n_variables());
    if iteration + check <= TRIPS_PER_DISPATCH {
        Device::Gpu
    } else {
        Device::Cpu
    }
}

pub fn screen(
    gpu: &Gpu,
    problems: &[ScreenProblem],
    weights: &[[f32; 2]],
    iterations: usize,
) -> Result<Vec<Vec<Screened>>, BackendError> {
    let cpu_level = SimdLevel::from_env().unwrap_or_else(|_| SimdLevel::best());
    let mut out: Vec<Option<Vec<Screened>>> = problems
        .par_iter()
        .map(|p| {
            (device_of(p) == Device::Cpu).then(|| cpu_pdhg::pdhg(cpu_level, p, weights, iterations))
        })
        .collect();
    let on_gpu: Vec<usize> = (0..problems.len()).filter(|&i| out[i].is_none()).collect();
    // The kernel's row order; the points it returns are the same in either order.
    let reordered: Vec<Option<ScreenProblem>> = on_gpu
        .par_iter()
        .map(|&i| problems[i].with_objective_rows_first())
        .collect();
    let kernel_problem =
        |k: usize| -> &ScreenProblem { reordered[k].as_ref().unwrap_or(&problems[on_gpu[k]]) };
    let scaled: Vec<Scaled> = (0..on_gpu.len())
        .into_par_iter()
        .map(|k| precondition(kernel_problem(k)))
        .collect();
    let chunks = weights.len().div_ceil(LANES).max(1);
    let budget = gpu.max_binding() / 2;
    let max_groups = u64::from(gpu.limits.max_compute_workgroups_per_dimension).pow(2);
    let mut start = 0;
    while start < on_gpu.len() {
        let mut packed = Packed::default();
        let mut end = start;
        while end < on_gpu.len()
            && (end == start
                || (packed.bytes() < budget
                    && 4 * (packed.best_len + weights.len() * (scaled[end].columns + 1))
                        < budget as usize
                    && 4 * packed.state_len < budget as usize
                    && ((end - start + 1) * chunks) as u64 <= max_groups))
        {
            packed.push(kernel_problem(end), &scaled[end], weights.len(), chunks);
            end += 1;
        }
        let best = run_chunk(gpu, &packed, weights, iterations, chunks)?;
        for (k, &i) in on_gpu[start..end].iter().enumerate() {
            let header = packed.headers[k];
            let n = header.columns as usize;
            out[i] = Some(
                weights
                    .iter()
                    .enumerate()
                    .map(|(w, weight)| {
                        let at = header.best as usize + w * n;
                        let penalty = best[header.best as usize + weights.len() * n + w];
                        problems[i].evaluate(&best[at..at + n], *weight, f64::from(penalty))
                    })
                    .collect(),
            );
        }
        start = end;
    }
    Ok(out.into_iter().map(|o| o.unwrap_or_default()).collect())
}

/// The blocks of iterations `[first, last]` of one screen: the largest power of two up to the
/// restart period whose loop trips fit one dispatch, so that every restart check ends a block.
fn blocks(iterations: usize, [per_iteration, per_check]: [usize; 2]) -> Vec<[u32; 2]> {
    let mut size = RESTART as usize;
    while size > 1 && size * per_iteration + per_check > TRIPS_PER_DISPATCH {
        size /= 2;
    }
    let mut out = Vec::new();
    let mut first = 1;
    while first <= iterations.max(1) {
        let last = (first + size - 1).min(iterations);
        out.push([first as u32, last as u32]);
        first += size;
    }
    out
}

fn run_chunk(
    gpu: &Gpu,
    packed: &Packed,
    weights: &[[f32; 2]],
    iterations: usize,
    chunks: usize,
) -> Result<Vec<f32>, BackendError> {
    let parameters: Vec<Vec<u8>> = blocks(iterations, packed.trips)
        .into_iter()
        .map(|[first, last]| {
            let params = Params {
                problems: packed.headers.len() as u32,
                weightings: weights.len() as u32,
                chunks: chunks as u32,
                iterations: iterations as u32,
                restart: RESTART,
                first,
                last,
                pad: 0,
            };
            bytemuck::bytes_of(&params).to_vec()
        })
        .collect();
    let bytes = 4 * packed.best_len as u64;
    let best = gpu.output("pdhg.best", bytes);
    let state = gpu.output("pdhg.state", 4 * packed.state_len as u64);
    let params = gpu.upload("pdhg.params", &parameters[0], true);
    let groups = (packed.headers.len() * chunks) as u32;
    let read = gpu.run_blocks(
        &gpu.pipelines.pdhg,
        &[
            &params,
            &gpu.upload(
                "pdhg.problems",
                bytemuck::cast_slice(&packed.headers),
                false,
            ),
            &gpu.upload("pdhg.matrix", bytemuck::cast_slice(&packed.matrix), false),
            &gpu.upload(
                "pdhg.row_step",
                bytemuck::cast_slice(&packed.row_step),
                false,
            ),
            &gpu.upload(
                "pdhg.row_score",
                bytemuck::cast_slice(&packed.row_score),
                false,
            ),
            &gpu.upload(
                "pdhg.columns",
                bytemuck::cast_slice(&packed.column_data),
                false,
            ),
            &gpu.upload("pdhg.weights", bytemuck::cast_slice(weights), false),
            &best,
            &state,
        ],
        grid(groups, gpu.limits.max_compute_workgroups_per_dimension),
        Some((&params, &parameters)),
        &[(&best, bytes)],
    )?;
    Ok(bytemuck::cast_slice(&read[0]).to_vec())
}

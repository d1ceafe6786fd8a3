//! `bench backends`: the backend's batched stages on the reference aircraft at flight point 8
//! (12.8 kPa) for a batch of regions x 11 weightings: bases, influence products (with faer's
//! f32 GEMM on the same shapes, in the same run), screening throughput on 1 and on all
//! threads, and the screening quality against clarabel on a sample.

use crate::backend::cpu::CpuBackend;
use crate::backend::screen::{ITERATIONS, ScreenProblem};
use crate::backend::select::Selected;
use crate::backend::{self, Backend, DenseF32, SparseBasis};
use crate::movables::{Region, SplineSurface, SurfacePanels, SurfaceSpec};
use crate::optimise::lp::LpSolver;
use crate::optimise::operator::SurfaceOperator;
use crate::optimise::outcome::mla_state;
use crate::optimise::problem::{self, Chordwise, Limits, MlaData, Weights};
use crate::optimise::{AffineModel, screen};
use crate::trim::{EnvelopeStation, TrimSetup};
use std::time::Instant;

/// The 11 weightings `[w_hinge, w_rbm]` of a screen.
pub fn weightings() -> Vec<[f32; 2]> {
    (0..11)
        .map(|k| [1.05 - k as f32 / 10.0, 0.05 + k as f32 / 10.0])
        .collect()
}

struct Context {
    setup: TrimSetup,
    envelope: Vec<EnvelopeStation>,
    operator: SurfaceOperator,
    panels: SurfacePanels,
    limits: Limits,
    points: Vec<crate::trim::FlightPointSetup>,
}

/// Flight point 8 (Mach 0.78, 12.8 kPa), counted from 0.
const POINT: usize = 7;

struct Candidate {
    region: Region,
    model: AffineModel,
    budgets: Vec<[f64; 2]>,
    rbm_clean_nm: f64,
    hinge_max_nm: f64,
}

impl Candidate {
    fn data<'a>(&'a self, c: &'a Context) -> MlaData<'a> {
        MlaData {
            limits: c.limits,
            load_factor: 2.5,
            budgets: &self.budgets,
            envelope: &c.envelope,
            rbm_clean_nm: self.rbm_clean_nm,
            hinge_roll_nm: 0.0,
            hinge_max_nm: self.hinge_max_nm,
            chordwise: Chordwise::Rigid,
        }
    }
}

/// A region's candidate: its affine model from a backend's influence products (`products`,
/// symmetric and antisymmetric), or from the exact f64 products when `None`.
fn candidate(c: &Context, region: Region, products: Option<[&DenseF32; 2]>) -> Option<Candidate> {
    let spline = SplineSurface::new(region, SurfaceSpec::default(), c.panels.span_m).ok()?;
    let (setup, point, panels) = (&c.setup, &c.points[POINT], c.panels.clone());
    let model = match products {
        Some(g) => AffineModel::from_influence(setup, point, &c.operator, spline, panels, g),
        None => AffineModel::from_operator(setup, point, &c.operator, spline, panels),
    }
    .ok()?;
    let budgets = vec![c.limits.movable.flaperon; model.n_ctrl()];
    let zero = vec![0.0; model.n_ctrl()];
    let (a, e) = problem::trim_symmetric(&model, 2.5, &zero)?;
    let rbm_clean_nm = model.evaluate_symmetric(2.5, a, e, &zero)[model.rbm_row()].abs();
    let hinge_max_nm = problem::hinge_reach_nm(&model, 2.5, &budgets)?;
    Some(Candidate {
        region,
        model,
        budgets,
        rbm_clean_nm,
        hinge_max_nm,
    })
}

/// Seconds of `f` on a pool of `threads`.
fn timed<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> anyhow::Result<(T, f64)> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let start = Instant::now();
    let value = pool.install(f);
    Ok((value, start.elapsed().as_secs_f64()))
}

/// faer's f32 GEMM alone on each region's dense shapes `H[:, region] (rows x k) * B (k x n)`,
/// regions in parallel on `threads` threads and each GEMM on one, as the CPU influence runs
/// them (without its gather of `H`'s columns and its copy out): GFLOP/s.
fn faer_gemm_gflops(h: &DenseF32, bases: &[SparseBasis], threads: usize) -> anyhow::Result<f64> {
    use rayon::prelude::*;
    let operands: Vec<(faer::Mat<f32>, faer::Mat<f32>)> = bases
        .iter()
        .map(|basis| {
            let k = basis.n_rows();
            let a =
                faer::Mat::<f32>::from_fn(h.rows, k, |r, c| h.get(r, basis.row_column[c] as usize));
            let mut b = faer::Mat::<f32>::zeros(k, basis.n_ctrl);
            for r in 0..k {
                for e in basis.row_start[r] as usize..basis.row_start[r + 1] as usize {
                    b[(r, basis.columns[e] as usize)] += basis.values[e];
                }
            }
            (a, b)
        })
        .collect();
    let flops: f64 = operands
        .iter()
        .map(|(a, b)| 2.0 * (a.nrows() * a.ncols() * b.ncols()) as f64)
        .sum();
    let (products, seconds) = timed(threads, || {
        operands
            .par_iter()
            .map(|(a, b)| {
                let mut g = faer::Mat::<f32>::zeros(a.nrows(), b.ncols());
                faer::linalg::matmul::matmul(
                    g.as_mut(),
                    faer::Accum::Replace,
                    a.as_ref(),
                    b.as_ref(),
                    1.0,
                    faer::Par::Seq,
                );
                g
            })
            .collect::<Vec<_>>()
    })?;
    std::hint::black_box(products);
    Ok(flops / seconds / 1e9)
}

/// For each backend, the share of a sample's candidates within 1 % (or 1e-3) of clarabel with
/// violation <= 1e-3.
fn quality(
    backends: &[&dyn Backend],
    c: &Context,
    sample: &[Candidate],
    problems: &[ScreenProblem],
) -> anyhow::Result<Vec<f64>> {
    let weights = weightings();
    let screened: Vec<_> = backends
        .iter()
        .map(|b| b.screen(problems, &weights, ITERATIONS))
        .collect::<Result<_, _>>()?;
    let (mut within, mut total) = (vec![0; backends.len()], 0);
    for (k, screened_candidate) in sample.iter().enumerate() {
        // The reference: clarabel on the exact f64 model of the same region.
        let Some(candidate) = candidate(c, screened_candidate.region, None) else {
            continue;
        };
        let data = candidate.data(c);
        for (l, w) in weights.iter().enumerate() {
            let w = Weights {
                hinge: f64::from(w[0]),
                rbm: f64::from(w[1]),
            };
            let (lp, index) = problem::mla(&candidate.model, &data, w, None);
            let exact = LpSolver::new(lp).map_err(anyhow::Error::msg)?.solve();
            if !exact.is_optimal() {
                continue;
            }
            let state = mla_state(&candidate.model, 2.5, &index, &exact.x, data.rbm_clean_nm);
            let optimum = w.hinge * state.hinge_nm / data.hinge_max_nm + w.rbm * state.rbm_ratio;
            total += 1;
            for (count, results) in within.iter_mut().zip(&screened) {
                let s = &results[k][l];
                let error = (s.score - optimum).abs();
                if (error <= 0.01 * optimum.abs() || error <= 1e-3) && s.violation <= 1e-3 {
                    *count += 1;
                }
            }
        }
    }
    Ok(within
        .into_iter()
        .map(|n| n as f64 / total.max(1) as f64)
        .collect())
}

/// The reference aircraft set up at flight point 8, with the limit-load envelope of all.
fn reference_context() -> anyhow::Result<Context> {
    let aircraft = crate::model::reference_aircraft()?;
    let setup = TrimSetup::new(&aircraft, "reference aircraft", false, false)?;
    let points: Vec<_> = (0..aircraft.flight_points.len())
        .map(|i| setup.flight_point(i))
        .collect::<Result<_, _>>()?;
    let envelope = crate::trim::limit_loads_at(&setup, &points)?;
    let operator = SurfaceOperator::new(&setup, &points[POINT], 0);
    let panels = SurfacePanels::new(setup.lattice(), 0);
    let limits = Limits {
        alpha_rad: 10f64.to_radians(),
        elevator_rad: 15f64.to_radians(),
        movable: aircraft
            .movable_limits
            .ok_or_else(|| anyhow::anyhow!("the reference aircraft has [movable_limits]"))?,
    };
    Ok(Context {
        setup,
        envelope,
        operator,
        panels,
        limits,
        points,
    })
}

/// Candidates screened per second by `backend` on `threads` CPU threads: the median of
/// `repeats` runs (machines shared with other work vary by 2x from one run to the next).
fn screening_rate(
    backend: &dyn Backend,
    problems: &[ScreenProblem],
    weights: &[[f32; 2]],
    threads: usize,
    repeats: usize,
) -> anyhow::Result<f64> {
    let mut rates = Vec::with_capacity(repeats);
    for _ in 0..repeats.max(1) {
        let (screened, seconds) = timed(threads, || backend.screen(problems, weights, ITERATIONS))?;
        screened?;
        rates.push((problems.len() * weights.len()) as f64 / seconds);
    }
    rates.sort_by(f64::total_cmp);
    Ok(rates[rates.len() / 2])
}

/// Wall times of the batched stages and the influence product's rates.
#[derive(Debug, Clone, Copy)]
pub struct Stages {
    pub basis_s: f64,
    pub influence_s: f64,
    pub influence_gflops: f64,
    pub gemm_gflops: f64,
}

/// The stages' timings, the bases and the symmetric products.
fn stages(
    backend: &dyn Backend,
    sparse_influence: bool,
    context: &Context,
    regions: &[Region],
    h: &DenseF32,
) -> anyhow::Result<(Stages, Vec<SparseBasis>, Vec<DenseF32>)> {
    let threads = rayon::current_num_threads();
    let run_bases = || backend.bases(&context.panels, regions, SurfaceSpec::default());
    // One untimed pass first: a GPU allocates its pooled buffers on first use.
    let warm = run_bases()?;
    backend.influence(h, &warm)?;
    let (bases, basis_s) = timed(threads, run_bases)?;
    let bases = bases?;
    let (products, influence_s) = timed(threads, || backend.influence(h, &bases))?;
    let products = products?;
    // The flops each backend performs: the CPU's GEMM on the dense B, the GPU kernel's one
    // multiply-add per row of H and entry of B.
    let flops: f64 = bases
        .iter()
        .map(|b| {
            if sparse_influence {
                2.0 * (h.rows * b.n_entries()) as f64
            } else {
                2.0 * (h.rows * b.n_rows() * b.n_ctrl) as f64
            }
        })
        .sum();
    let stages = Stages {
        basis_s,
        influence_s,
        influence_gflops: flops / influence_s / 1e9,
        gemm_gflops: faer_gemm_gflops(h, &bases, threads)?,
    };
    Ok((stages, bases, products))
}

/// Screening rates: the CPU's screen and its PDHG twin on one and on all threads, and the
/// selected backend.
#[derive(Debug, Clone, Copy)]
pub struct Rates {
    pub cpu_one: f64,
    pub cpu_all: f64,
    pub pdhg_one: f64,
    pub pdhg_all: f64,
    pub selected: f64,
}

fn rates(
    selected: &Selected,
    cpu: &CpuBackend,
    pdhg: &CpuBackend,
    problems: &[ScreenProblem],
    repeats: usize,
) -> anyhow::Result<Rates> {
    let weights = weightings();
    let all = rayon::current_num_threads();
    let cpu_one = screening_rate(cpu, problems, &weights, 1, repeats)?;
    let cpu_all = screening_rate(cpu, problems, &weights, all, repeats)?;
    let (pdhg_one, pdhg_all) = if pdhg == cpu {
        (cpu_one, cpu_all)
    } else {
        (
            screening_rate(pdhg, problems, &weights, 1, repeats)?,
            screening_rate(pdhg, problems, &weights, all, repeats)?,
        )
    };
    let selected = if selected.kind == "gpu" {
        selected
            .backend
            .screen(&problems[..problems.len().min(4)], &weights, ITERATIONS)?;
        screening_rate(selected.backend.as_ref(), problems, &weights, all, repeats)?
    } else {
        cpu_all
    };
    Ok(Rates {
        cpu_one,
        cpu_all,
        pdhg_one,
        pdhg_all,
        selected,
    })
}

/// What `bench backends` measured: the stages, the screening rates, which device screened,
/// and the shares of a sample within 1 % of clarabel (the selected backend's and the CPU's
/// PDHG twin's).
#[derive(Debug, Clone)]
pub struct BackendsBench {
    pub stages: Stages,
    pub rates: Rates,
    pub screened_by: backend::ScreenedBy,
    /// The sample's regions.
    pub sample: usize,
    pub within: f64,
    pub pdhg_within: f64,
}

/// Measures `selected` on `regions` sample regions, beside the CPU's screen `cpu` and its PDHG
/// twin `pdhg`; rates are medians of `repeats`.
pub fn measure(
    regions: usize,
    selected: &Selected,
    cpu: &CpuBackend,
    pdhg: &CpuBackend,
    repeats: usize,
) -> anyhow::Result<BackendsBench> {
    let backend = selected.backend.as_ref();
    let context = reference_context()?;
    let region_list = sample_regions(regions);
    let h = DenseF32::from_f64(&context.operator.symmetric);
    let (stages, bases, symmetric) =
        stages(backend, selected.kind == "gpu", &context, &region_list, &h)?;
    // The screening problems come from the backend's own products, as in a sweep.
    let antisymmetric =
        backend.influence(&DenseF32::from_f64(&context.operator.antisymmetric), &bases)?;
    let candidates: Vec<Candidate> = region_list
        .iter()
        .zip(symmetric.iter().zip(&antisymmetric))
        .filter_map(|(r, (s, a))| candidate(&context, *r, Some([s, a])))
        .collect();
    let problems: Vec<ScreenProblem> = candidates
        .iter()
        .filter_map(|c| screen::mla(&c.model, &c.data(&context)))
        .collect();
    let rates = rates(selected, cpu, pdhg, &problems, repeats)?;
    let sample = 20.min(candidates.len());
    // Which device screened the problems, asked after the timed runs (a fallback moves them).
    let mut screened_by = backend::ScreenedBy::default();
    screened_by.add(backend, &problems);
    let within = quality(
        &[backend, pdhg],
        &context,
        &candidates[..sample],
        &problems[..sample],
    )?;
    Ok(BackendsBench {
        stages,
        rates,
        screened_by,
        sample,
        within: within[0],
        pdhg_within: within[1],
    })
}

/// The MLA screening problems of `n` sample regions ([`sample_regions`]) at the bench's flight
/// point, from the exact f64 influence products (for comparisons of screening methods on the
/// problems this bench screens, e.g. `benches/screen_simplex.rs`).
pub fn sample_problems(n: usize) -> anyhow::Result<Vec<ScreenProblem>> {
    let context = reference_context()?;
    Ok(sample_regions(n)
        .into_iter()
        .filter_map(|r| candidate(&context, r, None))
        .filter_map(|c| screen::mla(&c.model, &c.data(&context)))
        .collect())
}

/// `n` different regions spread over the design space (deterministic).
pub fn sample_regions(n: usize) -> Vec<crate::movables::Region> {
    (0..n)
        .map(|k| {
            // Low-discrepancy (golden-ratio) sequences in each coordinate.
            let frac = |a: f64| (k as f64 * a).fract();
            let y1 = 0.6 * frac(0.618_033_988_75);
            let y2 = (y1 + 0.2 + 0.8 * frac(0.754_877_666_25)).min(1.0);
            let c_mov = 0.1 + 0.25 * frac(0.569_840_290_99);
            let dy_cp = 1.5 + 3.0 * frac(0.438_579_837_11);
            crate::movables::Region {
                y1,
                y2,
                c_mov,
                dy_cp,
            }
        })
        .collect()
}

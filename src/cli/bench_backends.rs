//! `downwash bench backends`: the backend's batched stages on the reference aircraft at flight
//! point 8 (12.8 kPa) for a batch of regions x 11 weightings: bases, influence products (with
//! faer's f32 GEMM on the same shapes, in the same run), screening throughput on 1 and on all
//! threads, and the screening quality against clarabel on a sample.

use crate::backend::cpu::CpuBackend;
use crate::backend::screen::{ITERATIONS, ScreenProblem};
use crate::backend::{Backend, DenseF32, SparseBasis};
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

fn candidate(c: &Context, region: Region) -> Option<Candidate> {
    let spline = SplineSurface::new(region, SurfaceSpec::default(), c.panels.span_m).ok()?;
    let model = AffineModel::from_operator(
        &c.setup,
        &c.points[POINT],
        &c.operator,
        spline,
        c.panels.clone(),
    )
    .ok()?;
    let budgets = vec![c.limits.movable.flaperon; model.n_ctrl()];
    let zero = vec![0.0; model.n_ctrl()];
    let (a, e) = problem::trim_symmetric(&model, 2.5, &zero)?;
    let rbm_clean_nm = model.evaluate_symmetric(2.5, a, e, &zero)[model.rbm_row()].abs();
    let hinge_max_nm = problem::hinge_reach_nm(&model, 2.5, &budgets)?;
    Some(Candidate {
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

/// faer's f32 GEMM on each region's dense shapes `H[:, region] (rows x k) * B (k x n)`: GFLOP/s.
fn faer_gemm_gflops(h: &DenseF32, bases: &[SparseBasis]) -> f64 {
    let (mut flops, mut seconds) = (0.0, 0.0);
    for basis in bases {
        let k = basis.n_rows();
        let a = faer::Mat::<f32>::from_fn(h.rows, k, |r, c| h.get(r, basis.row_column[c] as usize));
        let b = faer::Mat::<f32>::from_fn(k, basis.n_ctrl, |r, c| {
            (basis.row_start[r] as usize..basis.row_start[r + 1] as usize)
                .filter(|&e| basis.columns[e] as usize == c)
                .map(|e| basis.values[e])
                .sum()
        });
        let start = Instant::now();
        let product = &a * &b;
        seconds += start.elapsed().as_secs_f64();
        std::hint::black_box(product);
        flops += 2.0 * (h.rows * k * basis.n_ctrl) as f64;
    }
    flops / seconds / 1e9
}

/// The share of a sample's candidates within 1 % (or 1e-3) of clarabel with violation <= 1e-3.
fn quality(c: &Context, sample: &[Candidate], problems: &[ScreenProblem]) -> anyhow::Result<f64> {
    let weights = weightings();
    let screened = CpuBackend.screen(problems, &weights, ITERATIONS)?;
    let (mut within, mut total) = (0, 0);
    for (candidate, results) in sample.iter().zip(&screened) {
        let data = candidate.data(c);
        for (w, s) in weights.iter().zip(results) {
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
            let error = (s.score - optimum).abs();
            if (error <= 0.01 * optimum.abs() || error <= 1e-3) && s.violation <= 1e-3 {
                within += 1;
            }
        }
    }
    Ok(within as f64 / total.max(1) as f64)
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

/// `--backend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendChoice {
    Auto,
    Cpu,
    Gpu,
}

/// The backend `--backend` picks. This build has only the CPU backend (the WGSL kernels are
/// still to come), so `gpu` is refused as a GPU without an adapter is, and `auto` says so.
pub fn select(choice: BackendChoice, out: &mut dyn std::io::Write) -> anyhow::Result<CpuBackend> {
    match choice {
        BackendChoice::Gpu => Err(crate::model::InputError::flag(
            "--backend",
            "gpu",
            "no GPU adapter: this build has no GPU backend yet; use --backend cpu or auto",
        )
        .into()),
        BackendChoice::Auto => {
            writeln!(out, "backend: cpu (auto: this build has no GPU backend)")?;
            Ok(CpuBackend)
        }
        BackendChoice::Cpu => Ok(CpuBackend),
    }
}

pub fn run(
    regions: usize,
    choice: BackendChoice,
    json: bool,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let backend = if json {
        select(choice, &mut std::io::sink())?
    } else {
        select(choice, out)?
    };
    let context = reference_context()?;
    let region_list = super::bench::sample_regions(regions);
    let h = DenseF32::from_f64(&context.operator.symmetric);
    let (bases, basis_s) = timed(rayon::current_num_threads(), || {
        backend.bases(&context.panels, &region_list, SurfaceSpec::default())
    })?;
    let bases = bases?;
    let (_, influence_s) = timed(rayon::current_num_threads(), || {
        backend.influence(&h, &bases)
    })?;
    // The GEMM's own flop count (dense B), as faer's rate is measured.
    let flops: f64 = bases
        .iter()
        .map(|b| 2.0 * (h.rows * b.n_rows() * b.n_ctrl) as f64)
        .sum();
    let influence_gflops = flops / influence_s / 1e9;
    let gemm_gflops = faer_gemm_gflops(&h, &bases);
    let candidates: Vec<Candidate> = region_list
        .iter()
        .filter_map(|r| candidate(&context, *r))
        .collect();
    let problems: Vec<ScreenProblem> = candidates
        .iter()
        .filter_map(|c| screen::mla(&c.model, &c.data(&context)))
        .collect();
    let weights = weightings();
    let n_candidates = (problems.len() * weights.len()) as f64;
    let all = rayon::current_num_threads();
    let (_, one_s) = timed(1, || backend.screen(&problems, &weights, ITERATIONS))?;
    let (_, all_s) = timed(all, || backend.screen(&problems, &weights, ITERATIONS))?;
    let sample = 20.min(candidates.len());
    let within = quality(&context, &candidates[..sample], &problems[..sample])?;
    let value = serde_json::json!({
        "backend": "cpu",
        "adapter": std::env::consts::ARCH,
        "threads": all,
        "regions": regions,
        "candidates_per_s": n_candidates / all_s,
        "candidates_per_s_one_thread": n_candidates / one_s,
        "influence_gflops": influence_gflops,
        "faer_gemm_gflops": gemm_gflops,
        "quality_within_1pct": within,
        "pdhg_iterations": ITERATIONS,
    });
    if json {
        writeln!(out, "{}", super::finite_json(&value, "bench backends")?)?;
        return Ok(());
    }
    writeln!(
        out,
        "bench backends: cpu, reference aircraft, flight point 8, {regions} regions x {} weightings, {ITERATIONS} PDHG iterations",
        weights.len()
    )?;
    writeln!(
        out,
        "  bases                          {:>10.3} ms ({:.0} regions/s)",
        1e3 * basis_s,
        regions as f64 / basis_s
    )?;
    writeln!(
        out,
        "  influence products             {:>10.3} ms ({influence_gflops:.1} GFLOP/s, gathering included; faer's GEMM alone on the same shapes, one thread {gemm_gflops:.1} GFLOP/s)",
        1e3 * influence_s
    )?;
    writeln!(
        out,
        "  screening, 1 thread            {:>10.0} candidates/s",
        n_candidates / one_s
    )?;
    writeln!(
        out,
        "  screening, {all} threads           {:>10.0} candidates/s (goal >= 10^4 on 2 cores)",
        n_candidates / all_s
    )?;
    writeln!(
        out,
        "  quality (sample of {sample} regions)   {:>9.1} % within 1 % of clarabel (goal >= 95 %)",
        100.0 * within
    )?;
    Ok(())
}

//! `downwash sweep SPEC --out DIR`: runs a sweep ([`crate::sweep`]) and writes `results.csv`
//! (one row per region x weighting x flight point), `pareto.csv` (the non-dominated exact
//! rows per flight point), `nets/` (the exact rows' MLA nets, for `downwash trim`) and
//! `summary.json`, and prints the best layout of every weighting.

use super::optimise::{claim_output, folder_error, region_text, write_csv, write_net};
use crate::backend::select::{self, BackendChoice};
use crate::model::InputError;
use crate::report::folder;
use crate::sweep::SweepError;
use crate::sweep::candidates::Shard;
use crate::sweep::execute::{self, Row, Stage};
use crate::sweep::spec;
use crate::sweep::store::{Store, StoreError, WORKING_FILES};
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The sweep spec (`sweeps/layout.toml`).
    pub spec: PathBuf,
    /// Output folder (created).
    #[arg(long)]
    pub out: PathBuf,
    /// The backend, over the spec's `backend`.
    #[arg(long, value_enum)]
    pub backend: Option<BackendChoice>,
    /// Run the `i`-th of `N` deterministic shares of the candidates (`i/N`, from 0).
    #[arg(long)]
    pub shard: Option<String>,
    /// Continue the sweep in `--out` (killed or finished) instead of refusing the folder.
    #[arg(long)]
    pub resume: bool,
    /// Write into `--out` even if it holds files downwash did not write.
    #[arg(long)]
    pub force: bool,
    /// No progress bars (there are none either when standard error is not a terminal).
    #[arg(long)]
    pub quiet: bool,
}

/// Progress bars on standard error, with rate and ETA.
struct Bars {
    bar: std::cell::RefCell<Option<indicatif::ProgressBar>>,
}

impl execute::Progress for Bars {
    fn start(&self, stage: &str, total: usize) {
        let bar = indicatif::ProgressBar::new(total as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg:>14} [{bar:30}] {pos}/{len} regions, {per_sec}, ETA {eta}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(stage.to_string());
        *self.bar.borrow_mut() = Some(bar);
    }

    fn advance(&self, done: usize) {
        if let Some(bar) = self.bar.borrow().as_ref() {
            bar.inc(done as u64);
        }
    }

    fn finish(&self) {
        if let Some(bar) = self.bar.borrow_mut().take() {
            bar.finish_and_clear();
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// A sweep's output folder: writes its results.csv, pareto.csv and nets/ again from its
    /// results.sqlite.
    pub folder: PathBuf,
}

/// One row of `results.csv` and `pareto.csv`.
#[derive(Debug, Clone, Serialize)]
struct CsvRow {
    y1: f64,
    y2: f64,
    c_mov: f64,
    dy_cp: f64,
    w_hinge: f64,
    w_rbm: f64,
    flight_point: usize,
    q_pa: f64,
    objective: Option<f64>,
    rbm_reduction_pct: Option<f64>,
    hinge_roll_nm: Option<f64>,
    hinge_mla_nm: Option<f64>,
    hinge_all_nm: Option<f64>,
    feasible: bool,
    status: String,
    stage: &'static str,
    /// Refined rows: why the refinement stopped (`converged`, `at a bound`, `at a kink`,
    /// `out of trials`, `no gradient`).
    refine_stop: String,
    region: String,
    surface: &'static str,
    manoeuvre: &'static str,
    net: String,
    /// The region's GLA bounds over the `[gla]` gusts (exact rows; empty without `[gla]`).
    gust_rbm_clean_nm: Option<f64>,
    gust_rbm_bound_nm: Option<f64>,
    gust_reduction_pct: Option<f64>,
    gust_hinge_nm: Option<f64>,
    gust_status: String,
    /// The largest GLA objective over the gusts, and the MLA objective plus it (the combined
    /// objective of HQ + MLA + GLA: the programs share only the HQ budgets).
    gust_objective: Option<f64>,
    combined_objective: Option<f64>,
}

fn net_path(row: &Row) -> String {
    format!(
        "nets/fp{}_r{}_w{}{}.csv",
        row.flight_point,
        row.region_index,
        row.weighting + 1,
        if row.stage == Stage::Refined {
            "_refined"
        } else {
            ""
        }
    )
}

fn csv_row(row: &Row) -> CsvRow {
    let exact = row.net.is_some();
    CsvRow {
        y1: row.region.y1,
        y2: row.region.y2,
        c_mov: row.region.c_mov,
        dy_cp: row.region.dy_cp,
        w_hinge: row.weights[0],
        w_rbm: row.weights[1],
        flight_point: row.flight_point,
        q_pa: row.q_pa,
        objective: row.objective,
        rbm_reduction_pct: row.rbm_reduction_pct,
        hinge_roll_nm: row.hinge_roll_nm,
        hinge_mla_nm: row.hinge_mla_nm,
        hinge_all_nm: row.hinge_all_nm,
        feasible: row.feasible,
        status: row.status.clone(),
        stage: row.stage.name(),
        refine_stop: row.refine_stop.clone().unwrap_or_default(),
        region: if exact {
            region_text(&row.region)
        } else {
            String::new()
        },
        surface: if exact { "flap" } else { "" },
        manoeuvre: if exact { "M1b" } else { "" },
        net: if exact { net_path(row) } else { String::new() },
        gust_rbm_clean_nm: row.gust.as_ref().map(|g| g.rbm_clean_nm),
        gust_rbm_bound_nm: row.gust.as_ref().and_then(|g| g.rbm_bound_nm),
        gust_reduction_pct: row.gust.as_ref().and_then(|g| g.reduction_pct),
        gust_hinge_nm: row.gust.as_ref().and_then(|g| g.hinge_nm),
        gust_status: row
            .gust
            .as_ref()
            .map_or_else(String::new, |g| g.status.clone()),
        gust_objective: row.gust.as_ref().and_then(|g| g.objective),
        combined_objective: row
            .objective
            .zip(row.gust.as_ref().and_then(|g| g.objective))
            .map(|(mla, gla)| mla + gla),
    }
}

/// What a run's rows depend on: the spec's and the model's bytes, the shard and this version.
/// The `inputs` of a shard are this for the whole run, so that shards run on different
/// machines still merge.
fn fingerprint(sweep: &spec::LoadedSweep, shard: Shard) -> anyhow::Result<String> {
    use sha2::Digest;
    let mut hash = sha2::Sha256::new();
    for path in [&sweep.path, &sweep.aircraft_path] {
        let bytes =
            std::fs::read(path).map_err(|e| InputError::file(path, format!("cannot read: {e}")))?;
        hash.update((bytes.len() as u64).to_le_bytes());
        hash.update(&bytes);
    }
    hash.update(format!(
        "{}/{} {}",
        shard.index,
        shard.count,
        env!("CARGO_PKG_VERSION")
    ));
    Ok(format!("{:x}", hash.finalize()))
}

/// A store's fingerprint: the inputs' and the backend's, its adapter's and its SIMD level's
/// ([`select::Selected::identity`]), in words, since its results are byte-identical only on
/// the same ones.
fn store_fingerprint(inputs: &str, identity: &str) -> String {
    format!("{inputs} ({identity})")
}

/// A resume on another backend or SIMD level than the run began on is refused by name (the
/// fingerprint would refuse it too, but could not say why).
fn refuse_another_backend(folder: &Path, identity: &str) -> anyhow::Result<()> {
    if !folder.join(crate::sweep::store::FILE).exists() {
        return Ok(());
    }
    let store = Store::existing(folder).map_err(|e| store_error(folder, e))?;
    match store.meta("backend")? {
        Some(began) if began != identity => Err(InputError::flag(
            "--resume",
            folder.display(),
            format!(
                "this sweep began on {began} and would go on on {identity}; its results are byte-identical only on one backend and SIMD level: resume with the same --backend and DOWNWASH_SIMD, or choose another --out"
            ),
        )
        .into()),
        _ => Ok(()),
    }
}

/// The spec's flight points, counted from 1, in its order.
fn flight_points(sweep: &spec::LoadedSweep) -> Vec<usize> {
    sweep.flight_points.iter().map(|i| i + 1).collect()
}

/// A refused input folder names the argument that gave it (`merge`'s shards, `export`'s
/// folder).
fn input_folder_error(argument: &str, folder: &Path, error: StoreError) -> anyhow::Error {
    match error {
        StoreError::Refused(why) => {
            InputError::new("command line", argument, folder.display(), why).into()
        }
        other => other.into(),
    }
}

/// A refused output folder is bad input (exit code 2).
fn store_error(folder: &Path, error: StoreError) -> anyhow::Error {
    match error {
        StoreError::Refused(why) => InputError::flag("--out", folder.display(), why).into(),
        other => other.into(),
    }
}

/// Bad input in a sweep's error: the spec's own errors, a refused folder, and a flight point's
/// failure explained as `downwash trim` explains it (divergence, stiffness, coincident panels).
fn sweep_error(folder: &Path, sweep: &spec::LoadedSweep, error: SweepError) -> anyhow::Error {
    use crate::optimise::OptimiseError;
    match error {
        SweepError::Optimise(OptimiseError::Input(e)) => e.into(),
        SweepError::Optimise(OptimiseError::FlightPoint(n, e)) => {
            super::trim::explain(e, &sweep.aircraft_path, (n > 0).then_some(n))
        }
        SweepError::Optimise(OptimiseError::GustLoads(e)) => {
            let inertia = crate::model::Aircraft::from_file(&sweep.aircraft_path)
                .ok()
                .and_then(|a| a.mass?.pitch_inertia);
            super::explain_gust_loads(e, &sweep.aircraft_path, inertia)
        }
        SweepError::Store(e) => store_error(folder, e),
        other => other.into(),
    }
}

pub fn run(args: &SweepArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    run_reporting(args, None, out)
}

/// [`run`], with the stages' progress going to `progress` (the Python package's bar, which
/// may also ask the run to stop) instead of a terminal bar.
pub fn run_reporting(
    args: &SweepArgs,
    progress: Option<&dyn execute::Progress>,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let sweep = spec::load(&args.spec)?;
    let shard = match &args.shard {
        Some(text) => Shard::parse(text)?,
        None => Shard::WHOLE,
    };
    let cpu = super::cpu_backend()?;
    let selected = select::select(args.backend.unwrap_or(sweep.backend), cpu).map_err(|e| {
        InputError::flag(
            "--backend",
            "gpu",
            format!("{e}; use --backend cpu or auto"),
        )
    })?;
    writeln!(out, "{}", selected.note)?;
    let folder = &args.out;
    claim_output(folder, &WORKING_FILES, args.force)?;
    let identity = selected.identity();
    let print = store_fingerprint(&fingerprint(&sweep, shard)?, &identity);
    let mut store = if args.resume {
        refuse_another_backend(folder, &identity)?;
        Store::resume(folder, &print)
    } else {
        Store::create(folder, &print)
    }
    .map_err(|e| store_error(folder, e))?;
    let meta = [
        ("inputs", fingerprint(&sweep, Shard::WHOLE)?),
        ("backend", identity.clone()),
        ("shard", format!("{}/{}", shard.index, shard.count)),
        ("top_k", sweep.top_k().to_string()),
        (
            "flight_points",
            serde_json::to_string(&flight_points(&sweep))?,
        ),
        // Absolute, so that `downwash merge` finds it from anywhere.
        (
            "spec",
            std::fs::canonicalize(&sweep.path)
                .unwrap_or_else(|_| sweep.path.clone())
                .display()
                .to_string(),
        ),
    ];
    for (key, value) in &meta {
        store.set_meta(key, value)?;
    }
    let bars: Box<dyn execute::Progress> =
        if args.quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            Box::new(execute::Silent)
        } else {
            Box::new(Bars {
                bar: Default::default(),
            })
        };
    let progress = progress.unwrap_or(bars.as_ref());
    let backend = selected.backend.as_ref();
    let result = execute::run_with_progress(&sweep, backend, shard, &mut store, progress)
        .map_err(|e| sweep_error(folder, &sweep, e))?;
    store.set_meta("ran_on", &selected.ran_on())?;
    store.set_meta("complete", "true")?;
    let front = write_outputs(folder, &result.rows)?;
    let clock = std::time::Instant::now();
    let discretised = write_discretised(folder, &sweep, &result.rows)?;
    let discretise_s = clock.elapsed().as_secs_f64();
    let summary = serde_json::json!({
        "spec": sweep.source(),
        "regions": sweep.candidates.regions.len(),
        "regions_left_out": sweep.candidates.left_out,
        "shard": format!("{}/{}", shard.index, shard.count),
        "weightings": sweep.spec.mla.weights.len(),
        "screened": result.screened,
        "exact": result.solved,
        "refined": result.refined,
        "pareto": front,
        "backend": selected.ran_on(),
        "adapter": selected.adapter,
        "simd": selected.cpu.simd.name(),
        "cpu_screen": selected.cpu.screen.name(),
        "screened_by": result.screened_by,
        "screened_now": result.screened_now,
        "candidates_per_s": result.screened_now as f64 / result.times.screen_s.max(1e-9),
        "setup_s": result.times.setup_s,
        "screen_s": result.times.screen_s,
        "exact_s": result.times.exact_s,
        "refine_s": result.times.refine_s,
        "discretised": discretised,
        "discretise_s": discretise_s,
    });
    std::fs::write(
        folder.join("summary.json"),
        super::finite_json(&summary, "summary.json")?,
    )
    .map_err(|e| folder_error(folder, e))?;
    let best = best_rows(&sweep, &result.rows);
    if sweep.spec.outputs.maps {
        best_maps(folder, &sweep, &best)?;
    }
    report(out, &sweep, &result, &best, folder)?;
    folder::record(folder).map_err(|e| folder_error(folder, e).into())
}

/// The best feasible exact row of every flight point and weighting (`None` where none is).
type Best<'a> = Vec<(usize, usize, Option<&'a Row>)>;

fn best_rows<'a>(sweep: &spec::LoadedSweep, rows: &'a [Row]) -> Best<'a> {
    let mut out = Vec::new();
    for &i in &sweep.flight_points {
        for k in 0..sweep.spec.mla.weights.len() {
            let best = rows
                .iter()
                .filter(|r| r.flight_point == i + 1 && r.weighting == k)
                .filter(|r| r.stage != Stage::Screen && r.feasible)
                .min_by(|a, b| {
                    let value = |r: &Row| r.objective.unwrap_or(f64::INFINITY);
                    value(a).total_cmp(&value(b))
                });
            out.push((i + 1, k, best));
        }
    }
    out
}

/// `value` with `decimals` decimals, or `-` where it does not exist (never `NaN` in a report).
fn fixed(value: Option<f64>, decimals: usize) -> String {
    match value {
        Some(v) if v.is_finite() => format!("{v:.decimals$}"),
        _ => "-".to_string(),
    }
}

/// `figures/best_fp{n}_w{k}.svg`: the downwash of every best layout's MLA net on the lattice.
fn best_maps(folder: &Path, sweep: &spec::LoadedSweep, best: &Best) -> anyhow::Result<()> {
    use crate::movables::{
        BasisMatrix, SplineSurface, SurfacePanels, SurfaceSpec, lifting_surface,
    };
    use crate::report::{PanelPatch, downwash_map};
    let (aircraft, lattice) = super::load_lattice(&sweep.aircraft_path, false)?;
    let file = sweep.aircraft_path.display().to_string();
    let (surface, _) = lifting_surface(
        &aircraft,
        sweep.spec.lifting_surface.as_deref(),
        &file,
        "lifting_surface",
    )?;
    let panels = SurfacePanels::new(&lattice, surface);
    let outline: Vec<[[f64; 2]; 4]> = lattice
        .panels
        .iter()
        .filter(|p| p.surface == surface)
        .map(|p| p.corners.map(|c| [c.x, c.y]))
        .collect();
    let figures = folder.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| folder_error(&figures, e))?;
    for &(n, k, row) in best {
        let Some((row, net)) = row.and_then(|r| Some((r, r.net.as_ref()?))) else {
            continue;
        };
        let spline = SplineSurface::new(row.region, SurfaceSpec::default(), panels.span_m)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let basis = BasisMatrix::build(&spline, &panels).map_err(|e| anyhow::anyhow!("{e}"))?;
        let w = basis.row_downwash(net);
        let patches: Vec<PanelPatch> = basis
            .rows
            .iter()
            .zip(&w)
            .map(|(r, w)| PanelPatch {
                corners: lattice.panels[r.panel].corners.map(|c| [c.x, c.y]),
                w: *w,
            })
            .collect();
        let title = format!(
            "best layout, fp {n}, w = [{}, {}]: {}",
            row.weights[0],
            row.weights[1],
            region_text(&row.region)
        );
        let path = figures.join(format!("best_fp{n}_w{}.svg", k + 1));
        let svg =
            downwash_map(&title, &outline, &patches).map_err(super::not_written(path.display()))?;
        std::fs::write(&path, svg).map_err(|e| folder_error(&path, e))?;
    }
    Ok(())
}

/// Writes `nets/`, `results.csv` and `pareto.csv` of `rows`; returns the Pareto rows' count.
fn write_outputs(folder: &Path, rows: &[Row]) -> anyhow::Result<usize> {
    std::fs::create_dir_all(folder.join("nets")).map_err(|e| folder_error(folder, e))?;
    for row in rows.iter().filter(|r| r.stage != Stage::Screen) {
        if let Some(net) = &row.net {
            write_net(folder, &net_path(row), row.n_ctrl_u, &[net])?;
        }
    }
    let table: Vec<CsvRow> = rows.iter().map(csv_row).collect();
    write_csv(&folder.join("results.csv"), &table, "results.csv")?;
    let pareto = execute::pareto(rows);
    let front: Vec<CsvRow> = pareto.iter().copied().map(csv_row).collect();
    write_csv(&folder.join("pareto.csv"), &front, "pareto.csv")?;
    if rows.iter().any(|r| r.gust.is_some()) {
        let gust_front: Vec<CsvRow> = execute::pareto_gust(rows)
            .into_iter()
            .map(csv_row)
            .collect();
        write_csv(
            &folder.join("pareto_gust.csv"),
            &gust_front,
            "pareto_gust.csv",
        )?;
    }
    let fronts = crate::report::sweep::fronts(&pareto).map_err(super::not_written("figures"))?;
    if let Some(svg) = fronts {
        let figures = folder.join("figures");
        std::fs::create_dir_all(&figures).map_err(|e| folder_error(&figures, e))?;
        let path = figures.join("pareto_fronts.svg");
        std::fs::write(&path, svg).map_err(|e| folder_error(&path, e))?;
    }
    Ok(front.len())
}

/// `discretised.csv`: every Pareto row as K = 0 (continuous) ..= `outputs.discretise_k_max`
/// rigid flaps, re-trimmed in the pull-up; returns how many front rows it holds. Nothing when
/// `discretise_k_max` is 0, or when the MLA case is not the pull-up M1b that `trim` knows.
fn write_discretised(
    folder: &Path,
    sweep: &spec::LoadedSweep,
    rows: &[Row],
) -> anyhow::Result<usize> {
    let k_max = sweep.spec.outputs.discretise_k_max;
    let pull_up = crate::trim::Manoeuvre::PullUp.load_factor();
    if k_max == 0 || sweep.spec.mla.load_factor != pull_up {
        return Ok(0);
    }
    let front = execute::pareto(rows);
    let table = crate::sweep::discretise::discretise_front(sweep, &front, k_max)?;
    write_csv(&folder.join("discretised.csv"), &table, "discretised.csv")?;
    Ok(front.len())
}

/// The rows of stores as one run returns them (see [`crate::sweep::merge`]); for a single
/// store, the exact row of each (flight point, region, weighting) when there is one.
fn stored_rows(stores: &[Store]) -> anyhow::Result<Vec<Row>> {
    let meta = |key: &str| -> anyhow::Result<String> {
        stores[0]
            .meta(key)?
            .ok_or_else(|| anyhow::anyhow!("the store has no {key}: written by an older downwash?"))
    };
    let points: Vec<usize> = serde_json::from_str(&meta("flight_points")?)?;
    let top_k: usize = meta("top_k")?.parse()?;
    let mut rows = Vec::new();
    for store in stores {
        rows.extend(store.all_rows()?);
    }
    Ok(crate::sweep::merge::merge(rows, &points, top_k))
}

/// `downwash export DIR`.
pub fn run_export(args: &ExportArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let store =
        Store::existing(&args.folder).map_err(|e| input_folder_error("export", &args.folder, e))?;
    let rows = stored_rows(&[store])?;
    let front = write_outputs(&args.folder, &rows)?;
    folder::record(&args.folder).map_err(|e| folder_error(&args.folder, e))?;
    writeln!(
        out,
        "exported {} rows ({front} on the fronts) to {}",
        rows.len(),
        args.folder.join("results.csv").display()
    )?;
    Ok(())
}

/// The best exact layout of every flight point and weighting, printed and in `report.txt`.
fn report(
    out: &mut dyn std::io::Write,
    sweep: &spec::LoadedSweep,
    result: &execute::SweepResult,
    best: &Best,
    folder: &Path,
) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    let mut text = String::new();
    writeln!(
        text,
        "sweep {}: {} regions x {} weightings: {} candidates screened ({} in this run, in {:.1} s: {:.0}/s), {} solved exactly in {:.1} s, {} layouts refined in {:.1} s",
        sweep.source(),
        sweep.candidates.regions.len(),
        sweep.spec.mla.weights.len(),
        result.screened,
        result.screened_now,
        result.times.screen_s,
        result.screened_now as f64 / result.times.screen_s.max(1e-9),
        result.solved,
        result.times.exact_s,
        result.refined,
        result.times.refine_s
    )?;
    for &(n, k, row) in best {
        let w = sweep.spec.mla.weights[k];
        match row {
            Some(r) => writeln!(
                text,
                "  fp {n} w {w:?}: best ({}) {} objective {}, RBM reduced {} %, hinge {} N m",
                r.stage.name(),
                region_text(&r.region),
                fixed(r.objective, 4),
                // A reduction that rounds to zero reads "0.0", not "-0.0".
                fixed(
                    r.rbm_reduction_pct
                        .map(|v| if v.abs() < 0.05 { 0.0 } else { v }),
                    1
                ),
                fixed(r.hinge_all_nm, 0)
            )
            .and_then(|()| match &r.gust {
                Some(g) => writeln!(
                    text,
                    "    gusts: design RBM {} N m clean, {} N m bound (increment reduced {} %), hinge {} N m, {}",
                    fixed(Some(g.rbm_clean_nm), 0),
                    fixed(g.rbm_bound_nm, 0),
                    fixed(g.reduction_pct, 1),
                    fixed(g.hinge_nm, 0),
                    g.status
                ),
                None => Ok(()),
            })?,
            None => writeln!(text, "  fp {n} w {w:?}: no feasible exact layout")?,
        }
    }
    let path = folder.join("report.txt");
    std::fs::write(&path, &text).map_err(|e| folder_error(&path, e))?;
    write!(out, "{text}")?;
    writeln!(out, "wrote {}", folder.join("results.csv").display())?;
    Ok(())
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The shards' output folders (`--shard 0/N` ... `--shard N-1/N` of one spec), all finished.
    #[arg(required = true)]
    pub folders: Vec<PathBuf>,
    /// The merged output folder: results.csv, pareto.csv and nets/ as one unsharded run writes.
    #[arg(long)]
    pub out: PathBuf,
    /// Write into `--out` even if it holds files downwash did not write.
    #[arg(long)]
    pub force: bool,
}

/// `downwash merge DIR... --out DIR`.
pub fn run_merge(args: &MergeArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let stores: Vec<Store> = args
        .folders
        .iter()
        .map(|f| Store::existing(f).map_err(|e| input_folder_error("merge", f, e)))
        .collect::<Result<_, _>>()?;
    let bad = |folder: &Path, why: String| -> anyhow::Error {
        InputError::new("command line", "merge", folder.display(), why).into()
    };
    let read = |store: &Store, key: &str| store.meta(key).ok().flatten().unwrap_or_default();
    let inputs = read(&stores[0], "inputs");
    let mut shards = Vec::new();
    for (folder, store) in args.folders.iter().zip(&stores) {
        if read(store, "inputs") != inputs {
            return Err(bad(
                folder,
                "is a sweep of another spec or model than the first folder".into(),
            ));
        }
        if read(store, "complete") != "true" {
            return Err(bad(
                folder,
                "is not finished: run its shard again with --resume".into(),
            ));
        }
        shards.push(Shard::parse(&read(store, "shard"))?);
    }
    let count = shards[0].count;
    let mut seen = vec![false; count];
    for (folder, shard) in args.folders.iter().zip(&shards) {
        if shard.count != count || std::mem::replace(&mut seen[shard.index], true) {
            return Err(bad(
                folder,
                format!(
                    "shard {}/{} does not complete the others",
                    shard.index, shard.count
                ),
            ));
        }
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        return Err(bad(
            &args.out,
            format!("shard {missing}/{count} is missing"),
        ));
    }
    let rows = stored_rows(&stores)?;
    claim_output(&args.out, &[], args.force)?;
    // The merged folder holds the store an unsharded run would have written; it is finished
    // on the CPU, at the level this machine gives.
    let finisher = select::select(BackendChoice::Cpu, super::cpu_backend()?)?.identity();
    let mut merged = Store::create(&args.out, &store_fingerprint(&inputs, &finisher))
        .map_err(|e| store_error(&args.out, e))?;
    let mut screen = Vec::new();
    for store in &stores {
        for row in store.all_rows()? {
            if row.stage == Stage::Screen {
                screen.push(row);
            }
        }
    }
    let points: Vec<usize> = serde_json::from_str(&read(&stores[0], "flight_points"))?;
    for (fp, stage, batch, batch_rows) in
        crate::sweep::merge::single_run_batches(&screen, &rows, &points)
    {
        crate::sweep::store::Journal::record(&mut merged, fp, stage, batch, &batch_rows)?;
    }
    for key in ["inputs", "top_k", "flight_points", "spec"] {
        merged.set_meta(key, &read(&stores[0], key))?;
    }
    merged.set_meta("shard", "0/1")?;
    merged.set_meta("backend", &finisher)?;
    merged.set_meta("complete", "true")?;
    drop(merged);
    writeln!(
        out,
        "merged {count} shards ({} rows) into {}; finishing it as one run",
        rows.len(),
        args.out.display()
    )?;
    // Every batch is done except the refinements of bests that no shard had as its own.
    let resumed = SweepArgs {
        spec: PathBuf::from(read(&stores[0], "spec")),
        out: args.out.clone(),
        backend: Some(BackendChoice::Cpu),
        shard: None,
        resume: true,
        // The folder was claimed above, and holds the merged store since.
        force: true,
        quiet: true,
    };
    run(&resumed, out)
}

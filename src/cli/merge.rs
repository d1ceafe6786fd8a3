//! `downwash merge DIR... --out DIR`: shards back into one sweep ([`crate::sweep::merge`]), and
//! `downwash export DIR`, a folder's tables written again from its store.
//!
//! **Merge.** Each shard's store keeps the spec's and the model's text, so the merge needs no
//! file of theirs and no path: it assembles the journal one unsharded run records, refines the
//! best layouts once (the shards refine none), and writes the outputs from that journal, as
//! `downwash sweep` does. It is restartable: killed or failed, `merge --resume` on the same
//! folder finds every batch it wrote done and finishes with the same bytes. Shards that ran
//! different screens (with `backend = "auto"`, the GPU nodes' PDHG and the CPU nodes'
//! simplex) rank scores of different solvers together, so they are refused by name unless
//! `--mixed-screens` is given; `summary.json` and the store then list every screen that took
//! part.

use super::optimise::claim_output;
use super::sweep::{finish, lock, store_error};
use crate::model::InputError;
use crate::report::folder::{self, Manifest};
use crate::report::sweep_output::{self, RunTimes};
use crate::sweep::candidates::Shard;
use crate::sweep::execute;
use crate::sweep::merge::ShardsError;
use crate::sweep::store::{Store, StoreError, WORKING_FILES, flight_points, store_fingerprint};
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The shards' output folders (`--shard 0/N` ... `--shard N-1/N` of one spec), all finished.
    #[arg(required = true)]
    pub folders: Vec<PathBuf>,
    /// The merged output folder: results.csv, pareto.csv and nets/ as one unsharded run writes.
    #[arg(long)]
    pub out: PathBuf,
    /// Continue a merge into `--out` that was killed or failed (or start it there).
    #[arg(long)]
    pub resume: bool,
    /// Merge shards that screened with different screens (their rankings mix two solvers'
    /// scores); the summary lists every screen.
    #[arg(long)]
    pub mixed_screens: bool,
    /// Write into `--out` even if it holds files downwash did not write.
    #[arg(long)]
    pub force: bool,
}

#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// A sweep's output folder: writes its results.csv, pareto.csv and nets/ again from its
    /// results.sqlite.
    pub folder: PathBuf,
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

/// `downwash export DIR`.
pub fn run_export(args: &ExportArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let folder = &args.folder;
    let store = Store::existing(folder).map_err(|e| input_folder_error("export", folder, e))?;
    let points: Vec<usize> = match store.meta("flight_points")? {
        Some(text) => serde_json::from_str(&text)?,
        None => {
            return Err(input_folder_error(
                "export",
                folder,
                StoreError::Refused(
                    "its store has no flight points: written by an older downwash?".into(),
                ),
            ));
        }
    };
    let _lock = lock(folder, &format!("downwash export {}", folder.display()))?;
    let mut manifest = Manifest::open(folder, &WORKING_FILES)
        .map_err(|e| super::optimise::folder_error(folder, e))?;
    let tables = sweep_output::write_tables(&mut manifest, folder, &store, &points)?;
    folder::record(folder).map_err(|e| super::optimise::folder_error(folder, e))?;
    writeln!(
        out,
        "exported {} rows ({} on the fronts) to {}",
        tables.screened + tables.refined,
        tables.pareto,
        folder.join("results.csv").display()
    )?;
    Ok(())
}

/// Folders that are not the shards of one sweep, as bad input naming the folder at fault
/// (`out` where a shard is missing).
fn shards_error(error: ShardsError, out: &Path) -> anyhow::Error {
    let bad = |folder: &Path, why: String| -> anyhow::Error {
        InputError::new("command line", "merge", folder.display(), why).into()
    };
    match error {
        ShardsError::Store { folder, source } => input_folder_error("merge", &folder, source),
        ShardsError::Refused { folder, why } => bad(&folder, why),
        e @ ShardsError::Missing { .. } => bad(out, e.to_string()),
        ShardsError::MixedScreens { first, which } => InputError::flag(
            "merge",
            first.display(),
            format!(
                "the shards screened with different screens: {}; their scores rank differently, so merge them with --mixed-screens, or screen every shard with one --backend",
                which.join(", ")
            ),
        )
        .into(),
        ShardsError::Input(e) => e.into(),
    }
}

/// `downwash merge DIR... --out DIR`.
pub fn run_merge(args: &MergeArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let shards = crate::sweep::merge::open_shards(&args.folders, args.mixed_screens)
        .map_err(|e| shards_error(e, &args.out))?;
    let folder = &args.out;
    let _lock = lock(folder, "downwash merge")?;
    claim_output(folder, &WORKING_FILES, args.force)?;
    let identity = shards.screens.join(" + ");
    let print = store_fingerprint(&shards.inputs, &identity);
    let mut merged = if args.resume {
        Store::resume(folder, &print)
    } else {
        Store::create(folder, &print)
    }
    .map_err(|e| store_error(folder, e))?;
    merged.record_inputs(&shards.sweep, Shard::WHOLE, &identity)?;
    merged.set_meta("screens", &serde_json::to_string(&shards.screens)?)?;
    let by_shard = shards.by_shard();
    merged.set_meta("merged_from", &serde_json::to_string(&by_shard)?)?;
    let count = shards.shards.len();
    let clock = std::time::Instant::now();
    let (sweep, starts) = shards
        .merge(&mut merged)
        .map_err(|e| input_folder_error("merge", folder, e))?;
    let assemble_s = clock.elapsed().as_secs_f64();
    writeln!(
        out,
        "merged {count} shards into {} in {assemble_s:.1} s; refining the best layouts",
        folder.display()
    )?;
    let clock = std::time::Instant::now();
    execute::refine_starts(&sweep, &starts, &mut merged, &execute::Silent)
        .map_err(|e| super::sweep::sweep_error(folder, &sweep, e))?;
    let times = RunTimes {
        refine_s: clock.elapsed().as_secs_f64(),
        ..RunTimes::default()
    };
    merged.set_meta("ran_on", "cpu")?;
    merged.set_meta("complete", "true")?;
    let run = serde_json::json!({
        "merged_from": by_shard,
        "assemble_s": assemble_s,
        "flight_points": flight_points(&sweep),
    });
    finish(folder, &merged, &sweep, (times, run), out)
}

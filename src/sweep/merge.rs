//! Shards back into one sweep (`downwash merge`): the journal of one unsharded run, assembled
//! from the shards' journals as they stream by, so that what follows (the refinement, the
//! outputs) is that run's.
//!
//! Every shard screens its own regions (`k mod N`) and solves its own top `k` of every
//! weighting exactly. A region in the top `k` of all regions is in the top `k` of its shard
//! (its shard's ranking is part of the whole ranking), so the shards together hold every exact
//! row the whole run solves; the rest of their exact rows go back to their screen rows. A shard
//! refines nothing: the best layouts are known only here, and are refined once.
//!
//! [`merge_into`] reads each shard's store once, screen batch by screen batch, and writes the
//! single run's batches as they fill ([`BATCH`] consecutive regions, then the [`EXACT_BATCH`]
//! chunks of the chosen regions), keeping only a batch's rows and each weighting's best `k`
//! in memory. A batch the merged journal already holds is not written again, so a merge that
//! was killed goes on where it stopped, with the same bytes.
//!
//! [`open_shards`] first checks that the folders are the finished shards of one sweep that
//! complete each other, and rebuilds that sweep from the spec's and the model's text their
//! stores keep (so the merge needs no file of theirs and no path).

use super::candidates::Shard;
use super::execute::{BATCH, EXACT_BATCH, Row, Stage, best_exact, exact_order};
use super::spec::{self, LoadedSweep};
use super::store::{Journal, Store, StoreError};
use crate::model::InputError;
use std::collections::{BTreeSet, BinaryHeap, VecDeque};
use std::path::{Path, PathBuf};

/// A finished shard's store and what it says of itself.
pub struct ShardStore {
    pub folder: PathBuf,
    pub store: Store,
    pub shard: Shard,
    /// The screen it ran ([`crate::backend::select::Selected::identity`]).
    pub screen: String,
    pub ran_on: String,
}

/// The finished shards of one sweep, in shard order, that complete each other.
pub struct Shards {
    pub shards: Vec<ShardStore>,
    /// The fingerprint of the inputs they share.
    pub inputs: String,
    /// Every screen that took part, sorted, each once.
    pub screens: Vec<String>,
    /// The sweep they ran, rebuilt from the texts their stores keep.
    pub sweep: LoadedSweep,
}

/// Why folders are not the shards of one sweep.
#[derive(Debug, thiserror::Error)]
pub enum ShardsError {
    /// A folder's store cannot be opened.
    #[error("{}: {source}", folder.display())]
    Store { folder: PathBuf, source: StoreError },
    /// A folder is not a shard that belongs with the others, and why.
    #[error("{}: {why}", folder.display())]
    Refused { folder: PathBuf, why: String },
    #[error("shard {index}/{count} is missing")]
    Missing { index: usize, count: usize },
    /// The shards ran different screens (`folder (screen)` each), and mixing was not asked for.
    #[error("the shards screened with different screens: {}", .which.join(", "))]
    MixedScreens { first: PathBuf, which: Vec<String> },
    /// A store's shard or spec does not parse.
    #[error(transparent)]
    Input(#[from] InputError),
}

/// Opens the stores of `folders` and checks them: one spec and model, every shard finished,
/// each shard of the count once. Shards that ran different screens are refused unless
/// `mixed_screens`.
pub fn open_shards(folders: &[PathBuf], mixed_screens: bool) -> Result<Shards, ShardsError> {
    let refused = |folder: &Path, why: &str| ShardsError::Refused {
        folder: folder.to_path_buf(),
        why: why.to_string(),
    };
    let read = |store: &Store, key: &str| store.meta(key).ok().flatten().unwrap_or_default();
    let mut shards = Vec::new();
    let mut inputs = None;
    for folder in folders {
        let store = Store::existing(folder).map_err(|source| ShardsError::Store {
            folder: folder.clone(),
            source,
        })?;
        let own = read(&store, "inputs");
        match &inputs {
            None => inputs = Some(own),
            Some(first) if *first != own => {
                return Err(refused(
                    folder,
                    "is a sweep of another spec or model than the first folder",
                ));
            }
            Some(_) => {}
        }
        if read(&store, "complete") != "true" {
            return Err(refused(
                folder,
                "is not finished: run its shard again with --resume",
            ));
        }
        let shard = Shard::parse(&read(&store, "shard"))?;
        shards.push(ShardStore {
            folder: folder.clone(),
            screen: read(&store, "backend"),
            ran_on: read(&store, "ran_on"),
            store,
            shard,
        });
    }
    let count = shards[0].shard.count;
    let mut seen = vec![false; count];
    for s in &shards {
        if s.shard.count != count || std::mem::replace(&mut seen[s.shard.index], true) {
            let why = format!(
                "shard {}/{} does not complete the others",
                s.shard.index, s.shard.count
            );
            return Err(refused(&s.folder, &why));
        }
    }
    if let Some(index) = seen.iter().position(|s| !s) {
        return Err(ShardsError::Missing { index, count });
    }
    shards.sort_by_key(|s| s.shard.index);
    let mut screens: Vec<String> = shards.iter().map(|s| s.screen.clone()).collect();
    screens.sort();
    screens.dedup();
    if screens.len() > 1 && !mixed_screens {
        return Err(ShardsError::MixedScreens {
            first: shards[0].folder.clone(),
            which: shards
                .iter()
                .map(|s| format!("{} ({})", s.folder.display(), s.screen))
                .collect(),
        });
    }
    let first = &shards[0].store;
    let sweep = spec::from_texts(
        (Path::new(&read(first, "spec")), &read(first, "spec_text")),
        (
            Path::new(&read(first, "aircraft")),
            &read(first, "aircraft_text"),
        ),
    )?;
    Ok(Shards {
        shards,
        inputs: inputs.unwrap_or_default(),
        screens,
        sweep,
    })
}

impl Shards {
    /// Each shard's `shard`, `screen` and `ran_on`, as the merged store and `summary.json`
    /// list them.
    pub fn by_shard(&self) -> Vec<serde_json::Value> {
        self.shards
            .iter()
            .map(|s| {
                serde_json::json!({
                    "shard": format!("{}/{}", s.shard.index, s.shard.count),
                    "screen": s.screen,
                    "ran_on": s.ran_on,
                })
            })
            .collect()
    }

    /// [`merge_into`] `merged` from these shards' stores, which it closes; returns the sweep
    /// and where its refinement starts.
    pub fn merge(self, merged: &mut dyn Journal) -> Result<(LoadedSweep, Starts), StoreError> {
        let journals: Vec<&dyn Journal> = self
            .shards
            .iter()
            .map(|s| &s.store as &dyn Journal)
            .collect();
        let starts = merge_into(&journals, &self.sweep, merged)?;
        drop(journals);
        Ok((self.sweep, starts))
    }
}

/// The best exact row of every weighting at each flight point (from 1), with the weighting's
/// index: where the refinement starts.
pub type Starts = Vec<(usize, Vec<(usize, Row)>)>;

/// Writes into `merged` the journal one unsharded run of `sweep` records (its screen and exact
/// batches), from the journals of `shards` (shard `i` of `shards.len()` at index `i`); returns
/// where the refinement starts.
pub fn merge_into(
    shards: &[&dyn Journal],
    sweep: &LoadedSweep,
    merged: &mut dyn Journal,
) -> Result<Starts, StoreError> {
    let count = shards.len();
    if count == 0 {
        return Err(StoreError::Refused("no shard to merge".into()));
    }
    let regions = sweep.candidates.regions.len();
    let weightings = sweep.spec.mla.weights.len();
    let top_k = sweep.top_k();
    let mut starts = Vec::new();
    for &i in &sweep.flight_points {
        let fp = i + 1;
        let mut cursors: Vec<Cursor> = shards.iter().map(|&s| Cursor::new(s, fp)).collect();
        let mut best: Vec<BinaryHeap<Ranked>> = vec![BinaryHeap::new(); weightings];
        let mut batch = Vec::with_capacity(BATCH * weightings);
        for k in 0..regions {
            for (w, kept) in best.iter_mut().enumerate() {
                let row = cursors[k % count].next()?.ok_or_else(|| {
                    StoreError::Refused(format!(
                        "shard {}/{count} has no screen row of region {k}, weighting {} at flight point {fp}: it did not finish; run it again with --resume",
                        k % count,
                        w + 1
                    ))
                })?;
                if row.region_index != k || row.weighting != w {
                    return Err(StoreError::Refused(format!(
                        "shard {}/{count} holds region {}, weighting {} where region {k}, weighting {} belongs: it is not a shard of this sweep",
                        k % count,
                        row.region_index,
                        row.weighting + 1,
                        w + 1
                    )));
                }
                kept.push(Ranked(row.clone()));
                if kept.len() > top_k {
                    kept.pop();
                }
                batch.push(row);
            }
            if (k + 1) % BATCH == 0 || k + 1 == regions {
                let b = k / BATCH;
                if !merged.has(fp, Stage::Screen, b)? {
                    merged.record(fp, Stage::Screen, b, &batch)?;
                }
                batch.clear();
            }
        }
        let chosen: BTreeSet<(usize, usize)> = best
            .into_iter()
            .enumerate()
            .flat_map(|(w, heap)| heap.into_iter().map(move |r| (r.0.region_index, w)))
            .collect();
        let mut exact: Vec<Row> = Vec::with_capacity(chosen.len());
        for shard in shards {
            let mut b = 0;
            while let Some(rows) = shard.done(fp, Stage::Exact, b)? {
                exact.extend(
                    rows.into_iter()
                        .filter(|r| chosen.contains(&(r.region_index, r.weighting))),
                );
                b += 1;
            }
        }
        exact.sort_by_key(|r| (r.region_index, r.weighting));
        exact.dedup_by_key(|r| (r.region_index, r.weighting));
        if let Some(&(k, w)) = chosen.iter().find(|&&key| {
            exact
                .binary_search_by_key(&key, |r| (r.region_index, r.weighting))
                .is_err()
        }) {
            return Err(StoreError::Refused(format!(
                "shard {}/{count} has no exact row of region {k}, weighting {} at flight point {fp}: it did not finish its exact stage; run it again with --resume",
                k % count,
                w + 1
            )));
        }
        let picked: Vec<usize> = {
            let mut p: Vec<usize> = chosen.iter().map(|&(k, _)| k).collect();
            p.dedup();
            p
        };
        for (b, chunk) in picked.chunks(EXACT_BATCH).enumerate() {
            if merged.has(fp, Stage::Exact, b)? {
                continue;
            }
            let rows: Vec<Row> = exact
                .iter()
                .filter(|r| chunk.contains(&r.region_index))
                .cloned()
                .collect();
            merged.record(fp, Stage::Exact, b, &rows)?;
        }
        let at_point = (0..weightings)
            .filter_map(|w| best_exact(&exact, fp, w).map(|r| (w, r.clone())))
            .collect();
        starts.push((fp, at_point));
    }
    Ok(starts)
}

/// A screened row ranked as the exact stage ranks them ([`exact_order`]): the heap keeps the
/// `k` best by dropping its greatest.
#[derive(Clone)]
struct Ranked(Row);

impl PartialEq for Ranked {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other).is_eq()
    }
}

impl Eq for Ranked {}

impl PartialOrd for Ranked {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Ranked {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        exact_order(&self.0, &other.0)
    }
}

/// A shard's screen rows at one flight point in recording order (its regions in index
/// order), read a batch at a time.
struct Cursor<'a> {
    store: &'a dyn Journal,
    flight_point: usize,
    next_batch: usize,
    buffer: VecDeque<Row>,
}

impl<'a> Cursor<'a> {
    fn new(store: &'a dyn Journal, flight_point: usize) -> Self {
        Self {
            store,
            flight_point,
            next_batch: 0,
            buffer: VecDeque::new(),
        }
    }

    fn next(&mut self) -> Result<Option<Row>, StoreError> {
        if self.buffer.is_empty() {
            match self
                .store
                .done(self.flight_point, Stage::Screen, self.next_batch)?
            {
                Some(rows) => self.buffer.extend(rows),
                None => return Ok(None),
            }
            self.next_batch += 1;
        }
        Ok(self.buffer.pop_front())
    }
}

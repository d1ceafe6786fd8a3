//! Where a sweep's rows go as they are produced, so that nothing is lost (DESIGN.md §5).
//!
//! A sweep runs in batches: the screen of a batch of regions at a flight point, and the exact
//! solves of a chunk of the chosen regions. [`Journal`] records each finished batch with its
//! rows, atomically, and answers whether a batch is already done (with its rows), which is all
//! a resumed run needs: it redoes only the batches that were not recorded, and gets exactly the
//! rows of an uninterrupted run, since every batch's rows depend only on the batch.
//!
//! [`Store`] is the journal on disk: `results.sqlite` in the output folder (SQLite in WAL mode,
//! one transaction per batch), with the spec's and model's fingerprint, so that `--resume`
//! refuses a folder started from other inputs. Its `rows` table can be queried with SQL.
//! [`MemoryJournal`] keeps them in memory (tests, library use).

use super::candidates::Shard;
use super::row::{GustRow, Row, Stage};
use super::spec::LoadedSweep;
use crate::movables::Region;
use rusqlite::{Connection, OptionalExtension, params};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{path}: {error}")]
    Sqlite {
        path: PathBuf,
        error: rusqlite::Error,
    },
    #[error("{0}")]
    Refused(String),
}

/// The batches of a sweep that are done, with their rows.
pub trait Journal {
    /// The rows of batch `batch` of `stage` at flight point `flight_point`, if it is done.
    fn done(
        &self,
        flight_point: usize,
        stage: Stage,
        batch: usize,
    ) -> Result<Option<Vec<Row>>, StoreError>;

    /// Whether batch `batch` of `stage` at `flight_point` is done.
    fn has(&self, flight_point: usize, stage: Stage, batch: usize) -> Result<bool, StoreError> {
        Ok(self.done(flight_point, stage, batch)?.is_some())
    }

    /// Records a finished batch and its rows, all or nothing.
    fn record(
        &mut self,
        flight_point: usize,
        stage: Stage,
        batch: usize,
        rows: &[Row],
    ) -> Result<(), StoreError>;
}

/// A batch: flight point (from 1), stage and index.
pub type BatchKey = (usize, Stage, usize);

/// A journal in memory.
#[derive(Debug, Default)]
pub struct MemoryJournal {
    batches: HashMap<BatchKey, Vec<Row>>,
}

impl MemoryJournal {
    /// Every batch recorded, in the order of (flight point, stage, batch), with its rows.
    pub fn batches(&self) -> Vec<(&BatchKey, &Vec<Row>)> {
        let mut batches: Vec<_> = self.batches.iter().collect();
        batches.sort_by_key(|(k, _)| **k);
        batches
    }

    /// Every row recorded, batch by batch in the order of (flight point, stage, batch).
    pub fn rows(&self) -> Vec<Row> {
        let mut keys: Vec<_> = self.batches.keys().copied().collect();
        keys.sort();
        keys.iter()
            .flat_map(|k| self.batches[k].iter().cloned())
            .collect()
    }
}

impl Journal for MemoryJournal {
    fn done(
        &self,
        flight_point: usize,
        stage: Stage,
        batch: usize,
    ) -> Result<Option<Vec<Row>>, StoreError> {
        Ok(self.batches.get(&(flight_point, stage, batch)).cloned())
    }

    fn record(
        &mut self,
        flight_point: usize,
        stage: Stage,
        batch: usize,
        rows: &[Row],
    ) -> Result<(), StoreError> {
        self.batches
            .insert((flight_point, stage, batch), rows.to_vec());
        Ok(())
    }
}

/// How long a statement waits for a lock another connection holds.
const BUSY_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(60);

/// The file name of the store in an output folder.
pub const FILE: &str = "results.sqlite";

/// The store and the files SQLite keeps beside it while it is open: what a killed run leaves.
pub const WORKING_FILES: [&str; 4] = [
    FILE,
    "results.sqlite-wal",
    "results.sqlite-shm",
    "results.sqlite-journal",
];

/// The journal in `results.sqlite`.
pub struct Store {
    connection: Connection,
    path: PathBuf,
}

const SCHEMA: &str = "
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS batches (
    flight_point INTEGER NOT NULL, stage TEXT NOT NULL, batch INTEGER NOT NULL,
    PRIMARY KEY (flight_point, stage, batch));
CREATE TABLE IF NOT EXISTS rows (
    flight_point INTEGER NOT NULL, stage TEXT NOT NULL, batch INTEGER NOT NULL,
    position INTEGER NOT NULL,
    region_index INTEGER NOT NULL, weighting INTEGER NOT NULL,
    y1 REAL NOT NULL, y2 REAL NOT NULL, c_mov REAL NOT NULL, dy_cp REAL NOT NULL,
    w_hinge REAL NOT NULL, w_rbm REAL NOT NULL, q_pa REAL NOT NULL,
    objective REAL, rbm_reduction_pct REAL, hinge_roll_nm REAL, hinge_mla_nm REAL,
    hinge_all_nm REAL, feasible INTEGER NOT NULL, status TEXT NOT NULL,
    net TEXT, n_ctrl_u INTEGER NOT NULL,
    gust_rbm_clean_nm REAL, gust_rbm_preview_nm REAL, gust_reduction_preview_pct REAL,
    gust_hinge_nm REAL, gust_status TEXT, gust_objective REAL, refine_stop TEXT,
    gust_rbm_law_nm REAL, gust_reduction_law_pct REAL, gust_rbm_causal_nm REAL,
    gust_reduction_causal_pct REAL, gust_causal_status TEXT,
    PRIMARY KEY (flight_point, stage, batch, position));
";

/// The columns [`row_from`] reads, in its order.
const COLUMNS: &str = "flight_point, region_index, weighting, y1, y2, c_mov, dy_cp, w_hinge, w_rbm, q_pa, \
    objective, rbm_reduction_pct, hinge_roll_nm, hinge_mla_nm, hinge_all_nm, feasible, status, net, \
    n_ctrl_u, gust_rbm_clean_nm, gust_rbm_preview_nm, gust_reduction_preview_pct, gust_hinge_nm, \
    gust_status, gust_objective, refine_stop, gust_rbm_law_nm, gust_reduction_law_pct, \
    gust_rbm_causal_nm, gust_reduction_causal_pct, gust_causal_status";

/// SQLite errors of the store at `path`.
fn at(path: &Path) -> impl Fn(rusqlite::Error) -> StoreError + '_ {
    move |error| StoreError::Sqlite {
        path: path.to_path_buf(),
        error,
    }
}

impl Store {
    fn sqlite(&self, error: rusqlite::Error) -> StoreError {
        at(&self.path)(error)
    }

    fn open(path: &Path) -> Result<Self, StoreError> {
        // A file that SQLite cannot open as a store is a bad output folder, not a failure.
        let at = |error: rusqlite::Error| {
            StoreError::Refused(format!(
                "{}: not a readable downwash store ({error}): remove it or choose another --out",
                path.display()
            ))
        };
        let connection = Connection::open(path).map_err(at)?;
        // Another process may hold the store for a moment (a reader of `rows`): wait for it
        // rather than fail. Two writers are kept apart by the folder's lock.
        connection.busy_timeout(BUSY_TIMEOUT).map_err(&at)?;
        connection
            .pragma_update(None, "journal_mode", "WAL")
            .map_err(&at)?;
        connection
            .pragma_update(None, "synchronous", "NORMAL")
            .map_err(&at)?;
        connection.execute_batch(SCHEMA).map_err(&at)?;
        // A store of a version without the newest columns cannot hold this version's rows.
        if connection
            .prepare(
                "SELECT gust_rbm_preview_nm, gust_causal_status, refine_stop FROM rows LIMIT 0",
            )
            .is_err()
        {
            return Err(StoreError::Refused(format!(
                "{}: written by an older downwash (its rows have no causal or preview gust columns): start a new sweep in another --out",
                path.display()
            )));
        }
        Ok(Self {
            connection,
            path: path.to_path_buf(),
        })
    }

    /// A new store in `folder` for a run with `fingerprint`; refused when the folder already
    /// holds one.
    pub fn create(folder: &Path, fingerprint: &str) -> Result<Self, StoreError> {
        let path = folder.join(FILE);
        if path.exists() {
            return Err(StoreError::Refused(format!(
                "{} already holds a sweep: add --resume to continue it, or choose another --out",
                folder.display()
            )));
        }
        let store = Self::open(&path)?;
        store
            .connection
            .execute(
                "INSERT INTO meta (key, value) VALUES ('fingerprint', ?1)",
                params![fingerprint],
            )
            .map_err(|e| store.sqlite(e))?;
        Ok(store)
    }

    /// The store of an earlier run in `folder`, which must have the same `fingerprint`; a
    /// new one where the folder holds none (a `--resume` that finds nothing to resume starts,
    /// so that a job script can always ask for it).
    pub fn resume(folder: &Path, fingerprint: &str) -> Result<Self, StoreError> {
        let path = folder.join(FILE);
        if !path.exists() {
            return Self::create(folder, fingerprint);
        }
        let store = Self::open(&path)?;
        let found = store.fingerprint()?;
        // A run killed between creating the file and writing its fingerprint recorded nothing;
        // a store without one that holds batches is not such a run's.
        if found.is_none() {
            if store.batch_count()? > 0 {
                return Err(StoreError::Refused(format!(
                    "{} holds recorded batches but no fingerprint: it was not written by this version of downwash; choose another --out",
                    path.display()
                )));
            }
            store.set_meta("fingerprint", fingerprint)?;
            return Ok(store);
        }
        if found.as_deref() != Some(fingerprint) {
            return Err(StoreError::Refused(format!(
                "{} holds a sweep of another spec, model, shard or screen (fingerprint {} here, {fingerprint} now): resume it with the inputs and backend it was started with, or choose another --out",
                folder.display(),
                found.unwrap_or_else(|| "(none)".into())
            )));
        }
        Ok(store)
    }

    /// Whether batch `batch` of `stage` at `flight_point` is recorded.
    pub fn has_batch(
        &self,
        flight_point: usize,
        stage: Stage,
        batch: usize,
    ) -> Result<bool, StoreError> {
        self.connection
            .query_row(
                "SELECT 1 FROM batches WHERE flight_point = ?1 AND stage = ?2 AND batch = ?3",
                params![flight_point as i64, stage.name(), batch as i64],
                |_| Ok(()),
            )
            .optional()
            .map(|found| found.is_some())
            .map_err(|e| self.sqlite(e))
    }

    /// How many batches are recorded.
    pub fn batch_count(&self) -> Result<usize, StoreError> {
        self.connection
            .query_row("SELECT COUNT(*) FROM batches", [], |r| r.get::<_, i64>(0))
            .map(|n| n as usize)
            .map_err(|e| self.sqlite(e))
    }

    /// How many rows of `stage` are recorded.
    pub fn row_count(&self, stage: Stage) -> Result<usize, StoreError> {
        self.connection
            .query_row(
                "SELECT COUNT(*) FROM rows WHERE stage = ?1",
                params![stage.name()],
                |r| r.get::<_, i64>(0),
            )
            .map(|n| n as usize)
            .map_err(|e| self.sqlite(e))
    }

    /// Calls `each` with every recorded row of `stage` at flight point `flight_point`, batch
    /// by batch and in recording order within each, reading them as it goes (a store may hold
    /// more rows than memory).
    pub fn for_each_row(
        &self,
        flight_point: usize,
        stage: Stage,
        mut each: impl FnMut(Row) -> Result<(), StoreError>,
    ) -> Result<(), StoreError> {
        let mut statement = self
            .connection
            .prepare(&format!(
                "SELECT {COLUMNS} FROM rows WHERE flight_point = ?1 AND stage = ?2 ORDER BY batch, position"
            ))
            .map_err(|e| self.sqlite(e))?;
        let mut rows = statement
            .query(params![flight_point as i64, stage.name()])
            .map_err(|e| self.sqlite(e))?;
        while let Some(row) = rows.next().map_err(|e| self.sqlite(e))? {
            each(row_from(row, stage).map_err(|e| self.sqlite(e))?)?;
        }
        Ok(())
    }

    /// The rows of `stage` at `flight_point` (see [`Self::for_each_row`]), in memory: for the
    /// exact and refined stages, which hold a few rows per weighting.
    pub fn rows(&self, flight_point: usize, stage: Stage) -> Result<Vec<Row>, StoreError> {
        let mut out = Vec::new();
        self.for_each_row(flight_point, stage, |row| {
            out.push(row);
            Ok(())
        })?;
        Ok(out)
    }

    /// The rows a run reports at `flight_point`, as it reports them: every screened row in
    /// order, the exact row in its place where the exact stage solved it, then the refined
    /// rows by weighting. Streamed to `each`; only the exact rows are held in memory.
    pub fn for_each_reported_row(
        &self,
        flight_point: usize,
        mut each: impl FnMut(&Row) -> Result<(), StoreError>,
    ) -> Result<(), StoreError> {
        let exact: HashMap<(usize, usize), Row> = self
            .rows(flight_point, Stage::Exact)?
            .into_iter()
            .map(|r| ((r.region_index, r.weighting), r))
            .collect();
        self.for_each_row(flight_point, Stage::Screen, |row| {
            match exact.get(&(row.region_index, row.weighting)) {
                Some(solved) => each(solved),
                None => each(&row),
            }
        })?;
        let mut refined = self.rows(flight_point, Stage::Refined)?;
        refined.sort_by_key(|r| r.weighting);
        refined.iter().try_for_each(each)
    }

    /// Opens an existing store as it is (export, merge).
    pub fn existing(folder: &Path) -> Result<Self, StoreError> {
        let path = folder.join(FILE);
        if !path.exists() {
            return Err(StoreError::Refused(format!(
                "{} holds no {FILE}",
                folder.display()
            )));
        }
        Self::open(&path)
    }

    pub fn fingerprint(&self) -> Result<Option<String>, StoreError> {
        self.meta("fingerprint")
    }

    pub fn meta(&self, key: &str) -> Result<Option<String>, StoreError> {
        self.connection
            .query_row("SELECT value FROM meta WHERE key = ?1", params![key], |r| {
                r.get(0)
            })
            .optional()
            .map_err(|e| self.sqlite(e))
    }

    pub fn set_meta(&self, key: &str, value: &str) -> Result<(), StoreError> {
        self.connection
            .execute(
                "INSERT OR REPLACE INTO meta (key, value) VALUES (?1, ?2)",
                params![key, value],
            )
            .map(|_| ())
            .map_err(|e| self.sqlite(e))
    }
}

fn row_from(r: &rusqlite::Row, stage: Stage) -> rusqlite::Result<Row> {
    let net: Option<String> = r.get(17)?;
    Ok(Row {
        flight_point: r.get::<_, i64>(0)? as usize,
        region_index: r.get::<_, i64>(1)? as usize,
        region: Region {
            y1: r.get(3)?,
            y2: r.get(4)?,
            c_mov: r.get(5)?,
            dy_cp: r.get(6)?,
        },
        weights: [r.get(7)?, r.get(8)?],
        q_pa: r.get(9)?,
        objective: r.get(10)?,
        rbm_reduction_pct: r.get(11)?,
        hinge_roll_nm: r.get(12)?,
        hinge_mla_nm: r.get(13)?,
        hinge_all_nm: r.get(14)?,
        feasible: r.get::<_, i64>(15)? != 0,
        status: r.get(16)?,
        stage,
        net: net.and_then(|text| serde_json::from_str(&text).ok()),
        n_ctrl_u: r.get::<_, i64>(18)? as usize,
        weighting: r.get::<_, i64>(2)? as usize,
        gust: r
            .get::<_, Option<f64>>(19)?
            .map(|rbm_clean_nm| -> rusqlite::Result<GustRow> {
                Ok(GustRow {
                    rbm_clean_nm,
                    rbm_preview_nm: r.get(20)?,
                    reduction_preview_pct: r.get(21)?,
                    hinge_nm: r.get(22)?,
                    status: r.get::<_, Option<String>>(23)?.unwrap_or_default(),
                    objective: r.get(24)?,
                    rbm_law_nm: r.get(26)?,
                    reduction_law_pct: r.get(27)?,
                    rbm_causal_nm: r.get(28)?,
                    reduction_causal_pct: r.get(29)?,
                    causal_status: r.get(30)?,
                })
            })
            .transpose()?,
        refine_stop: r.get(25)?,
    })
}

/// What a run's rows depend on: the spec's and the model's text, the shard and this version.
/// The `inputs` of a shard are this for the whole run, so that shards run on different
/// machines still merge.
pub fn fingerprint(sweep: &LoadedSweep, shard: Shard) -> String {
    use sha2::Digest;
    let mut hash = sha2::Sha256::new();
    for text in [&sweep.spec_text, &sweep.aircraft_text] {
        hash.update((text.len() as u64).to_le_bytes());
        hash.update(text.as_bytes());
    }
    hash.update(format!(
        "{}/{} {}",
        shard.index,
        shard.count,
        env!("CARGO_PKG_VERSION")
    ));
    format!("{:x}", hash.finalize())
}

/// A store's fingerprint: the inputs' and the screen's
/// ([`crate::backend::select::Selected::identity`]), in words.
pub fn store_fingerprint(inputs: &str, identity: &str) -> String {
    format!("{inputs} ({identity})")
}

/// The spec's flight points, counted from 1, in its order.
pub fn flight_points(sweep: &LoadedSweep) -> Vec<usize> {
    sweep.flight_points.iter().map(|i| i + 1).collect()
}

/// `value` as the JSON text a meta value holds.
fn json_text<T: serde::Serialize + ?Sized>(value: &T) -> Result<String, StoreError> {
    serde_json::to_string(value).map_err(|e| StoreError::Refused(e.to_string()))
}

impl Store {
    /// Records what the store holds a run of: the inputs (and their text, so that `merge`
    /// needs no file), the screen, the shard and what merging needs.
    pub fn record_inputs(
        &self,
        sweep: &LoadedSweep,
        shard: Shard,
        identity: &str,
    ) -> Result<(), StoreError> {
        let meta = [
            ("inputs", fingerprint(sweep, Shard::WHOLE)),
            ("backend", identity.to_string()),
            ("shard", format!("{}/{}", shard.index, shard.count)),
            ("top_k", sweep.top_k().to_string()),
            ("flight_points", json_text(&flight_points(sweep))?),
            ("spec", sweep.path.display().to_string()),
            ("spec_text", sweep.spec_text.clone()),
            ("aircraft", sweep.aircraft_path.display().to_string()),
            ("aircraft_text", sweep.aircraft_text.clone()),
        ];
        for (key, value) in &meta {
            self.set_meta(key, value)?;
        }
        if self.meta("screens")?.is_none() {
            self.set_meta("screens", &json_text(&[identity])?)?;
        }
        Ok(())
    }
}

impl Journal for Store {
    fn has(&self, flight_point: usize, stage: Stage, batch: usize) -> Result<bool, StoreError> {
        self.has_batch(flight_point, stage, batch)
    }

    fn done(
        &self,
        flight_point: usize,
        stage: Stage,
        batch: usize,
    ) -> Result<Option<Vec<Row>>, StoreError> {
        if !self.has_batch(flight_point, stage, batch)? {
            return Ok(None);
        }
        let key = params![flight_point as i64, stage.name(), batch as i64];
        let mut statement = self
            .connection
            .prepare_cached(
                &format!("SELECT {COLUMNS} FROM rows WHERE flight_point = ?1 AND stage = ?2 AND batch = ?3 ORDER BY position"),
            )
            .map_err(|e| self.sqlite(e))?;
        let rows = statement
            .query_map(key, |r| row_from(r, stage))
            .map_err(|e| self.sqlite(e))?
            .collect::<Result<Vec<Row>, _>>()
            .map_err(|e| self.sqlite(e))?;
        Ok(Some(rows))
    }

    fn record(
        &mut self,
        flight_point: usize,
        stage: Stage,
        batch: usize,
        rows: &[Row],
    ) -> Result<(), StoreError> {
        let path = self.path.clone();
        let at = at(&path);
        let transaction = self.connection.transaction().map_err(&at)?;
        // A batch recorded again replaces its rows, however many it had.
        transaction
            .execute(
                "DELETE FROM rows WHERE flight_point = ?1 AND stage = ?2 AND batch = ?3",
                params![flight_point as i64, stage.name(), batch as i64],
            )
            .map_err(&at)?;
        {
            let mut insert = transaction
                .prepare_cached(
                    "INSERT OR REPLACE INTO rows VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12,
                     ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27, ?28, ?29,
                     ?30, ?31, ?32, ?33, ?34)",
                )
                .map_err(&at)?;
            for (position, row) in rows.iter().enumerate() {
                let net = row
                    .net
                    .as_ref()
                    .map(|n| serde_json::to_string(n).unwrap_or_default());
                let gust = row.gust.as_ref();
                insert
                    .execute(params![
                        flight_point as i64,
                        stage.name(),
                        batch as i64,
                        position as i64,
                        row.region_index as i64,
                        row.weighting as i64,
                        row.region.y1,
                        row.region.y2,
                        row.region.c_mov,
                        row.region.dy_cp,
                        row.weights[0],
                        row.weights[1],
                        row.q_pa,
                        row.objective,
                        row.rbm_reduction_pct,
                        row.hinge_roll_nm,
                        row.hinge_mla_nm,
                        row.hinge_all_nm,
                        row.feasible as i64,
                        row.status,
                        net,
                        row.n_ctrl_u as i64,
                        gust.map(|g| g.rbm_clean_nm),
                        gust.and_then(|g| g.rbm_preview_nm),
                        gust.and_then(|g| g.reduction_preview_pct),
                        gust.and_then(|g| g.hinge_nm),
                        gust.map(|g| g.status.clone()),
                        gust.and_then(|g| g.objective),
                        row.refine_stop,
                        gust.and_then(|g| g.rbm_law_nm),
                        gust.and_then(|g| g.reduction_law_pct),
                        gust.and_then(|g| g.rbm_causal_nm),
                        gust.and_then(|g| g.reduction_causal_pct),
                        gust.and_then(|g| g.causal_status.clone()),
                    ])
                    .map_err(&at)?;
            }
            transaction
                .execute(
                    "INSERT OR REPLACE INTO batches VALUES (?1, ?2, ?3)",
                    params![flight_point as i64, stage.name(), batch as i64],
                )
                .map_err(&at)?;
        }
        transaction.commit().map_err(&at)
    }
}

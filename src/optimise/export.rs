//! Problem export (`--dump-problems DIR`): every LP solved, in clarabel's JSON problem format
//! (one file each; `DefaultSolver::load_from_file` reads it back), and `DIR/index.csv` with the
//! columns `file, flight_point, problem, weight, status, objective, solver`: the status is
//! downwash's verdict on the solve (`optimal` only when it passed every check of
//! [`super::lp`]), the objective the value its engine found for that file's problem as written
//! (`q'x + x'Px/2`), empty where it found none, and the solver the engine's own word on the
//! solve (`simplex, warm`, clarabel's `Solved`, or clarabel's word with the simplex's reason
//! where the simplex gave way).

use super::lp::{LpSolver, Solution};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct IndexRow {
    pub file: String,
    pub flight_point: usize,
    pub problem: String,
    pub weight: String,
    pub status: String,
    pub objective: Option<f64>,
    pub solver: String,
}

/// Collects the problems of a run (from several threads).
pub struct Exporter {
    folder: PathBuf,
    rows: Mutex<Vec<IndexRow>>,
    errors: Mutex<Vec<String>>,
}

fn slug(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect()
}

impl Exporter {
    pub fn new(folder: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(folder)?;
        Ok(Self {
            folder: folder.to_path_buf(),
            rows: Mutex::new(Vec::new()),
            errors: Mutex::new(Vec::new()),
        })
    }

    /// Writes the problem `solver` holds, as solved, under a label such as `MLA w1`.
    pub fn record(&self, label: &str, flight_point: usize, solver: &LpSolver, solution: &Solution) {
        let file = format!("fp{flight_point}_{}.json", slug(label));
        let written =
            std::fs::File::create(self.folder.join(&file)).and_then(|mut f| solver.save(&mut f));
        if let Err(e) = written {
            let mut errors = self.errors.lock().unwrap_or_else(|p| p.into_inner());
            errors.push(format!("{}: {e}", self.folder.join(&file).display()));
            return;
        }
        let (problem, weight) = label.split_once(' ').unwrap_or((label, ""));
        let row = IndexRow {
            file,
            flight_point,
            problem: problem.to_string(),
            weight: weight.to_string(),
            status: solution.status.to_string(),
            objective: solution.objective.is_finite().then_some(solution.objective),
            solver: solution.solver_status.clone(),
        };
        self.rows
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .push(row);
    }

    /// Writes `index.csv`; the first error of any write, if one failed.
    pub fn finish(&self) -> Result<usize, String> {
        if let Some(e) = self
            .errors
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .first()
        {
            return Err(format!("cannot write a problem file: {e}"));
        }
        let mut rows = self.rows.lock().unwrap_or_else(|p| p.into_inner()).clone();
        rows.sort_by(|a, b| (a.flight_point, &a.file).cmp(&(b.flight_point, &b.file)));
        let path = self.folder.join("index.csv");
        let mut writer =
            csv::Writer::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        for row in &rows {
            writer
                .serialize(row)
                .map_err(|e| format!("{}: {e}", path.display()))?;
        }
        writer
            .flush()
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(rows.len())
    }
}

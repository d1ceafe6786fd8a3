//! Exact Pareto fronts of the MLA problem: RBM ratio `f1 = |RBM| / |RBM_clean|` against the
//! scaled hinge moment `f2 = M_beta,all / M_beta,max`, both minimised.
//!
//! For a bi-objective LP the front is convex and piecewise linear, so its vertices can be found
//! exactly by the dichotomic (NISE) scheme: the two lexicographic extremes first (least `f1`,
//! then least `f2` at that `f1`; and the other way round), then for each pair of adjacent
//! vertices P, Q one weighted LP with the weights normal to PQ: a point below PQ is a new vertex
//! (and both halves are searched again), none means PQ is an edge of the front. One LP per
//! vertex and one per edge check.
//!
//! Weighted-sum points solve one weighted LP; epsilon points are lexicographic too (least
//! hinge moment with `f1 <= epsilon`, then least `f1` at that hinge moment), so neither can be
//! a weakly dominated point. All LPs share one clarabel solver: objective and bounds change in
//! place.

use super::affine::AffineModel;
#[cfg(doc)]
use super::lp::ACCEPT;
use super::lp::{
    Family, LEXICOGRAPHIC_SLACK, LpSolver, Sense, Solution, Status, lexicographic_cap,
};
use super::outcome::{MlaState, mla_state};
use super::problem::{
    HINGE_UNIT_NM, MLA_WINGS, MlaData, MlaIndex, Weights, hinge_reach_nm, mla, mla_objective,
};

/// How far below a segment (relative, on unit-scale objectives) a point must lie to be a new
/// vertex, and how close to it a vertex may lie before it counts as a point of an edge: the
/// accuracy of the solves, not round-off ([`LEXICOGRAPHIC_SLACK`] is ten times [`ACCEPT`]).
const NEW_VERTEX: f64 = LEXICOGRAPHIC_SLACK;
/// More vertices than this means something is wrong with the problem.
const MAX_VERTICES: usize = 2000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    Exact,
    Weights,
    Epsilon,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Weights => "weights",
            Self::Epsilon => "epsilon",
        }
    }
}

/// One point of a front.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontPoint {
    pub method: Method,
    /// The weights whose LP found it (for exact vertices, the normal of the search).
    pub weights: Weights,
    pub epsilon: Option<f64>,
    pub state: MlaState,
    pub hinge_all_nm: f64,
    /// The last LP of the point.
    pub solution: Solution,
}

impl FrontPoint {
    fn objectives(&self, hinge_max_nm: f64) -> [f64; 2] {
        [self.state.rbm_ratio, self.hinge_all_nm / hinge_max_nm]
    }
}

/// What went wrong on the way to a front.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontError {
    pub what: String,
    pub status: Status,
}

/// Told of every solve: a label, the solver as solved and its solution.
pub type SolveObserver<'a> = Box<dyn FnMut(&str, &LpSolver, &Solution) + 'a>;

/// The MLA problem set up for fronts.
pub struct ParetoSolver<'a> {
    model: &'a AffineModel,
    data: MlaData<'a>,
    solver: LpSolver,
    index: MlaIndex,
    epsilon_row: usize,
    cap_row: usize,
    /// Bounds that never bind: on the RBM ratio, and on the hinge epigraph sum.
    open: [f64; 2],
    /// Told of every solve: a label and the solver as solved.
    pub on_solve: Option<SolveObserver<'a>>,
    solves: usize,
}

impl<'a> ParetoSolver<'a> {
    pub fn new(model: &'a AffineModel, data: MlaData<'a>) -> Result<Self, String> {
        let weights = Weights {
            hinge: 1.0,
            rbm: 1.0,
        };
        // M_beta,MLA <= M_beta,max, and the envelope keeps |RBM| within a few |RBM_clean|; an
        // open bound far beyond them but of the same scale keeps the problem well conditioned.
        // The hinge bound from the MLA's own reach: `hinge_scale_nm` may set a scale far below it.
        let reach = hinge_reach_nm(model, data.load_factor, data.budgets)
            .unwrap_or(data.hinge_max_nm)
            .max(data.hinge_max_nm);
        let open = [100.0, 100.0 * reach / HINGE_UNIT_NM];
        let (mut lp, index) = mla(model, &data, weights, Some(open[0]));
        let cap_row = lp.push(
            Sense::AtMost,
            index.t.clone().map(|j| (j, 1.0)).collect(),
            open[1],
            Family::Epsilon,
            "M_beta,MLA cap (lexicographic stage)",
        );
        let epsilon_row = index.epsilon_row.expect("built with an epsilon row");
        Ok(Self {
            solver: LpSolver::new(lp)?,
            model,
            data,
            index,
            epsilon_row,
            cap_row,
            open,
            on_solve: None,
            solves: 0,
        })
    }

    /// Number of LPs solved so far.
    pub fn solves(&self) -> usize {
        self.solves
    }

    fn run(&mut self, weights: Weights, label: &str) -> Result<(Solution, MlaState), FrontError> {
        let objective = mla_objective(self.solver.lp(), &self.index, &self.data, weights);
        let failed = |e: String| FrontError {
            what: label.to_string(),
            status: Status::Failed(e),
        };
        self.solver.set_objective(&objective).map_err(failed)?;
        let solution = self.solver.solve();
        self.solves += 1;
        if let Some(callback) = self.on_solve.as_mut() {
            callback(label, &self.solver, &solution);
        }
        if !solution.is_optimal() {
            return Err(FrontError {
                what: label.to_string(),
                status: solution.status.clone(),
            });
        }
        let state = mla_state(
            self.model,
            self.data.load_factor,
            &self.index,
            &solution.x,
            self.data.rbm_clean_nm,
        );
        Ok((solution, state))
    }

    fn point(
        &self,
        method: Method,
        weights: Weights,
        epsilon: Option<f64>,
        (solution, state): (Solution, MlaState),
    ) -> FrontPoint {
        FrontPoint {
            method,
            weights,
            epsilon,
            hinge_all_nm: self.data.hinge_roll_nm + state.hinge_nm,
            state,
            solution,
        }
    }

    /// Sets the epsilon bound and the hinge cap; `None` opens them.
    fn bounds(&mut self, epsilon: Option<f64>, cap: Option<f64>) -> Result<(), FrontError> {
        let epsilon = epsilon.unwrap_or(self.open[0]);
        let cap = cap.unwrap_or(self.open[1]);
        let failed = |e: String| FrontError {
            what: "bounds".to_string(),
            status: Status::Failed(e),
        };
        self.solver
            .set_rhs(self.epsilon_row, epsilon)
            .map_err(failed)?;
        self.solver.set_rhs(self.cap_row, cap).map_err(failed)
    }

    /// The weighted-sum optimum.
    pub fn weighted(&mut self, weights: Weights) -> Result<FrontPoint, FrontError> {
        self.bounds(None, None)?;
        let found = self.run(weights, "weights")?;
        Ok(self.point(Method::Weights, weights, None, found))
    }

    /// Least hinge moment with `f1 <= epsilon`, then least `f1` at that hinge moment.
    pub fn epsilon(&mut self, epsilon: f64) -> Result<FrontPoint, FrontError> {
        let hinge_only = Weights {
            hinge: 1.0,
            rbm: 0.0,
        };
        let rbm_only = Weights {
            hinge: 0.0,
            rbm: 1.0,
        };
        self.bounds(Some(epsilon), None)?;
        let (_, first) = self.run(hinge_only, "epsilon")?;
        let cap = lexicographic_cap(first.hinge_nm / (MLA_WINGS * HINGE_UNIT_NM));
        self.bounds(Some(epsilon), Some(cap))?;
        let found = self.run(rbm_only, "epsilon lexicographic")?;
        self.bounds(None, None)?;
        Ok(self.point(Method::Epsilon, hinge_only, Some(epsilon), found))
    }

    /// The least RBM ratio any feasible net reaches.
    pub fn least_rbm_ratio(&mut self) -> Result<f64, FrontError> {
        self.bounds(None, None)?;
        let (_, state) = self.run(
            Weights {
                hinge: 0.0,
                rbm: 1.0,
            },
            "least RBM",
        )?;
        Ok(state.rbm_ratio)
    }

    /// The lexicographic extremes: least `f1` first (`rbm_first`) or least `f2` first.
    fn extreme(&mut self, rbm_first: bool) -> Result<FrontPoint, FrontError> {
        let (first, second) = if rbm_first {
            ((0.0, 1.0), (1.0, 0.0))
        } else {
            ((1.0, 0.0), (0.0, 1.0))
        };
        let weights = |(hinge, rbm): (f64, f64)| Weights { hinge, rbm };
        self.bounds(None, None)?;
        let (_, stage) = self.run(weights(first), "extreme")?;
        if rbm_first {
            self.bounds(Some(lexicographic_cap(stage.rbm_ratio)), None)?;
        } else {
            self.bounds(
                None,
                Some(lexicographic_cap(
                    stage.hinge_nm / (MLA_WINGS * HINGE_UNIT_NM),
                )),
            )?;
        }
        let found = self.run(weights(second), "extreme lexicographic")?;
        self.bounds(None, None)?;
        Ok(self.point(Method::Exact, weights(first), None, found))
    }

    /// Every vertex of the front, from the largest RBM reduction to the least hinge moment.
    pub fn exact_front(&mut self) -> Result<Vec<FrontPoint>, FrontError> {
        let h_max = self.data.hinge_max_nm;
        let a = self.extreme(true)?;
        let b = self.extreme(false)?;
        let same = |p: &FrontPoint, q: &FrontPoint| {
            let (x, y) = (p.objectives(h_max), q.objectives(h_max));
            (x[0] - y[0]).abs() <= NEW_VERTEX * (1.0 + x[0].abs())
                && (x[1] - y[1]).abs() <= NEW_VERTEX * (1.0 + x[1].abs())
        };
        if same(&a, &b) {
            return Ok(vec![a]);
        }
        let mut vertices = vec![a, b];
        // Segments to check, as indices into `vertices` ordered by f1.
        let mut pending = vec![(0usize, 1usize)];
        self.bounds(None, None)?;
        while let Some((p, q)) = pending.pop() {
            let (fp, fq) = (vertices[p].objectives(h_max), vertices[q].objectives(h_max));
            let (hinge, rbm) = (fq[0] - fp[0], fp[1] - fq[1]);
            if hinge <= 0.0 || rbm <= 0.0 {
                continue;
            }
            // Normalised, so that "below the segment" compares values of unit scale.
            let weights = Weights {
                hinge: hinge / (hinge + rbm),
                rbm: rbm / (hinge + rbm),
            };
            let found = self.run(weights, "front")?;
            let c = self.point(Method::Exact, weights, None, found);
            let fc = c.objectives(h_max);
            let on_segment = weights.rbm * fp[0] + weights.hinge * fp[1];
            let value = weights.rbm * fc[0] + weights.hinge * fc[1];
            if value < on_segment - NEW_VERTEX * (1.0 + on_segment.abs()) {
                if vertices.len() >= MAX_VERTICES {
                    return Err(FrontError {
                        what: format!("more than {MAX_VERTICES} vertices"),
                        status: Status::Failed("front search did not converge".to_string()),
                    });
                }
                vertices.push(c);
                let k = vertices.len() - 1;
                pending.push((p, k));
                pending.push((k, q));
            }
        }
        vertices.sort_by(|x, y| x.state.rbm_ratio.total_cmp(&y.state.rbm_ratio));
        let objectives: Vec<[f64; 2]> = vertices.iter().map(|v| v.objectives(h_max)).collect();
        let keep = convex_vertices(&objectives).map_err(|what| FrontError {
            what,
            status: Status::Failed("the front is not convex".to_string()),
        })?;
        Ok(vertices
            .into_iter()
            .enumerate()
            .filter(|(k, _)| keep.contains(k))
            .map(|(_, v)| v)
            .collect())
    }
}

/// The vertices of a front `[f1, f2]` sorted by `f1` that are corners: a vertex within
/// [`NEW_VERTEX`] of the segment joining its neighbours lies on an edge and is dropped. What
/// remains must be strictly convex, the magnitude of the slope falling from one edge to the
/// next; a vertex above the segment joining its neighbours is an error, naming it.
fn convex_vertices(points: &[[f64; 2]]) -> Result<Vec<usize>, String> {
    let mut keep: Vec<usize> = (0..points.len()).collect();
    loop {
        let mut on_edge = None;
        for k in 1..keep.len().saturating_sub(1) {
            let [p, c, q] = [points[keep[k - 1]], points[keep[k]], points[keep[k + 1]]];
            let (hinge, rbm) = (q[0] - p[0], p[1] - q[1]);
            if hinge + rbm <= 0.0 {
                // Its neighbours coincide: the middle point is on that "edge".
                on_edge = Some(k);
                break;
            }
            let (hinge, rbm) = (hinge / (hinge + rbm), rbm / (hinge + rbm));
            let on_segment = rbm * p[0] + hinge * p[1];
            let below = on_segment - (rbm * c[0] + hinge * c[1]);
            let tolerance = NEW_VERTEX * (1.0 + on_segment.abs());
            if below < -tolerance {
                return Err(format!(
                    "front vertex {k} (RBM ratio {:.9}, hinge ratio {:.9}) lies {:.1e} above the edge of its neighbours",
                    c[0], c[1], -below
                ));
            }
            if below <= tolerance {
                on_edge = Some(k);
                break;
            }
        }
        match on_edge {
            Some(k) => {
                keep.remove(k);
            }
            None => return Ok(keep),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::convex_vertices;

    #[test]
    fn a_vertex_on_an_edge_is_dropped_and_corners_are_kept() {
        // f2 = 1 - f1 from (0, 1) to (0.5, 0.5), then flatter to (1, 0.3): (0.25, 0.75) lies
        // on the first edge, 1e-9 off it (below the solves' accuracy).
        let points = [[0.0, 1.0], [0.25, 0.75 - 1e-9], [0.5, 0.5], [1.0, 0.3]];
        assert_eq!(convex_vertices(&points).unwrap(), vec![0, 2, 3]);
    }

    #[test]
    fn a_vertex_above_the_edge_of_its_neighbours_is_an_error() {
        let points = [[0.0, 1.0], [0.5, 0.6], [1.0, 0.0]];
        let error = convex_vertices(&points).unwrap_err();
        assert!(
            error.contains("vertex 1") && error.contains("above"),
            "{error}"
        );
    }

    #[test]
    fn slopes_fall_strictly_on_what_is_kept() {
        let points = [[0.0, 1.0], [0.1, 0.5], [0.2, 0.45], [0.4, 0.4], [0.8, 0.35]];
        let keep = convex_vertices(&points).unwrap();
        let slopes: Vec<f64> = keep
            .windows(2)
            .map(|w| {
                let (p, q) = (points[w[0]], points[w[1]]);
                (p[1] - q[1]) / (q[0] - p[0])
            })
            .collect();
        assert!(slopes.windows(2).all(|s| s[1] < s[0]), "{slopes:?}");
        assert_eq!(keep, vec![0, 1, 2, 3, 4]);
    }
}

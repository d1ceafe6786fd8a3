//! What a finished sweep reports from its rows: the best exact row of a weighting and the
//! Pareto rows of RBM reduction against total hinge moment.

use super::{Row, Stage};

/// The best feasible exact row of weighting `w_i` at flight point `fp` (lowest objective, then
/// lowest region index).
pub fn best_exact(rows: &[Row], fp: usize, w_i: usize) -> Option<&Row> {
    rows.iter()
        .filter(|r| r.flight_point == fp && r.weighting == w_i)
        .filter(|r| r.stage == Stage::Exact && r.feasible && r.objective.is_some())
        .min_by(|a, b| {
            let value = |r: &Row| r.objective.unwrap_or(f64::INFINITY);
            value(a)
                .total_cmp(&value(b))
                .then(a.region_index.cmp(&b.region_index))
        })
}

/// The rows no other feasible exact or refined row of the same flight point beats in both RBM reduction
/// (higher) and total hinge moment (lower); in row order.
pub fn pareto(rows: &[Row]) -> Vec<&Row> {
    let candidates: Vec<&Row> = rows
        .iter()
        .filter(|r| r.stage != Stage::Screen && r.feasible)
        .filter(|r| r.rbm_reduction_pct.is_some() && r.hinge_all_nm.is_some())
        .collect();
    let key = |r: &Row| {
        (
            r.rbm_reduction_pct.unwrap_or(0.0),
            r.hinge_all_nm.unwrap_or(0.0),
        )
    };
    candidates
        .iter()
        .copied()
        .filter(|r| {
            let (gain, cost) = key(r);
            !candidates.iter().any(|o| {
                let (g, c) = key(o);
                o.flight_point == r.flight_point && g >= gain && c <= cost && (g > gain || c < cost)
            })
        })
        .collect()
}

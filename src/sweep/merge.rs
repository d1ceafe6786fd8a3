//! Shards back into one sweep (`downwash merge`): the rows of all shards, with the exact stage
//! decided again over all of them, so that the result is exactly what one unsharded run gives.
//!
//! Every shard screens its own regions and solves its own top `k` of every weighting exactly.
//! A region in the top `k` of all regions is in the top `k` of its shard (its shard's ranking
//! is part of the whole ranking), so the shards together hold the exact rows the whole run
//! would solve; exact rows of regions that are not in the overall top `k` go back to their
//! screen rows. The Pareto front is then recomputed over all.

use super::execute::{Row, Stage};
use std::collections::BTreeMap;

/// Per (flight point, region, weighting), the row a whole run reports, given every stored row
/// of every shard, the flight points in the spec's order and the spec's `top_k`.
pub fn merge(rows: Vec<Row>, flight_points: &[usize], top_k: usize) -> Vec<Row> {
    let order = |fp: usize| {
        flight_points
            .iter()
            .position(|&p| p == fp)
            .unwrap_or(usize::MAX)
    };
    let mut screen: BTreeMap<(usize, usize, usize), Row> = BTreeMap::new();
    let mut exact: BTreeMap<(usize, usize, usize), Row> = BTreeMap::new();
    for row in rows {
        let key = (order(row.flight_point), row.region_index, row.weighting);
        match row.stage {
            Stage::Screen => screen.insert(key, row),
            Stage::Exact => exact.insert(key, row),
        };
    }
    // The overall top k of every (flight point, weighting), as the executor ranks them.
    let mut ranked: BTreeMap<(usize, usize), Vec<(f64, usize)>> = BTreeMap::new();
    for (&(fp, region, w), row) in &screen {
        if let (true, Some(objective)) = (row.feasible, row.objective) {
            ranked.entry((fp, w)).or_default().push((objective, region));
        }
    }
    let mut chosen = std::collections::BTreeSet::new();
    for ((fp, w), mut list) in ranked {
        list.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (_, region) in list.into_iter().take(top_k) {
            chosen.insert((fp, region, w));
        }
    }
    screen
        .into_iter()
        .map(|(key, row)| match exact.remove(&key) {
            Some(solved) if chosen.contains(&key) => solved,
            _ => row,
        })
        .collect()
}

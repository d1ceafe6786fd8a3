//! Shards back into one sweep (`downwash merge`): the rows of all shards, with the exact stage
//! decided again over all of them, so that the result is exactly what one unsharded run gives.
//!
//! Every shard screens its own regions and solves its own top `k` of every weighting exactly.
//! A region in the top `k` of all regions is in the top `k` of its shard (its shard's ranking
//! is part of the whole ranking), so the shards together hold the exact rows the whole run
//! would solve; exact rows of regions that are not in the overall top `k` go back to their
//! screen rows. The Pareto front is then recomputed over all.
//!
//! A refined row is kept when it started from the best exact row of its flight point and
//! weighting over all shards. A shard whose own best was another region refined that one
//! instead; `downwash merge` then resumes the merged store as one run, which refines what is
//! missing (and nothing else: every other batch is found done).

use super::execute::{BATCH, EXACT_BATCH, Row, Stage, best_exact, exact_order};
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
    let mut refined: BTreeMap<(usize, usize, usize), Row> = BTreeMap::new();
    for row in rows {
        let key = (order(row.flight_point), row.region_index, row.weighting);
        match row.stage {
            Stage::Screen => screen.insert(key, row),
            Stage::Exact => exact.insert(key, row),
            Stage::Refined => refined.insert((key.0, key.2, key.1), row),
        };
    }
    // The overall top k of every (flight point, weighting), as the executor ranks them.
    let mut ranked: BTreeMap<(usize, usize), Vec<&Row>> = BTreeMap::new();
    for (&(fp, _, w), row) in &screen {
        ranked.entry((fp, w)).or_default().push(row);
    }
    let mut chosen = std::collections::BTreeSet::new();
    for ((fp, w), mut list) in ranked {
        list.sort_by(|a, b| exact_order(a, b));
        for row in list.into_iter().take(top_k) {
            chosen.insert((fp, row.region_index, w));
        }
    }
    let merged: Vec<Row> = screen
        .into_iter()
        .map(|(key, row)| match exact.remove(&key) {
            Some(solved) if chosen.contains(&key) => solved,
            _ => row,
        })
        .collect();
    let mut out = Vec::with_capacity(merged.len() + refined.len());
    for (position, &fp) in flight_points.iter().enumerate() {
        let at_point: Vec<Row> = merged
            .iter()
            .filter(|r| r.flight_point == fp)
            .cloned()
            .collect();
        let weightings = at_point.iter().map(|r| r.weighting + 1).max().unwrap_or(0);
        let kept: Vec<Row> = (0..weightings)
            .filter_map(|w| {
                let start = best_exact(&at_point, fp, w)?;
                refined.remove(&(position, w, start.region_index))
            })
            .collect();
        out.extend(at_point);
        out.extend(kept);
    }
    out
}

/// One journal batch: flight point (from 1), stage, batch index and rows.
pub type Batch = (usize, Stage, usize, Vec<Row>);

/// The batches an unsharded run of all candidates records, from every shard's screen rows and
/// the merged rows: screen batches of [`BATCH`] consecutive regions, then the exact batches of
/// [`EXACT_BATCH`] chosen regions, then the refined rows there are, in the executor's order. A
/// store holding them is the store of that run, less the refinements no shard made (`--resume`
/// finds every other batch done).
pub fn single_run_batches(screen: &[Row], merged: &[Row], flight_points: &[usize]) -> Vec<Batch> {
    let mut batches = Vec::new();
    for &fp in flight_points {
        let mut grouped: BTreeMap<usize, Vec<Row>> = BTreeMap::new();
        let mut rows: Vec<&Row> = screen.iter().filter(|r| r.flight_point == fp).collect();
        rows.sort_by_key(|r| (r.region_index, r.weighting));
        for row in rows {
            grouped
                .entry(row.region_index / BATCH)
                .or_default()
                .push(row.clone());
        }
        batches.extend(
            grouped
                .into_iter()
                .map(|(b, rows)| (fp, Stage::Screen, b, rows)),
        );
        let exact: Vec<&Row> = merged
            .iter()
            .filter(|r| r.flight_point == fp && r.stage == Stage::Exact)
            .collect();
        let mut regions: Vec<usize> = exact.iter().map(|r| r.region_index).collect();
        regions.dedup();
        for (b, chunk) in regions.chunks(EXACT_BATCH).enumerate() {
            let rows = exact
                .iter()
                .filter(|r| chunk.contains(&r.region_index))
                .map(|r| (*r).clone())
                .collect();
            batches.push((fp, Stage::Exact, b, rows));
        }
        batches.extend(
            merged
                .iter()
                .filter(|r| r.flight_point == fp && r.stage == Stage::Refined)
                .map(|r| (fp, Stage::Refined, r.weighting, vec![r.clone()])),
        );
    }
    batches
}

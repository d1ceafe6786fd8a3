//! From a continuous movable to K rigid ones: the optimal split of the region's strips into K
//! contiguous spanwise segments of constant downwash, least squares on the spanwise distribution
//! (each strip's area-weighted mean downwash, weighted by its covered area), solved exactly by
//! dynamic programming in O(K n^2).

use serde::Serialize;

/// One strip's share of the spanwise distribution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpanwiseSample {
    /// Index into [`super::SurfacePanels::strips`].
    pub strip: usize,
    /// Spanwise extent, fractions of the surface's span.
    pub eta: [f64; 2],
    pub y: f64,
    /// Covered area [m^2], the least-squares weight.
    pub weight: f64,
    /// Area-weighted mean downwash.
    pub w: f64,
}

/// One rigid movable: strips `first..end` at constant downwash `w`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Segment {
    pub first: usize,
    pub end: usize,
    pub eta: [f64; 2],
    pub w: f64,
}

/// The optimal K-segment fit and its weighted squared error.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    pub segments: Vec<Segment>,
    pub squared_error: f64,
}

/// Best fit of `samples` (in spanwise order) by `k` segments (`1 <= k <= samples.len()`).
pub fn fit(samples: &[SpanwiseSample], k: usize) -> Fit {
    let n = samples.len();
    assert!(k >= 1 && k <= n, "need 1 <= K <= number of strips");
    // Prefix sums of weight, weight w and weight w^2 give each segment's error in O(1).
    let mut s0 = vec![0.0; n + 1];
    let mut s1 = vec![0.0; n + 1];
    let mut s2 = vec![0.0; n + 1];
    for (i, s) in samples.iter().enumerate() {
        s0[i + 1] = s0[i] + s.weight;
        s1[i + 1] = s1[i] + s.weight * s.w;
        s2[i + 1] = s2[i] + s.weight * s.w * s.w;
    }
    let cost = |a: usize, b: usize| {
        let (w, m, q) = (s0[b] - s0[a], s1[b] - s1[a], s2[b] - s2[a]);
        if w > 0.0 {
            (q - m * m / w).max(0.0)
        } else {
            0.0
        }
    };
    let mean = |a: usize, b: usize| {
        let w = s0[b] - s0[a];
        if w > 0.0 { (s1[b] - s1[a]) / w } else { 0.0 }
    };
    // best[j][i]: least error of the first i samples in j segments; cut[j][i] the last cut.
    let mut best = vec![vec![f64::INFINITY; n + 1]; k + 1];
    let mut cut = vec![vec![0usize; n + 1]; k + 1];
    best[0][0] = 0.0;
    for j in 1..=k {
        for i in j..=n {
            for c in (j - 1)..i {
                let candidate = best[j - 1][c] + cost(c, i);
                if candidate < best[j][i] {
                    best[j][i] = candidate;
                    cut[j][i] = c;
                }
            }
        }
    }
    let mut segments = Vec::with_capacity(k);
    let mut end = n;
    for j in (1..=k).rev() {
        let first = cut[j][end];
        segments.push(Segment {
            first,
            end,
            eta: [samples[first].eta[0], samples[end - 1].eta[1]],
            w: mean(first, end),
        });
        end = first;
    }
    segments.reverse();
    Fit {
        segments,
        squared_error: best[k][n],
    }
}

/// The spanwise distribution of one part of a movable downwash over the starboard strips of the
/// region: `row_downwash` is `B net` per basis row, `areas` the lattice panel areas.
pub fn spanwise_samples(
    basis: &super::BasisMatrix,
    panels: &super::SurfacePanels,
    areas: &[f64],
    row_downwash: &[f64],
) -> Vec<SpanwiseSample> {
    let mut by_strip: Vec<Option<(f64, f64)>> = vec![None; panels.strips.len()];
    for (row, w) in basis.rows.iter().zip(row_downwash) {
        if panels.strips[row.strip].side != crate::geometry::Side::Right {
            continue;
        }
        let entry = by_strip[row.strip].get_or_insert((0.0, 0.0));
        entry.0 += row.coverage * areas[row.panel];
        entry.1 += areas[row.panel] * w;
    }
    by_strip
        .iter()
        .enumerate()
        .filter_map(|(i, e)| {
            let (weight, moment) = (*e)?;
            let strip = &panels.strips[i];
            Some(SpanwiseSample {
                strip: i,
                eta: strip.eta,
                y: strip.y,
                weight,
                w: if weight > 0.0 { moment / weight } else { 0.0 },
            })
        })
        .collect()
}

/// Per basis row, the downwash of the rigid movables of `fit` (constant over each segment,
/// times the row's coverage); port rows follow their starboard twins.
pub fn segment_row_downwash(
    basis: &super::BasisMatrix,
    panels: &super::SurfacePanels,
    samples: &[SpanwiseSample],
    fit: &Fit,
) -> Vec<f64> {
    basis
        .rows
        .iter()
        .map(|row| {
            let eta = panels.strips[row.strip].eta;
            let sample = samples.iter().position(|s| s.eta == eta);
            let segment =
                sample.and_then(|s| fit.segments.iter().find(|g| s >= g.first && s < g.end));
            segment.map_or(0.0, |g| row.coverage * g.w)
        })
        .collect()
}

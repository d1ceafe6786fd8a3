//! The GLA program as first built: per gust a [`Block`] (its knots, responses, variables and
//! the samples whose rows are in), C_defl (the HQ budgets of Eq. 16) and C_rate at the knots,
//! the strips' hinge epigraphs (Eqs. 11-12 over time) and the first RBM rows, and the rows a
//! round takes in.

use super::responses::Responses;
use super::{GlaIndex, GlaPoint, Gust, Knots, largest_magnitude};
use crate::gust::response::Schedule;
use crate::optimise::lp::{Family, Lp, Sense};
use crate::optimise::problem::{HINGE_UNIT_NM, MLA_WINGS};

/// One gust's part of a program: its knots, its channels' responses, its variables and the
/// samples whose rows are in.
pub(super) struct Block {
    pub(super) gust: Gust,
    pub(super) knots: Knots,
    pub(super) responses: Responses,
    pub(super) index: GlaIndex,
    /// The largest `|dRBM|` of the clean aircraft in this gust [N m].
    pub(super) clean_increment: f64,
    /// Prefixes its rows' labels in a program of several gusts.
    tag: String,
    pub(super) active: std::collections::HashSet<(usize, usize)>,
}

/// The program of `gusts` sharing the RBM epigraph and the strips' hinge epigraphs (one gust:
/// its own program; several: the envelope's, [`solve_worst`]), with C_defl, C_rate and the hinge
/// rows of each gust and its first RBM rows: at every knot, half-way between knots and at the
/// clean peak. The RBM rows are scaled by the largest clean increment of all the gusts.
pub(super) fn program(point: &GlaPoint, gusts: &[Gust]) -> (Lp, Vec<Block>, f64) {
    let mut lp = Lp::default();
    let n_g = point.stations.count;
    let several = gusts.len() > 1;
    let mut parts = Vec::with_capacity(gusts.len());
    for (b, &gust) in gusts.iter().enumerate() {
        let knots = Knots::new(point, &gust);
        let responses = Responses::new(point, &gust, &knots);
        let first = lp.variables.len();
        let tag = if several {
            format!("[{b}]")
        } else {
            String::new()
        };
        for g in 0..n_g {
            for k in 1..=knots.free() {
                lp.variable(format!("u{tag}[{g}][{k}]"), 0.0);
            }
        }
        parts.push((gust, knots, responses, first));
    }
    let rbm = lp.variable("rbm_ratio", point.weights.rbm);
    let n_strips = point.hinges.len();
    let hinge_cost = point.weights.hinge * MLA_WINGS * HINGE_UNIT_NM / point.hinge_scale_nm;
    let hinge_start = lp.variables.len();
    for j in 0..n_strips {
        lp.variable(format!("t[{j}]"), hinge_cost);
    }
    // The strips' rows come in lazily; until one does, its epigraph is only non-negative.
    for j in 0..n_strips {
        lp.push(
            Sense::AtMost,
            vec![(hinge_start + j, -1.0)],
            0.0,
            Family::Epigraph,
            format!("t[{j}] >= 0"),
        );
    }
    let scale = parts
        .iter()
        .map(|p| largest_magnitude(&p.2.clean[0]))
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let blocks = parts
        .into_iter()
        .map(|(gust, knots, responses, first)| {
            let index = GlaIndex {
                first,
                free_knots: knots.free(),
                n_schedules: n_g,
                rbm,
                hinge: hinge_start..hinge_start + n_strips,
            };
            let mut block = Block {
                gust,
                clean_increment: largest_magnitude(&responses.clean[0]),
                tag: if several {
                    format!("{}: ", gust.name())
                } else {
                    String::new()
                },
                knots,
                responses,
                index,
                active: std::collections::HashSet::new(),
            };
            block.static_rows(&mut lp, point);
            let clean = &block.responses.clean[0];
            let clean_peak = (0..clean.len())
                .max_by(|&a, &b| clean[a].abs().total_cmp(&clean[b].abs()))
                .unwrap_or(0);
            // Every knot and every half-way point, the last knot and half a step past it too
            // (the schedule's end, where the structure is still moving).
            let at = &block.knots.at;
            let last = at[at.len() - 1];
            let past = last + (last - at[at.len() - 2]) / 2;
            let start: Vec<(usize, usize)> = at
                .windows(2)
                .flat_map(|w| [w[0], (w[0] + w[1]) / 2])
                .chain([last, past, clean_peak])
                .map(|s| (0, s % block.responses.samples))
                .collect();
            block.take_in(&mut lp, point, &start, scale);
            block
        })
        .collect();
    (lp, blocks, scale)
}

impl Block {
    /// C_defl and C_rate.
    fn static_rows(&self, lp: &mut Lp, point: &GlaPoint) {
        let (index, knots, tag) = (&self.index, &self.knots, &self.tag);
        for g in 0..index.n_schedules {
            let [lo, hi] = point.budgets[g];
            for k in 1..=index.free_knots {
                lp.push_range(
                    vec![(index.u(g, k), 1.0)],
                    [lo, hi],
                    Family::Deflection,
                    &format!("{tag}budget station {g} knot {k}"),
                );
            }
            for k in 0..=index.free_knots {
                let step = point.rate_per_s * (knots.at[k + 1] - knots.at[k]) as f64 * knots.dt_s;
                let mut terms = Vec::with_capacity(2);
                if k < index.free_knots {
                    terms.push((index.u(g, k + 1), 1.0));
                }
                if k >= 1 {
                    terms.push((index.u(g, k), -1.0));
                }
                lp.push_range(
                    terms,
                    [-step, step],
                    Family::Rate,
                    &format!("{tag}rate station {g} knots {k}-{}", k + 1),
                );
            }
        }
    }

    /// The histories of the program's channels `cs` (indices into its channels) under
    /// `schedule`, from one forward response each.
    pub(super) fn forward(
        &self,
        point: &GlaPoint,
        schedule: &Schedule,
        cs: &[usize],
    ) -> Vec<Vec<f64>> {
        let channels: Vec<usize> = cs.iter().map(|&c| self.responses.channels[c]).collect();
        point.transfer.channels_with(
            self.gust.gradient_m,
            self.gust.amplitude_m_s,
            Some(schedule),
            &channels,
        )
    }

    /// The rows of every `(channel, sample)` of `keys` not yet in.
    pub(super) fn take_in(
        &mut self,
        lp: &mut Lp,
        point: &GlaPoint,
        keys: &[(usize, usize)],
        rbm_scale: f64,
    ) {
        let dt = self.knots.dt_s;
        for &key in keys {
            if self.active.insert(key) {
                self.responses.ensure(point, key.0);
                sample_rows(lp, point, self, key, rbm_scale, dt);
            }
        }
    }

    /// Every channel's increment over the 1 g trim at every sample for the knot values `x`:
    /// from the hats where a channel has rows (what the program sees), and from one forward
    /// response of the schedule for the channels without (the same history to round-off).
    pub(super) fn increments(&self, point: &GlaPoint, x: &[f64]) -> Vec<Vec<f64>> {
        let responses = &self.responses;
        let unwatched: Vec<usize> = (0..responses.channels.len())
            .filter(|&c| !responses.watched(c))
            .collect();
        let mut forward = if unwatched.is_empty() {
            Vec::new()
        } else {
            let schedule = self.index.schedule(x, self.knots.times_s());
            self.forward(point, &schedule, &unwatched)
        }
        .into_iter();
        (0..responses.channels.len())
            .map(|c| {
                if responses.watched(c) {
                    responses.controlled(&self.index, c, x)
                } else {
                    forward.next().unwrap_or_default()
                }
            })
            .collect()
    }
}

/// The rows one sample of one channel adds: the RBM epigraph (channel 0) or C_loads.
fn sample_rows(
    lp: &mut Lp,
    point: &GlaPoint,
    block: &Block,
    (c, s): (usize, usize),
    rbm_scale: f64,
    dt: f64,
) {
    let (responses, index, tag) = (&block.responses, &block.index, &block.tag);
    let clean = responses.clean[c][s];
    let time = s as f64 * dt;
    if c == 0 {
        let base = clean / rbm_scale;
        let terms = responses.terms(point, index, (0, s), 1.0 / rbm_scale);
        for sign in [1.0, -1.0] {
            let mut row: Vec<(usize, f64)> = terms.iter().map(|&(v, a)| (v, sign * a)).collect();
            row.push((index.rbm, -1.0));
            lp.push(
                Sense::AtMost,
                row,
                -sign * base,
                Family::Epigraph,
                format!("{tag}|RBM| / |RBM_clean| at t {time:.4} s"),
            );
        }
    } else if point.strip_of(c).is_none() {
        let monitor = &point.monitors[c - 1];
        let base = monitor.one_g + clean;
        let [lo, hi] = monitor.bounds;
        lp.push_range(
            responses.terms(point, index, (c, s), 1.0),
            [lo - base, hi - base],
            Family::Loads,
            &format!("{tag}{} - clean part at t {time:.4} s", monitor.name),
        );
    } else {
        let j = point.strip_of(c).expect("a strip's channel");
        let base = point.hinges[j].one_g + clean;
        let terms = responses.terms(point, index, (c, s), 1.0);
        for sign in [1.0, -1.0] {
            let mut row: Vec<(usize, f64)> = terms.iter().map(|&(v, a)| (v, sign * a)).collect();
            row.push((index.hinge.start + j, -HINGE_UNIT_NM));
            lp.push(
                Sense::AtMost,
                row,
                -sign * base,
                Family::Epigraph,
                format!("{tag}|M_strip {j}| at t {time:.4} s"),
            );
        }
    }
}

/// The scale of a strip's hinge rows: its share of `M_beta,max` [N m].
pub(super) fn hinge_row_scale(point: &GlaPoint) -> f64 {
    (point.hinge_scale_nm / (MLA_WINGS * point.hinges.len().max(1) as f64)).max(1.0)
}

//! The two phases of the simplex (module docs of [`super`]): the dual phase, in which the
//! most violated row enters by its dual steepest-edge weight and Harris' two-pass test picks
//! the slot that leaves, and the primal phase, in which the most negative multiplier leaves
//! and the first row in the way enters; and the cost perturbation that joins them.

use super::{
    Constraint, DEGENERATE_RUN, DUAL_TOLERANCE, PERTURBATION, PIVOT_TOLERANCE, PRIMAL_TOLERANCE,
    REFACTOR, Simplex, Slot,
};

impl Simplex {
    pub(super) fn leaves(&self, slot: Slot) -> bool {
        match slot.constraint {
            Constraint::Row(i) => !self.rows[i].equal,
            Constraint::Box(_) => true,
        }
    }

    /// The most violated constraint outside the basis (violation over its 2-norm), if any
    /// violation exceeds the tolerance.
    pub(super) fn most_violated(&self) -> Option<Slot> {
        let mut best: Option<(f64, Slot)> = None;
        for (i, row) in self.rows.iter().enumerate() {
            if self.slot_of_row[i].is_some() {
                continue;
            }
            let excess = self.activity[i] - row.rhs;
            let (violation, sign) = if row.equal && excess < 0.0 {
                (-excess, -1.0)
            } else {
                (excess, 1.0)
            };
            if violation > PRIMAL_TOLERANCE * (1.0 + row.rhs.abs()) {
                let score = violation * violation / self.weights[i];
                if best.is_none_or(|(b, _)| score > b) {
                    best = Some((
                        score,
                        Slot {
                            constraint: Constraint::Row(i),
                            sign,
                        },
                    ));
                }
            }
        }
        for j in 0..self.n {
            let excess = self.x[j].abs() - self.half_width;
            if excess > PRIMAL_TOLERANCE * self.half_width
                && !self.boxed[j]
                && best.is_none_or(|(b, _)| excess * excess > b)
            {
                best = Some((
                    excess * excess,
                    Slot {
                        constraint: Constraint::Box(j),
                        sign: self.x[j].signum(),
                    },
                ));
            }
        }
        best.map(|(_, slot)| slot)
    }

    /// The dual phase until no row is violated: `Ok(true)` optimal, `Ok(false)` infeasible.
    pub(super) fn dual_phase(&mut self, pivots: &mut usize, cap: usize) -> Result<bool, String> {
        let tolerance = DUAL_TOLERANCE * self.cost_scale();
        while let Some(entering) = self.most_violated() {
            if *pivots >= cap {
                return Err(format!("the dual phase reached {cap} pivots"));
            }
            let (normal, _) = self.normal(entering);
            let d = self.transformed(&normal);
            let largest = (0..self.n)
                .filter(|&s| self.leaves(self.slots[s]))
                .fold(0.0_f64, |m, s| m.max(d[s]));
            let least = PIVOT_TOLERANCE * largest.max(1e-300);
            let candidates: Vec<usize> = (0..self.n)
                .filter(|&s| self.leaves(self.slots[s]) && d[s] > least)
                .collect();
            if candidates.is_empty() {
                return Ok(false);
            }
            // Harris: the largest step any candidate allows within the tolerance, then the
            // largest pivot among those that block before it.
            let bound = candidates
                .iter()
                .map(|&s| (self.y[s].max(0.0) + tolerance) / d[s])
                .fold(f64::INFINITY, f64::min);
            let q = candidates
                .iter()
                .copied()
                .filter(|&s| self.y[s].max(0.0) / d[s] <= bound)
                .max_by(|&a, &b| d[a].total_cmp(&d[b]))
                .expect("the candidate that set the bound");
            self.replace(q, entering, &d);
            self.y[q] = self.y[q].max(0.0);
            *pivots += 1;
            if self.since_refactor >= REFACTOR && !self.refactor() {
                return Err("a singular basis".into());
            }
        }
        Ok(true)
    }

    /// The primal phase until no multiplier is negative: `Ok(true)` optimal, `Ok(false)` an
    /// edge without end (only the box can end it, so this does not happen in practice).
    pub(super) fn primal_phase(&mut self, pivots: &mut usize, cap: usize) -> Result<bool, String> {
        let n = self.n;
        let tolerance = DUAL_TOLERANCE * self.cost_scale();
        let mut still = 0;
        loop {
            let bland = still >= DEGENERATE_RUN;
            let Some(q) = self.leaving_slot(tolerance, bland) else {
                return Ok(true);
            };
            if *pivots >= cap {
                return Err(format!("the primal phase reached {cap} pivots"));
            }
            // Along -u: the rates of every constraint outside the basis.
            let direction: Vec<f64> = (0..n).map(|j| -self.inverse[j * n + q]).collect();
            let mut blocking = self.blocking(&direction);
            let largest = blocking.iter().fold(0.0_f64, |m, b| m.max(b.1));
            let least = PIVOT_TOLERANCE * largest.max(1e-300);
            blocking.retain(|b| b.1 > least);
            if blocking.is_empty() {
                return Ok(false);
            }
            let entering = self.entering_slot(&blocking, bland);
            let (slack, entering) = entering.expect("a blocking constraint");
            let (normal, _) = self.normal(entering);
            let d = self.transformed(&normal);
            if d[q].abs() <= 1e-300 {
                return Err("a singular pivot".into());
            }
            if slack.max(0.0) <= PRIMAL_TOLERANCE {
                still += 1;
            } else {
                still = 0;
            }
            self.replace(q, entering, &d);
            *pivots += 1;
            if self.since_refactor >= REFACTOR && !self.refactor() {
                return Err("a singular basis".into());
            }
        }
    }

    /// The slot of the primal phase that leaves: the active inequality of the most negative
    /// multiplier over the edge's length (the lowest slot of a negative one, `bland`, after
    /// [`DEGENERATE_RUN`] degenerate pivots); `None` when no multiplier is below `-tolerance`.
    fn leaving_slot(&self, tolerance: f64, bland: bool) -> Option<usize> {
        let n = self.n;
        let mut leaving: Option<(f64, usize)> = None;
        for s in 0..n {
            if !self.leaves(self.slots[s]) || self.y[s] >= -tolerance {
                continue;
            }
            let length = (0..n)
                .map(|j| self.inverse[j * n + s].powi(2))
                .sum::<f64>()
                .sqrt();
            let score = if bland {
                -(s as f64)
            } else {
                -self.y[s] / length
            };
            if leaving.is_none_or(|(b, _)| score > b) {
                leaving = Some((score, s));
            }
        }
        leaving.map(|(_, q)| q)
    }

    /// Every constraint outside the basis that the edge `direction` runs into, as
    /// `(slack, rate, slot)`: the rows whose activity rises along it (an equality's either
    /// way) and the box faces of the variables not on the box.
    fn blocking(&self, direction: &[f64]) -> Vec<(f64, f64, Slot)> {
        let mut blocking: Vec<(f64, f64, Slot)> = Vec::new();
        for (i, row) in self.rows.iter().enumerate() {
            if self.slot_of_row[i].is_some() {
                continue;
            }
            let rate = row.times(direction);
            let slack = row.rhs - self.activity[i];
            if rate > 0.0 {
                blocking.push((
                    slack,
                    rate,
                    Slot {
                        constraint: Constraint::Row(i),
                        sign: 1.0,
                    },
                ));
            } else if row.equal && rate < 0.0 {
                blocking.push((
                    -slack,
                    -rate,
                    Slot {
                        constraint: Constraint::Row(i),
                        sign: -1.0,
                    },
                ));
            }
        }
        for (j, &rate) in direction.iter().enumerate() {
            if self.boxed[j] || rate == 0.0 {
                continue;
            }
            let sign = rate.signum();
            blocking.push((
                self.half_width - sign * self.x[j],
                rate.abs(),
                Slot {
                    constraint: Constraint::Box(j),
                    sign,
                },
            ));
        }
        blocking
    }

    /// The blocking constraint that enters, with its slack: the first in the way by Harris'
    /// two-pass test (the largest rate among those within the tolerance of the least step),
    /// or, `bland`, the lowest index among the least steps.
    fn entering_slot(&self, blocking: &[(f64, f64, Slot)], bland: bool) -> Option<(f64, Slot)> {
        let room = |slack: f64, slot: &Slot| {
            let rhs = match slot.constraint {
                Constraint::Row(i) => self.rows[i].rhs.abs(),
                Constraint::Box(_) => self.half_width,
            };
            slack.max(0.0) + PRIMAL_TOLERANCE * (1.0 + rhs)
        };
        if bland {
            let step = blocking
                .iter()
                .map(|(slack, rate, _)| slack.max(0.0) / rate)
                .fold(f64::INFINITY, f64::min);
            blocking
                .iter()
                .filter(|(slack, rate, _)| slack.max(0.0) / rate <= step * (1.0 + 1e-12))
                .min_by_key(|(_, _, slot)| match slot.constraint {
                    Constraint::Row(i) => i,
                    Constraint::Box(j) => self.rows.len() + j,
                })
                .map(|b| (b.0, b.2))
        } else {
            let bound = blocking
                .iter()
                .map(|(slack, rate, slot)| room(*slack, slot) / rate)
                .fold(f64::INFINITY, f64::min);
            blocking
                .iter()
                .filter(|(slack, rate, _)| slack.max(0.0) / rate <= bound)
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|b| (b.0, b.2))
        }
    }

    pub(super) fn dual_feasible(&self) -> bool {
        let tolerance = DUAL_TOLERANCE * self.cost_scale();
        (0..self.n).all(|s| !self.leaves(self.slots[s]) || self.y[s] >= -tolerance)
    }

    /// Shifts the multipliers of the basis up by a random amount (the same as a shift of the
    /// costs, `c - B' e`, which `working_cost` records).
    pub(super) fn perturb(&mut self) {
        let amount = PERTURBATION * self.cost_scale();
        let mut working = self.cost.clone();
        for s in 0..self.n {
            if !self.leaves(self.slots[s]) {
                continue;
            }
            let shift = amount * (0.5 + self.next_random());
            self.y[s] = self.y[s].max(0.0) + shift;
        }
        // c' = -B' y for the raised y.
        for w in working.iter_mut() {
            *w = 0.0;
        }
        for s in 0..self.n {
            let (normal, _) = self.normal(self.slots[s]);
            for (j, a) in normal {
                working[j] -= self.y[s] * a;
            }
        }
        self.working_cost = working;
    }

    pub(super) fn restore_costs(&mut self) {
        self.working_cost.copy_from_slice(&self.cost);
        self.recompute_multipliers();
    }
}

//! The starts of the simplex (module docs of [`super`], "Starts"): the cold start's
//! dual-feasible diagonal basis on the variables' own bound rows or the artificial box, and
//! the crossover from an interior-point optimum ([`Simplex::start_from`]).

use super::{BOX, CROSSOVER_SLACK, Constraint, Simplex, Slot};

impl Simplex {
    /// A dual-feasible diagonal basis: each variable on one of its own bound rows (the budgets
    /// of C_defl bound every downwash), the side its cost pulls it to (either side, the nearer
    /// to zero, where it carries no cost), or on the artificial box where it has no such row.
    pub(super) fn cold_start(&mut self) {
        let n = self.n;
        self.half_width = BOX * self.scale.max(1.0);
        for slot in &mut self.slot_of_row {
            *slot = None;
        }
        // The tightest bound row on each side of each variable: (row, bound).
        let mut upper: Vec<Option<(usize, f64)>> = vec![None; n];
        let mut lower: Vec<Option<(usize, f64)>> = vec![None; n];
        let mut fixed: Vec<Option<usize>> = vec![None; n];
        for (i, row) in self.rows.iter().enumerate() {
            let [(j, a)] = row.coefficients[..] else {
                continue;
            };
            if a == 0.0 {
                continue;
            }
            let bound = row.rhs / a;
            if row.equal {
                fixed[j] = Some(i);
            } else if a > 0.0 {
                if upper[j].is_none_or(|(_, b)| bound < b) {
                    upper[j] = Some((i, bound));
                }
            } else if lower[j].is_none_or(|(_, b)| bound > b) {
                lower[j] = Some((i, bound));
            }
        }
        self.boxed = vec![false; n];
        self.slots = (0..n)
            .map(|j| {
                let cost = self.cost[j];
                let row = |side: Option<(usize, f64)>| {
                    side.map(|(i, _)| Slot {
                        constraint: Constraint::Row(i),
                        sign: 1.0,
                    })
                };
                let chosen = if let Some(i) = fixed[j] {
                    Some(Slot {
                        constraint: Constraint::Row(i),
                        sign: 1.0,
                    })
                } else if cost < 0.0 {
                    row(upper[j])
                } else if cost > 0.0 {
                    row(lower[j])
                } else {
                    match (upper[j], lower[j]) {
                        (Some(u), Some(l)) => row(Some(if u.1.abs() <= l.1.abs() { u } else { l })),
                        (u, l) => row(u.or(l)),
                    }
                };
                chosen.unwrap_or(Slot {
                    constraint: Constraint::Box(j),
                    sign: if cost < 0.0 { 1.0 } else { -1.0 },
                })
            })
            .collect();
        self.index_slots();
        self.has_basis = true;
        let refactored = self.refactor();
        self.reset_weights();
        if !refactored {
            // Cannot happen for a diagonal of non-zero entries; the box is the fallback.
            self.slots = (0..n)
                .map(|j| Slot {
                    constraint: Constraint::Box(j),
                    sign: if self.cost[j] < 0.0 { 1.0 } else { -1.0 },
                })
                .collect();
            self.slot_of_row.iter_mut().for_each(|s| *s = None);
            self.boxed = vec![true; n];
            for j in 0..n {
                self.inverse[j * n + j] = self.slots[j].sign;
            }
            self.recompute_point();
            self.recompute_multipliers();
            self.reset_weights();
        }
    }

    /// Exact weights for a diagonal basis (a cold start): `B^-T a_r` is `a_r` divided by
    /// the diagonal.
    fn reset_weights(&mut self) {
        let n = self.n;
        for (weight, row) in self.weights.iter_mut().zip(&self.rows) {
            *weight = 1.0
                + row
                    .coefficients
                    .iter()
                    .map(|&(j, a)| (a * self.inverse[j * n + j]).powi(2))
                    .sum::<f64>();
        }
    }

    /// A basis from an interior-point optimum `x` with multipliers `duals` (a crossover): the
    /// rows with the largest multipliers, then the rows nearest to binding, as many linearly
    /// independent ones as there are variables (Gram-Schmidt on the scaled rows). The basis
    /// need be neither primal nor dual feasible: [`Self::solve`] goes on from it.
    pub fn start_from(&mut self, x: &[f64], duals: &[f64]) {
        let n = self.n;
        let m = self.rows.len();
        let mut order: Vec<(f64, f64, usize)> = (0..m)
            .map(|i| {
                let row = &self.rows[i];
                let multiplier = duals.get(i).map_or(0.0, |y| y.abs() * row.scale);
                let slack = (row.rhs - row.times(x)).abs() / (1.0 + row.rhs.abs());
                (multiplier, slack, i)
            })
            .collect();
        // Multipliers first (largest first), then slack (least first).
        order.sort_by(|a, b| {
            let key = |t: &(f64, f64, usize)| if t.0 > 1e-9 { -t.0 } else { t.1 };
            let group = |t: &(f64, f64, usize)| u8::from(t.0 <= 1e-9);
            group(a).cmp(&group(b)).then(key(a).total_cmp(&key(b)))
        });
        let mut basis: Vec<Vec<f64>> = Vec::with_capacity(n);
        let mut chosen: Vec<usize> = Vec::with_capacity(n);
        for &(multiplier, slack, i) in &order {
            // Rows far from binding would put the vertex far from `x`: box faces do better.
            if chosen.len() == n || (multiplier <= 1e-9 && slack > CROSSOVER_SLACK) {
                break;
            }
            let mut r = vec![0.0; n];
            for &(j, a) in &self.rows[i].coefficients {
                r[j] += a;
            }
            let before = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            for _ in 0..2 {
                for q in &basis {
                    let p: f64 = q.iter().zip(&r).map(|(a, b)| a * b).sum();
                    r.iter_mut().zip(q).for_each(|(v, a)| *v -= p * a);
                }
            }
            let after = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            if after > 1e-7 * before {
                r.iter_mut().for_each(|v| *v /= after);
                basis.push(r);
                chosen.push(i);
            }
        }
        self.half_width = BOX * self.scale.max(1.0);
        self.slot_of_row.iter_mut().for_each(|s| *s = None);
        self.boxed = vec![false; n];
        self.slots = chosen
            .iter()
            .map(|&i| Slot {
                constraint: Constraint::Row(i),
                sign: 1.0,
            })
            .collect();
        // Coordinates the rows leave free take box faces (towards the point's side).
        for j in 0..n {
            if self.slots.len() == n {
                break;
            }
            let mut r = vec![0.0; n];
            r[j] = 1.0;
            for q in &basis {
                let p = q[j];
                r.iter_mut().zip(q).for_each(|(v, a)| *v -= p * a);
            }
            let after = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            if after > 1e-7 {
                r.iter_mut().for_each(|v| *v /= after);
                basis.push(r);
                self.slots.push(Slot {
                    constraint: Constraint::Box(j),
                    sign: if x[j] < 0.0 { -1.0 } else { 1.0 },
                });
            }
        }
        self.index_slots();
        self.has_basis = self.slots.len() == n && self.refactor();
        if self.has_basis {
            for i in (0..m).filter(|&i| self.slot_of_row[i].is_none()) {
                let d = self.transformed(&self.rows[i].coefficients);
                self.weights[i] = 1.0 + d.iter().map(|v| v * v).sum::<f64>();
            }
        }
    }

    /// `slot_of_row` and `boxed` from `slots`, the working costs reset and `B^-1` cleared for
    /// the refactorisation of a new basis.
    fn index_slots(&mut self) {
        for (s, slot) in self.slots.iter().enumerate() {
            match slot.constraint {
                Constraint::Row(i) => self.slot_of_row[i] = Some(s),
                Constraint::Box(j) => self.boxed[j] = true,
            }
        }
        self.working_cost.copy_from_slice(&self.cost);
        self.inverse = vec![0.0; self.n * self.n];
    }
}

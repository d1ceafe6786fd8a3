//! The basis of the simplex: the active rows' normals and bounds, `B^-1` refactored by faer's
//! LU and updated by the rank-one replacement of one slot per pivot (`replace`), and the
//! point, activities and multipliers it gives.

use super::{Constraint, DRIFT, REFACTOR, SINGULAR, Simplex, Slot};

impl Simplex {
    /// `sign a` of a constraint, as `(index, coefficient)` pairs, and its bound `sign b`.
    pub(super) fn normal(&self, slot: Slot) -> (Vec<(usize, f64)>, f64) {
        match slot.constraint {
            Constraint::Row(i) => {
                let row = &self.rows[i];
                (
                    row.coefficients
                        .iter()
                        .map(|&(j, a)| (j, slot.sign * a))
                        .collect(),
                    slot.sign * row.rhs,
                )
            }
            Constraint::Box(j) => (vec![(j, slot.sign)], self.half_width),
        }
    }

    pub(super) fn bound(&self, slot: Slot) -> f64 {
        match slot.constraint {
            Constraint::Row(i) => slot.sign * self.rows[i].rhs,
            Constraint::Box(_) => self.half_width,
        }
    }

    /// `x = B^-1 h` and every row's activity.
    pub(super) fn recompute_point(&mut self) {
        let n = self.n;
        let h: Vec<f64> = self.slots.iter().map(|&s| self.bound(s)).collect();
        for j in 0..n {
            let row = &self.inverse[j * n..(j + 1) * n];
            self.x[j] = row.iter().zip(&h).map(|(a, b)| a * b).sum();
        }
        self.recompute_activity();
    }

    fn recompute_activity(&mut self) {
        for (activity, row) in self.activity.iter_mut().zip(&self.rows) {
            *activity = row.times(&self.x);
        }
    }

    /// `y = -B^-T c` for the working costs.
    pub(super) fn recompute_multipliers(&mut self) {
        let n = self.n;
        self.y.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..n {
            let c = self.working_cost[j];
            if c != 0.0 {
                let row = &self.inverse[j * n..(j + 1) * n];
                for (y, b) in self.y.iter_mut().zip(row) {
                    *y -= c * b;
                }
            }
        }
    }

    /// `B^-1` from an LU of `B` (on this thread: the solves run inside the studies' parallel
    /// loops); `false` if `B` is singular (a pivot below [`SINGULAR`] of the largest).
    pub(super) fn refactor(&mut self) -> bool {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::lu::partial_pivoting::{factor, solve};
        use faer::{MatMut, Par};
        let n = self.n;
        // B column-major: B[(s, j)] at j * n + s.
        let mut b = vec![0.0; n * n];
        for (s, &slot) in self.slots.iter().enumerate() {
            for (j, a) in self.normal(slot).0 {
                b[j * n + s] += a;
            }
        }
        let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
        let params = Default::default();
        let mut scratch = MemBuffer::new(factor::lu_in_place_scratch::<usize, f64>(
            n,
            n,
            Par::Seq,
            params,
        ));
        factor::lu_in_place(
            MatMut::from_column_major_slice_mut(&mut b, n, n),
            &mut perm,
            &mut perm_inv,
            Par::Seq,
            MemStack::new(&mut scratch),
            params,
        );
        let largest = (0..n).fold(0.0_f64, |m, i| m.max(b[i * n + i].abs()));
        if (0..n).any(|i| {
            let pivot = b[i * n + i].abs();
            !pivot.is_finite() || pivot <= SINGULAR * largest
        }) {
            return false;
        }
        // B^-T's columns, column-major, are B^-1's rows: the row-major layout of `inverse`.
        self.inverse.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..n {
            self.inverse[j * n + j] = 1.0;
        }
        let mut scratch = MemBuffer::new(solve::solve_transpose_in_place_scratch::<usize, f64>(
            n,
            n,
            Par::Seq,
        ));
        let lu = faer::MatRef::from_column_major_slice(&b, n, n);
        solve::solve_transpose_in_place(
            lu,
            lu,
            faer::perm::PermRef::new_checked(&perm, &perm_inv, n),
            MatMut::from_column_major_slice_mut(&mut self.inverse, n, n),
            Par::Seq,
            MemStack::new(&mut scratch),
        );
        if self.inverse.iter().any(|v| !v.is_finite()) {
            return false;
        }
        self.since_refactor = 0;
        self.recompute_point();
        self.recompute_multipliers();
        true
    }

    /// `x` and `y` recomputed from `B^-1`, which is refactored when it is due or when the
    /// basis rows' residual `|B x - h|` shows drift; `false` if `B` is singular.
    pub(super) fn settle(&mut self) -> bool {
        if self.since_refactor >= REFACTOR {
            return self.refactor();
        }
        self.recompute_point();
        self.recompute_multipliers();
        let drift = self.slots.iter().fold(0.0_f64, |m, &slot| {
            let (normal, h) = self.normal(slot);
            let gx: f64 = normal.iter().map(|&(j, a)| a * self.x[j]).sum();
            m.max((gx - h).abs() / (1.0 + h.abs()))
        });
        drift <= DRIFT || self.refactor()
    }

    /// `d = B^-T g` for a constraint's normal `g`.
    pub(super) fn transformed(&self, normal: &[(usize, f64)]) -> Vec<f64> {
        let n = self.n;
        let mut d = vec![0.0; n];
        for &(j, a) in normal {
            let row = &self.inverse[j * n..(j + 1) * n];
            for (d, b) in d.iter_mut().zip(row) {
                *d += a * b;
            }
        }
        d
    }

    /// Slot `q` takes `entering`: `B^-1`, `x`, `y` and the activities follow (one formula for
    /// both phases: with `u = B^-1 e_q`, `B^-1 <- B^-1 - u (d - e_q)' / d_q`,
    /// `x <- x + u (h - g'x) / d_q`, `y <- y - y_q (d - e_q) / d_q`).
    pub(super) fn replace(&mut self, q: usize, entering: Slot, d: &[f64]) {
        let n = self.n;
        let (normal, h) = self.normal(entering);
        let dq = d[q];
        let u: Vec<f64> = (0..n).map(|j| self.inverse[j * n + q]).collect();
        let gx: f64 = normal.iter().map(|&(j, a)| a * self.x[j]).sum();
        let step = (h - gx) / dq;
        for (x, u) in self.x.iter_mut().zip(&u) {
            *x += u * step;
        }
        // The weights' recurrence needs `a_r'u = (B^-T a_r)_q` and `a_r' B^-1 d` of every row.
        let mut v = vec![0.0; n];
        for (j, v) in v.iter_mut().enumerate() {
            let row = &self.inverse[j * n..(j + 1) * n];
            *v = row.iter().zip(d).map(|(a, b)| a * b).sum();
        }
        let d_norm: f64 = d.iter().map(|v| v * v).sum();
        let z_norm = d_norm - 2.0 * dq + 1.0;
        for (i, row) in self.rows.iter().enumerate() {
            if self.slot_of_row[i].is_some() {
                continue;
            }
            let (alpha, beta) = row
                .coefficients
                .iter()
                .fold((0.0, 0.0), |(a, b), &(j, c)| (a + c * u[j], b + c * v[j]));
            let ratio = alpha / dq;
            let weight = self.weights[i] - 2.0 * ratio * (beta - alpha) + ratio * ratio * z_norm;
            self.weights[i] = weight.max(1.0 + ratio * ratio);
        }
        if let Constraint::Row(i) = self.slots[q].constraint {
            // e_q - (d - e_q) / d_q, the leaving row's new B^-T a.
            self.weights[i] = 1.0 + (1.0 - 2.0 * (dq - 1.0) / dq + z_norm / (dq * dq)).max(0.0);
        }
        let yq = self.y[q];
        for (y, ds) in self.y.iter_mut().zip(d) {
            *y -= yq * ds / dq;
        }
        self.y[q] = yq / dq;
        for (j, uj) in u.iter().enumerate() {
            let f = uj / dq;
            if f != 0.0 {
                let row = &mut self.inverse[j * n..(j + 1) * n];
                for (b, ds) in row.iter_mut().zip(d) {
                    *b -= f * ds;
                }
                row[q] = f;
            }
        }
        match self.slots[q].constraint {
            Constraint::Row(i) => self.slot_of_row[i] = None,
            Constraint::Box(j) => self.boxed[j] = false,
        }
        match entering.constraint {
            Constraint::Row(i) => self.slot_of_row[i] = Some(q),
            Constraint::Box(j) => self.boxed[j] = true,
        }
        self.slots[q] = entering;
        self.recompute_activity();
        self.since_refactor += 1;
    }
}

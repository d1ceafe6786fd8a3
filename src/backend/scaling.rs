//! Diagonal preconditioning of a screening problem, shared by every backend so that they iterate
//! on the same scaled problem: ten passes of Ruiz equilibration (each row and column divided by
//! the square root of its largest magnitude; Ruiz, 2001, as PDLP does), then the PDHG step
//! `0.9 / ||K~||_2` from a power iteration on `K~' K~`.
//!
//! With `K~ = R K C`, the iterates are `x~ = C^-1 x` and the dual rows are scaled by `R`: the box
//! becomes `C^-1 [lower, upper]`, the offsets `R d`, the intervals `R [lo, hi]`.

use super::screen::ScreenProblem;

/// The preconditioned problem.
pub struct Scaled {
    pub rows: usize,
    pub columns: usize,
    /// Row-major `K~ = R K C`.
    pub by_row: Vec<f32>,
    pub row_scale: Vec<f32>,
    pub column_scale: Vec<f32>,
    pub lower: Vec<f32>,
    pub upper: Vec<f32>,
    pub offset: Vec<f32>,
    pub step: f32,
}

pub fn precondition(problem: &ScreenProblem) -> Scaled {
    let (rows, columns) = (problem.n_rows(), problem.n_variables());
    let mut row_scale = vec![1.0_f32; rows];
    let mut column_scale = vec![1.0_f32; columns];
    let entry = |r: usize, c: usize, rs: &[f32], cs: &[f32]| problem.k.get(r, c) * rs[r] * cs[c];
    for _ in 0..10 {
        let mut row_max = vec![0.0_f32; rows];
        let mut column_max = vec![0.0_f32; columns];
        for (c, column) in column_max.iter_mut().enumerate() {
            for (r, row) in row_max.iter_mut().enumerate() {
                let v = entry(r, c, &row_scale, &column_scale).abs();
                *row = row.max(v);
                *column = column.max(v);
            }
        }
        for (s, m) in row_scale.iter_mut().zip(&row_max) {
            if *m > 0.0 {
                *s /= m.sqrt();
            }
        }
        for (s, m) in column_scale.iter_mut().zip(&column_max) {
            if *m > 0.0 {
                *s /= m.sqrt();
            }
        }
    }
    let mut by_row = vec![0.0_f32; rows * columns];
    for r in 0..rows {
        for c in 0..columns {
            by_row[r * columns + c] = entry(r, c, &row_scale, &column_scale);
        }
    }
    let mut scaled = Scaled {
        rows,
        columns,
        lower: (0..columns)
            .map(|c| problem.lower[c] / column_scale[c])
            .collect(),
        upper: (0..columns)
            .map(|c| problem.upper[c] / column_scale[c])
            .collect(),
        offset: (0..rows)
            .map(|r| problem.offset[r] * row_scale[r])
            .collect(),
        by_row,
        row_scale,
        column_scale,
        step: 0.0,
    };
    scaled.step = 0.9 / scaled.norm();
    scaled
}

impl Scaled {
    fn times(&self, x: &[f32], out: &mut [f32]) {
        for (r, o) in out.iter_mut().enumerate() {
            let row = &self.by_row[r * self.columns..(r + 1) * self.columns];
            *o = row.iter().zip(x).map(|(a, b)| a * b).sum();
        }
    }

    fn times_transpose(&self, y: &[f32], out: &mut [f32]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        for (r, yr) in y.iter().enumerate() {
            let row = &self.by_row[r * self.columns..(r + 1) * self.columns];
            for (o, a) in out.iter_mut().zip(row) {
                *o += a * yr;
            }
        }
    }

    /// `||K~||_2` by power iteration on `K~' K~`.
    fn norm(&self) -> f32 {
        let mut x = vec![1.0_f32; self.columns];
        let mut kx = vec![0.0_f32; self.rows];
        let mut value = 1.0_f32;
        for _ in 0..40 {
            self.times(&x, &mut kx);
            self.times_transpose(&kx, &mut x);
            let norm = x.iter().map(|v| v * v).sum::<f32>().sqrt();
            if norm == 0.0 {
                return 1.0;
            }
            value = norm.sqrt();
            x.iter_mut().for_each(|v| *v /= norm);
        }
        value.max(1e-12)
    }

    pub fn unscale(&self, x: &[f32]) -> Vec<f32> {
        x.iter()
            .zip(&self.column_scale)
            .map(|(v, s)| v * s)
            .collect()
    }
}

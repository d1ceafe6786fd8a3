//! Knot vectors and the Cox-de Boor recursion (paper Eq. 9; Piegl & Tiller, The NURBS Book,
//! algorithms A2.1 and A2.2).

/// A non-decreasing knot vector with its degree.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotVector {
    pub degree: usize,
    pub knots: Vec<f64>,
}

impl KnotVector {
    /// The clamped uniform knot vector on [0, 1] for `n_ctrl` control points: `degree + 1`
    /// zeros, `i / (n_ctrl - degree)` inside, `degree + 1` ones.
    pub fn clamped_uniform(degree: usize, n_ctrl: usize) -> Self {
        assert!(n_ctrl > degree, "need more control points than the degree");
        let div = n_ctrl - degree;
        let mut knots = vec![0.0; degree];
        knots.extend((0..=div).map(|i| i as f64 / div as f64));
        knots.extend(std::iter::repeat_n(1.0, degree));
        Self { degree, knots }
    }

    /// Number of basis functions (control points).
    pub fn n_basis(&self) -> usize {
        self.knots.len() - self.degree - 1
    }

    /// The knot span index `s` with `knots[s] <= u < knots[s + 1]`; the last parameter value of
    /// the vector belongs to the last non-empty span.
    pub fn span(&self, u: f64) -> usize {
        let n = self.n_basis();
        let p = self.degree;
        if u >= self.knots[n] {
            return n - 1;
        }
        if u <= self.knots[p] {
            return p;
        }
        // Binary search on [p, n).
        let (mut low, mut high) = (p, n);
        while high - low > 1 {
            let mid = (low + high) / 2;
            if u < self.knots[mid] {
                high = mid
            } else {
                low = mid
            }
        }
        low
    }

    /// The `degree + 1` non-zero basis functions at `u`, written to `out`; returns the index of
    /// the first one (`span - degree`).
    pub fn basis(&self, u: f64, out: &mut [f64]) -> usize {
        let p = self.degree;
        let span = self.span(u);
        let (mut left, mut right) = ([0.0; 8], [0.0; 8]);
        out[0] = 1.0;
        for j in 1..=p {
            left[j] = u - self.knots[span + 1 - j];
            right[j] = self.knots[span + j] - u;
            let mut saved = 0.0;
            for r in 0..j {
                let denominator = right[r + 1] + left[j - r];
                let temp = if denominator == 0.0 {
                    0.0
                } else {
                    out[r] / denominator
                };
                out[r] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            out[j] = saved;
        }
        span - p
    }

    /// All basis functions at `u` (dense; for tests and reports).
    pub fn all_basis(&self, u: f64) -> Vec<f64> {
        let mut local = vec![0.0; self.degree + 1];
        let first = self.basis(u, &mut local);
        let mut all = vec![0.0; self.n_basis()];
        all[first..first + local.len()].copy_from_slice(&local);
        all
    }
}

/// The highest degree the fixed-size scratch of [`KnotVector::basis`] supports.
pub const MAX_DEGREE: usize = 7;

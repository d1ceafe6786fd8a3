//! The 1-norm condition number of a factored matrix, estimated without forming its inverse, so
//! that a near-singular influence matrix (coincident or nearly coincident panels) is refused
//! with its condition instead of being solved blindly.
//!
//! `||A^-1||_1` comes from Hager's method as refined by Higham (N. J. Higham, "FORTRAN codes
//! for estimating the one-norm of a real or complex matrix", ACM TOMS 14, 1988, Algorithm 4.1,
//! the method of LAPACK's `xLACON`): a few solves with `A` and `A'` climb towards the column
//! of `A^-1` with the largest 1-norm, and one extra solve with an alternating vector guards
//! against the rare matrices where the climb stalls. The estimate never exceeds the true norm,
//! and is exact for diagonal and for most small matrices. Each step costs one solve (`O(n^2)`),
//! against the `O(n^3)` of the factorisation it checks.

/// At most this many climbing steps (Higham uses 5).
const MAX_STEPS: usize = 5;

/// A lower bound on `||A^-1||_1`, close to it in practice. `solve` overwrites its argument
/// with `A^-1 x`, `solve_transpose` with `A'^-1 x`.
pub fn inverse_one_norm(
    n: usize,
    mut solve: impl FnMut(&mut [f64]),
    mut solve_transpose: impl FnMut(&mut [f64]),
) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let one_norm = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>();
    let mut x = vec![1.0 / n as f64; n];
    solve(&mut x);
    let mut estimate = one_norm(&x);
    let mut previous_column = usize::MAX;
    for _ in 0..MAX_STEPS {
        let mut z: Vec<f64> = x
            .iter()
            .map(|v| if *v >= 0.0 { 1.0 } else { -1.0 })
            .collect();
        solve_transpose(&mut z);
        let column = (0..n)
            .max_by(|&a, &b| z[a].abs().total_cmp(&z[b].abs()))
            .unwrap_or(0);
        if column == previous_column {
            break;
        }
        previous_column = column;
        x = vec![0.0; n];
        x[column] = 1.0;
        solve(&mut x);
        let next = one_norm(&x);
        if next <= estimate {
            break;
        }
        estimate = next;
    }
    let mut alternating: Vec<f64> = (0..n)
        .map(|i| {
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            sign * (1.0 + i as f64 / (n.max(2) - 1) as f64)
        })
        .collect();
    solve(&mut alternating);
    let guard = 2.0 * one_norm(&alternating) / (3.0 * n as f64);
    estimate.max(guard)
}

/// `||A||_1`, the largest column sum of `|A|`, of a column-major `n x n` matrix.
pub fn one_norm(n: usize, column_major: &[f64]) -> f64 {
    column_major
        .chunks_exact(n.max(1))
        .map(|column| column.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `A^-1 x` and `A'^-1 x` of a 2 x 2 matrix by its closed-form inverse.
    fn two_by_two(a: [[f64; 2]; 2]) -> (impl FnMut(&mut [f64]), impl FnMut(&mut [f64])) {
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let inv = [
            [a[1][1] / det, -a[0][1] / det],
            [-a[1][0] / det, a[0][0] / det],
        ];
        let apply = move |m: [[f64; 2]; 2], x: &mut [f64]| {
            let (x0, x1) = (x[0], x[1]);
            x[0] = m[0][0] * x0 + m[0][1] * x1;
            x[1] = m[1][0] * x0 + m[1][1] * x1;
        };
        let transpose = [[inv[0][0], inv[1][0]], [inv[0][1], inv[1][1]]];
        (
            move |x: &mut [f64]| apply(inv, x),
            move |x: &mut [f64]| apply(transpose, x),
        )
    }

    #[test]
    fn exact_for_a_diagonal_matrix() {
        let d = [2.0, 1e-3, 5.0, 0.25];
        let solve = |x: &mut [f64]| x.iter_mut().zip(&d).for_each(|(v, d)| *v /= d);
        let estimate = inverse_one_norm(4, solve, solve);
        assert!((estimate - 1e3).abs() < 1e-9, "{estimate}");
    }

    #[test]
    fn exact_for_a_two_by_two_matrix() {
        // A = [[1, 2], [3, 4]]: A^-1 = [[-2, 1], [1.5, -0.5]], column sums 3.5 and 1.5.
        let (solve, solve_transpose) = two_by_two([[1.0, 2.0], [3.0, 4.0]]);
        let estimate = inverse_one_norm(2, solve, solve_transpose);
        assert!((estimate - 3.5).abs() < 1e-12, "{estimate}");
        // Column-major [[1, 2], [3, 4]]: column sums 4 and 6.
        assert_eq!(one_norm(2, &[1.0, 3.0, 2.0, 4.0]), 6.0);
    }

    #[test]
    fn grows_as_a_matrix_nears_singularity() {
        // A = [[1, 1], [1, 1 + e]]: ||A^-1||_1 = (2 + e) / e, by the closed-form inverse.
        for e in [1e-2, 1e-6, 1e-10] {
            let (solve, solve_transpose) = two_by_two([[1.0, 1.0], [1.0, 1.0 + e]]);
            let estimate = inverse_one_norm(2, solve, solve_transpose);
            let exact = (2.0 + e) / e;
            assert!((estimate / exact - 1.0).abs() < 1e-5, "{e}: {estimate}");
        }
    }
}

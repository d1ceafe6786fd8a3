//! The products of the screening kernels, `K' y` by columns ([`transpose`]) and `K x` by rows
//! ([`forward`]), over lanes held as `R` registers ([`Wide`]) with `B` lanes of accumulators
//! in flight (module docs of [`super`], "Layout"), and the steps a caller runs per column or
//! row ([`ColumnStep`], [`RowStep`]).

use super::Lane;
use pulp::Simd;

/// A lane as `R` registers.
pub type Wide<S, const R: usize> = [<S as Simd>::f32s; R];

/// The lanes of `lanes` as registers.
#[inline(always)]
pub fn wide<S: Simd, const R: usize>(_: S, lanes: &[Lane]) -> &[Wide<S, R>] {
    let (registers, rest) = S::as_simd_f32s(lanes.as_flattened());
    debug_assert!(rest.is_empty());
    let (wide, rest) = registers.as_chunks::<R>();
    debug_assert!(rest.is_empty());
    wide
}

#[inline(always)]
pub fn wide_mut<S: Simd, const R: usize>(_: S, lanes: &mut [Lane]) -> &mut [Wide<S, R>] {
    let (registers, _) = S::as_mut_simd_f32s(lanes.as_flattened_mut());
    registers.as_chunks_mut::<R>().0
}

/// One lane as registers.
#[inline(always)]
pub fn lane<S: Simd, const R: usize>(simd: S, lane: &Lane) -> Wide<S, R> {
    wide::<S, R>(simd, std::slice::from_ref(lane))[0]
}

/// An entry of `K` as registers: one value for every lane (weightings share `K`) or one per
/// lane (a pool of problems).
pub trait Entry<S: Simd, const R: usize>: Copy {
    fn registers(self, simd: S) -> Wide<S, R>;
}

impl<S: Simd, const R: usize> Entry<S, R> for f32 {
    #[inline(always)]
    fn registers(self, simd: S) -> Wide<S, R> {
        [simd.splat_f32s(self); R]
    }
}

/// A per-lane entry, already as registers.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct PerLane<S: Simd, const R: usize>(pub Wide<S, R>);

impl<S: Simd, const R: usize> Entry<S, R> for PerLane<S, R> {
    #[inline(always)]
    fn registers(self, _: S) -> Wide<S, R> {
        self.0
    }
}

/// `K`'s entries as [`Entry`]s, row-major.
#[inline(always)]
pub fn per_lane<S: Simd, const R: usize>(simd: S, k: &[Lane]) -> &[PerLane<S, R>] {
    let wide = wide::<S, R>(simd, k);
    // SAFETY: `PerLane` is `#[repr(transparent)]` over `Wide`, so the slices have the same
    // layout and length.
    unsafe { std::slice::from_raw_parts(wide.as_ptr().cast::<PerLane<S, R>>(), wide.len()) }
}

/// What becomes of each column of `K' y` as soon as it is summed (fused into the product, so
/// that `K' y` is never stored).
pub trait ColumnStep<S: Simd, const R: usize> {
    fn column(&mut self, simd: S, c: usize, kty: Wide<S, R>);
}

/// What becomes of each row of `K x` as soon as it is summed.
pub trait RowStep<S: Simd, const R: usize> {
    fn row(&mut self, simd: S, r: usize, kx: Wide<S, R>);
}

/// Stores each row or column.
pub struct Store<'a, S: Simd, const R: usize>(pub &'a mut [Wide<S, R>]);

impl<S: Simd, const R: usize> ColumnStep<S, R> for Store<'_, S, R> {
    #[inline(always)]
    fn column(&mut self, _: S, c: usize, kty: Wide<S, R>) {
        self.0[c] = kty;
    }
}

impl<S: Simd, const R: usize> RowStep<S, R> for Store<'_, S, R> {
    #[inline(always)]
    fn row(&mut self, _: S, r: usize, kx: Wide<S, R>) {
        self.0[r] = kx;
    }
}

/// `K' y`, `(K' y)[c] = sum over r of K[r, c] y[r]` with `K` row-major (`columns` wide), each
/// column handed to `step`. Blocks of `B` columns keep `R B` FMA chains in flight; the last
/// `columns % B` columns (screening matrices are often only 5-10 columns wide) go as one block
/// of up to 3, their rows summed in interleaved partial sums for as many chains, or, past
/// 3 (only where `B` is 8), one at a time.
#[inline(always)]
pub fn transpose<S, const R: usize, const B: usize, E, C>(
    simd: S,
    k: &[E],
    columns: usize,
    y: &[Wide<S, R>],
    step: &mut C,
) where
    S: Simd,
    E: Entry<S, R>,
    C: ColumnStep<S, R>,
{
    let mut c = 0;
    while c + B <= columns {
        transpose_block::<S, R, B, 1, E, C>(simd, k, columns, y, c, step);
        c += B;
    }
    // The last columns as one block, so that `y` is read once more, not once per column.
    match columns - c {
        0 => {}
        1 => transpose_block::<S, R, 1, 4, E, C>(simd, k, columns, y, c, step),
        2 => transpose_block::<S, R, 2, 2, E, C>(simd, k, columns, y, c, step),
        3 => transpose_block::<S, R, 3, 1, E, C>(simd, k, columns, y, c, step),
        rest => {
            for j in 0..rest {
                transpose_block::<S, R, 1, 4, E, C>(simd, k, columns, y, c + j, step);
            }
        }
    }
}

/// Columns `c..c + N`, rows summed in `SPLIT` interleaved partial sums.
#[inline(always)]
fn transpose_block<S, const R: usize, const N: usize, const SPLIT: usize, E, C>(
    simd: S,
    k: &[E],
    columns: usize,
    y: &[Wide<S, R>],
    c: usize,
    step: &mut C,
) where
    S: Simd,
    E: Entry<S, R>,
    C: ColumnStep<S, R>,
{
    let zero = simd.splat_f32s(0.0);
    let mut acc = [[[zero; R]; N]; SPLIT];
    let (whole, rest) = y.as_chunks::<SPLIT>();
    for (g, group) in whole.iter().enumerate() {
        for s in 0..SPLIT {
            accumulate_row::<S, R, N, E>(
                simd,
                k,
                columns,
                c,
                g * SPLIT + s,
                &group[s],
                &mut acc[s],
            );
        }
    }
    for (s, yr) in rest.iter().enumerate() {
        let r = whole.len() * SPLIT + s;
        accumulate_row::<S, R, N, E>(simd, k, columns, c, r, yr, &mut acc[0]);
    }
    for j in 0..N {
        let mut total = acc[0][j];
        for partial in &acc[1..] {
            for i in 0..R {
                total[i] = simd.add_f32s(total[i], partial[j][i]);
            }
        }
        step.column(simd, c + j, total);
    }
}

/// `acc[j] += K[r, c + j] y[r]` for the `N` columns of a block.
#[inline(always)]
fn accumulate_row<S: Simd, const R: usize, const N: usize, E: Entry<S, R>>(
    simd: S,
    k: &[E],
    columns: usize,
    c: usize,
    r: usize,
    yr: &Wide<S, R>,
    acc: &mut [Wide<S, R>; N],
) {
    let entries: &[E; N] = k[r * columns + c..r * columns + c + N]
        .try_into()
        .expect("a block of N entries");
    for j in 0..N {
        let a = entries[j].registers(simd);
        for i in 0..R {
            acc[j][i] = simd.mul_add_e_f32s(a[i], yr[i], acc[j][i]);
        }
    }
}

/// Rows `rows` of `K x`, `(K x)[r] = sum over c of K[r, c] x[c]`, each handed to `step`.
#[inline(always)]
pub fn forward<S, const R: usize, const B: usize, E, W>(
    simd: S,
    k: &[E],
    columns: usize,
    x: &[Wide<S, R>],
    rows: std::ops::Range<usize>,
    step: &mut W,
) where
    S: Simd,
    E: Entry<S, R>,
    W: RowStep<S, R>,
{
    let mut r = rows.start;
    while r + B <= rows.end {
        forward_block::<S, R, B, E, W>(simd, k, columns, x, r, step);
        r += B;
    }
    while r < rows.end {
        forward_block::<S, R, 1, E, W>(simd, k, columns, x, r, step);
        r += 1;
    }
}

#[inline(always)]
fn forward_block<S, const R: usize, const N: usize, E, W>(
    simd: S,
    k: &[E],
    columns: usize,
    x: &[Wide<S, R>],
    r: usize,
    step: &mut W,
) where
    S: Simd,
    E: Entry<S, R>,
    W: RowStep<S, R>,
{
    let x = &x[..columns];
    let rows: [&[E]; N] = std::array::from_fn(|i| &k[(r + i) * columns..(r + i + 1) * columns]);
    let mut acc = [[simd.splat_f32s(0.0); R]; N];
    for (c, xc) in x.iter().enumerate() {
        for i in 0..N {
            let a = rows[i][c].registers(simd);
            for l in 0..R {
                acc[i][l] = simd.mul_add_e_f32s(a[l], xc[l], acc[i][l]);
            }
        }
    }
    for (i, kx) in acc.into_iter().enumerate() {
        step.row(simd, r + i, kx);
    }
}

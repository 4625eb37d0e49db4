//! The Gram matrix `M = R A⁻¹ Rᵀ` of a stack of rows `R` (contact rows, actuated unit rows, task rows, `h`,
//! `g`) and its partial Cholesky factorisation, the batched kernels of [`crate::projection`].
//!
//! With `A = L Lᵀ`, `M = R̂ᵀ R̂` for `R̂ = L⁻¹ Rᵀ` (nv × r). `R̂` is stored **row-major** (row `i` holds entry
//! `i` of every right-hand side), so one forward substitution serves all `r` right-hand sides and its inner
//! loop runs over contiguous memory; the same holds for the sum of outer products that forms `M`. At the
//! controller's sizes (nv = 14, r ≈ 17–26) this replaces ~17 separate substitutions and dot products.
//!
//! `k` steps of Cholesky on `M` (contact rows first) leave in the trailing block the Schur complement
//! `M' = M − M_·c G⁻¹ M_c·` with `G = J_c A⁻¹ J_cᵀ`, i.e. `X N_c A⁻¹ Yᵀ` for any two rows `X`, `Y` of `R`
//! (`N_c A⁻¹ = A⁻¹ − A⁻¹ J_cᵀ G⁻¹ J_c A⁻¹`, Eq. 40), and in the first `k` rows `L_Gᵀ` and `Z = L_G⁻¹ M_c·`
//! (`G = L_G L_Gᵀ`).
//!
//! Only the blocks the projection reads are formed (see [`Blocks::cols`]). The actuated unit rows come
//! last, sorted by dof: `L⁻¹ e_d` is zero above row `d`, so row `i` of `R̂` is non-zero only in the first
//! `r_dense + active[i]` columns (`active[i]` = actuated dofs `≤ i`), and both kernels stop there.

use std::ops::Range;

use nalgebra::DMatrix;

/// Column layout of the stack `R = [J_c; J; hᵀ; gᵀ; S]` and which entries of the upper triangle of `M`
/// are needed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Blocks {
    /// Contact rows `k`.
    pub k: usize,
    /// Actuated rows `n_a`.
    pub na: usize,
    /// Task rows `m`.
    pub m: usize,
}

impl Blocks {
    /// First task column.
    pub fn t0(&self) -> usize {
        self.k
    }
    /// Column of `h = b + g`.
    pub fn h(&self) -> usize {
        self.k + self.m
    }
    /// Column of `g`.
    pub fn g(&self) -> usize {
        self.h() + 1
    }
    /// First actuated column; the columns before it are dense.
    pub fn s0(&self) -> usize {
        self.h() + 2
    }
    /// Number of columns `r`.
    pub fn r(&self) -> usize {
        self.s0() + self.na
    }
    /// The columns `b ≥ a` of row `a` of `M` that are needed: a contact row pairs with everything (its
    /// entries feed every Schur update); a task row with `h`, `g` (the drifts) and the actuated rows
    /// (`J W`); an actuated row with the actuated rows (`Φ`); `h` and `g` with nothing.
    pub fn cols(&self, a: usize) -> Range<usize> {
        if a < self.t0() {
            a..self.r()
        } else if a < self.h() {
            self.h()..self.r()
        } else if a < self.s0() {
            0..0
        } else {
            a..self.r()
        }
    }
}

/// Forward substitution `L X = B` for all right-hand sides at once, `B` (nv × r) stored row-major in `x`
/// with row stride `stride`, `L` the lower Cholesky factor (leading `nv × nv`) and `recip` its reciprocal
/// pivots from [`crate::linalg::cholesky_in_place_recip`]. Row
/// `j` of `B` must be zero from column `r_dense + active[j]` on, with `active` non-decreasing (module
/// docs); the solution then is too.
///
/// Right-looking, two pivot rows per pass: once rows `j` and `j + 1` are final, every later row `i` is
/// updated by both in one sweep, `x_i ← (x_i − L_ij x_j) − L_i,j+1 x_j+1` — the same operations in the same
/// order as one row at a time (bitwise the same result), with half the loads and stores of `x_i`.
pub(crate) fn forward_solve_rows(
    l: &DMatrix<f64>,
    recip: &[f64],
    nv: usize,
    x: &mut [f64],
    stride: usize,
    r_dense: usize,
    active: &[usize],
) {
    let ld = l.nrows();
    let ls = l.as_slice();
    let mut j = 0;
    while j + 1 < nv {
        let (r0, r1) = (r_dense + active[j], r_dense + active[j + 1]);
        let (c0, c1) = (
            &ls[j * ld..j * ld + nv],
            &ls[(j + 1) * ld..(j + 1) * ld + nv],
        );
        let (head, tail) = x.split_at_mut((j + 2) * stride);
        let (row0, row1) = head[j * stride..].split_at_mut(stride);
        let (row0, row1) = (&mut row0[..r0], &mut row1[..r1]);
        // Row j is final once scaled; row j + 1 then takes its update from row j and is final too.
        let inv0 = recip[j];
        for v in row0.iter_mut() {
            *v *= inv0;
        }
        let l10 = c0[j + 1];
        if l10 != 0.0 {
            for (v, &y) in row1.iter_mut().zip(row0.iter()) {
                *v -= l10 * y;
            }
        }
        let inv1 = recip[j + 1];
        for v in row1.iter_mut() {
            *v *= inv1;
        }
        let (row0, row1) = (&*row0, &*row1);
        for (n, (&li0, &li1)) in c0[j + 2..].iter().zip(&c1[j + 2..]).enumerate() {
            if li0 != 0.0 || li1 != 0.0 {
                eliminate_two(&mut tail[n * stride..n * stride + r1], row0, row1, li0, li1);
            }
        }
        j += 2;
    }
    if j < nv {
        // The last row of an odd count: only its scaling is left.
        let r = r_dense + active[j];
        let inv = recip[j];
        for v in &mut x[j * stride..j * stride + r] {
            *v *= inv;
        }
    }
}

/// `x ← (x − l0 y0) − l1 y1` on the first `y0.len()` entries (`y0` is zero beyond them) and `x ← x −
/// l1 y1` on the rest of `y1`, skipping a zero factor's term: one row's update by two pivot rows in
/// [`forward_solve_rows`]. A separate function so that `x` and the pivot rows are known not to alias.
#[inline(never)]
fn eliminate_two(x: &mut [f64], y0: &[f64], y1: &[f64], l0: f64, l1: f64) {
    let r0 = y0.len();
    let (both, only1) = x.split_at_mut(r0);
    let (y1_both, y1_only) = y1.split_at(r0);
    if l0 != 0.0 && l1 != 0.0 {
        for i in 0..r0 {
            both[i] = (both[i] - l0 * y0[i]) - l1 * y1_both[i];
        }
    } else if l0 != 0.0 {
        for i in 0..r0 {
            both[i] -= l0 * y0[i];
        }
    } else {
        for i in 0..r0 {
            both[i] -= l1 * y1_both[i];
        }
    }
    if l1 != 0.0 {
        for (v, &y) in only1.iter_mut().zip(y1_only) {
            *v -= l1 * y;
        }
    }
}

/// The needed column range `(start, end)` of every row `a` of `M` ([`Blocks::cols`]), written once per
/// solve into `cols[..r]` so that the kernels below do not re-derive it per entry.
pub(crate) fn column_ranges(blocks: &Blocks, cols: &mut [(usize, usize)]) {
    for (a, c) in cols.iter_mut().enumerate().take(blocks.r()) {
        let range = blocks.cols(a);
        *c = (range.start, range.end);
    }
}

/// The needed upper-triangle entries of `M = R̂ᵀ R̂` (row-major, stride `stride`) from `R̂` (nv × r,
/// row-major, the same stride, row `i` zero from column `s0 + active[i]` on), `cols` from
/// [`column_ranges`]. Two rows of `R̂` per pass (`M_a· ← (M_a· + x_ia x_i·) + x_i+1,a x_i+1,·`: the
/// same sums in the same order as one row at a time).
pub(crate) fn gram_upper(
    x: &[f64],
    nv: usize,
    blocks: &Blocks,
    active: &[usize],
    cols: &[(usize, usize)],
    m: &mut [f64],
    stride: usize,
) {
    let cols = &cols[..blocks.r()];
    for (a, &(s, e)) in cols.iter().enumerate() {
        m[a * stride + s..a * stride + e].fill(0.0);
    }
    let mut i = 0;
    while i + 1 < nv {
        let (r0, r1) = (blocks.s0() + active[i], blocks.s0() + active[i + 1]);
        let row0 = &x[i * stride..i * stride + r0];
        let row1 = &x[(i + 1) * stride..(i + 1) * stride + r1];
        for (a, &(s, e)) in cols.iter().enumerate().take(r1) {
            let xa0 = if a < r0 { row0[a] } else { 0.0 };
            let xa1 = row1[a];
            let (e0, e1) = (e.min(r0), e.min(r1));
            let dst = &mut m[a * stride..a * stride + e1];
            match (xa0 != 0.0 && s < e0, xa1 != 0.0 && s < e1) {
                (true, true) => {
                    for ((v, &y0), &y1) in dst[s..e0].iter_mut().zip(&row0[s..e0]).zip(&row1[s..e0])
                    {
                        *v = (*v + xa0 * y0) + xa1 * y1;
                    }
                    for (v, &y1) in dst[e0..e1].iter_mut().zip(&row1[e0..e1]) {
                        *v += xa1 * y1;
                    }
                }
                (true, false) => {
                    for (v, &y0) in dst[s..e0].iter_mut().zip(&row0[s..e0]) {
                        *v += xa0 * y0;
                    }
                }
                (false, true) => {
                    for (v, &y1) in dst[s..e1].iter_mut().zip(&row1[s..e1]) {
                        *v += xa1 * y1;
                    }
                }
                (false, false) => {}
            }
        }
        i += 2;
    }
    if i < nv {
        let r = blocks.s0() + active[i];
        let row = &x[i * stride..i * stride + r];
        for (a, (&xa, &(s, e))) in row.iter().zip(cols).enumerate() {
            let e = e.min(r);
            if xa == 0.0 || s >= e {
                continue;
            }
            for (v, &xb) in m[a * stride + s..a * stride + e].iter_mut().zip(&row[s..e]) {
                *v += xa * xb;
            }
        }
    }
}

/// `k` steps of Cholesky on the needed entries of `M` (upper triangle, row-major), `cols` from
/// [`column_ranges`]: afterwards row `p < k` holds `L_G[p, p]`, `L_G[q, p]` (columns `p < q < k`) and
/// `Z[p, ·]` (columns ≥ k), and the trailing block holds `M'` (module docs). Returns false if a pivot is
/// not positive and finite (`G` singular).
pub(crate) fn partial_cholesky(
    m: &mut [f64],
    stride: usize,
    blocks: &Blocks,
    cols: &[(usize, usize)],
) -> bool {
    let r = blocks.r();
    for p in 0..blocks.k {
        let d = m[p * stride + p];
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let l = d.sqrt();
        m[p * stride + p] = l;
        let inv = 1.0 / l;
        let (head, tail) = m.split_at_mut((p + 1) * stride);
        let row_p = &mut head[p * stride..p * stride + r];
        for v in &mut row_p[p + 1..] {
            *v *= inv;
        }
        for a in p + 1..r {
            let f = row_p[a];
            let (s, e) = cols[a];
            if f == 0.0 || s >= e {
                continue;
            }
            let off = (a - p - 1) * stride;
            for (v, &y) in tail[off + s..off + e].iter_mut().zip(&row_p[s..e]) {
                *v -= f * y;
            }
        }
    }
    true
}

/// Solves `L_G w = v` in place (first `k` entries), `L_G` from [`partial_cholesky`].
pub(crate) fn contact_forward(m: &[f64], stride: usize, k: usize, w: &mut [f64]) {
    for i in 0..k {
        let mut s = w[i];
        for p in 0..i {
            s -= m[p * stride + i] * w[p];
        }
        w[i] = s / m[i * stride + i];
    }
}

/// Solves `L_Gᵀ x = y` in place (first `k` entries), `L_G` from [`partial_cholesky`].
pub(crate) fn contact_backward(m: &[f64], stride: usize, k: usize, x: &mut [f64]) {
    for i in (0..k).rev() {
        let mut s = x[i];
        for q in i + 1..k {
            s -= m[i * stride + q] * x[q];
        }
        x[i] = s / m[i * stride + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::cholesky_in_place_recip;

    /// The batched kernels against dense nalgebra: `M'` = `X N_c A⁻¹ Yᵀ` on random data.
    #[test]
    fn schur_block_is_the_constrained_gram_matrix() {
        let nv = 9;
        let blocks = Blocks { k: 2, na: 3, m: 2 };
        let r = blocks.r();
        let b = DMatrix::from_fn(nv, nv, |i, j| ((i * 7 + j * 5 + 3) % 13) as f64 / 6.0 - 1.0);
        let a = &b * b.transpose() + DMatrix::identity(nv, nv);
        let rows = DMatrix::from_fn(r, nv, |i, j| ((i * 3 + j * 11 + 1) % 17) as f64 / 8.0 - 1.0);
        let mut l = a.clone();
        let mut recip = vec![0.0; nv];
        assert!(cholesky_in_place_recip(&mut l, nv, &mut recip).is_some());
        let stride = r + 1;
        let mut x = vec![0.0; nv * stride];
        for i in 0..nv {
            for c in 0..r {
                x[i * stride + c] = rows[(c, i)];
            }
        }
        // Dense rows only: every actuated column counts as active from row 0.
        let active = vec![blocks.na; nv];
        forward_solve_rows(&l, &recip, nv, &mut x, stride, blocks.s0(), &active);
        let mut m = vec![0.0; r * stride];
        let mut cols = vec![(0, 0); r];
        column_ranges(&blocks, &mut cols);
        gram_upper(&x, nv, &blocks, &active, &cols, &mut m, stride);
        assert!(partial_cholesky(&mut m, stride, &blocks, &cols));
        let ainv = a.clone().try_inverse().expect("SPD");
        let jc = rows.rows(0, blocks.k).into_owned();
        let g = &jc * &ainv * jc.transpose();
        let nca = &ainv - &ainv * jc.transpose() * g.try_inverse().expect("G") * &jc * &ainv;
        let full = &rows * &nca * rows.transpose();
        let scale = full.amax();
        for a in blocks.k..r {
            for c in blocks.cols(a) {
                // Rounding of a 9 × 9 SPD inverse with cond ≈ 1e2: 1e-12 of the scale is ample.
                assert!(
                    (m[a * stride + c] - full[(a, c)]).abs() < 1e-12 * scale,
                    "M'[{a},{c}] = {} vs {}",
                    m[a * stride + c],
                    full[(a, c)]
                );
            }
        }
    }
}

//! Small dense kernels that work in place on preallocated `DMatrix` buffers (no allocation): Cholesky
//! `A = L Lᵀ`, triangular solves, and a cyclic Jacobi eigen-decomposition for symmetric pseudo-inverses.
//!
//! At the controller's sizes (14 × 14 and below) these beat calling faer or nalgebra's decompositions, which
//! allocate or carry dispatch overhead per call; `benches/dynamics.rs` measures all three.

use nalgebra::DMatrix;

/// In-place Cholesky of the leading `n × n` block of `a` (lower triangle read and overwritten with `L`; the
/// strict upper triangle is left untouched). Returns the smallest and largest pivot `L_ii`, or `None` if a
/// pivot is not positive and finite.
pub fn cholesky_in_place(a: &mut DMatrix<f64>, n: usize) -> Option<(f64, f64)> {
    cholesky_core(a, n, |_, _| {})
}

/// [`cholesky_in_place`] that also writes the reciprocal pivots `1 / L_ii` into `recip[..n]`, for the
/// `*_recip` solves: a triangular solve is a chain of dependent steps, and a multiplication by a stored
/// reciprocal is several times shorter than the division it replaces (the results differ by at most one
/// rounding per step).
pub fn cholesky_in_place_recip(
    a: &mut DMatrix<f64>,
    n: usize,
    recip: &mut [f64],
) -> Option<(f64, f64)> {
    assert!(
        n <= recip.len(),
        "cholesky: {n} exceeds the reciprocal buffer"
    );
    cholesky_core(a, n, |j, inv| recip[j] = inv)
}

/// Left-looking Cholesky shared by [`cholesky_in_place`] and [`cholesky_in_place_recip`]; `on_pivot(j, 1 /
/// L_jj)` is called for every column.
#[inline]
fn cholesky_core(
    a: &mut DMatrix<f64>,
    n: usize,
    mut on_pivot: impl FnMut(usize, f64),
) -> Option<(f64, f64)> {
    let ld = a.nrows();
    assert!(
        n <= ld && n <= a.ncols(),
        "cholesky: {n} exceeds the buffer"
    );
    let a = a.as_mut_slice();
    let mut min_p = f64::INFINITY;
    let mut max_p = 0.0f64;
    // Left-looking, column by column; column-major storage: a[(i, k)] = a[i + k ld].
    for j in 0..n {
        let (done, rest) = a.split_at_mut(j * ld);
        let col_j = &mut rest[..ld];
        update_column(&mut col_j[j..n], done, ld, j, n);
        let d = col_j[j];
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        let ljj = d.sqrt();
        col_j[j] = ljj;
        min_p = min_p.min(ljj);
        max_p = max_p.max(ljj);
        let inv = 1.0 / ljj;
        on_pivot(j, inv);
        for x in &mut col_j[j + 1..n] {
            *x *= inv;
        }
    }
    Some((min_p, max_p))
}

/// `x ← x − Σ_k L[j.., k] L[j, k]` over the finished columns `k < j` of `done` (column-major, leading
/// dimension `ld`): the left-looking update of column `j`. Two columns per pass, `x ← (x − L_ik L_jk) −
/// L_i,k+1 L_j,k+1`: the same operations in the same order as one column at a time (bitwise the same
/// factor), with half the loads and stores of `x`. A separate function so that `x` and `done` are
/// known not to alias.
#[inline(never)]
fn update_column(x: &mut [f64], done: &[f64], ld: usize, j: usize, n: usize) {
    let len = n - j;
    let x = &mut x[..len];
    let mut k = 0;
    while k + 1 < j {
        let c0 = &done[k * ld + j..k * ld + n];
        let c1 = &done[(k + 1) * ld + j..(k + 1) * ld + n];
        let (l0, l1) = (c0[0], c1[0]);
        if l0 != 0.0 && l1 != 0.0 {
            for i in 0..len {
                x[i] = (x[i] - c0[i] * l0) - c1[i] * l1;
            }
        } else {
            for (c, l) in [(c0, l0), (c1, l1)] {
                if l != 0.0 {
                    for i in 0..len {
                        x[i] -= c[i] * l;
                    }
                }
            }
        }
        k += 2;
    }
    if k < j {
        let c = &done[k * ld + j..k * ld + n];
        let l = c[0];
        if l != 0.0 {
            for i in 0..len {
                x[i] -= c[i] * l;
            }
        }
    }
}

/// Forward substitution `L y = b` in place on the first `n` entries of `b`, with `L` from
/// [`cholesky_in_place`] stored column-major (leading dimension `ld`). `b[..start]` must be zero: those rows
/// are skipped (a unit vector `e_d` costs `(n − d)²/2` instead of `n²/2`), and so is every later zero.
#[inline]
pub fn forward_solve(l: &[f64], ld: usize, n: usize, b: &mut [f64], start: usize) {
    let b = &mut b[..n];
    for k in start..n {
        let bk = b[k];
        if bk == 0.0 {
            continue;
        }
        let col = &l[k * ld..k * ld + n];
        let yk = bk / col[k];
        b[k] = yk;
        for (x, &lik) in b[k + 1..].iter_mut().zip(&col[k + 1..]) {
            *x -= lik * yk;
        }
    }
}

/// Backward substitution `Lᵀ x = y` in place on the first `n` entries of `b` (dot products with the
/// columns of `L`, stored as in [`forward_solve`]).
#[inline]
pub fn backward_solve(l: &[f64], ld: usize, n: usize, b: &mut [f64]) {
    let b = &mut b[..n];
    for i in (0..n).rev() {
        let col = &l[i * ld..i * ld + n];
        let mut s = b[i];
        for (&lki, &xk) in col[i + 1..].iter().zip(&b[i + 1..]) {
            s -= lki * xk;
        }
        b[i] = s / col[i];
    }
}

/// [`forward_solve`] with the reciprocal pivots `recip` of [`cholesky_in_place_recip`].
#[inline]
pub fn forward_solve_recip(
    l: &[f64],
    ld: usize,
    n: usize,
    recip: &[f64],
    b: &mut [f64],
    start: usize,
) {
    let b = &mut b[..n];
    let recip = &recip[..n];
    for k in start..n {
        let bk = b[k];
        if bk == 0.0 {
            continue;
        }
        let col = &l[k * ld..k * ld + n];
        let yk = bk * recip[k];
        b[k] = yk;
        for (x, &lik) in b[k + 1..].iter_mut().zip(&col[k + 1..]) {
            *x -= lik * yk;
        }
    }
}

/// [`backward_solve`] with the reciprocal pivots `recip` of [`cholesky_in_place_recip`].
#[inline]
pub fn backward_solve_recip(l: &[f64], ld: usize, n: usize, recip: &[f64], b: &mut [f64]) {
    let b = &mut b[..n];
    let recip = &recip[..n];
    for i in (0..n).rev() {
        let col = &l[i * ld..i * ld + n];
        let mut s = b[i];
        for (&lki, &xk) in col[i + 1..].iter().zip(&b[i + 1..]) {
            s -= lki * xk;
        }
        b[i] = s * recip[i];
    }
}

/// Forward substitution `L Y = B` in place for `C` right-hand sides at once, `B` row-major as `b[..n]`, `L`
/// and `recip` as in [`cholesky_solve_rows`].
pub fn forward_solve_fixed<const C: usize>(
    l: &[f64],
    ld: usize,
    n: usize,
    recip: &[f64],
    b: &mut [[f64; C]],
) {
    let b = &mut b[..n];
    let recip = &recip[..n];
    for k in 0..n {
        let col = &l[k * ld..k * ld + n];
        let (head, tail) = b.split_at_mut(k + 1);
        let yk = &mut head[k];
        for x in yk.iter_mut() {
            *x *= recip[k];
        }
        for (row, &lik) in tail.iter_mut().zip(&col[k + 1..]) {
            for c in 0..C {
                row[c] -= lik * yk[c];
            }
        }
    }
}

/// Solves `L Lᵀ X = B` in place for `C` right-hand sides at once, `B` stored row-major as `b[..n]` (row `i`
/// holds entry `i` of every right-hand side), `L` and its reciprocal pivots `recip` from
/// [`cholesky_in_place_recip`]. The `C` substitution chains run interleaved on fixed-size rows, so they
/// overlap instead of waiting on each other.
pub fn cholesky_solve_rows<const C: usize>(
    l: &[f64],
    ld: usize,
    n: usize,
    recip: &[f64],
    b: &mut [[f64; C]],
) {
    forward_solve_fixed(l, ld, n, recip, b);
    let b = &mut b[..n];
    let recip = &recip[..n];
    for i in (0..n).rev() {
        let col = &l[i * ld..i * ld + n];
        let (head, tail) = b.split_at_mut(i + 1);
        let mut s = head[i];
        for (row, &lki) in tail.iter().zip(&col[i + 1..]) {
            for c in 0..C {
                s[c] -= lki * row[c];
            }
        }
        for x in s.iter_mut() {
            *x *= recip[i];
        }
        head[i] = s;
    }
}

/// Solves `L Lᵀ x = y` in place on the first `n` entries of `b`, with `L` stored column-major (leading
/// dimension `ld`). Leading zeros of `b` are skipped (unit vectors and sparse right-hand sides are cheap).
#[inline]
fn solve_slice(l: &[f64], ld: usize, n: usize, b: &mut [f64]) {
    forward_solve(l, ld, n, b, 0);
    backward_solve(l, ld, n, b);
}

/// Solves `L Lᵀ x = b` in place for columns `0..ncols` of `b` (first `n` rows), `L` from
/// [`cholesky_in_place`].
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, n: usize, b: &mut DMatrix<f64>, ncols: usize) {
    let ld = l.nrows();
    let ldb = b.nrows();
    assert!(n <= ld && n <= l.ncols() && n <= ldb && ncols <= b.ncols());
    let ls = l.as_slice();
    let bs = b.as_mut_slice();
    for c in 0..ncols {
        solve_slice(ls, ld, n, &mut bs[c * ldb..c * ldb + n]);
    }
}

/// Solves `L Lᵀ x = b` in place for a vector stored as a slice of length `n`.
pub fn cholesky_solve_vec(l: &DMatrix<f64>, n: usize, b: &mut [f64]) {
    let ld = l.nrows();
    assert!(n <= ld && n <= l.ncols() && n <= b.len());
    solve_slice(l.as_slice(), ld, n, b);
}

/// Writes the inverse of `L Lᵀ` (leading `n × n`) into `out`.
pub fn cholesky_inverse(l: &DMatrix<f64>, n: usize, out: &mut DMatrix<f64>) {
    for c in 0..n {
        for r in 0..n {
            out[(r, c)] = if r == c { 1.0 } else { 0.0 };
        }
    }
    cholesky_solve_in_place(l, n, out, n);
    symmetrize(out, n);
}

/// Copies the lower triangle's mirror: `a_ij = a_ji = (a_ij + a_ji)/2` on the leading `n × n` block.
pub fn symmetrize(a: &mut DMatrix<f64>, n: usize) {
    for i in 0..n {
        for j in (i + 1)..n {
            let m = 0.5 * (a[(i, j)] + a[(j, i)]);
            a[(i, j)] = m;
            a[(j, i)] = m;
        }
    }
}

/// Cyclic Jacobi eigen-decomposition of the symmetric leading `n × n` block of `a`: on return the diagonal of
/// `a` holds the eigenvalues and the columns of `vecs` the eigenvectors. Converges quadratically; stops when
/// the off-diagonal norm is below `1e-15` of the matrix norm or after 30 sweeps.
pub fn jacobi_eigen(a: &mut DMatrix<f64>, n: usize, vecs: &mut DMatrix<f64>) {
    for i in 0..n {
        for j in 0..n {
            vecs[(i, j)] = if i == j { 1.0 } else { 0.0 };
        }
    }
    let mut norm = 0.0;
    for i in 0..n {
        for j in 0..n {
            norm += a[(i, j)] * a[(i, j)];
        }
    }
    let tol = 1e-30 * norm.max(f64::MIN_POSITIVE);
    for _sweep in 0..30 {
        let mut off = 0.0;
        for i in 0..n {
            for j in (i + 1)..n {
                off += a[(i, j)] * a[(i, j)];
            }
        }
        if off <= tol {
            break;
        }
        for p in 0..n {
            for q in (p + 1)..n {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                rotate_columns(a, n, p, q, c, s);
                // Rows p and q (strided in column-major storage).
                let lda = a.nrows();
                let am = a.as_mut_slice();
                for k in 0..n {
                    let apk = am[p + k * lda];
                    let aqk = am[q + k * lda];
                    am[p + k * lda] = c * apk - s * aqk;
                    am[q + k * lda] = s * apk + c * aqk;
                }
                rotate_columns(vecs, n, p, q, c, s);
            }
        }
    }
}

/// Plane rotation of columns `p < q` (first `n` rows): `(x_p, x_q) ← (c x_p − s x_q, s x_p + c x_q)`.
#[inline]
fn rotate_columns(a: &mut DMatrix<f64>, n: usize, p: usize, q: usize, c: f64, s: f64) {
    let ld = a.nrows();
    let (lo, hi) = a.as_mut_slice().split_at_mut(q * ld);
    let cp = &mut lo[p * ld..p * ld + n];
    let cq = &mut hi[..n];
    for (xp, xq) in cp.iter_mut().zip(cq.iter_mut()) {
        let (vp, vq) = (*xp, *xq);
        *xp = c * vp - s * vq;
        *xq = s * vp + c * vq;
    }
}

/// Pseudo-inverse of the symmetric positive semi-definite leading `n × n` block of `a` into `out`:
/// eigenvalues below `rel_tol · λ_max` are treated as zero. `a` is destroyed; `vecs` is scratch. Returns the
/// rank kept.
pub fn symmetric_pinv(
    a: &mut DMatrix<f64>,
    n: usize,
    rel_tol: f64,
    vecs: &mut DMatrix<f64>,
    out: &mut DMatrix<f64>,
) -> usize {
    jacobi_eigen(a, n, vecs);
    let mut lmax = 0.0f64;
    for i in 0..n {
        lmax = lmax.max(a[(i, i)].abs());
    }
    let mut rank = 0;
    for r in 0..n {
        for c in 0..n {
            out[(r, c)] = 0.0;
        }
    }
    for k in 0..n {
        let l = a[(k, k)];
        if l > rel_tol * lmax && l > 0.0 {
            rank += 1;
            let inv = 1.0 / l;
            for r in 0..n {
                let vr = vecs[(r, k)] * inv;
                for c in 0..n {
                    out[(r, c)] += vr * vecs[(c, k)];
                }
            }
        }
    }
    rank
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd(n: usize) -> DMatrix<f64> {
        let b = DMatrix::from_fn(n, n, |i, j| {
            ((i * 7 + j * 3) % 11) as f64 / 5.0 - 1.0 + if i == j { 0.5 } else { 0.0 }
        });
        &b * b.transpose() + DMatrix::identity(n, n) * 0.1
    }

    #[test]
    fn cholesky_solve_matches_nalgebra_lu() {
        let a = spd(7);
        let mut l = a.clone();
        assert!(cholesky_in_place(&mut l, 7).is_some());
        let mut x = DMatrix::from_fn(7, 2, |i, j| (i + 2 * j) as f64);
        let b = x.clone();
        cholesky_solve_in_place(&l, 7, &mut x, 2);
        let x2 = a.clone().lu().solve(&b).expect("invertible");
        assert!((&x - &x2).amax() < 1e-10, "{} vs {}", x, x2);
    }

    #[test]
    fn batched_row_solve_matches_nalgebra_lu() {
        // Three right-hand sides at once, with the reciprocal pivots, against an LU solve of each.
        let n = 6;
        let a = spd(n);
        let mut l = a.clone();
        let mut recip = vec![0.0; n];
        assert!(cholesky_in_place_recip(&mut l, n, &mut recip).is_some());
        let b = DMatrix::from_fn(n, 3, |i, j| (i as f64 - 2.0) * (j as f64 + 1.0) + 0.5);
        let mut rows: Vec<[f64; 3]> = (0..n).map(|i| [b[(i, 0)], b[(i, 1)], b[(i, 2)]]).collect();
        cholesky_solve_rows(l.as_slice(), n, n, &recip, &mut rows);
        let x = a.lu().solve(&b).expect("invertible");
        for i in 0..n {
            for c in 0..3 {
                // cond(spd(6)) ≈ 1e2 and entries ≈ 1: 1e-10 leaves orders of magnitude over rounding.
                assert!((rows[i][c] - x[(i, c)]).abs() < 1e-10, "row {i} rhs {c}");
            }
        }
    }

    #[test]
    fn cholesky_rejects_indefinite() {
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(cholesky_in_place(&mut a, 2).is_none());
    }

    #[test]
    fn pinv_of_rank_deficient_matrix_is_moore_penrose() {
        // A = B Bᵀ with B 5 × 3 has rank 3: check A A⁺ A = A and A⁺ A A⁺ = A⁺.
        let b = DMatrix::from_fn(5, 3, |i, j| (i as f64 + 1.0).powi(j as i32 + 1) / 10.0);
        let a = &b * b.transpose();
        let mut work = a.clone();
        let mut vecs = DMatrix::zeros(5, 5);
        let mut p = DMatrix::zeros(5, 5);
        let rank = symmetric_pinv(&mut work, 5, 1e-10, &mut vecs, &mut p);
        assert_eq!(rank, 3);
        assert!((&a * &p * &a - &a).amax() < 1e-9 * a.amax(), "A A⁺ A ≠ A");
        assert!((&p * &a * &p - &p).amax() < 1e-9 * p.amax(), "A⁺ A A⁺ ≠ A⁺");
    }
}

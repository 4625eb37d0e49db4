//! The pseudo-inverse of a symmetric positive semi-definite matrix with exactly one (numerically) zero
//! eigenvalue, without an eigen-decomposition: the fast path for `Φ⁺` in double support, where the one
//! internal-force direction between the feet makes `Φ` rank `n − 1` (see [`crate::projection`]).
//!
//! With `Φ = [B b; bᵀ β]` (after the symmetric permutation that puts the deflated row `p` last) and `B`
//! (leading `(n−1) × (n−1)`) positive definite, the Schur complement
//! `s = β − bᵀ B⁻¹ b` and `ν = [−B⁻¹ b; 1]` satisfy `Φ' ν = 0` for `Φ' = Φ − s e_n e_nᵀ`: `ν` spans the null
//! space of `Φ'`, a perturbation of `Φ` by `|s|`. For `n̂ = ν / |ν|` and any `c > 0`,
//! `(Φ' + c n̂ n̂ᵀ)⁻¹ = Φ'⁺ + n̂ n̂ᵀ / c`, so `Φ'⁺ = (Φ' + c n̂ n̂ᵀ)⁻¹ − n̂ n̂ᵀ / c` — one Cholesky of an
//! `n × n` matrix instead of a Jacobi sweep loop.
//!
//! **Same rank decision as the eigen route.** [`crate::linalg::symmetric_pinv`] drops the eigenvalues
//! `λ ≤ tol · λ_max`. The fast path is taken only when both of its decisions are certain:
//! - one eigenvalue is dropped: `λ₁ ≤ νᵀΦν / |ν|² = s / |ν|²` (Rayleigh quotient) and `λ_max ≥ max_i Φ_ii`,
//!   so `s / |ν|² ≤ tol · max_i Φ_ii / 10` implies `λ₁ ≤ tol · λ_max` with a factor 10 to spare;
//! - no other is: by interlacing `λ₂(Φ) ≥ λ_min(B) ≥ 1 / ‖L_B⁻¹‖_F²` (`B = L_B L_Bᵀ`) and `λ_max ≤ tr Φ`, so
//!   `1 / ‖L_B⁻¹‖_F² > 10 · tol · tr Φ` implies `λ₂ > tol · λ_max`, again with a factor 10.
//!
//! **Which row is deflated.** The second bound is loose when the null direction has a small component on
//! row `p`: then `B` itself is nearly singular. With `p = n − 1` fixed that happens at the benchmark state
//! of double support (`|ν|² ≈ 5e3`, `1 / ‖L_B⁻¹‖_F² ≈ 4e-5 < 1.5e-4`), and the fast path declined. So `p`
//! is the row left over by `n − 1` steps of Cholesky with largest-diagonal pivoting, the classic
//! rank-revealing choice; it costs `n³/3` flops.
//!
//! Otherwise (rank `n − 2` or less, a singular `B`, a borderline eigenvalue) it declines and the caller
//! falls back to the eigen-decomposition. The result differs from the truncated-eigen pseudo-inverse by
//! `O(|s| / λ₂²)`, i.e. by the round-off level at which the zero eigenvalue shows up.

use nalgebra::DMatrix;

use crate::linalg::{backward_solve, cholesky_in_place, cholesky_inverse, forward_solve};

/// Margin on both rank decisions (see the module docs) [-].
const DECISION_MARGIN: f64 = 10.0;

/// Workspace of [`rank_one_deficient_pinv`] for matrices up to `n × n`.
#[derive(Debug, Clone)]
pub struct DeflationWork {
    /// `n × n` scratch.
    scratch: DMatrix<f64>,
    /// `ν` in pivoted order, then a column of `L_B⁻¹`, then `ν` in the original order (3n entries).
    tmp: Vec<f64>,
    /// Index map: `idx[0..n−1]` the rows of `B`, `idx[n−1] = p` the deflated row.
    idx: Vec<usize>,
}

impl DeflationWork {
    /// Workspace for matrices up to `n × n`.
    pub fn new(n: usize) -> Self {
        Self {
            scratch: DMatrix::zeros(n, n),
            tmp: vec![0.0; 3 * n],
            idx: vec![0; n],
        }
    }
}

/// Chooses the deflated row `p`: the index left after `n − 1` steps of a Cholesky factorisation with
/// symmetric (largest-diagonal) pivoting of `Φ`. That is the row whose removal leaves the best-conditioned
/// `B` in the greedy sense, so `ν = [−B⁻¹ b; 1]` is not a huge vector when the null direction has a small
/// component on the last row (as at the benchmark state, where `|ν|² ≈ 5e3` without pivoting).
/// Fills `idx` with the rows of `B` in ascending order followed by `p`. Returns false if a pivot is not
/// positive and finite.
fn choose_pivot(phi: &DMatrix<f64>, n: usize, work: &mut DMatrix<f64>, idx: &mut [usize]) -> bool {
    for c in 0..n {
        for r in 0..n {
            work[(r, c)] = phi[(r, c)];
        }
    }
    // `idx[..left]` are the indices not yet eliminated.
    for (i, x) in idx.iter_mut().enumerate().take(n) {
        *x = i;
    }
    let mut left = n;
    while left > 1 {
        let mut best = 0;
        for t in 1..left {
            if work[(idx[t], idx[t])] > work[(idx[best], idx[best])] {
                best = t;
            }
        }
        let pv = idx[best];
        let d = work[(pv, pv)];
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        idx.copy_within(best + 1..left, best);
        left -= 1;
        for a in 0..left {
            let ia = idx[a];
            let f = work[(ia, pv)] / d;
            for &ib in idx.iter().take(left) {
                work[(ia, ib)] -= f * work[(pv, ib)];
            }
        }
    }
    let p = idx[0];
    let mut t = 0;
    for i in 0..n {
        if i != p {
            idx[t] = i;
            t += 1;
        }
    }
    idx[n - 1] = p;
    true
}

/// Writes `Φ⁺` of the symmetric PSD leading `n × n` block of `phi` into `out` when `phi` has rank `n − 1`
/// at the relative eigenvalue threshold `rel_tol` beyond doubt; returns false (and leaves `out` unspecified)
/// otherwise. The deflated row `p` is chosen by pivoting (`choose_pivot`); the module docs describe the
/// rest with `p = n − 1`, which is the same after a symmetric permutation.
pub fn rank_one_deficient_pinv(
    phi: &DMatrix<f64>,
    n: usize,
    rel_tol: f64,
    work: &mut DeflationWork,
    out: &mut DMatrix<f64>,
) -> bool {
    if n < 2 || work.idx.len() < n || work.scratch.nrows() < n || work.scratch.ncols() < n {
        return false;
    }
    let DeflationWork { scratch, tmp, idx } = work;
    if !choose_pivot(phi, n, scratch, idx) {
        return false;
    }
    let nb = n - 1;
    let p = idx[nb];
    for c in 0..nb {
        for r in c..nb {
            scratch[(r, c)] = phi[(idx[r], idx[c])];
        }
    }
    if cholesky_in_place(scratch, nb).is_none() {
        return false;
    }
    let (nu, rest) = tmp.split_at_mut(n);
    let (col, nu_orig) = rest.split_at_mut(n);
    let ld = scratch.nrows();
    // ν = [−B⁻¹ b; 1], s = β − bᵀ B⁻¹ b (pivoted order).
    for (r, x) in nu.iter_mut().enumerate().take(nb) {
        *x = phi[(idx[r], p)];
    }
    forward_solve(scratch.as_slice(), ld, nb, nu, 0);
    let s = phi[(p, p)] - nu[..nb].iter().map(|y| y * y).sum::<f64>();
    backward_solve(scratch.as_slice(), ld, nb, nu);
    for x in &mut nu[..nb] {
        *x = -*x;
    }
    nu[nb] = 1.0;
    let nu2: f64 = nu.iter().map(|x| x * x).sum();
    let (mut max_diag, mut trace) = (0.0f64, 0.0);
    for i in 0..n {
        max_diag = max_diag.max(phi[(i, i)]);
        trace += phi[(i, i)];
    }
    // Written so that a NaN declines.
    let one_dropped = s.abs() / nu2 <= rel_tol * max_diag / DECISION_MARGIN;
    if !one_dropped {
        return false;
    }
    // ‖L_B⁻¹‖_F² column by column.
    let mut inv_fro2 = 0.0;
    for j in 0..nb {
        let e = &mut col[..nb];
        e.fill(0.0);
        e[j] = 1.0;
        forward_solve(scratch.as_slice(), ld, nb, e, j);
        inv_fro2 += e.iter().map(|x| x * x).sum::<f64>();
    }
    let others_kept = 1.0 / inv_fro2 > DECISION_MARGIN * rel_tol * trace;
    if !others_kept {
        return false;
    }
    for r in 0..n {
        nu_orig[idx[r]] = nu[r];
    }
    // Φ' + c n̂ n̂ᵀ with Φ' = Φ − s e_p e_pᵀ and c = max_i Φ_ii (the scale of Φ keeps the sum well
    // conditioned), in the original order.
    let c = max_diag;
    let k = c / nu2;
    for cl in 0..n {
        for r in cl..n {
            let mut x = phi[(r, cl)] + k * nu_orig[r] * nu_orig[cl];
            if r == p && cl == p {
                x -= s;
            }
            scratch[(r, cl)] = x;
        }
    }
    if cholesky_in_place(scratch, n).is_none() {
        return false;
    }
    cholesky_inverse(scratch, n, out);
    let k_inv = 1.0 / (c * nu2);
    for cl in 0..n {
        for r in 0..n {
            out[(r, cl)] -= k_inv * nu_orig[r] * nu_orig[cl];
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::symmetric_pinv;

    /// `V diag(λ) Vᵀ` with an orthonormal `V` (Q of a fixed matrix).
    fn psd(eigs: &[f64]) -> DMatrix<f64> {
        let n = eigs.len();
        let m = DMatrix::from_fn(n, n, |i, j| {
            ((i * 5 + j * 3 + 1) % 7) as f64 - 3.0 + (i == j) as u8 as f64
        });
        let q = m.qr().q();
        &q * DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(eigs)) * q.transpose()
    }

    fn both(phi: &DMatrix<f64>, tol: f64) -> (bool, DMatrix<f64>, usize, DMatrix<f64>) {
        let n = phi.nrows();
        let mut out = DMatrix::zeros(n, n);
        let mut work = DeflationWork::new(n);
        let fast = rank_one_deficient_pinv(phi, n, tol, &mut work, &mut out);
        let (mut work, mut vecs, mut eig) =
            (phi.clone(), DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        let rank = symmetric_pinv(&mut work, n, tol, &mut vecs, &mut eig);
        (fast, out, rank, eig)
    }

    #[test]
    fn matches_the_eigen_route_on_rank_n_minus_1() {
        // A zero eigenvalue, and one at the round-off level of the controller's Φ (1e-12 of the largest).
        for tiny in [0.0, 1e-12] {
            let phi = psd(&[tiny, 0.01, 0.3, 1.0, 2.0, 5.0]);
            let (fast, p, rank, eig) = both(&phi, 1e-6);
            assert!(
                fast,
                "rank-5 matrix must take the fast path (tiny = {tiny})"
            );
            assert_eq!(rank, 5);
            // Both are Φ⁺ of the rank-5 part up to O(tiny / λ₂²) and the eigen route's own 1e-15 rounding
            // (times ‖Φ⁺‖ = 1 / 0.01): 1e-12 of the largest entry is far below either.
            let scale = eig.amax();
            assert!(
                (&p - &eig).amax() < 1e-10 * scale,
                "fast {p} vs eigen {eig}"
            );
        }
    }

    #[test]
    fn pivots_when_the_null_direction_misses_the_last_row() {
        // Null vector (1, 1, 1, 1, 1, 1e-3)/|·|: without pivoting B = Φ[..5, ..5] would be nearly singular
        // (its smallest eigenvalue ≈ 1e-6 · 0.01 / 5 by the null vector's last entry squared) and the
        // interlacing bound would decline; with pivoting the last row is kept in B.
        let n = 6;
        let mut m = DMatrix::from_fn(n, n, |i, j| ((i * 5 + j * 3 + 1) % 7) as f64 - 3.0);
        for i in 0..n {
            m[(i, 0)] = if i == n - 1 { 1e-3 } else { 1.0 };
        }
        let q = m.qr().q();
        let eigs = nalgebra::DVector::from_row_slice(&[0.0, 0.01, 0.3, 1.0, 2.0, 5.0]);
        let phi = &q * DMatrix::from_diagonal(&eigs) * q.transpose();
        let (fast, p, rank, eig) = both(&phi, 1e-6);
        assert!(fast, "rank-5 matrix must take the fast path");
        assert_eq!(rank, 5);
        // Same bound as above: the eigen route's rounding times ‖Φ⁺‖ = 100 is ~1e-13 of the scale.
        assert!(
            (&p - &eig).amax() < 1e-10 * eig.amax(),
            "fast {p} vs eigen {eig}"
        );
    }

    #[test]
    fn declines_full_rank_and_rank_n_minus_2() {
        // Negative controls: a full-rank matrix and one with two zero eigenvalues must not take the path.
        let (fast, _, rank, _) = both(&psd(&[0.05, 0.1, 0.3, 1.0, 2.0, 5.0]), 1e-6);
        assert!(!fast && rank == 6);
        let (fast, _, rank, _) = both(&psd(&[0.0, 0.0, 0.3, 1.0, 2.0, 5.0]), 1e-6);
        assert!(!fast && rank == 4);
    }

    #[test]
    fn declines_a_borderline_eigenvalue() {
        // λ₁ = 0.5 · tol · λ_max: the eigen route drops it, but not by the factor-10 margin.
        let (fast, _, rank, _) = both(&psd(&[2.5e-6, 0.1, 0.3, 1.0, 2.0, 5.0]), 1e-6);
        assert!(!fast);
        assert_eq!(rank, 5);
    }
}

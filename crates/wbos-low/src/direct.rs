//! The projection solved directly: when there are as many tasks as actuated joints (`m = n_a`, single
//! support), or one fewer with one internal force between the feet (double support), the torques of
//! Eq. 41–42 are characterised by linear equations, and one elimination on the constrained dynamics gives
//! them.
//!
//! **Why it is the same controller.** With `q̈ = W τ + q̈₀` (Eq. 40, module [`crate::projection`]) the tasks
//! ask `J W τ = u − ẍ₀`, and Eq. 41–42 give `τ = J*ᵀ F = Φ⁺ (J W)ᵀ Λ* (u − ẍ₀)`.
//!
//! - Square case: `J W` is square and invertible, `J* = J W Φ⁻¹`, `Λ* = (J W)⁻ᵀ Φ (J W)⁻¹`, and
//!   `τ = Φ⁻¹ (J W)ᵀ (J W)⁻ᵀ Φ (J W)⁻¹ (u − ẍ₀) = (J W)⁻¹ (u − ẍ₀)`: the only torques that meet the tasks.
//! - One internal force: `Φ z = 0` exactly when `Sᵀ z = J_cᵀ Δf` with `J_c,uᵀ Δf = 0` (a force pair between
//!   the feet that the unactuated rows do not feel), so `z = J_c,aᵀ Δf`, `W z = 0` and `J W z = 0`. The
//!   torques of Eq. 41–42 lie in the range of `Φ⁺`, orthogonal to `z`, and meet the tasks: with `J W` of
//!   full row rank they are the unique `τ` with `J W τ = u − ẍ₀` and `zᵀ τ = 0`.
//!
//! `μ*`, `p*` and `F` are Eq. 41's splitting of the same torques; this route does not form them.
//!
//! **The system.** Unknowns the contact force `f` (k) and `q̈` (nv), from `A q̈ + h = Sᵀ τ + J_cᵀ f`:
//!
//! - the `nv − n_a` unactuated rows of the dynamics, where `τ` does not enter: `A_u q̈ − J_c,uᵀ f = −h_u`;
//! - the contact constraints `J_c q̈ = −J̇_c v`;
//! - the tasks `J q̈ = u − J̇ v`.
//!
//! That is `nv + k − (n_a − m)` equations in `nv + k` unknowns. Gaussian elimination with scaled pivoting (each row
//! weighted by its largest coefficient) eliminates the force columns first, with complete pivoting among them, so that an internal force shows as
//! a force column with nothing left to pivot on (free: its particular value 0, and with it set to 1 and the
//! right-hand side 0 the back substitution gives `(Δf, q̈ = 0)`), then the `q̈` columns with partial
//! pivoting. Then `τ₀ = A_a q̈ + h_a − J_c,aᵀ f` (the actuated rows), and with an internal force
//! `τ = τ₀ + α z`, `f ← f + α Δf`, `α = −zᵀ τ₀ / zᵀ z`. About `(nv + k)³ / 3` multiply-adds: no Cholesky of
//! `A`, no Gram matrix, no `Φ` and no pseudo-inverse.
//!
//! **Layout, for speed.** Rows are stored row-major, divided by their largest coefficient as they are written
//! (explicit scaling: the pivot search compares plain magnitudes), and padded to whole blocks of four
//! doubles, so that a row update runs block by block from the block that holds the pivot's next column (the
//! entries it also touches on the left are already eliminated and never read again). The `q̈` columns hold
//! the joints first and the base last: the base's rows of `A` are dense, and eliminating them last fills in
//! less (185 instead of 255 block updates on the bench state in single support, 173 instead of 261 in double).
//!
//! **When it declines.** A small scaled pivot of the elimination (below `pivot_tol` of the largest)
//! means the tasks are nearly dependent (`J W` near singular, e.g. straight knees), where the projection
//! damps `Λ*`: the direct route then returns `false` and the caller takes the general route, which decides
//! between exact and damped. It also declines when the number of free force columns is not `n_a − m`, or
//! `n_a − m > 1` (the yaw robot's double support). The test `tests/direct_route.rs` compares both routes on
//! random states of three robots and checks, on sweeps to the straight knee, that the direct route declines
//! every state the general route damps.

use crate::projection::ProjectionInput;

/// Workspace of the direct solve, sized at construction (no allocation afterwards).
#[derive(Debug, Clone)]
pub struct DirectSolve {
    /// Unactuated velocity indices (the base and the passive joints), ascending.
    passive: Vec<usize>,
    /// Row-major augmented matrix, each row divided by its largest coefficient (scaled pivoting), row
    /// stride `width`: `n + 1` rounded up to whole blocks of [`LANES`], so that a row update runs on whole
    /// blocks.
    a: Vec<f64>,
    width: usize,
    /// Solution `[f; q̈]` (forces in the pivoted column order until [`DirectSolve::solve`] restores it).
    x: Vec<f64>,
    /// The internal force `[Δf; 0]` when there is one (double support).
    null: Vec<f64>,
    /// `f_order[p]`: the contact row whose force column sits at column `p` after pivoting.
    f_order: Vec<usize>,
    /// The forces and the internal force in contact-row order (2 k).
    forces: Vec<f64>,
    /// The torques until they are known to be finite (n_a).
    tau: Vec<f64>,
    /// The internal force's torque `z = −J_c,aᵀ Δf` (n_a).
    z: Vec<f64>,
    /// `1 / pivot` of every pivot row.
    recip: Vec<f64>,
}

impl DirectSolve {
    /// Workspace for `nv` velocities, the actuated indices `actuated` and at most `max_contacts` rows.
    pub fn new(nv: usize, actuated: &[usize], max_contacts: usize) -> Self {
        let n = nv + max_contacts;
        let width = (n + 1 + PAD).div_ceil(LANES) * LANES;
        Self {
            passive: (0..nv).filter(|d| !actuated.contains(d)).collect(),
            a: vec![0.0; n * width],
            width,
            x: vec![0.0; n],
            null: vec![0.0; n],
            f_order: vec![0; max_contacts],
            forces: vec![0.0; 2 * max_contacts],
            tau: vec![0.0; actuated.len()],
            z: vec![0.0; actuated.len()],
            recip: vec![0.0; n],
        }
    }

    /// Solves the square case (`m = n_a`) or the case of one internal force (`m = n_a − 1`, module docs);
    /// on success writes `τ` (in the order of `actuated`), `q̈` and the contact force into the slices and
    /// returns the number of internal forces (0 or 1: `n_a` minus the rank of `Φ`). Returns `None`, leaving
    /// the outputs untouched, for any other `m`, an input that does not fit, a pivot below `pivot_tol` of
    /// the largest, or internal forces other than the one expected.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        inp: &ProjectionInput<'_>,
        nv: usize,
        actuated: &[usize],
        pivot_tol: f64,
        tau: &mut [f64],
        qdd: &mut [f64],
        contact_force: &mut [f64],
    ) -> Option<usize> {
        let (k, m, na) = (inp.k, inp.m, actuated.len());
        let n = nv + k;
        if m > na
            || na - m > 1
            || self.passive.len() + na != nv
            || nv < BASE_DOFS
            || n + 1 > self.width
        {
            return None;
        }
        let internal = na - m;
        let rows = n - internal;
        self.assemble(inp, nv, rows);
        let nf = self.eliminate(k, n, rows, pivot_tol)?;
        if k - nf != internal {
            return None;
        }
        self.back_substitute(nf, k, n);
        let (ldm, ldc) = (inp.mass_matrix.nrows(), inp.jc.nrows());
        let (ma, jc) = (inp.mass_matrix.as_slice(), inp.jc.as_slice());
        // Undo the column order of the forces: column p holds force f_order[p].
        let (f, q) = self.x[..n].split_at_mut(k);
        // The q̈ columns hold the joints, then the base (`assemble`): back to the order of v.
        q.rotate_right(BASE_DOFS);
        let fnull = &mut self.null[..k];
        let (f_true, fnull_true) = self.forces[..2 * k].split_at_mut(k);
        for (p, &o) in self.f_order[..k].iter().enumerate() {
            f_true[o] = f[p];
            fnull_true[o] = fnull[p];
        }
        f.copy_from_slice(f_true);
        fnull.copy_from_slice(fnull_true);
        // τ₀ from the actuated rows; with an internal force, its torque z = −J_c,aᵀ Δf is removed:
        // τ = τ₀ + α z with zᵀ τ = 0.
        let (mut zz, mut zt) = (0.0, 0.0);
        let tau_new = &mut self.tau[..na];
        let z_all = &mut self.z[..na];
        for ((t, zd), &d) in tau_new.iter_mut().zip(z_all.iter_mut()).zip(actuated) {
            // Row d of the symmetric A is its column d, contiguous.
            let mut s = inp.bias[d];
            for (&a, &x) in ma[d * ldm..d * ldm + nv].iter().zip(&*q) {
                s += a * x;
            }
            let mut z = 0.0;
            for ((&c, &fp), &dp) in jc[d * ldc..d * ldc + k].iter().zip(&*f).zip(&*fnull) {
                s -= c * fp;
                z -= c * dp;
            }
            *t = s;
            *zd = z;
            zz += z * z;
            zt += z * s;
        }
        if internal == 1 {
            if zz.is_nan() || zz <= 0.0 {
                return None;
            }
            let alpha = -zt / zz;
            for (t, &z) in tau_new.iter_mut().zip(&*z_all) {
                *t += alpha * z;
            }
            for (fp, &dp) in f.iter_mut().zip(&*fnull) {
                *fp += alpha * dp;
            }
        }
        if !tau_new.iter().chain(&*f).chain(&*q).all(|x| x.is_finite()) {
            return None;
        }
        tau[..na].copy_from_slice(tau_new);
        qdd[..nv].copy_from_slice(q);
        contact_force[..k].copy_from_slice(f);
        Some(internal)
    }

    /// Writes the `rows` rows of the system (module docs) into `a`, each divided by its largest
    /// coefficient.
    fn assemble(&mut self, inp: &ProjectionInput<'_>, nv: usize, rows: usize) {
        let (k, m) = (inp.k, inp.m);
        let n = nv + k;
        let w = self.width;
        let (ldm, ldc, ldt) = (inp.mass_matrix.nrows(), inp.jc.nrows(), inp.jt.nrows());
        let (ma, jc, jt) = (
            inp.mass_matrix.as_slice(),
            inp.jc.as_slice(),
            inp.jt.as_slice(),
        );
        // Columns: f first, then q̈ with the joints before the base (v's order turned by BASE_DOFS): the
        // elimination then fills in less (on the bench states 185 instead of 255 block updates in single
        // support, 173 instead of 261 in double). Only the unactuated rows have f terms, and only they take
        // part in the first k pivots; the force columns of the other rows are never read (nor written here).
        // In double support (k = 6) the first q̈ pivot's block updates reach back to force columns 4 and 5
        // of the rows below: dead entries that hold rounding residuals (1e-20 to 5e-17 over 200k random
        // double-support ticks, measured), far from both overflow and the subnormals that would slow the
        // arithmetic.
        // Each row is followed by PAD zeros: the block updates of `pivot_step` run into them.
        let mut r = 0;
        for &d in &self.passive {
            let row = &mut self.a[r * w..(r + 1) * w];
            let mut big = 0.0f64;
            for (x, &c) in row[..k].iter_mut().zip(&jc[d * ldc..d * ldc + k]) {
                *x = -c;
                big = max_abs(big, c);
            }
            // The column order of `kinematic_row`, from a contiguous row of A (a closure shared by both
            // measured 0.25–0.44k instructions a tick more: bounds checks on this side).
            let a_d = &ma[d * ldm..d * ldm + nv];
            let (joints, base) = row[k..n].split_at_mut(nv - BASE_DOFS);
            for (x, &c) in joints.iter_mut().zip(&a_d[BASE_DOFS..]) {
                *x = c;
                big = max_abs(big, c);
            }
            for (x, &c) in base.iter_mut().zip(&a_d[..BASE_DOFS]) {
                *x = c;
                big = max_abs(big, c);
            }
            row[n] = -inp.bias[d];
            row[n + 1..n + 1 + PAD].copy_from_slice(&[0.0; PAD]);
            scale_row(&mut row[..=n], big);
            r += 1;
        }
        for p in 0..k {
            let row = &mut self.a[r * w..(r + 1) * w];
            kinematic_row(&mut row[k..], nv, (jc, ldc, p), -inp.jc_dot_v[p]);
            r += 1;
        }
        for t in 0..m {
            let row = &mut self.a[r * w..(r + 1) * w];
            kinematic_row(&mut row[k..], nv, (jt, ldt, t), inp.u[t] - inp.jt_dot_v[t]);
            r += 1;
        }
        debug_assert_eq!(r, rows);
        for (p, o) in self.f_order.iter_mut().enumerate() {
            *o = p;
        }
    }

    /// Gaussian elimination of the `rows × n` system with scaled pivoting (candidates compared by
    /// `|a_ij|`, every row having been divided by its largest coefficient): first the `k` force
    /// columns with complete pivoting among the unactuated rows, the only rows with force terms (rows and
    /// force columns swapped in place, the column order kept in `f_order`), which stops when every remaining
    /// force entry is below [`FREE_TOL`] of the first force pivot (the remaining force columns are free:
    /// internal forces); then the `nv` columns of `q̈` with partial pivoting. Returns the number of force
    /// pivots, or `None` when a pivot is not finite or below `pivot_tol` of the largest so far, or the rows
    /// do not match the free columns.
    fn eliminate(&mut self, k: usize, n: usize, rows: usize, pivot_tol: f64) -> Option<usize> {
        let w = self.width;
        let force_rows = self.passive.len().min(rows);
        let mut max_pivot = 0.0f64;
        let mut first = 0.0f64;
        let mut nf = k;
        for j in 0..k {
            let (mut bi, mut bc, mut best) = (j, j, 0.0f64);
            let cand = self.a[j * w..force_rows.max(j) * w].chunks_exact(w);
            for (i, row) in cand.enumerate() {
                for (c, x) in row[j..k].iter().enumerate() {
                    let v = x.abs();
                    if v > best {
                        (bi, bc, best) = (j + i, j + c, v);
                    }
                }
            }
            if !best.is_finite() {
                return None;
            }
            if j == 0 {
                first = best;
            }
            if best <= FREE_TOL * first {
                nf = j;
                break;
            }
            if best < pivot_tol * max_pivot {
                return None;
            }
            max_pivot = max_pivot.max(best);
            if bc != j {
                for row in self.a[..force_rows * w].chunks_exact_mut(w) {
                    row.swap(j, bc);
                }
                self.f_order.swap(j, bc);
            }
            self.pivot_step(j, bi, j, n, force_rows);
        }
        if rows != nf + (n - k) {
            return None;
        }
        for c in k..n {
            let r = nf + (c - k);
            let (mut bi, mut best) = (r, 0.0f64);
            for (i, row) in self.a[r * w..rows * w].chunks_exact(w).enumerate() {
                let v = row[c].abs();
                if v > best {
                    (bi, best) = (r + i, v);
                }
            }
            if !best.is_finite() || best <= 0.0 || best < pivot_tol * max_pivot {
                return None;
            }
            max_pivot = max_pivot.max(best);
            self.pivot_step(r, bi, c, n, rows);
        }
        Some(nf)
    }

    /// Moves row `best` to row `r` and eliminates column `c` from rows `r + 1 .. rows`; keeps `1 / a_rc`
    /// in `recip[r]`.
    ///
    /// The update runs on whole blocks of [`LANES`] from the block that holds column `c + 1`. The entries
    /// it also writes left of `c + 1` in the rows below are dead (already eliminated columns, or the
    /// multiplier's column `c`): nothing reads them again.
    fn pivot_step(&mut self, r: usize, best: usize, c: usize, n: usize, rows: usize) {
        let w = self.width;
        let e = (n + 1).div_ceil(LANES) * LANES;
        let (head, rest) = self.a.split_at_mut((r + 1) * w);
        let pivot_row = &mut head[r * w..];
        if best != r {
            // Left of column c both rows are dead.
            let (b, o) = (c / LANES * LANES, (best - r - 1) * w);
            let (x, _) = pivot_row[b..e].as_chunks_mut::<LANES>();
            let (y, _) = rest[o + b..o + e].as_chunks_mut::<LANES>();
            x.swap_with_slice(y);
        }
        let inv = 1.0 / pivot_row[c];
        self.recip[r] = inv;
        let b = (c + 1) / LANES * LANES;
        let (pivot_blocks, _) = pivot_row[b..e].as_chunks::<LANES>();
        for row in rest[..(rows - r - 1) * w].chunks_exact_mut(w) {
            let l = row[c] * inv;
            if l != 0.0 {
                eliminate_row(row[b..e].as_chunks_mut::<LANES>().0, pivot_blocks, l);
            }
        }
    }

    /// Back substitution: the particular solution (free force columns 0) into `x`, and with one free column
    /// (`nf = k − 1`) the internal force (that column 1, `q̈` 0, the right-hand side 0) into `null`.
    fn back_substitute(&mut self, nf: usize, k: usize, n: usize) {
        let w = self.width;
        self.x[nf..k].fill(0.0);
        self.null[..n].fill(0.0);
        if nf < k {
            self.null[nf] = 1.0;
        }
        for c in (k..n).rev() {
            let r = nf + (c - k);
            let row = &self.a[r * w..r * w + n + 1];
            let mut s = row[n];
            for (&a, &x) in row[c + 1..n].iter().zip(&self.x[c + 1..n]) {
                s -= a * x;
            }
            self.x[c] = s * self.recip[r];
        }
        for j in (0..nf).rev() {
            let row = &self.a[j * w..j * w + n + 1];
            let (mut s, mut t) = (row[n], 0.0);
            for ((&a, &x), &y) in row[j + 1..n]
                .iter()
                .zip(&self.x[j + 1..n])
                .zip(&self.null[j + 1..n])
            {
                s -= a * x;
                t -= a * y;
            }
            self.x[j] = s * self.recip[j];
            self.null[j] = t * self.recip[j];
        }
    }
}

/// A force column whose largest remaining entry is below this fraction of the first force pivot is free
/// (an internal force) [-]. Structural zeros come out at rounding level (≈ 1e-16 of the entries); genuine
/// pivots of the two-foot contact lie above 1e-3 of the first (the foot separation in metres over the body's
/// size); between the two the route declines (the pivot test).
const FREE_TOL: f64 = 1e-10;

/// The `q̈` part of a contact or task row (`row` starts at the first `q̈` column; the force columns are
/// never read): row `i` of the column-major Jacobian `(j, ld, i)` with the joints' columns before the
/// base's, the right-hand side, [`PAD`] zeros; then scaled (`scale_row`).
fn kinematic_row(row: &mut [f64], nv: usize, (j, ld, i): (&[f64], usize, usize), rhs: f64) {
    let mut big = 0.0f64;
    let (joints, base) = row[..nv].split_at_mut(nv - BASE_DOFS);
    for (c, x) in joints.iter_mut().enumerate() {
        let v = j[(BASE_DOFS + c) * ld + i];
        *x = v;
        big = max_abs(big, v);
    }
    for (c, x) in base.iter_mut().enumerate() {
        let v = j[c * ld + i];
        *x = v;
        big = max_abs(big, v);
    }
    row[nv] = rhs;
    row[nv + 1..nv + 1 + PAD].copy_from_slice(&[0.0; PAD]);
    scale_row(&mut row[..=nv], big);
}

/// `max(b, |x|)`, passing over a NaN `x`.
#[inline]
fn max_abs(b: f64, x: f64) -> f64 {
    if x.abs() > b { x.abs() } else { b }
}

/// Divides a row (coefficients, then the right-hand side last) by its largest coefficient `big`, when that
/// is finite and not zero: the scaled pivoting of [`DirectSolve::eliminate`]. A NaN is passed over (by
/// [`max_abs`]); it reaches the solution, which is checked.
fn scale_row(row: &mut [f64], big: f64) {
    if big > 0.0 && big.is_finite() {
        let scale = 1.0 / big;
        for x in row {
            *x *= scale;
        }
    }
}

/// Zeros after each row's right-hand side, enough to complete its last block of [`LANES`] [-].
const PAD: usize = LANES - 1;

/// Velocities of the floating base, first in `v` and last among the system's `q̈` columns [-].
const BASE_DOFS: usize = 6;

/// Doubles per block of a row (two SSE2 or one AVX register) [-].
const LANES: usize = 4;

/// `x ← x − l y` block by block (equal lengths): one row's elimination step.
#[inline]
fn eliminate_row(x: &mut [[f64; LANES]], y: &[[f64; LANES]], l: f64) {
    for (a, b) in x.iter_mut().zip(y) {
        // Every load of the block before any store: the compiler then keeps it in vector registers.
        let (u, v) = (*a, *b);
        *a = std::array::from_fn(|t| u[t] - l * v[t]);
    }
}

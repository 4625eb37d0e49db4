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
//! That is `nv + k − (n_a − m)` equations in `nv + k` unknowns.
//!
//! **The first contact's force, by the base's linear rows.** The first three contact rows are a point's world
//! velocity, so their base-translation block `J_c[0..3, 0..3]` is `R_world_base`, and the base's three
//! linear rows of the dynamics, `A_{0..2} q̈ + h_{0..2} = B f_{0..2} + Σ_{p ≥ 3} J_c[p, 0..2]ᵀ f_p` with
//! `B = J_c[0..3, 0..3]ᵀ`, give `f_{0..2}` outright (Newton's law of the whole robot: it carries the weight and the momentum's rate).
//! Substituting it into the other unactuated rows removes the first three force columns with multipliers
//! `B⁻ᵀ J_c[0..3, i]`: no pivot search, and an orthogonal `B` that cannot lose precision. Single support is
//! then left with no force column at all, double support with the second foot's three. `B` is inverted
//! through its adjugate, and the route declines when `|det B|` is below `pivot_tol` of the cube of its largest
//! entry (an input whose first contact rows are not a point's).
//!
//! The elimination of what is left uses scaled pivoting (each row weighted by its largest coefficient) and
//! eliminates the force columns first, with complete pivoting among them, so that an internal force shows as
//! a force column with nothing left to pivot on (free: its particular value 0, and with it set to 1 and the
//! right-hand side 0 the back substitution gives `(Δf, q̈ = 0)`), then the `q̈` columns with partial
//! pivoting. Then `τ₀ = A_a q̈ + h_a − J_c,aᵀ f` (the actuated rows), and with an internal force
//! `τ = τ₀ + α z`, `f ← f + α Δf`, `α = −zᵀ τ₀ / zᵀ z`. About `(nv + k − 3)³ / 3` multiply-adds: no Cholesky of
//! `A`, no Gram matrix, no `Φ` and no pseudo-inverse.
//!
//! **Layout, for speed.** Rows are stored row-major, divided by their largest coefficient as they are written
//! (explicit scaling: the pivot search compares plain magnitudes), and padded to whole blocks of four
//! doubles, so that a row update runs block by block from the block that holds the pivot's next column (the
//! entries it also touches on the left are already eliminated and never read again). The `q̈` columns hold
//! the joints first and the base last: the base's rows of `A` are dense, and eliminating them last fills in
//! less (on the bench state, before the first contact's force was substituted, 185 instead of 255 block updates
//! in single support, 173 instead of 261 in double; with the substitution 170 and 158).
//!
//! **When it declines.** A small scaled pivot of the elimination (below `pivot_tol` of the largest)
//! means the tasks are nearly dependent (`J W` near singular, e.g. straight knees), where the projection
//! damps `Λ*`: the direct route then returns `false` and the caller takes the general route, which decides
//! between exact and damped. It also declines when the number of free force columns is not `n_a − m`, or
//! `n_a − m > 1` (the yaw robot's double support). The test `tests/direct_route.rs` compares both routes on
//! random states of three robots and checks, on sweeps to the straight knee, that the direct route declines
//! every state the general route damps.

use nalgebra::Vector3;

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
    /// Solution `[f; q̈]` of the eliminated system: the forces left after the substitution (in the pivoted
    /// column order), then `q̈` (joints first until [`DirectSolve::solve`] restores v's order).
    x: Vec<f64>,
    /// The internal force `[Δf; 0]` of the eliminated system when there is one (double support).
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
    /// The base's three linear rows, unscaled, in the layout of `a`: the sources of the first contact
    /// force's substitution (module docs).
    base_rows: Vec<f64>,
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
            base_rows: vec![0.0; REDUCED * width],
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
        if m > na
            || na - m > 1
            || self.passive.len() + na != nv
            || nv < BASE_DOFS
            || nv + k + 1 > self.width
        {
            return None;
        }
        // The first contact's force comes from the base's linear rows when there is a first contact and
        // those rows are unactuated (module docs); otherwise every force column is eliminated.
        let red = if k >= REDUCED && self.passive.starts_with(&[0, 1, 2]) {
            REDUCED
        } else {
            0
        };
        let binv = if red > 0 {
            base_inverse(inp, pivot_tol)?
        } else {
            [[0.0; 3]; 3]
        };
        let kr = k - red;
        let n = nv + kr;
        let internal = na - m;
        let rows = n - internal;
        self.assemble(inp, nv, red, &binv, rows);
        let nf = self.eliminate(kr, n, rows, self.passive.len() - red, pivot_tol)?;
        if kr - nf != internal {
            return None;
        }
        self.back_substitute(nf, kr, n);
        let (fr, q) = self.x[..n].split_at_mut(kr);
        // The q̈ columns hold the joints, then the base (`assemble`): back to the order of v.
        q.rotate_right(BASE_DOFS);
        // The forces in contact-row order: column p of the elimination holds force red + f_order[p].
        let (f, fnull) = self.forces[..2 * k].split_at_mut(k);
        for (p, &o) in self.f_order[..kr].iter().enumerate() {
            f[red + o] = fr[p];
            fnull[red + o] = self.null[p];
        }
        if red > 0 {
            // f_{0..2} = B⁻¹ (A_{0..2} q̈ + h_{0..2} − Σ_{p ≥ 3} J_c[p, 0..2]ᵀ f_p); the internal force's
            // likewise with q̈ = 0 and h = 0.
            let (mut s, mut t) = ([0.0; REDUCED], [0.0; REDUCED]);
            for i in 0..REDUCED {
                (s[i], t[i]) = dynamics_row(inp, nv, i, q, (&f[red..], &fnull[red..]), red);
            }
            for p in 0..REDUCED {
                f[p] = dot3(&binv[p], &s);
                fnull[p] = dot3(&binv[p], &t);
            }
        }
        // τ₀ from the actuated rows; with an internal force, its torque z = −J_c,aᵀ Δf is removed:
        // τ = τ₀ + α z with zᵀ τ = 0.
        let (mut zz, mut zt) = (0.0, 0.0);
        let tau_new = &mut self.tau[..na];
        let z_all = &mut self.z[..na];
        for ((t, zd), &d) in tau_new.iter_mut().zip(z_all.iter_mut()).zip(actuated) {
            let (s, z) = dynamics_row(inp, nv, d, q, (f, fnull), 0);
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
    /// coefficient: with `red = 3` the first contact's force substituted out of the unactuated rows by the
    /// base's linear rows (kept unscaled in `base_rows`; `binv = B⁻¹`), with `red = 0` every force column kept.
    fn assemble(
        &mut self,
        inp: &ProjectionInput<'_>,
        nv: usize,
        red: usize,
        binv: &[[f64; 3]; 3],
        rows: usize,
    ) {
        let (k, m) = (inp.k, inp.m);
        let kr = k - red;
        let n = nv + kr;
        let w = self.width;
        let e = blocks_end(n);
        let (ldc, ldt) = (inp.jc.nrows(), inp.jt.nrows());
        let (jc, jt) = (inp.jc.as_slice(), inp.jt.as_slice());
        // Columns: the forces left (contact rows red..k), then q̈ with the joints before the base (v's order
        // turned by BASE_DOFS): the elimination then fills in less (module docs). Only the unactuated rows
        // have f terms, and only they take part in the force pivots; the force columns of the other rows are
        // never read (nor written here).
        // In double support the first q̈ pivot's block updates reach back to the force columns of the rows
        // below: dead entries that hold rounding residuals (1e-20 to 5e-17 over 200k random double-support
        // ticks, measured), far from both overflow and the subnormals that would slow the arithmetic.
        // Each row is followed by PAD zeros: the block updates of `pivot_step` run into them.
        for (row, &d) in self.base_rows.chunks_exact_mut(w).zip(&self.passive[..red]) {
            passive_row(row, inp, d, red, nv);
        }
        let mut r = 0;
        for &d in &self.passive[red..] {
            let row = &mut self.a[r * w..(r + 1) * w];
            passive_row(row, inp, d, red, nv);
            if red > 0 {
                // Row d less l_i times base row i, l = B⁻ᵀ J_c[0..3, d]: its first three forces cancel.
                let g = &jc[d * ldc..d * ldc + REDUCED];
                let row_blocks = row[..e].as_chunks_mut::<LANES>().0;
                for (i, src) in self.base_rows.chunks_exact(w).enumerate() {
                    let l = g[0] * binv[0][i] + g[1] * binv[1][i] + g[2] * binv[2][i];
                    if l != 0.0 {
                        eliminate_row(row_blocks, src[..e].as_chunks::<LANES>().0, l);
                    }
                }
            }
            let big = row[..n].iter().fold(0.0, |b, &x| max_abs(b, x));
            scale_row(&mut row[..=n], big);
            r += 1;
        }
        for p in 0..k {
            let row = &mut self.a[r * w..(r + 1) * w];
            kinematic_row(&mut row[kr..], nv, (jc, ldc, p), -inp.jc_dot_v[p]);
            r += 1;
        }
        for t in 0..m {
            let row = &mut self.a[r * w..(r + 1) * w];
            kinematic_row(&mut row[kr..], nv, (jt, ldt, t), inp.u[t] - inp.jt_dot_v[t]);
            r += 1;
        }
        debug_assert_eq!(r, rows);
        for (p, o) in self.f_order.iter_mut().enumerate() {
            *o = p;
        }
    }

    /// Gaussian elimination of the `rows × n` system with scaled pivoting (candidates compared by
    /// `|a_ij|`, every row having been divided by its largest coefficient): first the `k` force
    /// columns with complete pivoting among the first `force_rows` rows (the unactuated ones), the only rows
    /// with force terms (rows and force columns swapped in place, the column order kept in `f_order`), which
    /// stops when every remaining force entry is below [`FREE_TOL`] of the first force pivot (the remaining force columns are free:
    /// internal forces); then the `nv` columns of `q̈` with partial pivoting. Returns the number of force
    /// pivots, or `None` when a pivot is not finite or below `pivot_tol` of the largest so far, or the rows
    /// do not match the free columns.
    fn eliminate(
        &mut self,
        k: usize,
        n: usize,
        rows: usize,
        force_rows: usize,
        pivot_tol: f64,
    ) -> Option<usize> {
        let w = self.width;
        let force_rows = force_rows.min(rows);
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
        let e = blocks_end(n);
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

/// Row `d` of the dynamics at `q̈`, with the forces of contact rows `p0..k` and the internal force's:
/// `(h_d + A_d q̈ − Σ_p J_c[p, d] f_p, −Σ_p J_c[p, d] Δf_p)`; the forces are given from row `p0` on.
// Left to the compiler it stays a call: 0.8k instructions a tick more (callgrind).
#[inline(always)]
fn dynamics_row(
    inp: &ProjectionInput<'_>,
    nv: usize,
    d: usize,
    qdd: &[f64],
    (f, fnull): (&[f64], &[f64]),
    p0: usize,
) -> (f64, f64) {
    let (ldm, ldc) = (inp.mass_matrix.nrows(), inp.jc.nrows());
    let (ma, jc) = (inp.mass_matrix.as_slice(), inp.jc.as_slice());
    // Row d of the symmetric A is its column d, contiguous.
    let mut s = inp.bias[d];
    for (&a, &x) in ma[d * ldm..d * ldm + nv].iter().zip(qdd) {
        s += a * x;
    }
    let mut z = 0.0;
    for ((&c, &fp), &dp) in jc[d * ldc + p0..d * ldc + inp.k].iter().zip(f).zip(fnull) {
        s -= c * fp;
        z -= c * dp;
    }
    (s, z)
}

/// Unactuated row `d` of the dynamics, unscaled, in the layout of the system (module docs): the forces of
/// contact rows `red..k` (`−J_c[p, d]`), `q̈` with the joints before the base (the order of
/// [`kinematic_row`]), the right-hand side `−h_d`, [`PAD`] zeros.
fn passive_row(row: &mut [f64], inp: &ProjectionInput<'_>, d: usize, red: usize, nv: usize) {
    let k = inp.k;
    let kr = k - red;
    let n = nv + kr;
    let (ldm, ldc) = (inp.mass_matrix.nrows(), inp.jc.nrows());
    let (ma, jc) = (inp.mass_matrix.as_slice(), inp.jc.as_slice());
    for (x, &c) in row[..kr].iter_mut().zip(&jc[d * ldc + red..d * ldc + k]) {
        *x = -c;
    }
    // Row d of the symmetric A is its column d, contiguous.
    let a_d = &ma[d * ldm..d * ldm + nv];
    let (joints, base) = row[kr..n].split_at_mut(nv - BASE_DOFS);
    joints.copy_from_slice(&a_d[BASE_DOFS..]);
    base.copy_from_slice(&a_d[..BASE_DOFS]);
    row[n] = -inp.bias[d];
    row[n + 1..n + 1 + PAD].copy_from_slice(&[0.0; PAD]);
}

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

/// `B⁻¹` of the first contact's base-translation block `B[i][p] = J_c[p, i]` (`i, p < 3`; module docs), by
/// its adjugate, as rows; `None` when `|det B|` is below `pivot_tol` of the cube of its largest entry, or not
/// finite.
fn base_inverse(inp: &ProjectionInput<'_>, pivot_tol: f64) -> Option<[[f64; 3]; 3]> {
    let (ldc, jc) = (inp.jc.nrows(), inp.jc.as_slice());
    // Row i of B is column i of J_c's first three rows, contiguous.
    let row = |i: usize| Vector3::new(jc[i * ldc], jc[i * ldc + 1], jc[i * ldc + 2]);
    let (r0, r1, r2) = (row(0), row(1), row(2));
    // B⁻¹ = [r1 × r2 | r2 × r0 | r0 × r1] / det, columns.
    let cols = [r1.cross(&r2), r2.cross(&r0), r0.cross(&r1)];
    let det = r0.dot(&cols[0]);
    let big = r0.amax().max(r1.amax()).max(r2.amax());
    if !det.is_finite() || det == 0.0 || det.abs() < pivot_tol * big * big * big {
        return None;
    }
    let inv = 1.0 / det;
    Some(std::array::from_fn(|p| {
        std::array::from_fn(|i| cols[i][p] * inv)
    }))
}

/// `a · b` of two 3-vectors.
#[inline]
fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Force columns substituted out by the base's linear rows: the first contact's three [-].
const REDUCED: usize = 3;

/// End of a row's last whole block of [`LANES`] for `n` unknowns (the coefficients and the right-hand side).
#[inline]
fn blocks_end(n: usize) -> usize {
    (n + 1).div_ceil(LANES) * LANES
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

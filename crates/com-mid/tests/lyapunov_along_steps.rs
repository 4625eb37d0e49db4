//! Lyapunov claims along simulated steps, and the hybrid blend of Eq. (38) against its two halves.
//!
//! - Algorithm 2 (smoothing): V_σ = σ²/2 of Eq. (35), as the controller sees it (s at the λ applied over the
//!   last tick), is accounted tick by tick over several steps: the law's λ update (Eq. 37) never raises it, the
//!   hold over a tick raises it by the plant's integration drift at most, a stance switch by the CoP's move
//!   at most, and a band clamp by no more than the band edge's λ gives; after the state reaches the manifold
//!   (the sliding regime) it stays bounded by its value there plus those allowances.
//! - The property tests draw their cases from a seeded runner and report what they discard (`Tally`; at most
//!   10 %, none today).
//! - Eq. (38): with η ≡ 0 the hybrid controller *is* the smoothing controller (same λ, same height, tick by
//!   tick); with η ≡ 1 its λ is the oscillation controller's λ of Eq. (25) wherever neither height is
//!   clamped to its band.

use biped_core::Side;
use com_mid::{
    HeightController, HybridController, HybridSettings, LateralSimSettings, LateralState,
    OscillationController, OscillationSettings, Sample, SmoothingController, SmoothingSettings,
    lyapunov_v_sigma, manifold_s, manifold_sigma, simulate,
};

#[path = "../src/tally.rs"]
mod tally;
use tally::Tally;

fn orbit() -> com_mid::NominalOrbit {
    LateralSimSettings::default()
        .orbit(Side::Left)
        .expect("valid orbit")
}

/// The orbit of the step a sample belongs to.
fn orbit_of(x: &Sample) -> com_mid::NominalOrbit {
    if x.side == Side::Left {
        orbit()
    } else {
        orbit().mirrored()
    }
}

/// V_σ = σ²/2 of Eq. (35), σ of Eq. (33) with s of Eq. (18) in magnitude `s_abs` and λ.
fn v_sigma_of(s_abs: f64, lambda: f64, set: &SmoothingSettings) -> f64 {
    let ln = orbit().lambda_n;
    lyapunov_v_sigma(manifold_sigma(s_abs, lambda, ln, set.alpha1, set.alpha2))
}

/// The plant's drift of s over one held tick `[m²]`: symplectic Euler with substep h conserves
/// q² − ẏ²/λ − h q ẏ exactly at constant λ (q = y − y_CoP), so s of Eq. (18) moves by h Δ(q ẏ); d(q ẏ)/dt =
/// ẏ² + λ q² varies by ≤ 2√λ dt ≈ 0.7 % over a tick, hence the bound 1.05 h dt (ẏ² + λ q²).
fn drift(x: LateralState, lambda: f64, sim: &LateralSimSettings) -> f64 {
    let h = sim.dt / sim.substeps as f64;
    1.05 * h * sim.dt * (x.ydot * x.ydot + lambda * x.y_rel * x.y_rel)
}

/// What one tick of a smoothing run does to V_σ, split as the tick is computed.
#[derive(Debug, Clone, Copy)]
struct TickBound {
    /// V_σ as the controller sees the tick: s at the state and the λ applied over the last tick (`diag.s`).
    before: f64,
    /// V_σ at the same state with the tick's new λ (after Eq. 37, or the band clamp).
    after_lambda: f64,
    /// The largest V_σ the hold over the tick (and a stance switch at its end) allows at the next tick.
    allowed_next: f64,
    /// The band clamp set this tick's λ.
    clamped: bool,
    /// The tick is the last of its step.
    switch: bool,
}

/// The per-tick accounting of V_σ along a smoothing record. For tick k, with λ_{k−1} the λ applied over the
/// previous tick (λ_n before the first) and λ_k the tick's:
/// - the λ update at fixed state, (x_k, λ_{k−1}) → (x_k, λ_k): Eq. (37) is a descent step on V_σ(λ), since
///   ∂σ/∂λ = 2X (X the tanh argument) and λ_k − λ_{k−1} = −β dt tanh X. Its second-order remainder is
///   ½ V_σ'' (β dt)² with V_σ'' = 4X² + σ σ'' ≤ 1.1 σ for |ẏ² − ẏ₀²|/λ² ≤ 7e-4 (ẏ ≤ 0.26 m/s, λ ≥ 7.4 s⁻²),
///   i.e. ≤ 0.03 of the first-order decrease 2σβ dt X tanh X: V_σ must not rise beyond rounding (1e-12);
/// - a band clamp replaces the law's λ by the band edge's, g/z_edge (z̈ held at 0): the test checks that the
///   tick's λ is one of the two, and bounds V_σ by the larger of their values (bounded separately, not by
///   Eq. 36: the band is not part of the paper's law);
/// - the hold over the tick, (x_k, λ_k) → (x_{k+1}, λ_k): s moves by the plant's [`drift`] only (Eq. 20 at
///   λ̇ = 0);
/// - a stance switch at the end of the tick moves the CoP by 2d: s in the new frame is
///   −s_old + 2y² − 2(ẏ² − ẏ₀²)/λ (exact: s_new + s_old = q_new² + q_old² − 2d² − 2(ẏ² − ẏ₀²)/λ), so |s| may
///   grow by |2y² − 2(ẏ² − ẏ₀²)/λ|, the one-tick overshoot of the switch condition, and λ must be continuous
///   (the height restarts at λ_b).
fn tick_bounds(
    rec: &[Sample],
    set: &SmoothingSettings,
    sim: &LateralSimSettings,
) -> Vec<TickBound> {
    let ln = orbit().lambda_n;
    let hs = set.height;
    let mut out = Vec::with_capacity(rec.len());
    for k in 0..rec.len() - 1 {
        let (x, next) = (&rec[k], &rec[k + 1]);
        let o = orbit_of(x);
        let l_prev = if k == 0 { ln } else { rec[k - 1].cmd.lambda };
        let l = x.cmd.lambda;
        let s_before = manifold_s(x.state, &o, l_prev);
        assert!(
            (s_before - x.diag.s).abs() <= 1e-12 * (1.0 + x.diag.s.abs()),
            "tick {k}: the controller's s {:e} is not s at the last tick's λ {s_before:e}",
            x.diag.s
        );
        let s_after = manifold_s(x.state, &o, l);
        let before = v_sigma_of(s_before, l_prev, set);
        let after_lambda = v_sigma_of(s_after, l, set);
        let clamped = x.diag.status.height_clamped;
        if clamped {
            let z_edge = if x.cmd.z > hs.z_nominal {
                hs.z_nominal + hs.band
            } else {
                hs.z_nominal - hs.band
            };
            assert!(
                (x.cmd.z - z_edge).abs() < 1e-12,
                "tick {k}: clamped at z = {}, not at the band edge {z_edge}",
                x.cmd.z
            );
            let dt = if k == 0 || rec[k - 1].step != x.step {
                0.0
            } else {
                x.t_step - rec[k - 1].t_step
            };
            let e2 = x.state.ydot * x.state.ydot - o.ydot0 * o.ydot0;
            let (lo, hi) = set.lambda_bounds();
            let l_law = (l_prev + set.lambda_dot(s_before, e2, l_prev, ln) * dt).clamp(lo, hi);
            let l_edge = hs.gravity / z_edge;
            assert!(
                (l - l_law).abs() < 1e-9 || (l - l_edge).abs() < 1e-9,
                "tick {k}: clamped λ = {l} is neither the law's {l_law} nor the band edge's {l_edge}"
            );
            let bound = before.max(v_sigma_of(manifold_s(x.state, &o, l_edge), l_edge, set));
            assert!(
                after_lambda <= bound * (1.0 + 1e-12) + 1e-300,
                "tick {k}: V_σ {after_lambda:e} after the clamp above its bound {bound:e}"
            );
        } else {
            assert!(
                after_lambda <= before * (1.0 + 1e-12) + 1e-300,
                "tick {k} (t = {}): the λ update of Eq. (37) raised V_σ from {before:e} to {after_lambda:e}",
                x.t
            );
        }
        let switch = next.step != x.step;
        let mut ds = drift(x.state, l, sim);
        if switch {
            let on = orbit_of(next);
            let e2 = next.state.ydot * next.state.ydot - on.ydot0 * on.ydot0;
            ds += (2.0 * next.y * next.y - 2.0 * e2 / l).abs();
        }
        let allowed_next = v_sigma_of(s_after.abs() + ds, l, set) * (1.0 + 1e-12) + 1e-300;
        let got = v_sigma_of(next.diag.s, l, set);
        assert!(
            got <= allowed_next,
            "tick {k} → {} (t = {}{}): V_σ {got:e} above the hold's bound {allowed_next:e} (from {after_lambda:e})",
            k + 1,
            next.t,
            if switch { ", stance switch" } else { "" }
        );
        out.push(TickBound {
            before,
            after_lambda,
            allowed_next,
            clamped,
            switch,
        });
    }
    out
}

/// A smoothing run of `steps` steps from the nominal start offset by (dy, dv), 20 substeps (h = 50 µs).
fn smoothing_run(
    dy: f64,
    dv: f64,
    steps: usize,
) -> (Vec<Sample>, SmoothingSettings, LateralSimSettings) {
    let set = SmoothingSettings::default();
    let sim = LateralSimSettings {
        substeps: 20,
        ..Default::default()
    };
    let mut c = SmoothingController::new(set).expect("valid");
    let o = orbit();
    let mut rec: Vec<Sample> = Vec::new();
    simulate(
        &mut c,
        &sim,
        LateralState::new(o.y0_rel + dy, o.ydot0 + dv),
        steps,
        &mut rec,
    )
    .expect("valid sim");
    (rec, set, sim)
}

/// Algorithm 2 along simulated steps from states within 1 cm and 6 cm/s of the nominal start, every tick of
/// every drawn case checked ([`tick_bounds`]): the law's λ update never raises V_σ, the hold raises it by the
/// plant's drift at most, a stance switch by the CoP's move at most, and a band clamp (about one drawn case in
/// six clamps somewhere: high-energy starts, where z̈ = λz − g runs the height into the band's lower edge and
/// the clamp raises λ to g/z_min, against the law) only by putting λ at the band edge's value. Net over each
/// step: V_σ(end) ≤ V_σ(start) + the tick allowances and the clamps' rises. No case is discarded. The case
/// proptest once shrank a failure to (a net rise at V_σ ≈ 1e-7, the plant's drift) runs first.
#[test]
fn alg2_v_sigma_does_not_increase_along_the_step() {
    const PAST_FAILURES: [(f64, f64); 1] = [(-0.003966119311398408, 0.023882408627904278)];
    let mut tally = Tally::new("alg2_v_sigma_does_not_increase_along_the_step");
    let (mut ticks, mut clamp_ticks, mut clamped_runs, mut switches) = (0, 0, 0, 0);
    let (mut worst_law, mut worst_hold, mut worst_clamp_rise) =
        (f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0f64);
    let (mut net_runs_down, mut net_steps) = (0, 0);
    for case in 0..PAST_FAILURES.len() + 64 {
        let (dy, dv) = match PAST_FAILURES.get(case) {
            Some(&c) => c,
            None => tally.draw(&(-0.01..0.01f64, -0.06..0.06f64)),
        };
        let (rec, set, sim) = smoothing_run(dy, dv, 2);
        let b = tick_bounds(&rec, &set, &sim);
        ticks += b.len();
        let any_clamp = b.iter().any(|t| t.clamped);
        clamped_runs += usize::from(any_clamp);
        for (k, t) in b.iter().enumerate() {
            if t.clamped {
                clamp_ticks += 1;
                worst_clamp_rise = worst_clamp_rise.max((t.after_lambda - t.before) / t.before);
            } else if t.before > 0.0 {
                worst_law = worst_law.max((t.after_lambda - t.before) / t.before);
            }
            switches += usize::from(t.switch);
            let got = if k + 1 < b.len() {
                b[k + 1].before
            } else {
                continue;
            };
            if !t.switch && t.allowed_next > t.after_lambda {
                worst_hold =
                    worst_hold.max((got - t.after_lambda) / (t.allowed_next - t.after_lambda));
            }
        }
        // Net over each step: the sum of what the ticks may add (hold, switch excluded, and clamps).
        let mut k0 = 0;
        while k0 < b.len() {
            let k1 = (k0..b.len()).find(|&k| b[k].switch).unwrap_or(b.len() - 1);
            let added: f64 = b[k0..k1]
                .iter()
                .map(|t| {
                    (t.allowed_next - t.after_lambda).max(0.0)
                        + (t.after_lambda - t.before).max(0.0)
                })
                .sum();
            let (first, last) = (b[k0].before, b[k1].before);
            assert!(
                last <= first + added,
                "step from tick {k0} to {k1} (from ({dy}, {dv})): V_σ(end) = {last:e} above V_σ(start) = {first:e} + {added:e}"
            );
            net_steps += 1;
            net_runs_down += usize::from(last < first);
            k0 = k1 + 1;
        }
    }
    tally.note(format!(
        "{ticks} ticks, {switches} stance switches, {clamp_ticks} clamped ticks in {clamped_runs} runs; \
         largest relative change of V_σ by the λ update {worst_law:.2e} (claim ≤ 1e-12), largest hold rise / \
         allowance {worst_hold:.3} (claim ≤ 1), largest relative rise at a clamp {worst_clamp_rise:.3} (bounded \
         by the band edge's V_σ); V_σ fell over {net_runs_down} of {net_steps} steps"
    ));
    tally.finish();
}

/// η of Eq. (38): 0 up to d_on, 1 from d_full, linear between (values exact up to rounding).
#[test]
fn eq38_eta_is_linear_between_the_two_distances() {
    let h = HybridSettings::default();
    let (a, b) = (h.eta_distance_on, h.eta_distance_full);
    for (d, want) in [
        (0.0, 0.0),
        (a, 0.0),
        (0.5 * (a + b), 0.5),
        (a + 0.25 * (b - a), 0.25),
        (b, 1.0),
        (10.0 * b, 1.0),
    ] {
        let got = h.eta(d);
        assert!(
            (got - want).abs() < 1e-12,
            "η({d}) = {got}, expected {want}"
        );
    }
}

/// Runs one controller through a recorded sequence of states (the same inputs for both routes).
fn replay(c: &mut dyn HeightController, inputs: &[Sample]) -> Vec<(f64, f64)> {
    c.start_step(&orbit());
    let mut prev_step = 0;
    inputs
        .iter()
        .map(|x| {
            let o = if x.side == Side::Left {
                orbit()
            } else {
                orbit().mirrored()
            };
            if x.step != prev_step {
                c.start_step(&o);
                prev_step = x.step;
            }
            let cmd = c.update(x.state, &o, x.t_step);
            (cmd.lambda, cmd.z)
        })
        .collect()
}

/// Inputs for the replays: a three-step simulation of the smoothing controller from a perturbed state.
fn inputs() -> Vec<Sample> {
    let o = orbit();
    let mut c = SmoothingController::new(SmoothingSettings::default()).expect("valid");
    let mut rec: Vec<Sample> = Vec::new();
    let x0 = LateralState::new(o.y0_rel + 0.008, o.ydot0 - 0.03);
    simulate(&mut c, &LateralSimSettings::default(), x0, 3, &mut rec).expect("valid sim");
    rec
}

/// Eq. (38) at η ≡ 0 (d_on beyond any distance reached): the blend is the smoothing law alone, so the hybrid
/// must reproduce the smoothing controller's λ and z tick for tick (same arithmetic: 1e-12).
#[test]
fn eq38_with_eta_zero_is_the_smoothing_controller() {
    let rec = inputs();
    let hs = HybridSettings {
        eta_distance_on: 1.0,
        eta_distance_full: 2.0,
        ..Default::default()
    };
    let mut h = HybridController::new(hs).expect("valid");
    let mut s = SmoothingController::new(hs.smoothing).expect("valid");
    let (a, b) = (replay(&mut h, &rec), replay(&mut s, &rec));
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(
            (x.0 - y.0).abs() < 1e-12 && (x.1 - y.1).abs() < 1e-12,
            "tick {k}: hybrid (λ, z) = {x:?}, smoothing {y:?}"
        );
    }
}

/// Eq. (38) at η ≡ 1 (d_full below any distance reached): λ is the oscillation controller's λ of Eq. (25),
/// with the same switching law, on every tick before the first height clamp of either (the hybrid realises
/// λ by z̈ = λ z − g, the oscillation controller by its sinusoid; λ agrees, z need not). Tolerance 1e-9: λ
/// goes through the height integrator's arithmetic.
#[test]
fn eq38_with_eta_one_takes_the_oscillation_lambda() {
    let rec = inputs();
    let hs = HybridSettings {
        eta_distance_on: 0.0,
        eta_distance_full: 1e-12,
        ..Default::default()
    };
    let mut h = HybridController::new(hs).expect("valid");
    let mut o = OscillationController::new(OscillationSettings::default()).expect("valid");
    let (a, b) = (replay(&mut h, &rec), replay(&mut o, &rec));
    let mut compared = 0;
    for (k, (x, y)) in a
        .iter()
        .zip(&b)
        .enumerate()
        .take_while(|(k, _)| rec[*k].step == 0)
    {
        assert!(
            (x.0 - y.0).abs() < 1e-9,
            "tick {k}: hybrid λ = {}, oscillation λ = {}",
            x.0,
            y.0
        );
        compared += 1;
    }
    assert!(compared > 100, "only {compared} ticks compared");
}

/// What the ticks `range` of a [`tick_bounds`] record may add to V_σ: the holds' and switches' allowances and
/// the clamps' rises (the law's own λ updates add nothing). With `switches_only`, the holds' drift is left
/// out (it oscillates: its per-tick bounds add up to far more than the drift of s over a step).
fn allowance(b: &[TickBound], range: std::ops::Range<usize>, switches_only: bool) -> f64 {
    b[range]
        .iter()
        .map(|t| {
            let hold = if t.switch || !switches_only {
                (t.allowed_next - t.after_lambda).max(0.0)
            } else {
                0.0
            };
            hold + (t.after_lambda - t.before).max(0.0)
        })
        .sum()
}

/// Algorithm 2 after the state reaches the manifold (the sliding regime), over six steps from the same
/// states as above. "Reached" is the first tick at which the controller's own s (at the λ applied over the
/// last tick, `diag.s`) changes sign: for this controller that is the first stance switch (the CoP moves
/// and s in the new frame is −s_old + 2y² − 2(ẏ² − ẏ₀²)/λ), or, rarely, a crossing within a step; the
/// one-step test above never looked beyond it. From there on:
/// - every tick keeps the per-tick bounds of [`tick_bounds`] (checked on all ticks of the run);
/// - V_σ stays bounded: V_σ(k) ≤ V_σ(reach) + what the ticks in between may add ([`allowance`]);
/// - for a run that converges (in the tube for the last two cycles or more), V_σ at the end is at most V_σ
///   where the converged cycles start plus the switches' and clamps' additions alone: within the steps the law
///   takes V_σ down by more than the plant's drift.
///
/// No case is discarded; a run that never reaches the manifold would be (counted; none does).
#[test]
fn alg2_v_sigma_stays_bounded_after_reaching_the_manifold() {
    let mut tally = Tally::new("alg2_v_sigma_stays_bounded_after_reaching_the_manifold");
    let steps = 6;
    let (mut ticks_after, mut within_step, mut converged, mut clamped_runs) = (0, 0, 0, 0);
    let (mut worst_bound, mut worst_conv, mut worst_decay) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..32 {
        let (dy, dv) = tally.draw(&(-0.01..0.01f64, -0.06..0.06f64));
        let (rec, set, sim) = smoothing_run(dy, dv, steps);
        let b = tick_bounds(&rec, &set, &sim);
        clamped_runs += usize::from(b.iter().any(|t| t.clamped));
        let Some(reach) =
            (1..b.len()).find(|&k| rec[k].diag.s.signum() != rec[k - 1].diag.s.signum())
        else {
            tally.discard("the controller's s never changed sign");
            continue;
        };
        within_step += usize::from(rec[reach].step == rec[reach - 1].step);
        let v_reach = b[reach].before;
        for k in reach + 1..b.len() {
            ticks_after += 1;
            let bound = v_reach + allowance(&b, reach..k, false);
            worst_bound = worst_bound.max((b[k].before - v_reach) / (bound - v_reach));
            assert!(
                b[k].before <= bound,
                "tick {k} (t = {}, from ({dy}, {dv})): V_σ = {:e} above V_σ(reach) = {v_reach:e} + allowances = {bound:e}",
                rec[k].t,
                b[k].before
            );
        }
        let mut c = SmoothingController::new(set).expect("valid");
        let o = orbit();
        let x0 = LateralState::new(o.y0_rel + dy, o.ydot0 + dv);
        let sum = simulate(&mut c, &sim, x0, steps, &mut ()).expect("valid sim");
        if let Some(cc) = sum.converged_cycle {
            converged += 1;
            let k0 = rec
                .iter()
                .position(|r| r.step == cc)
                .expect("the converged cycle was simulated");
            let last = b.len() - 1;
            let bound = b[k0].before + allowance(&b, k0..last, true);
            worst_conv = worst_conv.max(b[last].before / bound);
            worst_decay = worst_decay.max(b[last].before / b[k0].before.max(1e-300));
            assert!(
                b[last].before <= bound,
                "converged run from ({dy}, {dv}): V_σ(end) = {:e} above V_σ(cycle {cc}) = {:e} + switch/clamp \
                 additions = {bound:e}",
                b[last].before,
                b[k0].before
            );
        }
    }
    tally.note(format!(
        "{ticks_after} ticks checked after reaching ({within_step} runs reached within a step, the others at a \
         stance switch); {clamped_runs} runs clamp; largest (V_σ − V_σ(reach)) / allowance {worst_bound:.3} \
         (claim ≤ 1); {converged} runs converged: largest V_σ(end) / bound {worst_conv:.3} (claim ≤ 1), \
         largest V_σ(end) / V_σ(converged cycle) {worst_decay:.3}"
    ));
    assert!(
        ticks_after > 0,
        "no tick after reaching the manifold was checked"
    );
    tally.finish();
}

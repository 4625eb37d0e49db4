//! Lyapunov claims along simulated steps, and the hybrid blend of Eq. (38) against its two halves.
//!
//! - Algorithm 2 (smoothing): V_σ = σ²/2 of Eq. (35), evaluated at the state and the λ applied over each tick,
//!   does not increase along a step beyond the second-order error of a 1 ms tick.
//! - Eq. (38): with η ≡ 0 the hybrid controller *is* the smoothing controller (same λ, same height, tick by
//!   tick); with η ≡ 1 its λ is the oscillation controller's λ of Eq. (25) wherever neither height is
//!   clamped to its band.

use biped_core::Side;
use com_mid::{
    HeightController, HybridController, HybridSettings, LateralSimSettings, LateralState,
    OscillationController, OscillationSettings, Sample, SmoothingController, SmoothingSettings,
    lyapunov_v_sigma, manifold_s, manifold_sigma, simulate,
};
use proptest::prelude::*;

fn orbit() -> com_mid::NominalOrbit {
    LateralSimSettings::default()
        .orbit(Side::Left)
        .expect("valid orbit")
}

/// V_σ at tick `k` of a record: s of Eq. (18) at the state and the λ held over the tick, σ of Eq. (33).
fn v_sigma(x: &Sample, set: &SmoothingSettings, lambda_n: f64) -> f64 {
    let o = if x.side == Side::Left {
        orbit()
    } else {
        orbit().mirrored()
    };
    let s = manifold_s(x.state, &o, x.cmd.lambda);
    lyapunov_v_sigma(manifold_sigma(
        s,
        x.cmd.lambda,
        lambda_n,
        set.alpha1,
        set.alpha2,
    ))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Algorithm 2: along one simulated step from a state a few millimetres and centimetres per second off
    /// the nominal orbit, V_σ never rises by more than the discretisation allows, and ends the step below
    /// where it started. Per tick, λ moves by at most β dt = 0.1 s⁻² (Eq. 37 saturates at β); the change of
    /// V_σ is V̇_σ dt ≤ 0 plus a second-order remainder ≤ ½ |∂²V_σ/∂λ²| (β dt)², which at these states
    /// (σ ≤ 1, α₂ = 0.05, α₁ s ≤ 2e5 · 1e-3) is below 2e-3 · (β dt)²·(1 + σ); ticks where the band or the
    /// λ bounds clamp are excluded (the claim is for the unconstrained law). Observed: the largest rise per
    /// tick is ≈ 5e-6 against a tolerance ≥ 2e-5, and V_σ falls by 20–35 % over the step.
    #[test]
    fn alg2_v_sigma_does_not_increase_along_the_step(dy in -0.01..0.01f64, dv in -0.06..0.06f64) {
        let set = SmoothingSettings::default();
        let mut c = SmoothingController::new(set).expect("valid");
        let sim = LateralSimSettings { substeps: 20, ..Default::default() };
        let o = orbit();
        let x0 = LateralState::new(o.y0_rel + dy, o.ydot0 + dv);
        let mut rec: Vec<Sample> = Vec::new();
        simulate(&mut c, &sim, x0, 1, &mut rec).expect("valid sim");
        prop_assume!(rec.len() > 20 && rec.iter().all(|r| r.diag.status.is_nominal()));
        let step = set.beta * sim.dt;
        let mut worst: f64 = 0.0;
        for w in rec.windows(2) {
            let (a, b) = (v_sigma(&w[0], &set, o.lambda_n), v_sigma(&w[1], &set, o.lambda_n));
            let tol = 2e-3 * step * step * (1.0 + a.sqrt());
            worst = worst.max(b - a - tol);
            prop_assert!(b <= a + tol, "V_σ rose from {a:e} to {b:e} at t = {} (tolerance {tol:e})", w[1].t);
        }
        let (first, last) = (v_sigma(&rec[0], &set, o.lambda_n), v_sigma(&rec[rec.len() - 1], &set, o.lambda_n));
        // Net decrease, for states above the floor where the discrete law dithers: λ chatters by β dt around
        // its equilibrium, so σ cannot settle below ≈ α₂ (β dt)² = 5e-4, V_σ below ≈ 1.25e-7.
        if first > 1e-6 {
            prop_assert!(last < first, "V_σ(end) = {last:e} not below V_σ(start) = {first:e}");
        }
    }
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

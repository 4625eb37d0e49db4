//! Eq. (17) along the integrated trajectory of the lateral simulation at constant height.

use biped_core::Side;
use com_mid::{
    ControllerKind, ControllerSet, LateralSimSettings, LateralState, lipm_invariant, simulate,
};

/// Largest change of the invariant (17) within a step of the constant-height simulation.
fn invariant_drift(substeps: usize) -> f64 {
    let sim = LateralSimSettings {
        substeps,
        ..Default::default()
    };
    let o = sim.orbit(Side::Left).expect("orbit");
    let mut c = ControllerKind::Constant
        .build(&ControllerSet::default())
        .expect("valid");
    let mut rec = Vec::new();
    simulate(
        &mut c,
        &sim,
        LateralState::new(o.y0_rel + 0.01, o.ydot0 - 0.05),
        4,
        &mut rec,
    )
    .expect("sim");
    let mut worst: f64 = 0.0;
    for step in 0..4 {
        let inv: Vec<f64> = rec
            .iter()
            .filter(|s| s.step == step)
            .map(|s| lipm_invariant(s.state.y_rel, s.state.ydot, o.lambda_n))
            .collect();
        for v in &inv {
            worst = worst.max((v - inv[0]).abs());
        }
    }
    worst
}

#[test]
fn eq17_invariant_along_the_integrated_trajectory() {
    // Symplectic Euler keeps a modified invariant: the error is bounded by ≈ h |y ẏ| λ-terms, O(h).
    // With h = 0.25 ms, |y ẏ| ≤ 0.1 · 0.25: ≈ 1e-5 m²; the invariant itself is ≈ 7e-3 m².
    let d4 = invariant_drift(4);
    assert!(
        d4 < 1e-5,
        "invariant drift {d4} m² with 4 substeps, expected < 1e-5"
    );
    // Second route: the drift is first order in the substep, so 4× the substeps gives ≈ 4× less.
    let d16 = invariant_drift(16);
    let ratio = d4 / d16;
    assert!(
        (3.0..5.0).contains(&ratio),
        "drift ratio 4/16 substeps = {ratio}, expected ≈ 4 (O(h))"
    );
}

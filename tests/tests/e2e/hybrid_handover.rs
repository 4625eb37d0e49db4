//! Issue 14, item 2's coupling lever: after a large push the hybrid hands the step over to constant height
//! (`[height_controller.coupling] handover_m`), so that the foot placement recovers alone; with the handover
//! off the hybrid keeps modulating the height (negative control).

use e2e_tests::run_scenario_with;
use runner::record::TickRow;

/// The spread (max − min) of the commanded λ over the first step that starts after the push, from the end of
/// its continuity blend (0.15 s) to 10 ms before its touchdown `[1/s²]`, and the largest logged authority of
/// the height controller in that window.
fn lambda_spread_after_push(extra: &str) -> (f64, f64) {
    let sim = run_scenario_with("push_recovery", extra);
    assert!(sim.stop.is_none(), "fell: {:?}", sim.stop);
    let t_push = 3.0;
    let step = sim
        .steps
        .iter()
        .zip(sim.steps.iter().skip(1))
        .find(|(a, _)| a.t_end > t_push)
        .map(|(_, b)| *b)
        .expect("a step after the push");
    let window = |r: &&TickRow| r.t > step.t_start + 0.16 && r.t < step.t_end - 0.01;
    let l: Vec<f64> = sim.rows.iter().filter(window).map(|r| r.lambda).collect();
    assert!(l.len() > 50, "{} ticks in the window", l.len());
    let authority = sim
        .rows
        .iter()
        .filter(window)
        .map(|r| r.height_authority)
        .fold(f64::MIN, f64::max);
    let spread =
        l.iter().copied().fold(f64::MIN, f64::max) - l.iter().copied().fold(f64::MAX, f64::min);
    (spread, authority)
}

#[test]
fn after_a_large_push_the_hybrid_walks_the_step_at_constant_height() {
    // push_recovery's 4.2 N·s takes the state ≈ 70 mm from the orbit, beyond the default band's end (35 mm):
    // λ = g/z of the held height, constant to rounding.
    let (on, w_on) = lambda_spread_after_push("");
    assert!(on < 1e-9, "λ spread {on} 1/s² with the handover");
    assert_eq!(w_on, 0.0, "the step is handed over");
    // Negative control: the handover band moved out of reach, the hybrid modulates λ by its oscillation half
    // (|A| ω² / z ≈ 0.02 · 30 / 0.78 ≈ 0.8 1/s² peak to peak at least).
    let (off, w_off) =
        lambda_spread_after_push("[height_controller.coupling]\nhandover_m = [1.0, 1.0]\n");
    assert!(off > 0.3, "λ spread {off} 1/s² without the handover");
    assert_eq!(w_off, 1.0, "full authority without the handover");
}

//! Runs `scenarios/push_recovery.toml` (paper Fig. 12: 2100 N × 2 ms = 4.2 N·s on the right side of the torso
//! while stepping) through [`runner::run_scenario`], the code path of `cargo xtask run-scenario push_recovery`,
//! and asserts every expectation of its `[expect]` table (no fall; the lateral CoM state back in its ball
//! within 5 s, as `runner::summary::recovery_time` defines it).

#[test]
fn push_recovery_meets_its_expectations() {
    let s = e2e_tests::assert_scenario_meets_expectations("push_recovery");
    assert_eq!(
        s.pushes.len(),
        1,
        "one push in the scenario: {:?}",
        s.pushes
    );
    let p = &s.pushes[0];
    // 2100 N for 2 ms; 1e-9 covers the rounding of the product.
    assert!(
        (p.impulse_ns - 4.2).abs() < 1e-9,
        "impulse {} N·s, expected 4.2",
        p.impulse_ns
    );
    assert!(
        p.recovered && p.recovery_time_s.is_some_and(|t| t > 0.0),
        "recovered after a positive time: {p:?}"
    );
}

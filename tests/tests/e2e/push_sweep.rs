//! A small push sweep through the library the xtask uses (`runner::sweep::PushSweep`): two directions (0°,
//! forward, and 180°, backward), one phase (mid-swing), coarse bisection. Checks the output schema of
//! `push_sweep.json`, that a tiny push is always survived, that a huge one never is, and that each cell's
//! bracket is as narrow as the tolerance.

use com_mid::ControllerKind;
use runner::sweep::{PushSweep, PushSweepReport, PushSweepSettings, SweepError, SweepSearch};

#[test]
fn small_sweep_has_the_schema_and_brackets_between_tiny_and_huge_pushes() {
    let path = e2e_tests::repo_path("scenarios/stepping_in_place.toml");
    let scenario = runner::Scenario::load(&path).unwrap_or_else(|e| panic!("scenario: {e}"));
    // Short trials keep the test modest: push in the first left swing after 1.5 s, survive 2 s after it.
    // 80 N·s is far beyond what one step can capture (the point-foot bound is ≈ 55 N·s, docs/robustness.md);
    // 5 N·s tolerance: 1 + 4 bisection trials per cell, and 3 checks below the result.
    let settings = PushSweepSettings {
        directions: 2,
        phases: 1,
        push_after_s: 1.5,
        pilot_s: 3.0,
        settle_s: 2.0,
        max_impulse_ns: 80.0,
        tolerance_ns: 5.0,
        search: SweepSearch::Bisection,
        jitter_trials: 1,
        ..PushSweepSettings::default()
    };
    let sweep = PushSweep::new(
        &scenario,
        &path,
        Some(ControllerKind::Constant),
        settings.clone(),
    )
    .unwrap_or_else(|e| panic!("pilot: {e}"));
    let pilot = sweep.pilot();
    assert!(
        pilot.pushed_swing_start_s >= 1.5 && pilot.pushed_swing_end_s > pilot.pushed_swing_start_s,
        "pushed swing {pilot:?}"
    );
    // The trial's push: |F| Δt = J toward the direction, starting at the phase of the pushed swing, and the
    // run ends settle_s after it (exact up to float rounding of J/Δt·Δt and of cos/sin).
    let scn = sweep.trial_scenario(90.0, 0.5, 10.0);
    let p = &scn.pushes[0];
    let t_mid = 0.5 * (pilot.pushed_swing_start_s + pilot.pushed_swing_end_s);
    assert!(
        (p.impulse_ns() - 10.0).abs() < 1e-9,
        "impulse {}",
        p.impulse_ns()
    );
    assert!(
        p.force_n[0].abs() < 1e-9 && p.force_n[1] > 0.0 && p.force_n[2] == 0.0,
        "{p:?}"
    );
    assert!(
        (p.t_s - t_mid).abs() < 1e-12,
        "push at {} vs mid-swing {t_mid}",
        p.t_s
    );
    assert!(
        (scn.duration_s - (p.t_s + settings.settle_s)).abs() < 1e-12,
        "{}",
        scn.duration_s
    );
    assert_eq!(p.duration_s, settings.push_duration_s);
    let tiny = 0.1;
    for dir in [0.0, 180.0] {
        let o = sweep
            .trial(dir, 0.5, tiny)
            .unwrap_or_else(|e| panic!("trial: {e}"));
        assert!(
            o.survived,
            "a {tiny} N·s push at {dir}° must be survived: {o:?}"
        );
    }
    let report = sweep
        .run(&|_, _| {})
        .unwrap_or_else(|e| panic!("sweep: {e}"));
    // `--shard I/N`: two shards (cell 0 and cell 1) merged, in either order, are the whole sweep but for the
    // wall time (the sum of the shards'); one shard alone, or one shard twice, is refused.
    let shard = |i: usize| {
        sweep
            .run_shard(runner::shard::Shard { index: i, count: 2 }, &|_, _| {})
            .unwrap_or_else(|e| panic!("shard {i}: {e}"))
    };
    let (a, b) = (shard(0), shard(1));
    assert_eq!((a.results.len(), b.results.len(), a.cells), (1, 1, 2));
    let mut merged =
        PushSweepReport::merge(vec![b, a.clone()]).unwrap_or_else(|e| panic!("merge: {e}"));
    merged.wall_time_s = report.wall_time_s;
    assert_eq!(
        merged, report,
        "merged shards differ from the unsharded sweep"
    );
    for bad in [vec![a.clone()], vec![a.clone(), a]] {
        let e = PushSweepReport::merge(bad).expect_err("not the whole sweep");
        assert!(matches!(e, SweepError::Merge(_)), "{e}");
    }

    let dir = std::env::temp_dir().join(format!("push-sweep-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("push_sweep.json");
    report.write_json(&file).expect("writes");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).expect("reads")).expect("valid JSON");
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(json["controller"], "constant", "{json}");
    let mass = json["mass_kg"].as_f64().expect("mass_kg is a number");
    // docs/robot.md: 29.3 kg summed over the URDF's links; 1e-9 covers the summation.
    assert!((mass - 29.3).abs() < 1e-9, "mass {mass}");
    let results = json["results"].as_array().expect("results is an array");
    assert_eq!(results.len(), 2, "{results:?}");
    for (r, want_dir) in results.iter().zip([0.0, 180.0]) {
        let d = r["direction_deg"].as_f64().expect("direction_deg");
        let phase = r["phase"].as_f64().expect("phase");
        let j = r["max_impulse_ns"].as_f64().expect("max_impulse_ns");
        assert_eq!(d, want_dir, "{r}");
        assert_eq!(phase, 0.5, "one phase is mid-swing: {r}");
        // The huge push (the bisection's first trial, 80 N·s) fell; the answer lies above the tiny push.
        let fall = r["first_fall_ns"]
            .as_f64()
            .unwrap_or_else(|| panic!("80 N·s survived at {d}°: {r}"));
        assert!(
            j >= tiny && j < fall && fall - j <= settings.tolerance_ns + 1e-12,
            "{d}°: survived {j}, first fall {fall}, tolerance {}",
            settings.tolerance_ns
        );
        let robust = r["robust_impulse_ns"].as_f64().expect("robust_impulse_ns");
        assert!(
            (0.0..=j).contains(&robust),
            "{d}°: robust {robust} within [0, {j}]"
        );
        // The point-foot capture bound (docs/robustness.md): mid-swing (0.16 s) lies after the earliest
        // touchdown (0.4 × 0.33 s = 0.132 s), so it is the flat m ω √(l² − h²), with h the standing pose's hip
        // height from its geometry (0.80 cos 0.35 + 0.01 m, docs/robot.md; the sweep reads it off the plant);
        // 1e-9 covers the rounding.
        let bound = r["capture_bound_ns"].as_f64().expect("capture_bound_ns");
        let h = 0.80 * 0.35f64.cos() + 0.01;
        let flat = 29.3 * (9.81f64 / 0.78).sqrt() * (0.85f64 * 0.85 - h * h).sqrt();
        assert!((bound - flat).abs() < 1e-9, "{d}°: bound {bound} vs {flat}");
        let fraction = r["fraction_of_bound"].as_f64().expect("fraction_of_bound");
        assert!(
            (fraction - j / bound).abs() < 1e-12,
            "{d}°: fraction {fraction} vs {}",
            j / bound
        );
        let trials = r["trials"].as_u64().expect("trials");
        // 1 + log2(80 / 5) bisection trials, plus a check at ¼, ½, ¾ of the result when it is positive.
        assert_eq!(trials, if j > 0.0 { 8 } else { 5 }, "{r}");
    }
}

/// The upward scan (`SweepSearch::Scan`) of one cell (forward push, mid-swing) with an ensemble of 3: the grid
/// is climbed from its first point without a gap, every level before the last survived by majority and the
/// last fell, a level runs only the 2 or 3 trials that decide its majority, the result is the last survived
/// level, and re-running the first fall's ensemble repeats the fall (the trials are deterministic). A step of
/// 8 N·s keeps it to a few levels: the cell falls between 8 and 40 N·s (bisection above: 15–25 N·s).
#[test]
fn the_scan_climbs_the_grid_to_the_first_fall_of_a_cell() {
    let path = e2e_tests::repo_path("scenarios/stepping_in_place.toml");
    let scenario = runner::Scenario::load(&path).unwrap_or_else(|e| panic!("scenario: {e}"));
    let settings = PushSweepSettings {
        directions: 1,
        phases: 1,
        push_after_s: 1.5,
        pilot_s: 3.0,
        settle_s: 2.0,
        max_impulse_ns: 80.0,
        jitter_trials: 3,
        search: SweepSearch::Scan,
        scan_step_ns: Some(8.0),
        ..PushSweepSettings::default()
    };
    let sweep = PushSweep::new(&scenario, &path, Some(ControllerKind::Constant), settings)
        .unwrap_or_else(|e| panic!("pilot: {e}"));
    let report = sweep
        .run(&|_, _| {})
        .unwrap_or_else(|e| panic!("sweep: {e}"));
    assert_eq!(report.search, "scan");
    assert_eq!(report.scan_step_ns, Some(8.0));
    let r = &report.results[0];
    let curve = &r.curve;
    let fall = r
        .first_fall_ns
        .unwrap_or_else(|| panic!("80 N·s survived: {r:?}"));
    assert!((8.0..=40.0).contains(&fall), "first fall {fall}: {r:?}");
    for (k, level) in curve.iter().enumerate() {
        // k·8 N·s is exact in floating point.
        assert_eq!(level.impulse_ns, 8.0 * (k + 1) as f64, "{curve:?}");
        assert!((2..=3).contains(&level.trials), "{level:?}");
        let survived = 2 * level.survived >= level.trials;
        assert_eq!(survived, k + 1 < curve.len(), "level {k} of {curve:?}");
    }
    assert_eq!(curve.last().map(|l| l.impulse_ns), Some(fall));
    assert_eq!(r.max_impulse_ns, fall - 8.0);
    assert_eq!(r.robust_impulse_ns, r.max_impulse_ns);
    assert!(!r.non_monotone);
    assert_eq!(r.trials, curve.iter().map(|l| l.trials).sum::<usize>());
    let again = sweep
        .survives(0.0, 0.5, fall)
        .unwrap_or_else(|e| panic!("re-run: {e}"));
    assert!(!again, "the first fall at {fall} N·s survived when re-run");
}

/// The push-envelope levers in the closed loop, at the sweep's weakest cell before them (docs/robustness.md):
/// 270° (toward the stance foot) at phase 1/6 of the pushed swing, 12 N·s, with the sweep's default timing
/// (the pushed swing after 2 s). With the default levers the robot survives 3 s after the push. Negative
/// controls, each with one lever off: without step-timing adaptation the first step (held beside the stance
/// foot by the no-crossing rule) lasts its nominal 0.31 s, the wide second step comes too late and the robot
/// falls (measured: tilt 0.8 s after the push); without the return limit (`max_return_shift` = ∞), a 12 N·s
/// backward push (180°, same phase) ends in a fall: the unlimited return term adds ≈ 0.3 × the capture-point
/// error to a step the timing has already made early, the robot lands 0.23 s after lift-off 0.4 m behind and
/// 14 cm inside its stance foot, loses both contacts and tilts (measured 0.4 s after the push). Each falls well
/// within the 3 s the sweep waits, and the levers leave 6–13 N·s of margin in these cells (sweep: 18.8 and
/// 25.0 N·s), so the test does not sit on a knife's edge of the bisection.
#[test]
fn push_envelope_levers_catch_12_ns_where_each_lever_alone_is_missing() {
    let path = e2e_tests::repo_path("scenarios/stepping_in_place.toml");
    let scenario = runner::Scenario::load(&path).unwrap_or_else(|e| panic!("scenario: {e}"));
    let settings = PushSweepSettings {
        pilot_s: 3.0,
        ..PushSweepSettings::default()
    };
    let phase = 1.0 / 6.0;
    let sweep = |scn: &runner::Scenario| {
        PushSweep::new(scn, &path, Some(ControllerKind::Constant), settings.clone())
            .unwrap_or_else(|e| panic!("pilot: {e}"))
    };
    let push = |sweep: &PushSweep, dir: f64| {
        sweep
            .trial(dir, phase, 12.0)
            .unwrap_or_else(|e| panic!("trial: {e}"))
    };
    let trial = |scn: &runner::Scenario, dir: f64| push(&sweep(scn), dir);
    let with_levers = sweep(&scenario);
    for dir in [270.0, 180.0] {
        let o = push(&with_levers, dir);
        assert!(o.survived, "{dir}°, 12 N·s with the levers: {o:?}");
    }
    let mut no_timing = scenario.clone();
    no_timing.gait.timing.enabled = false;
    let o = trial(&no_timing, 270.0);
    assert!(
        !o.survived,
        "270°, 12 N·s without step-timing adaptation survived: {o:?}"
    );
    let mut no_return_limit = scenario.clone();
    no_return_limit.placement.max_return_shift = f64::INFINITY;
    let o = trial(&no_return_limit, 180.0);
    assert!(
        !o.survived,
        "180°, 12 N·s without the return limit survived: {o:?}"
    );
}

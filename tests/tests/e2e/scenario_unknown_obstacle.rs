//! Runs `scenarios/unknown_obstacle.toml` (paper Fig. 11b, taller: an 8 cm box the controller is not told
//! about, the default 6 cm swing apex): its `[expect]` table through [`runner::run_scenario`] (the code path
//! of `cargo xtask run-scenario unknown_obstacle`); from the same closed loop's step records, that the
//! first swing reaching the box is obstructed and steps over onto its top, clear of the edge; and, through
//! the obstacle sweep of `cargo xtask push-sweep --obstacle`, the 8 cm box at 7 positions of its near edge
//! over one step length, with the step-over reflex and without it (the swing before the reflex), and the
//! 3 cm box (met late in the swing, below the apex) at the same positions, with the step-over's lateral
//! re-placement and without it.

use runner::StepRecord;
use runner::closed_loop::ClosedLoop;
use runner::sweep::{ObstacleSweepSettings, obstacle_height_sweep};

#[test]
fn unknown_obstacle_meets_its_expectations() {
    e2e_tests::assert_scenario_meets_expectations("unknown_obstacle");
}

fn scenario() -> (runner::Scenario, std::path::PathBuf) {
    let path = e2e_tests::repo_path("scenarios/unknown_obstacle.toml");
    let s = runner::Scenario::load(&path).unwrap_or_else(|e| panic!("scenario: {e}"));
    (s, path)
}

#[test]
fn the_first_swing_reaching_the_box_steps_over_onto_its_top_clear_of_the_edge() {
    let (scenario, path) = scenario();
    let b = scenario.obstacles[0].clone();
    assert_eq!(b.yaw_rad, 0.0, "the test assumes an axis-aligned box");
    let (edge, h) = (b.position_m[0] - 0.5 * b.size_m[0], b.size_m[2]);
    assert!(h >= 0.08, "the issue's box: at least 8 cm, got {h}");
    let mut sim = ClosedLoop::new(&scenario, &path).unwrap_or_else(|e| panic!("setup: {e}"));
    sim.run(&mut |_| {});
    assert!(sim.stop.is_none(), "fell: {:?}", sim.stop);
    // The apex is 6 cm and the box 8 cm: every foot reaching the box must have been stopped by its face and
    // stepped over (at least one step-over per foot), and not many more (a reflex firing on flat ground or
    // on the top would show as more; the sweep's runs of this box took 2–4).
    let overs = sim.step_overs();
    assert!((2..=6).contains(&overs), "step-overs: {overs}");
    let on_box = |s: &StepRecord| {
        let [x, y] = s.p_world_touchdown;
        x >= edge && x <= edge + b.size_m[0] && y.abs() <= 0.5 * b.size_m[1]
    };
    let k = sim
        .steps
        .iter()
        .position(on_box)
        .unwrap_or_else(|| panic!("no touchdown on the box; steps: {:?}", sim.steps));
    // Clear of the edge: the ankle (the touchdown point) at least 3 cm beyond it, half the 6 cm foot, so the
    // heel is on the top (the reflex aims at 8 cm beyond the stopped foot, whose toe touched the face).
    let first = sim.steps[k];
    assert!(
        first.p_world_touchdown[0] >= edge + 0.03,
        "first touchdown on the box at x = {:.3} m, edge at {edge:.3} m",
        first.p_world_touchdown[0]
    );
    // Every later touchdown is on the box: the robot ends on it and never steps back down.
    let later: Vec<_> = sim.steps[k..].iter().filter(|s| !on_box(s)).collect();
    assert!(
        later.len() <= 1,
        "after the first touchdown on the box at most the trailing foot's one step short of the face: {later:?}"
    );
    let last = sim.steps.last().expect("steps");
    assert!(on_box(last), "last touchdown {last:?}");
    // The stance CoP height (constant controller: z_des − z_n, the ground low-passed with τ = 0.1 s) 0.3 s
    // (3τ: 5 % of the step up left, 4 mm of 8 cm) after the last touchdown that has 0.3 s of log after it sits
    // on the box's top; 1 cm covers that, the contact penetration and the passive foot's tilt.
    let t_end = sim.rows.last().map_or(0.0, |r| r.t);
    let settled = sim
        .steps
        .iter()
        .rev()
        .find(|s| s.t_end + 0.3 < t_end)
        .expect("a touchdown 0.3 s before the end");
    assert!(on_box(settled), "touchdown {settled:?}");
    let i = sim.rows.partition_point(|r| r.t <= settled.t_end + 0.3);
    let z_cop = sim.rows[i].z_des - scenario.walking.com_height_m;
    assert!(
        (z_cop - h).abs() < 0.01,
        "stance CoP height {z_cop:.4} m, top {h:.3} m"
    );
}

/// The 8 cm box at 7 near-edge positions over one step length (0, 1.7, …, 10.3 cm beyond the scenario's
/// edge), 7 runs in parallel per swing. The reflex steps onto it at all 7 (and at all 14 positions of the
/// sweep in docs/robustness.md; 6 of 7 before the lateral re-placement,
/// [`wbos_low::StepOverSettings::replace_lateral`]): the bound is the measured count, so a change that loses a
/// position fails here. Without the reflex (the swing of before, `lift = 0`) the toe catching the face ends
/// the swing on it, and the robot falls at every position: the negative control.
#[test]
fn the_8cm_box_at_seven_edge_positions_with_and_without_the_step_over() {
    let (scenario, path) = scenario();
    let settings = ObstacleSweepSettings {
        step_m: 0.08,
        max_height_m: 0.08,
        positions: 7,
        span_m: None,
    };
    let report = obstacle_height_sweep(&scenario, &path, None, &settings)
        .unwrap_or_else(|e| panic!("sweep: {e}"));
    assert_eq!(report.positions.len(), 7);
    let passed: Vec<f64> = report
        .positions
        .iter()
        .filter(|p| p.outcomes[0].passed)
        .map(|p| p.shift_m)
        .collect();
    for p in &report.positions {
        let o = &p.outcomes[0];
        // passed = no fall and both feet's last touchdowns on the top: check the parts agree.
        assert_eq!(o.passed, o.fall_reason.is_none() && o.ends_on_box, "{o:?}");
    }
    assert!(
        passed.len() >= 7,
        "8 cm box stepped onto at the shifts {passed:?} only: {:#?}",
        report.positions
    );

    let mut old = scenario.clone();
    old.swing.step_over.lift = 0.0;
    let before = obstacle_height_sweep(&old, &path, None, &settings)
        .unwrap_or_else(|e| panic!("sweep: {e}"));
    for p in &before.positions {
        let o = &p.outcomes[0];
        assert!(
            !o.passed && o.fall_reason.is_some() && o.step_overs == 0,
            "without the reflex at shift {:.3} m: {o:?}",
            p.shift_m
        );
    }
}

/// The shifts of the near edge `[m]` at which the sweep's only height was stepped onto.
fn passed_shifts(report: &runner::sweep::ObstacleSweepReport) -> Vec<f64> {
    let passed = report.positions.iter().filter(|p| p.outcomes[0].passed);
    passed.map(|p| p.shift_m).collect()
}

/// A 3 cm box (half the 6 cm apex) at the same 7 positions. Its face is met late in the swing, when the
/// foot comes down: the step-over then lands up to 0.1 s after the nominal step's end. With the lateral
/// re-placement for that late landing the robot steps onto it at 6 of the 7 (it falls at the shift 5.1 cm,
/// where the face is met so late that the swing lands short and the next one has a long step-over; 13 of the
/// sweep's 14 positions); without it the foot lands where the nominal placement aimed, laterally short of
/// the capture point that grew meanwhile, the next steps cross, and it passes at 3 of 7 (6 of 14). The bound
/// is the measured count with it, and the negative control must lose at least 2 positions: the re-placement
/// is what makes the difference, not a lucky geometry.
#[test]
fn the_3cm_box_at_seven_edge_positions_with_and_without_the_lateral_replacement() {
    let (mut scenario, path) = scenario();
    scenario.obstacles[0].size_m[2] = 0.03;
    let settings = ObstacleSweepSettings {
        step_m: 0.03,
        max_height_m: 0.03,
        positions: 7,
        span_m: None,
    };
    let sweep = |s: &runner::Scenario| {
        obstacle_height_sweep(s, &path, None, &settings).unwrap_or_else(|e| panic!("sweep: {e}"))
    };
    assert!(scenario.swing.step_over.replace_lateral, "the default");
    let with = passed_shifts(&sweep(&scenario));
    assert!(
        with.len() >= 6,
        "3 cm box stepped onto at the shifts {with:?} only"
    );
    let mut old = scenario.clone();
    old.swing.step_over.replace_lateral = false;
    let without = passed_shifts(&sweep(&old));
    assert!(
        without.len() + 2 <= with.len(),
        "without the re-placement at {without:?}, with it at {with:?}"
    );
}

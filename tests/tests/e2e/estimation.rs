//! Sensing and the kinematic-inertial estimator in the closed loop (`[sensing]`, `estimator = ...`):
//! the defaults change nothing, the estimator tracks the truth within bounds derived from its own
//! parameters and the gait, a filter without its kinematic correction does not, and `walk_forward` still
//! meets its expectations on the estimate with the goal's noisy sensors.

use runner::Scenario;
use runner::closed_loop::ClosedLoop;
use runner::estimation_error::{EstimationError, estimation_error, position_error};
use runner::stages::{Estimator, EstimatorKind, KinematicInertialSettings};

/// The rows of a run with the timing columns zeroed (wall time differs between any two runs).
fn rows_without_timing(lp: &ClosedLoop) -> Vec<runner::TickRow> {
    lp.rows
        .iter()
        .map(|r| runner::TickRow {
            controller_us: 0.0,
            plant_us: 0.0,
            ..*r
        })
        .collect()
}

/// The goal's noise (issue 15): encoders 1 mrad, gyro 0.01 rad/s, accelerometer 0.1 m/s², the joint
/// velocities differenced from the encoders.
fn goal_sensing(s: &mut Scenario) {
    s.estimator = EstimatorKind::KinematicInertial;
    s.sensing.encoder_noise_rad = 1e-3;
    s.sensing.gyro_noise_rad_s = 0.01;
    s.sensing.accel_noise_m_s2 = 0.1;
}

fn kinematic_inertial(s: &mut Scenario) {
    s.estimator = EstimatorKind::KinematicInertial;
}

/// Steps completed over the rows: lift-offs of either foot, for the random-walk bound.
fn steps(lp: &ClosedLoop) -> usize {
    lp.steps.len().max(1)
}

/// The horizontal position bound: each foot's contact re-anchors the estimate with the kinematic measurement's
/// accuracy σ_k (the filter's own parameter, 5 mm), and the anchors' errors add up as a random walk over
/// the steps; 3 σ_k √N is its 3-sigma envelope.
fn position_bound(lp: &ClosedLoop, sigma_k: f64) -> f64 {
    3.0 * sigma_k * (steps(lp) as f64).sqrt()
}

/// The tilt bound: the accelerometer takes the torso's horizontal acceleration a for tilt, a/g rad, which
/// the complementary filter passes above its corner k_p by k_p/ω at the gait's frequency ω = 2π/(2T)
/// (one sway per two steps). With the true acceleration's RMS from the log that is the RMS tilt error to
/// first order; twice it is the bound (the gait has harmonics above ω, passed less).
fn tilt_bound(lp: &ClosedLoop, step_time: f64) -> f64 {
    let dt = 1e-3;
    let a2: Vec<f64> = lp
        .rows
        .windows(2)
        .map(|w| {
            let ax = (w[1].base_true.v[0] - w[0].base_true.v[0]) / dt;
            let ay = (w[1].base_true.v[1] - w[0].base_true.v[1]) / dt;
            ax * ax + ay * ay
        })
        .collect();
    // The impacts' spikes would dominate a plain RMS, but each lasts a few milliseconds and turns the
    // estimate by k_p · (its duration) · a/g, well under a milliradian: the median of a² is the sway's, robust
    // to them.
    let mut sorted = a2.clone();
    sorted.sort_by(f64::total_cmp);
    let a_rms =
        sorted.get(sorted.len() / 2).copied().unwrap_or(0.0).sqrt() * std::f64::consts::SQRT_2;
    let kp = KinematicInertialSettings::default().attitude.kp;
    let omega = std::f64::consts::TAU / (2.0 * step_time);
    2.0 * (a_rms / 9.81) * (kp / omega)
}

fn report(name: &str, e: &EstimationError) {
    println!(
        "{name}: walked {:.2} m, position max {:.4} m (horizontal {:.4} m) final {:.4} m ({:.4} m/m, z {:.4} m), orientation rms {:.4} max {:.4} rad, tilt rms {:.4} max {:.4} rad, velocity rms {:.4} m/s",
        e.walked_m,
        e.position_max_m,
        e.horizontal_max_m,
        e.position_final_m,
        e.drift_per_metre,
        e.vertical_final_m,
        e.orientation_rms_rad,
        e.orientation_max_rad,
        e.tilt_rms_rad,
        e.tilt_max_rad,
        e.velocity_rms_mps
    );
}

/// An explicit `[sensing]` table at its defaults and `estimator = "ground_truth"` give the same run, row
/// for row, as a scenario without them (and the estimate columns equal the truth's).
#[test]
fn default_sensing_and_ground_truth_change_nothing() {
    let short = |s: &mut Scenario| s.duration_s = 3.0;
    let plain = e2e_tests::run_scenario_edited("walk_forward", "", short);
    let explicit = e2e_tests::run_scenario_edited(
        "walk_forward",
        "[sensing]\nseed = 1\nencoder_noise_rad = 0.0\ngyro_noise_rad_s = 0.0\ncontact = \"events\"\n",
        |s| {
            short(s);
            s.estimator = EstimatorKind::GroundTruth;
        },
    );
    assert!(plain.rows.len() > 2000, "ran {} ticks", plain.rows.len());
    assert_eq!(rows_without_timing(&plain), rows_without_timing(&explicit));
    for r in &plain.rows {
        assert_eq!(
            r.base_true, r.base_est,
            "ground truth is the truth at t = {}",
            r.t
        );
    }
    // Negative control: the comparison sees a change in the sensors (1 µrad of encoder noise).
    let noisy = e2e_tests::run_scenario_edited(
        "walk_forward",
        "[sensing]\nencoder_noise_rad = 1e-6\n",
        short,
    );
    assert_ne!(rows_without_timing(&plain), rows_without_timing(&noisy));
}

/// With perfect sensors the kinematic-inertial estimator walks `walk_forward` to its expectations and its
/// torso's horizontal position stays within the random-walk bound of its kinematic anchors, its tilt within
/// the complementary filter's first-order bound. (The vertical estimate is bounded by
/// `the_ground_prior_holds_the_vertical_estimate_on_walk_forward`.)
#[test]
fn perfect_sensors_track_the_truth_on_walk_forward() {
    let lp = e2e_tests::run_scenario_edited("walk_forward", "", kinematic_inertial);
    let e = estimation_error(&lp.rows);
    report("perfect", &e);
    let s = lp.summary();
    assert!(s.all_ok(), "{}", runner::summary_table(&s));
    let sigma_k = KinematicInertialSettings::default().sigma_kin;
    let bound = position_bound(&lp, sigma_k);
    assert!(
        e.horizontal_max_m < bound,
        "horizontal error {} m > bound {bound} m",
        e.horizontal_max_m
    );
    let tilt = tilt_bound(&lp, 0.33);
    assert!(
        e.tilt_rms_rad < tilt,
        "tilt rms {} rad > bound {tilt} rad",
        e.tilt_rms_rad
    );
}

/// With the goal's noisy sensors `walk_forward` still meets every expectation, and the horizontal estimate
/// stays within a looser bound: the encoders' noise adds to the kinematic measurement ≈ 0.8 m · 1 mrad · √3 per
/// tick in quadrature to σ_k; the gyro and accelerometer noise add white tilt noise of standard deviation
/// σ_g √(dt / 2k_p) + (σ_a/g) √(k_p dt / 2) (the first-order filter's response to white noise), and the
/// unobservable yaw a random walk σ_g √(dt t) — both a fraction of a milliradian, allowed as 2 mrad.
#[test]
fn goal_noise_walks_walk_forward_within_a_looser_bound() {
    let lp = e2e_tests::run_scenario_edited("walk_forward", "", goal_sensing);
    let e = estimation_error(&lp.rows);
    report("goal noise", &e);
    let s = lp.summary();
    assert!(s.all_ok(), "{}", runner::summary_table(&s));
    let sigma_k = KinematicInertialSettings::default().sigma_kin;
    let sigma = (sigma_k.powi(2) + (0.8 * 1e-3 * 3f64.sqrt()).powi(2)).sqrt();
    let bound = position_bound(&lp, sigma);
    assert!(
        e.horizontal_max_m < bound,
        "horizontal error {} m > bound {bound} m",
        e.horizontal_max_m
    );
    let tilt = tilt_bound(&lp, 0.33) + 2e-3;
    assert!(
        e.tilt_rms_rad < tilt,
        "tilt rms {} rad > bound {tilt} rad",
        e.tilt_rms_rad
    );
}

/// Negative control: the same filter without its kinematic correction (the accelerometer integrated
/// alone) leaves the position bound within the run — the bound detects a missing correction.
#[test]
fn without_the_kinematic_correction_the_position_drifts_past_the_bound() {
    let path = e2e_tests::repo_path("scenarios/walk_forward.toml");
    let mut s = Scenario::load(&path).expect("scenario");
    kinematic_inertial(&mut s);
    let mut lp = ClosedLoop::new(&s, &path).expect("setup");
    match lp.estimator_mut() {
        Estimator::KinematicInertial(k) => k.set_settings(KinematicInertialSettings {
            kinematic_correction: false,
            ..KinematicInertialSettings::default()
        }),
        Estimator::GroundTruth(_) => {
            panic!("the scenario asks for the kinematic-inertial estimator")
        }
    }
    lp.run(&mut |_| {});
    let e = estimation_error(&lp.rows);
    report("no kinematic correction", &e);
    let bound = position_bound(&lp, KinematicInertialSettings::default().sigma_kin);
    assert!(
        e.horizontal_max_m > bound,
        "horizontal error {} m within bound {bound} m",
        e.horizontal_max_m
    );
}

/// `scenarios/<name>.toml` edited by `edit`, with the kinematic-inertial estimator's settings `settings`,
/// run to its end.
fn run_with_settings(
    name: &str,
    edit: impl FnOnce(&mut Scenario),
    settings: KinematicInertialSettings,
) -> ClosedLoop {
    let path = e2e_tests::repo_path(&format!("scenarios/{name}.toml"));
    let mut s = Scenario::load(&path).expect("scenario");
    edit(&mut s);
    let mut lp = ClosedLoop::new(&s, &path).expect("setup");
    match lp.estimator_mut() {
        Estimator::KinematicInertial(k) => k.set_settings(settings),
        Estimator::GroundTruth(_) => {
            panic!("the scenario asks for the kinematic-inertial estimator")
        }
    }
    lp.run(&mut |_| {});
    lp
}

/// The settings without the flat-ground prior (the anchors' heights from the kinematics alone).
fn without_ground_prior() -> KinematicInertialSettings {
    KinematicInertialSettings {
        ground_prior_sigma_m: None,
        ..KinematicInertialSettings::default()
    }
}

/// Largest |estimated − true| torso height over the run `[m]`.
fn vertical_max(lp: &ClosedLoop) -> f64 {
    lp.rows
        .iter()
        .map(|r| position_error(r)[2].abs())
        .fold(0.0, f64::max)
}

/// With the flat-ground prior on the anchors' heights (the default) the vertical estimate over
/// `walk_forward` with the goal's noise stays within the random-walk bound of the anchors, 3 σ √N — the
/// same envelope the horizontal position is held to: the prior removes the systematic part (each new
/// anchor is fused with the last one's height instead of inheriting the torso's error), and what remains
/// is the anchors' random error. Negative control: without the prior the anchors carry the contact's
/// sinking step after step and the same bound is exceeded within the run.
#[test]
fn the_ground_prior_holds_the_vertical_estimate_on_walk_forward() {
    let sigma_k = KinematicInertialSettings::default().sigma_kin;
    let sigma = (sigma_k.powi(2) + (0.8 * 1e-3 * 3f64.sqrt()).powi(2)).sqrt();
    let lp = run_with_settings(
        "walk_forward",
        goal_sensing,
        KinematicInertialSettings::default(),
    );
    let e = estimation_error(&lp.rows);
    report("goal noise, ground prior", &e);
    let s = lp.summary();
    assert!(s.all_ok(), "{}", runner::summary_table(&s));
    let bound = position_bound(&lp, sigma);
    let z_max = vertical_max(&lp);
    assert!(z_max < bound, "vertical error {z_max} m > bound {bound} m");

    let off = run_with_settings("walk_forward", goal_sensing, without_ground_prior());
    report("goal noise, no ground prior", &estimation_error(&off.rows));
    let bound_off = position_bound(&off, sigma);
    let z_max_off = vertical_max(&off);
    assert!(
        z_max_off > bound_off,
        "without the prior the vertical error {z_max_off} m stays within {bound_off} m"
    );
}

/// The vertical drift per metre walked with and without the flat-ground prior (docs/estimation.md).
#[test]
#[ignore = "measurement, minutes"]
fn measure_vertical_drift() {
    for name in ["walk_forward", "indoor_walk"] {
        for (label, edit) in [
            ("perfect", kinematic_inertial as fn(&mut Scenario)),
            ("goal noise", goal_sensing),
        ] {
            for (prior, settings) in [
                ("prior", KinematicInertialSettings::default()),
                ("no prior", without_ground_prior()),
            ] {
                let lp = run_with_settings(name, edit, settings);
                let e = estimation_error(&lp.rows);
                let s = lp.summary();
                println!(
                    "{name} {label} {prior}: ok {} fell {} walked {:.2} m, z final {:+.4} m ({:+.5} m/m), z max {:.4} m, horizontal max {:.4} m",
                    s.all_ok(),
                    s.fell,
                    e.walked_m,
                    e.vertical_final_m,
                    e.vertical_final_m / e.walked_m.max(1e-2),
                    vertical_max(&lp),
                    e.horizontal_max_m
                );
            }
        }
    }
}

/// One measured run: its estimation error, whether it met its expectations, the controller's mean time per
/// tick.
fn measure(name: &str, label: &str, edit: impl FnOnce(&mut Scenario)) -> bool {
    let lp = e2e_tests::run_scenario_edited(name, "", edit);
    let e = estimation_error(&lp.rows);
    let s = lp.summary();
    report(
        &format!(
            "{name} {label}: ok {} fell {}, controller {:.1} µs/tick",
            s.all_ok(),
            s.fell,
            s.mean_controller_us
        ),
        &e,
    );
    s.all_ok()
}

/// The figures of docs/estimation.md (run by hand: `cargo test -p e2e-tests --test estimation -- --ignored
/// --nocapture`): the estimator's error on walk_forward and indoor_walk, perfect and with the goal's noise,
/// and the controller's time per tick with each estimator.
#[test]
#[ignore = "measurement, minutes"]
fn measure_estimation_errors() {
    for name in ["walk_forward", "indoor_walk"] {
        measure(name, "ground_truth", |_| {});
        measure(name, "kinematic_inertial perfect", kinematic_inertial);
        measure(name, "kinematic_inertial goal noise", goal_sensing);
    }
}

/// The largest encoder noise at which walk_forward still passes (gyro and accelerometer at the goal's).
#[test]
#[ignore = "measurement, minutes"]
fn measure_encoder_noise_sweep() {
    for enc in [2e-3, 5e-3, 1e-2] {
        for seed in [1, 2] {
            measure("walk_forward", &format!("encoder {enc} seed {seed}"), |s| {
                goal_sensing(s);
                s.sensing.encoder_noise_rad = enc;
                s.sensing.seed = seed;
            });
        }
    }
}

/// The largest gyro noise at which walk_forward still passes (encoders and accelerometer at the goal's).
#[test]
#[ignore = "measurement, minutes"]
fn measure_gyro_noise_sweep() {
    for gyro in [0.03, 0.1, 0.3] {
        for seed in [1, 2] {
            measure("walk_forward", &format!("gyro {gyro} seed {seed}"), |s| {
                goal_sensing(s);
                s.sensing.gyro_noise_rad_s = gyro;
                s.sensing.seed = seed;
            });
        }
    }
}

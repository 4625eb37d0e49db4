//! Issue 21: the record stage streams `log.csv` as the run goes. The streamed file must be the file the
//! whole-log writer of before the issue produced from the kept rows, byte for byte; the `run-scenario` path
//! (rows not kept) must give the same log (but for the wall-time columns, which differ run to run) and the
//! same summary statistics; `--log-rate` keeps every n-th of those rows; `--no-log` writes none; a log rate
//! that does not divide the control rate is an error that says so.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use runner::closed_loop::ClosedLoop;
use runner::{LogFormat, LogSettings, TickRow};

/// `stepping_in_place` shortened to 2 s (five steps after the 0.3 s stand), as a file in `dir`.
fn short_scenario(dir: &Path) -> (PathBuf, runner::Scenario) {
    let text = std::fs::read_to_string(e2e_tests::repo_path("scenarios/stepping_in_place.toml"))
        .expect("scenario file")
        .replace("duration_s = 20.0", "duration_s = 2.0");
    assert!(text.contains("duration_s = 2.0"), "duration edited");
    let path = dir.join("stepping_short.toml");
    std::fs::write(&path, text).expect("scenario written");
    let s = runner::Scenario::load(&path).unwrap_or_else(|e| panic!("scenario: {e}"));
    (path, s)
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("e2e-streamed-log-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// The whole-log writer as it was before issue 21 (runner's `record::write_csv` at 0da3c92, copied
/// unchanged but for returning the text): the independent route to the bytes the streamed log must have.
fn csv_of_before(rows: &[TickRow], joints: &[String]) -> String {
    let header = runner::record::csv_header(joints);
    let mut out = String::with_capacity(rows.len() * 400 + header.len() + 1);
    out.push_str(&header);
    out.push('\n');
    for r in rows {
        let mut fields: Vec<f64> = Vec::with_capacity(40);
        fields.push(r.t);
        fields.extend_from_slice(&r.p_world_com);
        fields.extend_from_slice(&r.v_world_com);
        fields.extend_from_slice(&[r.z_des, r.lambda, r.s, r.v_lyap, r.y_rel]);
        fields.extend_from_slice(&r.p_world_cop);
        let head = fields
            .iter()
            .map(|v| format!("{v:.6}"))
            .collect::<Vec<_>>()
            .join(",");
        let _ = write!(
            out,
            "{head},{},{},{},{:.3},{:.3}",
            r.support.name(),
            u8::from(r.contact[0]),
            u8::from(r.contact[1]),
            r.f_normal[0],
            r.f_normal[1]
        );
        for v in r
            .tau
            .iter()
            .chain(&r.task_err)
            .chain(&r.p_world_swing_target)
            .chain(&r.rpy_torso)
        {
            let _ = write!(out, ",{v:.6}");
        }
        let _ = write!(
            out,
            ",{:.6},{},{:.2},{:.2},{:.6},{:.6},{},{:.6},{:.3}",
            r.heading_plan,
            u8::from(r.replanned),
            r.controller_us,
            r.plant_us,
            r.zddot_des,
            r.eta,
            u8::from(r.height_limited),
            r.zdot_des,
            r.height_authority
        );
        for b in [&r.base_true, &r.base_est] {
            for v in b.p.iter().chain(&b.rpy).chain(&b.v) {
                let _ = write!(out, ",{v:.6}");
            }
        }
        out.push('\n');
    }
    out
}

/// The run with its rows kept and `log.csv` streamed into `out` at the same time.
fn kept_and_streamed(path: &Path, s: &runner::Scenario, out: &Path) -> ClosedLoop {
    let mut sim = ClosedLoop::new(s, path).unwrap_or_else(|e| panic!("setup: {e}"));
    runner::log_files::attach(&mut sim, &LogSettings::default(), out)
        .unwrap_or_else(|e| panic!("log: {e}"));
    sim.run(&mut |_| {});
    sim.record.finish().unwrap_or_else(|e| panic!("log: {e}"));
    sim
}

/// The lines of a log with the wall-time columns (`controller_us`, `plant_us`: timings of this machine at
/// this moment) blanked: what two runs of the same scenario must agree on.
fn without_wall_times(csv: &str) -> Vec<String> {
    let header: Vec<&str> = csv.lines().next().unwrap_or_default().split(',').collect();
    let timing: Vec<usize> = ["controller_us", "plant_us"]
        .iter()
        .map(|c| header.iter().position(|h| h == c).expect("timing column"))
        .collect();
    csv.lines()
        .map(|l| {
            l.split(',')
                .enumerate()
                .map(|(k, f)| if timing.contains(&k) { "" } else { f })
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}

/// The summary as JSON without what depends on the wall clock (wall and tick times, the realtime factor).
fn summary_without_wall_times(s: &runner::Summary) -> serde_json::Value {
    let mut v = serde_json::to_value(s).expect("summary serializes");
    let obj = v.as_object_mut().expect("an object");
    for k in [
        "wall_time_s",
        "realtime_factor",
        "max_tick_us",
        "mean_tick_us",
        "mean_controller_us",
        "mean_plant_us",
    ] {
        assert!(obj.remove(k).is_some(), "summary has `{k}`");
    }
    v
}

/// The streamed `log.csv` of a run is, byte for byte, what the writer of before issue 21 makes of the same
/// run's kept rows (the same rows, so the wall-time columns agree too). Not vacuous: the log has a header
/// and one line per tick of the 2 s run, and steps happened in it.
#[test]
fn the_streamed_csv_is_the_whole_log_writers_byte_for_byte() {
    let dir = temp_dir("bytes");
    let (path, s) = short_scenario(&dir);
    let sim = kept_and_streamed(&path, &s, &dir);
    let streamed = std::fs::read(dir.join("log.csv")).expect("log.csv streamed");
    let golden = csv_of_before(&sim.rows, &sim.actuated_joint_names());
    assert_eq!(sim.rows.len(), 2000, "one row per tick of 2 s");
    assert!(
        sim.steps.len() >= 4,
        "it stepped: {} steps",
        sim.steps.len()
    );
    assert_eq!(golden.lines().count(), 2001);
    if streamed != golden.as_bytes() {
        let text = String::from_utf8_lossy(&streamed);
        let first = text
            .lines()
            .zip(golden.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(0);
        panic!(
            "streamed log differs from the golden ({} vs {} bytes), first at line {first}:\n{}\n{}",
            streamed.len(),
            golden.len(),
            text.lines().nth(first).unwrap_or_default(),
            golden.lines().nth(first).unwrap_or_default()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `run_scenario` (rows not kept: streamed log, summary from running statistics, plots from the decimated
/// copy) gives the log of the run with its rows kept, but for the wall times, and the summary computed from
/// every kept row, to the bit. At `--log-rate 100` the log holds every 10th of those lines (the first
/// included); `--no-log` writes no log but the other outputs.
#[test]
fn run_scenario_streams_the_same_log_summary_and_rate_decimated_logs() {
    let dir = temp_dir("paths");
    let (path, s) = short_scenario(&dir);
    let kept_dir = dir.join("kept");
    let kept = kept_and_streamed(&path, &s, &kept_dir);
    let kept_csv = std::fs::read_to_string(kept_dir.join("log.csv")).expect("kept log");
    let kept_summary = runner::summary::summarize(runner::RunFacts {
        scenario: &s,
        controller: kept.controller_name(),
        fall_reason: None,
        rows: &kept.rows,
        ticks: None,
        steps: &kept.steps,
        wall_time_s: kept.wall_time_s,
        controller_faults: kept.controller_faults,
        sim_time_s: kept.sim_time(),
        replans: &kept.replans,
        inflation_radius_m: None,
    });
    let full = runner::run_scenario(&path, &s, &dir.join("full"), &mut |_| {})
        .unwrap_or_else(|e| panic!("run: {e}"));
    let full_csv = std::fs::read_to_string(&full.files.log).expect("streamed log");
    assert_eq!(without_wall_times(&full_csv), without_wall_times(&kept_csv));
    assert_eq!(
        summary_without_wall_times(&full.summary),
        summary_without_wall_times(&kept_summary)
    );
    assert_eq!(full.files.plots.len(), 7, "every plot drawn");

    let rate = LogSettings {
        rate_hz: 100.0,
        ..LogSettings::default()
    };
    let r100 = runner::run_scenario_logged(&path, &s, &dir.join("r100"), &rate, &mut |_| {})
        .unwrap_or_else(|e| panic!("run: {e}"));
    let r100_csv = std::fs::read_to_string(&r100.files.log).expect("100 Hz log");
    let every10: Vec<String> = without_wall_times(&kept_csv)
        .into_iter()
        .enumerate()
        .filter(|(k, _)| *k == 0 || (k - 1) % 10 == 0)
        .map(|(_, l)| l)
        .collect();
    assert_eq!(every10.len(), 201, "header + 200 rows");
    assert_eq!(without_wall_times(&r100_csv), every10);
    assert_eq!(
        summary_without_wall_times(&r100.summary),
        summary_without_wall_times(&kept_summary),
        "the log rate does not change the summary"
    );

    let none = LogSettings {
        format: LogFormat::None,
        ..LogSettings::default()
    };
    let out = dir.join("none");
    let r = runner::run_scenario_logged(&path, &s, &out, &none, &mut |_| {})
        .unwrap_or_else(|e| panic!("run: {e}"));
    assert!(r.files.logs.is_empty() && !out.join("log.csv").exists());
    assert!(r.files.summary.is_file() && r.files.report.is_file() && r.files.steps.is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A log rate that does not divide the 1 kHz control rate (or is not positive) is refused before the run,
/// with a message naming the rate and the rule.
#[test]
fn a_log_rate_that_does_not_divide_the_control_rate_is_refused() {
    let dir = temp_dir("rate");
    let (path, s) = short_scenario(&dir);
    for bad in [300.0, 0.0, -10.0, 2000.0, f64::NAN] {
        let log = LogSettings {
            rate_hz: bad,
            ..LogSettings::default()
        };
        let e = runner::run_scenario_logged(&path, &s, &dir.join("out"), &log, &mut |_| {})
            .expect_err("refused");
        let m = e.to_string();
        assert!(m.contains("log rate") && m.contains("divide"), "{bad}: {m}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A push-sweep trial writes no per-tick log unless asked; with `keep_logs(dir)` (`push-sweep --keep-logs`)
/// it streams one row per tick of the trial into its own folder, named by direction, phase and impulse.
#[test]
fn a_push_sweep_trial_keeps_its_log_only_when_asked() {
    use runner::sweep::{PushSweep, PushSweepSettings};
    let dir = temp_dir("sweep");
    let path = e2e_tests::repo_path("scenarios/stepping_in_place.toml");
    let scenario = runner::Scenario::load(&path).unwrap_or_else(|e| panic!("scenario: {e}"));
    let settings = PushSweepSettings {
        directions: 1,
        phases: 1,
        push_after_s: 1.0,
        pilot_s: 2.0,
        settle_s: 1.0,
        ..PushSweepSettings::default()
    };
    let mut sweep =
        PushSweep::new(&scenario, &path, None, settings).unwrap_or_else(|e| panic!("pilot: {e}"));
    let plain = sweep
        .trial(0.0, 0.5, 1.0)
        .unwrap_or_else(|e| panic!("trial: {e}"));
    assert!(
        std::fs::read_dir(&dir).expect("dir").next().is_none(),
        "nothing written"
    );
    sweep.keep_logs(dir.clone());
    let kept = sweep
        .trial(0.0, 0.5, 1.0)
        .unwrap_or_else(|e| panic!("trial: {e}"));
    assert_eq!(
        kept.survived, plain.survived,
        "the log does not change the trial"
    );
    assert!(kept.survived, "a 1 N·s push is survived");
    let log = std::fs::read_to_string(dir.join("trial_d0.0_p0.500_i1.0000/log.csv"))
        .expect("the trial's log");
    let ticks = (kept.t_end_s * 1000.0).round() as usize;
    assert_eq!(log.lines().count(), ticks + 1, "header + one row per tick");
    let _ = std::fs::remove_dir_all(&dir);
}

//! `cargo xtask push-sweep`: the largest push the closed loop survives per push direction and swing phase
//! (an upward scan to the first fall or a bisection on the impulse, cells in parallel), through [`runner::sweep::PushSweep`]; writes
//! `push_sweep.json` and `push_sweep_polar.png`. With `--obstacle`, the obstacle sweep instead
//! ([`runner::sweep::obstacle_height_sweep`]): the tallest unknown box stepped onto, per position of its
//! near edge (`--obstacle-positions N` over one step length), and the worst position; writes
//! `obstacle_sweep.json`.
//!
//! Exit code 0 when the sweep ran, 1 when the pilot run falls without any push (a result, printed), 2 for bad
//! input (one-line error on stderr).

mod plot;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Mutex;

use com_mid::ControllerKind;
use indicatif::{ProgressBar, ProgressStyle};
use runner::sweep::{
    ObstacleSweepSettings, PushSweep, PushSweepReport, PushSweepSettings, SweepError,
    obstacle_height_sweep,
};

/// Arguments of `cargo xtask push-sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Push directions, evenly spaced from 0° (forward, +x) counter-clockwise (90° = left).
    #[arg(long, default_value_t = 8)]
    directions: usize,
    /// Swing phases per direction: phase j of n pushes at the fraction (j + ½)/n of a left-foot swing.
    #[arg(long, default_value_t = 3)]
    phases: usize,
    /// Height controller: constant, oscillation, smoothing or hybrid (default: the scenario's).
    #[arg(long)]
    controller: Option<String>,
    /// Base scenario (name in scenarios/ or a path); default stepping_in_place (unknown_obstacle with
    /// --obstacle). Its pushes and expectations are dropped.
    #[arg(long)]
    scenario: Option<String>,
    /// Output folder (default runs/push_sweep/<controller>/ or runs/obstacle_sweep/<controller>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Push duration [s] (default 0.002, the paper's impulsive push).
    #[arg(long)]
    push_duration: Option<f64>,
    /// Largest impulse tried [N·s] (the bisection's range, the scan's top; default 40).
    #[arg(long)]
    max_impulse: Option<f64>,
    /// Bisection tolerance [N·s] (--search bisection only; default 0.25).
    #[arg(long)]
    tolerance: Option<f64>,
    /// Time after the push start that must pass without a fall [s].
    #[arg(long)]
    settle: Option<f64>,
    /// Trials per impulse, their push starts spread over ±--jitter-s; an impulse survives when half of them
    /// do (default 5; 1 for a quick look). The closed loop is chaotic at the margin: compare controllers with
    /// the ensemble.
    #[arg(long)]
    jitter_trials: Option<usize>,
    /// Half-width of the spread of push start times of --jitter-trials [s] (default 0.002).
    #[arg(long)]
    jitter_s: Option<f64>,
    /// How a cell searches: `scan` (default: upward on a grid of --scan-step to the first impulse that falls,
    /// the lower edge of the cell's first hole) or `bisection` (9 impulses on [0, --max-impulse], assuming
    /// survival is monotone in the impulse; the quick look).
    #[arg(long, default_value = "scan", value_parser = runner::sweep::SweepSearch::parse)]
    search: runner::sweep::SweepSearch,
    /// Grid spacing of --search scan [N·s] (default 1/80 of --max-impulse: 0.5 at the default 40).
    #[arg(long)]
    scan_step: Option<f64>,
    /// Half-width of the com-mid height band [m] for the chosen controller (also the oscillation amplitude),
    /// in (0, 0.1]; it also raises the closed loop's band limit ([height_controller.coupling] max_band_m,
    /// default 0.02 m) to it.
    #[arg(long)]
    height_band: Option<f64>,
    /// Sweep the height of the scenario's obstacles instead of pushes.
    #[arg(long)]
    obstacle: bool,
    /// Obstacle sweep: spacing of the heights tried [m].
    #[arg(long)]
    height_step: Option<f64>,
    /// Obstacle sweep: tallest height tried [m].
    #[arg(long)]
    max_height: Option<f64>,
    /// Obstacle sweep: near-edge positions, evenly over --position-span (default 1: the scenario's).
    #[arg(long)]
    obstacle_positions: Option<usize>,
    /// Obstacle sweep: span of the positions [m] (default: the scenario's step length).
    #[arg(long)]
    position_span: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Compute only shard I of N of the push sweep's cells (cell k, directions outer, with k mod N = I);
    /// `push-sweep-merge` assembles the shards' push_sweep.json. Not with --obstacle.
    #[arg(long, default_value = "0/1")]
    shard: runner::shard::Shard,
    /// Simulator: rapier or mujoco (default: the scenario's `plant`; mujoco needs a build with
    /// `--features mujoco`). The default output folder gets a `_mujoco` suffix on MuJoCo.
    #[arg(long)]
    plant: Option<String>,
    /// Push sweep: also write each trial's per-tick log, `trials/trial_d<deg>_p<phase>_i<impulse>/log.csv`
    /// in the output folder (by default the trials leave only their results in push_sweep.json).
    #[arg(long)]
    keep_logs: bool,
}

/// Arguments of `cargo xtask push-sweep-merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Output folders of the shards (each with push_sweep.json).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Folder for the merged push_sweep.json and push_sweep_polar.png.
    #[arg(long)]
    out: PathBuf,
}

fn parse_controller(name: &str) -> Result<ControllerKind, String> {
    [
        ControllerKind::Constant,
        ControllerKind::Oscillation,
        ControllerKind::Smoothing,
        ControllerKind::Hybrid,
    ]
    .into_iter()
    .find(|k| k.name() == name)
    .ok_or_else(|| {
        format!("unknown controller `{name}` (expected constant, oscillation, smoothing or hybrid)")
    })
}

/// `runs/<base>` on rapier, `runs/<base>_mujoco` on MuJoCo.
fn sweep_folder(base: &str, scenario: &runner::Scenario) -> String {
    match scenario.plant {
        runner::plant_choice::PlantKind::Rapier => format!("runs/{base}"),
        runner::plant_choice::PlantKind::Mujoco => format!("runs/{base}_mujoco"),
    }
}

fn bar(quiet: bool, prefix: String) -> ProgressBar {
    let b = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1)
    };
    b.set_style(
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    b.set_prefix(prefix);
    b
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let controller = match args.controller.as_deref().map(parse_controller).transpose() {
        Ok(c) => c,
        Err(e) => return crate::bad_input(e),
    };
    let default_scenario = if args.obstacle {
        "unknown_obstacle"
    } else {
        "stepping_in_place"
    };
    let name = args
        .scenario
        .clone()
        .unwrap_or_else(|| default_scenario.to_owned());
    let path = match runner::scenario::locate(&name) {
        Ok(p) => p,
        Err(e) => return crate::bad_input(e),
    };
    let scenario = match runner::Scenario::load(&path) {
        Ok(s) => s,
        Err(e) => return crate::bad_input(e),
    };
    let mut scenario = scenario;
    if let Err(e) = crate::plant_flag::apply(&mut scenario, args.plant.as_deref()) {
        return crate::bad_input(e);
    }
    let kind = controller.unwrap_or(scenario.height_controller.kind);
    let controller = match args.height_band {
        Some(band) if band.is_finite() && band > 0.0 && band <= 0.1 => {
            match band_settings(kind, band) {
                Ok(mut spec) => {
                    // The base's coupling, with its band limit raised to the band asked for.
                    spec.coupling = runner::stages::HeightCoupling {
                        max_band_m: band,
                        ..scenario.height_controller.coupling
                    };
                    scenario.height_controller = spec;
                }
                Err(e) => return crate::bad_input(e),
            }
            None
        }
        Some(band) => {
            return crate::bad_input(format!("--height-band {band}: must be in (0, 0.1] m"));
        }
        None => controller,
    };
    if args.obstacle && !args.shard.is_all() {
        return crate::bad_input("--shard applies to the push sweep, not to --obstacle");
    }
    if args.obstacle && args.keep_logs {
        return crate::bad_input("--keep-logs applies to the push sweep, not to --obstacle");
    }
    if args.obstacle {
        return run_obstacle(&args, &scenario, &path, controller, kind);
    }
    let d = PushSweepSettings::default();
    let settings = PushSweepSettings {
        directions: args.directions,
        phases: args.phases,
        push_duration_s: args.push_duration.unwrap_or(d.push_duration_s),
        max_impulse_ns: args.max_impulse.unwrap_or(d.max_impulse_ns),
        tolerance_ns: args.tolerance.unwrap_or(d.tolerance_ns),
        settle_s: args.settle.unwrap_or(d.settle_s),
        jitter_trials: args.jitter_trials.unwrap_or(d.jitter_trials),
        jitter_s: args.jitter_s.unwrap_or(d.jitter_s),
        search: args.search,
        scan_step_ns: args.scan_step,
        ..d
    };
    let out = args.out.clone().unwrap_or_else(|| {
        runner::workspace_root()
            .join(sweep_folder("push_sweep", &scenario))
            .join(kind.name())
    });
    let mut sweep = match PushSweep::new(&scenario, &path, controller, settings) {
        Ok(s) => s,
        Err(e @ SweepError::PilotFell { .. }) => {
            println!("{e}");
            return ExitCode::from(1);
        }
        Err(e) => return crate::bad_input(e),
    };
    if args.keep_logs {
        sweep.keep_logs(out.join("trials"));
    }
    let pb = bar(args.quiet, format!("push-sweep {}", kind.name()));
    pb.set_length((args.directions * args.phases) as u64);
    let pb_lock = Mutex::new(pb);
    let progress = |done: usize, total: usize| {
        if let Ok(b) = pb_lock.lock() {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    };
    let report = match sweep.run_shard(args.shard, &progress) {
        Ok(r) => r,
        Err(e) => return crate::bad_input(e),
    };
    if let Ok(b) = pb_lock.lock() {
        b.finish_and_clear();
    }
    write_outputs(&report, &out)
}

/// Runs `push-sweep-merge`: reads each folder's push_sweep.json, merges them, writes the whole sweep.
pub fn merge(args: MergeArgs) -> ExitCode {
    let mut parts = Vec::new();
    for dir in &args.dirs {
        let path = dir.join("push_sweep.json");
        match std::fs::read_to_string(&path)
            .map_err(|e| e.to_string())
            .and_then(|t| serde_json::from_str::<PushSweepReport>(&t).map_err(|e| e.to_string()))
        {
            Ok(r) => parts.push(r),
            Err(e) => return crate::bad_input(format!("{}: {e}", path.display())),
        }
    }
    match PushSweepReport::merge(parts) {
        Ok(r) => write_outputs(&r, &args.out),
        Err(e) => crate::bad_input(e),
    }
}

/// Writes push_sweep.json and the polar plot (a shard's plot shows its cells) and prints the table.
fn write_outputs(report: &PushSweepReport, out: &std::path::Path) -> ExitCode {
    if let Err(e) = std::fs::create_dir_all(out) {
        return crate::bad_input(format!("cannot create {}: {e}", out.display()));
    }
    let json = out.join("push_sweep.json");
    let png = out.join("push_sweep_polar.png");
    if let Err(e) = report.write_json(&json) {
        return crate::bad_input(e);
    }
    if let Err(e) = plot::polar(report, &png) {
        return crate::bad_input(format!("cannot write {}: {e}", png.display()));
    }
    print!("{}", table(report));
    println!("outputs: {}, {}", json.display(), png.display());
    ExitCode::SUCCESS
}

/// The scenario's `[height_controller]` for `kind` with the height band (and the oscillation amplitude) set to
/// `band` [m], every other setting com-mid's default; parsed from TOML like a scenario file's table.
fn band_settings(
    kind: ControllerKind,
    band: f64,
) -> Result<runner::scenario::HeightControllerSpec, String> {
    let osc = format!("{{ height = {{ band = {band:?} }}, amplitude = {band:?} }}");
    let smooth = format!("{{ height = {{ band = {band:?} }} }}");
    let settings = match kind {
        ControllerKind::Constant => format!("{{ band = {band:?} }}"),
        ControllerKind::Oscillation => osc,
        ControllerKind::Smoothing => smooth,
        ControllerKind::Hybrid => format!("{{ oscillation = {osc}, smoothing = {smooth} }}"),
    };
    let text = format!(
        "robot = \"robots/biped.urdf\"\nduration_s = 1.0\n[height_controller]\nkind = \"{}\"\nsettings = {settings}\n\
         [height_controller.coupling]\nmax_band_m = {band:?}\n",
        kind.name()
    );
    let path = std::path::Path::new("--height-band");
    let scn = runner::Scenario::from_toml_str(&text, path).map_err(|e| e.to_string())?;
    // com-mid validates the settings (e.g. |A|ω² ≤ g) when it builds the controller.
    runner::height::build(&scn, path).map_err(|e| e.to_string())?;
    Ok(scn.height_controller)
}

/// The results as a text table, one line per direction, one column per phase.
fn table(r: &PushSweepReport) -> String {
    use std::fmt::Write as _;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "push sweep: {} on {} ({:.1} kg), push {} ms, survive {} s; {} trials in {:.1} s wall",
        r.controller,
        r.scenario,
        r.mass_kg,
        r.push_duration_s * 1e3,
        r.settle_s,
        r.trials,
        r.wall_time_s
    );
    if r.jitter_trials > 1 {
        let _ = writeln!(
            t,
            "ensemble: {} trials per impulse, push starts within ±{:.1} ms; an impulse survives when half of them do",
            r.jitter_trials,
            r.jitter_s * 1e3
        );
    }
    let h = &r.pilot.height;
    let _ = writeln!(
        t,
        "pilot: swing {:.3} s, chattering {:.2} m/s³, height error rms {:.4} m (max {:.4} m)",
        r.pilot.swing_time_mean_s, h.chattering_m_s3, h.height_rms_error_m, h.height_max_error_m
    );
    let mut phases: Vec<f64> = r.results.iter().map(|x| x.phase).collect();
    phases.dedup();
    phases.sort_by(f64::total_cmp);
    phases.dedup();
    if r.search == runner::sweep::SweepSearch::Scan.name() {
        let _ = writeln!(
            t,
            "last survived impulse [N·s] of an upward scan in steps of {:.2} N·s before its first fall [the same]; + = capped;",
            r.scan_step_ns.unwrap_or_default()
        );
    } else {
        let _ = writeln!(
            t,
            "largest survived impulse [N·s] by bisection [conservative: every impulse tried up to it survived]; + = capped;"
        );
    }
    let b = &r.capture_bound;
    let _ = writeln!(
        t,
        "(fraction of the point-foot capture bound m ω l_h / cosh(ω Δt), l_h = {:.3} m, earliest touchdown {:.3} s)",
        b.reach_horizontal_m, b.earliest_touchdown_s
    );
    let _ = write!(t, "  direction");
    for p in &phases {
        let _ = write!(t, "     phase {p:.2}");
    }
    let _ = writeln!(t);
    let mut dirs: Vec<f64> = r.results.iter().map(|x| x.direction_deg).collect();
    dirs.sort_by(f64::total_cmp);
    dirs.dedup();
    for d in dirs {
        let _ = write!(t, "  {d:>7.1}°");
        for p in &phases {
            match r
                .results
                .iter()
                .find(|x| x.direction_deg == d && x.phase == *p)
            {
                Some(x) => {
                    let cap = if x.first_fall_ns.is_none() { "+" } else { " " };
                    let _ = write!(
                        t,
                        "  {:>6.2} [{:>5.2}]{cap}({:>3.0}%)",
                        x.max_impulse_ns,
                        x.robust_impulse_ns,
                        100.0 * x.fraction_of_bound
                    );
                }
                None => {
                    let _ = write!(t, "  {:>21}", "-");
                }
            }
        }
        let _ = writeln!(t);
    }
    if let Some(s) = summary(r) {
        let _ = writeln!(
            t,
            "worst cell {:.2} N·s ({:.0}° phase {:.2}, {:.0}% of its bound), conservative worst {:.2} N·s, median {:.2} N·s",
            s.worst.max_impulse_ns,
            s.worst.direction_deg,
            s.worst.phase,
            100.0 * s.worst.fraction_of_bound,
            s.robust_worst_ns,
            s.median_ns
        );
    }
    t
}

/// The worst cell, the smallest conservative value and the median of the largest survived impulses.
struct Summary<'a> {
    worst: &'a runner::sweep::PushResult,
    robust_worst_ns: f64,
    median_ns: f64,
}

fn summary(r: &PushSweepReport) -> Option<Summary<'_>> {
    let worst = r
        .results
        .iter()
        .min_by(|a, b| a.max_impulse_ns.total_cmp(&b.max_impulse_ns))?;
    let robust_worst_ns = r
        .results
        .iter()
        .map(|x| x.robust_impulse_ns)
        .fold(f64::INFINITY, f64::min);
    let mut v: Vec<f64> = r.results.iter().map(|x| x.max_impulse_ns).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median_ns = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    Some(Summary {
        worst,
        robust_worst_ns,
        median_ns,
    })
}

fn run_obstacle(
    args: &Args,
    scenario: &runner::Scenario,
    path: &std::path::Path,
    controller: Option<ControllerKind>,
    kind: ControllerKind,
) -> ExitCode {
    let d = ObstacleSweepSettings::default();
    let settings = ObstacleSweepSettings {
        step_m: args.height_step.unwrap_or(d.step_m),
        max_height_m: args.max_height.unwrap_or(d.max_height_m),
        positions: args.obstacle_positions.unwrap_or(d.positions),
        span_m: args.position_span.or(d.span_m),
    };
    let out = args.out.clone().unwrap_or_else(|| {
        runner::workspace_root()
            .join(sweep_folder("obstacle_sweep", scenario))
            .join(kind.name())
    });
    let report = match obstacle_height_sweep(scenario, path, controller, &settings) {
        Ok(r) => r,
        Err(e) => return crate::bad_input(e),
    };
    if let Err(e) = std::fs::create_dir_all(&out) {
        return crate::bad_input(format!("cannot create {}: {e}", out.display()));
    }
    let json = out.join("obstacle_sweep.json");
    if let Err(e) = report.write_json(&json) {
        return crate::bad_input(e);
    }
    print!("{}", obstacle_table(&report));
    println!("output: {}", json.display());
    ExitCode::SUCCESS
}

/// The obstacle sweep as text: one line per position (its heights as `+` passed, `x` failed), the tallest
/// box per position, and the worst position.
fn obstacle_table(r: &runner::sweep::ObstacleSweepReport) -> String {
    use std::fmt::Write as _;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "obstacle sweep: {} on {}; {} positions, {} runs in {:.1} s wall",
        r.controller,
        r.scenario,
        r.positions.len(),
        r.runs,
        r.wall_time_s
    );
    let heights: Vec<f64> = r
        .positions
        .first()
        .map(|p| p.outcomes.iter().map(|o| o.height_m).collect())
        .unwrap_or_default();
    let _ = write!(t, "  shift   near edge  heights [cm]:");
    for h in &heights {
        let _ = write!(t, " {:>2.0}", h * 100.0);
    }
    let _ = writeln!(t, "   tallest  first failure  step-overs at 8 cm");
    for p in &r.positions {
        let _ = write!(
            t,
            "  {:>5.3} m  {:>6.3} m                ",
            p.shift_m, p.near_edge_m
        );
        for o in &p.outcomes {
            let _ = write!(t, "  {}", if o.passed { '+' } else { 'x' });
        }
        let at8 = p
            .outcomes
            .iter()
            .find(|o| (o.height_m - 0.08).abs() < 1e-9)
            .map_or("-".to_owned(), |o| o.step_overs.to_string());
        let _ = writeln!(
            t,
            "   {:>5.3} m  {:>13}  {at8}",
            p.max_height_m,
            p.first_failure_m
                .map_or("none".to_owned(), |h| format!("{h:.3} m"))
        );
        for o in p.outcomes.iter().filter(|o| !o.passed).take(1) {
            let _ = writeln!(
                t,
                "      {:.3} m failed: {}",
                o.height_m,
                o.fall_reason.as_deref().unwrap_or("did not end on the box")
            );
        }
    }
    let _ = writeln!(
        t,
        "tallest box stepped onto at every position (with every lower height): {:.3} m; worst position: shift {:.3} m",
        r.max_height_m, r.worst_shift_m
    );
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Wrap {
        #[command(flatten)]
        args: Args,
    }

    fn code(argv: &[&str]) -> ExitCode {
        let w = Wrap::try_parse_from(std::iter::once("push-sweep").chain(argv.iter().copied()))
            .unwrap_or_else(|e| panic!("{argv:?} parses: {e}"));
        run(w.args)
    }

    #[test]
    fn bad_input_exits_with_2_before_any_simulation() {
        for argv in [
            &["--controller", "wobbly"][..],
            &["--directions", "0"],
            &["--phases", "50"],
            &["--max-impulse=-3"],
            &["--scenario", "no_such_scenario_xyz"],
            &["--obstacle", "--max-height", "2.0"],
            &["--obstacle", "--obstacle-positions", "0"],
            &["--obstacle", "--position-span", "5"],
            &["--obstacle", "--scenario", "stepping_in_place"],
            &["--height-band", "0.5"],
            &["--search", "scan", "--scan-step", "0"],
        ] {
            assert_eq!(code(argv), ExitCode::from(2), "{argv:?}");
        }
    }

    #[test]
    fn an_unknown_search_is_refused_by_the_parser_with_the_choices() {
        let e =
            Wrap::try_parse_from(["push-sweep", "--search", "grid"]).expect_err("unknown search");
        let text = e.to_string();
        assert!(text.contains("bisection or scan"), "{text}");
    }

    #[test]
    fn height_band_reaches_every_controller_kind() {
        for k in ["constant", "oscillation", "smoothing", "hybrid"] {
            let kind = parse_controller(k).expect("known");
            let spec = band_settings(kind, 0.02).unwrap_or_else(|e| panic!("{k}: {e}"));
            assert_eq!(spec.kind, kind);
            assert!(!spec.settings.is_empty(), "{k}: settings set");
        }
    }

    #[test]
    fn controller_names_are_the_scenario_names() {
        for k in ["constant", "oscillation", "smoothing", "hybrid"] {
            assert_eq!(parse_controller(k).map(ControllerKind::name), Ok(k));
        }
        let e = parse_controller("wobbly").expect_err("unknown");
        assert!(e.contains("wobbly"), "{e}");
    }
}

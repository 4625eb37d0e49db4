//! The push sweep: for each push direction and swing phase, the largest horizontal impulse on the torso the
//! closed loop survives, by bisection or by an upward scan to the first fall; cells in parallel (rayon).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::bisect::bisect_largest;
use super::capture_bound::CaptureBound;
use super::error::SweepError;
use super::metrics::{HeightMetrics, height_metrics};
use super::scan::{ScanLevel, decided_majority, scan_first_fall};
use super::settings::{PushSweepSettings, SweepSearch};
use crate::closed_loop::ClosedLoop;
use crate::error::RunError;
use crate::shard::Shard;
use com_mid::ControllerKind;

use crate::scenario::{Expect, HeightControllerSpec, Push, Scenario};
use biped_core::Side;

/// The base of every trial: `s` without its pushes and expectations, with the height controller replaced
/// by `controller` if given (its settings then take com-mid's defaults, unless the kind is unchanged).
pub fn sweep_base(s: &Scenario, controller: Option<ControllerKind>) -> Scenario {
    let mut b = s.clone();
    b.pushes.clear();
    b.expect = Expect::default();
    if let Some(kind) = controller
        && kind != b.height_controller.kind
    {
        b.height_controller = HeightControllerSpec {
            kind,
            settings: toml::Table::new(),
            coupling: b.height_controller.coupling,
        };
    }
    b
}

/// What the pilot run (no push) established.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PilotFacts {
    /// Height controller.
    pub controller: String,
    /// Mass of the robot (URDF) `[kg]`.
    pub mass_kg: f64,
    /// Lift-off of the pushed swing (left foot) `[s]`.
    pub pushed_swing_start_s: f64,
    /// Touchdown of the pushed swing `[s]`.
    pub pushed_swing_end_s: f64,
    /// Steps completed in the pilot.
    pub steps: usize,
    /// Mean swing time of the pilot's steps after the first two `[s]`.
    pub swing_time_mean_s: f64,
    /// Height metrics of the pilot from `push_after_s` on.
    pub height: HeightMetrics,
}

/// One trial: did the robot survive the push?
#[derive(Debug, Clone, PartialEq)]
pub struct TrialOutcome {
    /// No fall within `settle_s` after the push started.
    pub survived: bool,
    /// The fall check that fired, if one did.
    pub fall_reason: Option<String>,
    /// Simulated time reached `[s]`.
    pub t_end_s: f64,
}

/// The result of one cell of the sweep (one row of `push_sweep.json`'s `results`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushResult {
    /// Push direction in the horizontal plane `[deg]`: 0 forward (+x), 90 left (+y).
    pub direction_deg: f64,
    /// Fraction of the pushed swing at which the push starts.
    pub phase: f64,
    /// Largest impulse survived [N·s] (to within the bisection tolerance below `first_fall_ns`).
    pub max_impulse_ns: f64,
    /// Smallest impulse the bisection found to end in a fall [N·s]; `null` if its upper end was survived.
    pub first_fall_ns: Option<f64>,
    /// Conservative result [N·s]: the largest impulse such that every impulse tried in this cell up to it
    /// (the bisection's and the checks at ¼, ½ and ¾ of `max_impulse_ns`) was survived.
    pub robust_impulse_ns: f64,
    /// Some impulse tried below `max_impulse_ns` ended in a fall: survival is not monotone in the impulse.
    pub non_monotone: bool,
    /// Start time of the push `[s]`.
    pub push_t_s: f64,
    /// Trials (closed-loop runs) of this cell.
    pub trials: usize,
    /// The point-foot capture bound of this cell [N·s] ([`CaptureBound::impulse_ns`] at the push's time in the
    /// pushed swing).
    pub capture_bound_ns: f64,
    /// `max_impulse_ns / capture_bound_ns`.
    pub fraction_of_bound: f64,
    /// The scan's grid impulses, ascending, with their trials and survivors ([`SweepSearch::Scan`]; empty
    /// for a bisection).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub curve: Vec<ScanLevel>,
}

/// What a cell's search found (the fields of [`PushResult`] of the same names).
struct Found {
    max_impulse_ns: f64,
    first_fall_ns: Option<f64>,
    robust_impulse_ns: f64,
    non_monotone: bool,
    trials: usize,
    curve: Vec<ScanLevel>,
}

/// Whether `survived` of `n` trials is at least half of them (an ensemble's median outcome is survival).
fn at_least_half(survived: usize, n: usize) -> bool {
    2 * survived >= n
}

/// One trial per impulse: the default of reports without `jitter_trials`.
fn one() -> usize {
    1
}

/// The search of reports without one: the bisection, the only search before the scan.
fn bisection() -> String {
    SweepSearch::Bisection.name().to_owned()
}

/// `push_sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushSweepReport {
    /// Height controller.
    pub controller: String,
    /// Mass of the robot `[kg]`.
    pub mass_kg: f64,
    /// Base scenario.
    pub scenario: String,
    /// Push duration `[s]`.
    pub push_duration_s: f64,
    /// Time after the push start without a fall that counts as survived `[s]`.
    pub settle_s: f64,
    /// Bisection range [N·s] and tolerance [N·s].
    pub bisection_max_ns: f64,
    /// See `bisection_max_ns`.
    pub tolerance_ns: f64,
    /// The search of every cell ([`SweepSearch::name`]); `"bisection"` in reports from before the scan.
    #[serde(default = "bisection")]
    pub search: String,
    /// Grid spacing of the scan [N·s]; absent for a bisection.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scan_step_ns: Option<f64>,
    /// Trials per impulse (an impulse survives when half of them do) and the spread of their push starts
    /// `[s]` ([`PushSweepSettings::jitter_trials`]); 1 and 0 in reports from before the ensemble.
    #[serde(default = "one")]
    pub jitter_trials: usize,
    /// See `jitter_trials`.
    #[serde(default)]
    pub jitter_s: f64,
    /// The swinging foot during the pushed step.
    pub swing_foot: String,
    /// The pilot run.
    pub pilot: PilotFacts,
    /// The parameters of the point-foot capture bound of each cell.
    pub capture_bound: CaptureBound,
    /// Closed-loop runs of the sweep, pilot excluded.
    pub trials: usize,
    /// Wall time of the sweep, pilot included `[s]` (merged shards: the sum of the shards' wall times).
    pub wall_time_s: f64,
    /// Cells of the whole sweep (directions × phases), whatever part of it `results` holds.
    #[serde(default)]
    pub cells: usize,
    /// The shard of the sweep these results are (`"I/N"`: the cells k, directions outer, with k mod N = I);
    /// absent for a whole sweep (unsharded or merged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// One row per direction and phase, directions outer.
    pub results: Vec<PushResult>,
}

impl PushSweepReport {
    /// Writes the report as pretty JSON.
    pub fn write_json(&self, path: &Path) -> Result<(), RunError> {
        crate::json::write_pretty_json(path, self)
    }
}

/// A push sweep set up on a base scenario: the pilot has run and timed the pushed swing.
#[derive(Debug, Clone)]
pub struct PushSweep {
    base: Scenario,
    path: PathBuf,
    settings: PushSweepSettings,
    pilot: PilotFacts,
    pilot_wall_s: f64,
    bound: CaptureBound,
    /// Where each trial's per-tick log goes (`--keep-logs`); `None` (the default): trials write no log.
    keep_logs: Option<PathBuf>,
}

impl PushSweep {
    /// Validates the settings, prepares the base ([`sweep_base`] of `scenario`, read from `scenario_path`)
    /// and runs the pilot: `pilot_s` without a push, which must not fall and must contain a swing of the
    /// left foot starting at or after `push_after_s`.
    pub fn new(
        scenario: &Scenario,
        scenario_path: &Path,
        controller: Option<ControllerKind>,
        settings: PushSweepSettings,
    ) -> Result<Self, SweepError> {
        let mut settings = settings;
        settings.validate()?;
        let start = Instant::now();
        let base = sweep_base(scenario, controller);
        let robot = base.load_robot(scenario_path).map_err(RunError::from)?;
        // The robot's own push point and hip height where the settings leave them open (the hip height is
        // read off the pilot's plant in its standing start, below).
        if settings.p_torso_point_m.is_none() {
            let torso = robot.spec.link_index(&robot.description.torso_link);
            let com = torso
                .map(|i| robot.spec.links[i].p_link_com)
                .unwrap_or_default();
            settings.p_torso_point_m = Some(com.into());
        }
        let mass_kg = wbos_low::RobotModel::from_urdf_path(&robot.urdf_path)
            .map_err(|e| RunError::Setup {
                level: "wbos-low",
                message: e.to_string(),
            })?
            .total_mass();
        let mut pilot = base.clone();
        pilot.duration_s = settings.pilot_s;
        let mut sim = ClosedLoop::new(&pilot, scenario_path)?;
        if settings.hip_height_m.is_none() {
            settings.hip_height_m = Some(biped_sim::Plant::sensed(sim.plant()).p_world_torso.z);
        }
        sim.run(&mut |_| {});
        if let Some(stop) = &sim.stop {
            return Err(SweepError::PilotFell {
                scenario: base.name.clone(),
                controller: sim.controller_name().to_owned(),
                t_s: sim.sim_time(),
                reason: stop.to_string(),
            });
        }
        let step = sim
            .steps
            .iter()
            .find(|s| s.swing == Side::Left && s.t_start >= settings.push_after_s - 1e-9)
            .copied()
            .ok_or_else(|| SweepError::NoStepToPush {
                scenario: base.name.clone(),
                after_s: settings.push_after_s,
                pilot_s: settings.pilot_s,
            })?;
        let swings: Vec<f64> = sim.steps.iter().skip(2).map(|s| s.swing_time()).collect();
        let facts = PilotFacts {
            controller: sim.controller_name().to_owned(),
            mass_kg,
            pushed_swing_start_s: step.t_start,
            pushed_swing_end_s: step.t_end,
            steps: sim.steps.len(),
            swing_time_mean_s: swings.iter().sum::<f64>() / swings.len().max(1) as f64,
            height: height_metrics(&sim.rows, settings.push_after_s),
        };
        let t_min = base.gait.min_swing_fraction * base.walking.step_time_s;
        let bound = CaptureBound::new(
            mass_kg,
            base.walking.com_height_m,
            base.placement.reach,
            settings.hip_height_m.unwrap_or_default(),
            t_min,
        )
        .ok_or(SweepError::Invalid {
            field: "hip_height_m",
            value: settings.hip_height_m.unwrap_or_default(),
            reason: "must lie below the placement's reach",
        })?;
        Ok(Self {
            bound,
            base,
            path: scenario_path.to_path_buf(),
            settings,
            pilot: facts,
            pilot_wall_s: start.elapsed().as_secs_f64(),
            keep_logs: None,
        })
    }

    /// Streams each trial's `log.csv` (every tick) into
    /// `dir/trial_d<direction_deg>_p<phase>_i<impulse_ns>/` (`--keep-logs`); by default a trial writes no log.
    pub fn keep_logs(&mut self, dir: PathBuf) {
        self.keep_logs = Some(dir);
    }

    /// The point-foot capture bound of the cells.
    pub fn capture_bound(&self) -> &CaptureBound {
        &self.bound
    }

    /// What the pilot established.
    pub fn pilot(&self) -> &PilotFacts {
        &self.pilot
    }

    /// The settings.
    pub fn settings(&self) -> &PushSweepSettings {
        &self.settings
    }

    /// Start time `[s]` of a push at `phase` (fraction) of the pushed swing.
    pub fn push_time(&self, phase: f64) -> f64 {
        let p = &self.pilot;
        p.pushed_swing_start_s + phase * (p.pushed_swing_end_s - p.pushed_swing_start_s)
    }

    /// The trial's scenario: the base, a horizontal push of `impulse_ns` [N·s] toward `direction_deg` `[deg]`
    /// on the torso at `phase` of the pushed swing, and a duration ending `settle_s` after the push start.
    pub fn trial_scenario(&self, direction_deg: f64, phase: f64, impulse_ns: f64) -> Scenario {
        let s = &self.settings;
        let t_s = self.push_time(phase);
        let f = impulse_ns / s.push_duration_s;
        let (sn, c) = direction_deg.to_radians().sin_cos();
        let mut scn = self.base.clone();
        scn.duration_s = t_s + s.settle_s;
        scn.pushes = vec![Push {
            t_s,
            link: None,
            point_m: s.p_torso_point_m.unwrap_or_default(), // Resolved in `new`.
            force_n: [f * c, f * sn, 0.0],
            duration_s: s.push_duration_s,
        }];
        scn
    }

    /// Runs one trial.
    pub fn trial(
        &self,
        direction_deg: f64,
        phase: f64,
        impulse_ns: f64,
    ) -> Result<TrialOutcome, SweepError> {
        self.trial_at(direction_deg, phase, impulse_ns, 0.0)
    }

    /// Whether the impulse counts as survived: by at least half of the ensemble's trials (their push starts
    /// offset by [`PushSweepSettings::jitter_offsets_s`]); one trial without an ensemble.
    pub fn survives(
        &self,
        direction_deg: f64,
        phase: f64,
        impulse_ns: f64,
    ) -> Result<bool, SweepError> {
        let (survived, run) = self.ensemble(direction_deg, phase, impulse_ns)?;
        Ok(at_least_half(survived, run))
    }

    /// The ensemble of an impulse, its trials in the order of their offsets and stopped as soon as the majority
    /// is decided ([`decided_majority`]: the same verdict as all of them): (survived, trials run).
    pub fn ensemble(
        &self,
        direction_deg: f64,
        phase: f64,
        impulse_ns: f64,
    ) -> Result<(usize, usize), SweepError> {
        let offsets = self.settings.jitter_offsets_s();
        decided_majority(offsets.len(), |i| {
            Ok(self
                .trial_at(direction_deg, phase, impulse_ns, offsets[i])?
                .survived)
        })
    }

    /// Runs one trial with the push start offset by `dt_s` `[s]`.
    fn trial_at(
        &self,
        direction_deg: f64,
        phase: f64,
        impulse_ns: f64,
        dt_s: f64,
    ) -> Result<TrialOutcome, SweepError> {
        let mut scn = self.trial_scenario(direction_deg, phase, impulse_ns);
        for p in &mut scn.pushes {
            p.t_s += dt_s;
        }
        scn.duration_s += dt_s;
        let mut sim = ClosedLoop::new(&scn, &self.path)?;
        // The outcome is all a trial needs: its rows are not kept (no per-tick log for sweep trials).
        sim.stream_only();
        if let Some(dir) = &self.keep_logs {
            let mut trial = format!("trial_d{direction_deg:.1}_p{phase:.3}_i{impulse_ns:.4}");
            if dt_s != 0.0 {
                // An ensemble's trials differ only by their push start.
                trial.push_str(&format!("_t{:+.2}ms", dt_s * 1e3));
            }
            crate::log_files::attach(&mut sim, &crate::LogSettings::default(), &dir.join(trial))?;
        }
        sim.run(&mut |_| {});
        sim.record.finish()?;
        Ok(TrialOutcome {
            survived: sim.stop.is_none(),
            fall_reason: sim.stop.as_ref().map(ToString::to_string),
            t_end_s: sim.sim_time(),
        })
    }

    /// One cell, searched as [`PushSweepSettings::search`] says.
    pub fn cell(&self, direction_deg: f64, phase: f64) -> Result<PushResult, SweepError> {
        match self.settings.search {
            SweepSearch::Bisection => self.cell_bisection(direction_deg, phase),
            SweepSearch::Scan => self.cell_scan(direction_deg, phase),
        }
    }

    /// Bisection of one cell on [0, max_impulse_ns], then three checks below its result (¼, ½, ¾ of it),
    /// since nothing guarantees that survival is monotone in the impulse.
    fn cell_bisection(&self, direction_deg: f64, phase: f64) -> Result<PushResult, SweepError> {
        let s = &self.settings;
        let mut tried: Vec<(f64, bool)> = Vec::new();
        let mut trials = 0;
        let mut survives = |j: f64| -> Result<bool, SweepError> {
            let (survived, run) = self.ensemble(direction_deg, phase, j)?;
            trials += run;
            let ok = at_least_half(survived, run);
            tried.push((j, ok));
            Ok(ok)
        };
        let b = bisect_largest(0.0, s.max_impulse_ns, s.tolerance_ns, &mut survives)?;
        for frac in [0.25, 0.5, 0.75] {
            let j = frac * b.max_survived;
            if j > 0.0 {
                survives(j)?;
            }
        }
        tried.sort_by(|a, b| a.0.total_cmp(&b.0));
        let robust_impulse_ns = tried.iter().take_while(|t| t.1).last().map_or(0.0, |t| t.0);
        Ok(self.result(
            direction_deg,
            phase,
            Found {
                max_impulse_ns: b.max_survived,
                first_fall_ns: b.min_failed,
                robust_impulse_ns,
                non_monotone: tried.iter().any(|t| !t.1 && t.0 < b.max_survived),
                trials,
                curve: Vec::new(),
            },
        ))
    }

    /// Upward scan of one cell ([`scan_first_fall`] on the grid of `scan_step_ns` up to `max_impulse_ns`): the
    /// result is the last grid impulse before the first fall, and so is the conservative value.
    fn cell_scan(&self, direction_deg: f64, phase: f64) -> Result<PushResult, SweepError> {
        let s = &self.settings;
        let scan = scan_first_fall(s.scan_step(), s.max_impulse_ns, |j| {
            self.ensemble(direction_deg, phase, j)
        })?;
        Ok(self.result(
            direction_deg,
            phase,
            Found {
                max_impulse_ns: scan.last_survived,
                first_fall_ns: scan.first_failed,
                robust_impulse_ns: scan.last_survived,
                non_monotone: false,
                trials: scan.levels.iter().map(|l| l.trials).sum(),
                curve: scan.levels,
            },
        ))
    }

    /// A cell's row: what its search found, the push time and the capture bound of the cell.
    fn result(&self, direction_deg: f64, phase: f64, found: Found) -> PushResult {
        let Found {
            max_impulse_ns,
            first_fall_ns,
            robust_impulse_ns,
            non_monotone,
            trials,
            curve,
        } = found;
        let push_t_s = self.push_time(phase);
        let capture_bound_ns = self
            .bound
            .impulse_ns(push_t_s - self.pilot.pushed_swing_start_s);
        PushResult {
            direction_deg,
            phase,
            max_impulse_ns,
            first_fall_ns,
            robust_impulse_ns,
            non_monotone,
            push_t_s,
            trials,
            capture_bound_ns,
            fraction_of_bound: max_impulse_ns / capture_bound_ns,
            curve,
        }
    }

    /// Every cell, in parallel; `progress(done, total)` is called as cells finish (from worker threads).
    pub fn run(
        &self,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<PushSweepReport, SweepError> {
        self.run_shard(Shard::ALL, progress)
    }

    /// The cells of shard `shard` (cell k, directions outer, when k mod N = I), in parallel; see
    /// [`PushSweepReport::merge`] for the whole sweep from its shards.
    pub fn run_shard(
        &self,
        shard: Shard,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<PushSweepReport, SweepError> {
        let start = Instant::now();
        let cells: Vec<(f64, f64)> = self
            .settings
            .directions_deg()
            .into_iter()
            .flat_map(|d| {
                self.settings
                    .phase_fractions()
                    .into_iter()
                    .map(move |p| (d, p))
            })
            .collect();
        let n_cells = cells.len();
        let cells: Vec<(f64, f64)> = shard
            .indices(n_cells)
            .into_iter()
            .map(|k| cells[k])
            .collect();
        let total = cells.len();
        let done = AtomicUsize::new(0);
        let results = cells
            .par_iter()
            .map(|&(d, p)| {
                let r = self.cell(d, p);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                r
            })
            .collect::<Result<Vec<_>, _>>()?;
        let s = &self.settings;
        Ok(PushSweepReport {
            controller: self.pilot.controller.clone(),
            mass_kg: self.pilot.mass_kg,
            scenario: self.base.name.clone(),
            push_duration_s: s.push_duration_s,
            settle_s: s.settle_s,
            bisection_max_ns: s.max_impulse_ns,
            tolerance_ns: s.tolerance_ns,
            search: s.search.name().to_owned(),
            scan_step_ns: (s.search == SweepSearch::Scan).then_some(s.scan_step()),
            jitter_trials: s.jitter_trials,
            jitter_s: if s.jitter_trials > 1 { s.jitter_s } else { 0.0 },
            swing_foot: "left".to_owned(),
            pilot: self.pilot.clone(),
            capture_bound: self.bound,
            trials: results.iter().map(|r| r.trials).sum(),
            wall_time_s: self.pilot_wall_s + start.elapsed().as_secs_f64(),
            cells: n_cells,
            shard: (!shard.is_all()).then_some(shard),
            results,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::at_least_half;

    #[test]
    fn an_ensemble_survives_when_half_of_its_trials_do() {
        for (survived, n, want) in [
            (1, 1, true),
            (0, 1, false),
            (3, 5, true),
            (2, 5, false),
            (1, 2, true),
            (0, 5, false),
            (5, 5, true),
        ] {
            assert_eq!(at_least_half(survived, n), want, "{survived} of {n}");
        }
    }
}

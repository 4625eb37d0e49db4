//! Multi-step lateral simulation of the variable-height point mass (the plant of Algorithms 1–2), which
//! defines the "cycle" of the N-region analysis.
//!
//! - Stance CoP alternates at ±d (half the step width), starting with the left foot at +d.
//! - Each control tick of length dt: the controller is called with (y − y_CoP, ẏ), the step's nominal orbit
//!   and the time since the step started; its λ is held over the tick, and ÿ = λ (y − y_CoP) is integrated
//!   with N semi-implicit (symplectic) Euler substeps of dt/N: ẏ ← ẏ + ÿ dt/N, then y ← y + ẏ dt/N.
//! - Step switch. Algorithm 1–2 loop "while t ≤ ξT and ẏ ≥ −y₀ + ε and ẏ ≤ y₀" mixes y and ẏ; we read it in
//!   the frame of the stance foot (velocities signed so that the nominal step starts at +|ẏ₀|): the step ends
//!   when the velocity has reversed past the nominal switch, side·ẏ ≤ −|ẏ₀| + ε, or when t ≥ ξT. The
//!   third clause (ẏ ≤ ẏ₀) is dropped: read literally it would end at once every step that starts faster
//!   than nominal; a state that never reverses is caught by ξT.
//! - A **cycle is one step** (one stance phase, the paper's "period T of the LIPM").
//! - Tube: a tick is inside the tube of radius r when [`distance_to_nominal`] ≤ r, the CoM is on the inner
//!   side of the stance foot (side·(y − y_CoP) < 0) and |ẏ|/√λ_n ≤ |ẏ₀|/√λ_n + r (the nominal segment).
//! - Converged: from some cycle c on, every tick up to the last simulated cycle is inside the tube, and that
//!   is at least two cycles (c ≤ K − 2 of K simulated): one entry into the tube is not convergence.

use biped_core::Side;

use crate::controller::{Diagnostics, HeightCommand, HeightController};
use crate::error::{SettingsError, in_range, positive};
use crate::height::HeightSettings;
use crate::manifold::distance_to_nominal;
use crate::orbit::{LateralState, NominalOrbit};

/// Settings of the lateral simulation and of the tube.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LateralSimSettings {
    /// g and z_n of the nominal orbit (the band is not used here).
    pub height: HeightSettings,
    /// Nominal step time T `[s]`, in [0.1, 2]. Default 0.35.
    pub step_time: f64,
    /// Half the step width d `[m]`, in (0, 0.5]. Default 0.1 (step width 0.2 m).
    pub half_width: f64,
    /// ξ: the longest step is ξT, in [1, 5]. Default 1.3 (ξT = 0.455 s; with the default oscillation
    /// cos(ωt + φ) keeps its sign up to 0.46 s, so no oscillation sign flip comes from the phase).
    pub max_step_factor: f64,
    /// ε of the switching rule `[m/s]`, in [0, 0.1]. Default 0.
    pub switch_margin: f64,
    /// Control period dt `[s]`, in (0, 0.02]. Default 0.001 (the closed loop's 1 kHz).
    pub dt: f64,
    /// N substeps per control period, in [1, 100]. Default 4.
    pub substeps: usize,
    /// Tube radius r `[m]` (in the phase plane scaled by √λ_n), > 0. Default 0.005.
    pub tube_radius: f64,
    /// |y − y_CoP| beyond which the run is declared diverged `[m]`, > 0. Default 0.5.
    pub divergence_bound: f64,
}

impl Default for LateralSimSettings {
    fn default() -> Self {
        Self {
            height: HeightSettings::default(),
            step_time: 0.35,
            half_width: 0.1,
            max_step_factor: 1.3,
            switch_margin: 0.0,
            dt: 0.001,
            substeps: 4,
            tube_radius: 0.005,
            divergence_bound: 0.5,
        }
    }
}

impl LateralSimSettings {
    /// Checks every range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.height.validate()?;
        in_range("step_time", self.step_time, 0.1, 2.0)?;
        positive("half_width", self.half_width)?;
        in_range("half_width", self.half_width, 0.0, 0.5)?;
        in_range("max_step_factor", self.max_step_factor, 1.0, 5.0)?;
        in_range("switch_margin", self.switch_margin, 0.0, 0.1)?;
        positive("dt", self.dt)?;
        in_range("dt", self.dt, 0.0, 0.02)?;
        in_range("substeps", self.substeps as f64, 1.0, 100.0)?;
        positive("tube_radius", self.tube_radius)?;
        positive("divergence_bound", self.divergence_bound)?;
        Ok(())
    }

    /// The nominal orbit of a step on `side`.
    pub fn orbit(&self, side: Side) -> Result<NominalOrbit, SettingsError> {
        NominalOrbit::periodic(
            self.height.gravity,
            self.height.z_nominal,
            self.step_time,
            self.half_width,
            side,
        )
    }
}

/// One control tick of a simulation, for figures and logs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time since the start of the run `[s]`.
    pub t: f64,
    /// Step (cycle) index, from 0.
    pub step: usize,
    /// Time since the step started `[s]`.
    pub t_step: f64,
    /// Stance foot.
    pub side: Side,
    /// World lateral CoM position y `[m]`.
    pub y: f64,
    /// The state relative to the stance CoP.
    pub state: LateralState,
    /// The controller's command.
    pub cmd: HeightCommand,
    /// The controller's diagnostics.
    pub diag: Diagnostics,
    /// [`distance_to_nominal`] `[m]`.
    pub distance: f64,
    /// Inside the tube.
    pub in_tube: bool,
}

/// Receives every tick of a simulation.
pub trait Recorder {
    /// Called once per control tick, before the plant is integrated.
    fn record(&mut self, sample: &Sample);
}

/// Records nothing (the N-region maps).
impl Recorder for () {
    #[inline]
    fn record(&mut self, _sample: &Sample) {}
}

/// Keeps every sample.
impl Recorder for Vec<Sample> {
    fn record(&mut self, sample: &Sample) {
        self.push(*sample);
    }
}

/// The outcome of one simulation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimSummary {
    /// Steps (cycles) simulated.
    pub steps: usize,
    /// The first cycle from which every later tick (up to the last simulated cycle) is inside the tube, if the
    /// run stayed inside for at least two cycles (two steps, one period of the lateral motion) from it;
    /// `None` if one of the last two cycles left the tube, the run had fewer than two cycles, or it diverged.
    /// `Some(0)`: never left it.
    pub converged_cycle: Option<usize>,
    /// |y − y_CoP| exceeded the divergence bound (or the state stopped being finite).
    pub diverged: bool,
    /// Chattering measure ([`chattering_definition`]) over the converged cycles `[m/s³]`; `None` if not
    /// converged.
    pub chattering: Option<f64>,
    /// Ticks whose controller status was not nominal (clamps).
    pub clamped_ticks: usize,
    /// Largest |z − z_n| commanded `[m]`.
    pub max_height_deviation: f64,
}

/// Cycles (steps) a run must stay inside the tube, up to its last simulated cycle, to count as converged: two,
/// so that one entry into the tube at the last step (which the next step could leave again) is not taken for
/// convergence. Two steps are one period of the lateral motion (left and right stance).
pub(crate) const MIN_CYCLES_IN_TUBE: usize = 2;

/// The converged cycle of a run from its per-cycle "left the tube" flags: the first cycle from which every
/// later cycle stayed inside, provided that is at least [`MIN_CYCLES_IN_TUBE`] cycles; `None` otherwise.
fn converged_from(left_tube: &[bool]) -> Option<usize> {
    let first_inside = left_tube.iter().rposition(|&o| o).map_or(0, |j| j + 1);
    (left_tube.len() >= first_inside + MIN_CYCLES_IN_TUBE).then_some(first_inside)
}

/// The chattering measure used throughout: the total variation of the commanded z̈ per second of stance,
/// Σ |z̈_k − z̈_(k−1)| / (time), summed over the ticks of each step (stance switches excluded) from the
/// converged cycle on. Units `[m/s³]`. A smooth command scores a few m/s³; each sign switch of the
/// oscillation adds up to 2 A ω² |sin θ|.
pub fn chattering_definition() -> &'static str {
    "total variation of the commanded zddot per second of stance, sum |zddot_k - zddot_(k-1)| / time, \
     within steps (stance switches excluded), from the converged cycle on [m/s^3]"
}

/// Simulates `cycles` steps from `initial` (relative to the first stance CoP, the left foot at +d).
/// Returns the summary; every tick goes to `rec`.
pub fn simulate<C: HeightController + ?Sized, R: Recorder + ?Sized>(
    ctrl: &mut C,
    set: &LateralSimSettings,
    initial: LateralState,
    cycles: usize,
    rec: &mut R,
) -> Result<SimSummary, SettingsError> {
    set.validate()?;
    let mut orbit = set.orbit(Side::Left)?;
    let mut side = Side::Left;
    let mut y_cop = side.sign() * set.half_width;
    let (mut y, mut v) = (y_cop + initial.y_rel, initial.ydot);
    let h = set.dt / set.substeps as f64;
    let t_max = set.max_step_factor * set.step_time;
    let sqrt_ln = orbit.lambda_n.sqrt();
    let w_bound = orbit.ydot0.abs() / sqrt_ln + set.tube_radius;
    let v_switch = orbit.ydot0.abs() - set.switch_margin;
    let mut out = vec![false; cycles];
    let mut tv = vec![0.0; cycles];
    let mut dur = vec![0.0; cycles];
    let mut summary = SimSummary::default();
    let mut t_run = 0.0;
    ctrl.start_step(&orbit);
    'steps: for k in 0..cycles {
        let mut t = 0.0;
        let mut prev_zdd: Option<f64> = None;
        summary.steps = k + 1;
        loop {
            let x = LateralState::new(y - y_cop, v);
            let cmd = ctrl.update(x, &orbit, t);
            let diag = ctrl.diagnostics();
            if !diag.status.is_nominal() {
                summary.clamped_ticks += 1;
            }
            let dist = distance_to_nominal(x, &orbit);
            let in_tube = dist <= set.tube_radius
                && side.sign() * x.y_rel < 0.0
                && x.ydot.abs() / sqrt_ln <= w_bound;
            out[k] |= !in_tube;
            if let Some(p) = prev_zdd {
                tv[k] += (cmd.zddot - p).abs();
            }
            prev_zdd = Some(cmd.zddot);
            summary.max_height_deviation = summary
                .max_height_deviation
                .max((cmd.z - set.height.z_nominal).abs());
            rec.record(&Sample {
                t: t_run + t,
                step: k,
                t_step: t,
                side,
                y,
                state: x,
                cmd,
                diag,
                distance: dist,
                in_tube,
            });
            let lambda = cmd.lambda;
            for _ in 0..set.substeps {
                v += lambda * (y - y_cop) * h;
                y += v * h;
            }
            t += set.dt;
            if !(y.is_finite() && v.is_finite()) || (y - y_cop).abs() > set.divergence_bound {
                summary.diverged = true;
                dur[k] = t;
                break 'steps;
            }
            if side.sign() * v <= -v_switch || t >= t_max - 1e-9 {
                break;
            }
        }
        dur[k] = t;
        t_run += t;
        side = side.other();
        y_cop = side.sign() * set.half_width;
        orbit = orbit.mirrored();
        ctrl.start_step(&orbit);
    }
    if !summary.diverged {
        summary.converged_cycle = converged_from(&out);
    }
    if let Some(c) = summary.converged_cycle {
        let time: f64 = dur[c..].iter().sum();
        if time > 0.0 {
            summary.chattering = Some(tv[c..].iter().sum::<f64>() / time);
        }
    }
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constant::ConstantHeight;

    /// The converged cycle from the per-cycle "left the tube" flags: the first cycle of the final in-tube run,
    /// and only if that run is at least [`MIN_CYCLES_IN_TUBE`] = 2 cycles long.
    #[test]
    fn converged_needs_two_cycles_in_the_tube() {
        for (left, want) in [
            (&[][..], None),
            (&[false][..], None),
            (&[true][..], None),
            (&[false, false][..], Some(0)),
            (&[true, false][..], None),
            (&[false, true][..], None),
            (&[true, false, false][..], Some(1)),
            (&[true, true, false, false, false][..], Some(2)),
            (&[false, true, false, false, true, false][..], None),
            (
                &[false, true, false, false, true, false, false][..],
                Some(5),
            ),
        ] {
            assert_eq!(converged_from(left), want, "left-the-tube flags {left:?}");
        }
    }

    /// The rule in a simulation: the constant-height LIPM started on its nominal orbit stays in the tube, but
    /// one simulated cycle is not enough to call that convergence; two are.
    #[test]
    fn a_single_cycle_in_the_tube_is_not_convergence() {
        let sim = LateralSimSettings::default();
        let o = sim.orbit(Side::Left).expect("valid orbit");
        let x0 = LateralState::new(o.y0_rel, o.ydot0);
        for (cycles, want) in [(1, None), (2, Some(0)), (3, Some(0))] {
            let mut c = ConstantHeight::new(sim.height).expect("valid");
            let s = simulate(&mut c, &sim, x0, cycles, &mut ()).expect("valid sim");
            assert!(!s.diverged, "{s:?}");
            assert_eq!(
                s.converged_cycle, want,
                "{cycles} cycle(s) from the nominal start: {s:?}"
            );
        }
    }
}

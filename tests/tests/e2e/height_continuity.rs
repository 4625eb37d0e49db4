//! Issue 14, item 3: the commanded CoM height is continuous (z and ż) across stance switches and the
//! oscillation's sign flips, for every height controller; without the continuity blend it is not (negative
//! control).

use com_mid::ControllerKind;
use e2e_tests::run_scenario_edited;
use runner::record::TickRow;

/// Bound on |z̈| between two ticks used for the z test `[m/s²]`: 2g, more than any command the loop issues
/// (com-mid keeps z̈ ≥ −g, Eq. 14, and its band and λ bounds keep z̈ below g; the blend adds at most
/// 6|c₀|/τ² ≈ 8 m/s² for a 3 cm jump over 0.15 s).
const ZDDOT_BOUND: f64 = 2.0 * 9.81;
/// Bound on |z⃛| used for the ż test `[m/s³]`: the largest rates are the smoothing law's |λ̇| z ≤ β z ≈ 80 and
/// the blend's 12|c₀|/τ³ ≈ 110 for a 3 cm jump; 1000 leaves a factor ≈ 10 and is still 200× below what a
/// jump of ż of 0.2 m/s (a sign flip, 2Aω cos θ) would need within one tick.
const ZDDDOT_BOUND: f64 = 1000.0;

/// The ticks where z or ż moves more than a continuous command can in one tick: |Δz| ≤ dt·max|ż| +
/// dt²·Z̈/2 and |Δż| ≤ dt·max|z̈| + dt²·Z⃛/2 (Taylor, the max over the two ends of the tick).
fn jumps(rows: &[TickRow]) -> Vec<(f64, f64, f64)> {
    rows.windows(2)
        .filter_map(|w| {
            let (a, b) = (&w[0], &w[1]);
            let dt = b.t - a.t;
            let dz = (b.z_des - a.z_des).abs();
            let dzd = (b.zdot_des - a.zdot_des).abs();
            let z_ok =
                dz <= dt * a.zdot_des.abs().max(b.zdot_des.abs()) + 0.5 * dt * dt * ZDDOT_BOUND;
            let zd_ok =
                dzd <= dt * a.zddot_des.abs().max(b.zddot_des.abs()) + 0.5 * dt * dt * ZDDDOT_BOUND;
            (!(z_ok && zd_ok)).then_some((b.t, dz, dzd))
        })
        .collect()
}

fn run(kind: ControllerKind, coupling: &str) -> Vec<TickRow> {
    let sim = run_scenario_edited("stepping_in_place", coupling, |s| {
        s.height_controller.kind = kind;
        s.duration_s = 4.0;
    });
    assert!(sim.stop.is_none(), "{kind:?} fell: {:?}", sim.stop);
    assert!(sim.steps.len() >= 8, "{kind:?}: {} steps", sim.steps.len());
    sim.rows
}

#[test]
fn the_commanded_height_is_continuous_for_every_controller() {
    for kind in [
        ControllerKind::Constant,
        ControllerKind::Oscillation,
        ControllerKind::Smoothing,
        ControllerKind::Hybrid,
    ] {
        let rows = run(kind, "");
        let j = jumps(&rows);
        assert!(
            j.is_empty(),
            "{kind:?}: {} jumps, first (t, |Δz|, |Δż|) {:?}",
            j.len(),
            &j[..j.len().min(5)]
        );
    }
}

/// Negative control: com-mid's per-step command as is (no blend, raw stance sole) jumps at the stance
/// switches: the oscillation restarts at z_n + A sin φ ≈ z_n + 1.6 cm after ending near z_n − 1.6 cm.
#[test]
fn without_the_blend_the_oscillation_jumps_at_stance_switches() {
    let rows = run(
        ControllerKind::Oscillation,
        "[height_controller.coupling]\nblend_time_s = 0.0\nground_time_constant_s = 0.0\n",
    );
    let j = jumps(&rows);
    let biggest = j.iter().map(|x| x.1).fold(0.0, f64::max);
    assert!(
        j.len() >= 8 && biggest > 0.01,
        "expected a jump of more than 1 cm at most switches: {} jumps, largest {biggest} m",
        j.len()
    );
}

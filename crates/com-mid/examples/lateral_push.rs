//! A user of `com-mid` alone: the lateral CoM motion of a stepping-in-place biped (z_n = 0.79 m,
//! T = 0.35 s, step width 0.2 m) after a disturbance, under constant height and under the hybrid
//! controller. Run: `cargo run -p com-mid --example lateral_push`.

use biped_core::Side;
use com_mid::{
    ControllerKind, ControllerSet, HeightController, LateralSimSettings, LateralState, Sample,
    simulate,
};

fn main() -> Result<(), com_mid::SettingsError> {
    let sim = LateralSimSettings::default();
    let orbit = sim.orbit(Side::Left)?;
    println!(
        "nominal orbit of a left step: y0 - y_cop = {:.4} m, ydot0 = {:.4} m/s, lambda_n = {:.3} 1/s^2",
        orbit.y0_rel, orbit.ydot0, orbit.lambda_n
    );
    // The step starts 1 cm closer to the stance foot than planned (e.g. after a push).
    let x0 = LateralState::new(orbit.y0_rel + 0.01, orbit.ydot0);
    for kind in [ControllerKind::Constant, ControllerKind::Hybrid] {
        let mut ctrl = kind.build(&ControllerSet::default())?;
        let mut samples: Vec<Sample> = Vec::new();
        let summary = simulate(&mut ctrl, &sim, x0, 8, &mut samples)?;
        println!(
            "\n{}: converged cycle {:?}",
            ctrl.name(),
            summary.converged_cycle
        );
        println!("  step  duration[s]  max distance[mm]  z range [m]");
        for step in 0..summary.steps {
            let s: Vec<&Sample> = samples.iter().filter(|s| s.step == step).collect();
            let dmax = s.iter().map(|s| s.distance).fold(0.0, f64::max);
            let zmin = s.iter().map(|s| s.cmd.z).fold(f64::INFINITY, f64::min);
            let zmax = s.iter().map(|s| s.cmd.z).fold(0.0, f64::max);
            let dur = s.last().map_or(0.0, |s| s.t_step + sim.dt);
            println!(
                "  {step:>4}  {dur:>11.3}  {:>16.2}  {zmin:.3}..{zmax:.3}",
                1e3 * dmax
            );
        }
    }
    Ok(())
}

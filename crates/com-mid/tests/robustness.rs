//! Bad input gives errors (setup) or a reported, safe tick (runtime), never a panic or a NaN.

use biped_core::{OutOfRange, Range, Side};
use com_mid::{
    ControllerKind, ControllerSet, HeightController, HeightSettings, HybridSettings,
    LateralSimSettings, LateralState, NominalOrbit, OscillationSettings, SettingsError,
    SmoothingSettings,
};

#[test]
fn invalid_settings_are_errors() {
    let osc = OscillationSettings {
        omega: 20.0,
        phase: 0.0,
        ..Default::default()
    };
    assert!(
        matches!(
            osc.validate(),
            Err(SettingsError::OscillationTooStrong { .. })
        ),
        "|A|ω² = 16 > g"
    );
    let h = HeightSettings {
        z_nominal: -0.1,
        ..Default::default()
    };
    assert_eq!(
        h.validate(),
        Err(SettingsError::OutOfRange(OutOfRange {
            name: "z_nominal",
            value: -0.1,
            range: Range::open(0.0, f64::INFINITY),
        }))
    );
    let sm = SmoothingSettings {
        alpha2: -0.5,
        ..Default::default()
    };
    assert_eq!(
        sm.validate(),
        Err(SettingsError::OutOfRange(OutOfRange {
            name: "alpha2",
            value: -0.5,
            range: Range::closed_open(0.0, f64::INFINITY),
        }))
    );
    let hy = HybridSettings {
        eta_distance_on: 0.01,
        eta_distance_full: 0.005,
        ..Default::default()
    };
    assert!(matches!(
        hy.validate(),
        Err(SettingsError::OutOfRange(OutOfRange {
            name: "eta_distance_full",
            ..
        }))
    ));
    let mut hy = HybridSettings::default();
    hy.smoothing.height.z_nominal = 0.8;
    assert!(matches!(
        hy.validate(),
        Err(SettingsError::Mismatch {
            name: "z_nominal",
            ..
        })
    ));
    let sim = LateralSimSettings {
        dt: f64::NAN,
        ..Default::default()
    };
    assert!(matches!(
        sim.validate(),
        Err(SettingsError::OutOfRange(OutOfRange { name: "dt", .. }))
    ));
    let mut set = ControllerSet::default();
    set.oscillation.amplitude = -0.01;
    assert!(
        ControllerKind::Oscillation.build(&set).is_err(),
        "negative amplitude must be rejected"
    );
}

#[test]
fn nan_state_orbit_or_time_keeps_the_last_command_and_reports_it() {
    let set = ControllerSet::default();
    let o = NominalOrbit::periodic(9.81, 0.79, 0.35, 0.1, Side::Left).expect("orbit");
    let bad_orbit = NominalOrbit {
        lambda_n: -1.0,
        ..o
    };
    for kind in ControllerKind::ALL {
        let mut c = kind.build(&set).expect("valid");
        c.start_step(&o);
        let good = c.update(LateralState::new(o.y0_rel, o.ydot0), &o, 0.001);
        for (x, orb, t) in [
            (LateralState::new(f64::NAN, 0.1), o, 0.002),
            (LateralState::new(-0.1, f64::INFINITY), o, 0.002),
            (LateralState::new(-0.1, 0.1), bad_orbit, 0.002),
            (LateralState::new(-0.1, 0.1), o, f64::NAN),
        ] {
            let cmd = c.update(x, &orb, t);
            assert_eq!(
                cmd,
                good,
                "{}: bad input must keep the last command",
                kind.name()
            );
            assert!(
                c.diagnostics().status.input_rejected,
                "{}: rejection must be reported",
                kind.name()
            );
        }
    }
}

#[test]
fn wild_but_finite_inputs_give_finite_commands_in_the_band() {
    let set = ControllerSet::default();
    let o = NominalOrbit::periodic(9.81, 0.79, 0.35, 0.1, Side::Left).expect("orbit");
    for kind in ControllerKind::ALL {
        let mut c = kind.build(&set).expect("valid");
        let mut t = 0.0;
        for k in 0..3000 {
            // Huge states, time going backwards every 700 ticks (taken as a new step), big time gaps.
            let x = LateralState::new(
                1e3 * ((k as f64) * 0.37).sin(),
                -1e4 * ((k as f64) * 0.11).cos(),
            );
            t = if k % 700 == 0 {
                0.0
            } else {
                t + if k % 97 == 0 { 5.0 } else { 0.001 }
            };
            let cmd = c.update(x, &o, t);
            assert!(
                cmd.z.is_finite()
                    && cmd.zdot.is_finite()
                    && cmd.zddot.is_finite()
                    && cmd.lambda.is_finite(),
                "{}: non-finite command {cmd:?}",
                kind.name()
            );
            assert!(
                (cmd.z - 0.79).abs() <= 0.04 + 1e-12,
                "{}: z = {} outside the band",
                kind.name(),
                cmd.z
            );
            assert!(
                cmd.lambda > 0.0,
                "{}: λ = {} must stay > 0 (Eq. 14)",
                kind.name(),
                cmd.lambda
            );
        }
    }
}

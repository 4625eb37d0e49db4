//! Foot placement (Eq. 45) clamps, the swing trajectory, and the settings checks of the walking parts.

use biped_core::Side;
use nalgebra::Vector3;
use proptest::prelude::*;
use wbos_low::foot_placement::{FootPlacementInput, FootPlacementSettings, place_foot};
use wbos_low::gait::GaitSettings;
use wbos_low::swing::{SwingSettings, swing_target};

fn input(side: Side) -> FootPlacementInput {
    FootPlacementInput {
        p_stance: Vector3::new(0.0, if side == Side::Left { -0.1 } else { 0.1 }, 0.01),
        com: Vector3::new(0.0, 0.0, 0.8),
        com_vel: Vector3::zeros(),
        p_torso: Vector3::new(0.0, 0.0, 0.77),
        heading: 0.0,
        swing_side: side,
        t_remaining: 0.35,
        step_time: 0.35,
        step_length: 0.0,
        half_width: 0.1,
        landing_z: 0.01,
    }
}

#[test]
fn eq45_periodic_gait_lands_on_the_planned_foothold() {
    // Undisturbed periodic LIPM gait: at lift-off the CoM is d toward the swing side of the stance foot with the
    // orbit's velocity; the rule must then put the foot exactly 2d beside and ℓ ahead of the stance foot.
    let s = FootPlacementSettings::default();
    let (d, l, t) = (0.1, 0.2, 0.35);
    let z = 0.8 - 0.01;
    let w = (9.81f64 / z).sqrt();
    let (c, sh) = ((w * t).cosh(), (w * t).sinh());
    // Lateral orbit (stance-relative): y(0) = y(T) = d ⇒ ẏ(0) = d ω (1 − c)/s. Sagittal: x(0) = −ℓ/2,
    // x(T) = ℓ/2 ⇒ ẋ(0) = ω ℓ/2 (1 + c)/s.
    let mut inp = input(Side::Left);
    inp.com = inp.p_stance + Vector3::new(-l / 2.0, d, z);
    inp.com_vel = Vector3::new(w * l / 2.0 * (1.0 + c) / sh, d * w * (1.0 - c) / sh, 0.0);
    inp.step_length = l;
    inp.half_width = d;
    inp.p_torso = inp.com - Vector3::new(0.0, 0.0, 0.03);
    let p = place_foot(&s, &inp);
    let expected = inp.p_stance + Vector3::new(l, 2.0 * d, 0.0);
    assert!(
        (p.target.xy() - expected.xy()).norm() < 1e-12,
        "target {} vs planned {}",
        p.target,
        expected
    );
    assert!(!p.clamped_reach && !p.clamped_crossing);
    assert!((p.lambda - 1.0 / w).abs() < 1e-12);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn eq45_target_stays_in_reach_and_never_crosses(
        left in any::<bool>(), vx in -3.0..3.0f64, vy in -3.0..3.0f64, cx in -0.3..0.3f64, cy in -0.3..0.3f64,
        heading in -3.1..3.1f64, t_rem in 0.0..0.5f64, len in -0.3..0.5f64,
    ) {
        let side = if left { Side::Left } else { Side::Right };
        let s = FootPlacementSettings::default();
        let mut inp = input(side);
        inp.com = Vector3::new(cx, cy, 0.8);
        inp.com_vel = Vector3::new(vx, vy, 0.0);
        inp.heading = heading;
        inp.t_remaining = t_rem;
        inp.step_length = len;
        // Stance foot 0.1 m to the stance side of the torso, in the heading frame.
        let y_h = Vector3::new(-heading.sin(), heading.cos(), 0.0);
        inp.p_torso = Vector3::new(cx, cy, 0.77);
        inp.p_stance = inp.p_torso - y_h * (0.1 * side.sign()) - Vector3::new(0.0, 0.0, 0.76);
        let p = place_foot(&s, &inp);
        let dist = (p.target - inp.p_torso).norm();
        prop_assert!(dist < s.reach, "reach: ‖r_foot − r_torso‖ = {} ≥ l = {}", dist, s.reach);
        let lateral = side.sign() * (p.target - inp.p_stance).dot(&y_h);
        prop_assert!(lateral >= s.min_width - 1e-9, "crossing: lateral {} < {}", lateral, s.min_width);
        // Inputs that need no clamp are left alone (clamps are not applied for nothing).
        if !p.clamped_reach && !p.clamped_crossing {
            let e = (1.0 / p.lambda * inp.step_time).exp();
            let x_h = Vector3::new(heading.cos(), heading.sin(), 0.0);
            let raw = Vector3::new(p.predicted.x, p.predicted.y, 0.0) - x_h * (len / (e - 1.0))
                + y_h * (side.sign() * 0.2 / (e + 1.0));
            prop_assert!((p.target.xy() - raw.xy()).norm() < 1e-12);
        }
    }
}

#[test]
fn clamps_report_when_they_act() {
    let s = FootPlacementSettings::default();
    let mut inp = input(Side::Left);
    inp.com_vel = Vector3::new(5.0, 0.0, 0.0); // a huge forward push
    let p = place_foot(&s, &inp);
    assert!(p.clamped_reach, "{p:?}");
    inp.com_vel = Vector3::new(0.0, -2.0, 0.0); // pushed toward the stance side: would cross
    let p = place_foot(&s, &inp);
    assert!(p.clamped_crossing, "{p:?}");
    assert!(p.target.y - inp.p_stance.y >= s.min_width - 1e-12);
}

#[test]
fn swing_starts_at_lift_off_peaks_and_aims_below_ground() {
    let s = SwingSettings::default();
    let lift = Vector3::new(0.0, 0.1, 0.01);
    let target = Vector3::new(0.3, 0.1, 0.01);
    let t0 = swing_target(&s, &lift, &target, 0.0, 0.35);
    assert!((t0.pos - lift).norm() < 1e-12 && t0.vel.xy().norm() < 1e-12);
    let mid = swing_target(&s, &lift, &target, 0.175, 0.35);
    // At φ = ½ the blend is ½ and the sine at its apex: z = 0.01 + ½(−0.03) + 0.06.
    assert!(
        (mid.pos.z - (0.01 - 0.015 + 0.06)).abs() < 1e-12,
        "apex z {}",
        mid.pos.z
    );
    let end = swing_target(&s, &lift, &target, 0.35, 0.35);
    assert!(
        (end.pos - Vector3::new(0.3, 0.1, -0.02)).norm() < 1e-12,
        "end {}",
        end.pos
    );
    // Velocities are the derivatives of the positions (central differences, error O(h²)).
    let h = 1e-6;
    for t in [0.05, 0.1, 0.2, 0.3] {
        let a = swing_target(&s, &lift, &target, t - h, 0.35);
        let b = swing_target(&s, &lift, &target, t + h, 0.35);
        let c = swing_target(&s, &lift, &target, t, 0.35);
        assert!(
            ((b.pos - a.pos) / (2.0 * h) - c.vel).norm() < 1e-6,
            "vel at {t}"
        );
        assert!(
            ((b.vel - a.vel) / (2.0 * h) - c.acc).norm() < 1e-4,
            "acc at {t}"
        );
    }
    // The foot is descending at the end of the swing.
    assert!(swing_target(&s, &lift, &target, 0.34, 0.35).vel.z < 0.0);
}

#[test]
fn walking_settings_validate() {
    assert!(GaitSettings::default().validate().is_ok());
    assert!(
        GaitSettings {
            min_swing_fraction: 1.5,
            ..GaitSettings::default()
        }
        .validate()
        .is_err()
    );
    assert!(
        FootPlacementSettings {
            reach: -1.0,
            ..FootPlacementSettings::default()
        }
        .validate()
        .is_err()
    );
    assert!(
        SwingSettings {
            apex_height: f64::NAN,
            ..SwingSettings::default()
        }
        .validate()
        .is_err()
    );
}

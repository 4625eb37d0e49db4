//! The yaw targets of a swing for a robot with hip yaw: the torso turns from the previous step's heading (the
//! stance foot's) and the swing foot from the heading it landed with two steps before, both to this step's
//! heading, along min-jerk ramps over the swing, so the desired yaws have no jump at a lift-off or a touchdown
//! (the planned headings change step by step, Eq. 6's turning footholds).

use wbos_low::{ScalarTarget, wrap_angle};

/// The heading `[rad]` at `t_in` `[s]` into a swing of `duration` `[s]` that turns from `from` to `to`
/// (the shorter way round): `ψ = from + Δ s(φ)`, `φ = t_in / duration` clamped to [0, 1],
/// `s = 10φ³ − 15φ⁴ + 6φ⁵`, with its rate `Δ s'(φ) / duration` [rad/s] and acceleration
/// `Δ s''(φ) / duration²` [rad/s²] (both 0 at lift-off and touchdown, and after it).
pub fn heading_ramp(from: f64, to: f64, t_in: f64, duration: f64) -> ScalarTarget {
    let delta = wrap_angle(to - from);
    let d = duration.max(1e-3);
    let phi = (t_in / d).clamp(0.0, 1.0);
    let (p2, p3) = (phi * phi, phi * phi * phi);
    let s = p3 * (10.0 - 15.0 * phi + 6.0 * p2);
    let inside = t_in > 0.0 && t_in < d;
    let (ds, dds) = if inside {
        (
            30.0 * p2 * (1.0 - phi) * (1.0 - phi),
            60.0 * phi - 180.0 * p2 + 120.0 * p3,
        )
    } else {
        (0.0, 0.0)
    };
    ScalarTarget {
        pos: wrap_angle(from + delta * s),
        vel: delta * ds / d,
        acc: delta * dds / (d * d),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Starts at `from`, ends at `to`, at rest at both ends, and holds `to` after the touchdown.
    #[test]
    fn ramp_ends_at_rest_on_both_headings() {
        let (a, b, d) = (0.2, 0.5, 0.4);
        let start = heading_ramp(a, b, 0.0, d);
        let end = heading_ramp(a, b, d, d);
        assert_eq!((start.pos, start.vel, start.acc), (a, 0.0, 0.0));
        assert!((end.pos - b).abs() < 1e-15 && end.vel == 0.0 && end.acc == 0.0);
        assert_eq!(heading_ramp(a, b, 2.0 * d, d).pos, end.pos);
        // Half way: half the turn, the peak rate 15/8 Δ/T, no acceleration.
        let mid = heading_ramp(a, b, 0.5 * d, d);
        assert!((mid.pos - 0.35).abs() < 1e-12, "{mid:?}");
        assert!((mid.vel - 15.0 / 8.0 * 0.3 / d).abs() < 1e-12, "{mid:?}");
        assert!(mid.acc.abs() < 1e-9, "{mid:?}");
    }

    /// The rate and acceleration are the derivatives of the position: central differences over 1 µs agree
    /// to 1e-6 relative (the truncation error of a central difference is O(h²) on these smooth polynomials).
    #[test]
    fn rate_and_acceleration_are_the_derivatives() {
        let (a, b, d, h) = (-0.3, 0.4, 0.5, 1e-6);
        for k in 1..20 {
            let t = d * f64::from(k) / 20.0;
            let (m, p, c) = (
                heading_ramp(a, b, t - h, d),
                heading_ramp(a, b, t + h, d),
                heading_ramp(a, b, t, d),
            );
            let vel = (p.pos - m.pos) / (2.0 * h);
            let acc = (p.vel - m.vel) / (2.0 * h);
            assert!(
                (vel - c.vel).abs() < 1e-6 * (1.0 + c.vel.abs()),
                "t {t}: {vel} vs {}",
                c.vel
            );
            assert!(
                (acc - c.acc).abs() < 1e-5 * (1.0 + c.acc.abs()),
                "t {t}: {acc} vs {}",
                c.acc
            );
        }
    }

    /// Across ±π the ramp turns the short way (0.2 rad), not the long way round.
    #[test]
    fn ramp_turns_the_short_way_across_pi() {
        let (a, b) = (3.04, -3.04);
        let turn = std::f64::consts::TAU - 6.08;
        let mid = heading_ramp(a, b, 0.2, 0.4);
        assert!(
            (wrap_angle(mid.pos - a) - 0.5 * turn).abs() < 1e-12,
            "{mid:?}"
        );
        assert!(mid.vel > 0.0, "turns counter-clockwise: {mid:?}");
    }
}

//! Settings of the push sweep.

use super::error::SweepError;

/// How a cell of the push sweep searches for its largest survived impulse.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SweepSearch {
    /// Bisection on [0, `max_impulse_ns`] to `tolerance_ns`: 9 impulses per cell (and 3 checks below), but it
    /// assumes survival is monotone in the impulse, and where a cell has a hole its second probe decides which
    /// edge it reports. The quick look.
    Bisection,
    /// Upward scan on the grid `scan_step_ns, 2 scan_step_ns, …` up to `max_impulse_ns`, stopping at the first
    /// impulse that falls ([`super::scan_first_fall`]): the lower edge of the cell's first hole, every impulse below it on
    /// the grid tried and survived. About 40 impulses per cell at 0.5 N·s. The default: it is the guarantee a
    /// user can rely on, and the measure by which controllers are compared (docs/robustness.md).
    #[default]
    Scan,
}

impl SweepSearch {
    /// `"bisection"` or `"scan"`, as in `push_sweep.json` and `--search`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bisection => "bisection",
            Self::Scan => "scan",
        }
    }

    /// Parses [`name`](Self::name); the error names the choices.
    pub fn parse(text: &str) -> Result<Self, String> {
        match text {
            "bisection" => Ok(Self::Bisection),
            "scan" => Ok(Self::Scan),
            other => Err(format!(
                "unknown search `{other}` (expected bisection or scan)"
            )),
        }
    }
}

/// How the push sweep pushes and judges. Defaults in [`Default`].
#[derive(Debug, Clone, PartialEq)]
pub struct PushSweepSettings {
    /// Push directions, evenly spaced over 360° starting at 0° (forward, +x; 90° = left, +y), in [1, 360].
    pub directions: usize,
    /// Swing phases per direction, in [1, 20]: phase j of n is the fraction (j + ½)/n of the pushed swing.
    pub phases: usize,
    /// Duration of a push `[s]`, in (0, 0.5]. Default 2 ms, the paper's (Fig. 12): an impulsive push, the case of
    /// the capture-point bound J/m = ω l e^(−ω Δt) (the CoM velocity jumps by J/m before the next step).
    pub push_duration_s: f64,
    /// The pushed swing is the first swing of the left foot (right foot in stance) that starts at or after
    /// this time `[s]`, in [0, 60]: late enough for the gait to be periodic.
    pub push_after_s: f64,
    /// Simulated time after the push start that must pass without a fall `[s]`, in [0.5, 60].
    pub settle_s: f64,
    /// Duration of the pilot run without a push `[s]`, ≥ push_after_s + 1: it times the pushed swing and gives
    /// the height metrics.
    pub pilot_s: f64,
    /// Largest impulse tried [N·s], in (0, 1000]: the bisection's upper end, the scan's top; a cell surviving
    /// it is reported as capped.
    pub max_impulse_ns: f64,
    /// Bisection stops when the bracket is this narrow [N·s], in (0, max_impulse_ns).
    pub tolerance_ns: f64,
    /// Point of application in the torso frame `[m]`; default (`None`) the torso link's CoM from the URDF
    /// ((0, 0, 0.25) for `biped`, docs/robot.md), so that the line of action of every horizontal push passes
    /// through it (no yaw moment), as a push normal to a face would.
    pub p_torso_point_m: Option<[f64; 3]>,
    /// Height of the torso origin (the hip line) above the sole in the nominal stance `h` `[m]`, in (0, 5]:
    /// the point-foot capture bound's horizontal reach `√(l² − h²)` (`sweep::capture_bound`). Default (`None`)
    /// the torso height of the robot's standing pose on the plant (0.7615 m for `biped`: 0.80 cos 0.35 + 0.01).
    pub hip_height_m: Option<f64>,
    /// Trials per impulse, in [1, 15]: the push start is spread evenly over ±[`jitter_s`](Self::jitter_s)
    /// around the phase's time and the impulse counts as survived when at least half of the trials survive
    /// (their median outcome; the trials stop once it is decided). Default 5. The closed loop is chaotic at
    /// the margin: a 10⁻¹³ s change of the push time moves a cell's bisection result by ±1 N·s
    /// (docs/robustness.md), so a comparison of controllers cell by cell needs the ensemble; 1 is the quick
    /// look.
    pub jitter_trials: usize,
    /// Half-width of the spread of push start times of an ensemble `[s]`, in [0, 0.05]. Default 0.002
    /// (±2 ms, 0.6 % of a 0.31 s swing: the same phase to the eye).
    pub jitter_s: f64,
    /// How each cell searches; default [`SweepSearch::Scan`].
    pub search: SweepSearch,
    /// Grid spacing of [`SweepSearch::Scan`] [N·s], in [1e-4, max_impulse_ns]. Default (`None`) 1/80 of
    /// `max_impulse_ns`, so that the grid scales with the range asked for a robot: 0.5 N·s at the default
    /// 40 N·s (2.5 % of a 20 N·s cell of the 30 kg robot, a quarter of the 10 % margin of issue 14's
    /// comparison), 0.02 N·s at the 1.6 N·s of the 2 kg robot.
    pub scan_step_ns: Option<f64>,
}

impl Default for PushSweepSettings {
    fn default() -> Self {
        Self {
            directions: 8,
            phases: 3,
            push_duration_s: 0.002,
            push_after_s: 2.0,
            settle_s: 3.0,
            pilot_s: 6.0,
            max_impulse_ns: 40.0,
            tolerance_ns: 0.25,
            p_torso_point_m: None,
            hip_height_m: None,
            jitter_trials: 5,
            jitter_s: 0.002,
            search: SweepSearch::Scan,
            scan_step_ns: None,
        }
    }
}

fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    reason: &'static str,
) -> Result<(), SweepError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SweepError::Invalid {
            field,
            value,
            reason,
        })
    }
}

impl PushSweepSettings {
    /// Checks every range of the field docs; the error names the field and its value.
    pub fn validate(&self) -> Result<(), SweepError> {
        let d = self.directions as f64;
        check(
            "directions",
            d,
            (1.0..=360.0).contains(&d),
            "must be in [1, 360]",
        )?;
        let p = self.phases as f64;
        check("phases", p, (1.0..=20.0).contains(&p), "must be in [1, 20]")?;
        let v = self.push_duration_s;
        check(
            "push_duration_s",
            v,
            v > 0.0 && v <= 0.5,
            "must be in (0, 0.5] s",
        )?;
        let v = self.push_after_s;
        check(
            "push_after_s",
            v,
            (0.0..=60.0).contains(&v),
            "must be in [0, 60] s",
        )?;
        let v = self.settle_s;
        check(
            "settle_s",
            v,
            (0.5..=60.0).contains(&v),
            "must be in [0.5, 60] s",
        )?;
        let v = self.pilot_s;
        check(
            "pilot_s",
            v,
            v >= self.push_after_s + 1.0 && v <= 120.0,
            "must be at least push_after_s + 1 s and at most 120 s",
        )?;
        let v = self.max_impulse_ns;
        check(
            "max_impulse_ns",
            v,
            v > 0.0 && v <= 1000.0,
            "must be in (0, 1000] N·s",
        )?;
        let v = self.tolerance_ns;
        check(
            "tolerance_ns",
            v,
            v > 0.0 && v < self.max_impulse_ns,
            "must be in (0, max_impulse_ns) N·s",
        )?;
        let k = self.jitter_trials as f64;
        check(
            "jitter_trials",
            k,
            (1.0..=15.0).contains(&k),
            "must be in [1, 15]",
        )?;
        let v = self.jitter_s;
        check(
            "jitter_s",
            v,
            (0.0..=0.05).contains(&v),
            "must be in [0, 0.05] s",
        )?;
        if let Some(v) = self.scan_step_ns {
            check(
                "scan_step_ns",
                v,
                v >= 1e-4 && v <= self.max_impulse_ns,
                "must be in [1e-4, max_impulse_ns] N·s",
            )?;
        }
        for (i, v) in self.p_torso_point_m.iter().flatten().enumerate() {
            check(
                [
                    "p_torso_point_m[0]",
                    "p_torso_point_m[1]",
                    "p_torso_point_m[2]",
                ][i],
                *v,
                v.abs() <= 1.0,
                "must be within 1 m of the torso frame",
            )?;
        }
        if let Some(v) = self.hip_height_m {
            check(
                "hip_height_m",
                v,
                v > 0.0 && v <= 5.0,
                "must be in (0, 5] m",
            )?;
        }
        Ok(())
    }

    /// Push directions `[deg]`.
    pub fn directions_deg(&self) -> Vec<f64> {
        (0..self.directions)
            .map(|i| 360.0 * i as f64 / self.directions as f64)
            .collect()
    }

    /// Swing phases (fractions of the pushed swing).
    pub fn phase_fractions(&self) -> Vec<f64> {
        (0..self.phases)
            .map(|j| (j as f64 + 0.5) / self.phases as f64)
            .collect()
    }

    /// The scan's grid spacing [N·s]: [`scan_step_ns`](Self::scan_step_ns), or 1/80 of `max_impulse_ns`.
    pub fn scan_step(&self) -> f64 {
        self.scan_step_ns.unwrap_or(self.max_impulse_ns / 80.0)
    }

    /// Offsets of the push start of an ensemble's trials from the phase's time `[s]`: evenly spaced over
    /// ±[`jitter_s`](Self::jitter_s), symmetric about 0 (one trial: 0).
    pub fn jitter_offsets_s(&self) -> Vec<f64> {
        let k = self.jitter_trials;
        if k <= 1 {
            return vec![0.0];
        }
        (0..k)
            .map(|i| self.jitter_s * (2.0 * i as f64 / (k - 1) as f64 - 1.0))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_spread_evenly() {
        let s = PushSweepSettings::default();
        s.validate().expect("defaults valid");
        assert_eq!(
            s.directions_deg(),
            vec![0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0]
        );
        let ph = s.phase_fractions();
        assert_eq!(ph.len(), 3);
        // (j + ½)/3; 1e-15 covers the rounding of the division.
        for (got, want) in ph.iter().zip([1.0 / 6.0, 0.5, 5.0 / 6.0]) {
            assert!((got - want).abs() < 1e-15, "{got} vs {want}");
        }
    }

    #[test]
    fn search_names_round_trip_and_errors_name_the_choices() {
        for s in [SweepSearch::Bisection, SweepSearch::Scan] {
            assert_eq!(SweepSearch::parse(s.name()), Ok(s));
        }
        let e = SweepSearch::parse("grid").expect_err("unknown");
        assert!(e.contains("grid") && e.contains("bisection or scan"), "{e}");
        let d = PushSweepSettings::default();
        assert_eq!(d.search, SweepSearch::Scan);
        // The grid follows the range: 40/80 and 1.6/80 N·s (exact in binary floating point up to one rounding).
        assert_eq!(d.scan_step(), 0.5);
        let small = PushSweepSettings {
            max_impulse_ns: 1.6,
            ..d.clone()
        };
        assert!((small.scan_step() - 0.02).abs() < 1e-15);
        let given = PushSweepSettings {
            scan_step_ns: Some(0.25),
            ..d
        };
        assert_eq!(given.scan_step(), 0.25);
    }

    #[test]
    fn jitter_offsets_are_symmetric_and_span_the_spread() {
        let one = PushSweepSettings {
            jitter_trials: 1,
            ..Default::default()
        };
        assert_eq!(one.jitter_offsets_s(), vec![0.0]);
        let five = PushSweepSettings {
            jitter_trials: 5,
            ..Default::default()
        };
        let o = five.jitter_offsets_s();
        // 1e-18 s covers the rounding of 2i/(k − 1) − 1 times 2 ms.
        for (got, want) in o.iter().zip([-0.002, -0.001, 0.0, 0.001, 0.002]) {
            assert!((got - want).abs() < 1e-18, "{got} vs {want}");
        }
    }

    #[test]
    fn each_bad_value_is_named() {
        let cases: Vec<(&str, PushSweepSettings)> = vec![
            (
                "directions",
                PushSweepSettings {
                    directions: 0,
                    ..Default::default()
                },
            ),
            (
                "phases",
                PushSweepSettings {
                    phases: 21,
                    ..Default::default()
                },
            ),
            (
                "jitter_trials",
                PushSweepSettings {
                    jitter_trials: 0,
                    ..Default::default()
                },
            ),
            (
                "jitter_s",
                PushSweepSettings {
                    jitter_s: -0.001,
                    ..Default::default()
                },
            ),
            (
                "push_duration_s",
                PushSweepSettings {
                    push_duration_s: f64::NAN,
                    ..Default::default()
                },
            ),
            (
                "settle_s",
                PushSweepSettings {
                    settle_s: 0.1,
                    ..Default::default()
                },
            ),
            (
                "pilot_s",
                PushSweepSettings {
                    pilot_s: 2.5,
                    ..Default::default()
                },
            ),
            (
                "max_impulse_ns",
                PushSweepSettings {
                    max_impulse_ns: -1.0,
                    ..Default::default()
                },
            ),
            (
                "tolerance_ns",
                PushSweepSettings {
                    tolerance_ns: 50.0,
                    ..Default::default()
                },
            ),
            (
                "scan_step_ns",
                PushSweepSettings {
                    scan_step_ns: Some(0.0),
                    ..Default::default()
                },
            ),
            (
                "p_torso_point_m[2]",
                PushSweepSettings {
                    p_torso_point_m: Some([0.0, 0.0, 3.0]),
                    ..Default::default()
                },
            ),
        ];
        for (field, s) in cases {
            match s.validate() {
                Err(SweepError::Invalid { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: expected Invalid, got {other:?}"),
            }
        }
    }
}

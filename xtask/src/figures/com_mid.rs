//! Figures of Section 4 (Fig. 5–10) from `com-mid`, with the crate's default (robot) settings.
//!
//! Phase portraits are drawn in the stance-foot frame of a left step: each step's state is mirrored by the
//! stance side, (side · (y − y_CoP), side · ẏ), so that every step overlays the same nominal segment.

use biped_core::Side;
use std::path::{Path, PathBuf};

use com_mid::{
    ControllerKind, ControllerSet, LateralSimSettings, LateralState, NRegionSettings, NominalOrbit,
    Sample, manifold_s, n_region, simulate,
};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::palette::palette;
use crate::roa::{draw_map, register_fonts};

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Writes Fig. 5–10 into `out` and returns their paths.
pub fn write_all(out: &Path) -> Result<Vec<PathBuf>, String> {
    register_fonts();
    let sim = LateralSimSettings::default();
    let set = ControllerSet::default();
    let orbit = sim.orbit(Side::Left).map_err(err)?;
    let mut files = Vec::new();
    let figs: [(&str, FigFn); 6] = [
        ("fig5_manifold_subspaces.png", fig5),
        ("fig6_oscillation.png", fig6),
        ("fig7_smoothing_vs_oscillation.png", fig7),
        ("fig8_sigma.png", fig8),
        ("fig9_hybrid.png", fig9),
        ("fig10_n_regions.png", fig10),
    ];
    for (name, f) in figs {
        let path = out.join(name);
        f(&path, &sim, &set, &orbit).map_err(|e| format!("{name}: {e}"))?;
        files.push(path);
    }
    Ok(files)
}

type FigFn = fn(&Path, &LateralSimSettings, &ControllerSet, &NominalOrbit) -> Result<(), String>;

fn run(
    kind: ControllerKind,
    set: &ControllerSet,
    sim: &LateralSimSettings,
    x0: LateralState,
    cycles: usize,
) -> Result<Vec<Sample>, String> {
    let mut c = kind.build(set).map_err(err)?;
    let mut rec = Vec::new();
    simulate(&mut c, sim, x0, cycles, &mut rec).map_err(err)?;
    Ok(rec)
}

/// Canonical (left-step) phase point of a sample.
fn canon(s: &Sample) -> (f64, f64) {
    let k = s.side.sign();
    (k * s.state.y_rel, k * s.state.ydot)
}

/// The nominal segment of a left step, as points.
fn nominal_points(o: &NominalOrbit) -> Vec<(f64, f64)> {
    let p2 = o.invariant();
    (0..=200)
        .map(|k| {
            let v = -o.ydot0 + 2.0 * o.ydot0 * k as f64 / 200.0;
            (-(p2 + v * v / o.lambda_n).sqrt(), v)
        })
        .collect()
}

/// A chart of the figures (it owns a copy of its area, so it lives as long as the backend).
type Chart<'b> = ChartContext<'b, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A captioned chart over `x` × `y` with axis labels and the figures' common margins.
fn titled_chart<'b>(
    area: &Area<'b>,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    y_label_size: u32,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    mesh: bool,
) -> Result<Chart<'b>, String> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(y_label_size)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    let mut m = chart.configure_mesh();
    if !mesh {
        m.disable_mesh();
    }
    m.x_desc(x_desc).y_desc(y_desc).draw().map_err(err)?;
    Ok(chart)
}

/// The legend box of the figures at `position`.
fn draw_legend<'b>(chart: &mut Chart<'b>, position: SeriesLabelPosition) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(err)
}

/// Phase portrait of several runs in the canonical frame, with the nominal segment dotted.
fn phase_panel(
    area: &Area,
    title: &str,
    runs: &[(String, Vec<Sample>)],
    o: &NominalOrbit,
) -> Result<(), String> {
    let mut chart = titled_chart(
        area,
        title,
        ("side*(y - y_CoP) [m]", "side*ydot [m/s]"),
        55,
        -0.16..-0.04,
        -0.45..0.45,
        true,
    )?;
    for (i, (label, rec)) in runs.iter().enumerate() {
        let c = palette(i);
        // One polyline per step (the stance switch jumps from the end of one segment to the start of the next).
        let steps = rec.last().map_or(0, |s| s.step + 1);
        for k in 0..steps {
            let pts: Vec<(f64, f64)> = rec.iter().filter(|s| s.step == k).map(canon).collect();
            let series = chart
                .draw_series(LineSeries::new(pts, c.stroke_width(1)))
                .map_err(err)?;
            if k == 0 {
                series
                    .label(label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c));
            }
        }
        if let Some(s0) = rec.first() {
            chart
                .draw_series(std::iter::once(Circle::new(canon(s0), 4, c.filled())))
                .map_err(err)?;
        }
    }
    chart
        .draw_series(
            nominal_points(o)
                .into_iter()
                .step_by(5)
                .map(|p| Circle::new(p, 2, BLACK.filled())),
        )
        .map_err(err)?
        .label("nominal")
        .legend(|(x, y)| Circle::new((x + 9, y), 2, BLACK.filled()));
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)
}

/// A time series panel: `f` of each run against time.
fn time_panel(
    area: &Area,
    title: &str,
    ylabel: &str,
    runs: &[(String, Vec<Sample>)],
    f: &dyn Fn(&Sample) -> f64,
    t_range: (f64, f64),
) -> Result<(), String> {
    let vals: Vec<f64> = runs
        .iter()
        .flat_map(|(_, r)| {
            r.iter()
                .filter(|s| s.t >= t_range.0 && s.t <= t_range.1)
                .map(f)
        })
        .filter(|v| v.is_finite())
        .collect();
    let (lo, hi) = vals
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let pad = ((hi - lo) * 0.08).max(1e-9);
    let mut chart = titled_chart(
        area,
        title,
        ("t [s]", ylabel),
        70,
        t_range.0..t_range.1,
        lo - pad..hi + pad,
        true,
    )?;
    for (i, (label, rec)) in runs.iter().enumerate() {
        let c = palette(i);
        let pts: Vec<(f64, f64)> = rec
            .iter()
            .filter(|s| s.t >= t_range.0 && s.t <= t_range.1)
            .map(|s| (s.t, f(s)))
            .collect();
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(1)))
            .map_err(err)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// Blue–white–red colour for s normalised to [−1, 1].
fn diverging(x: f64) -> RGBColor {
    let x = x.clamp(-1.0, 1.0);
    let (r, g, b) = if x < 0.0 {
        let t = -x;
        (1.0 - 0.75 * t, 1.0 - 0.6 * t, 1.0)
    } else {
        (1.0, 1.0 - 0.7 * x, 1.0 - 0.75 * x)
    };
    RGBColor((255.0 * r) as u8, (255.0 * g) as u8, (255.0 * b) as u8)
}

/// One panel of Fig. 5: title, x label, y label, x range, y range, and s over the panel's two variables.
type PanelSpec<'a> = (
    &'a str,
    &'a str,
    &'a str,
    (f64, f64),
    (f64, f64),
    &'a dyn Fn(f64, f64) -> f64,
);

/// Fig. 5: s of Eq. (18) over two variables with the third fixed; the zero set (yellow) is the manifold.
fn fig5(
    path: &Path,
    _sim: &LateralSimSettings,
    _set: &ControllerSet,
    o: &NominalOrbit,
) -> Result<(), String> {
    let root = BitMapBackend::new(path, (1500, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let panels = root.split_evenly((1, 3));
    let y_fix = o.y0_rel + 0.01;
    let (l_lo, l_hi) = (6.0, 20.0);
    let n = 90;
    let yellow = RGBColor(230, 190, 0);
    // (a) y fixed: s over (ẏ, λ).
    let s_a = |v: f64, l: f64| manifold_s(LateralState::new(y_fix, v), o, l);
    // (b) ẏ fixed at 0: s over (y, λ).
    let s_b = |y: f64, l: f64| manifold_s(LateralState::new(y, 0.0), o, l);
    // (c) λ = λ_n: s over (y, ẏ).
    let s_c = |y: f64, v: f64| manifold_s(LateralState::new(y, v), o, o.lambda_n);
    let specs: [PanelSpec<'_>; 3] = [
        (
            "(a) y - y_CoP fixed at y0 + 1 cm",
            "ydot [m/s]",
            "lambda [1/s^2]",
            (-0.4, 0.4),
            (l_lo, l_hi),
            &s_a,
        ),
        (
            "(b) ydot fixed at 0",
            "y - y_CoP [m]",
            "lambda [1/s^2]",
            (-0.16, -0.02),
            (l_lo, l_hi),
            &s_b,
        ),
        (
            "(c) lambda fixed at lambda_n",
            "y - y_CoP [m]",
            "ydot [m/s]",
            (-0.16, -0.02),
            (-0.4, 0.4),
            &s_c,
        ),
    ];
    for (area, (title, xl, yl, (x0, x1), (y0, y1), f)) in panels.iter().zip(specs) {
        let mut chart = titled_chart(area, title, (xl, yl), 55, x0..x1, y0..y1, false)?;
        let (dx, dy) = ((x1 - x0) / n as f64, (y1 - y0) / n as f64);
        let smax = (0..n * n)
            .map(|k| f(x0 + (k % n) as f64 * dx, y0 + (k / n) as f64 * dy).abs())
            .fold(0.0, f64::max)
            .max(1e-12);
        chart
            .draw_series((0..n * n).map(|k| {
                let (i, j) = (k % n, k / n);
                let (x, y) = (x0 + i as f64 * dx, y0 + j as f64 * dy);
                let v = f(x + 0.5 * dx, y + 0.5 * dy);
                Rectangle::new(
                    [(x, y), (x + dx, y + dy)],
                    diverging(v / smax * 3.0).filled(),
                )
            }))
            .map_err(err)?;
        // Zero set by sign changes on a fine grid.
        let m = 400;
        let (fx, fy) = ((x1 - x0) / m as f64, (y1 - y0) / m as f64);
        let mut zero = Vec::new();
        for j in 0..m {
            for i in 0..m {
                let (x, y) = (x0 + i as f64 * fx, y0 + j as f64 * fy);
                let a = f(x, y);
                if a * f(x + fx, y) <= 0.0 || a * f(x, y + fy) <= 0.0 {
                    zero.push((x, y));
                }
            }
        }
        chart
            .draw_series(zero.into_iter().map(|p| Circle::new(p, 1, yellow.filled())))
            .map_err(err)?;
    }
    root.present().map_err(err)
}

/// Disturbed initial states around the nominal start (Fig. 6, 7).
fn disturbed(o: &NominalOrbit) -> Vec<(String, LateralState)> {
    [
        (0.01, 0.0),
        (-0.01, 0.0),
        (0.0, 0.05),
        (0.0, -0.05),
        (-0.01, -0.05),
    ]
    .into_iter()
    .map(|(dy, dv)| {
        (
            format!("dy {:+.0} mm, dv {:+.2} m/s", 1e3 * dy, dv),
            LateralState::new(o.y0_rel + dy, o.ydot0 + dv),
        )
    })
    .collect()
}

/// Fig. 6: oscillation controller, (a) disturbed states converging, (b) chattering of the height command.
fn fig6(
    path: &Path,
    sim: &LateralSimSettings,
    set: &ControllerSet,
    o: &NominalOrbit,
) -> Result<(), String> {
    let root = BitMapBackend::new(path, (1400, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (a, b) = root.split_horizontally(700);
    let runs: Vec<(String, Vec<Sample>)> = disturbed(o)
        .into_iter()
        .map(|(l, x)| run(ControllerKind::Oscillation, set, sim, x, 10).map(|r| (l, r)))
        .collect::<Result<_, _>>()?;
    phase_panel(&a, "(a) oscillation controller, 10 steps", &runs, o)?;
    let one = vec![("z command".to_string(), runs[0].1.clone())];
    let t_end = one[0].1.last().map_or(1.0, |s| s.t);
    time_panel(
        &b,
        "(b) chattering of z after convergence",
        "z [m]",
        &one,
        &|s| s.cmd.z,
        (t_end - 0.75, t_end),
    )?;
    root.present().map_err(err)
}

/// Fig. 7: the same disturbed state under smoothing and oscillation.
fn fig7(
    path: &Path,
    sim: &LateralSimSettings,
    set: &ControllerSet,
    o: &NominalOrbit,
) -> Result<(), String> {
    let root = BitMapBackend::new(path, (1400, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (a, b) = root.split_horizontally(700);
    let x0 = LateralState::new(o.y0_rel + 0.01, o.ydot0);
    let runs = vec![
        (
            "smoothing".to_string(),
            run(ControllerKind::Smoothing, set, sim, x0, 10)?,
        ),
        (
            "oscillation".to_string(),
            run(ControllerKind::Oscillation, set, sim, x0, 10)?,
        ),
    ];
    phase_panel(
        &a,
        "(a) start 1 cm inside: smoothing vs oscillation",
        &runs,
        o,
    )?;
    let t_end = runs[0]
        .1
        .last()
        .map_or(1.0, |s| s.t)
        .min(runs[1].1.last().map_or(1.0, |s| s.t));
    time_panel(
        &b,
        "(b) distance from the nominal orbit",
        "distance [m]",
        &runs,
        &|s| s.distance,
        (0.0, t_end),
    )?;
    root.present().map_err(err)
}

/// Fig. 8: σ of Eq. (33) under the smoothing controller, from the nominal start and from a disturbed one.
fn fig8(
    path: &Path,
    sim: &LateralSimSettings,
    set: &ControllerSet,
    o: &NominalOrbit,
) -> Result<(), String> {
    let root = BitMapBackend::new(path, (1400, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (a, b) = root.split_horizontally(700);
    let nominal = vec![(
        "from the nominal start".to_string(),
        run(
            ControllerKind::Smoothing,
            set,
            sim,
            LateralState::new(o.y0_rel, o.ydot0),
            10,
        )?,
    )];
    let dist = vec![(
        "from y0 + 1 cm".to_string(),
        run(
            ControllerKind::Smoothing,
            set,
            sim,
            LateralState::new(o.y0_rel + 0.01, o.ydot0),
            10,
        )?,
    )];
    let te = |r: &Vec<(String, Vec<Sample>)>| r[0].1.last().map_or(1.0, |s| s.t);
    time_panel(
        &a,
        "(a) sigma along the nominal trajectory",
        "sigma [-]",
        &nominal,
        &|s| s.diag.sigma,
        (0.0, te(&nominal)),
    )?;
    time_panel(
        &b,
        "(b) sigma from a disturbed start",
        "sigma [-]",
        &dist,
        &|s| s.diag.sigma,
        (0.0, te(&dist)),
    )?;
    root.present().map_err(err)
}

/// Fig. 9: the hybrid controller from a disturbed state: phase portrait, distance and η.
fn fig9(
    path: &Path,
    sim: &LateralSimSettings,
    set: &ControllerSet,
    o: &NominalOrbit,
) -> Result<(), String> {
    let root = BitMapBackend::new(path, (1400, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (a, b) = root.split_horizontally(700);
    let x0 = LateralState::new(o.y0_rel + 0.01, o.ydot0);
    let rec = run(ControllerKind::Hybrid, set, sim, x0, 10)?;
    let runs = vec![("hybrid, start y0 + 1 cm".to_string(), rec)];
    phase_panel(&a, "(a) hybrid controller, 10 steps", &runs, o)?;
    let t_end = runs[0].1.last().map_or(1.0, |s| s.t);
    let (b1, b2) = b.split_vertically(280);
    time_panel(
        &b1,
        "(b) distance from the nominal orbit (tube 5 mm)",
        "distance [m]",
        &runs,
        &|s| s.distance,
        (0.0, t_end),
    )?;
    time_panel(
        &b2,
        "(c) weight eta of Eq. (38)",
        "eta [-]",
        &runs,
        &|s| s.diag.eta,
        (0.0, t_end),
    )?;
    root.present().map_err(err)
}

/// Fig. 10: the N-regions of the four controllers (60 × 60 grid, 10 cycles).
fn fig10(
    path: &Path,
    sim: &LateralSimSettings,
    set: &ControllerSet,
    _o: &NominalOrbit,
) -> Result<(), String> {
    let root = BitMapBackend::new(path, (1500, 1200)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let nr = NRegionSettings {
        grid: 60,
        ..Default::default()
    };
    for (area, kind) in root.split_evenly((2, 2)).iter().zip(ControllerKind::ALL) {
        let map = n_region(kind, set, sim, &nr).map_err(err)?;
        let title = format!(
            "{}: {:.0}% converged, chattering {}",
            kind.name(),
            100.0 * map.converged_fraction,
            map.chattering
                .map_or("n/a".to_string(), |c| format!("{c:.1} m/s^3"))
        );
        draw_map(area, &map, &title)?;
    }
    root.present().map_err(err)
}

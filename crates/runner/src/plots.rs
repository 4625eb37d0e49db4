//! PNG plots of a run (plotters, bitmap backend, the DejaVu font embedded): CoM path against the plan,
//! lateral phase portrait (the paper's Fig. 12), swing time per step (Fig. 11), CoM height, joint torques, the
//! estimator's position and orientation errors. Each time series has two panels: the whole run as an overview,
//! the zoom window shaded, and the zoom window itself ([`crate::plot_window`]), its y-range from the data inside
//! the window.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::error::RunError;
use crate::plot_window::{self, RunEvents, ZoomWindow};
use crate::record::{StepRecord, TickRow};

/// What the plots draw besides the log.
#[derive(Debug, Clone, Copy)]
pub struct PlotInputs<'a> {
    /// Per-tick rows.
    pub rows: &'a [TickRow],
    /// Completed steps.
    pub steps: &'a [StepRecord],
    /// Planned CoM path, world frame `[m]`.
    pub plan_com: &'a [[f64; 2]],
    /// Planned footholds, world frame `[m]`.
    pub plan_footholds: &'a [[f64; 2]],
    /// Push start times `[s]` (the phase portrait turns red after the first).
    pub push_times: &'a [f64],
    /// The planner's map around the walk, when the run had one.
    pub map: Option<&'a crate::map_plot::MapRaster>,
    /// The plans followed (the first, then each replan).
    pub plans: &'a [crate::closed_loop::PlanTrace],
    /// The actuated joints, plant order (the torque plot's curves).
    pub joints: &'a [String],
    /// What the zoom windows of the time series are chosen from.
    pub events: RunEvents<'a>,
}

/// A plot written.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotFile {
    /// The PNG.
    pub path: PathBuf,
    /// The zoom window of a time series (none for the other plots).
    pub zoom: Option<ZoomWindow>,
}

const SIZE: (u32, u32) = (900, 600);

/// A time series: the overview above the zoom panel.
const SERIES_SIZE: (u32, u32) = (900, 820);

/// The overview's share of a time series' height.
const OVERVIEW_SHARE: f64 = 0.38;

/// The least y-span of the zoom panel, in the plot's unit (`[m]`, `[rad]`, `[N·m]`): 1 mm shows the CoM
/// height's few-millimetre sway at full height, where the overview's 2 cm floor would flatten it.
const ZOOM_MIN_SPAN: f64 = 1e-3;

/// The zoom window's shade in the overview.
const ZOOM_SHADE: RGBColor = RGBColor(255, 236, 160);

/// A named, coloured signal of the log.
type Curve<'a> = (&'a str, RGBColor, &'a dyn Fn(&TickRow) -> f64);

/// A signal of the log built at run time (one joint's torque).
type Signal = Box<dyn Fn(&TickRow) -> f64>;

/// The colours of the torque curves, one per joint in plant order (cycled past ten).
const JOINT_COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // A failure leaves plotters without a font; the plots then fail with an error, never a panic.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

fn range(values: impl Iterator<Item = f64>, min_span: f64) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return -1.0..1.0;
    }
    let mid = 0.5 * (lo + hi);
    let half = (0.5 * (hi - lo)).max(0.5 * min_span) * 1.08;
    (mid - half)..(mid + half)
}

fn out_err(path: &Path, e: impl std::fmt::Display) -> RunError {
    RunError::Output {
        path: path.to_path_buf(),
        message: format!("plot: {e}"),
    }
}

/// Every `k`-th row, so that plots stay small and fast (≤ ~4000 points per curve).
fn thinned(rows: &[TickRow]) -> impl Iterator<Item = &TickRow> {
    let k = (rows.len() / 4000).max(1);
    rows.iter().step_by(k)
}

fn com_path(p: &PlotInputs<'_>, path: &Path) -> Result<(), RunError> {
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| out_err(path, e))?;
    let xs = p
        .rows
        .iter()
        .map(|r| r.p_world_com[0])
        .chain(p.plan_com.iter().map(|c| c[0]))
        .chain(p.plan_footholds.iter().map(|c| c[0]));
    let ys = p
        .rows
        .iter()
        .map(|r| r.p_world_com[1])
        .chain(p.plan_com.iter().map(|c| c[1]))
        .chain(p.plan_footholds.iter().map(|c| c[1]));
    let (xr, yr) = (range(xs, 0.5), range(ys, 0.5));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "CoM path (blue) vs plan (grey); planned footholds o, touchdowns x",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xr, yr)
        .map_err(|e| out_err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .draw()
        .map_err(|e| out_err(path, e))?;
    chart
        .draw_series(LineSeries::new(
            p.plan_com.iter().map(|c| (c[0], c[1])),
            RGBColor(150, 150, 150).stroke_width(2),
        ))
        .map_err(|e| out_err(path, e))?;
    chart
        .draw_series(
            p.plan_footholds
                .iter()
                .map(|c| Circle::new((c[0], c[1]), 5, RGBColor(120, 120, 120))),
        )
        .map_err(|e| out_err(path, e))?;
    chart
        .draw_series(LineSeries::new(
            thinned(p.rows).map(|r| (r.p_world_com[0], r.p_world_com[1])),
            BLUE.stroke_width(2),
        ))
        .map_err(|e| out_err(path, e))?;
    chart
        .draw_series(p.steps.iter().map(|s| {
            Cross::new(
                (s.p_world_touchdown[0], s.p_world_touchdown[1]),
                5,
                RED.stroke_width(2),
            )
        }))
        .map_err(|e| out_err(path, e))?;
    root.present().map_err(|e| out_err(path, e))
}

fn phase_portrait(p: &PlotInputs<'_>, path: &Path) -> Result<(), RunError> {
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| out_err(path, e))?;
    let xr = range(p.rows.iter().map(|r| r.p_world_com[1]), 0.1);
    let yr = range(p.rows.iter().map(|r| r.v_world_com[1]), 0.2);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Lateral CoM phase portrait (Fig. 12): y vs dy/dt; red after a push",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xr, yr)
        .map_err(|e| out_err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("y [m]")
        .y_desc("dy/dt [m/s]")
        .draw()
        .map_err(|e| out_err(path, e))?;
    let t_push = p.push_times.iter().copied().fold(f64::INFINITY, f64::min);
    let before: Vec<_> = thinned(p.rows)
        .filter(|r| r.t < t_push)
        .map(|r| (r.p_world_com[1], r.v_world_com[1]))
        .collect();
    let after: Vec<_> = thinned(p.rows)
        .filter(|r| r.t >= t_push)
        .map(|r| (r.p_world_com[1], r.v_world_com[1]))
        .collect();
    chart
        .draw_series(LineSeries::new(before, BLUE.stroke_width(1)))
        .map_err(|e| out_err(path, e))?;
    chart
        .draw_series(LineSeries::new(after, RED.stroke_width(1)))
        .map_err(|e| out_err(path, e))?;
    root.present().map_err(|e| out_err(path, e))
}

fn swing_times(p: &PlotInputs<'_>, path: &Path) -> Result<(), RunError> {
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| out_err(path, e))?;
    let n = p.steps.len().max(1) as f64;
    let yr = range(p.steps.iter().map(StepRecord::swing_time).chain([0.0]), 0.4);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Swing time per step (Fig. 11): left swing o, right swing x",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..n + 1.0, 0.0f64.max(yr.start)..yr.end)
        .map_err(|e| out_err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("step")
        .y_desc("swing time [s]")
        .draw()
        .map_err(|e| out_err(path, e))?;
    let pts: Vec<(f64, f64)> = p
        .steps
        .iter()
        .enumerate()
        .map(|(i, s)| ((i + 1) as f64, s.swing_time()))
        .collect();
    chart
        .draw_series(LineSeries::new(pts.iter().copied(), BLACK.stroke_width(1)))
        .map_err(|e| out_err(path, e))?;
    chart
        .draw_series(
            p.steps
                .iter()
                .zip(&pts)
                .filter(|(s, _)| s.swing == biped_core::Side::Left)
                .map(|(_, &q)| Circle::new(q, 5, BLUE.filled())),
        )
        .map_err(|e| out_err(path, e))?;
    chart
        .draw_series(
            p.steps
                .iter()
                .zip(&pts)
                .filter(|(s, _)| s.swing != biped_core::Side::Left)
                .map(|(_, &q)| Cross::new(q, 6, RED.stroke_width(2))),
        )
        .map_err(|e| out_err(path, e))?;
    root.present().map_err(|e| out_err(path, e))
}

/// A time series in two panels ([`draw_series_panels`]) written to `path`. Returns the window drawn.
fn time_series(
    rows: &[TickRow],
    events: &RunEvents<'_>,
    path: &Path,
    caption: &str,
    y_desc: &str,
    curves: &[Curve<'_>],
) -> Result<ZoomWindow, RunError> {
    let root = BitMapBackend::new(path, SERIES_SIZE).into_drawing_area();
    let window = draw_series_panels(&root, rows, events, path, caption, y_desc, curves)?;
    root.present().map_err(|e| out_err(path, e))?;
    Ok(window)
}

/// Draws a time series in two panels on `root` ([`SERIES_SIZE`]): the whole run with the zoom window shaded,
/// then the zoom window, whose y-range comes from the rows inside it. `path` names the file in errors.
fn draw_series_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    rows: &[TickRow],
    events: &RunEvents<'_>,
    path: &Path,
    caption: &str,
    y_desc: &str,
    curves: &[Curve<'_>],
) -> Result<ZoomWindow, RunError> {
    root.fill(&WHITE).map_err(|e| out_err(path, e))?;
    let kept: Vec<&TickRow> = thinned(rows).collect();
    let t: Vec<f64> = kept.iter().map(|r| r.t).collect();
    let values: Vec<Vec<f64>> = curves
        .iter()
        .map(|c| kept.iter().map(|r| (c.2)(r)).collect())
        .collect();
    let excursion = plot_window::largest_excursion(&t, &values, events.walk_start_s);
    let window = plot_window::choose(events, excursion);
    let t_first = rows.first().map_or(0.0, |r| r.t);
    let t_end = rows.last().map_or(1.0, |r| r.t).max(t_first + 1e-3);
    let split = (f64::from(SERIES_SIZE.1) * OVERVIEW_SHARE) as u32;
    let (top, bottom) = root.split_vertically(split);

    // Overview: every kept row, the window shaded behind the curves.
    let yr = range(values.iter().flatten().copied(), 0.02);
    let mut chart = ChartBuilder::on(&top)
        .caption(format!("{caption} (whole run)"), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(t_first..t_end, yr.clone())
        .map_err(|e| out_err(path, e))?;
    chart
        .configure_mesh()
        .y_desc(y_desc)
        .max_light_lines(2)
        .draw()
        .map_err(|e| out_err(path, e))?;
    let (w0, w1) = (window.t0_s.max(t_first), window.t1_s.min(t_end));
    if w1 > w0 {
        chart
            .draw_series([Rectangle::new(
                [(w0, yr.start), (w1, yr.end)],
                ZOOM_SHADE.filled(),
            )])
            .map_err(|e| out_err(path, e))?;
    }
    for (c, v) in curves.iter().zip(&values) {
        chart
            .draw_series(LineSeries::new(
                t.iter().copied().zip(v.iter().copied()),
                c.1.stroke_width(1),
            ))
            .map_err(|e| out_err(path, e))?;
    }
    if w1 > w0 {
        chart
            .draw_series([Rectangle::new(
                [(w0, yr.start), (w1, yr.end)],
                BLACK.stroke_width(1),
            )])
            .map_err(|e| out_err(path, e))?;
    }

    // Zoom: the rows inside the window, thinned on their own.
    // The rows are in time order.
    let i0 = rows.partition_point(|r| r.t < window.t0_s);
    let i1 = rows.partition_point(|r| r.t <= window.t1_s).max(i0);
    let inside = &rows[i0..i1];
    let yr = range(
        curves.iter().flat_map(|c| inside.iter().map(|r| (c.2)(r))),
        ZOOM_MIN_SPAN,
    );
    let mut chart = ChartBuilder::on(&bottom)
        .caption(window.to_string(), ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(window.t0_s..window.t1_s, yr.clone())
        .map_err(|e| out_err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_desc)
        .draw()
        .map_err(|e| out_err(path, e))?;
    if let Some(te) = window.reason.time_s() {
        chart
            .draw_series(DashedLineSeries::new(
                [(te, yr.start), (te, yr.end)],
                6,
                4,
                RGBColor(120, 120, 120).stroke_width(1),
            ))
            .map_err(|e| out_err(path, e))?;
    }
    for &(name, color, f) in curves {
        chart
            .draw_series(LineSeries::new(
                thinned(inside).map(|r| (r.t, f(r))),
                color.stroke_width(1),
            ))
            .map_err(|e| out_err(path, e))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| out_err(path, e))?;
    Ok(window)
}

/// Writes every plot into `dir`; returns the files written, in report order (the walk on the map first,
/// when there is a map), each time series with its zoom window.
pub fn write_all(p: &PlotInputs<'_>, dir: &Path) -> Result<Vec<PlotFile>, RunError> {
    register_font();
    let mut out = Vec::new();
    let plain = |path: PathBuf| PlotFile { path, zoom: None };
    if let Some(map) = p.map {
        let f = dir.join("walk_map.png");
        crate::map_plot::draw(map, p.plans, p.steps, p.rows, &f)?;
        out.push(plain(f));
    }
    for (name, draw) in [
        ("com_path.png", com_path as fn(&PlotInputs<'_>, &Path) -> _),
        ("phase_portrait.png", phase_portrait),
        ("swing_times.png", swing_times),
    ] {
        let f = dir.join(name);
        draw(p, &f)?;
        out.push(plain(f));
    }
    let ev = &p.events;
    let mut series = |name: &str, caption: &str, y_desc: &str, curves: &[Curve<'_>]| {
        let path = dir.join(name);
        let zoom = time_series(p.rows, ev, &path, caption, y_desc, curves)?;
        out.push(PlotFile {
            path,
            zoom: Some(zoom),
        });
        Ok::<(), RunError>(())
    };
    series(
        "com_height.png",
        "CoM height: measured vs commanded (com-mid)",
        "z [m]",
        &[
            ("z measured", BLUE, &|r: &TickRow| r.p_world_com[2]),
            ("z desired", RED, &|r: &TickRow| r.z_des),
        ],
    )?;
    let labels: Vec<String> = p.joints.iter().map(|j| j.replace('_', " ")).collect();
    let getters: Vec<Signal> = (0..p.joints.len())
        .map(|i| {
            Box::new(move |r: &TickRow| r.tau.as_slice().get(i).copied().unwrap_or(f64::NAN))
                as Signal
        })
        .collect();
    let torque_curves: Vec<Curve<'_>> = labels
        .iter()
        .zip(&getters)
        .enumerate()
        .map(|(i, (l, g))| (l.as_str(), JOINT_COLORS[i % JOINT_COLORS.len()], g.as_ref()))
        .collect();
    series(
        "torques.png",
        "Joint torques",
        "torque [N m]",
        &torque_curves,
    )?;
    use crate::estimation_error::{orientation_error, position_error, tilt_error};
    series(
        "estimation_position.png",
        "Torso position estimate: estimated - true (0 with estimator = ground_truth)",
        "error [m]",
        &[
            ("x", RGBColor(31, 119, 180), &|r: &TickRow| {
                position_error(r)[0]
            }),
            ("y", RGBColor(255, 127, 14), &|r: &TickRow| {
                position_error(r)[1]
            }),
            ("z", RGBColor(44, 160, 44), &|r: &TickRow| {
                position_error(r)[2]
            }),
        ],
    )?;
    series(
        "estimation_orientation.png",
        "Torso orientation estimate: error angle",
        "error [rad]",
        &[
            ("orientation", BLUE, &orientation_error),
            ("tilt (roll, pitch)", RED, &tilt_error),
        ],
    )?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 10 s CoM height at 1 kHz: 0.78 m with a 2 cm sway at 3 Hz, and a 0.5 m spike at 8.0–8.1 s.
    fn rows() -> Vec<TickRow> {
        (0..10_000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let spike = if (8.0..8.1).contains(&t) { 0.5 } else { 0.0 };
                TickRow {
                    t,
                    p_world_com: [
                        0.0,
                        0.0,
                        0.78 + 0.02 * (6.0 * std::f64::consts::PI * t).sin() + spike,
                    ],
                    ..TickRow::default()
                }
            })
            .collect()
    }

    /// The pixel rows of the lower panel where columns 100–300 (the left of its plot area, which starts at
    /// 70 px) hold the pure blue curve: (first, last), and the window drawn.
    fn blue_rows(rows: &[TickRow], setting_s: [f64; 2]) -> (usize, usize, ZoomWindow) {
        register_font();
        let (w, h) = SERIES_SIZE;
        let mut buf = vec![0u8; (w * h * 3) as usize];
        let ev = RunEvents {
            t_first_s: 0.0,
            t_last_s: 10.0,
            setting_s: Some(setting_s),
            fall_s: None,
            push_times_s: &[],
            obstacle_touchdown_s: None,
            step_period_s: 0.4,
            walk_start_s: 0.0,
        };
        let window = {
            let root = BitMapBackend::with_buffer(&mut buf, SERIES_SIZE).into_drawing_area();
            let curves: [Curve<'_>; 1] = [("z", BLUE, &|r: &TickRow| r.p_world_com[2])];
            let win = draw_series_panels(
                &root,
                rows,
                &ev,
                Path::new("test.png"),
                "z",
                "z [m]",
                &curves,
            )
            .expect("drawn");
            root.present().expect("presented");
            win
        };
        let top = (f64::from(h) * OVERVIEW_SHARE) as usize;
        let blue: Vec<usize> = (top..h as usize)
            .filter(|&y| {
                (100..300).any(|x| {
                    let i = 3 * (y * w as usize + x);
                    buf[i..i + 3] == [0, 0, 255]
                })
            })
            .collect();
        assert!(!blue.is_empty(), "no curve in the lower panel");
        (blue[0], blue[blue.len() - 1], window)
    }

    /// The zoom panel's y-range comes from the rows inside the window: the 4 cm sway at 2–4 s fills the
    /// panel's ≈ 440 px plot height but the 8 % padding (≥ 400 px, so ≥ 300 px), although the whole run spans
    /// 0.54 m. Negative control: in a window that holds the spike (6–9 s), the same sway (columns 100–300 are
    /// 6.0–6.8 s) is drawn 14× smaller: 440 px × 0.04 m / (1.08 × 0.54 m) ≈ 30 px, so ≤ 60 px.
    #[test]
    fn the_zoom_panel_scales_to_the_data_inside_the_window() {
        let rows = rows();
        let (y0, y1, w) = blue_rows(&rows, [2.0, 4.0]);
        assert_eq!((w.t0_s, w.t1_s), (2.0, 4.0));
        assert!(y1 - y0 >= 300, "the sway spans {y0}..{y1} px");
        let (s0, s1, _) = blue_rows(&rows, [6.0, 9.0]);
        assert!(
            s1 - s0 <= 60,
            "negative control: the sway spans {s0}..{s1} px"
        );
    }
}

//! PNG plots of a run (plotters, bitmap backend, the DejaVu font embedded): CoM path against the plan,
//! lateral phase portrait (the paper's Fig. 12), swing time per step (Fig. 11), CoM height, joint torques, the
//! estimator's position and orientation errors.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::error::RunError;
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
}

const SIZE: (u32, u32) = (900, 600);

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

fn time_series(
    rows: &[TickRow],
    path: &Path,
    caption: &str,
    y_desc: &str,
    curves: &[Curve<'_>],
) -> Result<(), RunError> {
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| out_err(path, e))?;
    let t_end = rows.last().map_or(1.0, |r| r.t.max(1e-3));
    let yr = range(
        curves.iter().flat_map(|c| rows.iter().map(|r| (c.2)(r))),
        0.02,
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, yr)
        .map_err(|e| out_err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_desc)
        .draw()
        .map_err(|e| out_err(path, e))?;
    for &(name, color, f) in curves {
        chart
            .draw_series(LineSeries::new(
                thinned(rows).map(|r| (r.t, f(r))),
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
    root.present().map_err(|e| out_err(path, e))
}

/// Writes every plot into `dir`; returns the files written, in report order (the walk on the map first,
/// when there is a map).
pub fn write_all(p: &PlotInputs<'_>, dir: &Path) -> Result<Vec<PathBuf>, RunError> {
    register_font();
    let mut out = Vec::new();
    if let Some(map) = p.map {
        let f = dir.join("walk_map.png");
        crate::map_plot::draw(map, p.plans, p.steps, p.rows, &f)?;
        out.push(f);
    }
    let files = [
        "com_path.png",
        "phase_portrait.png",
        "swing_times.png",
        "com_height.png",
        "torques.png",
        "estimation_position.png",
        "estimation_orientation.png",
    ]
    .map(|f| dir.join(f));
    com_path(p, &files[0])?;
    phase_portrait(p, &files[1])?;
    swing_times(p, &files[2])?;
    time_series(
        p.rows,
        &files[3],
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
    time_series(
        p.rows,
        &files[4],
        "Joint torques",
        "torque [N m]",
        &torque_curves,
    )?;
    use crate::estimation_error::{orientation_error, position_error, tilt_error};
    time_series(
        p.rows,
        &files[5],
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
    time_series(
        p.rows,
        &files[6],
        "Torso orientation estimate: error angle",
        "error [rad]",
        &[
            ("orientation", BLUE, &orientation_error),
            ("tilt (roll, pitch)", RED, &tilt_error),
        ],
    )?;
    out.extend(files);
    Ok(out)
}

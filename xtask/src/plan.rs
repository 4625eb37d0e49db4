//! `cargo xtask plan --map MAP.yaml --start X,Y --goal X,Y [--out DIR]`: plans a walk on a ROS map and writes
//! `plan.json` (the serialised `WalkPlan`) and `plan.png` (map, inflated obstacles, path, arcs, footholds, CoM).

use biped_core::Side;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use planner_high::{
    Cell, FootstepPlanner, OccupancyGrid, PlanStart, Planner, PlannerSettings, WalkPlan,
};
use plotters::prelude::*;

/// Arguments of `cargo xtask plan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The map_server YAML file.
    #[arg(long)]
    map: PathBuf,
    /// Start `X,Y` in the world frame [m].
    #[arg(long, allow_hyphen_values = true)]
    start: String,
    /// Goal `X,Y` in the world frame [m].
    #[arg(long, allow_hyphen_values = true)]
    goal: String,
    /// Inflation radius [m] (the robot's footprint radius; default 0.3, use 0.2 on tb3_sandbox).
    #[arg(long)]
    inflation: Option<f64>,
    /// Output folder for plan.json and plan.png.
    #[arg(long, default_value = ".")]
    out: PathBuf,
}

/// Parses `X,Y` into a finite point.
pub fn parse_point(s: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 2 {
        return Err(format!("`{s}` is not X,Y"));
    }
    let mut p = [0.0; 2];
    for (k, t) in parts.iter().enumerate() {
        p[k] = t
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{t}` in `{s}` is not a finite number"))?;
    }
    Ok(p)
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let (start, goal) = match (parse_point(&args.start), parse_point(&args.goal)) {
        (Ok(s), Ok(g)) => (s, g),
        (Err(e), _) => return crate::bad_input(format!("--start: {e}")),
        (_, Err(e)) => return crate::bad_input(format!("--goal: {e}")),
    };
    let map = match OccupancyGrid::load_yaml(&args.map) {
        Ok(m) => m,
        Err(e) => return crate::bad_input(e),
    };
    let t0 = Instant::now();
    let mut settings = PlannerSettings::default();
    if let Some(r) = args.inflation {
        settings.inflation_radius = r;
    }
    let planner = match Planner::new(&map, settings) {
        Ok(p) => p,
        Err(e) => return crate::bad_input(e),
    };
    let plan = match planner.plan(
        &PlanStart::Standstill {
            p_world: start,
            first_stance: Side::Left,
        },
        goal,
    ) {
        Ok(p) => p,
        Err(e) => return crate::bad_input(e),
    };
    let elapsed = t0.elapsed();
    if let Err(e) = std::fs::create_dir_all(&args.out) {
        return crate::bad_input(format!("cannot create {}: {e}", args.out.display()));
    }
    let json_path = args.out.join("plan.json");
    let json = match serde_json::to_string_pretty(&plan) {
        Ok(j) => j,
        Err(e) => return crate::bad_input(format!("cannot serialise the plan: {e}")),
    };
    if let Err(e) = std::fs::write(&json_path, json) {
        return crate::bad_input(format!("cannot write {}: {e}", json_path.display()));
    }
    let png_path = args.out.join("plan.png");
    let title = format!(
        "{}: ({:.2}, {:.2}) → ({:.2}, {:.2})",
        args.map.display(),
        start[0],
        start[1],
        goal[0],
        goal[1]
    );
    if let Err(e) = draw_plan(&png_path, &map, &planner, &plan, None, &title) {
        return crate::bad_input(format!("cannot draw {}: {e}", png_path.display()));
    }
    println!(
        "planned {:.2} m ({} vertices, {} arcs), {} footholds, {:.1} s of walking, in {:.1} ms (inflation + A* + footholds + CoM)",
        plan.path_length,
        plan.path.len(),
        plan.arcs().count(),
        plan.num_footholds(),
        plan.duration(),
        elapsed.as_secs_f64() * 1e3
    );
    println!("wrote {} and {}", json_path.display(), png_path.display());
    ExitCode::SUCCESS
}

/// Registers the DejaVu font as "sans-serif" for plotters (idempotent).
pub fn register_font() {
    let _ =
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
}

/// Draws a plan over its map (Fig. 4 style): obstacles black, unknown dark grey, inflation light grey, path
/// black, arcs blue, footholds red (left) / blue (right), midpoints green, CoM red. `view` = `[x0, x1, y0, y1]`
/// [m] zooms in; `None` shows the whole map.
pub fn draw_plan(
    out: &Path,
    map: &OccupancyGrid,
    planner: &Planner,
    plan: &WalkPlan,
    view: Option<[f64; 4]>,
    title: &str,
) -> Result<(), String> {
    register_font();
    let res = map.resolution();
    let o = map.origin();
    let full = [
        o[0],
        o[0] + map.width() as f64 * res,
        o[1],
        o[1] + map.height() as f64 * res,
    ];
    let [x0, x1, y0, y1] = view.unwrap_or(full);
    let px_w = 1400u32;
    let px_h = ((px_w as f64 - 80.0) * (y1 - y0) / (x1 - x0) + 90.0).clamp(200.0, 1600.0) as u32;
    let root = BitMapBackend::new(out, (px_w, px_h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .draw()
        .map_err(|e| e.to_string())?;
    // Cells as row runs (yaw is drawn as if 0: the maps here have yaw 0).
    let infl = planner.inflated();
    let mut rects = Vec::new();
    for row in 0..map.height() {
        let y_lo = o[1] + row as f64 * res;
        if y_lo + res < y0 || y_lo > y1 {
            continue;
        }
        let class = |col: usize| -> u8 {
            match map.get(col, row) {
                Some(Cell::Occupied) => 1,
                Some(Cell::Unknown) => 2,
                _ if infl.is_blocked(col as i64, row as i64) => 3,
                _ => 0,
            }
        };
        let mut col = 0;
        while col < map.width() {
            let c = class(col);
            let start = col;
            while col < map.width() && class(col) == c {
                col += 1;
            }
            if c != 0 {
                let color = match c {
                    1 => RGBColor(0, 0, 0),
                    2 => RGBColor(110, 110, 110),
                    _ => RGBColor(215, 215, 215),
                };
                let xa = o[0] + start as f64 * res;
                let xb = o[0] + col as f64 * res;
                rects.push(Rectangle::new(
                    [(xa, y_lo), (xb, y_lo + res)],
                    color.filled(),
                ));
            }
        }
    }
    chart.draw_series(rects).map_err(|e| e.to_string())?;
    let zoomed = view.is_some();
    let vw = [x0, x1, y0, y1];
    let inside = move |p: &[f64; 2]| p[0] >= x0 && p[0] <= x1 && p[1] >= y0 && p[1] <= y1;
    // Path with arcs.
    let mut path_pts = Vec::new();
    for seg in &plan.segments {
        let n = (seg.length() / 0.02).ceil().max(1.0) as usize;
        for k in 0..=n {
            path_pts.push(seg.point_tangent(seg.length() * k as f64 / n as f64).0);
        }
    }
    for run in clip_runs(&path_pts, vw) {
        chart
            .draw_series(LineSeries::new(run, BLACK.stroke_width(2)))
            .map_err(|e| e.to_string())?;
    }
    chart
        .draw_series(std::iter::once(PathElementPlot::new(
            vec![],
            BLACK.stroke_width(2),
        )))
        .map_err(|e| e.to_string())?
        .label("path (A* + line of sight)")
        .legend(|(x, y)| PathElementLegend::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    // Polyline turning points B_i.
    chart
        .draw_series(
            plan.path
                .iter()
                .filter(|p| inside(p))
                .map(|p| Cross::new((p[0], p[1]), 5, BLACK.stroke_width(1))),
        )
        .map_err(|e| e.to_string())?;
    let arc_color = RGBColor(0, 110, 255);
    for seg in plan.arcs() {
        let n = (seg.length() / 0.01).ceil().max(2.0) as usize;
        let pts: Vec<[f64; 2]> = (0..=n)
            .map(|k| seg.point_tangent(seg.length() * k as f64 / n as f64).0)
            .collect();
        for run in clip_runs(&pts, vw) {
            chart
                .draw_series(LineSeries::new(run, arc_color.stroke_width(4)))
                .map_err(|e| e.to_string())?;
        }
    }
    chart
        .draw_series(std::iter::once(PathElementPlot::new(
            vec![],
            arc_color.stroke_width(4),
        )))
        .map_err(|e| e.to_string())?
        .label("arcs (Fig. 4b)")
        .legend(move |(x, y)| {
            PathElementLegend::new(vec![(x, y), (x + 20, y)], arc_color.stroke_width(4))
        });
    // CoM.
    let com_color = RGBColor(220, 0, 0);
    let com_pts: Vec<[f64; 2]> = plan.com.iter().map(|c| [c.x, c.y]).collect();
    let com_w = if zoomed { 2 } else { 1 };
    for run in clip_runs(&com_pts, vw) {
        chart
            .draw_series(LineSeries::new(run, com_color.stroke_width(com_w)))
            .map_err(|e| e.to_string())?;
    }
    chart
        .draw_series(std::iter::once(PathElementPlot::new(
            vec![],
            com_color.stroke_width(com_w),
        )))
        .map_err(|e| e.to_string())?
        .label("CoM (MPC, Eq. 4)")
        .legend(move |(x, y)| {
            PathElementLegend::new(vec![(x, y), (x + 20, y)], com_color.stroke_width(2))
        });
    // Footholds and midpoints.
    let r_foot = if zoomed { 5 } else { 2 };
    let left = RGBColor(230, 60, 0);
    let right = RGBColor(0, 60, 200);
    for (side, color, name) in [
        (Side::Left, left, "left footholds"),
        (Side::Right, right, "right footholds"),
    ] {
        chart
            .draw_series(
                plan.footsteps
                    .iter()
                    .filter(|f| f.side == side && inside(&f.p_world()))
                    .map(|f| Circle::new((f.x, f.y), r_foot, color.filled())),
            )
            .map_err(|e| e.to_string())?
            .label(name)
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
    }
    let mid_color = RGBColor(0, 160, 0);
    chart
        .draw_series(
            plan.midpoints
                .iter()
                .filter(|m| inside(m))
                .map(|m| Circle::new((m[0], m[1]), r_foot.max(3) - 1, mid_color.stroke_width(1))),
        )
        .map_err(|e| e.to_string())?
        .label("midpoints (Eq. 5)")
        .legend(move |(x, y)| Circle::new((x + 10, y), 3, mid_color.stroke_width(1)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

/// Splits a polyline into the runs whose points lie inside `v = [x0, x1, y0, y1]` (plotters does not clip).
fn clip_runs(pts: &[[f64; 2]], v: [f64; 4]) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: &[f64; 2]| p[0] >= v[0] && p[0] <= v[1] && p[1] >= v[2] && p[1] <= v[3];
    let mut runs = vec![Vec::new()];
    for p in pts {
        if inside(p) {
            if let Some(r) = runs.last_mut() {
                r.push((p[0], p[1]));
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| r.len() > 1);
    runs
}

/// A legend-only line element (plotters' `PathElement`, renamed to avoid the planner's type).
type PathElementLegend = plotters::element::PathElement<(i32, i32)>;
/// A series element drawn in chart coordinates.
type PathElementPlot = plotters::element::PathElement<(f64, f64)>;

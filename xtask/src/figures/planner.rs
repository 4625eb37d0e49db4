//! Figures of Section 3 (planner-high): Fig. 3 (CoM and CoP of the MPC, sagittal and lateral) and Fig. 4
//! (the depot map with path, arcs, footholds, midpoints and CoM; and a zoom on one turn).

use biped_core::Side;
use std::path::{Path, PathBuf};

use planner_high::{
    FootstepPlanner, OccupancyGrid, PathElement, PlanStart, Planner, PlannerSettings,
};
use plotters::prelude::*;

/// The depot walk shown in Fig. 4 (the first pair of docs/planner.md).
const DEPOT_START: [f64; 2] = [3.0, 12.0];
const DEPOT_GOAL: [f64; 2] = [25.0, 4.4];

/// Writes this level's figures into `out` and returns their paths.
pub fn write_all(out: &Path) -> Result<Vec<PathBuf>, String> {
    crate::plan::register_font();
    let mut files = vec![fig3(out)?];
    files.extend(fig4(out)?);
    Ok(files)
}

fn maps_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../maps")
}

/// Fig. 3: a straight 6 m walk from standstill in an empty corridor, so that x is sagittal and y lateral.
fn fig3(out: &Path) -> Result<PathBuf, String> {
    let mut text = String::new();
    for row in 0..40 {
        for col in 0..180 {
            text.push(if row == 0 || row == 39 || col == 0 || col == 179 {
                '#'
            } else {
                '.'
            });
        }
        text.push('\n');
    }
    let map = OccupancyGrid::from_text(&text, 0.05, [0.0; 3]).map_err(|e| e.to_string())?;
    let planner = Planner::new(&map, PlannerSettings::default()).map_err(|e| e.to_string())?;
    let plan = planner
        .plan(
            &PlanStart::Standstill {
                p_world: [1.0, 1.0],
                first_stance: Side::Left,
            },
            [7.0, 1.0],
        )
        .map_err(|e| e.to_string())?;
    let file = out.join("fig3_com_cop.png");
    let target = file.clone();
    let root = BitMapBackend::new(&target, (1400, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let panels = root.split_evenly((1, 2));
    let t_end = plan.duration();
    type Get = fn(&planner_high::ComSample) -> f64;
    let axes: [(&str, Get, Get, Get); 2] = [
        ("sagittal: x [m]", |c| c.x, |c| c.cop_x, |c| c.cop_ref_x),
        ("lateral: y [m]", |c| c.y, |c| c.cop_y, |c| c.cop_ref_y),
    ];
    for (panel, (label, com, cop, cop_ref)) in panels.iter().zip(axes) {
        let vals: Vec<f64> = plan
            .com
            .iter()
            .flat_map(|c| [com(c), cop(c), cop_ref(c)])
            .collect();
        let lo = vals.iter().copied().fold(f64::MAX, f64::min);
        let hi = vals.iter().copied().fold(f64::MIN, f64::max);
        let pad = 0.05 * (hi - lo).max(1e-3);
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("Fig. 3 — {label}"), ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..t_end, (lo - pad)..(hi + pad))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(label)
            .draw()
            .map_err(|e| e.to_string())?;
        let series: [(&str, Get, RGBColor, u32); 3] = [
            (
                "CoP reference (footholds)",
                cop_ref,
                RGBColor(120, 120, 120),
                1,
            ),
            ("CoP of the LIPM", cop, RGBColor(0, 90, 220), 1),
            ("CoM (MPC, Eq. 4)", com, RGBColor(220, 0, 0), 2),
        ];
        for (name, get, color, w) in series {
            chart
                .draw_series(LineSeries::new(
                    plan.com.iter().map(|c| (c.t, get(c))),
                    color.stroke_width(w),
                ))
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| {
                    plotters::element::PathElement::new(
                        vec![(x, y), (x + 20, y)],
                        color.stroke_width(2),
                    )
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(file)
}

/// Fig. 4: (a) the depot with the planned walk; (b) a zoom on its first turn.
fn fig4(out: &Path) -> Result<Vec<PathBuf>, String> {
    let map =
        OccupancyGrid::load_yaml(&maps_dir().join("depot.yaml")).map_err(|e| e.to_string())?;
    let planner = Planner::new(&map, PlannerSettings::default()).map_err(|e| e.to_string())?;
    let plan = planner
        .plan(
            &PlanStart::Standstill {
                p_world: DEPOT_START,
                first_stance: Side::Left,
            },
            DEPOT_GOAL,
        )
        .map_err(|e| e.to_string())?;
    let a = out.join("fig4a_depot_plan.png");
    let title = format!(
        "Fig. 4(a) — depot: A* path with arcs, {} footholds, CoM ({:.1} m)",
        plan.num_footholds(),
        plan.path_length
    );
    crate::plan::draw_plan(&a, &map, &planner, &plan, None, &title)?;
    // The sharpest turn.
    let corner = plan
        .arcs()
        .filter_map(|e| match e {
            PathElement::Arc { corner, sweep, .. } => Some((*corner, sweep.abs())),
            PathElement::Line { .. } => None,
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(DEPOT_START, |(c, _)| c);
    let b = out.join("fig4b_turn_detail.png");
    let view = [
        corner[0] - 2.0,
        corner[0] + 2.0,
        corner[1] - 1.2,
        corner[1] + 1.2,
    ];
    crate::plan::draw_plan(
        &b,
        &map,
        &planner,
        &plan,
        Some(view),
        "Fig. 4(b) — a turn: arc, footholds (Eq. 6), midpoints (Eq. 5), CoM",
    )?;
    Ok(vec![a, b])
}

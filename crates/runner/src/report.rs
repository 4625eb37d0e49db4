//! `report.html`: the summary table and the plots embedded as base64 PNGs, viewable offline.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use base64::Engine as _;

use crate::error::RunError;
use crate::summary::Summary;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Writes the report: summary table, expectations, and each PNG of `plots` inlined.
pub fn write_html(
    summary: &Summary,
    description: &str,
    plots: &[PathBuf],
    path: &Path,
) -> Result<(), RunError> {
    let mut h = String::new();
    let verdict = if summary.all_ok() {
        "all expectations hold"
    } else {
        "an expectation FAILED"
    };
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{name}</title>\
         <style>body{{font-family:sans-serif;margin:2em;max-width:1000px}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #bbb;padding:3px 8px;text-align:left}}.ok{{color:#080}}.bad{{color:#b00}}\
         img{{max-width:100%;border:1px solid #ddd;margin:0.5em 0}}</style></head><body>\n\
         <h1>Scenario <code>{name}</code></h1>\n<p>{desc}</p>\n<p><b>{verdict}</b></p>\n<h2>Summary</h2>\n<table>\n",
        name = esc(&summary.scenario),
        desc = esc(description),
    );
    let mut row = |k: &str, v: String| {
        let _ = writeln!(h, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(&v));
    };
    let s = summary;
    row("height controller", s.controller.clone());
    row(
        "fell",
        format!(
            "{}{}",
            s.fell,
            s.fall_reason
                .as_deref()
                .map(|r| format!(" ({r})"))
                .unwrap_or_default()
        ),
    );
    row("simulated time", format!("{:.3} s", s.sim_time_s));
    row(
        "wall time",
        format!(
            "{:.2} s (real-time factor {:.1})",
            s.wall_time_s, s.realtime_factor
        ),
    );
    row(
        "distance walked",
        format!(
            "{:.3} m along the start heading at {:.3} m/s; CoM path {:.2} m",
            s.distance_m, s.mean_speed_mps, s.com_path_length_m
        ),
    );
    row(
        "lateral drift",
        format!(
            "{:.3} m; heading change {:.3} rad",
            s.lateral_drift_m, s.heading_change_rad
        ),
    );
    row(
        "goal error",
        s.goal_error_m
            .map_or("no goal".into(), |g| format!("{g:.3} m")),
    );
    row(
        "steps",
        format!(
            "{} (swing time {:.3} ± {:.3} s)",
            s.steps, s.swing_time_mean_s, s.swing_time_std_s
        ),
    );
    row(
        "tick time",
        format!(
            "mean {:.1} µs (controller {:.1}, plant {:.1}), max {:.1} µs",
            s.mean_tick_us, s.mean_controller_us, s.mean_plant_us, s.max_tick_us
        ),
    );
    row(
        "heading drift (no hip yaw)",
        format!(
            "torso turned {:.3} rad; torso yaw − planned heading: end {:.3}, max |·| {:.3}, mean |·| {:.3} rad",
            s.heading_change_rad,
            s.heading_drift_final_rad,
            s.heading_drift_max_abs_rad,
            s.heading_drift_mean_abs_rad
        ),
    );
    row(
        "footholds",
        format!(
            "touchdown − planned foothold: mean {:.3} m, max {:.3} m",
            s.foothold_error_mean_m, s.foothold_error_max_m
        ),
    );
    if s.footholds_checked > 0 {
        row(
            "footholds in free space",
            format!(
                "{} of {} touchdowns outside the free cells of the map inflated by {:.2} m; smallest clearance {:.3} m",
                s.footholds_outside_free_space,
                s.footholds_checked,
                s.inflation_radius_m.unwrap_or(f64::NAN),
                s.min_foothold_clearance_m.unwrap_or(f64::NAN)
            ),
        );
    }
    row("replans", s.replans_line());
    row("controller faults", s.controller_faults.to_string());
    for p in &s.pushes {
        row(
            &format!("push at {:.3} s", p.t),
            format!(
                "{:.2} N·s, recovered: {} {}",
                p.impulse_ns,
                p.recovered,
                p.recovery_time_s
                    .map(|t| format!("after {t:.2} s"))
                    .unwrap_or_default()
            ),
        );
    }
    h.push_str("</table>\n<h2>Expectations</h2>\n<table><tr><th>name</th><th>ok</th><th>value</th><th>limit</th></tr>\n");
    for e in &s.expectations {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td class=\"{}\">{}</td><td>{}</td><td>{}</td></tr>",
            esc(&e.name),
            if e.ok { "ok" } else { "bad" },
            if e.ok { "yes" } else { "NO" },
            esc(&e.value.to_string()),
            esc(&e.limit.to_string())
        );
    }
    h.push_str("</table>\n<h2>Plots</h2>\n");
    for p in plots {
        let bytes = std::fs::read(p).map_err(|e| RunError::Output {
            path: p.clone(),
            message: e.to_string(),
        })?;
        let b64 = base64::engine::general_purpose::STANDARD.encode(bytes);
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let _ = writeln!(
            h,
            "<h3>{}</h3>\n<img alt=\"{0}\" src=\"data:image/png;base64,{b64}\">",
            esc(&name)
        );
    }
    h.push_str("</body></html>\n");
    std::fs::write(path, h).map_err(|e| RunError::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

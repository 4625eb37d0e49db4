//! `cargo xtask roa`: the N-region map (region of attraction, Fig. 10) of one CoM-height controller of
//! `com-mid`, written as `roa.json` and `roa.png`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use com_mid::{
    ControllerKind, ControllerSet, LateralSimSettings, NRegionMap, NRegionSettings, n_region,
};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Arguments of `cargo xtask roa`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: constant, oscillation, smoothing or hybrid.
    #[arg(long, default_value = "hybrid")]
    controller: String,
    /// Grid points per axis (N × N initial states).
    #[arg(long, default_value_t = 100)]
    grid: usize,
    /// Cycles (steps) simulated per initial state.
    #[arg(long, default_value_t = 10)]
    cycles: usize,
    /// Output folder for roa.json and roa.png.
    #[arg(long, default_value = "target/roa")]
    out: PathBuf,
}

/// Runs the command: maps, writes roa.json and roa.png, prints a one-line summary.
pub fn run(args: Args) -> ExitCode {
    let Some(kind) = ControllerKind::from_name(&args.controller) else {
        return crate::bad_input(format!(
            "unknown controller `{}` (expected constant, oscillation, smoothing or hybrid)",
            args.controller
        ));
    };
    let nr = NRegionSettings {
        grid: args.grid,
        max_cycles: args.cycles,
        ..Default::default()
    };
    let start = std::time::Instant::now();
    let map = match n_region(
        kind,
        &ControllerSet::default(),
        &LateralSimSettings::default(),
        &nr,
    ) {
        Ok(m) => m,
        Err(e) => return crate::bad_input(format!("invalid N-region settings: {e}")),
    };
    let elapsed = start.elapsed();
    if let Err(e) = std::fs::create_dir_all(&args.out) {
        return crate::bad_input(format!("cannot create {}: {e}", args.out.display()));
    }
    let json_path = args.out.join("roa.json");
    let json = match serde_json::to_string_pretty(&map) {
        Ok(j) => j,
        Err(e) => return crate::bad_input(format!("cannot serialise the map: {e}")),
    };
    if let Err(e) = std::fs::write(&json_path, json) {
        return crate::bad_input(format!("cannot write {}: {e}", json_path.display()));
    }
    let png_path = args.out.join("roa.png");
    if let Err(e) = write_map_png(&png_path, &map) {
        return crate::bad_input(format!("cannot draw {}: {e}", png_path.display()));
    }
    println!(
        "{}: converged fraction {:.3}, chattering {} m/s^3, {}x{} grid x {} cycles in {:.2} s -> {}, {}",
        map.controller,
        map.converged_fraction,
        map.chattering
            .map_or("n/a".to_string(), |c| format!("{c:.2}")),
        args.grid,
        args.grid,
        args.cycles,
        elapsed.as_secs_f64(),
        json_path.display(),
        png_path.display()
    );
    ExitCode::SUCCESS
}

/// Registers the DejaVu font as "sans-serif" for plotters (no system fonts on the machine). Idempotent.
pub(crate) fn register_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // An invalid embedded font would only make the text blank; the drawing still fails loudly later.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// Writes one map as a PNG.
pub(crate) fn write_map_png(path: &Path, map: &NRegionMap) -> Result<(), String> {
    register_fonts();
    let root = BitMapBackend::new(path, (900, 720)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    draw_map(
        &root,
        map,
        &format!("N-regions: {} controller", map.controller),
    )?;
    root.present().map_err(|e| e.to_string())
}

/// Colour of "converged at cycle k of K": from dark blue (0) to yellow (K − 1), via the HSL wheel.
pub(crate) fn cycle_colour(k: u32, max_cycles: usize) -> RGBColor {
    let f = if max_cycles > 1 {
        k as f64 / (max_cycles - 1) as f64
    } else {
        0.0
    };
    let (r, g, b) = HSLColor(0.66 - 0.5 * f, 0.8, 0.35 + 0.25 * f).rgb();
    RGBColor(r, g, b)
}

/// Draws an N-region map into `area`: coloured cells by converged cycle, grey where not converged, the
/// nominal orbit dotted in black, and a colour key on the right.
pub(crate) fn draw_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &NRegionMap,
    title: &str,
) -> Result<(), String> {
    let (w, _) = area.dim_in_pixel();
    let (plot, key) = area.split_horizontally(w.saturating_sub(110));
    let (y, v) = (&map.grid.y, &map.grid.ydot);
    let n = y.len();
    if n < 2 || v.len() < 2 {
        return Err("grid needs at least 2 points per axis".to_string());
    }
    let (dy, dv) = (
        (y[n - 1] - y[0]) / (n - 1) as f64,
        (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64,
    );
    let mut chart = ChartBuilder::on(&plot)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(
            y[0] - 0.5 * dy..y[n - 1] + 0.5 * dy,
            v[0] - 0.5 * dv..v[v.len() - 1] + 0.5 * dv,
        )
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("initial y - y_CoP [m] (left stance)")
        .y_desc("initial ydot [m/s]")
        .draw()
        .map_err(|e| e.to_string())?;
    let grey = RGBColor(215, 215, 215);
    chart
        .draw_series(map.cycles.iter().enumerate().flat_map(|(i, row)| {
            row.iter().enumerate().map(move |(j, c)| {
                let colour = c.map_or(grey, |k| cycle_colour(k, map.max_cycles));
                Rectangle::new(
                    [
                        (y[j] - 0.5 * dy, v[i] - 0.5 * dv),
                        (y[j] + 0.5 * dy, v[i] + 0.5 * dv),
                    ],
                    colour.filled(),
                )
            })
        }))
        .map_err(|e| e.to_string())?;
    // Nominal orbit of the left step: (y − y_CoP)² − ẏ²/λ_n = p², y − y_CoP < 0.
    let o = map.nominal;
    let lambda_n = map.sim.height.gravity / map.sim.height.z_nominal;
    let p2 = o.y_rel * o.y_rel - o.ydot * o.ydot / lambda_n;
    let pts: Vec<(f64, f64)> = (0..=200)
        .map(|k| {
            let vv = -o.ydot + 2.0 * o.ydot * k as f64 / 200.0;
            (-(p2 + vv * vv / lambda_n).sqrt(), vv)
        })
        .filter(|&(yy, vv)| yy >= y[0] && yy <= y[n - 1] && vv >= v[0] && vv <= v[v.len() - 1])
        .collect();
    chart
        .draw_series(
            pts.iter()
                .step_by(4)
                .map(|&p| Circle::new(p, 2, BLACK.filled())),
        )
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(std::iter::once(Cross::new(
            (o.y_rel, o.ydot),
            6,
            BLACK.stroke_width(2),
        )))
        .map_err(|e| e.to_string())?;
    // Colour key.
    let k_max = map.max_cycles;
    key.draw(&Text::new("cycles", (10, 40), ("sans-serif", 16)))
        .map_err(|e| e.to_string())?;
    for k in 0..k_max {
        let y0 = 62 + 24 * k as i32;
        key.draw(&Rectangle::new(
            [(10, y0), (34, y0 + 20)],
            cycle_colour(k as u32, k_max).filled(),
        ))
        .map_err(|e| e.to_string())?;
        key.draw(&Text::new(format!("{k}"), (42, y0 + 3), ("sans-serif", 15)))
            .map_err(|e| e.to_string())?;
    }
    let y0 = 62 + 24 * k_max as i32;
    key.draw(&Rectangle::new([(10, y0), (34, y0 + 20)], grey.filled()))
        .map_err(|e| e.to_string())?;
    key.draw(&Text::new("none", (42, y0 + 3), ("sans-serif", 15)))
        .map_err(|e| e.to_string())?;
    key.draw(&Text::new(
        format!("conv. {:.0}%", 100.0 * map.converged_fraction),
        (4, y0 + 34),
        ("sans-serif", 14),
    ))
    .map_err(|e| e.to_string())?;
    Ok(())
}

//! `cargo xtask roa`: the N-region map (region of attraction, Fig. 10) of one CoM-height controller of
//! `com-mid`, written as `roa.json` and `roa.png`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use com_mid::{
    ControllerKind, ControllerSet, LateralSimSettings, NRegionMap, NRegionRow, NRegionSettings,
    n_region, n_region_rows,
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
    /// Output folder for roa.json and roa.png (roa_shard.json with --shard).
    #[arg(long, default_value = "target/roa")]
    out: PathBuf,
    /// Compute only shard I of N: the grid rows i (initial ẏ) with i mod N = I, written as roa_shard.json;
    /// `roa-merge` assembles the shards into roa.json and roa.png.
    #[arg(long, default_value = "0/1")]
    shard: runner::shard::Shard,
}

/// Arguments of `cargo xtask roa-merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Output folders of the shards (each with roa_shard.json).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Folder for the merged roa.json and roa.png.
    #[arg(long)]
    out: PathBuf,
}

/// `roa_shard.json`: the rows of one shard and what they were computed with.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct RoaShard {
    controller: ControllerKind,
    settings: NRegionSettings,
    sim: LateralSimSettings,
    shard: runner::shard::Shard,
    rows: Vec<NRegionRow>,
}

/// The file of a shard.
const SHARD_FILE: &str = "roa_shard.json";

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
    if !args.shard.is_all() {
        return run_shard(kind, &nr, args.shard, &args.out);
    }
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
    let (json_path, png_path) = match write_outputs(&args.out, &map) {
        Ok(p) => p,
        Err(e) => return crate::bad_input(e),
    };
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

/// Writes roa.json and roa.png into `out`; returns their paths.
fn write_outputs(out: &Path, map: &NRegionMap) -> Result<(PathBuf, PathBuf), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let json_path = out.join("roa.json");
    let json =
        serde_json::to_string_pretty(map).map_err(|e| format!("cannot serialise the map: {e}"))?;
    std::fs::write(&json_path, json)
        .map_err(|e| format!("cannot write {}: {e}", json_path.display()))?;
    let png_path = out.join("roa.png");
    write_map_png(&png_path, map)
        .map_err(|e| format!("cannot draw {}: {e}", png_path.display()))?;
    Ok((json_path, png_path))
}

/// `--shard I/N`: the shard's rows into roa_shard.json.
fn run_shard(
    kind: ControllerKind,
    nr: &NRegionSettings,
    shard: runner::shard::Shard,
    out: &Path,
) -> ExitCode {
    let sim = LateralSimSettings::default();
    let rows = match n_region_rows(kind, &ControllerSet::default(), &sim, nr, &|i| {
        shard.contains(i)
    }) {
        Ok(r) => r,
        Err(e) => return crate::bad_input(format!("invalid N-region settings: {e}")),
    };
    let file = RoaShard {
        controller: kind,
        settings: *nr,
        sim,
        shard,
        rows,
    };
    let path = out.join(SHARD_FILE);
    let written = std::fs::create_dir_all(out)
        .map_err(|e| e.to_string())
        .and_then(|()| serde_json::to_string(&file).map_err(|e| e.to_string()))
        .and_then(|j| std::fs::write(&path, j).map_err(|e| e.to_string()));
    if let Err(e) = written {
        return crate::bad_input(format!("cannot write {}: {e}", path.display()));
    }
    println!(
        "roa shard {shard}: {} rows -> {}",
        file.rows.len(),
        path.display()
    );
    ExitCode::SUCCESS
}

/// Runs `roa-merge`: checks the shards are of one map, assembles it, writes roa.json and roa.png.
pub fn merge(args: MergeArgs) -> ExitCode {
    let mut first: Option<(PathBuf, RoaShard)> = None;
    let mut rows = Vec::new();
    for dir in &args.dirs {
        let path = dir.join(SHARD_FILE);
        let part: RoaShard = match std::fs::read_to_string(&path)
            .map_err(|e| e.to_string())
            .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
        {
            Ok(p) => p,
            Err(e) => return crate::bad_input(format!("{}: {e}", path.display())),
        };
        if let Some((d, f)) = &first
            && (f.controller, f.settings, f.sim) != (part.controller, part.settings, part.sim)
        {
            return crate::bad_input(format!(
                "{} and {} are not shards of one map: controller, grid or simulation settings differ",
                d.display(),
                dir.display()
            ));
        }
        rows.extend(part.rows.iter().cloned());
        if first.is_none() {
            first = Some((dir.clone(), part));
        }
    }
    let Some((_, f)) = first else {
        return crate::bad_input("no shard folders given");
    };
    let map = match NRegionMap::from_rows(f.controller, &f.sim, &f.settings, rows) {
        Ok(m) => m,
        Err(e) => return crate::bad_input(format!("cannot merge: {e}")),
    };
    match write_outputs(&args.out, &map) {
        Ok((j, p)) => {
            println!(
                "{}: converged fraction {:.3} -> {}, {}",
                map.controller,
                map.converged_fraction,
                j.display(),
                p.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => crate::bad_input(e),
    }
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

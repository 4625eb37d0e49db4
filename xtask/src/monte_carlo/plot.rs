//! `success_vs_parameters.png`: one panel per randomised parameter, each trial a dot at its drawn value (up:
//! success, down: failure) and the success rate in bins of the parameter's range as a line.

use std::path::Path;

use plotters::prelude::*;
use runner::monte_carlo::{MonteCarloSummary, TrialRecord};

use crate::palette::palette;

/// Bins of the parameter's range for the success-rate line.
const BINS: usize = 8;

/// Writes the figure as a PNG.
pub fn success_vs_parameters(
    summary: &MonteCarloSummary,
    records: &[TrialRecord],
    path: &Path,
) -> Result<(), String> {
    crate::roa::register_fonts();
    let params: Vec<(&String, [f64; 2])> = summary
        .batch
        .parameters
        .iter()
        .map(|(k, v)| (k, *v))
        .collect();
    let n = params.len().max(1);
    let cols = n.min(3);
    let rows = n.div_ceil(cols);
    let root =
        BitMapBackend::new(path, (420 * cols as u32, 320 * rows as u32 + 40)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (title, body) = root.split_vertically(40);
    title
        .titled(
            &format!(
                "{}: success against each parameter ({} of {} trials, {:.1} %)",
                summary.batch.scenario,
                summary.successes,
                summary.trials,
                100.0 * summary.success_rate
            ),
            ("sans-serif", 20),
        )
        .map_err(|e| e.to_string())?;
    let panels = body.split_evenly((rows, cols));
    for ((key, [lo, hi]), area) in params.iter().zip(panels.iter()) {
        let (x0, x1) = if hi > lo {
            (*lo, *hi)
        } else {
            (lo - 0.5, hi + 0.5)
        };
        let mut chart = ChartBuilder::on(area)
            .caption(key.as_str(), ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(x0..x1, -0.1f64..1.1f64)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .y_desc("success")
            .x_labels(5)
            .y_labels(6)
            .draw()
            .map_err(|e| e.to_string())?;
        let pts = records
            .iter()
            .filter_map(|t| t.parameters.get(*key).map(|&v| (v, t.success)));
        chart
            .draw_series(pts.map(|(v, ok)| {
                let (y, c) = if ok {
                    (1.0, palette(2))
                } else {
                    (0.0, palette(1))
                };
                Circle::new((v, y), 2, c.mix(0.5).filled())
            }))
            .map_err(|e| e.to_string())?;
        let mut bins = [(0u32, 0u32); BINS];
        for t in records {
            if let Some(&v) = t.parameters.get(*key) {
                let b = (((v - x0) / (x1 - x0)) * BINS as f64)
                    .floor()
                    .clamp(0.0, (BINS - 1) as f64) as usize;
                bins[b].0 += 1;
                bins[b].1 += u32::from(t.success);
            }
        }
        let w = (x1 - x0) / BINS as f64;
        let line: Vec<(f64, f64)> = bins
            .iter()
            .enumerate()
            .filter(|(_, (n, _))| *n > 0)
            .map(|(b, (n, k))| (x0 + (b as f64 + 0.5) * w, f64::from(*k) / f64::from(*n)))
            .collect();
        chart
            .draw_series(LineSeries::new(line.clone(), palette(0).stroke_width(2)))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(
                line.into_iter()
                    .map(|p| Circle::new(p, 4, palette(0).filled())),
            )
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

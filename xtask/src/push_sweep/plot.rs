//! Polar plot of a push sweep: the largest survived impulse [N·s] against the push direction, one closed
//! curve per swing phase; rings every few N·s; 0° forward (+x, right of the plot), 90° left (+y, up).

use std::path::Path;

use plotters::prelude::*;
use runner::sweep::PushSweepReport;

use crate::palette::palette;

/// A ring spacing of 1, 2 or 5 × 10^k giving 3–6 rings up to `r_max`.
fn ring_step(r_max: f64) -> f64 {
    let raw = (r_max / 4.0).max(1e-3);
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag)
}

/// Writes the polar plot as a PNG.
pub fn polar(r: &PushSweepReport, path: &Path) -> Result<(), String> {
    crate::roa::register_fonts();
    let r_data = r
        .results
        .iter()
        .map(|x| x.max_impulse_ns)
        .fold(0.0, f64::max)
        .max(1.0);
    let step = ring_step(r_data);
    let r_max = (r_data / step).ceil() * step;
    let lim = r_max * 1.32;
    let root = BitMapBackend::new(path, (760, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let what = if r.search == runner::sweep::SweepSearch::Scan.name() {
        "every push up to it survived"
    } else {
        "largest survived push"
    };
    let title = format!(
        "{}: {what} [N·s], {} ms, {:.1} kg",
        r.controller,
        r.push_duration_s * 1e3,
        r.mass_kg
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .build_cartesian_2d(-lim..lim, -lim..lim)
        .map_err(|e| e.to_string())?;
    let grey = RGBColor(190, 190, 190);
    let n_ring = (r_max / step).round() as usize;
    for k in 1..=n_ring {
        let rho = k as f64 * step;
        let ring: Vec<(f64, f64)> = (0..=180)
            .map(|i| {
                let a = std::f64::consts::TAU * f64::from(i) / 180.0;
                (rho * a.cos(), rho * a.sin())
            })
            .collect();
        chart
            .draw_series(LineSeries::new(ring, grey))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{rho:.0}"),
                (rho * 0.924 + 0.01 * r_max, rho * 0.383 + 0.05 * r_max),
                ("sans-serif", 14)
                    .into_font()
                    .color(&RGBColor(110, 110, 110)),
            )))
            .map_err(|e| e.to_string())?;
    }
    for deg in (0..360).step_by(45) {
        let a = f64::from(deg).to_radians();
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, 0.0), (r_max * a.cos(), r_max * a.sin())],
                grey,
            ))
            .map_err(|e| e.to_string())?;
        let label = match deg {
            0 => "0° forward".to_owned(),
            90 => "90° left".to_owned(),
            180 => "180° back".to_owned(),
            270 => "270° right".to_owned(),
            d => format!("{d}°"),
        };
        let (x, y) = (1.08 * r_max * a.cos(), 1.08 * r_max * a.sin());
        let dx = if a.cos() < -0.3 {
            -0.16 * r_max
        } else if a.cos() > 0.3 {
            -0.02 * r_max
        } else {
            -0.08 * r_max
        };
        chart
            .draw_series(std::iter::once(Text::new(
                label,
                (x + dx, y + 0.03 * r_max),
                ("sans-serif", 15).into_font(),
            )))
            .map_err(|e| e.to_string())?;
    }
    let mut phases: Vec<f64> = r.results.iter().map(|x| x.phase).collect();
    phases.sort_by(f64::total_cmp);
    phases.dedup();
    for (i, p) in phases.iter().enumerate() {
        let colour = palette(i);
        let mut pts: Vec<(f64, f64, bool)> = r
            .results
            .iter()
            .filter(|x| x.phase == *p)
            .map(|x| {
                let a = x.direction_deg.to_radians();
                (
                    x.max_impulse_ns * a.cos(),
                    x.max_impulse_ns * a.sin(),
                    x.first_fall_ns.is_none(),
                )
            })
            .collect();
        if let Some(first) = pts.first().copied() {
            pts.push(first);
        }
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|&(x, y, _)| (x, y)),
                colour.stroke_width(3),
            ))
            .map_err(|e| e.to_string())?
            .label(format!("swing phase {p:.2}"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
            });
        chart
            .draw_series(pts.iter().map(|&(x, y, capped)| {
                let style = if capped {
                    colour.stroke_width(2)
                } else {
                    colour.filled()
                };
                Circle::new((x, y), 5, style)
            }))
            .map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::ring_step;

    #[test]
    fn ring_steps_are_round_numbers_giving_a_few_rings() {
        for (r, want) in [
            (4.0, 1.0),
            (7.5, 2.0),
            (18.0, 5.0),
            (40.0, 10.0),
            (0.3, 0.1),
        ] {
            let s = ring_step(r);
            assert!(
                (s - want).abs() < 1e-12,
                "r_max {r}: step {s}, expected {want}"
            );
            let n = (r / s).ceil();
            assert!((1.0..=8.0).contains(&n), "r_max {r}: {n} rings");
        }
    }
}

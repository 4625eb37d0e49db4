//! `report.html`: the replay of the run (canvas 2D, its data and script inline, see [`crate::replay`]), the
//! summary table and the plots embedded as base64 PNGs: one offline file. A Content-Security-Policy forbids
//! every network request (a browser logs a violation instead).

use std::fmt::Write as _;
use std::path::Path;

use base64::Engine as _;

use crate::error::RunError;
use crate::plots::PlotFile;
use crate::summary::Summary;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page's Content-Security-Policy: inline script and style, `data:` images, nothing else.
pub const CONTENT_SECURITY_POLICY: &str =
    "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:";

/// The replay's script (canvas 2D, no library).
const REPLAY_JS: &str = include_str!("replay.js");

/// Border colours of the replay's canvases (top view, 3D view): a browser test finds the canvases by them.
pub const REPLAY_BORDERS: [[u8; 3]; 2] = [[255, 170, 0], [0, 170, 255]];

/// Writes the report: the replay when `replay_json` is given (the data of [`crate::replay::replay_json`]),
/// summary table, expectations, and each PNG of `plots` inlined (a time series with its zoom window named).
pub fn write_html(
    summary: &Summary,
    description: &str,
    plots: &[PlotFile],
    replay_json: Option<&str>,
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
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\">\
         <meta http-equiv=\"Content-Security-Policy\" content=\"{CONTENT_SECURITY_POLICY}\"><title>{name}</title>\
         <style>body{{font-family:sans-serif;margin:2em;max-width:1000px}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #bbb;padding:3px 8px;text-align:left}}.ok{{color:#080}}.bad{{color:#b00}}\
         img{{max-width:100%;border:1px solid #ddd;margin:0.5em 0}}</style></head><body>\n\
         <h1>Scenario <code>{name}</code></h1>\n<p>{desc}</p>\n<p><b>{verdict}</b></p>\n",
        name = esc(&summary.scenario),
        desc = esc(description),
    );
    if let Some(data) = replay_json {
        write_replay(&mut h, data);
    }
    h.push_str("<h2>Summary</h2>\n<table>\n");
    let s = summary;
    for (k, v) in s.fact_rows() {
        let _ = writeln!(h, "<tr><th>{}</th><td>{}</td></tr>", esc(&k), esc(&v));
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
    for plot in plots {
        let p = &plot.path;
        let bytes = std::fs::read(p).map_err(|e| RunError::Output {
            path: p.clone(),
            message: e.to_string(),
        })?;
        let b64 = base64::engine::general_purpose::STANDARD.encode(bytes);
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let _ = writeln!(h, "<h3>{}</h3>", esc(&name));
        if let Some(z) = &plot.zoom {
            let _ = writeln!(
                h,
                "<p class=\"zoom\">Lower panel: {} (upper panel: the whole run, the window shaded).</p>",
                esc(&z.to_string())
            );
        }
        let _ = writeln!(
            h,
            "<img alt=\"{}\" src=\"data:image/png;base64,{b64}\">",
            esc(&name)
        );
    }
    h.push_str("</body></html>\n");
    std::fs::write(path, h).map_err(|e| RunError::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// The replay section: controls, the top and 3D views, the strip chart, the data and the script.
fn write_replay(h: &mut String, data: &str) {
    let [a, b] = REPLAY_BORDERS;
    let _ = write!(
        h,
        "<h2>Replay</h2>\n<div id=\"replay\"><p><button id=\"rp-play\">play</button> \
         <input type=\"range\" id=\"rp-t\" style=\"width:60%\"> <span id=\"rp-label\"></span></p>\n\
         <canvas id=\"rp-top\" width=\"480\" height=\"360\" style=\"border:3px solid rgb({},{},{})\"></canvas>\n\
         <canvas id=\"rp-3d\" width=\"480\" height=\"360\" style=\"border:3px solid rgb({},{},{})\"></canvas>\n\
         <canvas id=\"rp-strip\" width=\"966\" height=\"230\"></canvas>\n\
         <p>Top view: map (obstacles dark, inflation grey), plan (grey), CoM (blue), touchdowns and feet (left \
         orange, right green), robot magenta. 3D view: a stick figure from the true base pose and the feet \
         (knees by two-link inverse kinematics: the log has no joint angles). Below: a 4 s zoom around the \
         time over the whole run (click the bar to jump; pushes red). <code>#t=12.5</code> in the address \
         sets the time.</p></div>\n<script id=\"rp-data\" type=\"application/json\">{data}</script>\n\
         <script>\n{REPLAY_JS}</script>\n",
        a[0], a[1], a[2], b[0], b[1], b[2]
    );
}

#[cfg(test)]
mod tests {
    /// The script cannot end its own element early, and names no network resource.
    #[test]
    fn replay_script_is_inline_safe() {
        let js = super::REPLAY_JS;
        assert!(!js.to_ascii_lowercase().contains("</script"));
        assert!(!js.contains("http://") && !js.contains("https://"));
    }
}

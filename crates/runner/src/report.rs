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

//! `cargo xtask run-scenario` log flags on the built binary (issue 21): `--log-rate 100` writes every 10th
//! tick, `--no-log` writes no log but the other outputs, a rate that does not divide 1000 Hz and (in a build
//! without the feature) `--log-format parquet` exit 2 with the problem named.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .expect("runs")
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("xtask-logs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// One second of stepping in place.
fn scenario(dir: &Path) -> String {
    let p = dir.join("short.toml");
    std::fs::write(
        &p,
        "robot = \"robots/biped.urdf\"\nduration_s = 1.0\n[expect]\nno_fall = true\n",
    )
    .expect("writes");
    p.to_string_lossy().into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

#[test]
fn log_rate_and_no_log_flags_shape_the_log() {
    let d = temp("flags");
    let scn = scenario(&d);
    let (r100, none) = (d.join("r100"), d.join("none"));
    let out = xtask(&[
        "run-scenario",
        &scn,
        "--quiet",
        "--log-rate",
        "100",
        "--out",
        s(&r100),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let log = std::fs::read_to_string(r100.join("log.csv")).expect("log written");
    let times: Vec<f64> = log
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().and_then(|t| t.parse().ok()).expect("t"))
        .collect();
    assert_eq!(times.len(), 100, "1 s at 100 Hz");
    assert!(
        times.windows(2).all(|w| (w[1] - w[0] - 0.01).abs() < 1e-9),
        "10 ms apart"
    );
    let out = xtask(&[
        "run-scenario",
        &scn,
        "--quiet",
        "--no-log",
        "--out",
        s(&none),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!none.join("log.csv").exists(), "no log with --no-log");
    for f in ["summary.json", "steps.csv", "report.html"] {
        assert!(none.join(f).is_file(), "{f} still written");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_bad_log_rate_or_an_unavailable_format_is_bad_input() {
    let d = temp("bad");
    let scn = scenario(&d);
    let out = xtask(&[
        "run-scenario",
        &scn,
        "--quiet",
        "--log-rate",
        "300",
        "--out",
        s(&d),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("log rate 300 Hz") && err.contains("divide"),
        "{err}"
    );
    let out = xtask(&[
        "run-scenario",
        &scn,
        "--quiet",
        "--log-format",
        "xml",
        "--out",
        s(&d),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown log format `xml`"), "{err}");
    if !cfg!(feature = "parquet") {
        let out = xtask(&[
            "run-scenario",
            &scn,
            "--quiet",
            "--log-format",
            "parquet",
            "--out",
            s(&d),
        ]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("`parquet` feature"), "{err}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

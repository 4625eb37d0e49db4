//! `cargo xtask monte-carlo`, `monte-carlo-merge` and `roa --shard` end to end, on the built binary: two
//! shards merged are byte-equal to one unsharded run, `--trial i` reproduces trial i, and merges that are not
//! one whole batch, or `[randomize]` paths that name no setting, exit 2 with the problem named.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .expect("runs")
}

fn ok(args: &[&str]) -> Output {
    let out = xtask(args);
    assert!(
        out.status.success(),
        "{args:?}: stderr {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A fresh temporary folder for one test.
fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("xtask-mc-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// A short scenario (1 s of stepping in place: the first steps) with three drawn settings, one of them a
/// default absent from the file (`ground.friction`) and one an array element.
fn scenario(dir: &Path, randomize: &str) -> String {
    let p = dir.join("short.toml");
    std::fs::write(
        &p,
        format!(
            "robot = \"robots/biped.urdf\"\nduration_s = 1.0\n[expect]\nno_fall = true\nmin_steps = 1\n[randomize]\n{randomize}"
        ),
    )
    .expect("writes");
    p.to_string_lossy().into_owned()
}

const RANGES: &str = "\"ground.friction\" = [0.5, 1.0]\n\"model_error.mass_scale\" = [0.9, 1.1]\n\"model_error.com_offset_m.0\" = [-0.01, 0.01]\n";

fn read(p: PathBuf) -> String {
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

#[test]
fn two_shards_merged_equal_one_run_and_a_trial_reruns_alone() {
    let d = temp("merge");
    let scn = scenario(&d, RANGES);
    let (whole, s0, s1, merged, one) = (
        d.join("whole"),
        d.join("s0"),
        d.join("s1"),
        d.join("m"),
        d.join("t2"),
    );
    let base = [
        "monte-carlo",
        scn.as_str(),
        "--trials",
        "4",
        "--seed",
        "11",
        "--quiet",
    ];
    let run = |extra: &[&str]| ok(&[&base[..], extra].concat());
    run(&["--out", s(&whole)]);
    run(&["--shard", "0/2", "--out", s(&s0)]);
    run(&["--shard", "1/2", "--out", s(&s1)]);
    // The shards hold trials {0, 2} and {1, 3}.
    let lines = |p: &Path| {
        read(p.join("trials.jsonl"))
            .lines()
            .map(str::to_owned)
            .collect::<Vec<_>>()
    };
    assert_eq!(lines(&s0).len(), 2);
    assert!(
        lines(&s1)[0].starts_with("{\"trial\":1,"),
        "{}",
        lines(&s1)[0]
    );
    ok(&["monte-carlo-merge", s(&s1), s(&s0), "--out", s(&merged)]);
    assert_eq!(
        read(merged.join("trials.jsonl")),
        read(whole.join("trials.jsonl"))
    );
    assert_eq!(
        read(merged.join("monte_carlo.json")),
        read(whole.join("monte_carlo.json"))
    );
    assert!(merged.join("success_vs_parameters.png").is_file());
    let summary: serde_json::Value =
        serde_json::from_str(&read(whole.join("monte_carlo.json"))).expect("JSON");
    assert_eq!(summary["trials"], 4, "{summary}");
    assert!(
        summary["wilson95"].as_array().is_some_and(|w| w.len() == 2),
        "{summary}"
    );
    // Every trial drew different parameters (seed 11 + i), each inside its range.
    let all = lines(&whole);
    let params: Vec<serde_json::Value> = all
        .iter()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).expect("JSON line")["parameters"].clone()
        })
        .collect();
    assert!(params.windows(2).all(|w| w[0] != w[1]), "{params:?}");
    for p in &params {
        let f = p["ground.friction"].as_f64().expect("drawn");
        assert!((0.5..1.0).contains(&f), "{p}");
    }
    // --trial 2 alone: the same record as line 2 of the batch, and a runnable scenario of that trial.
    run(&["--trial", "2", "--out", s(&one)]);
    assert_eq!(read(one.join("trials.jsonl")).trim_end(), all[2]);
    let trial_toml = read(one.join("trial_2.toml"));
    assert!(
        trial_toml.contains("[ground]") && !trial_toml.contains("[randomize]"),
        "{trial_toml}"
    );
    // Merges that are not one whole batch are refused, naming the problem.
    for (dirs, what) in [(vec![s(&s0)], "missing"), (vec![s(&s0), s(&s0)], "both")] {
        let out = xtask(
            &[
                &["monte-carlo-merge"],
                &dirs[..],
                &["--out", s(&d.join("bad"))],
            ]
            .concat(),
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(what), "{err}");
    }
    let other = d.join("other");
    ok(&[
        "monte-carlo",
        scn.as_str(),
        "--trials",
        "4",
        "--seed",
        "12",
        "--quiet",
        "--shard",
        "1/2",
        "--out",
        s(&other),
    ]);
    let out = xtask(&[
        "monte-carlo-merge",
        s(&s0),
        s(&other),
        "--out",
        s(&d.join("bad")),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.code() == Some(2) && err.contains("seed"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Trials write no per-tick log by default (their records only); `--keep-logs --log-rate 100` streams each
/// trial's `log.csv` (1 s at 100 Hz: 100 rows) into `trial_<i>/`, and the records are the same either way.
#[test]
fn trials_keep_their_logs_only_when_asked() {
    let d = temp("logs");
    let scn = scenario(&d, RANGES);
    let (plain, kept) = (d.join("plain"), d.join("kept"));
    let base = ["monte-carlo", scn.as_str(), "--trials", "2", "--quiet"];
    ok(&[&base[..], &["--out", s(&plain)]].concat());
    ok(&[
        &base[..],
        &["--out", s(&kept), "--keep-logs", "--log-rate", "100"],
    ]
    .concat());
    let trial_dirs = |p: &Path| {
        std::fs::read_dir(p)
            .expect("output folder")
            .filter_map(Result::ok)
            .filter(|e| e.file_name().to_string_lossy().starts_with("trial_"))
            .count()
    };
    assert_eq!(trial_dirs(&plain), 0, "no per-trial output by default");
    assert_eq!(trial_dirs(&kept), 2);
    for i in 0..2 {
        let log = read(kept.join(format!("trial_{i}/log.csv")));
        assert_eq!(log.lines().count(), 101, "trial {i}: header + 100 rows");
    }
    assert_eq!(
        read(kept.join("trials.jsonl")),
        read(plain.join("trials.jsonl"))
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_randomize_tables_exit_2_naming_the_path() {
    let d = temp("bad");
    for (table, what) in [
        (
            "\"actuation.latncy_s\" = [0.0, 0.01]\n",
            "actuation.latncy_s",
        ),
        ("\"ground.friction\" = [1.0, 0.5]\n", "lo > hi"),
        ("\"ground.friction\" = [0.5, 9.0]\n", "ground.friction"),
    ] {
        let scn = scenario(&d, table);
        let out = xtask(&[
            "monte-carlo",
            scn.as_str(),
            "--trials",
            "2",
            "--out",
            s(&d.join("o")),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{table}: {err}");
        assert!(err.contains(what), "{table}: {err}");
    }
    let out = xtask(&["monte-carlo", "walk_forward", "--trials", "2"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.code() == Some(2) && err.contains("no [randomize]"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn roa_shards_merged_equal_one_map() {
    let d = temp("roa");
    let grid = [
        "roa",
        "--controller",
        "hybrid",
        "--grid",
        "6",
        "--cycles",
        "4",
    ];
    let run = |extra: &[&str]| ok(&[&grid[..], extra].concat());
    run(&["--out", s(&d.join("whole"))]);
    for i in 0..3 {
        run(&[
            "--shard",
            &format!("{i}/3"),
            "--out",
            s(&d.join(format!("s{i}"))),
        ]);
    }
    ok(&[
        "roa-merge",
        s(&d.join("s2")),
        s(&d.join("s0")),
        s(&d.join("s1")),
        "--out",
        s(&d.join("m")),
    ]);
    assert_eq!(read(d.join("m/roa.json")), read(d.join("whole/roa.json")));
    assert!(d.join("m/roa.png").is_file());
    let out = xtask(&[
        "roa-merge",
        s(&d.join("s0")),
        s(&d.join("s1")),
        "--out",
        s(&d.join("bad")),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.code() == Some(2) && err.contains("missing"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

//! Broken inputs give clean errors, never a panic: the robot's URDF, a map (YAML and PGM) and a scenario,
//! mutated at random — truncated, bytes flipped, a number turned into NaN, ∞ or a huge value, a line dropped —
//! are fed to the loaders (wbos-low's model, biped-sim's plant, planner-high's map, the runner's scenario and
//! loop setup). Each accepted or rejected input is fine; a panic fails the test. The number of cases is fixed
//! (no discards); the counts of accepted and rejected inputs are printed.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// One mutation of a text.
#[derive(Debug, Clone)]
enum Mutation {
    /// Keep only this fraction of the bytes.
    Truncate(f64),
    /// XOR the byte at this fraction of the length with a value.
    Flip(f64, u8),
    /// Replace the k-th number (mod the count) by a bad value.
    Number(usize, &'static str),
    /// Drop the line at this fraction of the lines.
    DropLine(f64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0.0..1.0f64).prop_map(Mutation::Truncate),
        (0.0..1.0f64, 1u8..=255).prop_map(|(f, x)| Mutation::Flip(f, x)),
        (
            0usize..10_000,
            prop::sample::select(vec![
                "nan", "NaN", "inf", "-inf", "1e308", "-1e308", "0", "-1", "1e-300"
            ])
        )
            .prop_map(|(k, v)| Mutation::Number(k, v)),
        (0.0..1.0f64).prop_map(Mutation::DropLine),
    ]
}

fn apply(text: &[u8], m: &Mutation) -> Vec<u8> {
    match *m {
        Mutation::Truncate(f) => text[..(f * text.len() as f64) as usize].to_vec(),
        Mutation::Flip(f, x) => {
            let mut t = text.to_vec();
            let i = ((f * t.len() as f64) as usize).min(t.len().saturating_sub(1));
            if let Some(b) = t.get_mut(i) {
                *b ^= x;
            }
            t
        }
        Mutation::Number(k, v) => {
            let s = String::from_utf8_lossy(text).into_owned();
            let re_spans: Vec<(usize, usize)> = number_spans(&s);
            if re_spans.is_empty() {
                return text.to_vec();
            }
            let (a, b) = re_spans[k % re_spans.len()];
            format!("{}{}{}", &s[..a], v, &s[b..]).into_bytes()
        }
        Mutation::DropLine(f) => {
            let s = String::from_utf8_lossy(text);
            let lines: Vec<&str> = s.lines().collect();
            let i = ((f * lines.len() as f64) as usize).min(lines.len().saturating_sub(1));
            lines
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, l)| *l)
                .collect::<Vec<_>>()
                .join("\n")
                .into_bytes()
        }
    }
}

/// Byte spans of the decimal numbers in `s`.
fn number_spans(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let inside_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !inside_word {
            let a = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit() || b[i] == b'.' || b[i] == b'e' || b[i] == b'-')
            {
                i += 1;
            }
            out.push((a, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Runs `f` on `cases` mutations of `text` (or `MUTATION_CASES` from the environment, for long runs); fails on a
/// panic; returns (accepted, rejected).
fn fuzz(name: &str, text: &[u8], cases: u32, f: impl Fn(&[u8]) -> bool) -> (u32, u32) {
    let cases = std::env::var("MUTATION_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(cases);
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let (mut ok, mut err) = (0, 0);
    let strategy = prop::collection::vec(mutation(), 1..4);
    for _ in 0..cases {
        let ms = strategy.new_tree(&mut runner).expect("mutations").current();
        let mut t = text.to_vec();
        for m in &ms {
            t = apply(&t, m);
        }
        match catch_unwind(AssertUnwindSafe(|| f(&t))) {
            Ok(true) => ok += 1,
            Ok(false) => err += 1,
            Err(_) => panic!("{name}: panic on the mutations {ms:?}"),
        }
    }
    eprintln!("{name}: {cases} mutated inputs, {ok} accepted, {err} rejected with an error");
    (ok, err)
}

use proptest::strategy::ValueTree;

#[test]
fn mutated_urdfs_give_errors_not_panics() {
    let text = std::fs::read(runner::workspace_root().join("robots/biped.urdf")).expect("urdf");
    let (_, err) = fuzz("URDF (wbos-low model, biped-sim plant)", &text, 96, |t| {
        let s = String::from_utf8_lossy(t);
        let model = wbos_low::RobotModel::from_urdf_str(&s);
        let plant = biped_sim::RapierBiped::from_urdf_str(
            &s,
            biped_sim::SimSettings::default(),
            &biped_sim::World::empty(),
            &biped_sim::InitialState::biped_in_air(1.0),
        );
        model.is_ok() && plant.is_ok()
    });
    assert!(
        err > 0,
        "the mutations must break some URDFs (else they test nothing)"
    );
}

#[test]
fn mutated_maps_give_errors_not_panics() {
    let maps = runner::workspace_root().join("maps");
    let yaml = std::fs::read(maps.join("tb3_sandbox.yaml")).expect("yaml");
    let pgm = std::fs::read(maps.join("tb3_sandbox.pgm")).expect("pgm");
    let dir = std::env::temp_dir().join(format!("mutated-maps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let (_, err_yaml) = fuzz("map YAML", &yaml, 64, |t| {
        std::fs::write(dir.join("tb3_sandbox.pgm"), &pgm).expect("write");
        planner_high::OccupancyGrid::from_yaml_str(&String::from_utf8_lossy(t), &dir).is_ok()
    });
    // The PGM: mutate its header and first rows (a flip deep in the pixels only changes a shade).
    let head = &pgm[..4096.min(pgm.len())];
    let (_, err_pgm) = fuzz("map PGM", head, 64, |t| {
        let mut bytes = t.to_vec();
        bytes.extend_from_slice(&pgm[head.len()..]);
        std::fs::write(dir.join("tb3_sandbox.pgm"), &bytes).expect("write");
        planner_high::OccupancyGrid::from_yaml_str(&String::from_utf8_lossy(&yaml), &dir).is_ok()
    });
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        err_yaml > 0 && err_pgm > 0,
        "the mutations must break some maps"
    );
}

#[test]
fn mutated_scenarios_give_errors_not_panics() {
    let path = runner::workspace_root().join("scenarios/indoor_sandbox.toml");
    let text = std::fs::read(&path).expect("scenario");
    let (ok, err) = fuzz("scenario (load, then loop setup)", &text, 64, |t| {
        match runner::Scenario::from_toml_str(&String::from_utf8_lossy(t), Path::new(&path)) {
            Ok(s) => runner::closed_loop::ClosedLoop::new(&s, &path)
                .map(|mut l| l.run_ticks(5))
                .is_ok(),
            Err(_) => false,
        }
    });
    assert!(
        err > 0 && ok > 0,
        "some mutated scenarios load and some do not ({ok} / {err})"
    );
}

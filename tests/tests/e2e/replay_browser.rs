//! Issue 19 items 2–3: the replay of `report.html` in a real headless Chromium (Debian's `chromium`; feature
//! `browser`). A short walk is run and reported; the page is opened at three times (`#t=…`) and once with the
//! robot hidden (`&robot=0`, the negative control of the "robot drawn" checks). Chromium's log must show the
//! replay's own ready message (so console capture works) and no error or Content-Security-Policy violation —
//! two control pages prove that the log check does fire on a script error and on a network request. From the
//! screenshots: the 3D view is not uniform and shows both legs, changes between times, and the robot's marker
//! in the top view moves as the logged base moves (direction and relative size of each displacement).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Exact colours the page draws (crates/runner/src/replay.js, report.rs): robot marker, legs.
const MARKER: [u8; 3] = [255, 0, 255];
const LEFT_LEG: [u8; 3] = [230, 120, 20];
const RIGHT_LEG: [u8; 3] = [30, 150, 60];
const WINDOW: (u32, u32) = (1100, 1000);

fn temp_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("e2e-replay-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// An RGB screenshot.
struct Shot {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
}

impl Shot {
    fn px(&self, x: usize, y: usize) -> [u8; 3] {
        let i = 3 * (y * self.w + x);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }
    /// Bounding box (x0, y0, x1, y1) of the pixels of exactly `c`.
    fn bbox(&self, c: [u8; 3]) -> Option<(usize, usize, usize, usize)> {
        let mut b: Option<(usize, usize, usize, usize)> = None;
        for y in 0..self.h {
            for x in 0..self.w {
                if self.px(x, y) == c {
                    b = Some(match b {
                        None => (x, y, x, y),
                        Some((a, bb, cc, d)) => (a.min(x), bb.min(y), cc.max(x), d.max(y)),
                    });
                }
            }
        }
        b
    }
}

/// Decodes a PNG screenshot to RGB.
fn decode(path: &Path) -> Shot {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut dec = png::Decoder::new(std::io::BufReader::new(file));
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = dec.read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
    let info = reader.next_frame(&mut buf).expect("PNG frame");
    let (w, h) = (info.width as usize, info.height as usize);
    let ch = info.color_type.samples();
    let rgb = buf[..w * h * ch]
        .chunks(ch)
        .flat_map(|p| {
            if ch >= 3 {
                [p[0], p[1], p[2]]
            } else {
                [p[0]; 3]
            }
        })
        .collect();
    Shot { w, h, rgb }
}

/// Opens `url` in headless Chromium, writes a screenshot to `png`, returns Chromium's log (stderr).
fn chromium(url: &str, png: &Path) -> String {
    let out = Command::new("chromium")
        .args([
            "--headless=new",
            "--disable-gpu",
            "--no-sandbox",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
            &format!("--window-size={},{}", WINDOW.0, WINDOW.1),
            &format!("--screenshot={}", png.display()),
            url,
        ])
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot start `chromium` ({e}): install Debian's chromium (.ci/run does)")
        });
    assert!(
        png.exists(),
        "no screenshot for {url}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The console lines of a Chromium log that report a problem: script errors, failed loads, CSP violations.
fn console_problems(log: &str) -> Vec<String> {
    log.lines()
        .filter(|l| l.contains("CONSOLE"))
        .filter(|l| {
            let l = l.to_ascii_lowercase();
            [
                "uncaught",
                "error",
                "refused",
                "content security policy",
                "violat",
                "failed",
            ]
            .iter()
            .any(|w| l.contains(w))
        })
        .map(str::to_string)
        .collect()
}

/// Interior of the canvas framed by the CSS border of colour `c` (3 px), from the screenshot.
fn canvas(shot: &Shot, c: [u8; 3]) -> (usize, usize, usize, usize) {
    let (x0, y0, x1, y1) = shot
        .bbox(c)
        .unwrap_or_else(|| panic!("no canvas border {c:?} on the page"));
    assert!(
        x1 > x0 + 100 && y1 > y0 + 100,
        "canvas border {c:?} too small"
    );
    (x0 + 3, y0 + 3, x1 - 3, y1 - 3)
}

fn count(shot: &Shot, r: (usize, usize, usize, usize), c: [u8; 3]) -> usize {
    (r.1..=r.3)
        .flat_map(|y| (r.0..=r.2).map(move |x| (x, y)))
        .filter(|&(x, y)| shot.px(x, y) == c)
        .count()
}

fn centroid(shot: &Shot, r: (usize, usize, usize, usize), c: [u8; 3]) -> Option<[f64; 2]> {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for y in r.1..=r.3 {
        for x in r.0..=r.2 {
            if shot.px(x, y) == c {
                sx += x as f64;
                sy += y as f64;
                n += 1.0;
            }
        }
    }
    (n > 0.0).then(|| [sx / n, sy / n])
}

/// The logged true base (x, y) `[m]` at the last row at or before `t` `[s]` (`log.csv`).
fn base_at(csv: &str, t: f64) -> [f64; 2] {
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |n: &str| {
        head.iter()
            .position(|h| *h == n)
            .unwrap_or_else(|| panic!("no column {n}"))
    };
    let (ct, cx, cy) = (col("t"), col("base_x"), col("base_y"));
    let mut last = [f64::NAN; 2];
    for l in lines {
        let f: Vec<f64> = l
            .split(',')
            .map(|v| v.parse().unwrap_or(f64::NAN))
            .collect();
        if f[ct] > t + 1e-9 {
            break;
        }
        last = [f[cx], f[cy]];
    }
    last
}

#[test]
fn replay_runs_offline_in_chromium_and_draws_the_walk() {
    let dir = temp_dir();
    // walk_forward shortened to 6 s: ~1.5 m of walking, straight ahead (+x).
    let text = std::fs::read_to_string(e2e_tests::repo_path("scenarios/walk_forward.toml"))
        .expect("scenario file")
        .replace("duration_s = 20.0", "duration_s = 6.0");
    assert!(text.contains("duration_s = 6.0"), "duration edited");
    let scenario_path = dir.join("walk_short.toml");
    std::fs::write(&scenario_path, &text).expect("scenario written");
    let scenario = runner::Scenario::load(&scenario_path).unwrap_or_else(|e| panic!("{e}"));
    let out = dir.join("out");
    let report = runner::run_scenario(&scenario_path, &scenario, &out, &mut |_| {})
        .unwrap_or_else(|e| panic!("run: {e}"));
    let url = format!("file://{}", report.files.report.display());
    let csv = std::fs::read_to_string(&report.files.log).expect("log.csv");

    // The log check fires on a script error and on a network request (negative controls).
    let bad_js = dir.join("bad_js.html");
    std::fs::write(&bad_js, format!(
        "<!DOCTYPE html><html><head><meta http-equiv=\"Content-Security-Policy\" content=\"{}\"></head>\
         <body><script>null.f();</script></body></html>", runner::report::CONTENT_SECURITY_POLICY)).expect("write");
    let log = chromium(
        &format!("file://{}", bad_js.display()),
        &dir.join("bad_js.png"),
    );
    assert!(
        !console_problems(&log).is_empty(),
        "a script error is not seen in the log:\n{log}"
    );
    let net = dir.join("net.html");
    std::fs::write(&net, format!(
        "<!DOCTYPE html><html><head><meta http-equiv=\"Content-Security-Policy\" content=\"{}\"></head>\
         <body><img src=\"http://127.0.0.1:9/x.png\"></body></html>", runner::report::CONTENT_SECURITY_POLICY)).expect("write");
    let log = chromium(&format!("file://{}", net.display()), &dir.join("net.png"));
    assert!(
        !console_problems(&log).is_empty(),
        "a network request is not seen in the log:\n{log}"
    );

    let [top_border, view_border] = runner::report::REPLAY_BORDERS;
    let times = [1.5, 3.5, 5.5];
    let mut markers = Vec::new();
    let mut views = Vec::new();
    for t in times {
        let png = dir.join(format!("replay_t{t}.png"));
        let log = chromium(&format!("{url}#t={t}"), &png);
        assert!(
            log.contains("replay ready"),
            "the replay did not run at t = {t}:\n{log}"
        );
        let problems = console_problems(&log);
        assert!(
            problems.is_empty(),
            "console problems at t = {t}: {problems:#?}"
        );
        let shot = decode(&png);
        let top = canvas(&shot, top_border);
        let view = canvas(&shot, view_border);
        // Non-uniform: the 3D view has ground, grid, legs, shaded torso faces and antialiased edges — far
        // more than 20 distinct colours; a blank or single-colour canvas has 1.
        let mut colours: Vec<[u8; 3]> = (view.1..=view.3)
            .flat_map(|y| (view.0..=view.2).map(move |x| (x, y)))
            .map(|(x, y)| shot.px(x, y))
            .collect();
        colours.sort_unstable();
        colours.dedup();
        assert!(
            colours.len() > 20,
            "3D view nearly uniform at t = {t}: {} colours",
            colours.len()
        );
        // Both legs drawn: each is a 6–9 px wide stroke some 100 px long on the 360 px view, so ≥ 300
        // pixels of its exact colour; 100 leaves room for a leg foreshortened to a third.
        for (c, name) in [(LEFT_LEG, "left"), (RIGHT_LEG, "right")] {
            let n = count(&shot, view, c);
            assert!(n > 100, "{name} leg not drawn at t = {t}: {n} px");
        }
        // The marker (a 6 px radius disc): ≈ 113 px, fewer at its antialiased rim; at least 40 exact.
        let n = count(&shot, top, MARKER);
        assert!(
            n > 40,
            "robot marker not in the top view at t = {t}: {n} px"
        );
        markers.push(centroid(&shot, top, MARKER).expect("marker"));
        views.push((shot, view));
    }
    // The 3D view changes between times: the legs swing, the grid slides (more than 1 % of its pixels).
    for k in 1..views.len() {
        let ((a, ra), (b, rb)) = (&views[k - 1], &views[k]);
        let (w, h) = (ra.2 - ra.0, ra.3 - ra.1);
        let changed = (0..=h)
            .flat_map(|y| (0..=w).map(move |x| (x, y)))
            .filter(|&(x, y)| a.px(ra.0 + x, ra.1 + y) != b.px(rb.0 + x, rb.1 + y))
            .count();
        assert!(
            changed * 100 > w * h,
            "3D view unchanged between t = {} and {}",
            times[k - 1],
            times[k]
        );
    }
    // The marker moves as the logged base: each displacement in the base's direction (screen y is up-side
    // down), and the two displacements in the base's ratio of lengths (the view's scale is fixed). 10 % and
    // cos > 0.95 allow the marker's centroid to be off by its antialiased rim (~1 px of ~100 px moved).
    let bases: Vec<[f64; 2]> = times.iter().map(|&t| base_at(&csv, t)).collect();
    let mut lens = Vec::new();
    for k in 1..times.len() {
        let dm = [
            markers[k][0] - markers[k - 1][0],
            -(markers[k][1] - markers[k - 1][1]),
        ];
        let db = [bases[k][0] - bases[k - 1][0], bases[k][1] - bases[k - 1][1]];
        let (lm, lb) = (dm[0].hypot(dm[1]), db[0].hypot(db[1]));
        assert!(
            lb > 0.2,
            "the base hardly moved between t = {} and {}: {lb} m",
            times[k - 1],
            times[k]
        );
        assert!(
            lm > 10.0,
            "marker did not move between t = {} and {}: {markers:?}",
            times[k - 1],
            times[k]
        );
        let cos = (dm[0] * db[0] + dm[1] * db[1]) / (lm * lb);
        assert!(
            cos > 0.95,
            "marker moved off the path: {dm:?} vs base {db:?}"
        );
        lens.push(lm / lb);
    }
    assert!(
        (lens[0] / lens[1] - 1.0).abs() < 0.1,
        "marker scale not consistent: {lens:?} px/m"
    );

    // Negative control: the robot hidden, the same checks see no marker and no legs.
    let png = dir.join("replay_hidden.png");
    let log = chromium(&format!("{url}#t=3.5&robot=0"), &png);
    assert!(log.contains("replay ready"), "{log}");
    let shot = decode(&png);
    let (top, view) = (canvas(&shot, top_border), canvas(&shot, view_border));
    assert_eq!(
        count(&shot, top, MARKER),
        0,
        "marker counted with the robot hidden"
    );
    assert_eq!(
        count(&shot, view, LEFT_LEG) + count(&shot, view, RIGHT_LEG),
        0,
        "legs counted with the robot hidden"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

//! The map loader: row flip, strict thresholds, negate, relative image path, modes, PGM P5/P2 and PNG, and one
//! test per bad-input error. Fixtures are written at run time into a fresh temp folder.

use std::path::{Path, PathBuf};

use planner_high::{Cell, MapError, MapMode, OccupancyGrid, map::parse_meta};

/// A fresh folder under the system temp dir, unique per test.
fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("planner-high-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn write_p5(path: &Path, w: usize, h: usize, px: &[u8]) {
    let mut b = format!("P5\n# fixture\n{w} {h}\n255\n").into_bytes();
    b.extend_from_slice(px);
    std::fs::write(path, b).expect("write pgm");
}

fn write_png(path: &Path, w: u32, h: u32, rgb: &[u8]) {
    let f = std::fs::File::create(path).expect("create png");
    let mut enc = png::Encoder::new(std::io::BufWriter::new(f), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut wr = enc.write_header().expect("png header");
    wr.write_image_data(rgb).expect("png data");
}

const YAML: &str = "image: m.pgm\nresolution: 0.1\norigin: [1.0, -2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n";

#[test]
fn row_flip_top_image_row_is_top_grid_row() {
    let d = tmpdir("flip");
    // 3 × 2 image: top row black (occupied), bottom row white (free).
    write_p5(&d.join("m.pgm"), 3, 2, &[0, 0, 0, 254, 254, 254]);
    std::fs::write(d.join("m.yaml"), YAML).unwrap();
    let g = OccupancyGrid::load_yaml(&d.join("m.yaml")).expect("loads");
    assert_eq!((g.width(), g.height()), (3, 2));
    assert_eq!(
        g.get(0, 1),
        Some(Cell::Occupied),
        "grid row 1 (top) must be the image's row 0"
    );
    assert_eq!(
        g.get(0, 0),
        Some(Cell::Free),
        "grid row 0 (bottom) must be the image's last row"
    );
    // Cell centres: origin + (i + ½)·res.
    let c = g.cell_center_world(2, 1);
    assert!(
        (c[0] - 1.25).abs() < 1e-12 && (c[1] - -1.85).abs() < 1e-12,
        "centre {c:?}, expected [1.25, -1.85]"
    );
    assert_eq!(g.world_to_cell([1.01, -1.99]), Some((0, 0)));
    assert_eq!(
        g.world_to_cell([0.99, -1.99]),
        None,
        "left of the origin is off the map"
    );
}

#[test]
fn thresholds_are_strict_and_negate_flips() {
    let d = tmpdir("thresh");
    // occ = 1 − v/255. With thresholds 0.6 / 0.2 (exact in these values): v = 102 → occ = 0.6 (not > 0.6:
    // unknown), v = 101 → occ > 0.6 (occupied), v = 204 → occ = 0.2 (not < 0.2: unknown), v = 205 → free.
    write_p5(&d.join("m.pgm"), 4, 1, &[102, 101, 204, 205]);
    let yaml = "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.6\nfree_thresh: 0.2\n";
    std::fs::write(d.join("m.yaml"), yaml).unwrap();
    let g = OccupancyGrid::load_yaml(&d.join("m.yaml")).unwrap();
    let row: Vec<Cell> = (0..4).map(|c| g.get(c, 0).unwrap()).collect();
    // 1 − 102/255 = 0.6 exactly in the ratio but not in binary: compute what the rule gives, from the rule.
    let expect = |v: f64| {
        let occ = 1.0 - v / 255.0;
        if occ > 0.6 {
            Cell::Occupied
        } else if occ < 0.2 {
            Cell::Free
        } else {
            Cell::Unknown
        }
    };
    assert_eq!(
        row,
        vec![expect(102.0), expect(101.0), expect(204.0), expect(205.0)]
    );
    assert_eq!(row[1], Cell::Occupied);
    assert_eq!(row[3], Cell::Free);
    // Negate: occ = v/255, so white is occupied and black is free.
    let yaml_neg = yaml.replace("negate: 0", "negate: true");
    std::fs::write(d.join("n.yaml"), yaml_neg).unwrap();
    write_p5(&d.join("m.pgm"), 2, 1, &[0, 255]);
    let g = OccupancyGrid::load_yaml(&d.join("n.yaml")).unwrap();
    assert_eq!(
        (g.get(0, 0), g.get(1, 0)),
        (Some(Cell::Free), Some(Cell::Occupied))
    );
}

#[test]
fn threshold_boundary_exact_values_are_unknown() {
    // A 16-bit P2 with maxval 100 makes occ exact: v = 35 → occ = 0.65 = occupied_thresh → unknown (strict).
    let d = tmpdir("strict");
    std::fs::write(d.join("m.pgm"), "P2\n4 1\n100\n35 34 75 76\n").unwrap();
    std::fs::write(d.join("m.yaml"), YAML).unwrap();
    let g = OccupancyGrid::load_yaml(&d.join("m.yaml")).unwrap();
    let row: Vec<Cell> = (0..4).map(|c| g.get(c, 0).unwrap()).collect();
    // occ: 0.65 (= occ thresh: unknown), 0.66 (occupied), 0.25 (= free thresh: unknown), 0.24 (free).
    assert_eq!(
        row,
        vec![Cell::Unknown, Cell::Occupied, Cell::Unknown, Cell::Free]
    );
}

#[test]
fn relative_image_path_is_relative_to_the_yaml_folder() {
    let d = tmpdir("rel");
    std::fs::create_dir_all(d.join("maps/img")).unwrap();
    write_p5(&d.join("maps/img/m.pgm"), 1, 1, &[254]);
    std::fs::write(
        d.join("maps/m.yaml"),
        YAML.replace("image: m.pgm", "image: img/m.pgm"),
    )
    .unwrap();
    let g = OccupancyGrid::load_yaml(&d.join("maps/m.yaml"))
        .expect("resolves against the YAML's folder");
    assert_eq!(g.get(0, 0), Some(Cell::Free));
    // Absolute paths are taken as they are.
    let abs = d.join("maps/img/m.pgm");
    std::fs::write(
        d.join("abs.yaml"),
        YAML.replace("image: m.pgm", &format!("image: {}", abs.display())),
    )
    .unwrap();
    assert!(OccupancyGrid::load_yaml(&d.join("abs.yaml")).is_ok());
}

#[test]
fn png_rgb_is_averaged_and_rows_flip() {
    let d = tmpdir("png");
    // 1 × 2: top pixel (0, 0, 30) → shade 10/255 → occupied; bottom (250, 254, 255) → free.
    write_png(&d.join("m.png"), 1, 2, &[0, 0, 30, 250, 254, 255]);
    std::fs::write(d.join("m.yaml"), YAML.replace("m.pgm", "m.png")).unwrap();
    let g = OccupancyGrid::load_yaml(&d.join("m.yaml")).unwrap();
    assert_eq!(
        (g.get(0, 1), g.get(0, 0)),
        (Some(Cell::Occupied), Some(Cell::Free))
    );
}

#[test]
fn modes_parse_and_raw_uses_percent() {
    let m = parse_meta(&format!("{YAML}mode: raw\n")).unwrap();
    assert_eq!(m.mode, MapMode::Raw);
    assert_eq!(
        parse_meta(YAML).unwrap().mode,
        MapMode::Trinary,
        "mode defaults to trinary"
    );
    let d = tmpdir("raw");
    write_p5(&d.join("m.pgm"), 3, 1, &[100, 10, 255]);
    std::fs::write(d.join("m.yaml"), format!("{YAML}mode: raw\n")).unwrap();
    let g = OccupancyGrid::load_yaml(&d.join("m.yaml")).unwrap();
    assert_eq!(
        (0..3).map(|c| g.get(c, 0).unwrap()).collect::<Vec<_>>(),
        vec![Cell::Occupied, Cell::Free, Cell::Unknown],
        "raw: 100 % occupied, 10 % free, > 100 unknown"
    );
}

#[test]
fn text_map_top_line_is_top_row() {
    let g = OccupancyGrid::from_text("#..\n..?\n", 0.5, [0.0, 0.0, 0.0]).unwrap();
    assert_eq!(g.get(0, 1), Some(Cell::Occupied));
    assert_eq!(g.get(2, 0), Some(Cell::Unknown));
    assert!(matches!(
        OccupancyGrid::from_text("#.x\n", 0.5, [0.0; 3]),
        Err(MapError::TextMap { line: 1, .. })
    ));
    assert!(matches!(
        OccupancyGrid::from_text("##\n#\n", 0.5, [0.0; 3]),
        Err(MapError::TextMap { line: 2, .. })
    ));
}

fn meta_err(yaml: &str) -> MapError {
    parse_meta(yaml).expect_err("must be rejected")
}

#[test]
fn bad_yaml_each_error() {
    assert!(matches!(
        meta_err(&YAML.replace("resolution: 0.1\n", "")),
        MapError::MissingTag { tag: "resolution" }
    ));
    assert!(matches!(
        meta_err(&YAML.replace("image: m.pgm\n", "")),
        MapError::MissingTag { tag: "image" }
    ));
    assert!(matches!(
        meta_err(&YAML.replace("negate: 0\n", "")),
        MapError::MissingTag { tag: "negate" }
    ));
    assert!(matches!(
        meta_err(&YAML.replace("0.1", "abc")),
        MapError::NotANumber {
            tag: "resolution",
            ..
        }
    ));
    assert!(matches!(
        meta_err(&YAML.replace("0.65", "high")),
        MapError::NotANumber {
            tag: "occupied_thresh",
            ..
        }
    ));
    assert!(matches!(
        meta_err(&YAML.replace("[1.0, -2.0, 0.0]", "[1.0, -2.0]")),
        MapError::BadOrigin { .. }
    ));
    assert!(matches!(
        meta_err(&YAML.replace("[1.0, -2.0, 0.0]", "[1.0, x, 0.0]")),
        MapError::BadOrigin { .. }
    ));
    assert!(matches!(
        meta_err(&YAML.replace("0.65", "1.5")),
        MapError::ThresholdOutOfRange {
            tag: "occupied_thresh",
            ..
        }
    ));
    assert!(matches!(
        meta_err(&YAML.replace("0.25", "-0.1")),
        MapError::ThresholdOutOfRange {
            tag: "free_thresh",
            ..
        }
    ));
    match meta_err(&YAML.replace("0.25", "0.7")) {
        MapError::ThresholdOrder { free, occupied } => assert_eq!((free, occupied), (0.7, 0.65)),
        e => panic!("expected ThresholdOrder, got {e}"),
    }
    assert!(
        matches!(
            meta_err(&YAML.replace("0.25", "0.65")),
            MapError::ThresholdOrder { .. }
        ),
        "free = occupied is rejected"
    );
    assert!(matches!(
        meta_err(&YAML.replace("negate: 0", "negate: 2")),
        MapError::BadNegate { .. }
    ));
    assert!(matches!(
        meta_err(&format!("{YAML}mode: fancy\n")),
        MapError::BadMode { .. }
    ));
    assert!(matches!(
        meta_err(&YAML.replace("0.1", "-0.1")),
        MapError::BadResolution { .. }
    ));
    assert!(matches!(
        meta_err("image: [unclosed"),
        MapError::Yaml { .. }
    ));
    // Messages name the offending tag.
    assert!(
        meta_err(&YAML.replace("0.1", "abc"))
            .to_string()
            .contains("resolution")
    );
}

#[test]
fn bad_image_each_error() {
    let d = tmpdir("badimg");
    std::fs::write(d.join("m.yaml"), YAML).unwrap();
    assert!(matches!(
        OccupancyGrid::load_yaml(&d.join("m.yaml")),
        Err(MapError::ImageMissing { .. })
    ));
    std::fs::write(d.join("m.pgm"), "P6\n1 1\n255\nabc").unwrap();
    assert!(
        matches!(
            OccupancyGrid::load_yaml(&d.join("m.yaml")),
            Err(MapError::ImageFormat { .. })
        ),
        "P6 is not P5/P2"
    );
    std::fs::write(d.join("m.pgm"), b"P5\n4 4\n255\n\x00\x00").unwrap();
    let e = OccupancyGrid::load_yaml(&d.join("m.yaml")).expect_err("truncated");
    assert!(
        matches!(e, MapError::ImageFormat { .. }) && e.to_string().contains("bytes of data"),
        "{e}"
    );
    // A header that claims a huge image is refused before anything is allocated (it used to abort the
    // process on the allocation), and so is one larger than the data that follows.
    for header in [
        "P5\n100000 100000\n255\n",
        "P5\n3000000000 3000000000\n255\n",
        "P2\n9000 9000\n255\n1 2 3\n",
    ] {
        std::fs::write(d.join("m.pgm"), header).unwrap();
        let e = OccupancyGrid::load_yaml(&d.join("m.yaml")).expect_err("huge header");
        let msg = e.to_string();
        assert!(
            matches!(e, MapError::ImageFormat { .. }) && msg.contains("pixels"),
            "{header:?}: {msg}"
        );
    }
    std::fs::write(d.join("m.pgm"), "P2\n2 1\n255\n1\n").unwrap();
    assert!(
        matches!(
            OccupancyGrid::load_yaml(&d.join("m.yaml")),
            Err(MapError::ImageFormat { .. })
        ),
        "too few P2 values"
    );
    std::fs::write(d.join("m.pgm"), b"\x89PNG\r\n\x1a\ngarbage").unwrap();
    assert!(
        matches!(
            OccupancyGrid::load_yaml(&d.join("m.yaml")),
            Err(MapError::ImageFormat { .. })
        ),
        "broken PNG"
    );
    assert!(matches!(
        OccupancyGrid::load_yaml(&d.join("nope.yaml")),
        Err(MapError::Io { .. })
    ));
}

#[test]
fn the_real_maps_load() {
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps");
    let g = OccupancyGrid::load_yaml(&maps.join("depot.yaml")).expect("depot loads");
    assert_eq!((g.width(), g.height(), g.resolution()), (604, 307, 0.05));
    let t = OccupancyGrid::load_yaml(&maps.join("tb3_sandbox.yaml")).expect("tb3_sandbox loads");
    assert_eq!((t.width(), t.height()), (384, 384));
    assert_eq!(t.origin(), [-10.0, -10.0, 0.0]);
    let free = t.cells().iter().filter(|&&c| c == Cell::Free).count();
    assert!(
        free > 1000 && free < 384 * 384 / 2,
        "tb3_sandbox free cells {free}: a small arena in unknown space"
    );
}

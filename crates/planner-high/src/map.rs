//! Occupancy grids: the ROS `map_server` format (YAML + PGM P5/P2 or PNG) and a plain-text format for tests.
//!
//! Conventions (those of `map_server`): grid row 0 is the *bottom* of the map, image row 0 is its *top*;
//! `origin = [x, y, yaw]` is the pose of the lower-left corner of the lower-left cell, so the centre of cell
//! `(col, row)` is `origin + R(yaw)·((col + ½)·res, (row + ½)·res)`. The yaw is honoured (the grid is rotated
//! about the origin); most maps have yaw = 0.

use std::path::{Path, PathBuf};

use yaml_rust2::{Yaml, YamlLoader};

use crate::Point2;

/// The class of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    /// Known free space.
    Free,
    /// Known obstacle.
    Occupied,
    /// Never observed.
    Unknown,
}

/// How pixel values become occupancy (the YAML `mode` tag).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapMode {
    /// Occupied above `occupied_thresh`, free below `free_thresh` (both strict), unknown between (the default).
    Trinary,
    /// Like trinary for the planner: the in-between probabilities are classed as unknown.
    Scale,
    /// The pixel value is the occupancy in percent: `v ≤ 100` is compared with the thresholds, `v > 100` is unknown.
    Raw,
}

/// Errors of loading a map. Each bad input has its own variant naming the offending tag, value or file.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// A file could not be read.
    #[error("cannot read {path}: {reason}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        reason: String,
    },
    /// The YAML text does not parse or is not a mapping.
    #[error("map YAML is malformed: {reason}")]
    Yaml {
        /// What the parser said.
        reason: String,
    },
    /// A required tag is absent.
    #[error("map YAML lacks the tag `{tag}`")]
    MissingTag {
        /// The tag name.
        tag: &'static str,
    },
    /// A tag that must be a number is not one (or is not finite).
    #[error("map YAML tag `{tag}` is not a number: `{value}`")]
    NotANumber {
        /// The tag name.
        tag: &'static str,
        /// Its text.
        value: String,
    },
    /// `origin` is not a list of three numbers.
    #[error("map YAML `origin` must be [x, y, yaw] (3 numbers), got {got}")]
    BadOrigin {
        /// What was found.
        got: String,
    },
    /// `resolution` is not positive.
    #[error("map YAML `resolution` must be > 0 m/cell, got {value}")]
    BadResolution {
        /// The value.
        value: f64,
    },
    /// `negate` is not 0/1/true/false.
    #[error("map YAML `negate` must be 0, 1, true or false, got `{value}`")]
    BadNegate {
        /// Its text.
        value: String,
    },
    /// `mode` is not trinary, scale or raw.
    #[error("map YAML `mode` must be trinary, scale or raw, got `{value}`")]
    BadMode {
        /// Its text.
        value: String,
    },
    /// A threshold lies outside [0, 1].
    #[error("map YAML `{tag}` must lie in [0, 1], got {value}")]
    ThresholdOutOfRange {
        /// The tag name.
        tag: &'static str,
        /// The value.
        value: f64,
    },
    /// `free_thresh ≥ occupied_thresh`.
    #[error("map YAML needs free_thresh < occupied_thresh, got free {free} ≥ occupied {occupied}")]
    ThresholdOrder {
        /// `free_thresh`.
        free: f64,
        /// `occupied_thresh`.
        occupied: f64,
    },
    /// The image file named by the YAML does not exist.
    #[error("map image {path} does not exist")]
    ImageMissing {
        /// The resolved path.
        path: PathBuf,
    },
    /// The image is not a P5/P2 PGM or a PNG, or it is truncated/malformed.
    #[error("map image {path} is not a valid P5/P2 PGM or PNG: {reason}")]
    ImageFormat {
        /// The resolved path.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The plain-text map is malformed.
    #[error("text map line {line}: {reason}")]
    TextMap {
        /// 1-based line number (from the top).
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

/// The tags of a `map_server` YAML file, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct MapMeta {
    /// Image path as written in the YAML.
    pub image: String,
    /// Cell size `[m]`.
    pub resolution: f64,
    /// Pose `[m, m, rad]` of the lower-left corner of the lower-left cell.
    pub origin: [f64; 3],
    /// Whether white means occupied.
    pub negate: bool,
    /// Occupancy above which a cell is occupied, in [0, 1].
    pub occupied_thresh: f64,
    /// Occupancy below which a cell is free, in [0, 1].
    pub free_thresh: f64,
    /// Interpretation of the pixel values.
    pub mode: MapMode,
}

/// A 2-D occupancy grid with its placement in the world. Row 0 is the bottom row.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    width: usize,
    height: usize,
    resolution: f64,
    origin: [f64; 3],
    cells: Vec<Cell>,
}

impl OccupancyGrid {
    /// A grid from cells in row-major order, row 0 at the bottom. `resolution` in `[m]`, `origin` `[m, m, rad]`.
    ///
    /// # Errors
    /// [`MapError::BadResolution`] for a non-positive resolution; [`MapError::TextMap`] if the cell count is not
    /// `width · height` or the size is zero.
    pub fn new(
        width: usize,
        height: usize,
        resolution: f64,
        origin: [f64; 3],
        cells: Vec<Cell>,
    ) -> Result<Self, MapError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(MapError::BadResolution { value: resolution });
        }
        if width == 0 || height == 0 || cells.len() != width * height {
            return Err(MapError::TextMap {
                line: 0,
                reason: format!("{} cells for a {width} × {height} grid", cells.len()),
            });
        }
        if origin.iter().any(|v| !v.is_finite()) {
            return Err(MapError::BadOrigin {
                got: format!("{origin:?}"),
            });
        }
        Ok(Self {
            width,
            height,
            resolution,
            origin,
            cells,
        })
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }
    /// Cell size `[m]`.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }
    /// Pose `[m, m, rad]` of the lower-left corner of the lower-left cell.
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }
    /// Cells in row-major order, row 0 at the bottom.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }
    /// The cell at column `col`, row `row` (row 0 = bottom), or `None` off the grid.
    pub fn get(&self, col: usize, row: usize) -> Option<Cell> {
        (col < self.width && row < self.height).then(|| self.cells[row * self.width + col])
    }

    /// World position `[m]` of the centre of cell `(col, row)`.
    pub fn cell_center_world(&self, col: usize, row: usize) -> Point2 {
        let gx = (col as f64 + 0.5) * self.resolution;
        let gy = (row as f64 + 0.5) * self.resolution;
        let (s, c) = self.origin[2].sin_cos();
        [
            self.origin[0] + c * gx - s * gy,
            self.origin[1] + s * gx + c * gy,
        ]
    }

    /// Continuous grid coordinates `[cells]` of a world point: cell `(i, j)` spans `[i, i+1) × [j, j+1)`.
    pub fn world_to_grid(&self, p_world: Point2) -> Point2 {
        let dx = p_world[0] - self.origin[0];
        let dy = p_world[1] - self.origin[1];
        let (s, c) = self.origin[2].sin_cos();
        [
            (c * dx + s * dy) / self.resolution,
            (-s * dx + c * dy) / self.resolution,
        ]
    }

    /// The cell `(col, row)` containing a world point, or `None` off the grid (or for a NaN).
    pub fn world_to_cell(&self, p_world: Point2) -> Option<(usize, usize)> {
        let [gx, gy] = self.world_to_grid(p_world);
        if !(gx >= 0.0 && gy >= 0.0) {
            return None;
        }
        let (col, row) = (gx.floor() as usize, gy.floor() as usize);
        (col < self.width && row < self.height).then_some((col, row))
    }

    /// Parses the plain-text map format: one line per row, the FIRST line is the TOP row; `.` free,
    /// `#` occupied, `?` unknown; blank lines and lines starting with `;` are ignored.
    ///
    /// # Errors
    /// [`MapError::TextMap`] for an unknown character, ragged lines or an empty map.
    pub fn from_text(text: &str, resolution: f64, origin: [f64; 3]) -> Result<Self, MapError> {
        let mut rows: Vec<Vec<Cell>> = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with(';') {
                continue;
            }
            let mut row = Vec::with_capacity(line.len());
            for ch in line.chars() {
                row.push(match ch {
                    '.' => Cell::Free,
                    '#' => Cell::Occupied,
                    '?' => Cell::Unknown,
                    other => {
                        return Err(MapError::TextMap {
                            line: n + 1,
                            reason: format!("unknown character `{other}` (use . # ?)"),
                        });
                    }
                });
            }
            if let Some(first) = rows.first()
                && first.len() != row.len()
            {
                return Err(MapError::TextMap {
                    line: n + 1,
                    reason: format!("{} cells, the first row has {}", row.len(), first.len()),
                });
            }
            rows.push(row);
        }
        if rows.is_empty() {
            return Err(MapError::TextMap {
                line: 0,
                reason: "no rows".into(),
            });
        }
        let (width, height) = (rows[0].len(), rows.len());
        let cells: Vec<Cell> = rows.into_iter().rev().flatten().collect();
        Self::new(width, height, resolution, origin, cells)
    }

    /// Loads a `map_server` YAML file and the image it names (relative to the YAML's folder unless absolute).
    ///
    /// # Errors
    /// Any [`MapError`]: unreadable file, malformed or missing tags, bad image.
    pub fn load_yaml(path: &Path) -> Result<Self, MapError> {
        let text = std::fs::read_to_string(path).map_err(|e| MapError::Io {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let dir = path.parent().unwrap_or_else(|| Path::new("."));
        Self::from_yaml_str(&text, dir)
    }

    /// Like [`Self::load_yaml`] from the YAML text, with relative image paths resolved against `base_dir`.
    ///
    /// # Errors
    /// Any [`MapError`].
    pub fn from_yaml_str(yaml: &str, base_dir: &Path) -> Result<Self, MapError> {
        let meta = parse_meta(yaml)?;
        let image_path = {
            let p = Path::new(&meta.image);
            if p.is_absolute() {
                p.to_path_buf()
            } else {
                base_dir.join(p)
            }
        };
        if !image_path.exists() {
            return Err(MapError::ImageMissing { path: image_path });
        }
        let bytes = std::fs::read(&image_path).map_err(|e| MapError::Io {
            path: image_path.clone(),
            reason: e.to_string(),
        })?;
        let img = decode_image(&bytes).map_err(|reason| MapError::ImageFormat {
            path: image_path.clone(),
            reason,
        })?;
        Ok(Self::from_image(&img, &meta))
    }

    /// Classifies a decoded image by the `map_server` rules, flipping rows (image top = grid top row).
    fn from_image(img: &GrayImage, meta: &MapMeta) -> Self {
        let mut cells = Vec::with_capacity(img.width * img.height);
        for row in 0..img.height {
            let img_row = img.height - 1 - row;
            for col in 0..img.width {
                let v = img.shade[img_row * img.width + col];
                cells.push(classify(v, img.max, meta));
            }
        }
        Self {
            width: img.width,
            height: img.height,
            resolution: meta.resolution,
            origin: meta.origin,
            cells,
        }
    }
}

/// One pixel → one cell: `occ = negate ? shade : 1 − shade`, shade = value / max, thresholds strict.
fn classify(value: f64, max: f64, meta: &MapMeta) -> Cell {
    let thresholds = |occ: f64| {
        if occ > meta.occupied_thresh {
            Cell::Occupied
        } else if occ < meta.free_thresh {
            Cell::Free
        } else {
            Cell::Unknown
        }
    };
    match meta.mode {
        MapMode::Trinary | MapMode::Scale => {
            let shade = value / max;
            thresholds(if meta.negate { shade } else { 1.0 - shade })
        }
        MapMode::Raw => {
            // Raw: the (8-bit) value is the occupancy in percent.
            let v = (value / max * 255.0).round();
            if v > 100.0 {
                Cell::Unknown
            } else {
                thresholds(v / 100.0)
            }
        }
    }
}

fn number(doc: &Yaml, tag: &'static str) -> Result<f64, MapError> {
    let y = &doc[tag];
    let v = match y {
        Yaml::BadValue => return Err(MapError::MissingTag { tag }),
        Yaml::Real(_) => y.as_f64(),
        Yaml::Integer(i) => Some(*i as f64),
        _ => None,
    };
    match v {
        Some(v) if v.is_finite() => Ok(v),
        _ => Err(MapError::NotANumber {
            tag,
            value: yaml_text(y),
        }),
    }
}

fn yaml_text(y: &Yaml) -> String {
    match y {
        Yaml::Real(s) | Yaml::String(s) => s.clone(),
        Yaml::Integer(i) => i.to_string(),
        Yaml::Boolean(b) => b.to_string(),
        Yaml::Null => "null".into(),
        other => format!("{other:?}"),
    }
}

/// Parses and validates the tags of a `map_server` YAML file.
///
/// # Errors
/// [`MapError`] naming the first bad or missing tag.
pub fn parse_meta(yaml: &str) -> Result<MapMeta, MapError> {
    let docs = YamlLoader::load_from_str(yaml).map_err(|e| MapError::Yaml {
        reason: e.to_string(),
    })?;
    let doc = docs.into_iter().next().ok_or(MapError::Yaml {
        reason: "empty document".into(),
    })?;
    if !doc.is_hash() {
        return Err(MapError::Yaml {
            reason: "the document is not a mapping".into(),
        });
    }
    let image = match &doc["image"] {
        Yaml::BadValue => return Err(MapError::MissingTag { tag: "image" }),
        Yaml::String(s) => s.clone(),
        other => yaml_text(other),
    };
    let resolution = number(&doc, "resolution")?;
    if resolution <= 0.0 {
        return Err(MapError::BadResolution { value: resolution });
    }
    let origin = match &doc["origin"] {
        Yaml::BadValue => return Err(MapError::MissingTag { tag: "origin" }),
        Yaml::Array(a) if a.len() == 3 => {
            let mut o = [0.0; 3];
            for (k, y) in a.iter().enumerate() {
                o[k] = match y {
                    Yaml::Real(_) => y.as_f64(),
                    Yaml::Integer(i) => Some(*i as f64),
                    _ => None,
                }
                .filter(|v| v.is_finite())
                .ok_or_else(|| MapError::BadOrigin {
                    got: format!("element {k} = `{}`", yaml_text(y)),
                })?;
            }
            o
        }
        Yaml::Array(a) => {
            return Err(MapError::BadOrigin {
                got: format!("{} numbers", a.len()),
            });
        }
        other => {
            return Err(MapError::BadOrigin {
                got: format!("`{}`", yaml_text(other)),
            });
        }
    };
    let negate = match &doc["negate"] {
        Yaml::BadValue => return Err(MapError::MissingTag { tag: "negate" }),
        Yaml::Integer(0) | Yaml::Boolean(false) => false,
        Yaml::Integer(1) | Yaml::Boolean(true) => true,
        other => {
            return Err(MapError::BadNegate {
                value: yaml_text(other),
            });
        }
    };
    let occupied_thresh = number(&doc, "occupied_thresh")?;
    let free_thresh = number(&doc, "free_thresh")?;
    for (tag, value) in [
        ("occupied_thresh", occupied_thresh),
        ("free_thresh", free_thresh),
    ] {
        if !(0.0..=1.0).contains(&value) {
            return Err(MapError::ThresholdOutOfRange { tag, value });
        }
    }
    if free_thresh >= occupied_thresh {
        return Err(MapError::ThresholdOrder {
            free: free_thresh,
            occupied: occupied_thresh,
        });
    }
    let mode = match &doc["mode"] {
        Yaml::BadValue => MapMode::Trinary,
        Yaml::String(s) if s == "trinary" => MapMode::Trinary,
        Yaml::String(s) if s == "scale" => MapMode::Scale,
        Yaml::String(s) if s == "raw" => MapMode::Raw,
        other => {
            return Err(MapError::BadMode {
                value: yaml_text(other),
            });
        }
    };
    Ok(MapMeta {
        image,
        resolution,
        origin,
        negate,
        occupied_thresh,
        free_thresh,
        mode,
    })
}

/// The largest image a map may have, in pixels (10 000 × 10 000).
const MAX_PIXELS: usize = 100_000_000;

/// A decoded grey image: `shade` in `[0, max]`, row 0 at the top (image order).
struct GrayImage {
    width: usize,
    height: usize,
    max: f64,
    shade: Vec<f64>,
}

fn decode_image(bytes: &[u8]) -> Result<GrayImage, String> {
    if bytes.starts_with(b"P5") || bytes.starts_with(b"P2") {
        decode_pgm(bytes)
    } else if bytes.starts_with(&[0x89, b'P', b'N', b'G']) {
        decode_png(bytes)
    } else {
        Err("unknown magic (expected P5, P2 or PNG)".into())
    }
}

/// Decodes a binary (P5) or ASCII (P2) PGM, 8- or 16-bit.
fn decode_pgm(bytes: &[u8]) -> Result<GrayImage, String> {
    let binary = bytes[1] == b'5';
    let mut pos = 2;
    let mut header = [0usize; 3];
    let next_token = |pos: &mut usize| -> Result<&[u8], String> {
        loop {
            while *pos < bytes.len() && bytes[*pos].is_ascii_whitespace() {
                *pos += 1;
            }
            if *pos < bytes.len() && bytes[*pos] == b'#' {
                while *pos < bytes.len() && bytes[*pos] != b'\n' {
                    *pos += 1;
                }
                continue;
            }
            break;
        }
        let start = *pos;
        while *pos < bytes.len() && !bytes[*pos].is_ascii_whitespace() {
            *pos += 1;
        }
        if start == *pos {
            Err("truncated header".into())
        } else {
            Ok(&bytes[start..*pos])
        }
    };
    for (k, name) in ["width", "height", "maxval"].iter().enumerate() {
        let tok = next_token(&mut pos)?;
        header[k] = std::str::from_utf8(tok)
            .ok()
            .and_then(|s| s.parse().ok())
            .filter(|&v: &usize| v > 0)
            .ok_or_else(|| format!("bad {name} `{}`", String::from_utf8_lossy(tok)))?;
    }
    let [width, height, maxval] = header;
    if maxval > 65535 {
        return Err(format!("maxval {maxval} > 65535"));
    }
    // Bound the size before allocating: a header may claim any size. Every pixel takes at least one byte
    // of the file, and a map of more than MAX_PIXELS cells (10 000 × 10 000: 500 m square at 5 cm) is refused.
    let n = width
        .checked_mul(height)
        .filter(|&n| n <= MAX_PIXELS)
        .ok_or_else(|| {
            format!("image of {width} × {height} pixels is larger than {MAX_PIXELS} pixels")
        })?;
    let remaining = bytes.len().saturating_sub(pos);
    if remaining < n {
        return Err(format!(
            "header claims {width} × {height} pixels but only {remaining} bytes of data follow"
        ));
    }
    let mut shade = Vec::with_capacity(n);
    if binary {
        pos += 1; // exactly one whitespace after maxval
        let bpp = if maxval < 256 { 1 } else { 2 };
        let data = bytes.get(pos..).unwrap_or(&[]);
        if data.len() < n * bpp {
            return Err(format!(
                "{} data bytes for {width} × {height} pixels",
                data.len()
            ));
        }
        for k in 0..n {
            let v = if bpp == 1 {
                f64::from(data[k])
            } else {
                f64::from(u16::from_be_bytes([data[2 * k], data[2 * k + 1]]))
            };
            shade.push(v);
        }
    } else {
        for _ in 0..n {
            let tok = next_token(&mut pos).map_err(|_| format!("fewer than {n} pixel values"))?;
            let v: usize = std::str::from_utf8(tok)
                .ok()
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| format!("bad pixel value `{}`", String::from_utf8_lossy(tok)))?;
            shade.push(v as f64);
        }
    }
    if shade.iter().any(|&v| v > maxval as f64) {
        return Err(format!("a pixel exceeds maxval {maxval}"));
    }
    Ok(GrayImage {
        width,
        height,
        max: maxval as f64,
        shade,
    })
}

/// Decodes a PNG (grey, grey+alpha, RGB, RGBA, palette; any depth) to 8-bit shades, RGB averaged, alpha ignored.
fn decode_png(bytes: &[u8]) -> Result<GrayImage, String> {
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = dec.read_info().map_err(|e| e.to_string())?;
    let size = reader.output_buffer_size().ok_or("image too large")?;
    let mut buf = vec![0u8; size];
    let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
    let (w, h) = (info.width as usize, info.height as usize);
    let channels = info.color_type.samples();
    let color = match info.color_type {
        png::ColorType::Grayscale | png::ColorType::GrayscaleAlpha => 1,
        _ => 3,
    };
    let mut shade = Vec::with_capacity(w * h);
    for row in 0..h {
        let line = &buf[row * info.line_size..];
        for col in 0..w {
            let px = &line[col * channels..col * channels + color];
            shade.push(px.iter().map(|&v| f64::from(v)).sum::<f64>() / color as f64);
        }
    }
    Ok(GrayImage {
        width: w,
        height: h,
        max: 255.0,
        shade,
    })
}

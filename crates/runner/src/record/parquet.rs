//! `log.parquet` (feature `parquet`): the per-tick log as an Apache Parquet file, written as the run goes
//! through the `parquet` crate's own column writer (no Arrow). The columns are those of `log.csv`, same
//! names and order, each as DOUBLE (full precision, where the CSV rounds), but the stance as a UTF-8 string
//! and the 0/1 flags (`contact_left`, `contact_right`, `replan`, `height_limited`) as BOOLEAN; the file's
//! key-value metadata holds `units`, a JSON object of column → unit ([`super::units::column_units`]).
//! pandas (`read_parquet`), polars and DuckDB read it directly. Snappy-compressed, row groups of
//! [`ROW_GROUP_ROWS`] rows.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::basic::Compression;
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::ColumnPath;

use super::TickRow;
use super::recorder::RowSink;
use crate::error::RunError;

/// Rows per row group: 16384 (16.4 s at 1 kHz). The sink buffers one group: 128 kB per DOUBLE column, ≈ 9 MB
/// for the paper's robot (70 columns). The writer keeps each closed group's metadata until it closes the file:
/// measured, the peak RSS of `stepping_in_place` grows by ≈ 3.8 kB per simulated second with this log (27 MB
/// at 60 s, 33 MB at 1800 s), against none with `log.csv`.
pub const ROW_GROUP_ROWS: usize = 16384;

/// The columns that are BOOLEAN in the Parquet log (0/1 in `log.csv`).
const FLAGS: [&str; 4] = ["contact_left", "contact_right", "replan", "height_limited"];

/// One column's values of the row group being filled.
#[derive(Debug)]
enum Column {
    Double(Vec<f64>),
    Bool(Vec<bool>),
    Text(Vec<ByteArray>),
}

/// A cell of a row, in column order.
enum Cell {
    F(f64),
    B(bool),
    S(&'static str),
}

/// Visits the cells of `r` in the order of [`super::csv_header`].
fn cells(r: &TickRow, mut f: impl FnMut(Cell)) {
    let fs = |vs: &[f64], f: &mut dyn FnMut(Cell)| vs.iter().for_each(|v| f(Cell::F(*v)));
    fs(&[r.t], &mut f);
    fs(&r.p_world_com, &mut f);
    fs(&r.v_world_com, &mut f);
    fs(&[r.z_des, r.lambda, r.s, r.v_lyap, r.y_rel], &mut f);
    fs(&r.p_world_cop, &mut f);
    f(Cell::S(r.support.name()));
    f(Cell::B(r.contact[0]));
    f(Cell::B(r.contact[1]));
    fs(&r.f_normal, &mut f);
    fs(r.tau.as_slice(), &mut f);
    fs(&r.task_err, &mut f);
    fs(&r.p_world_swing_target, &mut f);
    fs(&r.rpy_torso, &mut f);
    fs(&[r.heading_plan], &mut f);
    f(Cell::B(r.replanned));
    fs(&[r.controller_us, r.plant_us, r.zddot_des, r.eta], &mut f);
    f(Cell::B(r.height_limited));
    fs(&[r.zdot_des, r.height_authority], &mut f);
    for b in [&r.base_true, &r.base_est] {
        fs(&b.p, &mut f);
        fs(&b.rpy, &mut f);
        fs(&b.v, &mut f);
    }
}

/// The streaming Parquet log.
pub struct ParquetSink {
    path: PathBuf,
    writer: Option<SerializedFileWriter<BufWriter<File>>>,
    columns: Vec<Column>,
    /// The stance names as Parquet strings, made once (a clone shares the bytes: no allocation per row).
    stances: [(&'static str, ByteArray); 3],
    joints: usize,
    buffered: usize,
    every: usize,
    seen: usize,
}

impl std::fmt::Debug for ParquetSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParquetSink")
            .field("path", &self.path)
            .field("buffered", &self.buffered)
            .field("every", &self.every)
            .finish_non_exhaustive()
    }
}

fn output_error(path: &Path, e: impl std::fmt::Display) -> RunError {
    RunError::Output {
        path: path.to_path_buf(),
        message: format!("parquet: {e}"),
    }
}

impl ParquetSink {
    /// Creates `path` for the log of a robot with the actuated `joints`; every `every`-th row pushed (the
    /// first included) is written.
    ///
    /// # Errors
    /// [`RunError::Output`] when the file cannot be created.
    pub fn create<S: AsRef<str>>(
        path: &Path,
        joints: &[S],
        every: usize,
    ) -> Result<Self, RunError> {
        let units = super::units::column_units(joints);
        let mut schema = String::from("message biped_log {\n");
        let mut columns = Vec::with_capacity(units.len());
        for (name, _) in &units {
            let (ty, col) = if name == "stance" {
                (
                    "BYTE_ARRAY",
                    Column::Text(Vec::with_capacity(ROW_GROUP_ROWS)),
                )
            } else if FLAGS.contains(&name.as_str()) {
                ("BOOLEAN", Column::Bool(Vec::with_capacity(ROW_GROUP_ROWS)))
            } else {
                ("DOUBLE", Column::Double(Vec::with_capacity(ROW_GROUP_ROWS)))
            };
            let logical = if name == "stance" { " (UTF8)" } else { "" };
            schema.push_str(&format!("  REQUIRED {ty} {name}{logical};\n"));
            columns.push(col);
        }
        schema.push('}');
        let schema = parquet::schema::parser::parse_message_type(&schema)
            .map_err(|e| output_error(path, e))?;
        let units_json = serde_json::Value::Object(
            units
                .iter()
                .map(|(c, u)| (c.clone(), serde_json::Value::from(*u)))
                .collect(),
        );
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_dictionary_enabled(false)
            .set_column_dictionary_enabled(ColumnPath::from("stance"), true)
            .set_statistics_enabled(EnabledStatistics::Chunk)
            .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
            .set_key_value_metadata(Some(vec![
                KeyValue::new("units".to_owned(), units_json.to_string()),
                KeyValue::new(
                    "description".to_owned(),
                    "biped locomotion closed-loop log: one row per logged control tick, the columns of \
                     log.csv (world frame, SI units; `units` gives each column's)"
                        .to_owned(),
                ),
            ]))
            .build();
        let file = File::create(path).map_err(|e| output_error(path, e))?;
        let writer =
            SerializedFileWriter::new(BufWriter::new(file), Arc::new(schema), Arc::new(props))
                .map_err(|e| output_error(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            writer: Some(writer),
            columns,
            stances: ["left", "right", "double"].map(|n| (n, ByteArray::from(n))),
            joints: joints.len(),
            buffered: 0,
            every: every.max(1),
            seen: 0,
        })
    }

    /// Writes the buffered rows as one row group.
    fn flush_group(&mut self) -> Result<(), RunError> {
        if self.buffered == 0 {
            return Ok(());
        }
        let path = self.path.clone();
        let err = |e: parquet::errors::ParquetError| output_error(&path, e);
        let writer = self
            .writer
            .as_mut()
            .ok_or_else(|| output_error(&path, "the file is already closed"))?;
        let mut group = writer.next_row_group().map_err(err)?;
        for col in &mut self.columns {
            let mut w = group
                .next_column()
                .map_err(err)?
                .ok_or_else(|| output_error(&path, "more buffered columns than the schema has"))?;
            match col {
                Column::Double(v) => w.typed::<DoubleType>().write_batch(v, None, None),
                Column::Bool(v) => w.typed::<BoolType>().write_batch(v, None, None),
                Column::Text(v) => w.typed::<ByteArrayType>().write_batch(v, None, None),
            }
            .map_err(err)?;
            w.close().map_err(err)?;
            match col {
                Column::Double(v) => v.clear(),
                Column::Bool(v) => v.clear(),
                Column::Text(v) => v.clear(),
            }
        }
        group.close().map_err(err)?;
        self.buffered = 0;
        Ok(())
    }
}

impl RowSink for ParquetSink {
    fn push(&mut self, r: &TickRow) -> Result<(), RunError> {
        let keep = self.seen.is_multiple_of(self.every);
        self.seen += 1;
        if !keep {
            return Ok(());
        }
        if r.tau.len() != self.joints {
            return Err(output_error(
                &self.path,
                format!(
                    "a row at t = {} s has {} torques for {} actuated joints",
                    r.t,
                    r.tau.len(),
                    self.joints
                ),
            ));
        }
        let mut k = 0;
        let mut mismatch = false;
        let (columns, stances) = (&mut self.columns, &self.stances);
        cells(r, |c| {
            match (columns.get_mut(k), c) {
                (Some(Column::Double(v)), Cell::F(x)) => v.push(x),
                (Some(Column::Bool(v)), Cell::B(x)) => v.push(x),
                (Some(Column::Text(v)), Cell::S(x)) => v.push(
                    stances
                        .iter()
                        .find(|(n, _)| *n == x)
                        .map_or_else(|| ByteArray::from(x), |(_, b)| b.clone()),
                ),
                _ => mismatch = true,
            }
            k += 1;
        });
        if mismatch || k != self.columns.len() {
            // Cannot happen: the torques match the joints, and the schema was made of the same columns.
            return Err(output_error(
                &self.path,
                "a row does not fit the columns of the log's schema",
            ));
        }
        self.buffered += 1;
        if self.buffered == ROW_GROUP_ROWS {
            self.flush_group()?;
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), RunError> {
        self.flush_group()?;
        if let Some(w) = self.writer.take() {
            // Writes the footer and hands back the file, flushed here so that an error is reported.
            let mut out = w.into_inner().map_err(|e| output_error(&self.path, e))?;
            std::io::Write::flush(&mut out).map_err(|e| output_error(&self.path, e))?;
        }
        Ok(())
    }

    fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;

    use crate::record::units::column_units;
    use crate::{LogFormat, LogSettings};

    /// A 1.5 s run of `stepping_in_place` logged as CSV and Parquet at once: the Parquet file has the CSV's
    /// columns (names, order), the units in its metadata, as many rows, and every value equals the CSV's
    /// (to the CSV's rounding: half a unit of its last printed decimal; flags 0/1 ↔ false/true; the stance
    /// by name). Run at 500 Hz so that the row-rate decimation is the same in both files.
    #[test]
    fn the_parquet_log_holds_the_csv_logs_columns_units_and_values() {
        let dir = std::env::temp_dir().join(format!("runner-parquet-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        let text = std::fs::read_to_string(
            crate::workspace_root().join("scenarios/stepping_in_place.toml"),
        )
        .expect("scenario")
        .replace("duration_s = 20.0", "duration_s = 1.5");
        let path = dir.join("short.toml");
        std::fs::write(&path, text).expect("written");
        let s = crate::Scenario::load(&path).expect("loads");
        let log = LogSettings {
            rate_hz: 500.0,
            format: LogFormat::Both,
        };
        let out = dir.join("out");
        let r = crate::run_scenario_logged(&path, &s, &out, &log, &mut |_| {}).expect("runs");
        assert_eq!(r.files.logs.len(), 2, "{:?}", r.files.logs);
        let csv = std::fs::read_to_string(out.join("log.csv")).expect("csv");
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().expect("header").split(',').collect();
        let csv_rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert_eq!(csv_rows.len(), 750, "1.5 s at 500 Hz");

        let file = std::fs::File::open(out.join("log.parquet")).expect("parquet written");
        let reader = SerializedFileReader::new(file).expect("a Parquet file");
        let meta = reader.metadata().file_metadata();
        let names: Vec<&str> = meta
            .schema_descr()
            .columns()
            .iter()
            .map(|c| c.name())
            .collect();
        assert_eq!(names, header, "the CSV's columns, in order");
        let units = meta
            .key_value_metadata()
            .and_then(|kv| kv.iter().find(|k| k.key == "units"))
            .and_then(|k| k.value.clone())
            .expect("units in the metadata");
        let units: serde_json::Value = serde_json::from_str(&units).expect("units are JSON");
        let joints = crate::record::PAPER_JOINTS;
        for (c, u) in column_units(&joints) {
            assert_eq!(units[&c], *u, "unit of {c}");
        }
        assert_eq!(meta.num_rows(), 750);

        let mut n = 0;
        for (k, row) in reader.get_row_iter(None).expect("rows").enumerate() {
            let row = row.expect("a row");
            let want = &csv_rows[k];
            for (j, (name, field)) in row.get_column_iter().enumerate() {
                let text = want[j];
                match field {
                    Field::Double(v) => {
                        let printed: f64 = text.parse().expect("a number in the CSV");
                        let decimals = text.split('.').nth(1).map_or(0, str::len) as i32;
                        let tol = 0.5 * 10f64.powi(-decimals) + 1e-12 * v.abs();
                        assert!(
                            (v - printed).abs() <= tol,
                            "row {k} {name}: parquet {v}, csv {text}"
                        );
                    }
                    Field::Bool(b) => {
                        assert_eq!(text, if *b { "1" } else { "0" }, "row {k} {name}")
                    }
                    Field::Str(s) => assert_eq!(text, s, "row {k} {name}"),
                    other => panic!("row {k} {name}: unexpected field {other:?}"),
                }
            }
            n += 1;
        }
        assert_eq!(n, 750);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

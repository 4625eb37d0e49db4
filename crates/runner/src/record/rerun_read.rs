//! Reads a `run.rrd` back with rerun's own decoder (`re_log_encoding`): the entity paths it holds, the range of
//! its timeline [`super::rerun::TIMELINE`] and every logged pose, to check what a recording contains.

use std::collections::{BTreeMap, BTreeSet};
use std::io::BufReader;
use std::path::Path;

use rerun::log::{Chunk, LogMsg};

use super::rerun::TIMELINE;

/// One logged pose of an entity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSample {
    /// Time on [`TIMELINE`] `[s]`.
    pub t: f64,
    /// Translation, parent frame `[m]`.
    pub translation: [f32; 3],
    /// Rotation as a unit quaternion (x, y, z, w); `None` when the sample has none.
    pub quaternion_xyzw: Option<[f32; 4]>,
}

/// What a recording holds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RrdContents {
    /// Every entity path with data, static or on a timeline, without the leading `/`.
    pub entities: BTreeSet<String>,
    /// The earliest and latest time on [`TIMELINE`] `[s]`, `None` when nothing is on it.
    pub time_range_s: Option<(f64, f64)>,
    /// The poses (Transform3D translations) of each entity on [`TIMELINE`], in time order.
    pub poses: BTreeMap<String, Vec<PoseSample>>,
    /// The rows on [`TIMELINE`] of each entity (each `log` call is one row).
    pub rows: BTreeMap<String, usize>,
}

/// Nanoseconds of a duration timeline to seconds.
fn seconds(ns: i64) -> f64 {
    ns as f64 * 1e-9
}

impl RrdContents {
    /// Decodes the file at `path`.
    ///
    /// # Errors
    /// A message naming the file when it cannot be opened or is not a valid recording.
    pub fn read(path: &Path) -> Result<Self, String> {
        let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let file = std::fs::File::open(path).map_err(|e| err(&e))?;
        let messages =
            re_log_encoding::DecoderApp::decode_eager(BufReader::new(file)).map_err(|e| err(&e))?;
        let mut out = Self::default();
        for msg in messages {
            if let LogMsg::ArrowMsg(_, arrow) = msg.map_err(|e| err(&e))? {
                let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| err(&e))?;
                out.add(&chunk);
            }
        }
        for samples in out.poses.values_mut() {
            samples.sort_by(|a, b| a.t.total_cmp(&b.t));
        }
        Ok(out)
    }

    fn add(&mut self, chunk: &Chunk) {
        let entity = chunk.entity_path().to_string();
        let entity = entity.trim_start_matches('/').to_string();
        self.entities.insert(entity.clone());
        let timeline = rerun::TimelineName::from_static_str(TIMELINE);
        let Some(times) = chunk.timelines().get(&timeline) else {
            return;
        };
        for &ns in times.times_raw() {
            let t = seconds(ns);
            let (lo, hi) = self.time_range_s.get_or_insert((t, t));
            *lo = lo.min(t);
            *hi = hi.max(t);
        }
        *self.rows.entry(entity.clone()).or_default() += chunk.num_rows();
        let translation = rerun::Transform3D::descriptor_translation().component;
        let quaternion = rerun::Transform3D::descriptor_quaternion().component;
        let indices = chunk.iter_component_indices(timeline, translation);
        let translations = chunk.iter_component::<rerun::components::Translation3D>(translation);
        let quat_indices: BTreeMap<i64, [f32; 4]> = chunk
            .iter_component_indices(timeline, quaternion)
            .zip(chunk.iter_component::<rerun::components::RotationQuat>(quaternion))
            .filter_map(|((t, _), q)| q.first().map(|q| (t.as_i64(), q.0.0)))
            .collect();
        let poses = self.poses.entry(entity).or_default();
        for ((t, _), tr) in indices.zip(translations) {
            if let Some(tr) = tr.first() {
                poses.push(PoseSample {
                    t: seconds(t.as_i64()),
                    translation: tr.0.0,
                    quaternion_xyzw: quat_indices.get(&t.as_i64()).copied(),
                });
            }
        }
    }
}

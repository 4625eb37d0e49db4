//! The shards of a push sweep (`push-sweep --shard I/N`) back into one [`PushSweepReport`].

use super::error::SweepError;
use super::push::PushSweepReport;

impl PushSweepReport {
    /// Merges the reports of the shards of one sweep: they must share everything but their cells (scenario,
    /// controller, settings, pilot, capture bound), and their cells must be disjoint and cover the sweep. The
    /// result equals one unsharded run but for `wall_time_s` (the sum of the shards').
    ///
    /// # Errors
    /// [`SweepError::Merge`] naming what differs, the repeated cell or the number of missing cells.
    pub fn merge(parts: Vec<PushSweepReport>) -> Result<PushSweepReport, SweepError> {
        let mut parts = parts.into_iter();
        let Some(mut whole) = parts.next() else {
            return Err(SweepError::Merge("no shards given".into()));
        };
        let header = |r: &PushSweepReport| {
            let mut h = r.clone();
            h.results.clear();
            h.trials = 0;
            h.wall_time_s = 0.0;
            h.shard = None;
            h
        };
        let first = header(&whole);
        for p in parts {
            if header(&p) != first {
                return Err(SweepError::Merge(format!(
                    "shard {} is of another sweep (scenario, controller, settings or pilot differ)",
                    p.shard
                        .map(|s| s.to_string())
                        .unwrap_or_else(|| "0/1".into())
                )));
            }
            whole.trials += p.trials;
            whole.wall_time_s += p.wall_time_s;
            whole.results.extend(p.results);
        }
        // Directions ascend from 0°, phases from the first: this order is the unsharded run's.
        whole.results.sort_by(|a, b| {
            a.direction_deg
                .total_cmp(&b.direction_deg)
                .then(a.phase.total_cmp(&b.phase))
        });
        if let Some(w) = whole
            .results
            .windows(2)
            .find(|w| w[0].direction_deg == w[1].direction_deg && w[0].phase == w[1].phase)
        {
            return Err(SweepError::Merge(format!(
                "cell {}° phase {} is in two shards",
                w[0].direction_deg, w[0].phase
            )));
        }
        if whole.results.len() != whole.cells {
            return Err(SweepError::Merge(format!(
                "{} of {} cells are missing: is a shard left out?",
                whole.cells - whole.results.len().min(whole.cells),
                whole.cells
            )));
        }
        whole.shard = None;
        Ok(whole)
    }
}

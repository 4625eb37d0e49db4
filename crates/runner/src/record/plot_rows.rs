//! [`PlotRows`]: the decimated copy of the log that the plots and the map crop draw, bounded whatever the
//! length of the run.

use super::TickRow;

/// The most rows [`PlotRows`] holds. The plots draw at most ~4000 points per curve (`plots::thinned`) on
/// 900 px wide charts; 8192 rows keep every tick of runs up to 8.19 s at 1 kHz (their plots are drawn from
/// the very rows of the log) and at least 4096 evenly spaced rows of any longer run, in ≈ 4.7 MB (a row is
/// ≈ 570 bytes, see [`PlotRows::bytes`]).
pub const PLOT_ROWS_CAPACITY: usize = 8192;

/// Every `stride`-th row of the run (the first included), the stride doubling each time the copy fills up
/// (then every other row kept so far is dropped): between half and all of [`PLOT_ROWS_CAPACITY`] rows,
/// evenly spaced in time, in memory allocated once at the start.
#[derive(Debug, Clone)]
pub struct PlotRows {
    rows: Vec<TickRow>,
    stride: usize,
    seen: usize,
    capacity: usize,
}

impl PlotRows {
    /// An empty copy for a run of about `expected_rows` rows (the allocation: the smaller of that and
    /// `capacity`, which is at least 2).
    pub fn new(expected_rows: usize, capacity: usize) -> Self {
        let capacity = capacity.max(2);
        Self {
            rows: Vec::with_capacity(expected_rows.clamp(1, capacity)),
            stride: 1,
            seen: 0,
            capacity,
        }
    }

    /// Offers the next row of the run.
    pub fn push(&mut self, r: &TickRow) {
        let k = self.seen;
        self.seen += 1;
        if !k.is_multiple_of(self.stride) {
            return;
        }
        if self.rows.len() == self.capacity {
            // Keep rows 0, 2, 4, … of the copy: the rows at multiples of the doubled stride.
            let mut i = 0usize;
            self.rows.retain(|_| {
                i += 1;
                (i - 1).is_multiple_of(2)
            });
            self.stride *= 2;
            if !k.is_multiple_of(self.stride) {
                return;
            }
        }
        self.rows.push(*r);
    }

    /// The rows kept, time order.
    pub fn rows(&self) -> &[TickRow] {
        &self.rows
    }

    /// Every how many rows of the run one is kept.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// The memory the copy holds (bytes).
    pub fn bytes(&self) -> usize {
        self.rows.capacity() * std::mem::size_of::<TickRow>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(k: usize) -> TickRow {
        TickRow {
            t: k as f64 * 1e-3,
            ..TickRow::default()
        }
    }

    /// A short run is kept whole; a long one stays within the capacity, evenly spaced, from its first row.
    #[test]
    fn keeps_short_runs_whole_and_long_runs_evenly_spaced_within_capacity() {
        let mut short = PlotRows::new(100, 16);
        (0..16).for_each(|k| short.push(&row(k)));
        assert_eq!(short.rows().len(), 16);
        assert_eq!(short.stride(), 1);
        for n in [17, 100, 1000, 4097] {
            let mut p = PlotRows::new(n, 16);
            let cap_before = p.rows.capacity();
            (0..n).for_each(|k| p.push(&row(k)));
            let kept = p.rows();
            assert!(kept.len() <= 16 && kept.len() >= 8, "{n}: {}", kept.len());
            assert_eq!(p.rows.capacity(), cap_before, "{n}: no reallocation");
            let s = p.stride();
            for (i, r) in kept.iter().enumerate() {
                let want = (i * s) as f64 * 1e-3;
                assert!(
                    (r.t - want).abs() < 1e-12,
                    "{n}: row {i} at {} not {want}",
                    r.t
                );
            }
            // The last kept row is within one stride of the end.
            let last = kept.last().map_or(0.0, |r| r.t);
            assert!((n - 1) as f64 * 1e-3 - last < s as f64 * 1e-3, "{n}");
        }
    }
}

//! `--shard I/N`: one of N disjoint parts of a batch of independent runs (Monte-Carlo trials, sweep cells).
//!
//! Shard `I` of `N` takes the items whose index `k` has `k mod N = I` (round-robin, so every shard gets a
//! similar mix of cheap and expensive items). The N shards together take every item exactly once.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Shard `index` of `count` (`0 ≤ index < count`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, in [0, count).
    pub index: usize,
    /// Number of shards, ≥ 1.
    pub count: usize,
}

impl Shard {
    /// The whole batch (shard 0 of 1).
    pub const ALL: Self = Self { index: 0, count: 1 };

    /// Whether item `k` belongs to this shard (`k mod count = index`).
    pub fn contains(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// The indices in `0..n` that belong to this shard.
    pub fn indices(&self, n: usize) -> Vec<usize> {
        (0..n).filter(|&k| self.contains(k)).collect()
    }

    /// Whether this is the whole batch.
    pub fn is_all(&self) -> bool {
        self.count == 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// Parses `I/N` with `N ≥ 1` and `0 ≤ I < N`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || format!("shard `{s}` is not I/N with 0 <= I < N (e.g. 0/4)");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl Serialize for Shard {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Shard {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_items() {
        let n = 23;
        let mut seen = vec![0; n];
        for index in 0..4 {
            for k in (Shard { index, count: 4 }).indices(n) {
                seen[k] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1), "{seen:?}");
        assert_eq!(Shard::ALL.indices(3), [0, 1, 2]);
    }

    #[test]
    fn parsing_accepts_i_of_n_and_rejects_the_rest() {
        assert_eq!("2/5".parse(), Ok(Shard { index: 2, count: 5 }));
        for bad in ["5/5", "0/0", "1", "a/3", "-1/3", "1/2/3"] {
            let e = bad.parse::<Shard>().expect_err(bad);
            assert!(e.contains(bad), "{e}");
        }
        let s = Shard { index: 1, count: 3 };
        let json = serde_json::to_string(&s).expect("serialises");
        assert_eq!(json, "\"1/3\"");
        assert_eq!(serde_json::from_str::<Shard>(&json).expect("parses"), s);
    }
}

//! Which foot, and which feet carry the robot.

use serde::{Deserialize, Serialize};

/// Which foot (or leg). Per-foot arrays of the workspace are indexed by [`Side::index`]: left 0, right 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// Left foot (+y of the walking direction).
    Left,
    /// Right foot (−y of the walking direction).
    Right,
}

impl Side {
    /// Both sides, in index order.
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];

    /// The other foot.
    pub fn other(self) -> Self {
        match self {
            Self::Left => Self::Right,
            Self::Right => Self::Left,
        }
    }

    /// +1 for left, −1 for right: the sign of the foot's lateral offset in the heading frame.
    pub fn sign(self) -> f64 {
        match self {
            Self::Left => 1.0,
            Self::Right => -1.0,
        }
    }

    /// Index into per-foot arrays: left 0, right 1.
    pub fn index(self) -> usize {
        match self {
            Self::Left => 0,
            Self::Right => 1,
        }
    }

    /// Lower-case name, as in logs and files (`left`, `right`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Left => "left",
            Self::Right => "right",
        }
    }
}

/// Which feet carry the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Support {
    /// Both feet (standing, or a double-support phase).
    #[default]
    Double,
    /// Single support on the left foot; the right foot swings.
    Left,
    /// Single support on the right foot; the left foot swings.
    Right,
}

impl Support {
    /// Single support on `stance`.
    pub fn single(stance: Side) -> Self {
        match stance {
            Side::Left => Self::Left,
            Side::Right => Self::Right,
        }
    }

    /// The stance foot of single support (`None` in double support).
    pub fn stance(self) -> Option<Side> {
        match self {
            Self::Double => None,
            Self::Left => Some(Side::Left),
            Self::Right => Some(Side::Right),
        }
    }

    /// The swinging foot of single support (`None` in double support).
    pub fn swing(self) -> Option<Side> {
        self.stance().map(Side::other)
    }

    /// Whether `side` is on the ground in this support phase.
    pub fn carries(self, side: Side) -> bool {
        self.stance().is_none_or(|s| s == side)
    }

    /// Lower-case name, as in logs (`double`, `left`, `right`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Double => "double",
            Self::Left => "left",
            Self::Right => "right",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_index_per_foot_arrays_and_mirror() {
        for s in Side::BOTH {
            assert_eq!(Side::BOTH[s.index()], s);
            assert_eq!(s.other().other(), s);
            assert_eq!(s.sign(), -s.other().sign());
        }
        assert_eq!(Side::Left.sign(), 1.0, "left is +y");
    }

    #[test]
    fn support_names_its_stance_and_swing() {
        assert_eq!(Support::Double.stance(), None);
        assert_eq!(Support::single(Side::Left).swing(), Some(Side::Right));
        assert_eq!(Support::single(Side::Right).stance(), Some(Side::Right));
        assert!(Support::Double.carries(Side::Left) && Support::Double.carries(Side::Right));
        assert!(!Support::Left.carries(Side::Right));
        assert_eq!(Support::Right.name(), "right");
    }
}

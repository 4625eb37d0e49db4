//! Contact events of the feet, as a plant reports them after a step.

use crate::Side;

/// Which feet made or lost contact during one plant step; per-foot arrays indexed by [`Side::index`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ContactEvents {
    /// Feet that made contact (touchdown) during the step.
    pub touchdown: [bool; 2],
    /// Feet that lost contact (lift-off) during the step.
    pub liftoff: [bool; 2],
}

impl ContactEvents {
    /// No event.
    pub const NONE: Self = Self {
        touchdown: [false; 2],
        liftoff: [false; 2],
    };

    /// Whether `side` touched down.
    pub fn touched_down(&self, side: Side) -> bool {
        self.touchdown[side.index()]
    }

    /// Whether `side` lifted off.
    pub fn lifted_off(&self, side: Side) -> bool {
        self.liftoff[side.index()]
    }

    /// The contact state after these events, from the state `before` (per foot, [`Side::index`]).
    pub fn apply(&self, before: [bool; 2]) -> [bool; 2] {
        let mut after = before;
        for s in Side::BOTH {
            let i = s.index();
            if self.touchdown[i] {
                after[i] = true;
            }
            if self.liftoff[i] {
                after[i] = false;
            }
        }
        after
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_move_the_contact_state() {
        let e = ContactEvents {
            touchdown: [false, true],
            liftoff: [true, false],
        };
        assert_eq!(e.apply([true, false]), [false, true]);
        assert_eq!(ContactEvents::NONE.apply([true, false]), [true, false]);
        assert!(e.touched_down(Side::Right) && e.lifted_off(Side::Left));
    }
}

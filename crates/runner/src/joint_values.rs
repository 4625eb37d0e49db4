//! [`JointValues`]: one number per actuated joint (torques `[N·m]`, limits), for any robot up to
//! [`MAX_ACTUATED`] actuated joints, without allocation: a fixed-capacity array and its length, `Copy`, so
//! that a tick's record and the actuator's delay line stay allocation-free whatever the robot.

/// The most actuated joints a run can have (a 12-joint legged humanoid fits; the paper's robot has 6, its
/// hip-yaw variant 8).
pub const MAX_ACTUATED: usize = 16;

/// One value per actuated joint, plant order; the first [`JointValues::len`] of a fixed array are used.
#[derive(Debug, Clone, Copy)]
pub struct JointValues {
    values: [f64; MAX_ACTUATED],
    len: usize,
}

impl Default for JointValues {
    /// Six zeros: the paper's robot (what a record row holds before the actuator fills it).
    fn default() -> Self {
        Self::filled(6, 0.0)
    }
}

impl JointValues {
    /// `len` copies of `value`; `len` is capped at [`MAX_ACTUATED`].
    pub fn filled(len: usize, value: f64) -> Self {
        Self {
            values: [value; MAX_ACTUATED],
            len: len.min(MAX_ACTUATED),
        }
    }

    /// The values of a slice, or `None` when it is longer than [`MAX_ACTUATED`].
    pub fn from_slice(values: &[f64]) -> Option<Self> {
        if values.len() > MAX_ACTUATED {
            return None;
        }
        let mut out = Self::filled(values.len(), 0.0);
        out.values[..values.len()].copy_from_slice(values);
        Some(out)
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.len
    }

    /// No joints.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The values, plant order.
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }

    /// The values, plant order, to change in place.
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.values[..self.len]
    }

    /// Iterates the values, plant order.
    pub fn iter(&self) -> std::slice::Iter<'_, f64> {
        self.as_slice().iter()
    }
}

impl std::ops::Index<usize> for JointValues {
    type Output = f64;
    fn index(&self, i: usize) -> &f64 {
        &self.as_slice()[i]
    }
}

impl PartialEq for JointValues {
    fn eq(&self, other: &Self) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl PartialEq<[f64]> for JointValues {
    fn eq(&self, other: &[f64]) -> bool {
        self.as_slice() == other
    }
}

impl<const N: usize> PartialEq<[f64; N]> for JointValues {
    fn eq(&self, other: &[f64; N]) -> bool {
        self.as_slice() == other.as_slice()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slice_round_trips_and_an_overlong_one_is_refused() {
        let v = JointValues::from_slice(&[1.0, 2.0, 3.0]).expect("fits");
        assert_eq!((v.len(), v.as_slice()), (3, [1.0, 2.0, 3.0].as_slice()));
        assert_eq!(v[2], 3.0);
        assert!(JointValues::from_slice(&[0.0; MAX_ACTUATED]).is_some());
        assert!(JointValues::from_slice(&[0.0; MAX_ACTUATED + 1]).is_none());
        assert_eq!(
            JointValues::filled(MAX_ACTUATED + 5, 1.0).len(),
            MAX_ACTUATED
        );
    }

    /// Unused slots never take part in a comparison: two values of the same joints compare by those only.
    #[test]
    fn equality_looks_at_the_used_joints_only() {
        let mut a = JointValues::filled(8, 0.0);
        a.as_mut_slice()[7] = 4.0;
        assert_eq!(a, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 4.0]);
        assert_ne!(a, JointValues::filled(8, 0.0));
        assert_eq!(JointValues::default(), [0.0; 6]);
    }
}

//! A torque command, checked and clamped the same way by every plant.

use crate::{IndexMask, RobotSpec, SimError};

/// Checks one torque per actuated joint (`actuated`: joint indices, in command order) and clamps each to its
/// joint's effort limit, handing `(k, joint, clamped torque)` to `set`; returns the clamped commands.
///
/// # Errors
/// [`SimError::TorqueLength`] for a wrong count, [`SimError::NonFiniteTorque`] naming the joint (nothing is
/// handed to `set` then).
pub(crate) fn clamp_to_effort(
    spec: &RobotSpec,
    actuated: &[usize],
    tau: &[f64],
    mut set: impl FnMut(usize, usize, f64),
) -> Result<IndexMask, SimError> {
    if tau.len() != actuated.len() {
        return Err(SimError::TorqueLength {
            expected: actuated.len(),
            got: tau.len(),
        });
    }
    for (k, &t) in tau.iter().enumerate() {
        if !t.is_finite() {
            return Err(SimError::NonFiniteTorque {
                joint: spec.joints[actuated[k]].name.clone(),
                value: t,
            });
        }
    }
    let mut clamped = IndexMask::default();
    for (k, &t) in tau.iter().enumerate() {
        let j = actuated[k];
        let e = spec.joints[j].effort;
        let c = t.clamp(-e, e);
        if c != t {
            clamped.insert(k);
        }
        set(k, j, c);
    }
    Ok(clamped)
}

//! Actuate: the torques that reach the plant. Today the identity with the last good command held on a
//! controller fault (a later issue adds latency, a torque bandwidth and limits here).

use biped_sim::{IndexMask, Plant};

/// The actuators of the six actuated joints.
#[derive(Debug, Clone, Default)]
pub struct Actuator {
    tau: [f64; 6],
}

impl Actuator {
    /// Takes the controller's torques of this tick (actuated joints, plant order) [N·m]; `None` keeps the
    /// last good command (a tick whose WBOS solve failed).
    pub fn command(&mut self, tau: Option<&[f64]>) {
        if let Some(tau) = tau {
            for (slot, t) in self.tau.iter_mut().zip(tau) {
                *slot = *t;
            }
        }
    }

    /// The torques sent to the plant [N·m].
    pub fn torques(&self) -> &[f64; 6] {
        &self.tau
    }

    /// Sends the torques to the plant (held over its next step). Returns the joints the plant clamped.
    ///
    /// # Errors
    /// The plant's error (a fault, or a torque vector it rejects).
    pub fn apply<P: Plant>(&self, plant: &mut P) -> Result<IndexMask, P::Error> {
        plant.set_torques(&self.tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torques_pass_through_and_a_fault_keeps_the_last_good_command() {
        let mut a = Actuator::default();
        a.command(Some(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 99.0]));
        assert_eq!(
            a.torques(),
            &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            "the passive joints' entry is dropped"
        );
        a.command(None);
        assert_eq!(a.torques(), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    }
}

//! The scenario's pushes, each started on the plant once, at the first tick at or after its time.

use biped_sim::{Plant, Push};
use nalgebra::Vector3;

/// The pushes of a run and which have started.
#[derive(Debug, Clone)]
pub struct PushSchedule {
    pushes: Vec<(f64, Push)>,
    done: Vec<bool>,
}

impl PushSchedule {
    /// The schedule of the scenario's `[[push]]` entries.
    pub fn new(pushes: &[crate::scenario::Push]) -> Self {
        Self {
            pushes: pushes
                .iter()
                .map(|p| {
                    (
                        p.t_s,
                        Push {
                            link: p.link.clone(),
                            p_link_point: Vector3::from(p.point_m),
                            f_world: Vector3::from(p.force_n),
                            duration: p.duration_s,
                        },
                    )
                })
                .collect(),
            done: vec![false; pushes.len()],
        }
    }

    /// Starts on `plant` every push due at time `t` [s] (within 1 ns) that has not started yet.
    ///
    /// # Errors
    /// The plant's error for a push it rejects (unknown link, bad numbers); later pushes are still started.
    pub fn start_due<P: Plant>(&mut self, t: f64, plant: &mut P) -> Result<(), P::Error> {
        let mut result = Ok(());
        for ((t_push, push), done) in self.pushes.iter().zip(&mut self.done) {
            if !*done && t + 1e-9 >= *t_push {
                *done = true;
                if let Err(e) = plant.push(push) {
                    result = Err(e);
                }
            }
        }
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A push starts once, at the first tick at or after its time: its impulse reaches the robot once.
    #[test]
    fn a_push_starts_once_at_its_time() {
        let mut plant = biped_sim::RapierBiped::from_urdf_path(
            &crate::workspace_root().join("robots/biped.urdf"),
            biped_sim::SimSettings::default(),
            &biped_sim::World::empty(),
            &biped_sim::InitialState::biped_in_air(2.0),
        )
        .expect("biped builds");
        let push = crate::scenario::Push {
            t_s: 0.003,
            link: "torso".into(),
            point_m: [0.0; 3],
            force_n: [0.0, 1000.0, 0.0],
            duration_s: 0.002,
        };
        let mut sched = PushSchedule::new(&[push]);
        for _ in 0..20 {
            let t = plant.time();
            sched.start_due(t, &mut plant).expect("valid push");
            plant.step().expect("steps");
        }
        // In free fall only the push moves the CoM sideways: momentum 2 N·s over 29.3 kg (the URDF's mass).
        let vy = plant.sensed().v_world_torso.y;
        assert!(
            vy > 0.03 && vy < 0.1,
            "torso lateral velocity {vy} m/s after one 2 N·s push"
        );
        let mut again = PushSchedule::new(&[crate::scenario::Push {
            t_s: 0.0,
            link: "no_such_link".into(),
            point_m: [0.0; 3],
            force_n: [1.0, 0.0, 0.0],
            duration_s: 0.01,
        }]);
        assert!(
            again.start_due(0.0, &mut plant).is_err(),
            "an unknown link is the plant's error"
        );
        assert!(
            again.start_due(0.1, &mut plant).is_ok(),
            "and it is not retried"
        );
    }
}

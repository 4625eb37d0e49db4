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
    /// The schedule of the scenario's `[[push]]` entries; a push that names no link goes to `torso_link`.
    pub fn new(pushes: &[crate::scenario::Push], torso_link: &str) -> Self {
        Self {
            pushes: pushes
                .iter()
                .map(|p| {
                    (
                        p.t_s,
                        Push {
                            link: p.link.clone().unwrap_or_else(|| torso_link.to_owned()),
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

    /// Starts on `plant` every push due at time `t` `[s]` (within 1 ns) that has not started yet.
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

    fn plant() -> biped_sim::RapierBiped {
        biped_sim::RapierBiped::from_urdf_path(
            &crate::workspace_root().join("robots/biped.urdf"),
            biped_sim::SimSettings::default(),
            &biped_sim::World::empty(),
            &biped_sim::InitialState::biped_in_air(2.0),
        )
        .expect("biped builds")
    }

    /// A push starts once, at the first tick at or after its time: asking the schedule every tick gives the
    /// same robot, bit for bit, as starting the push by hand once at that tick; without it the torso does not
    /// move sideways.
    #[test]
    fn a_push_starts_once_at_its_time() {
        let push = crate::scenario::Push {
            t_s: 0.003,
            link: None,
            point_m: [0.0; 3],
            force_n: [0.0, 1000.0, 0.0],
            duration_s: 0.002,
        };
        let (mut scheduled, mut by_hand, mut none) = (plant(), plant(), plant());
        let mut sched = PushSchedule::new(std::slice::from_ref(&push), "torso");
        for tick in 0..20 {
            let t = scheduled.time();
            sched.start_due(t, &mut scheduled).expect("valid push");
            if tick == 3 {
                by_hand
                    .push(&PushSchedule::new(std::slice::from_ref(&push), "torso").pushes[0].1)
                    .expect("push");
            }
            for p in [&mut scheduled, &mut by_hand, &mut none] {
                p.step().expect("steps");
            }
        }
        let vy = |p: &biped_sim::RapierBiped| p.sensed().v_world_torso.y;
        assert_eq!(vy(&scheduled), vy(&by_hand), "one push, at tick 3");
        assert!(
            vy(&scheduled) > 0.05,
            "the push moved the torso: {} m/s",
            vy(&scheduled)
        );
        assert!(
            vy(&none).abs() < 1e-9,
            "no push, no lateral motion: {} m/s",
            vy(&none)
        );
        let mut again = PushSchedule::new(
            &[crate::scenario::Push {
                t_s: 0.0,
                link: Some("no_such_link".into()),
                point_m: [0.0; 3],
                force_n: [1.0, 0.0, 0.0],
                duration_s: 0.01,
            }],
            "torso",
        );
        assert!(
            again.start_due(0.0, &mut none).is_err(),
            "an unknown link is the plant's error"
        );
        assert!(
            again.start_due(0.1, &mut none).is_ok(),
            "and it is not retried"
        );
    }
}

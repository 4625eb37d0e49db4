//! The walking controller wires the state machine, foot placement and swing into the WBOS tick.

use std::path::Path;

use nalgebra::DVector;
use wbos_low::{
    FootContacts, FsmEvent, Phase, RobotModel, ScalarTarget, Side, SolveStatus, Stance,
    WalkingCommand, WalkingController, WalkingSettings, WholeBodyController,
};

fn standing() -> (RobotModel, DVector<f64>) {
    let model = RobotModel::from_urdf_path(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf"),
    )
    .expect("loads");
    let mut q = model.neutral_q();
    q[2] = 0.7615;
    for (i, x) in [0.0, -0.35, 0.7, -0.35, 0.0, -0.35, 0.7, -0.35]
        .iter()
        .enumerate()
    {
        q[7 + i] = *x;
    }
    (model, q)
}

fn command(t: f64) -> WalkingCommand {
    WalkingCommand {
        time: t,
        walking: true,
        com_height: ScalarTarget::hold(0.79),
        torso_roll: ScalarTarget::hold(0.0),
        torso_pitch: ScalarTarget::hold(0.0),
        heading: 0.0,
        step_time: 0.35,
        step_length: 0.0,
        half_width: 0.1,
        landing_z: 0.01,
    }
}

#[test]
fn lifts_off_swings_toward_the_placement_and_lands_on_contact() {
    let (model, q) = standing();
    let v = DVector::zeros(model.nv());
    let mut c =
        WalkingController::new(&model, WalkingSettings::default(), 0.0).expect("controller");
    let both = FootContacts {
        left: true,
        right: true,
    };
    let out = WholeBodyController::compute(&mut c, &q, &v, &both, &command(0.0)).clone();
    assert_eq!(c.last_event(), FsmEvent::LiftOff { side: Side::Left });
    assert_eq!(out.stance, Stance::Right);
    assert_eq!(out.n_tasks, 6);
    assert!(
        matches!(out.status.solve, SolveStatus::Exact),
        "{:?}",
        out.status
    );
    let placement = *c.placement().expect("a placement during swing");
    // Standing still with the CoM between the feet: the left foot goes to the left of the right (stance) foot.
    assert!(placement.target.y > 0.0, "target {}", placement.target);
    // The swing-foot task at lift-off starts where the foot is (error ~0 in x, y).
    assert!(
        out.task_error[3].abs() < 1e-9 && out.task_error[4].abs() < 1e-9,
        "errors {:?}",
        out.task_error
    );
    // Mid-swing the foot is in the air: no event; then contact while descending ends the swing.
    let air = FootContacts {
        left: false,
        right: true,
    };
    let _ = c.step(&q, &v, air, &command(0.2));
    assert!(matches!(
        c.phase(),
        Phase::Swing {
            side: Side::Left,
            ..
        }
    ));
    let mut v_down = v.clone();
    // Descending left foot: move the base down (base frame = world here).
    v_down[2] = -0.1;
    let _ = c.step(&q, &v_down, both, &command(0.3));
    assert!(
        matches!(
            c.last_event(),
            FsmEvent::Touchdown {
                side: Side::Left,
                ..
            }
        ),
        "{:?}",
        c.last_event()
    );
    assert!(matches!(
        c.phase(),
        Phase::Swing {
            side: Side::Right,
            ..
        }
    ));
    assert_eq!(c.steps(), 1);
}

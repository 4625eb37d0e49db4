//! The contact-event walking state machine ([`GaitStateMachine`]): phases change on touchdown events and the
//! standing timer only, and the contact state is built from the plant's events.

use biped_core::{ContactEvents, Side, Support};
use wbos_low::{GaitEvent, GaitPhase, GaitSettings, GaitStateMachine};

const T: f64 = 0.33;

fn settings() -> GaitSettings {
    GaitSettings {
        stand_time: 0.5,
        min_swing_fraction: 0.4,
        ..GaitSettings::default()
    }
}

fn machine(contact: [bool; 2]) -> GaitStateMachine {
    GaitStateMachine::new(settings(), T, Side::Left, contact).expect("valid settings")
}

fn touchdown(side: Side) -> ContactEvents {
    let mut e = ContactEvents::NONE;
    e.touchdown[side.index()] = true;
    e
}

fn liftoff(side: Side) -> ContactEvents {
    let mut e = ContactEvents::NONE;
    e.liftoff[side.index()] = true;
    e
}

#[test]
fn stands_until_the_timer_then_starts_at_mid_stance_on_the_first_stance_foot() {
    let mut g = machine([true, true]);
    assert_eq!(g.support(), Support::Double);
    for i in 0..500 {
        let t = f64::from(i) * 1e-3;
        assert_eq!(
            g.update(t, &ContactEvents::NONE),
            GaitEvent::None,
            "t = {t}"
        );
    }
    assert_eq!(
        g.update(0.5, &ContactEvents::NONE),
        GaitEvent::FirstStep { stance: Side::Left }
    );
    assert_eq!(
        g.phase(),
        GaitPhase::Single {
            stance: Side::Left,
            t0: 0.5,
            duration: 0.5 * T,
            t_offset: 0.5 * T,
            k: 0
        }
    );
    assert_eq!(g.support(), Support::Left);
}

/// A contact that lasts from lift-off (a scuff) does not end the swing before `min_swing_fraction · duration`,
/// and ends it at the first tick after; later steps have the full duration T and alternate the feet.
#[test]
fn touchdown_needs_contact_after_the_minimum_swing_time() {
    let mut g = machine([true, true]);
    g.update(0.5, &ContactEvents::NONE);
    // The right foot never left the ground: its contact is a scuff until 0.4 · T/2 = 66 ms.
    let mut t = 0.5;
    let mut ended = None;
    for i in 1..200 {
        t = 0.5 + f64::from(i) * 1e-3;
        if let GaitEvent::Touchdown {
            side,
            k,
            t_start,
            t_end,
        } = g.update(t, &ContactEvents::NONE)
        {
            ended = Some((side, k, t_start, t_end));
            break;
        }
    }
    let (side, k, t_start, t_end) = ended.expect("the swing ends");
    assert_eq!((side, k, t_start), (Side::Right, 0, 0.5));
    let min = 0.4 * 0.5 * T;
    assert!(
        t_end - 0.5 > min && t_end - 0.5 <= min + 1e-3 + 1e-12,
        "touchdown at {t_end} s, expected the first tick after {min} s of swing"
    );
    assert_eq!(t, t_end);
    assert_eq!(g.support(), Support::Right);
    assert_eq!(g.step_index(), 1);
    let GaitPhase::Single {
        duration, t_offset, ..
    } = g.phase()
    else {
        panic!("single support expected, got {:?}", g.phase());
    };
    assert_eq!((duration, t_offset), (T, 0.0));
}

/// Without contact the swing goes on whatever the clock says (no time-out); the events alone move the contact
/// state, and a touchdown event after the minimum time ends the step on that tick.
#[test]
fn only_contact_events_end_a_swing() {
    let mut g = machine([true, true]);
    g.update(0.5, &ContactEvents::NONE);
    // The right (swing) foot lifts off at once.
    assert_eq!(g.update(0.501, &liftoff(Side::Right)), GaitEvent::None);
    assert_eq!(g.contact(), [true, false]);
    for i in 2..3000 {
        let t = 0.5 + f64::from(i) * 1e-3;
        assert_eq!(
            g.update(t, &ContactEvents::NONE),
            GaitEvent::None,
            "t = {t}"
        );
    }
    // A touchdown of the stance foot itself changes nothing.
    assert_eq!(g.update(3.5, &touchdown(Side::Left)), GaitEvent::None);
    match g.update(3.501, &touchdown(Side::Right)) {
        GaitEvent::Touchdown {
            side: Side::Right,
            k: 0,
            t_end,
            ..
        } => assert_eq!(t_end, 3.501),
        e => panic!("expected the right foot's touchdown, got {e:?}"),
    }
    assert_eq!(g.contact(), [true, true]);
    // Next step: the left foot swings; its lift-off and touchdown end step 1.
    g.update(3.502, &liftoff(Side::Left));
    assert_eq!(g.update(3.6, &ContactEvents::NONE), GaitEvent::None);
    assert!(matches!(
        g.update(3.7, &touchdown(Side::Left)),
        GaitEvent::Touchdown {
            side: Side::Left,
            k: 1,
            ..
        }
    ));
    assert_eq!(g.support(), Support::Left);
}

/// An early contact past the minimum time (stepping onto an obstacle) ends the swing early; a replan renumbers
/// the current step without changing the phase.
#[test]
fn early_touchdown_ends_the_step_and_a_replan_rebases_the_index() {
    let mut g = machine([true, false]);
    g.update(0.5, &ContactEvents::NONE);
    let min_end = 0.5 + 0.4 * 0.5 * T;
    assert!(matches!(
        g.update(min_end + 0.002, &touchdown(Side::Right)),
        GaitEvent::Touchdown {
            side: Side::Right,
            k: 0,
            ..
        }
    ));
    let before = g.phase();
    g.rebase_step_index(0);
    let GaitPhase::Single { k, stance, t0, .. } = g.phase() else {
        panic!("single support expected");
    };
    assert_eq!((k, stance), (0, Side::Right));
    assert!(matches!(before, GaitPhase::Single { k: 1, t0: t, .. } if t == t0));
}

#[test]
fn settings_out_of_range_are_named() {
    let e = GaitStateMachine::new(settings(), 0.0, Side::Left, [true, true])
        .expect_err("zero step time");
    assert!(e.to_string().contains("step_time"), "{e}");
    assert!(
        GaitSettings {
            stand_time: f64::NAN,
            ..settings()
        }
        .validate()
        .is_err()
    );
}

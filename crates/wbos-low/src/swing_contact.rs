//! Which contacts of the swing foot are landings: the screen between the plant's contact events and the
//! walking state machine ([`crate::GaitStateMachine`] ends a swing on any contact of the swing foot).
//!
//! A contact of the swing foot after it has been airborne in this swing is a **landing** when the contact
//! force's component against the swing's direction is at most `tan(`[`StepOverSettings::obstruction_angle`]`)`
//! times its vertical component (sideways friction of a foot landing with some lateral speed does not count:
//! the foot may still be moving when it lands on a low step early in the swing), or when its sole is within
//! [`StepOverSettings::landing_band`] of the landing height and the force is not pushing it back more than
//! [`BAND_STEEPNESS`] times its vertical component. A contact that was an obstruction stays one until its
//! force passes the first test, or until the foot leaves it. Otherwise it is an
//! **obstruction** (the toe against a face, a force pushing the foot back): the screen hides it from the state
//! machine and reports it, so that the swing can step over ([`crate::step_over`]). Contacts before the foot
//! first leaves the ground (lift-off scuffs), contacts of the stance foot, and every contact when the reflex
//! is off or its step-overs are used up pass unchanged, so on flat ground the events are the plant's own.

use biped_core::{ContactEvents, Side};
use nalgebra::{Vector2, Vector3};

use crate::step_over::StepOverSettings;

/// What the screen needs of the swing foot this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingFootContact {
    /// Total contact force on the swing foot, world frame `[N]` (zero without contact).
    pub f_world: Vector3<f64>,
    /// Height of its sole above the landing height (the stance sole's height) `[m]`; negative below it.
    pub height_above_landing: f64,
    /// Horizontal direction of the swing (lift-off → landing), unit, world frame; zero when unknown (then
    /// the whole horizontal force counts against it).
    pub dir: Vector2<f64>,
    /// Whether an obstruction may be reported (the reflex is on and has step-overs left in this swing).
    pub step_over_available: bool,
}

/// The outcome of one tick of the screen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Screened {
    /// The events for the walking state machine.
    pub events: ContactEvents,
    /// The swing foot touched something that is not a landing in this tick (a new contact: a contact that
    /// lasts reports it once).
    pub obstruction: bool,
}

/// The contact screen (one per robot, driven every tick before the walking state machine).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactScreen {
    /// The contact state the plant reports (per foot, [`Side::index`]).
    raw: [bool; 2],
    /// The contact state handed to the state machine.
    shown: [bool; 2],
    /// The swinging foot, if any.
    swing: Option<Side>,
    /// The swing foot has been out of contact since its swing started.
    airborne: bool,
    /// The swing foot's current contact was reported as an obstruction.
    obstructed: bool,
}

impl ContactScreen {
    /// A screen whose plant and state machine both start with the contacts `contact` (per foot).
    pub fn new(contact: [bool; 2]) -> Self {
        Self {
            raw: contact,
            shown: contact,
            swing: None,
            airborne: false,
            obstructed: false,
        }
    }

    /// A swing of `side` starts (the foot is still on the ground).
    pub fn start_swing(&mut self, side: Side) {
        self.swing = Some(side);
        self.airborne = false;
        self.obstructed = false;
    }

    /// The contact state handed to the state machine so far (per foot).
    pub fn shown(&self) -> [bool; 2] {
        self.shown
    }

    /// Screens the plant's `events` of the last step; `foot` describes the swing foot (ignored while no swing
    /// is under way).
    pub fn screen(
        &mut self,
        s: &StepOverSettings,
        events: &ContactEvents,
        foot: &SwingFootContact,
    ) -> Screened {
        let before = self.raw;
        self.raw = events.apply(self.raw);
        let mut want = self.raw;
        let mut obstruction = false;
        if let Some(side) = self.swing {
            let i = side.index();
            if !self.raw[i] {
                self.airborne = true;
                self.obstructed = false;
            } else if self.airborne && !self.shown[i] && !is_landing(s, foot, self.obstructed) {
                want[i] = false;
                obstruction = !before[i];
                self.obstructed = true;
            }
        }
        let mut out = ContactEvents::NONE;
        for side in Side::BOTH {
            let i = side.index();
            out.touchdown[i] = want[i] && !self.shown[i];
            out.liftoff[i] = !want[i] && self.shown[i];
        }
        self.shown = want;
        Screened {
            events: out,
            obstruction,
        }
    }
}

/// Within the landing band, a contact is an obstruction only when the force against the swing exceeds this
/// multiple of its vertical component (beyond the default obstruction angle's tan 63° ≈ 2: the band only
/// matters for a smaller angle).
pub const BAND_STEEPNESS: f64 = 2.0;

/// Whether a contact of the airborne swing foot is a landing (see the module docs); `obstructed`: it was
/// an obstruction so far.
fn is_landing(s: &StepOverSettings, foot: &SwingFootContact, obstructed: bool) -> bool {
    if !foot.step_over_available {
        return true;
    }
    let steepness = if !obstructed && foot.height_above_landing.abs() <= s.landing_band {
        BAND_STEEPNESS
    } else {
        s.obstruction_angle.tan()
    };
    let f = foot.f_world;
    let against = if foot.dir.norm_squared() > 0.0 {
        -(f.x * foot.dir.x + f.y * foot.dir.y)
    } else {
        f.x.hypot(f.y)
    };
    f.z > 0.0 && against <= f.z * steepness
}

#[cfg(test)]
mod tests {
    use super::*;

    const TD_RIGHT: ContactEvents = ContactEvents {
        touchdown: [false, true],
        liftoff: [false, false],
    };
    const LO_RIGHT: ContactEvents = ContactEvents {
        touchdown: [false, false],
        liftoff: [false, true],
    };

    fn foot(f: [f64; 3], height: f64) -> SwingFootContact {
        SwingFootContact {
            f_world: Vector3::from(f),
            height_above_landing: height,
            dir: Vector2::new(1.0, 0.0),
            step_over_available: true,
        }
    }

    /// A screen with the right foot swinging and airborne.
    fn airborne() -> ContactScreen {
        let s = StepOverSettings::default();
        let mut c = ContactScreen::new([true, true]);
        c.start_swing(Side::Right);
        let r = c.screen(&s, &LO_RIGHT, &foot([0.0; 3], 0.0));
        assert_eq!(r.events, LO_RIGHT, "lift-off passes");
        c
    }

    /// A face hit 4 cm above the landing height, the foot pushed back at 3.75× the vertical force (the closed
    /// loop measured 3–10×), is hidden from the state machine and reported once; a later landing on the top
    /// (vertical force, 8 cm up) is shown.
    #[test]
    fn a_face_contact_is_an_obstruction_and_the_landing_on_top_is_shown() {
        let s = StepOverSettings::default();
        let mut c = airborne();
        let face = foot([-300.0, 0.0, 80.0], 0.04);
        let r = c.screen(&s, &TD_RIGHT, &face);
        assert!(r.obstruction && r.events == ContactEvents::NONE, "{r:?}");
        let r = c.screen(&s, &ContactEvents::NONE, &face);
        assert!(!r.obstruction, "reported once: {r:?}");
        assert_eq!(c.shown(), [true, false]);
        // The foot backs off (the plant's lift-off changes nothing the machine saw), then lands on top.
        let r = c.screen(&s, &LO_RIGHT, &foot([0.0; 3], 0.06));
        assert_eq!(r.events, ContactEvents::NONE);
        let r = c.screen(&s, &TD_RIGHT, &foot([5.0, 0.0, 200.0], 0.08));
        assert!(!r.obstruction && r.events == TD_RIGHT, "{r:?}");
    }

    /// A foot pressed on a face that slides onto the top without losing contact is shown once its force
    /// turns vertical, and not before: with a 34° obstruction angle, a toe on the top's corner inside the
    /// landing band pushed back at its vertical force (a landing for a new contact there) is still the
    /// obstruction.
    #[test]
    fn an_obstruction_that_turns_into_support_is_shown_without_a_new_plant_event() {
        let s = StepOverSettings {
            obstruction_angle: 0.6,
            ..StepOverSettings::default()
        };
        let corner_force = foot([-100.0, 0.0, 100.0], -0.01);
        let mut fresh = airborne();
        assert!(
            !fresh.screen(&s, &TD_RIGHT, &corner_force).obstruction,
            "new: a landing"
        );
        let mut c = airborne();
        assert!(
            c.screen(&s, &TD_RIGHT, &foot([-50.0, 0.0, 10.0], -0.012))
                .obstruction
        );
        let corner = c.screen(&s, &ContactEvents::NONE, &corner_force);
        assert!(
            !corner.obstruction && corner.events == ContactEvents::NONE,
            "{corner:?}"
        );
        let r = c.screen(&s, &ContactEvents::NONE, &foot([-5.0, 0.0, 150.0], 0.08));
        assert!(!r.obstruction && r.events == TD_RIGHT, "{r:?}");
    }

    /// At the landing height a contact pushed back at up to BAND_STEEPNESS times its vertical force is a
    /// landing (a toe brushing a face while the sole reaches the ground, friction at μ = 1), a steeper one
    /// (a toe against a face just below a step's top) is not; every contact without a step-over left is a
    /// landing, and so is every contact before the foot was airborne (lift-off scuffs, whatever their force).
    #[test]
    fn landings_at_the_landing_height_scuffs_and_exhausted_reflexes_pass_unchanged() {
        let s = StepOverSettings::default();
        let side_force = [-100.0, 0.0, 20.0];
        let mut c = airborne();
        let r = c.screen(&s, &TD_RIGHT, &foot([-100.0, 0.0, 100.0], 0.01));
        assert_eq!(r.events, TD_RIGHT, "within the landing band, μ = 1");
        let mut c = airborne();
        let r = c.screen(&s, &TD_RIGHT, &foot([-100.0, 0.0, 100.0], 0.03));
        assert_eq!(
            r.events, TD_RIGHT,
            "on a 3 cm step's top, still sliding forward at μ = 1"
        );
        let mut c = airborne();
        let r = c.screen(&s, &TD_RIGHT, &foot([-865.0, 655.0, 90.0], -0.013));
        assert!(r.obstruction, "a face 1.3 cm below the top: {r:?}");

        let mut c = airborne();
        let spent = SwingFootContact {
            step_over_available: false,
            ..foot(side_force, 0.05)
        };
        assert_eq!(c.screen(&s, &TD_RIGHT, &spent).events, TD_RIGHT);

        let mut c = ContactScreen::new([true, true]);
        c.start_swing(Side::Right);
        let r = c.screen(&s, &ContactEvents::NONE, &foot(side_force, 0.05));
        assert!(!r.obstruction && r.events == ContactEvents::NONE, "{r:?}");
        assert_eq!(c.shown(), [true, true], "still on the ground: not screened");
    }

    /// A landing on the top with a large sideways friction (the foot still moving left) and a forward one
    /// are landings: only a force pushing the foot back against its swing is an obstruction.
    #[test]
    fn sideways_and_forward_friction_do_not_obstruct() {
        let s = StepOverSettings::default();
        for f in [[200.0, 890.0, 918.0], [300.0, 0.0, 100.0]] {
            let mut c = airborne();
            let r = c.screen(&s, &TD_RIGHT, &foot(f, 0.086));
            assert!(!r.obstruction && r.events == TD_RIGHT, "{f:?}: {r:?}");
        }
        let mut c = airborne();
        let unknown = SwingFootContact {
            dir: Vector2::zeros(),
            ..foot([0.0, 300.0, 100.0], 0.05)
        };
        assert!(
            c.screen(&s, &TD_RIGHT, &unknown).obstruction,
            "no direction: all of it counts"
        );
    }

    /// The stance foot's events pass whatever the swing foot does, and a force pointing down is never a
    /// support.
    #[test]
    fn stance_events_pass_and_a_downward_force_is_no_landing() {
        let s = StepOverSettings::default();
        let mut c = airborne();
        let lo_left = ContactEvents {
            touchdown: [false, false],
            liftoff: [true, false],
        };
        let r = c.screen(&s, &lo_left, &foot([0.0; 3], 0.0));
        assert_eq!(r.events, lo_left);
        assert!(
            c.screen(&s, &TD_RIGHT, &foot([0.0, 0.0, -30.0], 0.05))
                .obstruction
        );
    }
}

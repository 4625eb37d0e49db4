//! Error types: [`BuildError`] for setup (URDF, settings, world, initial state) and [`SimError`] for
//! the running plant (bad inputs, numerical faults).

use thiserror::Error;

/// A problem found while building the plant. Every variant names what is wrong.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BuildError {
    /// The URDF file could not be read or parsed.
    #[error("cannot read URDF {source_name}: {message}")]
    Urdf {
        /// The path or `"<string>"`.
        source_name: String,
        /// The parser's message.
        message: String,
    },
    /// A link's inertial data is unusable.
    #[error("link '{link}': {problem}")]
    BadLink {
        /// The link's name.
        link: String,
        /// What is wrong (with the offending numbers).
        problem: String,
    },
    /// A joint's data is unusable.
    #[error("joint '{joint}': {problem}")]
    BadJoint {
        /// The joint's name.
        joint: String,
        /// What is wrong (with the offending numbers).
        problem: String,
    },
    /// The joints do not form one tree (cycle, two parents, several roots, unknown link).
    #[error("kinematic tree: {problem}")]
    BadTree {
        /// What is wrong, naming the links or joints involved.
        problem: String,
    },
    /// A settings field is out of its documented range (or not finite).
    #[error("settings: {0}")]
    BadSetting(#[from] biped_core::OutOfRange),
    /// A link named in the settings (e.g. a foot) is not in the URDF.
    #[error("settings: link '{name}' is not in the robot")]
    UnknownLink {
        /// The unknown name.
        name: String,
    },
    /// A foot link has no collision geometry, so it can never touch the ground.
    #[error("foot link '{link}' has no <collision> geometry")]
    FootWithoutCollision {
        /// The foot's name.
        link: String,
    },
    /// An obstacle of the world description is unusable.
    #[error("world: obstacle {index}: {problem}")]
    BadObstacle {
        /// Its index in [`crate::World::obstacles`].
        index: usize,
        /// What is wrong.
        problem: String,
    },
    /// The initial state has the wrong number of joint positions.
    #[error("initial state: {got} joint positions given, the robot has {expected} moving joints")]
    InitialLength {
        /// Number of moving joints.
        expected: usize,
        /// Number given.
        got: usize,
    },
    /// A value of the initial state is not finite or outside the joint range.
    #[error("initial state: {problem}")]
    BadInitial {
        /// What is wrong.
        problem: String,
    },
    /// More joints or feet than the event bit masks hold (64).
    #[error("the robot has {count} {what}; at most 64 are supported")]
    TooMany {
        /// "actuated joints" or "feet".
        what: &'static str,
        /// How many there are.
        count: usize,
    },
    /// MuJoCo refused the generated MJCF, or compiled it into a model that is not the robot.
    #[error("MuJoCo: {message}")]
    Mujoco {
        /// MuJoCo's message, or what does not match.
        message: String,
    },
    /// rapier refused a joint (it would close a loop or give a link a second parent).
    #[error("rapier refused the multibody joint '{joint}'")]
    RapierJoint {
        /// The joint's name.
        joint: String,
    },
}

/// A failure of the running plant: a bad input (the state is unchanged) or a numerical fault (the
/// plant stops; the last good state stays readable through [`crate::Plant::sensed`]).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// The torque vector does not have one entry per actuated joint.
    #[error("torque vector has {got} entries, the robot has {expected} actuated joints")]
    TorqueLength {
        /// Number of actuated joints.
        expected: usize,
        /// Number given.
        got: usize,
    },
    /// A torque is NaN or infinite.
    #[error("torque for joint '{joint}' is not finite ({value})")]
    NonFiniteTorque {
        /// The joint's name.
        joint: String,
        /// The rejected value.
        value: f64,
    },
    /// A push names a link that is not in the robot.
    #[error("push on unknown link '{name}'")]
    UnknownLink {
        /// The unknown name.
        name: String,
    },
    /// A push has a non-finite force, point or duration, or a negative duration.
    #[error("push on link '{link}': {problem}")]
    BadPush {
        /// The link's name.
        link: String,
        /// What is wrong.
        problem: String,
    },
    /// A body's state became non-finite during the step.
    #[error("non-finite state of body '{body}' at t = {time} s")]
    NonFinite {
        /// The link's name.
        body: String,
        /// Simulated time of the failed step's start `[s]`.
        time: f64,
    },
    /// rapier quarantined a body (its state became non-finite and rapier disabled it).
    #[error("rapier quarantined body '{body}' at t = {time} s")]
    Quarantined {
        /// The link's (or obstacle's) name.
        body: String,
        /// Simulated time of the failed step's start `[s]`.
        time: f64,
    },
    /// The physics engine reported a lost state (MuJoCo: a bad acceleration, velocity or
    /// position, or a full constraint buffer).
    #[error("{problem} at t = {time} s")]
    Engine {
        /// The engine's warning.
        problem: String,
        /// Simulated time of the failed step's start `[s]`.
        time: f64,
    },
    /// An earlier step failed; the plant no longer steps.
    #[error("the plant stopped after an earlier fault: {first}")]
    Stopped {
        /// The first fault.
        first: Box<SimError>,
    },
}

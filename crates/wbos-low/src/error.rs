//! Errors of model loading (setup) and of the dynamics calls (bad input).

use thiserror::Error;

/// A URDF that cannot be turned into a [`crate::RobotModel`]. Each variant names the offending link or joint.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// The file could not be read.
    #[error("cannot read URDF file {path}: {message}")]
    Io {
        /// The path given.
        path: String,
        /// The operating-system error.
        message: String,
    },
    /// The XML is malformed or does not follow the URDF schema.
    #[error("URDF parse error: {0}")]
    Parse(String),
    /// The URDF has no link at all.
    #[error("the URDF has no link")]
    NoLinks,
    /// Two links share a name.
    #[error("duplicate link name `{link}`")]
    DuplicateLink {
        /// The repeated name.
        link: String,
    },
    /// Two joints share a name.
    #[error("duplicate joint name `{joint}`")]
    DuplicateJoint {
        /// The repeated name.
        joint: String,
    },
    /// A joint names a parent link that does not exist.
    #[error("joint `{joint}`: parent link `{link}` does not exist")]
    MissingParentLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// A joint names a child link that does not exist.
    #[error("joint `{joint}`: child link `{link}` does not exist")]
    MissingChildLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// More than one link has no parent joint.
    #[error("more than one root link: {roots:?}")]
    MultipleRoots {
        /// The links without a parent.
        roots: Vec<String>,
    },
    /// The joints form a loop (a link with two parents, or a cycle with no root).
    #[error("kinematic loop at link `{link}`")]
    Loop {
        /// A link on the loop.
        link: String,
    },
    /// A mass that is NaN or infinite.
    #[error("link `{link}`: mass {mass} is not finite")]
    NonFiniteMass {
        /// The link.
        link: String,
        /// The mass read `[kg]`.
        mass: f64,
    },
    /// A negative mass on any link, or a zero total mass on a link moved by a joint.
    #[error("link `{link}`: mass {mass} kg must be positive")]
    NonPositiveMass {
        /// The link.
        link: String,
        /// The mass `[kg]`.
        mass: f64,
    },
    /// An inertia tensor that is not symmetric positive definite (or has non-finite entries).
    #[error("link `{link}`: inertia is not positive definite (principal moments {moments:?})")]
    InertiaNotPositiveDefinite {
        /// The link.
        link: String,
        /// Principal moments found [kg·m²].
        moments: [f64; 3],
    },
    /// Principal moments that break the triangle inequality `I₁ + I₂ ≥ I₃`: no physical body has them.
    #[error("link `{link}`: principal moments {moments:?} break the triangle inequality")]
    InertiaTriangleInequality {
        /// The link.
        link: String,
        /// Principal moments [kg·m²].
        moments: [f64; 3],
    },
    /// A joint whose lower limit exceeds its upper limit.
    #[error("joint `{joint}`: lower limit {lower} exceeds upper limit {upper}")]
    LimitOrder {
        /// The joint.
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A joint axis of zero (or non-finite) length.
    #[error("joint `{joint}`: axis {axis:?} has zero length")]
    ZeroAxis {
        /// The joint.
        joint: String,
        /// The axis read.
        axis: [f64; 3],
    },
    /// A joint type the model does not support (floating, planar, spherical).
    #[error("joint `{joint}`: unsupported joint type `{kind}`")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// The type read.
        kind: String,
    },
    /// A non-finite number in an origin, axis or limit.
    #[error("{element}: value is not finite")]
    NonFiniteValue {
        /// Where (e.g. "joint `knee` origin").
        element: String,
    },
}

/// Bad input to a dynamics call (wrong vector length, invalid quaternion, unknown link).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DynamicsError {
    /// A vector or matrix of the wrong size.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// The base quaternion has zero or non-finite norm.
    #[error("base quaternion (x, y, z, w) = {quat:?} has zero or non-finite norm")]
    InvalidQuaternion {
        /// The four components read.
        quat: [f64; 4],
    },
    /// A link index outside the model.
    #[error("link index {index} out of range ({n_links} links)")]
    UnknownLink {
        /// The index.
        index: usize,
        /// Number of links.
        n_links: usize,
    },
}

/// A setting of wbos-low that cannot be used: the one settings error of the crate.
#[derive(Debug, Error, Clone, Copy, PartialEq)]
pub enum SettingsError {
    /// A value outside its documented range (or NaN).
    #[error(transparent)]
    OutOfRange(#[from] biped_core::OutOfRange),
    /// A vector setting with a non-finite entry.
    #[error("setting `{name}` is not finite")]
    NotFinite {
        /// The field.
        name: &'static str,
    },
}

//! How permissive the URDF loader is ([`LoadOptions`]) and what it reports when it accepts a questionable
//! file ([`LoadWarning`], [`LoadedModel`]).
//!
//! Two modes:
//! - **permissive** (the default of [`LoadOptions`], and of `cargo xtask inspect-model`): accepts what
//!   Pinocchio accepts from the same file as long as the mass matrix, bias, gravity and CoM stay defined, and
//!   returns one [`LoadWarning`] per habit it let through, each naming the link;
//! - **strict** (`LoadOptions { strict: true }`, and the older `RobotModel::from_urdf_*` entry points): every
//!   habit below is a [`crate::ModelError`], as before permissive loading existed.
//!
//! Truly broken files (bad XML, missing links, loops, negative or non-finite masses, clearly negative inertias,
//! zero axes, unsupported joint types, non-finite numbers) are errors in both modes.

use std::fmt;

use crate::model::RobotModel;

/// Largest magnitude `[kg·m²]` of a negative principal moment that permissive loading accepts (clamping
/// nothing: the inertia is used as written). 1e-6 kg·m² is the inertia of 1 g at 3 cm: below what CAD exports
/// resolve, and the corpus's worst case (Tiago's antenna, −3.5e-8 kg·m²) is 30× below it, while a sign error on
/// a real link (e.g. ixx = −0.1) stays far above it and is still rejected.
pub const NEGATIVE_MOMENT_TOLERANCE_KGM2: f64 = 1e-6;

/// Relative slack below which a triangle-inequality violation `I₁ + I₂ < I₃` is called rounding (URDF inertias
/// are printed with 3-6 significant digits, so sums are off by up to ~1e-3 relative).
pub const TRIANGLE_ROUNDING_REL: f64 = 1e-3;

/// Options of the URDF loader. `Default` is permissive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LoadOptions {
    /// `true`: every questionable habit is an error (today's behaviour, and that of
    /// `RobotModel::from_urdf_str`); `false` (default): they are warnings in [`LoadedModel::warnings`].
    pub strict: bool,
}

impl LoadOptions {
    /// Strict loading: warnings become errors.
    pub fn strict() -> Self {
        Self { strict: true }
    }

    /// Permissive loading (the default).
    pub fn permissive() -> Self {
        Self { strict: false }
    }
}

/// What permissive loading accepted and strict loading rejects.
#[derive(Debug, Clone, PartialEq)]
pub enum WarningKind {
    /// Principal moments `[kg·m²]` (ascending) with `I₁ + I₂ < I₃`; `rounding` when within
    /// [`TRIANGLE_ROUNDING_REL`] of the bound.
    TriangleInequality {
        /// Principal moments, ascending [kg·m²].
        moments: [f64; 3],
        /// True when the violation is within rounding.
        rounding: bool,
    },
    /// A positive mass with a singular rotational inertia (a point mass, a rod) or a negative principal moment
    /// within [`NEGATIVE_MOMENT_TOLERANCE_KGM2`]; used as written.
    SingularInertia {
        /// Principal moments, ascending [kg·m²].
        moments: [f64; 3],
    },
    /// A massless link on a moving joint (its body carries no mass of its own; the subtree may).
    MasslessMovingLink {
        /// The joint moving it.
        joint: String,
    },
    /// The mass matrix is singular along this joint at the neutral configuration (nothing with inertia about
    /// its axis moves with it): M, b, g and CoM are defined, forward dynamics are not.
    SingularMassMatrix {
        /// The joint.
        joint: String,
        /// Its diagonal entry of M at the neutral configuration [kg·m² or kg].
        diagonal: f64,
    },
    /// A `<mesh>` or `<texture>` element without its `filename` attribute (read as an empty name).
    MissingFilename {
        /// The element (`mesh` or `texture`).
        element: String,
    },
}

/// One habit accepted by permissive loading, naming the link it concerns.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadWarning {
    /// The link (for a missing filename, the link whose `<link>` element holds it; empty if outside links).
    pub link: String,
    /// What was accepted.
    pub kind: WarningKind,
}

impl fmt::Display for LoadWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let l = &self.link;
        match &self.kind {
            WarningKind::TriangleInequality { moments, rounding } => write!(
                f,
                "link `{l}`: principal moments {moments:?} break the triangle inequality{}",
                if *rounding {
                    " by rounding"
                } else {
                    " (not a physical body; used as written)"
                }
            ),
            WarningKind::SingularInertia { moments } => write!(
                f,
                "link `{l}`: rotational inertia is singular or slightly negative (principal moments \
                 {moments:?}); used as written"
            ),
            WarningKind::MasslessMovingLink { joint } => {
                write!(f, "link `{l}`: massless link on moving joint `{joint}`")
            }
            WarningKind::SingularMassMatrix { joint, diagonal } => write!(
                f,
                "link `{l}`: nothing with inertia moves with joint `{joint}` (M diagonal {diagonal:e}); \
                 the mass matrix is singular"
            ),
            WarningKind::MissingFilename { element } => write!(
                f,
                "link `{l}`: <{element}> without filename (read as empty)"
            ),
        }
    }
}

/// A model and the warnings of its permissive loading (empty in strict mode).
#[derive(Debug, Clone)]
pub struct LoadedModel {
    /// The model.
    pub model: RobotModel,
    /// One entry per accepted habit, in file order of the links.
    pub warnings: Vec<LoadWarning>,
}

/// Joints along which the mass matrix at the neutral configuration is singular: `M_ii ≤ 1e-12 · max_j M_jj`.
/// A true zero comes out of CRBA as exact 0 or rounding (~1e-16 relative); the smallest real diagonal in the
/// corpus (a finger joint) is ~1e-8 relative to the base's mass, so 1e-12 separates the two.
pub(crate) fn singular_joints(model: &RobotModel) -> Vec<LoadWarning> {
    let mut data = crate::DynamicsData::new(model);
    let Ok(m) = crate::crba(model, &mut data, &model.neutral_q()) else {
        return Vec::new();
    };
    let scale = m.diagonal().iter().fold(0.0f64, |a, b| a.max(b.abs()));
    (0..model.n_joints())
        .filter(|&i| m[(6 + i, 6 + i)] <= 1e-12 * scale)
        .map(|i| {
            let j = model.joint(i);
            LoadWarning {
                link: j.child_link.clone(),
                kind: WarningKind::SingularMassMatrix {
                    joint: j.name.clone(),
                    diagonal: m[(6 + i, 6 + i)],
                },
            }
        })
        .collect()
}

/// Gives every `<mesh>` and `<texture>` start tag without a `filename` attribute an empty one (urdf-rs requires
/// the attribute; urdfdom, hence Pinocchio, does not). Returns the patched text and one warning per patch.
pub(crate) fn patch_missing_filenames(text: &str) -> (String, Vec<LoadWarning>) {
    let mut out = String::with_capacity(text.len());
    let mut warnings = Vec::new();
    let mut rest = text;
    let mut consumed = 0usize;
    while let Some(start) = rest.find('<') {
        let tail = &rest[start + 1..];
        let element = ["mesh", "texture"].into_iter().find(|e| {
            tail.starts_with(e)
                && tail[e.len()..]
                    .chars()
                    .next()
                    .is_some_and(|c| c.is_whitespace() || c == '/' || c == '>')
        });
        let Some(element) = element else {
            out.push_str(&rest[..start + 1]);
            consumed += start + 1;
            rest = &rest[start + 1..];
            continue;
        };
        let Some(end) = tail.find('>') else {
            break;
        };
        let tag = &tail[..end];
        out.push_str(&rest[..start + 1]);
        if tag.contains("filename") {
            out.push_str(tag);
        } else {
            out.push_str(element);
            out.push_str(" filename=\"\"");
            out.push_str(&tag[element.len()..]);
            warnings.push(LoadWarning {
                link: enclosing_link(&text[..consumed + start]),
                kind: WarningKind::MissingFilename {
                    element: element.to_string(),
                },
            });
        }
        consumed += start + 1 + end;
        rest = &tail[end..];
    }
    out.push_str(rest);
    (out, warnings)
}

/// Name of the last `<link name="…">` opened in `before` (empty when none).
fn enclosing_link(before: &str) -> String {
    let Some(at) = before.rfind("<link") else {
        return String::new();
    };
    let tag = &before[at..];
    let Some(n) = tag.find("name=") else {
        return String::new();
    };
    let value = &tag[n + 5..];
    let Some(quote) = value.chars().next() else {
        return String::new();
    };
    value[1..]
        .split(quote)
        .next()
        .unwrap_or_default()
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patches_only_tags_without_filename() {
        let text = r#"<link name="a"><mesh filename="x.stl"/></link><link name='b'><texture />
            <meshes/><mesh scale="1 1 1"/></link>"#;
        let (patched, w) = patch_missing_filenames(text);
        assert_eq!(
            patched,
            r#"<link name="a"><mesh filename="x.stl"/></link><link name='b'><texture filename="" />
            <meshes/><mesh filename="" scale="1 1 1"/></link>"#
        );
        let names: Vec<_> = w.iter().map(|w| w.link.as_str()).collect();
        assert_eq!(names, ["b", "b"]);
    }
}

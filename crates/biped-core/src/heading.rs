//! The heading frame of a step: the world frame turned by the step's heading ψ about z.

/// The heading frame: x along the walking direction ψ, y to its left, z up (the world's).
///
/// A world vector `(x, y)` has heading-frame components `along = cos ψ x + sin ψ y`,
/// `left = −sin ψ x + cos ψ y`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heading {
    /// Heading ψ `[rad]`, from world x toward world y.
    pub yaw: f64,
    /// cos ψ.
    pub cos: f64,
    /// sin ψ.
    pub sin: f64,
}

impl Heading {
    /// The heading frame of yaw `ψ` `[rad]`.
    pub fn new(yaw: f64) -> Self {
        Self {
            yaw,
            cos: yaw.cos(),
            sin: yaw.sin(),
        }
    }

    /// Component of the world vector `(x, y)` along the heading.
    pub fn along(&self, x: f64, y: f64) -> f64 {
        self.cos * x + self.sin * y
    }

    /// Component of the world vector `(x, y)` to the left of the heading.
    pub fn left(&self, x: f64, y: f64) -> f64 {
        -self.sin * x + self.cos * y
    }

    /// The world vector of heading-frame components `(along, left)`.
    pub fn to_world(&self, along: f64, left: f64) -> [f64; 2] {
        [
            self.cos * along - self.sin * left,
            self.sin * along + self.cos * left,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frame is a rotation: components and back give the vector (rounding), and the axes are those of
    /// the world turned by ψ.
    #[test]
    fn components_and_back_are_a_rotation() {
        let h = Heading::new(0.7);
        let (x, y) = (0.3, -1.2);
        let w = h.to_world(h.along(x, y), h.left(x, y));
        assert!(
            (w[0] - x).abs() < 1e-15 && (w[1] - y).abs() < 1e-15,
            "{w:?}"
        );
        let q = Heading::new(std::f64::consts::FRAC_PI_2);
        assert!(
            (q.along(0.0, 1.0) - 1.0).abs() < 1e-15,
            "facing +y, y is ahead"
        );
        assert!(
            (q.left(1.0, 0.0) + 1.0).abs() < 1e-15,
            "facing +y, +x is to the right"
        );
    }
}

//! The road (SPEC §6): flat, with a friction map μ(x, y) in the world frame.

/// A rectangle of its own friction, axis-aligned in the world frame \[m\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionPatch {
    /// Lower world x bound \[m\].
    pub x_min_m: f64,
    /// Upper world x bound \[m\].
    pub x_max_m: f64,
    /// Lower world y bound \[m\].
    pub y_min_m: f64,
    /// Upper world y bound \[m\].
    pub y_max_m: f64,
    /// Friction coefficient inside \[–\].
    pub mu: f64,
}

/// Friction coefficient as a function of the world position of the contact point.
#[derive(Clone, Debug, PartialEq)]
pub enum Road {
    /// The same μ everywhere.
    Uniform {
        /// Friction coefficient \[–\].
        mu: f64,
    },
    /// Split μ: one value left of a directed line, another right of it (on the line: left).
    SplitMu {
        /// A point of the line, world x \[m\].
        x0_m: f64,
        /// A point of the line, world y \[m\].
        y0_m: f64,
        /// Direction of the line, world yaw angle \[rad\] (0 = along +x).
        heading_rad: f64,
        /// μ left of the line (towards +y for heading 0) \[–\].
        mu_left: f64,
        /// μ right of the line \[–\].
        mu_right: f64,
    },
    /// A base μ with rectangular patches laid along the path; a later patch wins where
    /// patches overlap.
    Patches {
        /// μ outside every patch \[–\].
        base_mu: f64,
        /// The patches.
        patches: Vec<FrictionPatch>,
    },
}

impl Default for Road {
    /// Dry asphalt, μ = 0.8 everywhere.
    fn default() -> Self {
        Road::Uniform { mu: 0.8 }
    }
}

impl Road {
    /// μ at world position (x, y) \[–\].
    #[inline]
    pub fn mu(&self, x_m: f64, y_m: f64) -> f64 {
        match self {
            Road::Uniform { mu } => *mu,
            Road::SplitMu {
                x0_m,
                y0_m,
                heading_rad,
                mu_left,
                mu_right,
            } => {
                let (s, c) = heading_rad.sin_cos();
                // Signed lateral distance from the line (left positive).
                let d = c * (y_m - y0_m) - s * (x_m - x0_m);
                if d >= 0.0 {
                    *mu_left
                } else {
                    *mu_right
                }
            }
            Road::Patches { base_mu, patches } => {
                let mut mu = *base_mu;
                for p in patches {
                    if x_m >= p.x_min_m && x_m <= p.x_max_m && y_m >= p.y_min_m && y_m <= p.y_max_m
                    {
                        mu = p.mu;
                    }
                }
                mu
            }
        }
    }

    /// The lowest μ anywhere on the road \[–\] (sizes a maneuver conservatively).
    pub fn min_mu(&self) -> f64 {
        match self {
            Road::Uniform { mu } => *mu,
            Road::SplitMu {
                mu_left, mu_right, ..
            } => mu_left.min(*mu_right),
            Road::Patches { base_mu, patches } => patches.iter().fold(*base_mu, |m, p| m.min(p.mu)),
        }
    }

    /// Ground height at (x, y): the road is flat \[m\].
    #[inline]
    pub fn height_m(&self, _x_m: f64, _y_m: f64) -> f64 {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_and_patches() {
        let r = Road::SplitMu {
            x0_m: 0.0,
            y0_m: 1.0,
            heading_rad: 0.0,
            mu_left: 0.8,
            mu_right: 0.2,
        };
        assert_eq!(r.mu(5.0, 2.0), 0.8);
        assert_eq!(r.mu(5.0, 0.0), 0.2);
        let p = Road::Patches {
            base_mu: 0.9,
            patches: vec![FrictionPatch {
                x_min_m: 10.0,
                x_max_m: 20.0,
                y_min_m: -5.0,
                y_max_m: 5.0,
                mu: 0.3,
            }],
        };
        assert_eq!(p.mu(15.0, 0.0), 0.3);
        assert_eq!(p.mu(25.0, 0.0), 0.9);
    }
}

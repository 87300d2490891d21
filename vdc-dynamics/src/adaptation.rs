//! Parameter adaptation by Zhu's P-function (theory note §4): each estimate follows `dθ̂/dt = ρ s κ`, where
//! κ switches the update off when it would push the estimate out of `[lower, upper]`.
//!
//! In discrete time the update is `θ̂ ← clamp(θ̂ + Δt ρ s, lower, upper)`, which is the same rule: an
//! estimate on a bound moves only back inside. When every true parameter lies within its bounds (the
//! stability certificate checks it), the key inequality `(θ - θ̂)(s - θ̂̇/ρ) ≤ 0` holds and the accompanying functions stay non-increasing.

use crate::error::DynamicsError;

/// How the initial estimates and the bounds follow from the nominal (true or believed) parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundRule {
    /// `θ̂(0) = initial_fraction · θ`.
    pub initial_fraction: f64,
    /// Lower bound fraction (applied sign-aware: for a negative θ the ends swap).
    pub lower_fraction: f64,
    /// Upper bound fraction.
    pub upper_fraction: f64,
}

/// Estimates start at the nominal values (`initial_fraction` 1) and stay within 0.1 to 10 times them.
impl Default for BoundRule {
    fn default() -> Self {
        Self {
            initial_fraction: 1.0,
            lower_fraction: 0.1,
            upper_fraction: 10.0,
        }
    }
}

impl BoundRule {
    /// Checks that the fractions are finite with `0 ≤ lower ≤ initial ≤ upper`. Bounds that exclude the
    /// nominal value itself (`upper < 1` or `lower > 1`) are accepted — a real user sets bounds from
    /// nominal values and never knows the truth — but break the stability theorem's assumption when the
    /// nominal is the truth: [`BoundRule::excludes_nominal`] tells, and the stability certificate reports
    /// the first true parameter outside its bounds. `lower = 0` lets an estimate reach zero, never change
    /// sign.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        let BoundRule {
            initial_fraction: i,
            lower_fraction: l,
            upper_fraction: u,
        } = *self;
        if !i.is_finite() {
            return Err(DynamicsError::InvalidParameter {
                what: "adaptation initial_fraction".to_string(),
                message: format!("{i} is not finite"),
            });
        }
        let ok = l.is_finite() && u.is_finite() && l >= 0.0 && l <= u;
        if !ok {
            return Err(DynamicsError::InvalidParameter {
                what: "adaptation bounds".to_string(),
                message: format!(
                    "need finite 0 <= lower_fraction <= upper_fraction (got lower {l}, upper {u})"
                ),
            });
        }
        if i < l || i > u {
            return Err(DynamicsError::InvalidParameter {
                what: "adaptation initial_fraction".to_string(),
                message: format!("{i} lies outside [lower_fraction, upper_fraction] = [{l}, {u}]"),
            });
        }
        Ok(())
    }

    /// True when the bounds leave out the nominal value (`upper_fraction < 1` or `lower_fraction > 1`).
    pub fn excludes_nominal(&self) -> bool {
        self.upper_fraction < 1.0 || self.lower_fraction > 1.0
    }

    /// `(initial, lower, upper)` for a parameter with nominal value `nominal`; `margin` is the absolute
    /// half-width used when the nominal is (nearly) zero, where fractions would give an empty interval.
    pub fn apply(&self, nominal: f64, margin: f64) -> (f64, f64, f64) {
        let initial = self.initial_fraction * nominal;
        if nominal.abs() <= margin {
            return (initial, -margin, margin);
        }
        let (a, b) = (self.lower_fraction * nominal, self.upper_fraction * nominal);
        (initial, a.min(b), a.max(b))
    }
}

/// A vector of estimates with per-element bounds and adaptation gains.
#[derive(Debug, Clone, PartialEq)]
pub struct ProjectedEstimates {
    /// Current estimates θ̂.
    pub estimate: Vec<f64>,
    /// Lower bounds.
    pub lower: Vec<f64>,
    /// Upper bounds.
    pub upper: Vec<f64>,
    /// Adaptation gains ρ > 0 (0 freezes an element).
    pub rho: Vec<f64>,
}

impl ProjectedEstimates {
    /// An empty set with room for `capacity` parameters.
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            estimate: Vec::with_capacity(capacity),
            lower: Vec::with_capacity(capacity),
            upper: Vec::with_capacity(capacity),
            rho: Vec::with_capacity(capacity),
        }
    }

    /// Appends one parameter.
    pub fn push(&mut self, estimate: f64, lower: f64, upper: f64, rho: f64) {
        self.estimate.push(estimate.clamp(lower, upper));
        self.lower.push(lower);
        self.upper.push(upper);
        self.rho.push(rho);
    }

    /// Number of parameters.
    pub fn len(&self) -> usize {
        self.estimate.len()
    }

    /// True when there are no parameters.
    pub fn is_empty(&self) -> bool {
        self.estimate.is_empty()
    }

    /// One P-function step of length `dt` driven by `s`. A non-finite step stays non-finite (the
    /// comparisons pass NaN through), for the step's own check to name; the projection is written as
    /// two selections rather than `f64::clamp`, whose check of its bounds on every call keeps the
    /// loop from being vectorized.
    pub fn update(&mut self, s: &[f64], dt: f64) {
        for (((theta, &s), (&lo, &hi)), &rho) in self
            .estimate
            .iter_mut()
            .zip(s)
            .zip(self.lower.iter().zip(&self.upper))
            .zip(&self.rho)
        {
            let moved = *theta + dt * rho * s;
            *theta = if moved < lo {
                lo
            } else if moved > hi {
                hi
            } else {
                moved
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_sign_aware_with_a_margin_near_zero() {
        let rule = BoundRule {
            initial_fraction: 0.5,
            lower_fraction: 0.1,
            upper_fraction: 10.0,
        };
        assert_eq!(rule.apply(2.0, 1e-3), (1.0, 0.2, 20.0));
        assert_eq!(rule.apply(-2.0, 1e-3), (-1.0, -20.0, -0.2));
        assert_eq!(rule.apply(0.0, 1e-3), (0.0, -1e-3, 1e-3));
        assert!(rule.validate().is_ok());
        let bad = BoundRule {
            lower_fraction: 1.5,
            ..rule
        };
        let message = bad.validate().unwrap_err().to_string();
        assert!(message.contains("initial_fraction"), "{message}");
        let inverted = BoundRule {
            lower_fraction: 2.0,
            upper_fraction: 1.5,
            initial_fraction: 1.7,
        };
        let message = inverted.validate().unwrap_err().to_string();
        assert!(message.contains("lower 2, upper 1.5"), "{message}");
        // Bounds that leave out the nominal value are accepted, and said to be.
        let narrow = BoundRule {
            upper_fraction: 0.9,
            ..rule
        };
        assert!(narrow.validate().is_ok() && narrow.excludes_nominal());
        assert!(!rule.excludes_nominal());
        // A bound at the nominal value itself still holds it; a lower bound above it does not.
        let at_nominal = |lower_fraction, upper_fraction| BoundRule {
            lower_fraction,
            upper_fraction,
            initial_fraction: 1.0,
        };
        assert!(!at_nominal(0.5, 1.0).excludes_nominal());
        assert!(!at_nominal(1.0, 2.0).excludes_nominal());
        assert!(!at_nominal(1.0, 1.0).excludes_nominal());
        let above = BoundRule {
            lower_fraction: 1.2,
            upper_fraction: 2.0,
            initial_fraction: 1.5,
        };
        assert!(above.validate().is_ok() && above.excludes_nominal());
    }

    #[test]
    fn projection_keeps_estimates_inside() {
        let mut p = ProjectedEstimates::with_capacity(1);
        p.push(1.0, 0.5, 2.0, 10.0);
        p.update(&[1.0], 1.0);
        assert_eq!(p.estimate[0], 2.0);
        p.update(&[1.0], 1.0);
        assert_eq!(p.estimate[0], 2.0);
        p.update(&[-0.01], 1.0);
        assert!((p.estimate[0] - 1.9).abs() < 1e-12);
        // The lower bound, exactly; a non-finite step stays non-finite (never quietly a bound).
        p.update(&[-1.0], 1.0);
        assert_eq!(p.estimate[0], 0.5);
        p.update(&[0.02], 1.0);
        assert!((p.estimate[0] - 0.7).abs() < 1e-12);
        p.update(&[f64::NAN], 1.0);
        assert!(p.estimate[0].is_nan());
    }

    #[test]
    fn validation_accepts_the_documented_range_and_names_what_is_wrong() {
        let rule = |initial_fraction, lower_fraction, upper_fraction| BoundRule {
            initial_fraction,
            lower_fraction,
            upper_fraction,
        };
        // The ends of the documented range are admissible: 0 ≤ lower ≤ initial ≤ upper, lower ≤ 1 ≤ upper.
        for ok in [
            rule(0.0, 0.0, 1.0),
            rule(1.0, 1.0, 1.0),
            rule(0.1, 0.1, 10.0),
            rule(10.0, 0.5, 10.0),
        ] {
            assert!(ok.validate().is_ok(), "{ok:?}");
        }
        for (bad, names) in [
            (rule(1.0, 1.5, 10.0), ["lower_fraction", "1.5"]),
            (rule(1.0, -0.1, 10.0), ["lower_fraction", "-0.1"]),
            (rule(1.0, 0.1, 0.9), ["upper_fraction", "0.9"]),
            (rule(1.0, f64::NAN, 10.0), ["lower_fraction", "NaN"]),
            (rule(f64::INFINITY, 0.1, 10.0), ["initial_fraction", "inf"]),
            (rule(1.0, 0.1, f64::INFINITY), ["upper_fraction", "inf"]),
            (rule(0.05, 0.1, 10.0), ["initial_fraction", "0.05"]),
            (rule(11.0, 0.1, 10.0), ["initial_fraction", "11"]),
        ] {
            let message = bad.validate().unwrap_err().to_string();
            for name in names {
                assert!(message.contains(name), "{bad:?}: {message}");
            }
        }
    }

    #[test]
    fn the_margin_applies_up_to_and_including_its_own_size() {
        let rule = BoundRule {
            initial_fraction: 2.0,
            lower_fraction: 0.5,
            upper_fraction: 4.0,
        };
        assert_eq!(rule.apply(1e-3, 1e-3), (2e-3, -1e-3, 1e-3));
        assert_eq!(rule.apply(-1e-3, 1e-3), (-2e-3, -1e-3, 1e-3));
        assert_eq!(rule.apply(2e-3, 1e-3), (4e-3, 1e-3, 8e-3));
    }

    #[test]
    fn push_clamps_and_update_integrates_rho_s_dt_between_the_bounds() {
        let mut p = ProjectedEstimates::with_capacity(4);
        assert!(p.is_empty());
        p.push(5.0, 0.5, 2.0, 1.0); // above: clamped on push
        p.push(0.1, 0.5, 2.0, 1.0); // below: clamped on push
        p.push(1.0, 0.5, 2.0, 2.0);
        p.push(1.0, 0.5, 2.0, 0.0); // ρ = 0: frozen
        assert_eq!((p.len(), p.is_empty()), (4, false));
        assert_eq!(p.estimate, [2.0, 0.5, 1.0, 1.0]);
        assert_eq!((p.lower[1], p.upper[1], p.rho[2]), (0.5, 2.0, 2.0));
        // θ̂ + Δt ρ s = 1 + 0.25·2·0.2 = 1.1 for the third; the first moves down off its upper bound.
        p.update(&[-0.4, 0.3, 0.2, 1e6], 0.25);
        assert!((p.estimate[0] - 1.9).abs() < 1e-15, "{:?}", p.estimate);
        assert!((p.estimate[1] - 0.575).abs() < 1e-15, "{:?}", p.estimate);
        assert!((p.estimate[2] - 1.1).abs() < 1e-15, "{:?}", p.estimate);
        assert_eq!(p.estimate[3], 1.0);
        // The lower clamp: a large negative signal stops at the lower bound, and stays there.
        p.update(&[-100.0, -100.0, -100.0, -100.0], 1.0);
        assert_eq!(p.estimate, [0.5, 0.5, 0.5, 1.0]);
        p.update(&[-1.0; 4], 1.0);
        assert_eq!(p.estimate, [0.5, 0.5, 0.5, 1.0]);
    }
}

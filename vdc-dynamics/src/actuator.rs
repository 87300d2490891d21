//! Joint (actuator) dynamics, paper eq. 10: `I_m q̈ + f(q̇) = τ - τ_a`, with rotor inertia `I_m` reflected
//! to the joint and friction `f(q̇) = k_c σ(q̇) + b q̇` (Coulomb and viscous).
//!
//! The Coulomb law `σ` is either exact (`sign`) or smoothed, `tanh(q̇ / ε)`: the plant simulator uses the
//! smooth form so that fixed-step integration stays accurate; both are non-decreasing in `q̇`, which is all
//! the stability argument needs (theory note §6).

/// Rotor inertia and friction of one joint's actuator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    /// Rotor inertia reflected to the joint (kg·m², or kg for a prismatic joint): the armature.
    pub rotor_inertia: f64,
    /// Coulomb friction level `k_c` (N·m or N).
    pub coulomb: f64,
    /// Viscous friction `b` (N·m·s/rad or N·s/m).
    pub viscous: f64,
    /// Velocity scale `ε` of the smoothed Coulomb law (rad/s or m/s); 0 means the exact `sign`.
    pub coulomb_smoothing: f64,
}

/// [`Actuator::ideal`]: no rotor inertia, no Coulomb or viscous friction, exact sign law (smoothing 0).
impl Default for Actuator {
    fn default() -> Self {
        Self::ideal()
    }
}

impl Actuator {
    /// No rotor inertia, no friction.
    pub const fn ideal() -> Self {
        Self {
            rotor_inertia: 0.0,
            coulomb: 0.0,
            viscous: 0.0,
            coulomb_smoothing: 0.0,
        }
    }

    /// Only a rotor inertia (armature).
    pub const fn with_armature(rotor_inertia: f64) -> Self {
        Self {
            rotor_inertia,
            ..Self::ideal()
        }
    }

    /// The Coulomb shape `σ(q̇)`: `sign(q̇)` (0 at rest), or `tanh(q̇/ε)`.
    #[inline]
    pub fn coulomb_shape(&self, qd: f64) -> f64 {
        coulomb_shape(qd, self.coulomb_smoothing)
    }

    /// Friction torque `k_c σ(q̇) + b q̇`.
    #[inline]
    pub fn friction(&self, qd: f64) -> f64 {
        self.coulomb * self.coulomb_shape(qd) + self.viscous * qd
    }

    /// True when every field is finite and non-negative.
    pub fn is_valid(&self) -> bool {
        [
            self.rotor_inertia,
            self.coulomb,
            self.viscous,
            self.coulomb_smoothing,
        ]
        .iter()
        .all(|x| x.is_finite() && *x >= 0.0)
    }
}

/// `sign(x)` (0 at 0) when `smoothing` is 0, else `tanh(x / smoothing)`.
#[inline]
pub fn coulomb_shape(x: f64, smoothing: f64) -> f64 {
    if smoothing > 0.0 {
        (x / smoothing).tanh()
    } else if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// A joint friction law for the simulated plant, used in place of the built-in Coulomb and viscous law of
/// each joint's [`Actuator`] (whose rotor inertia still applies).
///
/// Any `Fn(usize, f64) -> f64 + Send + Sync` closure is one: it receives the joint's index (model order)
/// and velocity and returns the friction effort, which opposes the motion (`τ - f(q̇)` drives the joint).
/// The controller is not told about it: a law its regressor cannot represent (here a Stribeck dip) is a
/// model error the feedback has to absorb.
///
/// ```
/// use vdc_dynamics::actuator::FrictionModel;
///
/// // Coulomb 0.4 N·m with a Stribeck peak of 0.6 N·m at rest, smoothed over 0.01 rad/s, plus viscous
/// // 0.05 N·m·s/rad; joint 0 has twice the friction of the others.
/// let stribeck = |joint: usize, qd: f64| {
///     let scale = if joint == 0 { 2.0 } else { 1.0 };
///     let level = 0.4 + 0.2 * (-(qd / 0.1).powi(2)).exp();
///     scale * (level * (qd / 0.01).tanh() + 0.05 * qd)
/// };
/// assert!(stribeck.friction(1, 1.0) > 0.4);
/// assert_eq!(stribeck.friction(1, 0.0), 0.0);
/// assert!(stribeck.friction(0, -1.0) < -0.8);
/// ```
pub trait FrictionModel: Send + Sync {
    /// Friction effort (N·m, or N for a prismatic joint) of joint `joint` moving at `qd`.
    fn friction(&self, joint: usize, qd: f64) -> f64;
}

impl<F> FrictionModel for F
where
    F: Fn(usize, f64) -> f64 + Send + Sync,
{
    #[inline]
    fn friction(&self, joint: usize, qd: f64) -> f64 {
        self(joint, qd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn friction_is_non_decreasing() {
        let a = Actuator {
            rotor_inertia: 2.0,
            coulomb: 0.4,
            viscous: 0.1,
            coulomb_smoothing: 0.01,
        };
        let mut last = f64::NEG_INFINITY;
        for i in -100..=100 {
            let f = a.friction(i as f64 * 0.003);
            assert!(f >= last);
            last = f;
        }
        assert_eq!(coulomb_shape(0.0, 0.0), 0.0);
        assert_eq!(coulomb_shape(-2.0, 0.0), -1.0);
    }

    /// Paper eq. 10's friction written out: `k_c tanh(q̇/ε) + b q̇`, or `k_c sign(q̇) + b q̇` with ε = 0,
    /// the viscous term included (a lost `b q̇` would leave the law monotonic and pass the test above).
    #[test]
    fn friction_is_the_coulomb_and_viscous_law() {
        let smooth = Actuator {
            rotor_inertia: 2.0,
            coulomb: 0.4,
            viscous: 0.1,
            coulomb_smoothing: 0.01,
        };
        let exact = Actuator {
            coulomb_smoothing: 0.0,
            ..smooth
        };
        for qd in [-3.0, -0.02, -0.004, 0.0, 0.003, 0.01, 0.5, 7.0] {
            let viscous = 0.1 * qd;
            let expected = 0.4 * (qd / 0.01_f64).tanh() + viscous;
            assert!((smooth.friction(qd) - expected).abs() < 1e-15, "{qd}");
            let sign = if qd > 0.0 {
                1.0
            } else if qd < 0.0 {
                -1.0
            } else {
                0.0
            };
            assert!(
                (exact.friction(qd) - (0.4 * sign + viscous)).abs() < 1e-15,
                "{qd}"
            );
        }
        // Far out the viscous term dominates: 0.4 + 0.1·7 = 1.1 N·m.
        assert!((smooth.friction(7.0) - 1.1).abs() < 1e-12);
        assert!(smooth.is_valid());
        assert!(
            !Actuator {
                viscous: -0.1,
                ..smooth
            }
            .is_valid()
        );
        assert!(
            !Actuator {
                coulomb: f64::NAN,
                ..smooth
            }
            .is_valid()
        );
    }
}

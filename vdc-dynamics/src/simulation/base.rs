//! What a run with a floating base reports of the base: how far it drifted and turned, and how well the
//! integration kept the momentum balance of the physics: with zero gravity and no base wrench the momentum
//! is conserved, and otherwise its change is the impulse of the external wrenches (thrust and gravity,
//! [`Momentum::linear_impulse`], [`Momentum::angular_impulse`]), so that what is measured is the drift of
//! `momentum - initial - ∫ external` in both cases.

use nalgebra::Vector3;

use crate::floating::BaseState;
use crate::plant::Momentum;

/// The base's statistics over a run with a floating base.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaseStatistics {
    /// Pose and velocity at the first control step.
    pub initial: BaseState,
    /// Pose and velocity at the last control step.
    pub last: BaseState,
    /// Largest distance of the base origin from its initial position, m.
    pub max_position_drift: f64,
    /// Largest rotation angle of the base from its initial attitude, rad.
    pub max_attitude_change: f64,
    /// The momentum at the first control step.
    pub initial_momentum: Momentum,
    /// The momentum at the last control step.
    pub last_momentum: Momentum,
    /// True once an external wrench (a base wrench, gravity) has acted: the balance is then the impulse's,
    /// [`BaseStatistics::balance`].
    pub external: bool,
    /// Largest `|P(t) - P(0) - (J_P(t) - J_P(0))|` of the total linear momentum (world frame) against the
    /// external impulse (zero without external wrenches), kg·m/s.
    pub linear_drift: f64,
    /// Largest `|L(t) - L(0) - (J_L(t) - J_L(0))|` of the angular momentum about the system's mass centre
    /// against the external angular impulse about it, kg·m²/s.
    pub angular_drift: f64,
    /// Largest `|P(t) - P(0)|`: how much the momentum itself changed, kg·m/s.
    pub linear_change: f64,
    /// Largest `|L(t) - L(0)|`, kg·m²/s.
    pub angular_change: f64,
    /// Largest `Σ_b |P_b|` over the run: the scale of the linear momentum.
    pub linear_scale: f64,
    /// Largest `Σ_b |L_b|` (about the system's mass centre) over the run.
    pub angular_scale: f64,
    /// A free-flying base's pose errors against its desired pose (`None` unless free-flying).
    pub tracking: Option<PoseTracking>,
}

/// How well a free-flying base followed its desired pose: the position error `|p_d - p|` and the attitude
/// error's angle (of `Rᵀ R_d`) at every control step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PoseTracking {
    /// Largest position error over the run, m.
    pub max_position_error: f64,
    /// Largest attitude error over the run, rad.
    pub max_orientation_error: f64,
    /// Largest position error over the second half of the run, m.
    pub max_position_error_tail: f64,
    /// Largest attitude error over the second half of the run, rad.
    pub max_orientation_error_tail: f64,
    squared_position: f64,
    squared_orientation: f64,
    samples: usize,
}

impl PoseTracking {
    /// Takes in one control step's errors; `tail` when it lies in the second half of the run.
    pub fn observe(&mut self, position: f64, orientation: f64, tail: bool) {
        self.max_position_error = self.max_position_error.max(position);
        self.max_orientation_error = self.max_orientation_error.max(orientation);
        if tail {
            self.max_position_error_tail = self.max_position_error_tail.max(position);
            self.max_orientation_error_tail = self.max_orientation_error_tail.max(orientation);
        }
        self.squared_position += position * position;
        self.squared_orientation += orientation * orientation;
        self.samples += 1;
    }

    /// Root mean square of the position error over the steps observed, m.
    pub fn rms_position_error(&self) -> f64 {
        (self.squared_position / self.samples.max(1) as f64).sqrt()
    }

    /// Root mean square of the attitude error over the steps observed, rad.
    pub fn rms_orientation_error(&self) -> f64 {
        (self.squared_orientation / self.samples.max(1) as f64).sqrt()
    }
}

impl BaseStatistics {
    /// The statistics of a run that starts at `base` with `momentum`.
    pub fn start(base: &BaseState, momentum: &Momentum) -> BaseStatistics {
        BaseStatistics {
            initial: *base,
            last: *base,
            initial_momentum: *momentum,
            last_momentum: *momentum,
            linear_scale: momentum.linear_scale,
            angular_scale: momentum.angular_scale,
            ..BaseStatistics::default()
        }
    }

    /// Takes in one control step.
    pub fn observe(&mut self, base: &BaseState, momentum: &Momentum) {
        self.last = *base;
        let shift = base.pose.translation - self.initial.pose.translation;
        self.max_position_drift = self.max_position_drift.max(shift.norm());
        // The angle θ of R0ᵀ R from cos θ = (tr − 1)/2 and sin θ = |vee(R − Rᵀ)|/2 (atan2 keeps small
        // angles accurate where acos would not).
        let r = self.initial.pose.rotation.transpose() * base.pose.rotation;
        let sine = 0.5
            * Vector3::new(
                r[(2, 1)] - r[(1, 2)],
                r[(0, 2)] - r[(2, 0)],
                r[(1, 0)] - r[(0, 1)],
            )
            .norm();
        let angle = sine.atan2(0.5 * (r.trace() - 1.0));
        self.max_attitude_change = self.max_attitude_change.max(angle);
        self.last_momentum = *momentum;
        let start = &self.initial_momentum;
        let linear: Vector3<f64> = momentum.linear - start.linear;
        let angular: Vector3<f64> = momentum.angular - start.angular;
        let linear_impulse: Vector3<f64> = momentum.linear_impulse - start.linear_impulse;
        let angular_impulse: Vector3<f64> = momentum.angular_impulse - start.angular_impulse;
        self.external |= linear_impulse != Vector3::zeros() || angular_impulse != Vector3::zeros();
        self.linear_change = self.linear_change.max(linear.norm());
        self.angular_change = self.angular_change.max(angular.norm());
        self.linear_drift = self.linear_drift.max((linear - linear_impulse).norm());
        self.angular_drift = self.angular_drift.max((angular - angular_impulse).norm());
        self.linear_scale = self.linear_scale.max(momentum.linear_scale);
        self.angular_scale = self.angular_scale.max(momentum.angular_scale);
    }

    /// What the drifts measure: `"conserved"` when no external wrench acted over the run (the momentum's
    /// own deviation from its initial value), `"impulse"` otherwise (its deviation from the initial value
    /// plus the external impulse).
    pub fn balance(&self) -> &'static str {
        if self.external {
            "impulse"
        } else {
            "conserved"
        }
    }

    /// The larger of `linear_drift / linear_scale` and `angular_drift / angular_scale` (a ratio with a zero
    /// scale counts as 0: nothing moved).
    pub fn relative_drift(&self) -> f64 {
        let ratio = |drift: f64, scale: f64| if scale > 0.0 { drift / scale } else { 0.0 };
        ratio(self.linear_drift, self.linear_scale)
            .max(ratio(self.angular_drift, self.angular_scale))
    }
}

//! The stability certificate: VDC's virtual-stability argument (theory note §5, the paper's §4) checked
//! subsystem by subsystem along a simulated run, with the plant's true parameters and true cut forces.
//!
//! Every rigid body and every joint is a subsystem `i` with a non-negative accompanying function
//! `ν_i` (`½ eᵀ M e + Σ (θ - θ̂)²/(2ρ)` for a body, `e = V_r - V`; `½ I_m e_q² + Σ (θ_a - θ̂_a)²/(2ρ_a)` for
//! a joint, `e_q = q̇_r - q̇`). The theorem's per-subsystem claim is
//!
//! ```text
//!   ν̇_i ≤ w_i = -yᵢᵀ Qᵢ yᵢ + Σ p(driven cuts) - Σ p(driving cuts),   p = (V_r - V)ᵀ (F_r - F),
//! ```
//!
//! with `F` the plant's *true* cut forces (its own inverse dynamics at its actual accelerations) and `F_r`
//! the controller's required ones.
//!
//! # The residual: the defect, integrated
//!
//! Over each control period `[t_k, t_{k+1}]` the monitor forms the residual `r_i = Δν_i - ∫ w_i dt`
//! (positive = violated). `ν_i` is a kinetic part (`½ eᵀ M e`, `½ I_m e_q²`) and parameter terms that move
//! only at an update, and the kinetic part's derivative is known at every sample from the plant's true
//! accelerations: `eᵀ M ė` with `ė = d/dt V_r - d/dt V` (the controller's required and the plant's true
//! body accelerations, each with its own gravity folded in), `I_m e_q (q̈_r - q̈)`. So
//!
//! ```text
//!   r_i = Δ(parameter terms of ν_i) + ∫ d_i dt,   d_i = ν̇_kin,i - w_i,
//! ```
//!
//! and the trapezoid integrates the *defect* `d_i`, from just after the update at `t_k` to just before the
//! one at `t_{k+1}`. Through Newton–Euler of the plant the defect holds neither the plant's accelerations
//! nor its cut forces — they cancel between `ν̇_kin,i` and `w_i` — so it is continuous in the state even
//! where those are not: a light link on a stiff friction law, whose velocity settles within microseconds
//! of crossing zero (Coulomb's slope `k_c/ε` against a tiny inertia), makes `w_i` jump within a period, and
//! a trapezoid of `w_i` against the exact `Δν_i` is then off by the jump at every rate. For a body the
//! defect is the model error's power `(θ - θ̂)ᵀ s`, for a joint `e_q ((I_m - Î_m) q̈_r + f(q̇) - f̂(q̇_r))`,
//! whose friction part is `≤ 0` for a monotone law modelled exactly; forces that are not the plant's, a
//! controller whose gravity is not the plant's, a regressor that does not reproduce the plant's dynamics
//! all leave a defect the residual shows.
//!
//! # The sampled loop
//!
//! The controller holds its torque `τ_k` over the period, so the plant's accelerations and cut forces jump
//! at each control step, when `τ_k` gives way to `τ_{k+1}`; the period's end is the plant's truth at
//! `t_{k+1}` under the held `τ_k` ([`StabilityMonitor::observe_end_of_period`]). While the torque is held
//! the body balances stay identities (the algebra of `F*_r = Y θ̂ + K (V_r - V)` against Newton–Euler,
//! whatever torque acts), but a joint's is short by the power of the hold error, `e_q (τ_law - τ_held)`:
//! the law's torque `τ_law(t)` at the current state is what the theorem assumes the actuator applies.
//! That term is zero just after an update and `e_q(t_{k+1}) (τ_{k+1} - τ_k)` at the end of the period,
//! and it is added to the joint's bound: it is the sampled loop's own input, reported as
//! [`StabilityReport::hold_energy`]. The simulator's implicit friction step `e_q h B q̈` is another
//! ([`StabilityReport::integrator_energy`]).
//!
//! The estimates are sampled the same way: the P-function update at `t_{k+1}` integrates the signal
//! `s(t_k)` of the step that opened the period, `θ̂_{k+1} = P(θ̂_k + ρ s(t_k) Δt)`, where the theorem
//! integrates `s(t)`. In the continuous argument the parameter terms' derivative `-(θ - θ̂)ᵀ s` cancels
//! the model error's power `(θ - θ̂)ᵀ s(t)` in the kinetic terms; sampled, they differ by
//! `(θ - θ̂)ᵀ (s(t) - s(t_k))`, zero just after the update and `(θ - θ̂)ᵀ (s(t_{k+1}) - s(t_k))` at the end
//! of the period (`s = Yᵀ (V_r - V)` depends on the state and time only, so it is continuous across an
//! update). That power is added to the bound of the subsystem each parameter belongs to and reported as
//! [`StabilityReport::adaptation_hold_energy`]. With it, an unprojected update leaves no residual at
//! all: the parameter terms' jump `-Δθ̂ᵀ m / ρ` (`m = θ - ½(θ̂_k + θ̂_{k+1})`) is the trapezoid of the
//! defect with the opposite sign. These inputs are `O(Δt)`; the residual of a loop that meets the
//! theorem is rounding, plus what the projection changes.
//!
//! The residual *rate* `r_i / Δt` is reported relative to the largest gross virtual power of the run (the
//! sum over all subsystems of `yᵀQy + Σ|p|`), a dimensionless number, and judged against
//! [`residual_tolerance`]: a multiple of the largest change of any `w_i` across a period, the sampling's
//! resolution of the bounds themselves — a conservative threshold, far above the residual of a loop that
//! meets the theorem (rounding), that a loop breaking it passes by an `O(1)` residual.
//!
//! A free-flying base (the controller flies it, [`VdcController::set_free_flying`]) is one more
//! subsystem, the last: `ν_0 = ½ e₀ᵀ M₀ e₀ + Σ (θ₀ - θ̂₀)²/(2ρ)` and
//! `w_0 = -e₀ᵀ K₀ e₀ + e₀ᵀ (F_r0 - F_0) - Σ p(its children's cuts)`, with `F_0` the wrench the thrusters
//! hold; its true parameters join the assumption, and the thrusters' flow (zero just after an update,
//! the hold error's power at the end of a period) joins the hold energy.
//!
//! Besides the residuals: the telescoping sum of all flows against the boundary terms (fixed base: 0;
//! free tips: 0; a load: its flow), the theorem's assumptions (every true parameter inside its
//! adaptation bounds, every gain positive), and `ν_total = Σ ν_i` with its largest one-period increase and
//! the sum of all its increases, both relative to the largest kinetic error energy seen.

use nalgebra::Matrix3;
use vdc_graph::spatial::{SpatialVector, spatial};

use crate::adaptation::ProjectedEstimates;
use crate::controller::VdcController;
use crate::external::ExternalWrenches;
pub use crate::parameters::{
    ACTUATOR_PARAMETER_NAMES, PHYSICAL_PARAMETER_NAMES, ZHU_PARAMETER_NAMES,
};
use crate::robot::Robot;

/// The residual tolerance as a multiple of the bounds' sampling resolution (see [`residual_tolerance`]).
///
/// A trapezoid of a bound `w_i` over a period where it is monotone is off by at most half its change
/// across the period; the residual integrates the defect instead (module documentation), which is
/// rounding where the theorem holds, so 3 times that change is a conservative threshold.
pub const RESIDUAL_TOLERANCE_FACTOR: f64 = 3.0;

/// Relative closure of the telescoping sum of the flows accepted as round-off (measured 1e-16).
pub const BOUNDARY_TOLERANCE: f64 = 1e-12;

/// The tolerance on the relative worst residual:
/// `RESIDUAL_TOLERANCE_FACTOR · max_{i,k} |w_i(t_{k+1}⁻) - w_i(t_k⁺)| / max gross power`.
///
/// Why: a check that sampled only the bounds `w_i` could not resolve a violation smaller than the change
/// of `w_i` across one period, from just after the update at `t_k` to just before the one at `t_{k+1}`;
/// that change is `Δt · max|ẇ_i|` where `w_i` is smooth, so the threshold shrinks with the control
/// period. The residual itself integrates the defect and is rounding for a loop that meets the theorem
/// (module documentation), so the threshold is conservative: a loop that breaks the theorem shows an
/// `O(1)` residual that does not shrink with the period. `max_bound_change` is the largest such change
/// relative to the gross power, as [`StabilityReport::max_bound_change`].
pub fn residual_tolerance(max_bound_change: f64) -> f64 {
    RESIDUAL_TOLERANCE_FACTOR * max_bound_change
}

/// The larger of a running maximum and a new value, where a value that is not a number wins and stays:
/// a balance fed non-finite values must fail the certificate, not drop out of it (`f64::max` ignores
/// NaN).
fn larger(maximum: f64, value: f64) -> f64 {
    if maximum.is_nan() || value.is_nan() {
        f64::NAN
    } else {
        maximum.max(value)
    }
}

/// A true parameter outside the controller's adaptation bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterOutside {
    /// `body <link>: <parameter>` or `joint <joint>: <parameter>`.
    pub name: String,
    /// The plant's true value.
    pub value: f64,
    /// The controller's lower bound.
    pub lower: f64,
    /// The controller's upper bound.
    pub upper: f64,
}

/// What the certificate reports.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityReport {
    /// Every subsystem within the residual tolerance, every true parameter within its bounds, every gain
    /// positive, and the telescoping sum closed.
    pub holds: bool,
    /// `ν_total` at the first control step (J).
    pub nu_initial: f64,
    /// `ν_total` at the last control step (J).
    pub nu_final: f64,
    /// Largest `ν_total` seen (J).
    pub nu_max: f64,
    /// The subsystem with the largest residual: `body <link>` or `joint <joint>` (empty before two steps).
    /// Among equal residuals the first in subsystem order and the earliest; a residual that is not a
    /// number (a balance fed non-finite values) is larger than any, and the first such is kept.
    pub worst_subsystem: String,
    /// Its residual rate `r / Δt` relative to [`StabilityReport::max_gross_power`] (dimensionless,
    /// positive = the inequality violated).
    pub worst_residual: f64,
    /// Start of the control period where it occurred (s).
    pub worst_residual_time: f64,
    /// The tolerance the worst residual is judged against, [`residual_tolerance`] of
    /// [`StabilityReport::max_bound_change`].
    pub residual_tolerance: f64,
    /// The resolution of the per-period integral: the largest change of a subsystem's bound `w_i` across
    /// one control period (from just after an update to just before the next), relative to
    /// `max_gross_power` (`Δt · max|ẇ_i| / max gross power`).
    pub max_bound_change: f64,
    /// Energy the zero-order hold put into the joints' balances over the run, `∫ Σ_j e_q (τ_law - τ_held)
    /// dt` (J; negative when the hold dissipated): what the sampled loop adds to `ν_total` beyond the
    /// continuous-time theorem. Zero when the certificate is not shown the plant just before each update.
    pub hold_energy: f64,
    /// Energy the sampled adaptation put into the balances over the run, `∫ Σ_k (θ_k - θ̂_k) (s_k(t) -
    /// s_k(t_j)) dt` with `t_j` the start of each period (J): the estimates integrate the signal held
    /// from the start of the period, the theorem the signal itself. Zero when the certificate is not shown
    /// the plant just before each update, or the estimates are frozen.
    pub adaptation_hold_energy: f64,
    /// Energy the plant's implicit friction step put into the joints' balances over the run,
    /// `∫ Σ_j e_q h B q̈ dt` (J): the simulator's own discretisation, which vanishes with its step `h`.
    pub integrator_energy: f64,
    /// Energy a free-floating base's acceleration estimate put into the bodies' balances over the run,
    /// `∫ Σ_b -e_bᵀ M_b δ_b dt` with `δ_b` the estimate's error carried to body `b` (J; 0 otherwise).
    pub base_estimate_energy: f64,
    /// The control period (s).
    pub control_period: f64,
    /// Largest gross virtual power of the run, `Σ_i (yᵀQy + Σ |p|)` (W): the residuals' scale.
    pub max_gross_power: f64,
    /// Every true parameter lies within its adaptation bounds.
    pub theta_in_bounds: bool,
    /// The first true parameter outside its bounds, in the controller's parameter order.
    pub first_parameter_outside: Option<ParameterOutside>,
    /// Number of true parameters outside their bounds.
    pub parameters_outside: usize,
    /// Every gain λ, k_a and K entry is positive.
    pub gains_positive: bool,
    /// The first gain that is not, `joint <name>: <gain>`.
    pub first_gain_not_positive: Option<String>,
    /// Largest |telescoping sum of all flows − boundary terms| relative to the size of the terms it sums
    /// at the same instant, `Σ_cuts |e| (|F_r| + |F|)` (both sides of every cut): a round-off check.
    pub boundary_mismatch: f64,
    /// `boundary_mismatch` within [`BOUNDARY_TOLERANCE`].
    pub boundary_closed: bool,
    /// Largest kinetic error energy seen, `Σ ½ eᵀ M e + Σ ½ I_m e_q²` (J).
    pub max_kinetic_error_energy: f64,
    /// Largest increase of `ν_total` over one control period relative to `max_kinetic_error_energy`
    /// (negative when `ν_total` fell at every step).
    pub max_step_increase: f64,
    /// The same increase in J.
    pub max_step_increase_absolute: f64,
    /// Sum of every positive increase of `ν_total` over the run relative to `max_kinetic_error_energy`.
    pub cumulative_increase: f64,
    /// The same sum in J.
    pub cumulative_increase_absolute: f64,
    /// Number of control steps observed.
    pub steps: usize,
}

impl StabilityReport {
    /// One line: `certificate holds (…)` or `certificate fails …` naming what failed.
    pub fn verdict(&self) -> String {
        if self.holds {
            return format!(
                "certificate holds: worst residual {:.2e} ({}, t = {:.3} s) within {:.2e}, theta in bounds, telescoping sum closed",
                self.worst_residual,
                self.worst_subsystem,
                self.worst_residual_time,
                self.residual_tolerance
            );
        }
        let mut reasons = Vec::new();
        if self.worst_residual > self.residual_tolerance || self.worst_residual.is_nan() {
            reasons.push(format!(
                "at subsystem {}, t = {:.3} s (residual {:.2e} > tolerance {:.2e})",
                self.worst_subsystem,
                self.worst_residual_time,
                self.worst_residual,
                self.residual_tolerance
            ));
        }
        if let Some(p) = &self.first_parameter_outside {
            reasons.push(format!(
                "true parameter {} = {:.4e} outside its bounds [{:.4e}, {:.4e}] ({} outside in all)",
                p.name, p.value, p.lower, p.upper, self.parameters_outside
            ));
        }
        if let Some(g) = &self.first_gain_not_positive {
            reasons.push(format!("gain {g} is not positive"));
        }
        if !self.boundary_closed {
            reasons.push(format!(
                "telescoping sum of the flows misses the boundary terms by {:.2e}",
                self.boundary_mismatch
            ));
        }
        let joined = reasons.join("; ");
        if joined.starts_with("at subsystem") {
            format!("certificate fails {joined}")
        } else {
            format!("certificate fails: {joined}")
        }
    }
}

/// The subsystems' balance at one control step.
#[derive(Debug, Clone, Default)]
struct Balance {
    /// `ν_i` per subsystem: bodies 1.. first (index b - 1), then joints (index bodies + j).
    nu: Vec<f64>,
    /// The parameter-error terms `Σ (θ - θ̂)²/(2ρ)` of `ν_i` per subsystem (J): the part of `ν_i` that
    /// moves only at an update.
    parameter_terms: Vec<f64>,
    /// `d/dt` of the kinetic part of `ν_i` per subsystem (W), from the plant's true accelerations:
    /// `eᵀ M ė` for a body, `I_m e_q ė_q` for a joint.
    rate: Vec<f64>,
    /// `w_i = -yᵀQy + Σ p_driven - Σ p_driving` per subsystem (W).
    bound: Vec<f64>,
    /// Gross power `yᵀQy + Σ |p|` summed over the subsystems (W).
    gross: f64,
    /// Telescoping sum of every subsystem's `Σ p_driven - Σ p_driving` minus the boundary terms (W).
    closure: f64,
    /// The size of what that sum is made of, `Σ_cuts |e| (|F_r| + |F|)` over both sides of every cut
    /// (W): its round-off is relative to this, not to the flows, which are differences of such terms
    /// and vanish where the model is exact.
    closure_scale: f64,
    /// Kinetic error energy (J).
    kinetic: f64,
    /// Power of the hold error summed over the joints, `Σ_j e_q (τ_law - τ_held)` (W).
    hold: f64,
    /// Power of the plant's implicit friction step summed over the joints, `Σ_j e_q h B q̈` (W).
    integrator: f64,
    /// Power of the sampled adaptation, `Σ_k (θ_k - θ̂_k) (s_k(t) - s_k(t_j))` (W).
    adaptation_hold: f64,
    /// A free-flying base's thruster flow `e₀ᵀ (F_r0 - F_0)` (W; 0 otherwise).
    thrust: f64,
    /// A free-floating base's estimate error power `Σ_b -e_bᵀ M_b δ_b` (W; 0 otherwise).
    estimate: f64,
    /// Time (s).
    time: f64,
}

impl Balance {
    fn new(subsystems: usize) -> Balance {
        Balance {
            nu: vec![0.0; subsystems],
            parameter_terms: vec![0.0; subsystems],
            rate: vec![0.0; subsystems],
            bound: vec![0.0; subsystems],
            gross: 0.0,
            closure: 0.0,
            closure_scale: 0.0,
            kinetic: 0.0,
            hold: 0.0,
            integrator: 0.0,
            adaptation_hold: 0.0,
            thrust: 0.0,
            estimate: 0.0,
            time: 0.0,
        }
    }

    fn total(&self) -> f64 {
        self.nu.iter().sum()
    }

    /// `|closure|` relative to `closure_scale` (0 when nothing moves).
    fn relative_closure(&self) -> f64 {
        if self.closure_scale > 0.0 {
            self.closure.abs() / self.closure_scale
        } else {
            self.closure.abs()
        }
    }
}

/// The plant's truth at one control step, as the certificate needs it.
#[derive(Debug, Clone, Copy)]
pub struct PlantTruth<'a> {
    /// The true robot (parameters, actuators, gravity).
    pub robot: &'a Robot,
    /// Measured joint positions.
    pub q: &'a [f64],
    /// Measured joint velocities.
    pub qd: &'a [f64],
    /// The joint accelerations `q̈` the plant has under the applied torque (what `forces` was computed
    /// at).
    pub qdd: &'a [f64],
    /// True cut force `^{B}F` at each body's driven cut (what its joint exerts on it), by body index.
    pub forces: &'a [SpatialVector],
    /// True body velocities `V`, by body index.
    pub velocities: &'a [SpatialVector],
    /// True body accelerations `d/dt V` at `qdd`, by body index (the root's included), with the plant's
    /// gravity folded in as the inverse dynamics does (`[R_bᵀ(-g); 0]` added).
    pub accelerations: &'a [SpatialVector],
    /// `^{I}R_{B_0}`, the root link's orientation in the world (the identity for a fixed base): where the
    /// plant's gravity and the controller's act on the root.
    pub root_rotation: Matrix3<f64>,
    /// External wrenches acting on each body (environment on robot, body frame), by body index; empty
    /// when none act.
    pub external: &'a [SpatialVector],
    /// The effort each joint's friction exerts beyond its law `f(q̇)` because the plant integrates it
    /// implicitly over its step `h`: `h B q̈` with `B` the law's secant slope (N·m or N, by joint; empty
    /// for an explicit step).
    pub implicit_friction: &'a [f64],
    /// A floating base's true acceleration `d/dt ^{B_0}V` under the applied torque and wrench (`None`
    /// for a fixed base).
    pub base_acceleration: Option<SpatialVector>,
}

/// Accumulates the certificate along a run.
#[derive(Debug, Clone)]
pub struct StabilityMonitor {
    true_parameters: Vec<f64>,
    /// Subsystem index of every parameter.
    owner: Vec<usize>,
    bodies: usize,
    names: Vec<String>,
    outside: Vec<ParameterOutside>,
    first_gain_not_positive: Option<String>,
    known: ExternalWrenches,
    /// A free-flying base is one more subsystem, the last (`None` otherwise): its index.
    base: Option<usize>,
    /// Per body, the error of its `d/dt V_r` that a free-floating base's acceleration estimate causes.
    deltas: Vec<SpatialVector>,
    /// `∫ Σ_b -e_bᵀ M_b δ_b dt` (J).
    estimate_energy: f64,
    /// Per body, the plant's gravity fold less the controller's, `[R_bᵀ(g_c - g); 0]`: what separates
    /// the difference of the two folded accelerations from the true `ė_b`.
    folds: Vec<SpatialVector>,
    previous: Balance,
    current: Balance,
    /// The balance at the end of the period that closes at the next observed step, under the held torque.
    end: Balance,
    /// `end` belongs to the step about to be observed.
    end_observed: bool,
    hold_energy: f64,
    integrator_energy: f64,
    adaptation_hold_energy: f64,
    /// The adaptation signal of the last observed step (arms, then a free-flying base): what the next
    /// update integrates over the period.
    held_signal: Vec<f64>,
    steps: usize,
    nu_initial: f64,
    nu_max: f64,
    max_increase: f64,
    cumulative_increase: f64,
    max_kinetic: f64,
    max_gross: f64,
    max_closure: f64,
    worst_rate: f64,
    worst_subsystem: Option<usize>,
    worst_time: f64,
    period: f64,
    max_bound_change: f64,
}

impl StabilityMonitor {
    /// A monitor for `controller` acting on the plant `truth` (same model structure, true parameters).
    /// Checks the theorem's assumptions at once: true parameters within the controller's bounds, gains
    /// positive.
    pub fn new(controller: &VdcController, truth: &Robot) -> StabilityMonitor {
        let model = truth.model();
        let bodies = model.bodies().len() - 1;
        let mut names: Vec<String> = model.bodies()[1..]
            .iter()
            .map(|b| format!("body {}", b.name))
            .collect();
        names.extend(model.joints().iter().map(|j| format!("joint {}", j.name)));
        // A free-flying base: the root link is a controlled body of its own, after the joints.
        let base = controller.base_parameters().map(|_| names.len());
        if base.is_some() {
            names.push(format!(
                "body {} (free-flying base)",
                model.bodies()[0].name
            ));
        }
        let (true_parameters, owner, labels) = true_parameters(controller, truth, base);
        let (lower, upper) = estimate_bounds(controller);
        let outside = true_parameters
            .iter()
            .enumerate()
            .filter(|(k, v)| !(lower[*k]..=upper[*k]).contains(*v))
            .map(|(k, v)| ParameterOutside {
                name: format!("{}: {}", names[owner[k]], labels[k]),
                value: *v,
                lower: lower[k],
                upper: upper[k],
            })
            .collect();
        let first_gain_not_positive = model
            .joints()
            .iter()
            .zip(&controller.settings().gains)
            .find_map(|(joint, g)| {
                let k_body = g.k_body.iter().position(|k| *k <= 0.0);
                if g.lambda <= 0.0 {
                    Some(format!("joint {}: lambda", joint.name))
                } else if g.k_joint <= 0.0 {
                    Some(format!("joint {}: k_joint", joint.name))
                } else {
                    k_body.map(|i| format!("joint {}: k_body[{i}]", joint.name))
                }
            })
            .or_else(|| {
                let g = controller.base_gains()?;
                let k_body = g.k_body.iter().position(|k| *k <= 0.0);
                k_body.map(|i| format!("free-flying base: k_body[{i}]"))
            });
        let subsystems = names.len();
        let parameters = true_parameters.len();
        StabilityMonitor {
            true_parameters,
            owner,
            bodies,
            names,
            outside,
            first_gain_not_positive,
            known: ExternalWrenches::new(model),
            base,
            deltas: vec![SpatialVector::zeros(); model.bodies().len()],
            estimate_energy: 0.0,
            folds: vec![SpatialVector::zeros(); model.bodies().len()],
            previous: Balance::new(subsystems),
            current: Balance::new(subsystems),
            end: Balance::new(subsystems),
            end_observed: false,
            hold_energy: 0.0,
            integrator_energy: 0.0,
            adaptation_hold_energy: 0.0,
            held_signal: vec![0.0; parameters],
            steps: 0,
            nu_initial: 0.0,
            nu_max: 0.0,
            max_increase: f64::NEG_INFINITY,
            cumulative_increase: 0.0,
            max_kinetic: 0.0,
            max_gross: 0.0,
            max_closure: 0.0,
            worst_rate: f64::NEG_INFINITY,
            worst_subsystem: None,
            worst_time: 0.0,
            period: 0.0,
            max_bound_change: 0.0,
        }
    }

    /// Name of subsystem `index`: bodies first (`body <link>`, index `b - 1`), then joints
    /// (`joint <name>`, index `bodies + j`).
    pub fn subsystem_name(&self, index: usize) -> &str {
        &self.names[index]
    }

    /// Observes the end of the control period that closes at this step: the controller's snapshot of
    /// this step (its required velocities and forces at the new state) against the plant's truth at
    /// this instant *under the torque `held` over the period* — its accelerations and cut forces just
    /// before the update. Call it before [`StabilityMonitor::observe`] of the same step; without it the
    /// period's integral ends at the state after the update, where the hold's and the sampled
    /// adaptation's power is not seen. Allocates nothing.
    pub fn observe_end_of_period(
        &mut self,
        controller: &VdcController,
        truth: &PlantTruth<'_>,
        held: &[f64],
    ) {
        let mut end = std::mem::take(&mut self.end);
        self.balance_into(&mut end, controller, truth, Some(held));
        self.max_gross = self.max_gross.max(end.gross);
        self.max_closure = larger(self.max_closure, end.relative_closure());
        self.end = end;
        self.end_observed = self.steps > 0;
    }

    /// Observes one control step: the controller's last snapshot against the plant's truth at that
    /// instant, under the torque the step computed. Returns `ν_total`. Allocates nothing.
    pub fn observe(&mut self, controller: &VdcController, truth: &PlantTruth<'_>) -> f64 {
        std::mem::swap(&mut self.previous, &mut self.current);
        let mut current = std::mem::take(&mut self.current);
        self.balance_into(&mut current, controller, truth, None);
        self.current = current;
        let signals = controller.adaptation_signal();
        let split = signals.len().min(self.held_signal.len());
        let (own, base) = self.held_signal.split_at_mut(split);
        own.copy_from_slice(&signals[..own.len()]);
        for (held, s) in base
            .iter_mut()
            .zip(controller.base_adaptation_signal().unwrap_or(&[]))
        {
            *held = *s;
        }
        let nu = self.current.total();
        self.max_kinetic = self.max_kinetic.max(self.current.kinetic);
        self.max_gross = self.max_gross.max(self.current.gross);
        self.max_closure = larger(self.max_closure, self.current.relative_closure());
        if self.steps == 0 {
            self.nu_initial = nu;
            self.nu_max = nu;
        } else {
            let increase = nu - self.previous.total();
            self.max_increase = self.max_increase.max(increase);
            self.cumulative_increase += increase.max(0.0);
            self.nu_max = self.nu_max.max(nu);
            self.judge_period();
        }
        self.steps += 1;
        self.end_observed = false;
        nu
    }

    /// The residual of every subsystem over the period from the previous step to this one: from the
    /// balance just after the previous update to the one just before this update when it was observed:
    /// the parameter terms' jump at the update plus the trapezoid of the defect `ν̇_kin - w`.
    fn judge_period(&mut self) {
        let before = &self.previous;
        let after = if self.end_observed && self.end.time == self.current.time {
            &self.end
        } else {
            &self.current
        };
        let dt = after.time - before.time;
        if dt <= 0.0 {
            return;
        }
        self.period = dt;
        // The hold error's power rises from zero just after the update to `after.hold` (trapezoid).
        self.hold_energy += 0.5 * dt * after.hold;
        self.integrator_energy += 0.5 * dt * (before.integrator + after.integrator);
        // Like the torque's, the adaptation's hold error rises from zero just after the update.
        self.adaptation_hold_energy += 0.5 * dt * after.adaptation_hold;
        self.estimate_energy += 0.5 * dt * (before.estimate + after.estimate);
        for i in 0..after.nu.len() {
            // r_i = Δν_i - ∫ w_i dt = Δ(parameter terms) + ∫ (ν̇_kin,i - w_i) dt, the defect integrated by
            // the trapezoid; as a rate, r_i / Δt.
            let defect_before = before.rate[i] - before.bound[i];
            let defect_after = after.rate[i] - after.bound[i];
            let rate = (after.parameter_terms[i] - before.parameter_terms[i]) / dt
                + 0.5 * (defect_after + defect_before);
            self.max_bound_change = self
                .max_bound_change
                .max((after.bound[i] - before.bound[i]).abs());
            if rate > self.worst_rate || (rate.is_nan() && !self.worst_rate.is_nan()) {
                self.worst_rate = rate;
                self.worst_subsystem = Some(i);
                self.worst_time = before.time;
            }
        }
    }

    /// Every subsystem's `ν_i` and `w_i` at this step into `b`, with the telescoping sum's closure.
    /// `held` is the torque the plant is under when it is not the one the controller just computed
    /// (the end of a period): each joint's bound then gains the hold error's power.
    fn balance_into(
        &mut self,
        b: &mut Balance,
        controller: &VdcController,
        truth: &PlantTruth<'_>,
        held: Option<&[f64]>,
    ) {
        let snap = controller.snapshot();
        let robot = truth.robot;
        let model = robot.model();
        let gains = &controller.settings().gains;
        let bodies = self.bodies;
        b.nu.fill(0.0);
        b.parameter_terms.fill(0.0);
        b.rate.fill(0.0);
        b.bound.fill(0.0);
        b.gross = 0.0;
        b.kinetic = 0.0;
        b.hold = 0.0;
        b.integrator = 0.0;
        b.adaptation_hold = 0.0;
        b.thrust = 0.0;
        b.estimate = 0.0;
        b.closure_scale = 0.0;
        b.time = snap.time;
        // Parameter-error terms Σ (θ - θ̂)²/(2ρ), each in its subsystem; a frozen (ρ = 0) or non-adapted
        // estimate has none, and its error acts as a disturbance the residual sees.
        if controller.settings().adaptive {
            for segment in parameter_segments(controller, &self.true_parameters, &self.owner) {
                for (k, &theta) in segment.theta.iter().enumerate() {
                    let rho = segment.rho[k];
                    if rho > 0.0 {
                        let term = (theta - segment.estimate[k]).powi(2) / (2.0 * rho);
                        let owner = segment.owner[k];
                        b.nu[owner] += term;
                        b.parameter_terms[owner] += term;
                    }
                }
            }
            // The end of a period: the estimates moved by the signal held since its start, the theorem's
            // by the signal now.
            if held.is_some() {
                self.adaptation_hold_into(b, controller);
            }
        }
        // Boundary terms: the base's driving cuts (0 for a fixed base: V_r = V = 0 there; 0 for a
        // free-floating one, V_r = V) and the environment's cuts. A free-flying base is one more
        // subsystem instead, with its own ν and flows (`base_balance`), and its thrusters the boundary.
        let mut boundary = 0.0;
        let mut telescoped = 0.0;
        self.gravity_folds(controller, truth);
        for (j, joint) in model.joints().iter().enumerate() {
            let (child, parent) = (joint.child_body, joint.parent_body);
            let e = snap.velocities_r[child] - truth.velocities[child];
            let force_error = snap.forces_r[child] - truth.forces[child];
            let e_q = snap.qd_r[j] - truth.qd[j];
            let k = &gains[j].k_body;
            let dissipation_body: f64 = (0..6).map(|r| k[r] * e[r] * e[r]).sum();
            let dissipation_joint = gains[j].k_joint * e_q * e_q;
            // Flow at {B_j}: driven cut of the body, driving cut of the joint (the same frame for both).
            let p_bottom = e.dot(&force_error);
            // Flow at {T_j} from the joint's side, `(e_B - S e_q)ᵀ ΔF_B` (power invariance of U), and from
            // the parent body's side, its own velocity error and the force carried to {T_j}.
            let compiled = &model.compiled_joints()[j];
            let p_top_joint = p_bottom - e_q * compiled.project(&force_error);
            let e_parent = snap.velocities_r[parent] - truth.velocities[parent];
            let p_top_parent = joint
                .placement
                .velocity_to_child(&e_parent)
                .dot(&compiled.motion_at(truth.q[j]).force_to_parent(&force_error));
            let body = child - 1;
            let momentum = robot.inertias()[child].momentum(&e);
            let kinetic_body = 0.5 * e.dot(&momentum);
            b.nu[body] += kinetic_body;
            // d/dt ½ eᵀ M e = (M e)ᵀ ė, with ė = d/dt V_r - d/dt V from the controller's required and the
            // plant's true accelerations, each with its own gravity folded in (`folds` undoes the
            // difference).
            let e_dot =
                snap.accelerations_r[child] - truth.accelerations[child] + self.folds[child];
            b.rate[body] += momentum.dot(&e_dot);
            b.bound[body] += -dissipation_body + p_bottom;
            let rotor = 0.5 * robot.actuators()[j].rotor_inertia * e_q * e_q;
            // The joint's balance as the plant integrates it: its actuator equation
            // I_m q̈ = τ_held - Sᵀ F - f(q̇) - h B q̈ against the law τ_law = Y_a θ̂_a + k_a e_q + Sᵀ F_r
            // leaves ν̇_j = w_j + e_q (τ_law - τ_held) + e_q h B q̈ - e_q (f̂(q̇_r) - f(q̇)), the last
            // term ≥ 0 for a monotone friction law modelled exactly (theory note §6). The first two are
            // the sampled loop's own inputs: the zero-order hold and the plant's implicit friction step.
            let hold = held.map_or(0.0, |tau| e_q * (snap.tau[j] - tau[j]));
            let integrator = truth.implicit_friction.get(j).map_or(0.0, |g| e_q * g);
            b.hold += hold;
            b.integrator += integrator;
            b.nu[bodies + j] += rotor;
            b.rate[bodies + j] +=
                robot.actuators()[j].rotor_inertia * e_q * (snap.qdd_r[j] - truth.qdd[j]);
            b.bound[bodies + j] += -dissipation_joint + p_top_joint - p_bottom + hold + integrator;
            match (parent, self.base) {
                (0, None) => boundary += p_top_parent,
                (0, Some(base)) => b.bound[base] -= p_top_parent,
                _ => b.bound[parent - 1] -= p_top_parent,
            }
            // Σ_sub (Σ p_driven - Σ p_driving): the body's p_B and the joint's -p_B cancel here, leaving
            // the joint's p_T less the parent body's (an internal cut) or the base's boundary term.
            telescoped += p_top_joint;
            if parent != 0 || self.base.is_some() {
                telescoped -= p_top_parent;
            }
            b.kinetic += kinetic_body + rotor;
            b.closure_scale += (e.norm() + e_parent.norm())
                * (snap.forces_r[child].norm() + truth.forces[child].norm());
            b.gross += dissipation_body
                + dissipation_joint
                + 2.0 * p_bottom.abs()
                + p_top_joint.abs()
                + p_top_parent.abs()
                + hold.abs()
                + integrator.abs();
        }
        self.environment_flows(b, controller, truth, &mut boundary, &mut telescoped);
        self.estimate_flows(b, controller, truth);
        if let (Some(base), Some(gains)) = (self.base, controller.base_gains()) {
            self.base_balance(b, base, &gains.k_body, controller, truth);
            // The thrusters' cut: a driven cut of the base, a boundary term of the whole.
            let p = b.thrust;
            telescoped += p;
            boundary += p;
        }
        b.closure = telescoped - boundary;
    }

    /// The sampled adaptation's power `(θ - θ̂)ᵀ (s(t) - s(t_k))` of every adapted parameter into the
    /// bound of its subsystem (module documentation). It is not a flow at a cut and stays out of the
    /// gross power: the residuals' scale is the loop's virtual powers, and where there are none (no
    /// velocity errors) a change of the parameter terms stays a residual without measure.
    fn adaptation_hold_into(&self, b: &mut Balance, controller: &VdcController) {
        let segments = parameter_segments(controller, &self.true_parameters, &self.owner);
        let mut start = 0;
        for segment in segments {
            let held = &self.held_signal[start..start + segment.theta.len()];
            start += segment.theta.len();
            for (k, &theta) in segment.theta.iter().enumerate() {
                if segment.rho[k] > 0.0 {
                    let power = (theta - segment.estimate[k]) * (segment.signal[k] - held[k]);
                    b.bound[segment.owner[k]] += power;
                    b.adaptation_hold += power;
                }
            }
        }
    }

    /// Per body, `[R_bᵀ(g_c - g); 0]`: the plant's gravity fold `[R_bᵀ(-g); 0]` less the controller's
    /// `[R_bᵀ(-g_c); 0]`, carried from the root like the folds themselves (a motion with no angular part
    /// turns with the body). Zero where the controller compensates the plant's gravity.
    fn gravity_folds(&mut self, controller: &VdcController, truth: &PlantTruth<'_>) {
        let difference = controller.robot().gravity() - truth.robot.gravity();
        if difference == nalgebra::Vector3::zeros() {
            // The same gravity: every fold is zero, as the carried zero would be.
            self.folds.fill(SpatialVector::zeros());
            return;
        }
        let root = truth.root_rotation.transpose() * difference;
        self.folds[0] = spatial(&root, &nalgebra::Vector3::zeros());
        let snap = controller.snapshot();
        for joint in truth.robot.model().joints() {
            let (child, parent) = (joint.child_body, joint.parent_body);
            self.folds[child] = snap.placements[child].velocity_to_child(&self.folds[parent]);
        }
    }

    /// A free-floating base's acceleration enters every body's `d/dt V_r` as the estimate `â` the
    /// controller was given, not the true `a`: body `b`'s required acceleration is off by
    /// `δ_b = ^bX_0 (â - a)` (carried like a velocity, `δ_c = Uᵀ δ_p`, exactly, since `V_r0 = V_0` makes
    /// the recursion's other terms the same), and its balance gains the known input `-e_bᵀ M_b δ_b`
    /// (from `M_b (d/dt V_r - d/dt V) = M_b ė_b + M_b δ_b`). It is the estimator's own input, like the
    /// hold error the zero-order hold's, and is reported as [`StabilityReport::base_estimate_energy`].
    fn estimate_flows(
        &mut self,
        b: &mut Balance,
        controller: &VdcController,
        truth: &PlantTruth<'_>,
    ) {
        let (Some(estimate), Some(actual)) = (
            controller.base_acceleration_estimate(),
            truth.base_acceleration,
        ) else {
            return;
        };
        let snap = controller.snapshot();
        let model = truth.robot.model();
        self.deltas[0] = estimate - actual;
        for joint in model.joints() {
            let (child, parent) = (joint.child_body, joint.parent_body);
            self.deltas[child] = snap.placements[child].velocity_to_child(&self.deltas[parent]);
            let e = snap.velocities_r[child] - truth.velocities[child];
            let p = -e.dot(&truth.robot.inertias()[child].momentum(&self.deltas[child]));
            // The true d/dt V_r is the controller's less δ_b: the kinetic rate has the same term.
            b.rate[child - 1] += p;
            b.bound[child - 1] += p;
            b.estimate += p;
            b.gross += p.abs();
        }
    }

    /// A free-flying base's `ν_0 = ½ e₀ᵀ M₀ e₀` (its parameter errors are added with the others) and
    /// `w_0 = -e₀ᵀ K₀ e₀ + p_thrust - Σ_children p_T`, the children's flows already taken off. The
    /// thrusters' flow `p_thrust = e₀ᵀ (F_r0 - F_0)`, with `F_0` the wrench the plant is under, vanishes
    /// just after an update and is the hold error's power at the end of a period, like a joint's.
    fn base_balance(
        &self,
        b: &mut Balance,
        base: usize,
        k: &[f64; 6],
        controller: &VdcController,
        truth: &PlantTruth<'_>,
    ) {
        let snap = controller.snapshot();
        let e = snap.velocities_r[0] - truth.velocities[0];
        let momentum = truth.robot.inertias()[0].momentum(&e);
        let kinetic = 0.5 * e.dot(&momentum);
        let e_dot = snap.accelerations_r[0] - truth.accelerations[0] + self.folds[0];
        b.rate[base] += momentum.dot(&e_dot);
        let dissipation: f64 = (0..6).map(|r| k[r] * e[r] * e[r]).sum();
        let p_thrust = e.dot(&(snap.forces_r[0] - truth.forces[0]));
        b.nu[base] += kinetic;
        b.bound[base] += -dissipation + p_thrust;
        b.kinetic += kinetic;
        b.hold += p_thrust;
        b.thrust = p_thrust;
        b.gross += dissipation + p_thrust.abs();
        b.closure_scale += e.norm() * (snap.forces_r[0].norm() + truth.forces[0].norm());
    }

    /// The certificate so far.
    pub fn report(&self) -> StabilityReport {
        let scale = |x: f64, by: f64| if by > 0.0 { x / by } else { 0.0 };
        let increase = if self.max_increase.is_finite() {
            self.max_increase
        } else {
            0.0
        };
        let (worst_subsystem, worst_rate) = match self.worst_subsystem {
            Some(i) => (self.names[i].clone(), self.worst_rate),
            None => (String::new(), 0.0),
        };
        let worst_residual = if self.max_gross > 0.0 {
            worst_rate / self.max_gross
        } else if worst_rate > 0.0 {
            f64::INFINITY
        } else {
            0.0
        };
        let max_bound_change = scale(self.max_bound_change, self.max_gross);
        let tolerance = residual_tolerance(max_bound_change);
        let boundary_mismatch = self.max_closure;
        let boundary_closed = boundary_mismatch <= BOUNDARY_TOLERANCE;
        let theta_in_bounds = self.outside.is_empty();
        let gains_positive = self.first_gain_not_positive.is_none();
        StabilityReport {
            holds: worst_residual <= tolerance
                && theta_in_bounds
                && gains_positive
                && boundary_closed,
            nu_initial: self.nu_initial,
            nu_final: self.current.total(),
            nu_max: self.nu_max,
            worst_subsystem,
            worst_residual,
            worst_residual_time: self.worst_time,
            residual_tolerance: tolerance,
            max_bound_change,
            hold_energy: self.hold_energy,
            integrator_energy: self.integrator_energy,
            adaptation_hold_energy: self.adaptation_hold_energy,
            base_estimate_energy: self.estimate_energy,
            control_period: self.period,
            max_gross_power: self.max_gross,
            theta_in_bounds,
            first_parameter_outside: self.outside.first().cloned(),
            parameters_outside: self.outside.len(),
            gains_positive,
            first_gain_not_positive: self.first_gain_not_positive.clone(),
            boundary_mismatch,
            boundary_closed,
            max_kinetic_error_energy: self.max_kinetic,
            max_step_increase: scale(increase, self.max_kinetic),
            max_step_increase_absolute: increase,
            cumulative_increase: scale(self.cumulative_increase, self.max_kinetic),
            cumulative_increase_absolute: self.cumulative_increase,
            steps: self.steps,
        }
    }
}

impl StabilityMonitor {
    /// The environment as a subsystem at a cut of each loaded body: the flow `eᵀ(W - W_known)` there, with
    /// `W` the true external wrench and `W_known` the one the controller is told about, is a driving cut of
    /// the body and a boundary term of the whole.
    fn environment_flows(
        &mut self,
        b: &mut Balance,
        controller: &VdcController,
        truth: &PlantTruth<'_>,
        boundary: &mut f64,
        telescoped: &mut f64,
    ) {
        let loads = controller.known_loads();
        if truth.external.is_empty() && loads.is_empty() {
            return;
        }
        let model = truth.robot.model();
        let known = if loads.is_empty() {
            None
        } else {
            self.known.set_loads(model, truth.q, loads).ok();
            Some(self.known.wrenches())
        };
        let snap = controller.snapshot();
        for body in 1..model.bodies().len() {
            let true_wrench = truth
                .external
                .get(body)
                .copied()
                .unwrap_or_else(SpatialVector::zeros);
            let known_wrench = known
                .and_then(|w| w.get(body).copied())
                .unwrap_or_else(SpatialVector::zeros);
            let e = snap.velocities_r[body] - truth.velocities[body];
            let p_environment = e.dot(&(true_wrench - known_wrench));
            b.bound[body - 1] -= p_environment;
            b.gross += p_environment.abs();
            b.closure_scale += e.norm() * (true_wrench.norm() + known_wrench.norm());
            *telescoped -= p_environment;
            *boundary -= p_environment;
        }
    }
}

/// The plant's true parameters in the controller's order, the subsystem owning each, and its label; a
/// free-flying base's (subsystem `base`) after them.
fn true_parameters(
    controller: &VdcController,
    truth: &Robot,
    base: Option<usize>,
) -> (Vec<f64>, Vec<usize>, Vec<&'static str>) {
    let layout = controller.layout();
    let (mut labels, mut owner): (Vec<_>, Vec<_>) =
        (0..layout.len()).filter_map(|i| layout.describe(i)).unzip();
    let mut values = layout.values(truth);
    if let Some(base) = base {
        let parameterization = layout.parameterization();
        parameterization.extend_values(&truth.inertias()[0], &mut values);
        labels.extend_from_slice(parameterization.names());
        owner.resize(values.len(), base);
    }
    (values, owner, labels)
}

/// The lower and upper bounds of every estimate, a free-flying base's after the others.
fn estimate_bounds(controller: &VdcController) -> (Vec<f64>, Vec<f64>) {
    let estimates = controller.parameters();
    let (mut lower, mut upper) = (estimates.lower.clone(), estimates.upper.clone());
    if let Some(base) = controller.base_parameters() {
        lower.extend_from_slice(&base.lower);
        upper.extend_from_slice(&base.upper);
    }
    (lower, upper)
}

/// One run of adapted parameters as the certificate reads them: the controller's own (its bodies and
/// joints), then a free-flying base's, each with its true values, estimates, gains, signals and the
/// subsystem every parameter belongs to.
struct ParameterSegment<'a> {
    theta: &'a [f64],
    estimate: &'a [f64],
    rho: &'a [f64],
    signal: &'a [f64],
    owner: &'a [usize],
}

/// The controller's parameters and, when its base is free-flying, the base's: two plain runs of
/// slices, so that the loops over them stay simple indexed loops (a chained iterator over the two
/// costs several times the arithmetic).
fn parameter_segments<'a>(
    controller: &'a VdcController,
    true_parameters: &'a [f64],
    owner: &'a [usize],
) -> impl Iterator<Item = ParameterSegment<'a>> {
    // Each run as long as the shortest of its slices, as a zip of them would be.
    let segment = |theta: &'a [f64],
                   estimates: &'a ProjectedEstimates,
                   signal: &'a [f64],
                   owner: &'a [usize]| {
        let n = [
            theta.len(),
            estimates.estimate.len(),
            estimates.rho.len(),
            signal.len(),
            owner.len(),
        ]
        .into_iter()
        .min()
        .unwrap_or(0);
        ParameterSegment {
            theta: &theta[..n],
            estimate: &estimates.estimate[..n],
            rho: &estimates.rho[..n],
            signal: &signal[..n],
            owner: &owner[..n],
        }
    };
    let own = segment(
        true_parameters,
        controller.parameters(),
        controller.adaptation_signal(),
        owner,
    );
    let n = own.theta.len();
    let base = controller
        .base_parameters()
        .zip(controller.base_adaptation_signal())
        .map(move |(base, signal)| {
            segment(
                &true_parameters[n..],
                base,
                signal,
                &owner[n.min(owner.len())..],
            )
        });
    std::iter::once(own).chain(base)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuator::Actuator;
    use crate::controller::{ControllerSettings, JointGains};
    use crate::external::ExternalLoad;
    use crate::plant::Plant;
    use crate::trajectory::{DesiredState, JointTrajectory};
    use vdc_graph::{Inertial, JointSpec, RobotBuilder};

    /// A moving, branching torso carrying a revolute arm on a general axis and a prismatic slide,
    /// under gravity.
    fn robot() -> Robot {
        let model = RobotBuilder::new("tree")
            .link("base")
            .body(
                "torso",
                Inertial::solid_box(3.0, [0.0, 0.05, 0.1], [0.2, 0.3, 0.4]),
            )
            .body(
                "arm",
                Inertial::solid_box(1.0, [0.15, 0.0, 0.02], [0.3, 0.05, 0.05]),
            )
            .body(
                "slide",
                Inertial::solid_box(0.6, [0.0, 0.03, 0.0], [0.1, 0.1, 0.1]),
            )
            .revolute(
                "waist",
                "base",
                "torso",
                JointSpec::new().axis([0.0, 0.0, 1.0]),
            )
            .revolute(
                "shoulder",
                "torso",
                "arm",
                JointSpec::new().xyz([0.1, 0.0, 0.4]).axis([0.0, 0.6, 0.8]),
            )
            .prismatic(
                "lift",
                "torso",
                "slide",
                JointSpec::new()
                    .xyz([-0.1, 0.0, 0.2])
                    .axis([0.3, 0.0, 0.954]),
            )
            .frame("tool", "arm", JointSpec::new().xyz([0.3, 0.0, 0.0]))
            .build()
            .unwrap();
        Robot::new(model)
            .with_actuators(Actuator {
                rotor_inertia: 0.1,
                coulomb: 0.2,
                viscous: 0.0,
                coulomb_smoothing: 0.01,
            })
            .unwrap()
    }

    #[derive(Debug, Clone, Copy)]
    struct Wave(f64);

    impl JointTrajectory for Wave {
        fn evaluate(&self, t: f64) -> DesiredState {
            let (s, c) = (2.0 * t + self.0).sin_cos();
            DesiredState {
                position: 0.2 * s,
                velocity: 0.4 * c,
                acceleration: -0.8 * s,
            }
        }
    }

    fn settings(robot: &Robot) -> ControllerSettings {
        let gains = JointGains {
            lambda: 10.0,
            k_joint: 5.0,
            k_body: [20.0, 20.0, 20.0, 2.0, 2.0, 2.0],
            rho_body: 2.0,
            rho_joint: 2.0,
        };
        let mut settings = ControllerSettings::uniform(robot.dof(), gains);
        settings.bounds.initial_fraction = 0.6;
        settings.coulomb_smoothing = 0.01;
        settings
    }

    /// What the test hands the certificate in place of the plant's truth at one step.
    struct Corrupted<'a> {
        qd: &'a mut [f64],
        forces: &'a mut [SpatialVector],
        velocities: &'a mut [SpatialVector],
        external: &'a mut Vec<SpatialVector>,
        implicit_friction: &'a mut Vec<f64>,
        snapshot: &'a crate::controller::ControlSnapshot,
    }

    /// 1 s at 1 kHz of the closed loop, the certificate fed by `corrupt` from the plant's truth.
    fn certify(
        settings: ControllerSettings,
        load: Option<ExternalLoad>,
        corrupt: impl FnMut(Corrupted<'_>),
    ) -> StabilityReport {
        certify_at(1000.0, settings, load, true, corrupt)
    }

    /// 1 s at `rate` of the closed loop, the certificate fed by `corrupt` from the plant's truth; shown
    /// the plant just before each update (`ends`) or only just after it.
    fn certify_at(
        rate: f64,
        settings: ControllerSettings,
        load: Option<ExternalLoad>,
        ends: bool,
        corrupt: impl FnMut(Corrupted<'_>),
    ) -> StabilityReport {
        run(rate, settings, load, ends, corrupt).0
    }

    /// What a test records along a run beside the monitor, from the definitions.
    #[derive(Debug, Default)]
    struct Trace {
        /// `ν_total` as [`StabilityMonitor::observe`] returned it, step by step.
        totals: Vec<f64>,
        /// `∫ Σ_j e_q (τ_law - τ_plant) dt` over the run, by the trapezoid of each period from just after
        /// its update to its end (J).
        hold_energy: f64,
        /// `∫ Σ_j e_q h B q̈ dt`, the same trapezoid (J).
        integrator_energy: f64,
        /// `∫ Σ_k (θ_k - θ̂_k) (s_k(t) - s_k(t_j)) dt` of the sampled adaptation, zero at each period's
        /// start: half its end value times the period (J).
        adaptation_hold_energy: f64,
        /// `∫ Σ_b -e_bᵀ M_b δ_b dt` of a free-floating base's acceleration estimate, the same trapezoid
        /// of the balances' own values (J).
        estimate_energy: f64,
    }

    /// [`certify_at`] with the [`Trace`] of the run.
    fn run(
        rate: f64,
        settings: ControllerSettings,
        load: Option<ExternalLoad>,
        ends: bool,
        corrupt: impl FnMut(Corrupted<'_>),
    ) -> (StabilityReport, Trace) {
        run_with(rate, settings, load, None, false, ends, corrupt)
    }

    /// [`run`] with the controller told of the load `known` (the plant carries `load`), on a
    /// free-floating base in zero gravity when `floating` (the controller given the base's measured
    /// motion and its filtered acceleration, as the simulator does).
    fn run_with(
        rate: f64,
        settings: ControllerSettings,
        load: Option<ExternalLoad>,
        known: Option<ExternalLoad>,
        floating: bool,
        ends: bool,
        mut corrupt: impl FnMut(Corrupted<'_>),
    ) -> (StabilityReport, Trace) {
        let truth = if floating {
            robot().with_gravity([0.0; 3]).unwrap()
        } else {
            robot()
        };
        let mut controller = VdcController::new(truth.clone(), settings, waves(&truth)).unwrap();
        if let Some(known) = known {
            controller.add_known_load(known).unwrap();
        }
        let (q0, qd0) = start(&truth);
        let mut plant = Plant::new(truth.clone(), &q0, &qd0).unwrap();
        if floating {
            let at_rest = crate::floating::BaseState {
                pose: vdc_graph::Transform::identity(),
                velocity: SpatialVector::zeros(),
            };
            plant = plant.with_floating_base(&at_rest).unwrap();
        }
        if let Some(load) = load {
            plant.add_load(load).unwrap();
        }
        let mut monitor = StabilityMonitor::new(&controller, &truth);
        let mut base_estimate = SpatialVector::zeros();
        let (mut tau, mut held) = (vec![0.0; truth.dof()], vec![0.0; truth.dof()]);
        let dt = 1.0 / rate;
        let mut trace = Trace::default();
        // The (hold, friction step) powers just after the previous update.
        let mut opening = Power::default();
        // The adaptation signal the period's update holds, and the plant's true parameters.
        let mut held_signal = vec![0.0; controller.adaptation_signal().len()];
        let theta = controller.nominal_parameters().to_vec();
        for k in 0..=(rate as usize) {
            let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
            held.copy_from_slice(&tau);
            if let Some(base) = plant.base() {
                let reading = plant.base_acceleration();
                base_estimate +=
                    crate::simulation::BASE_ACCELERATION_FILTER * (reading - base_estimate);
                controller.set_base_motion(&base, &base_estimate).unwrap();
            }
            controller.step(k as f64 * dt, &q, &qd, &mut tau).unwrap();
            // The period that ends now under the held torque, then the next one's start.
            let mut closing = None;
            if k > 0 && ends {
                let end = |m: &mut StabilityMonitor, fed: &PlantTruth<'_>| {
                    m.observe_end_of_period(&controller, fed, &held)
                };
                let power = feed(
                    &mut plant,
                    &mut monitor,
                    &held,
                    &controller,
                    &mut corrupt,
                    end,
                );
                closing = Some(power);
            }
            let start = |m: &mut StabilityMonitor, fed: &PlantTruth<'_>| {
                trace.totals.push(m.observe(&controller, fed));
            };
            let now = feed(
                &mut plant,
                &mut monitor,
                &tau,
                &controller,
                &mut corrupt,
                start,
            );
            if k > 0 && ends {
                let estimates = controller.parameters();
                let power: f64 = (0..theta.len())
                    .filter(|&i| estimates.rho[i] > 0.0 && controller.settings().adaptive)
                    .map(|i| {
                        let s = controller.adaptation_signal()[i];
                        (theta[i] - estimates.estimate[i]) * (s - held_signal[i])
                    })
                    .sum();
                trace.adaptation_hold_energy += 0.5 * dt * power;
            }
            held_signal.copy_from_slice(controller.adaptation_signal());
            if k > 0 {
                let closing = closing.unwrap_or(now);
                trace.hold_energy += 0.5 * dt * (opening.hold + closing.hold);
                trace.integrator_energy += 0.5 * dt * (opening.integrator + closing.integrator);
                trace.estimate_energy += 0.5 * dt * (opening.estimate + closing.estimate);
            }
            opening = now;
            plant.advance(&tau, dt, 2).unwrap();
        }
        let report = monitor.report();
        eprintln!("{}\n{report:?}", report.verdict());
        (report, trace)
    }

    /// One trajectory per joint.
    fn waves(robot: &Robot) -> Vec<Box<dyn JointTrajectory>> {
        (0..robot.dof())
            .map(|j| Box::new(Wave(j as f64)) as Box<dyn JointTrajectory>)
            .collect()
    }

    /// The desired state at t = 0: positions and velocities.
    fn start(robot: &Robot) -> (Vec<f64>, Vec<f64>) {
        let desired: Vec<DesiredState> = (0..robot.dof())
            .map(|j| Wave(j as f64).evaluate(0.0))
            .collect();
        (
            desired.iter().map(|d| d.position).collect(),
            desired.iter().map(|d| d.velocity).collect(),
        )
    }

    /// The sampled loop's powers summed over the joints at one instant (W), from the data the monitor
    /// is handed: the hold's `Σ_j e_q (τ_law - τ_plant)` and the friction step's `Σ_j e_q h B q̈`.
    #[derive(Debug, Clone, Copy, Default)]
    struct Power {
        hold: f64,
        integrator: f64,
        /// The balance's `Σ_b -e_bᵀ M_b δ_b` (a free-floating base's estimate error), as observed.
        estimate: f64,
    }

    /// `Σ_b -e_bᵀ M_b δ_b` and `Σ_b |e_bᵀ M_b δ_b|` (its share of the gross power) by their definitions: `δ_b` the base acceleration's estimate error `â - a` seen
    /// from body `b`, `[Rᵀ (δv + δω × p); Rᵀ δω]` with `(R, p)` the body's pose in the base frame composed
    /// here from the placements (0 without a free-floating base).
    fn estimate_power(controller: &VdcController, truth: &PlantTruth<'_>) -> (f64, f64) {
        let (Some(estimate), Some(actual)) = (
            controller.base_acceleration_estimate(),
            truth.base_acceleration,
        ) else {
            return (0.0, 0.0);
        };
        let error = estimate - actual;
        let (dv, dw) = (error.fixed_rows::<3>(0), error.fixed_rows::<3>(3));
        let snap = controller.snapshot();
        let model = truth.robot.model();
        let mut poses = vec![vdc_graph::Transform::identity(); model.bodies().len()];
        let (mut power, mut gross) = (0.0, 0.0);
        for joint in model.joints() {
            let (child, parent) = (joint.child_body, joint.parent_body);
            let (up, own) = (poses[parent], snap.placements[child]);
            poses[child] = vdc_graph::Transform::new(
                up.rotation * own.rotation,
                up.translation + up.rotation * own.translation,
            );
            let (r, p) = (poses[child].rotation, poses[child].translation);
            let linear = r.transpose() * (dv + dw.cross(&p));
            let angular = r.transpose() * dw;
            let delta = SpatialVector::new(
                linear.x, linear.y, linear.z, angular.x, angular.y, angular.z,
            );
            let e = snap.velocities_r[child] - truth.velocities[child];
            let p = -e.dot(&truth.robot.inertias()[child].momentum(&delta));
            power += p;
            gross += p.abs();
        }
        (power, gross)
    }

    /// The plant's truth under `tau`, passed through `corrupt`, handed to the monitor by `observe`.
    fn feed(
        plant: &mut Plant,
        monitor: &mut StabilityMonitor,
        tau: &[f64],
        controller: &VdcController,
        corrupt: &mut impl FnMut(Corrupted<'_>),
        observe: impl FnOnce(&mut StabilityMonitor, &PlantTruth<'_>),
    ) -> Power {
        let mut qdd = vec![0.0; tau.len()];
        plant.accelerations(tau, &mut qdd).unwrap();
        let t = plant.cut_forces(&qdd).unwrap();
        let (robot, q, mut qd) = (t.robot.clone(), t.q.to_vec(), t.qd.to_vec());
        let (mut forces, mut velocities) = (t.forces.to_vec(), t.velocities.to_vec());
        let (mut external, mut implicit) = (t.external.to_vec(), t.implicit_friction.to_vec());
        let (base_acceleration, root_rotation) = (t.base_acceleration, t.root_rotation);
        let accelerations = t.accelerations.to_vec();
        corrupt(Corrupted {
            qd: &mut qd,
            forces: &mut forces,
            velocities: &mut velocities,
            external: &mut external,
            implicit_friction: &mut implicit,
            snapshot: controller.snapshot(),
        });
        let fed = PlantTruth {
            robot: &robot,
            q: &q,
            qd: &qd,
            qdd: &qdd,
            forces: &forces,
            velocities: &velocities,
            accelerations: &accelerations,
            root_rotation,
            external: &external,
            implicit_friction: &implicit,
            base_acceleration,
        };
        observe(monitor, &fed);
        let (estimate, estimate_gross) = estimate_power(controller, &fed);
        if estimate_gross > 0.0 {
            // The estimate's share of the gross power: the balance with the base's true acceleration
            // hidden (no estimate term) against the balance that has it.
            let mut probe = monitor.clone();
            let blind = PlantTruth {
                base_acceleration: None,
                ..fed
            };
            let subsystems = probe.names.len();
            let (mut seen, mut hidden) = (Balance::new(subsystems), Balance::new(subsystems));
            probe.balance_into(&mut seen, controller, &fed, None);
            probe.balance_into(&mut hidden, controller, &blind, None);
            let share = seen.gross - hidden.gross;
            assert!(
                (share - estimate_gross).abs() <= 1e-12 * seen.gross,
                "{share} vs {estimate_gross}"
            );
        }
        let snap = controller.snapshot();
        let mut power = Power {
            estimate,
            ..Power::default()
        };
        for j in 0..tau.len() {
            let e_q = snap.qd_r[j] - qd[j];
            power.hold += e_q * (snap.tau[j] - tau[j]);
            power.integrator += e_q * implicit.get(j).copied().unwrap_or(0.0);
        }
        power
    }

    #[test]
    fn the_residual_is_rounding_and_the_sampled_loop_s_inputs_are_of_order_dt() {
        let slow = certify_at(1000.0, settings(&robot()), None, true, |_| {});
        let fast = certify_at(4000.0, settings(&robot()), None, true, |_| {});
        assert!(slow.holds && fast.holds);
        // Measured: 5.95e-13 at 1 kHz, 2.99e-12 at 4 kHz (body torso), rounding: the defect
        // ν̇_kin - w the trapezoid integrates holds neither the plant's accelerations nor its cut
        // forces. (Integrating w itself against the exact Δν left 3.75e-7 and 2.64e-8, the trapezoid's
        // own error.)
        assert!(slow.worst_residual < 1e-11 && fast.worst_residual < 1e-11);
        // What the sampled loop adds beyond the theorem shrinks with the period: measured hold
        // energies 4.78e-5 and 1.17e-5 J (4.1×), the sampled adaptation's 4.81e-5 and 1.20e-5 J
        // (4.0×), the implicit friction step's 7.56e-6 and 1.83e-6 J (4.1×), the resolution 2.59e-2 and
        // 6.49e-3.
        assert!(slow.hold_energy > 3.0 * fast.hold_energy && fast.hold_energy > 0.0);
        assert!(slow.adaptation_hold_energy > 3.0 * fast.adaptation_hold_energy);
        assert!(slow.integrator_energy > 3.0 * fast.integrator_energy);
        assert!(slow.max_bound_change > 3.0 * fast.max_bound_change);
    }

    #[test]
    fn holds_with_the_true_cut_forces() {
        let (r, trace) = run(1000.0, settings(&robot()), None, true, |_| {});
        assert!(r.holds, "{}", r.verdict());
        assert_eq!(r.steps, 1001);
        assert!((r.control_period - 1e-3).abs() < 1e-15);
        assert_eq!(r.residual_tolerance, 3.0 * r.max_bound_change);
        assert!(r.max_gross_power > 0.0 && r.max_kinetic_error_energy > 0.0);
        assert!(r.nu_final < r.nu_initial && r.nu_max >= r.nu_initial);
        // The summary of ν_total against the step-by-step values `observe` returned.
        let nu = &trace.totals;
        assert_eq!(nu.len(), 1001);
        assert_eq!((r.nu_initial, r.nu_final), (nu[0], nu[1000]));
        assert_eq!(
            r.nu_max,
            nu.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        );
        let increases: Vec<f64> = nu.windows(2).map(|w| w[1] - w[0]).collect();
        let largest = increases.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let cumulative: f64 = increases.iter().map(|d| d.max(0.0)).sum();
        // ν_total rises in some periods (the hold and the estimates' projection feed it) and falls overall.
        assert!(
            largest > 0.0 && cumulative > largest,
            "{largest} {cumulative}"
        );
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(r.max_step_increase_absolute, largest), "{r:?}");
        assert!(close(r.cumulative_increase_absolute, cumulative), "{r:?}");
        let kinetic = r.max_kinetic_error_energy;
        assert!(close(r.max_step_increase, largest / kinetic), "{r:?}");
        assert!(close(r.cumulative_increase, cumulative / kinetic), "{r:?}");
        // The sampled loop's energies against the trapezoid of the powers from their definition
        // (same integrand, summed in another order: equal to round-off).
        assert!(
            trace.hold_energy != 0.0 && trace.integrator_energy != 0.0,
            "{trace:?}"
        );
        assert!(close(r.hold_energy, trace.hold_energy), "{r:?} {trace:?}");
        assert!(
            close(r.integrator_energy, trace.integrator_energy),
            "{r:?} {trace:?}"
        );
        assert!(trace.adaptation_hold_energy != 0.0, "{trace:?}");
        assert!(
            close(r.adaptation_hold_energy, trace.adaptation_hold_energy),
            "{r:?} {trace:?}"
        );
    }

    /// A step observed twice (a sample repeated) closes no period of zero length, and a step from the
    /// past (a restarted clock) none of negative length: neither changes the report but for the count.
    #[test]
    fn a_repeated_or_earlier_step_closes_no_period() {
        let truth = robot();
        let dt = 1e-3;
        let observed = |repeat: bool, restart: bool| {
            let mut controller =
                VdcController::new(truth.clone(), settings(&truth), waves(&truth)).unwrap();
            let (q0, qd0) = start(&truth);
            let mut plant = Plant::new(truth.clone(), &q0, &qd0).unwrap();
            let mut monitor = StabilityMonitor::new(&controller, &truth);
            let mut tau = vec![0.0; truth.dof()];
            let mut times: Vec<f64> = (0..4).map(|k| k as f64 * dt).collect();
            if restart {
                times.push(0.0);
            }
            for t in times {
                let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
                controller.step(t, &q, &qd, &mut tau).unwrap();
                for _ in 0..(1 + repeat as usize) {
                    let start = |m: &mut StabilityMonitor, fed: &PlantTruth<'_>| {
                        m.observe(&controller, fed);
                    };
                    feed(
                        &mut plant,
                        &mut monitor,
                        &tau,
                        &controller,
                        &mut |_| {},
                        start,
                    );
                }
                plant.advance(&tau, dt, 2).unwrap();
            }
            monitor.report()
        };
        let once = observed(false, false);
        assert!((once.control_period - dt).abs() < 1e-15, "{once:?}");
        let twice = observed(true, false);
        // A repeat is an increase of 0: the largest increase is at least that.
        assert_eq!(
            twice.max_step_increase_absolute,
            once.max_step_increase_absolute.max(0.0)
        );
        let twice = StabilityReport {
            steps: 4,
            max_step_increase: once.max_step_increase,
            max_step_increase_absolute: once.max_step_increase_absolute,
            ..twice
        };
        assert_eq!(twice, once);
        // The restarted step's state is new (its power may be the run's largest), its period is not.
        let restarted = observed(false, true);
        assert_eq!(restarted.control_period, once.control_period);
        assert_eq!(
            (
                restarted.worst_subsystem.as_str(),
                restarted.worst_residual_time
            ),
            (once.worst_subsystem.as_str(), once.worst_residual_time)
        );
        let rate = |r: &StabilityReport| r.worst_residual * r.max_gross_power;
        assert!((rate(&restarted) - rate(&once)).abs() <= 1e-12 * rate(&once).abs());
        assert_eq!(restarted.integrator_energy, once.integrator_energy);
    }

    /// The closure of the telescoping sum relative to the size of its terms, and absolute when there are
    /// none (nothing moves).
    #[test]
    fn the_closure_is_relative_to_its_terms() {
        let b = Balance {
            closure: -3e-3,
            closure_scale: 1.5,
            ..Balance::new(2)
        };
        assert!((b.relative_closure() - 2e-3).abs() < 1e-18);
        let still = Balance {
            closure: -3e-3,
            ..Balance::new(2)
        };
        assert_eq!(still.relative_closure(), 3e-3);
        assert_eq!(Balance::new(2).relative_closure(), 0.0);
    }

    #[test]
    fn fails_with_cut_forces_replaced_by_wrong_ones() {
        // Every cut force ×1000 plus a constant: nothing like the plant's.
        let r = certify(settings(&robot()), None, |c| {
            for (i, f) in c.forces.iter_mut().enumerate() {
                *f = *f * 1000.0 + SpatialVector::repeat(i as f64);
            }
        });
        // Measured: 12.0 × the tolerance.
        assert!(
            !r.holds && r.worst_residual > 5.0 * r.residual_tolerance,
            "{r:?}"
        );
        // The arm's cut force off by 30 % of its size, along the part of the arm's velocity error its
        // joint cannot see: the arm's own inequality breaks, and no other (the joint's flows do not
        // change; the torso's driving-cut flow changes the other way).
        let arm = robot().model().joints()[1].child_body;
        let axis = robot().model().compiled_joints()[1].subspace();
        let r = certify(settings(&robot()), None, |c| {
            let e = c.snapshot.velocities_r[arm] - c.velocities[arm];
            let unseen = e - axis * axis.dot(&e);
            if unseen.norm() > 0.0 {
                c.forces[arm] += unseen * (0.3 * c.forces[arm].norm() / unseen.norm());
            }
        });
        assert!(!r.holds, "{r:?}");
        assert_eq!(r.worst_subsystem, "body arm");
        assert!(
            r.verdict()
                .contains("certificate fails at subsystem body arm, t = "),
            "{}",
            r.verdict()
        );
    }

    #[test]
    fn the_telescoping_sum_fails_when_the_two_sides_of_a_cut_disagree() {
        // The slide's measured velocity off by a twist its joint cannot produce.
        let slide = robot().model().joints()[2].child_body;
        let r = certify(settings(&robot()), None, |c| {
            c.velocities[slide][3] += 0.01;
        });
        assert!(!r.holds && !r.boundary_closed, "{r:?}");
        assert!(r.verdict().contains("telescoping"), "{}", r.verdict());
    }

    #[test]
    fn a_load_is_a_boundary_term_the_balance_must_include() {
        let model = robot().model().clone();
        let payload =
            ExternalLoad::weight(&model, "tool", 0.5, [0.0; 3], [0.0, 0.0, -9.81]).unwrap();
        let r = certify(settings(&robot()), Some(payload), |_| {});
        assert!(r.holds, "{}", r.verdict());
        // The certificate not shown the load's wrench: the arm's balance misses the environment's flow.
        let r = certify(settings(&robot()), Some(payload), |c| c.external.clear());
        assert!(!r.holds, "{r:?}");
        assert_eq!(r.worst_subsystem, "body arm");
    }

    /// A load the controller is told of is compensated in its required forces, so the environment's flow
    /// is `eᵀ(W - W_known)`: zero when the plant carries that load, `-eᵀ W_known` when it carries none.
    /// Both balances close and hold.
    #[test]
    fn a_known_load_enters_the_balance_as_its_difference_from_the_true_one() {
        let model = robot().model().clone();
        let payload =
            ExternalLoad::weight(&model, "tool", 0.5, [0.0; 3], [0.0, 0.0, -9.81]).unwrap();
        for carried in [Some(payload), None] {
            let (r, _) = run_with(
                1000.0,
                settings(&robot()),
                carried,
                Some(payload),
                false,
                true,
                |_| {},
            );
            assert!(r.holds, "{carried:?}: {}", r.verdict());
        }
    }

    /// The measured velocities replaced by the required ones: no velocity error, so no virtual power at
    /// all, while the estimates still move (the controller sees the real plant). A change of `ν` that no
    /// power accounts for is an infinite residual; with the estimates frozen nothing changes, and the
    /// residual is 0.
    #[test]
    fn without_velocity_errors_nothing_accounts_for_the_estimates() {
        let hide = |c: Corrupted<'_>| {
            c.velocities.copy_from_slice(&c.snapshot.velocities_r);
            c.qd.copy_from_slice(&c.snapshot.qd_r);
        };
        let r = certify_at(100.0, settings(&robot()), None, true, hide);
        assert_eq!(r.max_gross_power, 0.0, "{r:?}");
        assert!(r.worst_residual == f64::INFINITY && !r.holds, "{r:?}");
        let mut frozen = settings(&robot());
        frozen.adaptive = false;
        let r = certify_at(100.0, frozen, None, true, hide);
        assert_eq!((r.max_gross_power, r.worst_residual), (0.0, 0.0), "{r:?}");
        assert!(r.holds, "{}", r.verdict());
        // Every residual is 0: among equals the first subsystem, in the first period, is named.
        assert_eq!(
            (r.worst_subsystem.as_str(), r.worst_residual_time),
            ("body torso", 0.0)
        );
    }

    /// One step's balance fed a velocity that is not a number: the certificate fails there and says
    /// so, although every other step is sound.
    #[test]
    fn a_balance_that_is_not_a_number_fails() {
        let arm = robot().model().joints()[1].child_body;
        let r = certify_at(100.0, settings(&robot()), None, true, |c| {
            if (c.snapshot.time - 0.1).abs() < 1e-9 {
                c.velocities[arm][0] = f64::NAN;
            }
        });
        assert!(
            !r.holds && r.worst_residual.is_nan() && r.boundary_mismatch.is_nan(),
            "{r:?}"
        );
        // The period that ends at the corrupted step is the first to see it.
        assert_eq!(r.worst_subsystem, "body arm");
        assert!((r.worst_residual_time - 0.09).abs() < 1e-12, "{r:?}");
        let verdict = r.verdict();
        assert!(
            verdict
                .starts_with("certificate fails at subsystem body arm, t = 0.090 s (residual NaN")
                && verdict.contains("telescoping"),
            "{verdict}"
        );
    }

    /// The loop after its first step, observed, with the estimate `frozen` not adapted.
    struct FirstStep {
        controller: VdcController,
        monitor: StabilityMonitor,
        plant: Plant,
        tau: Vec<f64>,
        /// `ν_total` as the first observation returned it.
        nu: f64,
    }

    fn first_step_with_a_frozen_estimate(truth: &Robot, frozen: usize) -> FirstStep {
        let mut controller =
            VdcController::new(truth.clone(), settings(truth), waves(truth)).unwrap();
        controller.set_adaptation_gain(frozen, 0.0).unwrap();
        let mut monitor = StabilityMonitor::new(&controller, truth);
        let (q0, qd0) = start(truth);
        let mut plant = Plant::new(truth.clone(), &q0, &qd0).unwrap();
        let mut tau = vec![0.0; truth.dof()];
        controller.step(0.0, &q0, &qd0, &mut tau).unwrap();
        let mut nu = 0.0;
        let observe = |m: &mut StabilityMonitor, fed: &PlantTruth<'_>| {
            nu = m.observe(&controller, fed);
        };
        feed(
            &mut plant,
            &mut monitor,
            &tau,
            &controller,
            &mut |_| {},
            observe,
        );
        FirstStep {
            controller,
            monitor,
            plant,
            tau,
            nu,
        }
    }

    /// A frozen estimate (ρ = 0) has no parameter term, the others `(θ - θ̂)²/(2ρ)`: `ν` at the start,
    /// on the trajectory (no velocity error), is their sum.
    #[test]
    fn a_frozen_estimate_has_no_parameter_term() {
        let truth = robot();
        let first = first_step_with_a_frozen_estimate(&truth, 0);
        let (controller, nu) = (first.controller, first.nu);
        let theta = controller.layout().values(&truth);
        let estimates = controller.parameters();
        assert_eq!(estimates.rho[0], 0.0);
        let expected: f64 = (1..theta.len())
            .map(|k| (theta[k] - estimates.estimate[k]).powi(2) / (2.0 * estimates.rho[k]))
            .sum();
        assert!(
            expected > 0.0 && (nu - expected).abs() <= 1e-12 * expected,
            "{nu} {expected}"
        );
    }

    /// The sampled adaptation's power at the end of a period is `Σ (θ - θ̂) (s(t_{k+1}) - s(t_k))` over the
    /// adapted parameters only: a frozen estimate does not move, so its error is a disturbance of the
    /// kinetic terms, not a hold of the adaptation.
    #[test]
    fn the_sampled_adaptation_counts_the_adapted_parameters_only() {
        let truth = robot();
        // The parameter with the largest term of this period when all adapt (5.9e-3 W; many are 0 here:
        // zero moments, the mass of a body turning about its origin).
        let frozen = 26;
        let FirstStep {
            mut controller,
            mut monitor,
            mut plant,
            mut tau,
            ..
        } = first_step_with_a_frozen_estimate(&truth, frozen);
        let opening = controller.adaptation_signal().to_vec();
        let held = tau.clone();
        plant.advance(&held, 1e-3, 2).unwrap();
        let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
        controller.step(1e-3, &q, &qd, &mut tau).unwrap();
        let end = |m: &mut StabilityMonitor, fed: &PlantTruth<'_>| {
            m.observe_end_of_period(&controller, fed, &held)
        };
        feed(
            &mut plant,
            &mut monitor,
            &held,
            &controller,
            &mut |_| {},
            end,
        );
        let theta = controller.layout().values(&truth);
        let estimates = controller.parameters();
        let s = controller.adaptation_signal();
        let term = |k: usize| (theta[k] - estimates.estimate[k]) * (s[k] - opening[k]);
        let expected: f64 = (0..theta.len()).filter(|&k| k != frozen).map(term).sum();
        assert!(
            term(frozen).abs() > 1e-9,
            "the frozen parameter's term {}",
            term(frozen)
        );
        let found = monitor.end.adaptation_hold;
        assert!(
            expected != 0.0 && (found - expected).abs() <= 1e-12 * expected.abs(),
            "{found} {expected}"
        );
    }

    /// The kinetic rates the residual integrates, `eᵀ M ė` of a body and `I_m e_q ė_q` of a joint,
    /// against a finite difference in time of the kinetic parts `½ eᵀ M e` and `½ I_m e_q²` along the
    /// plant's motion under a held torque, with a controller told of another gravity than the plant's
    /// (so the two folds differ) and off the trajectory (so every velocity error is non-zero).
    #[test]
    fn the_kinetic_rates_are_the_derivatives_of_the_kinetic_parts() {
        let frictionless = Actuator {
            rotor_inertia: 0.1,
            coulomb: 0.0,
            viscous: 0.0,
            coulomb_smoothing: 0.01,
        };
        let truth = robot()
            .with_actuators(frictionless)
            .unwrap()
            .with_gravity([0.0, 0.0, -9.81])
            .unwrap();
        let belief = truth.clone().with_gravity([0.3, -0.2, -4.0]).unwrap();
        let mut frozen = settings(&truth);
        frozen.adaptive = false;
        let (t0, q0, qd0) = (0.2, [0.3, -0.4, 0.05], [0.5, -0.3, 0.2]);
        // ν_i and the kinetic rates at (t, q, q̇) under `tau`, or under the law's torque when `None`.
        let balance = |t: f64, q: &[f64], qd: &[f64], tau: Option<&[f64]>| {
            let mut c = VdcController::new(belief.clone(), frozen.clone(), waves(&truth)).unwrap();
            let mut law = vec![0.0; q.len()];
            c.step(t, q, qd, &mut law).unwrap();
            let tau = tau.map_or(law, <[f64]>::to_vec);
            let mut plant = Plant::new(truth.clone(), q, qd).unwrap();
            let mut qdd = vec![0.0; q.len()];
            plant.accelerations(&tau, &mut qdd).unwrap();
            let mut monitor = StabilityMonitor::new(&c, &truth);
            monitor.observe(&c, &plant.cut_forces(&qdd).unwrap());
            (
                monitor.current.nu.clone(),
                monitor.current.rate.clone(),
                tau,
            )
        };
        let (nu, rate, tau) = balance(t0, &q0, &qd0, None);
        let moved = |h: f64| {
            let mut plant = Plant::new(truth.clone(), &q0, &qd0).unwrap();
            plant.advance(&tau, h, 1).unwrap();
            balance(t0 + h, plant.q(), plant.qd(), Some(&tau)).0
        };
        let h = 1e-5;
        let (one, two) = (moved(h), moved(2.0 * h));
        let largest = rate.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        for (i, r) in rate.iter().enumerate() {
            // Forward differences over h and 2h, extrapolated to h → 0 (Richardson, error h²).
            let difference = 2.0 * (one[i] - nu[i]) / h - (two[i] - nu[i]) / (2.0 * h);
            // Measured: 5.5e-8 of the largest rate at most (the extrapolation's h² term).
            assert!(
                (difference - r).abs() <= 2e-7 * largest,
                "subsystem {i}: {difference} vs {r}"
            );
        }
        assert!(rate.iter().all(|r| r.abs() > 1e-6), "{rate:?}");
    }

    /// The same for a free-flying base, one more subsystem: its kinetic rate `e₀ᵀ M₀ ė₀` against a
    /// finite difference of `½ e₀ᵀ M₀ e₀` along the floating plant's motion under the held torques and
    /// thrust, the base off its desired motion and the controller told of another gravity; and at every
    /// state, its bound
    /// `-e₀ᵀ K₀ e₀ + e₀ᵀ (F_r0 - F_0) - p(its child's cut)`, the thrusters' flow (in the hold's sum), the
    /// kinetic energy, the gross power and the closure's scale by their definitions.
    #[test]
    fn a_free_flying_base_s_kinetic_rate_is_the_derivative_of_its_kinetic_part() {
        use crate::floating::BaseState;
        use crate::trajectory::RpyPoseTrajectory;
        // A platform of its own mass (the tree's root link is massless) carrying one arm.
        let model = RobotBuilder::new("platform")
            .body(
                "platform",
                Inertial::solid_box(5.0, [0.02, -0.01, 0.03], [0.6, 0.5, 0.4]),
            )
            .body(
                "arm",
                Inertial::solid_box(1.0, [0.15, 0.0, 0.02], [0.3, 0.05, 0.05]),
            )
            .revolute(
                "shoulder",
                "platform",
                "arm",
                JointSpec::new().xyz([0.1, 0.0, 0.2]).axis([0.0, 0.6, 0.8]),
            )
            .build()
            .unwrap();
        let truth = Robot::new(model).with_gravity([0.0; 3]).unwrap();
        // The controller believes in a gravity the plant does not have: the two folds differ at the base.
        let belief = truth.clone().with_gravity([0.3, -0.2, -1.0]).unwrap();
        let mut frozen = settings(&truth);
        frozen.adaptive = false;
        let swing = |a, w| Box::new(Swing(a, w)) as Box<dyn JointTrajectory>;
        let start = BaseState {
            pose: vdc_graph::Transform::identity(),
            velocity: SpatialVector::new(0.05, -0.02, 0.01, 0.1, -0.05, 0.2),
        };
        let (t0, q0, qd0) = (0.2, [0.3], [0.5]);
        // The base subsystem's ν and kinetic rate at the plant's state, under `held` (torques and
        // thrust) or the law's when `None`.
        let balance = |t: f64, plant: &mut Plant, held: Option<&(Vec<f64>, SpatialVector)>| {
            let mut c = VdcController::new(belief.clone(), frozen.clone(), waves(&truth)).unwrap();
            let path = RpyPoseTrajectory::new(
                [swing(0.1, 2.0), swing(-0.05, 3.0), swing(0.08, 1.5)],
                [swing(0.1, 2.5), swing(0.05, 1.0), swing(-0.1, 2.0)],
            );
            let parameters = c.layout().parameterization().len();
            let gains = crate::controller::BaseGains {
                lambda: 5.0,
                k_body: [60.0, 60.0, 60.0, 6.0, 6.0, 6.0],
                rho: vec![2.0; parameters],
            };
            c.set_free_flying(Box::new(path), gains).unwrap();
            c.set_base_motion(&plant.base().unwrap(), &SpatialVector::zeros())
                .unwrap();
            let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
            let mut law = vec![0.0; q.len()];
            c.step(t, &q, &qd, &mut law).unwrap();
            let held = held.cloned().unwrap_or((law, c.base_wrench().unwrap()));
            plant.set_base_wrench(&held.1).unwrap();
            let mut qdd = vec![0.0; q.len()];
            plant.accelerations(&held.0, &mut qdd).unwrap();
            let mut monitor = StabilityMonitor::new(&c, &truth);
            let fed = plant.cut_forces(&qdd).unwrap();
            monitor.observe(&c, &fed);
            let base = monitor.base.unwrap();
            // The base's bound and its shares of the sums, by their definitions (one joint, on the base).
            let (snap, b) = (c.snapshot(), &monitor.current);
            let joint = &truth.model().joints()[0];
            let (e0, e1) = (
                snap.velocities_r[0] - fed.velocities[0],
                snap.velocities_r[1] - fed.velocities[1],
            );
            let e_q = snap.qd_r[0] - fed.qd[0];
            let (error0, error1) = (
                snap.forces_r[0] - fed.forces[0],
                snap.forces_r[1] - fed.forces[1],
            );
            let k0 = &c.base_gains().unwrap().k_body;
            let k1 = &c.settings().gains[0];
            let damping0: f64 = (0..6).map(|r| k0[r] * e0[r] * e0[r]).sum();
            let damping1: f64 = (0..6).map(|r| k1.k_body[r] * e1[r] * e1[r]).sum();
            let thrust = e0.dot(&error0);
            let compiled = &truth.model().compiled_joints()[0];
            let p_bottom = e1.dot(&error1);
            let p_top = p_bottom - e_q * compiled.project(&error1);
            let p_base = joint
                .placement
                .velocity_to_child(&e0)
                .dot(&compiled.motion_at(fed.q[0]).force_to_parent(&error1));
            let gross = damping1
                + k1.k_joint * e_q * e_q
                + 2.0 * p_bottom.abs()
                + p_top.abs()
                + p_base.abs()
                + damping0
                + thrust.abs();
            let scale = (e1.norm() + e0.norm()) * (snap.forces_r[1].norm() + fed.forces[1].norm())
                + e0.norm() * (snap.forces_r[0].norm() + fed.forces[0].norm());
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * (x.abs() + y.abs());
            assert!(close(b.bound[base], -damping0 + thrust - p_base), "{b:?}");
            assert!(close(b.thrust, thrust) && close(b.hold, thrust), "{b:?}");
            assert!(close(b.kinetic, b.nu.iter().sum()), "{b:?}");
            assert!(
                close(b.gross, gross) && close(b.closure_scale, scale),
                "{b:?}"
            );
            (monitor.current.nu[base], monitor.current.rate[base], held)
        };
        let fresh = || {
            Plant::new(truth.clone(), &q0, &qd0)
                .unwrap()
                .with_floating_base(&start)
                .unwrap()
        };
        let (nu, rate, held) = balance(t0, &mut fresh(), None);
        let moved = |h: f64| {
            let mut plant = fresh();
            plant.set_base_wrench(&held.1).unwrap();
            plant.advance(&held.0, h, 1).unwrap();
            balance(t0 + h, &mut plant, Some(&held)).0
        };
        let h = 1e-5;
        let difference = 2.0 * (moved(h) - nu) / h - (moved(2.0 * h) - nu) / (2.0 * h);
        // Measured: 2.4e-8 relative (the extrapolation's h² term).
        assert!(
            (difference - rate).abs() <= 1e-7 * rate.abs(),
            "{difference} vs {rate}"
        );
        assert!(rate.abs() > 1e-3 && nu > 0.0, "{rate} {nu}");
    }

    /// Exact estimates, frozen: the tracking error is the zero-order hold's alone, so every virtual power
    /// is of the hold's size, and the residual is rounding. The period's end under the held torque is
    /// where the hold's power is seen; without the implicit friction step's power the residual is that
    /// power.
    #[test]
    fn where_the_model_is_exact_the_sampled_loop_is_its_own_input() {
        let exact = || {
            let mut s = settings(&robot());
            s.adaptive = false;
            s.bounds.initial_fraction = 1.0;
            s
        };
        let r = certify(exact(), None, |_| {});
        assert!(r.holds, "{}", r.verdict());
        // Measured: 3.4e-15 within 0.71: rounding.
        assert!(r.worst_residual < 1e-13, "{r:?}");
        assert!(r.hold_energy != 0.0 && r.integrator_energy != 0.0, "{r:?}");
        // Without adaptation `ν` is the kinetic error energy alone, rotors included.
        let kinetic = r.max_kinetic_error_energy;
        assert!((r.nu_max - kinetic).abs() <= 1e-12 * kinetic, "{r:?}");
        // Through the state after each update the period's end is under the new torque, not the held
        // one: the defect is the same (it holds no torque), measured 1.2e-14, but the hold's power at
        // the end of each period is not seen.
        let after_the_update = certify_at(1000.0, exact(), None, false, |_| {});
        assert!(after_the_update.holds, "{after_the_update:?}");
        assert!(after_the_update.worst_residual < 1e-13);
        assert_eq!(after_the_update.hold_energy, 0.0);
        // Measured: 6.9e-2 at joint shoulder, 2e13 times the residual with the step counted: the step's
        // power e_q h B q̈ is a defect of its own (inside the resolution of 0.88, which is judged).
        let without_the_step = certify(exact(), None, |c| c.implicit_friction.clear());
        assert_eq!(without_the_step.worst_subsystem, "joint shoulder");
        assert!(
            without_the_step.worst_residual > 1e-3,
            "{without_the_step:?}"
        );
    }

    /// Subsystems by name as the documentation gives them: bodies first, then joints.
    #[test]
    fn subsystems_are_named_bodies_first_then_joints() {
        let robot = robot();
        let controller =
            VdcController::new(robot.clone(), settings(&robot), waves(&robot)).unwrap();
        let monitor = StabilityMonitor::new(&controller, &robot);
        let model = robot.model();
        let bodies = model.bodies().len() - 1;
        for (b, body) in model.bodies().iter().skip(1).enumerate() {
            assert_eq!(monitor.subsystem_name(b), format!("body {}", body.name));
        }
        for (j, joint) in model.joints().iter().enumerate() {
            assert_eq!(
                monitor.subsystem_name(bodies + j),
                format!("joint {}", joint.name)
            );
        }
    }

    #[test]
    fn assumptions_name_the_parameter_and_the_gain() {
        let robot = robot();
        let mut s = settings(&robot);
        s.bounds.upper_fraction = 0.9;
        s.gains[1].k_joint = 0.0;
        s.gains[2].k_body[4] = 0.0;
        let controller = VdcController::new(robot.clone(), s.clone(), waves(&robot)).unwrap();
        let r = StabilityMonitor::new(&controller, &robot).report();
        assert!(!r.holds && !r.theta_in_bounds && !r.gains_positive);
        let outside = r.first_parameter_outside.clone().unwrap();
        assert_eq!(outside.name, "body torso: m");
        assert_eq!(outside.value, 3.0);
        assert!((outside.lower - 0.3).abs() < 1e-15 && (outside.upper - 2.7).abs() < 1e-15);
        assert_eq!(
            r.first_gain_not_positive.as_deref(),
            Some("joint shoulder: k_joint")
        );
        let verdict = r.verdict();
        assert!(verdict.contains("body torso: m") && verdict.contains("joint shoulder: k_joint"));
        // No step observed: residual and tolerance are both 0, and a residual at its tolerance is within it,
        // so the verdict blames the assumptions only.
        assert_eq!((r.worst_residual, r.residual_tolerance), (0.0, 0.0));
        assert!(!verdict.contains("residual"), "{verdict}");
        // Nothing to scale by: every relative figure is 0, not 0/0.
        assert_eq!((r.steps, r.worst_subsystem.as_str()), (0, ""));
        assert_eq!(
            (
                r.max_bound_change,
                r.max_step_increase,
                r.cumulative_increase
            ),
            (0.0, 0.0, 0.0)
        );
        s.gains[1].k_joint = 5.0;
        s.bounds.upper_fraction = 10.0;
        let controller = VdcController::new(robot.clone(), s.clone(), waves(&robot)).unwrap();
        let r = StabilityMonitor::new(&controller, &robot).report();
        assert!(r.theta_in_bounds && r.parameters_outside == 0);
        assert_eq!(
            r.first_gain_not_positive.as_deref(),
            Some("joint lift: k_body[4]")
        );
        assert!(!r.holds && r.boundary_closed, "{r:?}");
        // Each assumption alone fails the certificate: the parameters outside their bounds only ...
        s.gains[2].k_body[4] = 2.0;
        s.bounds.upper_fraction = 0.9;
        let controller = VdcController::new(robot.clone(), s.clone(), waves(&robot)).unwrap();
        let r = StabilityMonitor::new(&controller, &robot).report();
        assert!(!r.holds && !r.theta_in_bounds && r.gains_positive, "{r:?}");
        // ... and nothing violated yet: a run with its assumptions met holds before its first step.
        s.bounds.upper_fraction = 10.0;
        let controller = VdcController::new(robot.clone(), s, waves(&robot)).unwrap();
        let mut monitor = StabilityMonitor::new(&controller, &robot);
        assert!(monitor.report().holds, "{:?}", monitor.report());
        // A telescoping sum that misses by its tolerance is within it.
        monitor.max_closure = BOUNDARY_TOLERANCE;
        assert!(monitor.report().boundary_closed && monitor.report().holds);
        monitor.max_closure = 2.0 * BOUNDARY_TOLERANCE;
        assert!(!monitor.report().boundary_closed && !monitor.report().holds);
    }

    /// The end of a period counts only for the step it was observed for. Observed at 2Δt (from a twin
    /// controller stepped to 2Δt), then followed by steps at Δt and at 2Δt without an end of their own,
    /// it is stale: the last period closes on the state after its update, as if it had never been
    /// observed (no hold power, the same residual).
    #[test]
    fn a_stale_end_of_period_is_not_used() {
        let truth = robot();
        let dt = 1e-3;
        let (q0, qd0) = start(&truth);
        let observed = |stale: bool| {
            let new =
                || VdcController::new(truth.clone(), settings(&truth), waves(&truth)).unwrap();
            let (mut controller, mut twin) = (new(), new());
            let mut plant = Plant::new(truth.clone(), &q0, &qd0).unwrap();
            let mut monitor = StabilityMonitor::new(&controller, &truth);
            let (mut tau, held) = (vec![0.0; truth.dof()], vec![0.0; truth.dof()]);
            for k in 0..3 {
                let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
                if stale && k == 1 {
                    twin.step(0.0, &q0, &qd0, &mut tau).unwrap();
                    twin.step(2.0 * dt, &q, &qd, &mut tau).unwrap();
                    let end = |m: &mut StabilityMonitor, fed: &PlantTruth<'_>| {
                        m.observe_end_of_period(&twin, fed, &held)
                    };
                    feed(&mut plant, &mut monitor, &held, &twin, &mut |_| {}, end);
                }
                controller.step(k as f64 * dt, &q, &qd, &mut tau).unwrap();
                let start = |m: &mut StabilityMonitor, fed: &PlantTruth<'_>| {
                    m.observe(&controller, fed);
                };
                feed(
                    &mut plant,
                    &mut monitor,
                    &tau,
                    &controller,
                    &mut |_| {},
                    start,
                );
                plant.advance(&tau, dt, 2).unwrap();
            }
            monitor.report()
        };
        let (clean, stale) = (observed(false), observed(true));
        assert_eq!((clean.hold_energy, stale.hold_energy), (0.0, 0.0));
        assert_eq!(stale.integrator_energy, clean.integrator_energy);
        assert_eq!(stale.worst_residual_time, clean.worst_residual_time);
        // The stale end's gross power may be the largest seen: compare the rates, not their ratios.
        let rate = |r: &StabilityReport| r.worst_residual * r.max_gross_power;
        assert!((rate(&stale) - rate(&clean)).abs() <= 1e-12 * rate(&clean).abs());
    }

    /// At the start of a run on the trajectory (`e = 0` everywhere) `ν_total` is the parameter terms
    /// alone, `Σ_k (θ_k - θ̂_k)² / (2 ρ_k)`, written here from the controller's estimates and gains and
    /// the plant's parameters; gains other than 2 tell `2 ρ` from `2 + ρ`.
    #[test]
    fn on_the_trajectory_nu_is_the_parameter_terms() {
        let truth = robot();
        let mut settings = settings(&truth);
        for g in &mut settings.gains {
            (g.rho_body, g.rho_joint) = (3.0, 1.7);
        }
        let mut controller = VdcController::new(truth.clone(), settings, waves(&truth)).unwrap();
        let (q, qd) = start(&truth);
        let mut plant = Plant::new(truth.clone(), &q, &qd).unwrap();
        let mut tau = vec![0.0; truth.dof()];
        controller.step(0.0, &q, &qd, &mut tau).unwrap();
        let mut monitor = StabilityMonitor::new(&controller, &truth);
        let mut nu = 0.0;
        feed(
            &mut plant,
            &mut monitor,
            &tau,
            &controller,
            &mut |_| {},
            |m, fed| nu = m.observe(&controller, fed),
        );
        let estimates = controller.parameters();
        let theta = controller.layout().values(&truth);
        let expected: f64 = (0..theta.len())
            .map(|k| (theta[k] - estimates.estimate[k]).powi(2) / (2.0 * estimates.rho[k]))
            .sum();
        assert!(expected > 1e-2, "{expected}");
        assert!(
            estimates.rho.iter().all(|r| *r != 2.0),
            "{:?}",
            estimates.rho
        );
        assert!(
            (nu - expected).abs() <= 1e-12 * expected,
            "nu {nu} vs {expected}"
        );
        assert_eq!(monitor.current.kinetic, 0.0);
    }

    /// The gross power and the closure's scale of the bodies' and joints' cuts, by their definitions:
    /// `Σ_j K_j e² + k_a e_q² + 2|p_B| + |p_T| + |p_T,parent| + |hold| + |h B q̈ e_q|` and
    /// `Σ_j (|e_j| + |e_parent|)(|F_r| + |F|)`, from the snapshot and the data the monitor is handed, at
    /// the end of a period (the held torque differs from the law's) off the trajectory, with the plant's
    /// implicit friction step in force (a first period integrated).
    #[test]
    fn the_gross_power_and_the_closure_scale_by_their_definitions() {
        let truth = robot();
        let model = truth.model().clone();
        let mut controller =
            VdcController::new(truth.clone(), settings(&truth), waves(&truth)).unwrap();
        let (q0, qd0) = start(&truth);
        let q: Vec<f64> = q0.iter().map(|x| x + 0.05).collect();
        let qd: Vec<f64> = qd0.iter().map(|x| x - 0.1).collect();
        let mut plant = Plant::new(truth.clone(), &q, &qd).unwrap();
        let mut tau = vec![0.0; truth.dof()];
        controller.step(0.0, &q, &qd, &mut tau).unwrap();
        plant.advance(&tau, 1e-3, 2).unwrap();
        let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
        controller.step(1e-3, &q, &qd, &mut tau).unwrap();
        let held: Vec<f64> = tau.iter().map(|t| 0.8 * t + 0.3).collect();
        let mut monitor = StabilityMonitor::new(&controller, &truth);
        let mut seen = None;
        let mut look = |c: Corrupted<'_>| {
            seen = Some((
                c.qd.to_vec(),
                c.forces.to_vec(),
                c.velocities.to_vec(),
                c.implicit_friction.to_vec(),
            ));
        };
        feed(
            &mut plant,
            &mut monitor,
            &held,
            &controller,
            &mut look,
            |m, fed| m.observe_end_of_period(&controller, fed, &held),
        );
        let (qd, forces, velocities, implicit) = seen.unwrap();
        let snap = controller.snapshot();
        let gains = &controller.settings().gains;
        let (mut gross, mut scale) = (0.0, 0.0);
        for (j, joint) in model.joints().iter().enumerate() {
            let (c, p) = (joint.child_body, joint.parent_body);
            let e = snap.velocities_r[c] - velocities[c];
            let e_parent = snap.velocities_r[p] - velocities[p];
            let e_q = snap.qd_r[j] - qd[j];
            let force_error = snap.forces_r[c] - forces[c];
            let compiled = &model.compiled_joints()[j];
            let p_bottom = e.dot(&force_error);
            let p_top = p_bottom - e_q * compiled.project(&force_error);
            let p_parent = joint
                .placement
                .velocity_to_child(&e_parent)
                .dot(&compiled.motion_at(q[j]).force_to_parent(&force_error));
            let body: f64 = (0..6).map(|r| gains[j].k_body[r] * e[r] * e[r]).sum();
            let hold = e_q * (snap.tau[j] - held[j]);
            gross += body
                + gains[j].k_joint * e_q * e_q
                + 2.0 * p_bottom.abs()
                + p_top.abs()
                + p_parent.abs()
                + hold.abs()
                + (e_q * implicit[j]).abs();
            scale += (e.norm() + e_parent.norm()) * (snap.forces_r[c].norm() + forces[c].norm());
            assert!(hold.abs() > 1e-4 && (e_q * implicit[j]).abs() > 0.0, "{j}");
        }
        let end = &monitor.end;
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * (x.abs() + y.abs());
        assert!(close(end.gross, gross), "{} vs {gross}", end.gross);
        assert!(
            close(end.closure_scale, scale),
            "{} vs {scale}",
            end.closure_scale
        );
    }

    /// A free-floating base (zero gravity): the arms move it, the controller's filtered acceleration
    /// estimate lags the true one, and the error enters each body's balance as a known input whose
    /// integral the report gives — the trapezoid of its definition `-e_bᵀ M_b δ_b`, with `δ_b` the
    /// estimate's error carried to the body here. It enters the kinetic rate and the bound alike (the
    /// true `d/dt V_r` is the controller's less `δ_b`), so the residual stays rounding.
    #[test]
    fn a_free_floating_base_s_estimate_is_a_known_input() {
        let (report, trace) = run_with(1000.0, settings(&robot()), None, None, true, true, |_| {});
        assert!(report.holds, "{}", report.verdict());
        // Measured: 3.6e-11 (body torso), the projection's term of an adaptive run.
        assert!(report.worst_residual < 1e-10, "{report:?}");
        assert!(trace.estimate_energy.abs() > 1e-6, "{trace:?}");
        assert!(
            (report.base_estimate_energy - trace.estimate_energy).abs()
                <= 1e-12 * trace.estimate_energy.abs(),
            "{} vs {}",
            report.base_estimate_energy,
            trace.estimate_energy
        );
    }

    /// A base position or angle that starts at 0 and swings: `a sin(ω t)`.
    #[derive(Debug, Clone, Copy)]
    struct Swing(f64, f64);

    impl JointTrajectory for Swing {
        fn evaluate(&self, t: f64) -> DesiredState {
            let (a, w) = (self.0, self.1);
            let (s, c) = (w * t).sin_cos();
            DesiredState {
                position: a * s,
                velocity: a * w * c,
                acceleration: -a * w * w * s,
            }
        }
    }

    /// A free-flying base is one more subsystem: the flows of its children's cuts leave its bound
    /// (without them its residual is of the order of the arms' power), and the thrusters' flow is a
    /// driven cut of the base and a boundary term of the whole (the two must cancel in the closure).
    #[test]
    fn a_free_flying_base_balances_its_children_and_its_thrusters() {
        use crate::floating::BaseState;
        use crate::simulation::{SimulationSettings, Simulator};
        use crate::trajectory::RpyPoseTrajectory;
        use vdc_graph::Transform;
        let truth = robot();
        let mut controller =
            VdcController::new(truth.clone(), settings(&truth), waves(&truth)).unwrap();
        let swing = |a, w| Box::new(Swing(a, w)) as Box<dyn JointTrajectory>;
        let path = RpyPoseTrajectory::new(
            [swing(0.1, 2.0), swing(-0.05, 3.0), swing(0.08, 1.5)],
            [swing(0.1, 2.5), swing(0.05, 1.0), swing(-0.1, 2.0)],
        );
        let parameters = controller.layout().parameterization().len();
        let gains = crate::controller::BaseGains {
            lambda: 5.0,
            k_body: [60.0, 60.0, 60.0, 6.0, 6.0, 6.0],
            rho: vec![2.0; parameters],
        };
        controller.set_free_flying(Box::new(path), gains).unwrap();
        let (q, qd) = start(&truth);
        let base = BaseState {
            pose: Transform::identity(),
            velocity: SpatialVector::zeros(),
        };
        let mut plant = Plant::new(truth.clone(), &q, &qd)
            .unwrap()
            .with_floating_base(&base)
            .unwrap();
        let timing = SimulationSettings {
            duration: 0.3,
            control_rate: 1000.0,
            certify: true,
            ..SimulationSettings::default()
        };
        let mut simulator = Simulator::new(&mut plant, &mut controller, &timing).unwrap();
        let mut thrust: f64 = 0.0;
        while simulator
            .step_period(&mut |r| {
                if let Some(w) = r.controller.base_wrench() {
                    thrust = thrust.max(w.norm());
                }
            })
            .unwrap()
        {}
        let report = simulator.finish().stability.unwrap();
        eprintln!("{}\n{report:?}", report.verdict());
        assert!(thrust > 1.0, "{thrust}");
        assert!(report.hold_energy.abs() > 0.0);
        assert!(report.holds, "{}", report.verdict());
        // Measured: 3.6e-15 (body torso), rounding.
        assert!(report.worst_residual < 1e-13, "{report:?}");
        assert!(report.boundary_closed, "{}", report.boundary_mismatch);
    }

    /// The environment's flow at a loaded body, `p = eᵀ(W - W_known)`, by its definition: a driving cut of
    /// the body (its bound loses `p`), `|p|` in the gross power and `|e| (|W| + |W_known|)` in the
    /// closure's scale. One step off the trajectory, the same snapshot and state fed three times: with
    /// no load in view, with the load the controller is not told of, and with it told.
    #[test]
    fn the_environment_enters_the_balance_by_its_definition() {
        let truth = robot();
        let model = truth.model().clone();
        let payload =
            ExternalLoad::weight(&model, "tool", 0.5, [0.0; 3], [0.0, 0.0, -9.81]).unwrap();
        let arm = model.joints()[1].child_body;
        let mut controller =
            VdcController::new(truth.clone(), settings(&truth), waves(&truth)).unwrap();
        let (q0, qd0) = start(&truth);
        let q: Vec<f64> = q0.iter().map(|x| x + 0.05).collect();
        let qd: Vec<f64> = qd0.iter().map(|x| x - 0.1).collect();
        let mut plant = Plant::new(truth.clone(), &q, &qd).unwrap();
        plant.add_load(payload).unwrap();
        let mut tau = vec![0.0; truth.dof()];
        controller.step(0.0, &q, &qd, &mut tau).unwrap();
        let mut balance = |controller: &VdcController, shown: bool| {
            let mut monitor = StabilityMonitor::new(controller, &truth);
            let (mut wrench, mut velocity) = (SpatialVector::zeros(), SpatialVector::zeros());
            let mut look = |c: Corrupted<'_>| {
                (wrench, velocity) = (c.external[arm], c.velocities[arm]);
                if !shown {
                    c.external.clear();
                }
            };
            let observe = |m: &mut StabilityMonitor, fed: &PlantTruth<'_>| {
                m.observe(controller, fed);
            };
            feed(
                &mut plant,
                &mut monitor,
                &tau,
                controller,
                &mut look,
                observe,
            );
            (monitor.current.clone(), wrench, velocity)
        };
        controller.clear_known_loads();
        let (bare, _, _) = balance(&controller, false);
        let (unknown, w, v) = balance(&controller, true);
        controller.add_known_load(payload).unwrap();
        let (known, _, _) = balance(&controller, true);
        let e = controller.snapshot().velocities_r[arm] - v;
        let p = e.dot(&w);
        assert!(w.norm() > 1.0 && p.abs() > 1e-3, "{w:?} {e:?}");
        let close = |x: f64, y: f64| x.is_finite() && (x - y).abs() <= 1e-12 * (x.abs() + y.abs());
        for b in 0..bare.bound.len() {
            let expected = bare.bound[b] - if b == arm - 1 { p } else { 0.0 };
            assert!(
                close(unknown.bound[b], expected),
                "{b}: {unknown:?} {bare:?} {p}"
            );
        }
        assert!(
            close(unknown.gross, bare.gross + p.abs()),
            "{unknown:?} {bare:?}"
        );
        let scale = e.norm() * w.norm();
        assert!(close(unknown.closure_scale, bare.closure_scale + scale));
        // Told of it, the controller's known wrench is the true one: no flow, twice the scale.
        assert!(close(known.closure_scale, bare.closure_scale + 2.0 * scale));
    }
}

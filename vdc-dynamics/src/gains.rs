//! Gains from the model and the control rate: the one rule behind every default gain of the controller
//! (the scenario's and the library's), and the check of the sampled velocity loop that goes with it.
//!
//! # The rule
//!
//! Every velocity gain is an inertia times a bandwidth, so that `gain / inertia` — what decides how fast
//! the error decays and whether the sampled loop holds — is the same on a 30 g finger and a 20 kg torso:
//!
//! - joint `j`: `k_a = joint_bandwidth · D_j`, with `D_j = S_jᵀ I^A_j S_j + I_m` the joint's effective
//!   inertia at the initial configuration: the articulated-body inertia about its axis (what the joint's
//!   own effort accelerates with the joints outboard free) plus its rotor inertia, computed in O(n) by the
//!   tip-to-root pass of the articulated-body algorithm ([`effective_joint_inertias`]);
//! - body `b`: `K_b = body_bandwidth · diag(M_A)` (mass for the linear entries, moments of inertia about
//!   the body frame's origin for the angular ones), each entry at least [`BODY_GAIN_FLOOR_RATIO`] times
//!   the robot's largest entry of its kind ([`body_gains`]): a point mass on an axis has no moment about
//!   it, a massless link none at all, and the theorem needs every entry of `K` positive;
//! - `λ = min(lambda, control_rate / 50)`: the position loop sits well inside the velocity loop and far
//!   below the sampled-loop limit `2 · control_rate`;
//! - the sampled-loop guard: the velocity feedback acts on the joint velocities at the rate
//!   `a = λ_max(M⁻¹ D)` (see [`check_velocity_loop`]); if the bandwidth gains give `a` above
//!   `loop_fraction · control_rate`, every one of them is scaled down by the same factor to meet it. The
//!   defaults therefore never exceed the limit, whatever the robot's geometry.
//! - adaptation: each parameter's ρ makes its estimate converge at `adaptation_bandwidth` in the
//!   linearised error dynamics `M ë + K ė + ρ Y Yᵀ e = 0`, i.e. `ρ_γ = β² M / |Y_γ|²` with the
//!   regressor's size taken from gravity (`a_g = max(|g|, 1 m/s²)`) and the body's radius of gyration
//!   `L = sqrt(tr I_O / 2m)`: `ρ = β² m / a_g²` for the mass, `β² m L² / a_g²` for the first moments,
//!   `β² m L⁴ / a_g²` for the second moments. When the desired motion is known (a scenario), each body's
//!   regressor is sized by the larger of `a_g` and its largest acceleration along that motion
//!   ([`motion_accelerations`], [`adaptation_gains_for_motion`]): a body whirled far faster than gravity
//!   accelerates it would otherwise adapt beyond the sampled loop's limit. A joint's rotor inertia, Coulomb and viscous parameters get
//!   `ρ₀ / (λ v)²`, `ρ₀` and `ρ₀ / v²` (regressor sizes `λ v`, 1 and `v` for a 0.1 rad error,
//!   `v = 0.1 rad · λ`) with `ρ₀ = β² D_j + β (b_j + k_c,j / v)`: a joint whose friction dominates its
//!   inertia (1 N·m on a 30 g finger) is damped by it, and its estimates must move in proportion to that
//!   damping to converge at β. The rule is scale-free: halving every length or mass leaves each
//!   estimate's relative rate unchanged.
//!
//! # Joints that move no inertia
//!
//! A joint whose effective inertia is zero (a massless sensor frame, a link of mass 0 with zero inertia,
//! a wheel whose mass sits on its axis) has no defined acceleration. [`armature_floors`] gives every such
//! joint a rotor inertia (armature) of `ARMATURE_FLOOR_RATIO · max_j D_j`; the scenario applies it to the
//! plant and to the controller's model alike, and says so. Its gains then follow from that floor, so it
//! is neither a division by zero nor a loop faster than the rest.

use vdc_graph::kinematics::{BodyMotion, BodyVisitor, JointRates, Root, forward_pass};
use vdc_graph::propagation::back_propagate_forces;
use vdc_graph::spatial::{SpatialVector, Transform};

use crate::actuator::Actuator;
use crate::controller::{ControllerSettings, JointGains, Parameterization};
use crate::error::DynamicsError;
use crate::forward_dynamics::{effective_joint_inertias as articulated_inertias, forward_dynamics};
use crate::inverse_dynamics::DynamicsWorkspace;
use crate::parameters::ParameterLayout;
use crate::rigid_body::RigidBodyInertia;
use crate::robot::Robot;

/// A joint moving less than this fraction of the robot's largest effective inertia gets an armature of
/// that size ([`armature_floors`]). Far below any real actuator (a 30 g finger moves ~1e-6 of a humanoid
/// torso's inertia), far above round-off.
pub const ARMATURE_FLOOR_RATIO: f64 = 1e-8;

/// The knobs of the gain rule (module documentation). Every field has a default that works on any
/// robot; the bandwidths are upper bounds that the sampled-loop guard may lower.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainRule {
    /// Joint bandwidth (1/s): `k_a = joint_bandwidth · D_j`. Default 20.
    pub joint_bandwidth: f64,
    /// Body bandwidth (1/s): `K = body_bandwidth · diag(M_A)`. Default 20.
    pub body_bandwidth: f64,
    /// λ (1/s) of the required joint rate, capped at `control_rate / 50`. Default 10.
    pub lambda: f64,
    /// Adaptation bandwidth β (1/s) of the scale-free ρ rule. Default 60: on the seven robots of the
    /// repository, adaptive from half the true parameters, the worst tail error was 8.5e-3 rad at 30,
    /// 3.8e-3 at 60, 3.0e-3 at 100, and the estimates oscillated (2-3e-2) at 300.
    pub adaptation_bandwidth: f64,
    /// The bandwidth gains are scaled down until the velocity loop acts at most at this fraction of the
    /// control rate (the sampled loop diverges at 2). Default 0.25.
    pub loop_fraction: f64,
}

/// Joint and body bandwidths 20/s, λ at most 10/s (and at most a fiftieth of the control rate),
/// adaptation bandwidth 60/s, and the velocity loop kept below a quarter of the control rate.
impl Default for GainRule {
    fn default() -> Self {
        Self {
            joint_bandwidth: 20.0,
            body_bandwidth: 20.0,
            lambda: 10.0,
            adaptation_bandwidth: 60.0,
            loop_fraction: 0.25,
        }
    }
}

impl GainRule {
    fn validate(&self) -> Result<(), DynamicsError> {
        let fields = [
            ("joint_bandwidth", self.joint_bandwidth),
            ("body_bandwidth", self.body_bandwidth),
            ("lambda", self.lambda),
            ("adaptation_bandwidth", self.adaptation_bandwidth),
            ("loop_fraction", self.loop_fraction),
        ];
        for (what, value) in fields {
            let ok = value.is_finite()
                && if what == "lambda" || what == "loop_fraction" {
                    value > 0.0
                } else {
                    value >= 0.0
                };
            if !ok {
                return Err(DynamicsError::InvalidParameter {
                    what: what.to_string(),
                    message: format!(
                        "{value} must be finite and non-negative (lambda and loop_fraction positive)"
                    ),
                });
            }
        }
        Ok(())
    }
}

/// What [`derive_gains`] produced, with the quantities it derived them from.
#[derive(Debug, Clone)]
pub struct ModelGains {
    /// The controller settings: gains per joint and per-parameter adaptation gains.
    pub settings: ControllerSettings,
    /// `D_j` per joint at the configuration used (rotor inertia included), kg·m² or kg.
    pub effective_inertias: Vec<f64>,
    /// The factor (≤ 1) the sampled-loop guard applied to the bandwidth gains.
    pub scale: f64,
    /// The velocity loop with the derived gains.
    pub loop_check: LoopCheck,
}

/// The effective inertia `D_j` of every joint at `q`, rotor inertia included (O(n); see
/// [`crate::forward_dynamics::effective_joint_inertias`]).
pub fn effective_joint_inertias(robot: &Robot, q: &[f64]) -> Result<Vec<f64>, DynamicsError> {
    let mut ws = DynamicsWorkspace::new(robot);
    let mut out = vec![0.0; robot.dof()];
    articulated_inertias(robot, &mut ws, q, &mut out)?;
    Ok(out)
}

/// The armature each joint needs on top of its rotor inertia so that its effective inertia at `q` is at
/// least `ARMATURE_FLOOR_RATIO · max_j D_j` (0 for every joint that already moves that much). An error
/// when the whole robot moves no inertia at all.
pub fn armature_floors(robot: &Robot, q: &[f64]) -> Result<Vec<f64>, DynamicsError> {
    let d = effective_joint_inertias(robot, q)?;
    let largest = d.iter().fold(0.0f64, |m, x| m.max(*x));
    if robot.dof() > 0 && !(largest > 0.0 && largest.is_finite()) {
        return Err(DynamicsError::InvalidParameter {
            what: format!("robot '{}'", robot.model().name()),
            message: "no joint moves any inertia (every link has mass 0): give the links inertial data or the joints a rotor_inertia".to_string(),
        });
    }
    let floor = ARMATURE_FLOOR_RATIO * largest;
    Ok(d.iter().map(|x| (floor - x).max(0.0)).collect())
}

/// `robot` with [`armature_floors`] added to its actuators' rotor inertias; also returns the joints that
/// got one, with the armature added.
pub fn with_armature_floors(
    robot: Robot,
    q: &[f64],
) -> Result<(Robot, Vec<(String, f64)>), DynamicsError> {
    let floors = armature_floors(&robot, q)?;
    let mut robot = robot;
    let mut raised = Vec::new();
    for (j, extra) in floors.iter().enumerate() {
        if *extra > 0.0 {
            let name = robot.model().joints()[j].name.clone();
            let actuator = Actuator {
                rotor_inertia: robot.actuators()[j].rotor_inertia + extra,
                ..robot.actuators()[j]
            };
            robot = robot.with_actuator(&name, actuator)?;
            raised.push((name, *extra));
        }
    }
    Ok((robot, raised))
}

/// A derived body gain entry is at least this fraction of the robot's largest entry of its kind (mass,
/// or moment of inertia about a body frame's origin), times the bandwidth. Like
/// [`ARMATURE_FLOOR_RATIO`]: far below any body that has inertia in that direction, so it changes no
/// gain that the inertia defines, and positive, which the stability theorem needs (`Q = K > 0`).
pub const BODY_GAIN_FLOOR_RATIO: f64 = 1e-8;

/// The floors of `diag(M_A)` for the body gain rule, `[linear (kg), angular (kg·m²)]`:
/// [`BODY_GAIN_FLOOR_RATIO`] times the largest mass and the largest moment of inertia about a body
/// frame's origin among `bodies`. A kind no body has (every body massless, or every body a point mass
/// at its frame's origin) takes the other kind's floor, and `fallback` when neither exists — the
/// scale of whatever else the robot moves (its largest rotor inertia), so that the floor is positive
/// on any robot that has some inertia.
pub fn body_inertia_floors<'a>(
    bodies: impl IntoIterator<Item = &'a RigidBodyInertia>,
    fallback: f64,
) -> [f64; 2] {
    let (mut linear, mut angular) = (0.0f64, 0.0f64);
    for inertia in bodies {
        let m = inertia.matrix();
        linear = linear.max(m[(0, 0)]);
        angular = angular.max(m[(3, 3)]).max(m[(4, 4)]).max(m[(5, 5)]);
    }
    let largest = |own: f64, other: f64| {
        if own > 0.0 {
            own
        } else if other > 0.0 {
            other
        } else {
            fallback.max(0.0)
        }
    };
    [
        BODY_GAIN_FLOOR_RATIO * largest(linear, angular),
        BODY_GAIN_FLOOR_RATIO * largest(angular, linear),
    ]
}

/// The body gain `K = bandwidth · max(diag(M_A), floor)`, with `floors` from [`body_inertia_floors`]
/// (linear entries, angular entries).
pub fn body_gain(inertia: &RigidBodyInertia, bandwidth: f64, floors: [f64; 2]) -> [f64; 6] {
    let m = inertia.matrix();
    std::array::from_fn(|i| bandwidth * m[(i, i)].max(floors[i / 3]))
}

/// Every body's gain by the rule (module documentation), in joint order: `bandwidth · diag(M_A)` with
/// each entry floored at [`BODY_GAIN_FLOOR_RATIO`] of the robot's largest of its kind.
pub fn body_gains(robot: &Robot, bandwidth: f64) -> Vec<[f64; 6]> {
    let bodies = &robot.inertias()[1..];
    let rotor = robot
        .actuators()
        .iter()
        .fold(0.0f64, |m, a| m.max(a.rotor_inertia));
    let floors = body_inertia_floors(bodies, rotor);
    bodies
        .iter()
        .map(|inertia| body_gain(inertia, bandwidth, floors))
        .collect()
}

/// The controller settings the rule gives for `robot` started at `q0` and controlled at `control_rate`
/// (Hz): the defaults of the scenario and of [`ControllerSettings::from_model`]. The robot's joints must
/// all move some inertia at `q0` (see [`with_armature_floors`]).
pub fn derive_gains(
    robot: &Robot,
    q0: &[f64],
    control_rate: f64,
    rule: &GainRule,
) -> Result<ModelGains, DynamicsError> {
    rule.validate()?;
    if !(control_rate.is_finite() && control_rate > 0.0) {
        return Err(DynamicsError::InvalidParameter {
            what: "control_rate".to_string(),
            message: format!("{control_rate} Hz must be positive and finite"),
        });
    }
    let d = effective_joint_inertias(robot, q0)?;
    let lambda = rule.lambda.min(control_rate / 50.0);
    let gains: Vec<JointGains> = d
        .iter()
        .zip(body_gains(robot, rule.body_bandwidth))
        .map(|(dj, k_body)| JointGains {
            lambda,
            k_joint: rule.joint_bandwidth * dj,
            k_body,
            rho_body: 0.0,
            rho_joint: 0.0,
        })
        .collect();
    let mut settings = ControllerSettings {
        gains,
        ..ControllerSettings::uniform(0, JointGains::default())
    };
    let mut loop_check = check_velocity_loop(robot, &settings, q0)?;
    let limit = rule.loop_fraction * control_rate;
    let mut scale = 1.0;
    if loop_check.rate > limit {
        scale = limit / loop_check.rate;
        for g in &mut settings.gains {
            g.k_joint *= scale;
            g.k_body.iter_mut().for_each(|k| *k *= scale);
        }
        loop_check.rate *= scale;
    }
    settings.adaptation_gains = Some(adaptation_gains(
        robot,
        &d,
        lambda,
        rule.adaptation_bandwidth,
        settings.parameterization,
        settings.viscous,
    ));
    Ok(ModelGains {
        settings,
        effective_inertias: d,
        scale,
        loop_check,
    })
}

/// The scale-free adaptation gains (module documentation), one per controller parameter in the order of
/// [`crate::VdcController::parameters`]: the body parameters of every body, then the actuator
/// parameters (`I_m`, `k_c` (, `b`)) of every joint. The regressor's size is gravity's alone; see
/// [`adaptation_gains_for_motion`] for the desired motion's accelerations.
pub fn adaptation_gains(
    robot: &Robot,
    effective_inertias: &[f64],
    lambda: f64,
    bandwidth: f64,
    parameterization: Parameterization,
    viscous: bool,
) -> Vec<f64> {
    let rule = AdaptationRule {
        lambda,
        bandwidth,
        parameterization,
        viscous,
    };
    adaptation_gains_for_motion(robot, effective_inertias, &rule, None)
}

/// The choices of the adaptation rule that are not the robot's: λ, β and the parameter layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptationRule {
    /// λ (1/s) of the required joint rate: sets the joint regressor's size for a 0.1 rad error.
    pub lambda: f64,
    /// Adaptation bandwidth β (1/s).
    pub bandwidth: f64,
    /// The body parameters adapted.
    pub parameterization: Parameterization,
    /// Whether a viscous coefficient is adapted per joint.
    pub viscous: bool,
}

/// [`adaptation_gains`] with each body's regressor sized by the larger of gravity and
/// `motion_accelerations[b]` (m/s², by body index, as [`motion_accelerations`] gives for the desired
/// motion): `ρ = β² m / a_b²` and so on. A body the trajectory whirls at 1000 m/s² (the far links of a
/// kilometre-long chain turned at its root) has a regressor a thousand times gravity's, and with
/// gravity's ρ its estimate would converge at β·1000/s — beyond any sampled loop's limit.
pub fn adaptation_gains_for_motion(
    robot: &Robot,
    effective_inertias: &[f64],
    rule: &AdaptationRule,
    motion_accelerations: Option<&[f64]>,
) -> Vec<f64> {
    let beta2 = rule.bandwidth * rule.bandwidth;
    let a_g = robot.gravity().norm().max(1.0);
    let layout = ParameterLayout::new(rule.parameterization, robot.dof(), rule.viscous);
    let mut rho = vec![0.0; layout.len()];
    for (j, inertia) in robot.inertias().iter().skip(1).enumerate() {
        let a = motion_accelerations
            .and_then(|sizes| sizes.get(j + 1))
            .map_or(a_g, |&a| if a > a_g { a } else { a_g });
        body_adaptation_gains(inertia, beta2, a, &layout, j, &mut rho);
    }
    // The joint regressor's sizes for tracking errors of 0.1 rad: rate v = 0.1 rad · λ, acceleration λ v.
    let lambda = rule.lambda;
    let v = 0.1 * lambda;
    for (j, (d, actuator)) in effective_inertias.iter().zip(robot.actuators()).enumerate() {
        // Friction damps the joint's error like a gain does: the slow root of
        // D s² + c s + ρ Y² = 0 is ρ Y² / c when c = b + k_c / v dominates, so ρ grows by β c.
        let damping = actuator.viscous + actuator.coulomb / v;
        let base = beta2 * d.max(0.0) + rule.bandwidth * damping;
        rho[layout.rotor_inertia(j)] = base / (lambda * v * lambda * v);
        rho[layout.coulomb(j)] = base;
        if let Some(i) = layout.viscous(j) {
            rho[i] = base / (v * v);
        }
    }
    rho
}

/// `L = sqrt(tr I_O / 2m)`, the body's radius of gyration about its frame origin (0 without mass).
fn radius_of_gyration(inertia: &RigidBodyInertia) -> f64 {
    let m = inertia.mass;
    if m > 0.0 {
        (inertia.inertia_origin.trace() / (2.0 * m)).max(0.0).sqrt()
    } else {
        0.0
    }
}

/// The size of every body's regressor along a desired motion, as an acceleration (m/s², by body index,
/// the root's 0): the largest over `samples` states of `|v̇ + ω × v|` (its frame origin's acceleration),
/// `L |ω̇|` and `L |ω|²` (`L` its radius of gyration), gravity left out. `desired(k, q, qd, qdd)` writes
/// the `k`-th state (`k < samples`). One forward pass per sample: linear in the robot and the samples.
pub fn motion_accelerations(
    robot: &Robot,
    samples: usize,
    mut desired: impl FnMut(usize, &mut [f64], &mut [f64], &mut [f64]),
) -> Vec<f64> {
    let model = robot.model();
    let nb = model.bodies().len();
    let n = robot.dof();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut placements = vec![Transform::identity(); nb];
    let mut velocities = vec![SpatialVector::zeros(); nb];
    let mut accelerations = vec![SpatialVector::zeros(); nb];
    let mut sizes = MotionSizes {
        radii: robot.inertias().iter().map(radius_of_gyration).collect(),
        largest: vec![0.0; nb],
    };
    let root = Root::fixed(SpatialVector::zeros());
    for k in 0..samples {
        desired(k, &mut q, &mut qd, &mut qdd);
        let rates = JointRates {
            q: &q,
            qd: &qd,
            qd_r: &qd,
            qdd_r: &qdd,
        };
        let mut motion = BodyMotion {
            placements: &mut placements,
            velocities_r: &mut velocities,
            accelerations_r: &mut accelerations,
            velocities: None,
        };
        forward_pass(model, &root, rates, &mut motion, &mut sizes);
    }
    sizes.largest
}

/// Records each body's largest regressor acceleration (see [`motion_accelerations`]).
struct MotionSizes {
    radii: Vec<f64>,
    largest: Vec<f64>,
}

impl BodyVisitor for MotionSizes {
    fn visit(&mut self, b: usize, v: &SpatialVector, _: &SpatialVector, a: &SpatialVector) {
        let (lin, ang) = (v.fixed_rows::<3>(0), v.fixed_rows::<3>(3));
        let origin = a.fixed_rows::<3>(0) + ang.cross(&lin);
        let l = self.radii[b];
        let size = origin
            .norm()
            .max(l * a.fixed_rows::<3>(3).norm())
            .max(l * ang.norm_squared());
        // A non-finite desired state says nothing about the size: it is checked where the run starts.
        if size.is_finite() && size > self.largest[b] {
            self.largest[b] = size;
        }
    }
}

/// One body's scale-free adaptation gains into `rho`'s block `j` of `layout`, its regressor sized by the
/// acceleration `a`: `ρ = β² m / a²` for the mass, times `L²` for the first moments and `L⁴` for the
/// second moments (`L` the radius of gyration).
fn body_adaptation_gains(
    inertia: &RigidBodyInertia,
    beta2: f64,
    a: f64,
    layout: &ParameterLayout,
    j: usize,
    rho: &mut [f64],
) {
    let mass = beta2 * inertia.mass.max(0.0) / (a * a);
    let l2 = radius_of_gyration(inertia).powi(2);
    rho[layout.mass(j)] = mass;
    rho[layout.first_moment(j)].fill(mass * l2);
    rho[layout.inertia(j)].fill(mass * l2 * l2);
}

/// The rule's gains for a free-flying base (the root link as one more body): λ as the joints'
/// (`min(lambda, control_rate / 50)`), `K = body_bandwidth · diag(M_A)` of the root link (floored like
/// every body's) times `scale`, the sampled-loop guard's factor of the joints' gains
/// ([`ModelGains::scale`]), and the scale-free ρ of a body with gravity's regressor size.
pub fn free_flying_gains(
    robot: &Robot,
    control_rate: f64,
    rule: &GainRule,
    parameterization: Parameterization,
    scale: f64,
) -> Result<crate::controller::BaseGains, DynamicsError> {
    rule.validate()?;
    if !(control_rate.is_finite() && control_rate > 0.0) {
        return Err(DynamicsError::InvalidParameter {
            what: "control_rate".to_string(),
            message: format!("{control_rate} Hz must be positive and finite"),
        });
    }
    let rotor = robot
        .actuators()
        .iter()
        .fold(0.0f64, |m, a| m.max(a.rotor_inertia));
    let floors = body_inertia_floors(robot.inertias(), rotor);
    let base = &robot.inertias()[0];
    let k_body = body_gain(base, rule.body_bandwidth * scale, floors);
    let a_g = robot.gravity().norm().max(1.0);
    let beta2 = rule.adaptation_bandwidth * rule.adaptation_bandwidth;
    let layout = ParameterLayout::new(parameterization, 1, false);
    let mut rho = vec![0.0; layout.per_body()];
    body_adaptation_gains(base, beta2, a_g, &layout, 0, &mut rho);
    Ok(crate::controller::BaseGains {
        lambda: rule.lambda.min(control_rate / 50.0),
        k_body,
        rho,
    })
}

impl ControllerSettings {
    /// The default gains of `robot` started at `q0` and controlled at `control_rate` Hz: the rule of
    /// [`crate::gains`] with [`GainRule::default`] (joint and body bandwidths 20/s, λ = 10/s, adaptation
    /// bandwidth 60/s, velocity loop at most a quarter of the control rate). The scenario's defaults are
    /// the same function.
    ///
    /// ```
    /// use vdc_dynamics::{ControllerSettings, Robot};
    /// use vdc_graph::{Inertial, JointSpec, RobotBuilder};
    ///
    /// let model = RobotBuilder::new("arm")
    ///     .link("base")
    ///     .body("link", Inertial::solid_box(2.0, [0.0; 3], [0.1, 0.1, 0.1]))
    ///     .revolute("j", "base", "link", JointSpec::new())
    ///     .build()?;
    /// let robot = Robot::new(model);
    /// let settings = ControllerSettings::from_model(&robot, &[0.0], 1000.0)?;
    /// // k_a = 20/s · I_zz, with I_zz = 2 kg · (0.1² + 0.1²) m² / 12.
    /// assert!((settings.gains[0].k_joint - 20.0 * 2.0 * 0.02 / 12.0).abs() < 1e-12);
    /// assert!((settings.gains[0].k_body[0] - 40.0).abs() < 1e-12); // 20/s · 2 kg
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_model(
        robot: &Robot,
        q0: &[f64],
        control_rate: f64,
    ) -> Result<ControllerSettings, DynamicsError> {
        Ok(derive_gains(robot, q0, control_rate, &GainRule::default())?.settings)
    }
}

/// How fast the velocity feedback acts, and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopCheck {
    /// `a = λ_max(M⁻¹ D)` (1/s): the sampled loop is stable for `a Δt < 2` and well damped for `a Δt < 1`.
    pub rate: f64,
    /// The joint whose `k_a` contributes most to the fastest mode (`None` when the body gains dominate).
    pub limiting_joint: Option<usize>,
    /// The body (index) whose `K` contributes most to the fastest mode (`None` when a joint gain dominates).
    pub limiting_body: Option<usize>,
}

impl LoopCheck {
    /// One sentence naming what limits the loop and what would be safe at `control_rate` (Hz): the gain
    /// of the limiting joint or body scaled to act at the control rate (`a Δt = 1`).
    pub fn advice(
        &self,
        robot: &Robot,
        settings: &ControllerSettings,
        control_rate: f64,
    ) -> String {
        let factor = if self.rate > 0.0 {
            control_rate / self.rate
        } else {
            1.0
        };
        let model = robot.model();
        let element = match (self.limiting_joint, self.limiting_body) {
            (Some(j), _) => format!(
                "k_joint of joint '{}' ({:.3e}; safe below {:.3e})",
                model.joints()[j].name,
                settings.gains[j].k_joint,
                settings.gains[j].k_joint * factor
            ),
            (None, Some(b)) => {
                let j = b - 1;
                let largest = settings.gains[j]
                    .k_body
                    .iter()
                    .fold(0.0f64, |m, x| m.max(*x));
                format!(
                    "k_body of link '{}' (driven by joint '{}'; largest entry {:.3e}, safe below {:.3e})",
                    model.bodies()[b].name,
                    model.joints()[j].name,
                    largest,
                    largest * factor
                )
            }
            (None, None) => "no gain".to_string(),
        };
        let factor = if factor >= 0.01 {
            format!("{factor:.2}")
        } else {
            format!("{factor:.1e}")
        };
        format!(
            "limited by the {element}; scale every velocity gain by {factor} or raise control_rate to {:.0} Hz",
            self.rate
        )
    }
}

/// The rate `a = λ_max(M(q)⁻¹ D(q))` (1/s) at which the velocity-error feedback acts, with the gain that
/// dominates it.
///
/// The velocity-error terms of the VDC law — `K (V_r - V)` on every body and `k_a (q̇_r - q̇)` on every
/// joint — act on the joint velocities as the damping `D = Σ_b J_bᵀ K_b J_b + diag(k_a)`. Held over one
/// control period `Δt` against the mass matrix `M` (rotor inertias included), the velocity error evolves
/// as `e ← (I - Δt M⁻¹ D) e`, which diverges once `a Δt > 2`.
///
/// Linear in the robot's size: power iteration on `M⁻¹ D`, each product being one O(n) pass for `D x`
/// (body velocities out, body forces back) and one articulated-body solve for `M⁻¹ y`, at most 200
/// iterations. The dominant mode's largest share of `xᵀ D x` names the joint or body.
pub fn check_velocity_loop(
    robot: &Robot,
    settings: &ControllerSettings,
    q: &[f64],
) -> Result<LoopCheck, DynamicsError> {
    let n = robot.dof();
    robot.check_joint_values("q", q)?;
    if settings.gains.len() != n {
        return Err(DynamicsError::WrongLength {
            what: "controller gains",
            expected: n,
            found: settings.gains.len(),
        });
    }
    let none = LoopCheck {
        rate: 0.0,
        limiting_joint: None,
        limiting_body: None,
    };
    if n == 0 {
        return Ok(none);
    }
    let mut op = LoopOperator::new(robot, settings, q)?;
    // A start with a component along every mode: irregular positive entries.
    let mut x: Vec<f64> = (0..n)
        .map(|j| 1.0 + 0.5 * ((j as f64) * 1.618_034).sin())
        .collect();
    let mut y = vec![0.0; n];
    let mut z = vec![0.0; n];
    op.damping_times(&x, &mut y);
    if y.iter().all(|v| *v == 0.0) {
        return Ok(none);
    }
    let mut rate = 0.0;
    for _ in 0..200 {
        // z = M⁻¹ D x / s; Rayleigh quotient zᵀ D z / zᵀ M z with M z = D x / s = y / s. The scale
        // `s = max |y|` keeps zᵀ M z representable whatever the gains' magnitude (with gains of 1e160,
        // unscaled, it overflows and the rate would come out 0: no limit at all).
        let s = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if s == 0.0 {
            break;
        }
        y.iter_mut().for_each(|v| *v /= s);
        op.inverse_mass_times(&y, &mut z)?;
        let zmz: f64 = z.iter().zip(&y).map(|(a, b)| a * b).sum();
        let norm = zmz.abs().sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            break;
        }
        for (xi, zi) in x.iter_mut().zip(&z) {
            *xi = zi / norm;
        }
        op.damping_times(&x, &mut y);
        let next: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
        let converged = (next - rate).abs() <= 1e-6 * next.abs();
        rate = next;
        if converged {
            break;
        }
    }
    let (joint, body) = op.largest_share(&x);
    Ok(LoopCheck {
        rate: rate.max(0.0),
        limiting_joint: joint,
        limiting_body: body,
    })
}

/// [`check_velocity_loop`]'s rate alone (1/s).
pub fn velocity_loop_rate(
    robot: &Robot,
    settings: &ControllerSettings,
    q: &[f64],
) -> Result<f64, DynamicsError> {
    Ok(check_velocity_loop(robot, settings, q)?.rate)
}

/// `D x` and `M⁻¹ y` at one configuration, with their buffers.
struct LoopOperator<'a> {
    settings: &'a ControllerSettings,
    /// The robot without gravity and friction: at rest, its forward dynamics is `M⁻¹ τ`.
    inertial: Robot,
    ws: DynamicsWorkspace,
    q: Vec<f64>,
    rest: Vec<f64>,
    placements: Vec<Transform>,
    velocities: Vec<SpatialVector>,
    accelerations: Vec<SpatialVector>,
    forces: Vec<SpatialVector>,
    efforts: Vec<f64>,
}

/// The body damping forces `F_b = K_b V_b` of the velocities `V = J x`.
struct BodyDamping<'a> {
    gains: &'a [JointGains],
    forces: &'a mut [SpatialVector],
}

impl BodyVisitor for BodyDamping<'_> {
    fn visit(&mut self, b: usize, v: &SpatialVector, _: &SpatialVector, _: &SpatialVector) {
        self.forces[b] = match b.checked_sub(1) {
            Some(j) => SpatialVector::from_fn(|i, _| self.gains[j].k_body[i] * v[i]),
            None => SpatialVector::zeros(),
        };
    }
}

impl<'a> LoopOperator<'a> {
    fn new(
        robot: &Robot,
        settings: &'a ControllerSettings,
        q: &[f64],
    ) -> Result<LoopOperator<'a>, DynamicsError> {
        let model = robot.model();
        let nb = model.bodies().len();
        let n = robot.dof();
        let mut inertial = robot.clone().with_gravity([0.0; 3])?;
        for (joint, actuator) in model.joints().iter().zip(robot.actuators()) {
            let rotor_only = Actuator::with_armature(actuator.rotor_inertia);
            inertial = inertial.with_actuator(&joint.name, rotor_only)?;
        }
        Ok(LoopOperator {
            settings,
            ws: DynamicsWorkspace::new(&inertial),
            inertial,
            q: q.to_vec(),
            rest: vec![0.0; n],
            placements: vec![Transform::identity(); nb],
            velocities: vec![SpatialVector::zeros(); nb],
            accelerations: vec![SpatialVector::zeros(); nb],
            forces: vec![SpatialVector::zeros(); nb],
            efforts: vec![0.0; n],
        })
    }

    /// The body velocities `V = J x` at the operator's configuration (the forward pass at rates `x`),
    /// with `visitor` at every body.
    fn velocities_at(&mut self, x: &[f64], visitor: &mut impl BodyVisitor) {
        let rates = JointRates {
            q: &self.q,
            qd: x,
            qd_r: x,
            qdd_r: &self.rest,
        };
        let mut motion = BodyMotion {
            placements: &mut self.placements,
            velocities_r: &mut self.velocities,
            accelerations_r: &mut self.accelerations,
            velocities: None,
        };
        let root = Root::fixed(SpatialVector::zeros());
        forward_pass(self.inertial.model(), &root, rates, &mut motion, visitor);
    }

    /// `y = D x = Σ_b J_bᵀ K_b J_b x + diag(k_a) x`: the forward pass at rates `x`, the body damping
    /// forces `K_b V_b`, the backward pass.
    fn damping_times(&mut self, x: &[f64], y: &mut [f64]) {
        let mut forces = std::mem::take(&mut self.forces);
        let mut damping = BodyDamping {
            gains: &self.settings.gains,
            forces: &mut forces,
        };
        self.velocities_at(x, &mut damping);
        self.forces = forces;
        let model = self.inertial.model();
        back_propagate_forces(model, &self.placements, &mut self.forces, &mut self.efforts);
        for (j, out) in y.iter_mut().enumerate() {
            *out = self.efforts[j] + self.settings.gains[j].k_joint * x[j];
        }
    }

    /// `z = M⁻¹ y` (the forward dynamics at rest without gravity).
    fn inverse_mass_times(&mut self, y: &[f64], z: &mut [f64]) -> Result<(), DynamicsError> {
        forward_dynamics(&self.inertial, &mut self.ws, &self.q, &self.rest, y, z)
    }

    /// The joint gain or the body gain with the largest share of `xᵀ D x`; of equal shares the first,
    /// bodies before joints, each in model order.
    fn largest_share(&mut self, x: &[f64]) -> (Option<usize>, Option<usize>) {
        self.velocities_at(x, &mut ());
        let mut best = (0.0, None, None);
        for (b, v) in self.velocities.iter().enumerate().skip(1) {
            let k = &self.settings.gains[b - 1].k_body;
            let share: f64 = (0..6).map(|i| k[i] * v[i] * v[i]).sum();
            if share > best.0 {
                best = (share, None, Some(b));
            }
        }
        for (j, g) in self.settings.gains.iter().enumerate() {
            let share = g.k_joint * x[j] * x[j];
            if share > best.0 {
                best = (share, Some(j), None);
            }
        }
        (best.1, best.2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inverse_dynamics::mass_matrix;
    use nalgebra::Matrix6xX;
    use nalgebra::{DMatrix, SymmetricEigen, Vector3};
    use vdc_graph::{Inertial, JacobianFrame, JointSpec, KinematicsWorkspace, Model, RobotBuilder};

    fn rod_robot() -> Robot {
        rod_of_mass(2.0)
    }

    /// A rod of `mass` kg with moments 0.1, 0.5, 0.5 kg·m² about its frame, turning about z.
    fn rod_of_mass(mass: f64) -> Robot {
        let urdf = format!(
            r#"<robot name="r"><link name="base"/>
          <link name="rod"><inertial><mass value="{mass}"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial></link>
          <joint name="j" type="continuous"><parent link="base"/><child link="rod"/><axis xyz="0 0 1"/></joint></robot>"#
        );
        Robot::new(Model::from_urdf_str(&urdf, "<string>").unwrap())
            .with_actuators(Actuator::with_armature(1.5))
            .unwrap()
    }

    #[test]
    fn one_joint_rate_is_gain_over_inertia() {
        // A rod turning about z through its mass centre: M = I_zz + I_m, D = K_ωz + k_a.
        let robot = rod_robot();
        let gains = JointGains {
            k_joint: 4.0,
            k_body: [100.0, 100.0, 100.0, 100.0, 100.0, 6.0],
            ..JointGains::default()
        };
        let settings = ControllerSettings::uniform(1, gains);
        let check = check_velocity_loop(&robot, &settings, &[0.3]).unwrap();
        assert!((check.rate - 10.0 / 2.0).abs() < 1e-12, "{check:?}");
        assert_eq!(check.limiting_body, Some(1));
    }

    /// A branched tree with light and heavy links, offset mass centres and mixed axes.
    fn tree() -> Robot {
        let body = |m: f64, c: [f64; 3], s: [f64; 3]| Inertial::solid_box(m, c, s);
        let model = RobotBuilder::new("tree")
            .link("base")
            .body("torso", body(20.0, [0.0, 0.0, 0.2], [0.3, 0.3, 0.5]))
            .body("upper", body(2.0, [0.15, 0.0, 0.0], [0.3, 0.05, 0.05]))
            .body("fore", body(1.0, [0.1, 0.0, 0.0], [0.2, 0.04, 0.04]))
            .body("finger", body(0.03, [0.01, 0.0, 0.0], [0.02, 0.01, 0.01]))
            .body("other", body(1.5, [0.0, 0.1, 0.0], [0.05, 0.2, 0.05]))
            .revolute("yaw", "base", "torso", JointSpec::new())
            .revolute(
                "shoulder",
                "torso",
                "upper",
                JointSpec::new().xyz([0.0, 0.2, 0.4]).axis([0.0, 1.0, 0.0]),
            )
            .revolute(
                "elbow",
                "upper",
                "fore",
                JointSpec::new().xyz([0.3, 0.0, 0.0]).axis([0.0, 0.6, 0.8]),
            )
            .revolute(
                "finger",
                "fore",
                "finger",
                JointSpec::new().xyz([0.2, 0.0, 0.0]).axis([1.0, 0.0, 0.0]),
            )
            .prismatic(
                "slide",
                "torso",
                "other",
                JointSpec::new().xyz([0.0, -0.2, 0.3]).axis([0.0, 0.0, 1.0]),
            )
            .build()
            .unwrap();
        Robot::new(model)
            .with_actuators(Actuator::with_armature(1e-4))
            .unwrap()
    }

    /// `D = Σ_b J_bᵀ K_b J_b + diag(k_a)` written out from each body's geometric Jacobian in its own
    /// frame (`vdc_graph`'s frame Jacobian, which shares no code with the passes).
    fn dense_damping(robot: &Robot, settings: &ControllerSettings, q: &[f64]) -> DMatrix<f64> {
        let model = robot.model();
        let n = robot.dof();
        let mut kinematics = KinematicsWorkspace::new(model);
        kinematics.update(model, q).unwrap();
        let mut d = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            n,
            settings.gains.iter().map(|g| g.k_joint),
        ));
        let mut jacobian = Matrix6xX::zeros(n);
        for (b, body) in model.bodies().iter().enumerate().skip(1) {
            let frame = model.frame_index(&body.name).unwrap();
            kinematics
                .frame_jacobian(model, frame, JacobianFrame::Local, &mut jacobian)
                .unwrap();
            let k = nalgebra::Matrix6::from_diagonal(&nalgebra::Vector6::from_column_slice(
                &settings.gains[b - 1].k_body,
            ));
            d += jacobian.transpose() * k * &jacobian;
        }
        d
    }

    /// Uneven gains, so that every entry of `K` and `k_a` counts: `k_body` entry `i` of joint `j`'s body
    /// `(1 + i)(1 + j)`, `k_a` of joint `j` `0.5 + j`.
    fn uneven_gains(n: usize) -> ControllerSettings {
        let mut settings = ControllerSettings::uniform(n, JointGains::default());
        for (j, g) in settings.gains.iter_mut().enumerate() {
            g.k_joint = 0.5 + j as f64;
            g.k_body = std::array::from_fn(|i| ((1 + i) * (1 + j)) as f64);
        }
        settings
    }

    /// The operator `D x` against the dense `D` from the Jacobians, column by column; the power
    /// iteration's rate against the dense generalized eigenvalue `λ_max(L⁻¹ D L⁻ᵀ)` with `M = L Lᵀ` from
    /// the inverse dynamics (Newton–Euler, not the articulated-body solve the iteration uses).
    #[test]
    fn power_iteration_matches_the_dense_eigenvalue() {
        let robot = tree();
        let q = [0.3, -0.5, 0.8, 0.2, 0.1];
        let n = robot.dof();
        for settings in [
            ControllerSettings::from_model(&robot, &q, 1000.0).unwrap(),
            uneven_gains(n),
        ] {
            let check = check_velocity_loop(&robot, &settings, &q).unwrap();
            let d = dense_damping(&robot, &settings, &q);
            let mut op = LoopOperator::new(&robot, &settings, &q).unwrap();
            let (mut e, mut col) = (vec![0.0; n], vec![0.0; n]);
            for j in 0..n {
                e.fill(0.0);
                e[j] = 1.0;
                op.damping_times(&e, &mut col);
                for i in 0..n {
                    let (x, y) = (col[i], d[(i, j)]);
                    assert!(
                        (x - y).abs() <= 1e-12 * (1.0 + d.amax()),
                        "D[{i},{j}]: {x} vs {y}"
                    );
                }
            }
            let m = mass_matrix(&robot, &q).unwrap();
            let l_inv = m.cholesky().unwrap().l().try_inverse().unwrap();
            let scaled = &l_inv * d * l_inv.transpose();
            let dense = SymmetricEigen::new(scaled).eigenvalues.max();
            assert!(
                (check.rate - dense).abs() <= 1e-5 * dense,
                "{} vs {dense}",
                check.rate
            );
            assert_eq!(
                velocity_loop_rate(&robot, &settings, &q).unwrap(),
                check.rate
            );
        }
    }

    /// The rate does not depend on the gains' scale: gains 1e160 times larger give a rate 1e160 times
    /// larger (unscaled, `zᵀ M z` overflowed and the rate came out 0).
    #[test]
    fn the_loop_rate_scales_with_the_gains_whatever_their_size() {
        let robot = tree();
        let q = [0.3, -0.5, 0.8, 0.2, 0.1];
        let settings = uneven_gains(robot.dof());
        let mut huge = settings.clone();
        for g in &mut huge.gains {
            g.k_joint *= 1e160;
            g.k_body.iter_mut().for_each(|k| *k *= 1e160);
        }
        let rate = check_velocity_loop(&robot, &settings, &q).unwrap().rate;
        let scaled = check_velocity_loop(&robot, &huge, &q).unwrap().rate / 1e160;
        assert!(rate > 1.0, "{rate}");
        assert!((scaled - rate).abs() <= 1e-9 * rate, "{scaled} vs {rate}");
    }

    /// Two rods on the base, each on its own joint about z through its mass centre: `M` is diagonal,
    /// 0.5 kg·m² per joint with the rotor.
    fn two_rods() -> Robot {
        let urdf = r#"<robot name="two"><link name="base"/>
          <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.4"/></inertial></link>
          <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.4"/></inertial></link>
          <joint name="ja" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
          <joint name="jb" type="continuous"><parent link="base"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"#;
        Robot::new(Model::from_urdf_str(urdf, "<string>").unwrap())
            .with_actuators(Actuator::with_armature(0.1))
            .unwrap()
    }

    /// Two rods on the base, each on its own joint: `M` and `D` are diagonal, the rates `k_a / (I + I_m)`
    /// of the two joints 5 % apart, so the power iteration needs many products to tell them apart;
    /// its stopping rule (1e-6 between two quotients) leaves it within 1e-5 of the larger one. The one
    /// that limits it is named.
    #[test]
    fn close_rates_are_told_apart() {
        let robot = two_rods();
        // Slow and fast loops alike (the stopping rule is relative).
        for (ka, kb, limiting, scale) in [
            (0.95, 1.0, 1, 1.0),
            (1.0, 0.95, 0, 1e-4),
            (0.95, 1.0, 1, 1e4),
            (1.0, 0.95, 0, 1e7),
        ] {
            let mut settings = ControllerSettings::uniform(2, JointGains::default());
            for (g, k) in settings.gains.iter_mut().zip([ka, kb]) {
                g.k_joint = k * scale;
                g.k_body = [0.0; 6];
            }
            let check = check_velocity_loop(&robot, &settings, &[0.2, -0.4]).unwrap();
            let exact = scale / 0.5;
            assert!(
                (check.rate - exact).abs() <= 1e-5 * exact,
                "{} vs {exact}",
                check.rate
            );
            assert_eq!(check.limiting_joint, Some(limiting), "{check:?}");
            assert_eq!(check.limiting_body, None, "{check:?}");
        }
    }

    /// A joint gain against a body gain 5 % slower on the other rod, at a slow scale (1e-4 1/s): the
    /// joint is named, though the converged mode still moves the other rod a little — its body's share
    /// is `K ω²`, not a sum that grows with `|ω|`.
    #[test]
    fn the_limiting_gain_is_the_largest_share_of_the_damping() {
        let robot = two_rods();
        let mut settings = ControllerSettings::uniform(2, JointGains::default());
        for g in &mut settings.gains {
            g.k_joint = 0.0;
            g.k_body = [0.0; 6];
        }
        settings.gains[0].k_joint = 1e-4;
        settings.gains[1].k_body[5] = 0.95e-4;
        let check = check_velocity_loop(&robot, &settings, &[0.2, -0.4]).unwrap();
        assert!((check.rate - 2e-4).abs() <= 1e-5 * 2e-4, "{check:?}");
        assert_eq!(
            (check.limiting_joint, check.limiting_body),
            (Some(0), None),
            "{check:?}"
        );
        (settings.gains[0].k_joint, settings.gains[1].k_body[5]) = (0.95e-4, 1e-4);
        let check = check_velocity_loop(&robot, &settings, &[0.2, -0.4]).unwrap();
        assert_eq!(
            (check.limiting_joint, check.limiting_body),
            (None, Some(2)),
            "{check:?}"
        );
        // A tie: rod a's joint gain and its body's gain about the same axis share `k ω²` exactly, and the
        // body comes first.
        settings.gains[1].k_body[5] = 0.0;
        (settings.gains[0].k_joint, settings.gains[0].k_body[5]) = (1e-4, 1e-4);
        let check = check_velocity_loop(&robot, &settings, &[0.2, -0.4]).unwrap();
        assert_eq!(
            (check.limiting_joint, check.limiting_body),
            (None, Some(1)),
            "{check:?}"
        );
    }

    /// A point mass on its joint's axis has no moment about that axis (iCub's hip links), a massless
    /// link none at all: the rule still gives every entry of K a positive value, a floor of 1e-8 of the
    /// robot's largest of its kind, and leaves the entries the inertia defines as they were.
    #[test]
    fn every_derived_body_gain_is_positive() {
        let model = RobotBuilder::new("hip")
            .link("base")
            .body(
                "pelvis",
                Inertial::solid_box(4.0, [0.0, 0.0, 0.1], [0.3, 0.2, 0.2]),
            )
            .body("hip", Inertial::point_mass(0.754, [0.0, -0.0782, 0.0]))
            .link("sensor")
            .revolute("waist", "base", "pelvis", JointSpec::new())
            .revolute(
                "hip_pitch",
                "pelvis",
                "hip",
                JointSpec::new().axis([0.0, 1.0, 0.0]),
            )
            .revolute("tick", "hip", "sensor", JointSpec::new())
            .build()
            .unwrap();
        let robot = Robot::new(model)
            .with_actuators(Actuator::with_armature(0.01))
            .unwrap();
        let k = body_gains(&robot, 20.0);
        let m = robot.inertias()[1].matrix();
        let largest_angular = (3..6).map(|i| m[(i, i)]).fold(0.0, f64::max);
        for (b, gains) in k.iter().enumerate() {
            assert!(gains.iter().all(|x| *x > 0.0), "body {b}: {gains:?}");
        }
        // The hip's moment about y is zero: it gets the floor; its mass and other moments stay.
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(
            k[1][4],
            20.0 * BODY_GAIN_FLOOR_RATIO * largest_angular
        ));
        assert_eq!(k[1][0], 20.0 * 0.754);
        assert!((k[1][3] - 20.0 * 0.754 * 0.0782 * 0.0782).abs() < 1e-15);
        // The massless sensor: every entry at the floor of its kind.
        assert!(close(k[2][0], 20.0 * BODY_GAIN_FLOOR_RATIO * 4.0));
        assert!(close(
            k[2][5],
            20.0 * BODY_GAIN_FLOOR_RATIO * largest_angular
        ));
        // The pelvis is untouched.
        for i in 0..6 {
            assert_eq!(k[0][i], 20.0 * m[(i, i)]);
        }
        // The rule's settings and the bandwidth setter agree, and both are positive.
        let derived = derive_gains(&robot, &[0.0; 3], 1000.0, &GainRule::default()).unwrap();
        assert!(
            derived
                .settings
                .gains
                .iter()
                .all(|g| g.k_body.iter().all(|x| *x > 0.0))
        );
        let mut settings = ControllerSettings::uniform(3, JointGains::default());
        settings.set_body_bandwidth(&robot, 20.0).unwrap();
        assert_eq!(settings.gains[1].k_body, k[1]);
    }

    /// `D_j` equals `1 / (M⁻¹)_jj` for the root joint (nothing inboard), and the armature for a
    /// massless leaf; a massless leaf gets the floor and the gains stay finite.
    #[test]
    fn effective_inertias_and_floors() {
        let robot = tree();
        let q = [0.3, -0.5, 0.8, 0.2, 0.1];
        let d = effective_joint_inertias(&robot, &q).unwrap();
        let m = mass_matrix(&robot, &q).unwrap();
        let m_inv = m.clone().try_inverse().unwrap();
        assert!((d[0] - 1.0 / m_inv[(0, 0)]).abs() < 1e-10 * d[0], "{d:?}");
        // A leaf: its own inertia about its axis plus the rotor.
        let finger = &robot.inertias()[4];
        let axis = Vector3::new(1.0, 0.0, 0.0);
        let leaf = (axis.transpose() * finger.inertia_origin * axis)[0] + 1e-4;
        assert!((d[3] - leaf).abs() < 1e-14, "{} vs {leaf}", d[3]);
        for (j, dj) in d.iter().enumerate() {
            assert!(
                *dj <= m[(j, j)] * (1.0 + 1e-12),
                "D_{j} = {dj} > M_jj = {}",
                m[(j, j)]
            );
        }
        let massless = RobotBuilder::new("m")
            .link("base")
            .body(
                "arm",
                Inertial::solid_box(1.0, [0.2, 0.0, 0.0], [0.4, 0.05, 0.05]),
            )
            .link("sensor")
            .revolute("j1", "base", "arm", JointSpec::new().axis([0.0, 1.0, 0.0]))
            .revolute("j2", "arm", "sensor", JointSpec::new().xyz([0.4, 0.0, 0.0]))
            .build()
            .unwrap();
        let robot = Robot::new(massless);
        let floors = armature_floors(&robot, &[0.0, 0.0]).unwrap();
        let d = effective_joint_inertias(&robot, &[0.0, 0.0]).unwrap();
        assert_eq!(floors[0], 0.0);
        assert!(
            (floors[1] - ARMATURE_FLOOR_RATIO * d[0]).abs() < 1e-20,
            "{floors:?}"
        );
        let (robot, raised) = with_armature_floors(robot, &[0.0, 0.0]).unwrap();
        assert_eq!(raised.len(), 1);
        assert_eq!(raised[0].0, "j2");
        let settings = ControllerSettings::from_model(&robot, &[0.0, 0.0], 1000.0).unwrap();
        let check = check_velocity_loop(&robot, &settings, &[0.0, 0.0]).unwrap();
        assert!(
            check.rate.is_finite() && check.rate <= 250.0 * (1.0 + 1e-9),
            "{check:?}"
        );
        assert!(settings.gains.iter().all(|g| g.k_joint.is_finite()));
    }

    /// The defaults never exceed the loop limit, and scaling every length and mass leaves the relative
    /// adaptation rates and the loop rate unchanged.
    #[test]
    fn defaults_respect_the_loop_limit_and_scale_free() {
        let robot = tree();
        let q = [0.3, -0.5, 0.8, 0.2, 0.1];
        for rate in [100.0, 1000.0, 10_000.0] {
            let derived = derive_gains(&robot, &q, rate, &GainRule::default()).unwrap();
            let check = check_velocity_loop(&robot, &derived.settings, &q).unwrap();
            assert!(
                check.rate <= 0.25 * rate * (1.0 + 1e-6),
                "{rate}: {check:?}"
            );
            assert!(derived.settings.gains[0].lambda <= rate / 50.0);
        }
    }

    /// Two links turning about z, the second's frame `r` out along x: with joint 1 at rate ω and
    /// acceleration α and joint 2 still, the second frame's origin accelerates by `r sqrt(α² + ω⁴)`
    /// (tangential and centripetal), the first's not at all; each body turns at ω, α, giving `L α`,
    /// `L ω²`. Of two sampled states the larger sizes are kept, and they set ρ in place of gravity.
    #[test]
    fn regressors_are_sized_by_the_desired_motion() {
        let r = 3.0;
        let model = RobotBuilder::new("whirl")
            .link("base")
            .body(
                "near",
                Inertial::solid_box(2.0, [0.1, 0.0, 0.0], [0.2, 0.05, 0.05]),
            )
            .body(
                "far",
                Inertial::solid_box(1.0, [0.1, 0.0, 0.0], [0.2, 0.05, 0.05]),
            )
            .revolute("j1", "base", "near", JointSpec::new())
            .revolute("j2", "near", "far", JointSpec::new().xyz([r, 0.0, 0.0]))
            .build()
            .unwrap();
        let robot = Robot::new(model).with_gravity([0.0; 3]).unwrap();
        let states = [(2.0, 5.0), (4.0, 1.0)]; // (ω, α)
        let sizes = motion_accelerations(&robot, 2, |k, q, qd, qdd| {
            q.fill(0.0);
            qd.copy_from_slice(&[states[k].0, 0.0]);
            qdd.copy_from_slice(&[states[k].1, 0.0]);
        });
        let radius = |b: usize| radius_of_gyration(&robot.inertias()[b]);
        let expected_far = states
            .iter()
            .map(|&(w, a): &(f64, f64)| {
                (r * (a * a + w.powi(4)).sqrt())
                    .max(radius(2) * a)
                    .max(radius(2) * w * w)
            })
            .fold(0.0, f64::max);
        let expected_near = states
            .iter()
            .map(|&(w, a): &(f64, f64)| (radius(1) * a).max(radius(1) * w * w))
            .fold(0.0, f64::max);
        assert_eq!(sizes.len(), 3);
        assert_eq!(sizes[0], 0.0);
        assert!(
            (sizes[1] - expected_near).abs() < 1e-12 * expected_near,
            "{sizes:?}"
        );
        assert!(
            (sizes[2] - expected_far).abs() < 1e-12 * expected_far,
            "{sizes:?}"
        );
        // r ω² = 48 m/s² at the second state: far beyond gravity's floor of 1 m/s².
        assert!(sizes[2] > 48.0);

        let rule = AdaptationRule {
            lambda: 10.0,
            bandwidth: 60.0,
            parameterization: Parameterization::Zhu13,
            viscous: false,
        };
        let inertias = [1.0, 1.0];
        let still = adaptation_gains_for_motion(&robot, &inertias, &rule, None);
        let whirled = adaptation_gains_for_motion(&robot, &inertias, &rule, Some(&sizes));
        let layout = ParameterLayout::new(Parameterization::Zhu13, 2, false);
        for (b, size) in [(0, sizes[1]), (1, sizes[2])] {
            let ratio = whirled[layout.mass(b)] / still[layout.mass(b)];
            let expected = 1.0 / size.max(1.0).powi(2);
            assert!(
                (ratio - expected).abs() < 1e-12 * expected,
                "body {b}: {ratio}"
            );
        }
        // The joints' ρ does not depend on the bodies' motion.
        assert_eq!(
            whirled[layout.rotor_inertia(0)],
            still[layout.rotor_inertia(0)]
        );
        assert_eq!(
            still,
            adaptation_gains(
                &robot,
                &inertias,
                10.0,
                60.0,
                Parameterization::Zhu13,
                false
            )
        );
    }

    /// `rule` with one knob, by name, set to `value`.
    fn rule_with(field: &str, value: f64) -> GainRule {
        let mut rule = GainRule::default();
        match field {
            "joint_bandwidth" => rule.joint_bandwidth = value,
            "body_bandwidth" => rule.body_bandwidth = value,
            "lambda" => rule.lambda = value,
            "adaptation_bandwidth" => rule.adaptation_bandwidth = value,
            "loop_fraction" => rule.loop_fraction = value,
            _ => unreachable!("{field}"),
        }
        rule
    }

    /// A bandwidth may be zero (no feedback of that kind); λ and the loop fraction may not, and nothing
    /// may be negative or non-finite. The error names the knob, as does a bad control rate.
    #[test]
    fn the_rule_names_the_knob_it_cannot_use() {
        let robot = rod_robot();
        let derive = |rule: GainRule, rate: f64| derive_gains(&robot, &[0.0], rate, &rule);
        for field in ["joint_bandwidth", "body_bandwidth", "adaptation_bandwidth"] {
            assert!(derive(rule_with(field, 0.0), 1000.0).is_ok(), "{field}");
        }
        let fields = [
            "joint_bandwidth",
            "body_bandwidth",
            "lambda",
            "adaptation_bandwidth",
            "loop_fraction",
        ];
        for field in fields {
            let mut bad = vec![-1.0, f64::NAN, f64::INFINITY];
            if field == "lambda" || field == "loop_fraction" {
                bad.push(0.0);
            }
            for value in bad {
                let message = derive(rule_with(field, value), 1000.0)
                    .unwrap_err()
                    .to_string();
                assert!(
                    message.starts_with(&format!("{field}: {value} must be")),
                    "{message}"
                );
            }
        }
        for rate in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let message = derive(GainRule::default(), rate).unwrap_err().to_string();
            assert!(
                message.starts_with(&format!("control_rate: {rate} Hz")),
                "{message}"
            );
        }
    }

    /// Every gain is its bandwidth times the inertia it moves, λ is capped at a fiftieth of the rate, and
    /// the guard scales the bandwidth gains by `min(1, loop_fraction · rate / a)`, `a` the loop's rate
    /// with the unscaled gains, and reports the loop's rate with the scaled ones.
    #[test]
    fn derived_gains_are_bandwidth_times_inertia_within_the_loop_limit() {
        let robot = tree();
        let q = [0.3, -0.5, 0.8, 0.2, 0.1];
        let d = effective_joint_inertias(&robot, &q).unwrap();
        let k = body_gains(&robot, 20.0);
        let free = rule_with("loop_fraction", 1e12);
        let unscaled = derive_gains(&robot, &q, 1000.0, &free).unwrap();
        assert_eq!(unscaled.scale, 1.0);
        let a = unscaled.loop_check.rate;
        let close = |x: f64, y: f64, tol: f64| (x - y).abs() <= tol * y.abs();
        for rate in [20.0, 100.0, 1000.0, 10_000.0] {
            let derived = derive_gains(&robot, &q, rate, &GainRule::default()).unwrap();
            assert_eq!(derived.effective_inertias, d);
            let scale = (0.25 * rate / a).min(1.0);
            assert!(
                close(derived.scale, scale, 1e-12),
                "{rate}: {}",
                derived.scale
            );
            for (j, g) in derived.settings.gains.iter().enumerate() {
                assert_eq!(g.lambda, (rate / 50.0).min(10.0));
                assert!(
                    close(g.k_joint, scale * 20.0 * d[j], 1e-12),
                    "{rate}: {g:?}"
                );
                for i in 0..6 {
                    assert!(close(g.k_body[i], scale * k[j][i], 1e-12), "{rate}: {g:?}");
                }
                assert_eq!((g.rho_body, g.rho_joint), (0.0, 0.0));
            }
            // The reported rate against the loop's rate with the derived gains (power iterations to
            // 1e-6 each).
            let check = check_velocity_loop(&robot, &derived.settings, &q).unwrap();
            assert!(
                close(derived.loop_check.rate, check.rate, 1e-5),
                "{rate}: {check:?}"
            );
            assert!(close(derived.loop_check.rate, a.min(0.25 * rate), 1e-5));
        }
        // The slowest rate is scaled, the fastest is not.
        assert!(0.25 * 20.0 < a && a < 0.25 * 10_000.0, "{a}");
    }

    /// The ρ rule by hand on a rod (3 kg, tr I_O = 1.1 kg·m², so L² = 1.1 / (2 · 3) m²) with friction:
    /// β = 60/s, λ = 4/s, so v = 0.1 · 4 = 0.4 and the damping `b + k_c / v` = 0.2 + 0.5 / 0.4.
    #[test]
    fn adaptation_gains_by_hand() {
        let actuator = Actuator {
            rotor_inertia: 1.5,
            coulomb: 0.5,
            viscous: 0.2,
            coulomb_smoothing: 0.01,
        };
        let robot = rod_of_mass(3.0).with_actuators(actuator).unwrap();
        let d = 2.0; // I_zz 0.5 + rotor 1.5
        let (beta2, l2) = (3600.0, 1.1 / 6.0);
        let layout = ParameterLayout::new(Parameterization::Zhu13, 1, true);
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs();
        for (gravity, a_g) in [([0.0, 0.0, -9.81], 9.81), ([0.0, 0.3, 0.4], 1.0)] {
            let robot = robot.clone().with_gravity(gravity).unwrap();
            let rho = adaptation_gains(&robot, &[d], 4.0, 60.0, Parameterization::Zhu13, true);
            assert_eq!(rho.len(), layout.len());
            let mass = beta2 * 3.0 / (a_g * a_g);
            assert!(close(rho[layout.mass(0)], mass), "{rho:?}");
            for i in layout.first_moment(0) {
                assert!(close(rho[i], mass * l2), "{rho:?}");
            }
            for i in layout.inertia(0) {
                assert!(close(rho[i], mass * l2 * l2), "{rho:?}");
            }
            // Regressor sizes λ v = 1.6 rad/s² (rotor inertia), 1 (Coulomb), v = 0.4 rad/s (viscous).
            let base = beta2 * d + 60.0 * (0.2 + 0.5 / 0.4);
            assert!(
                close(rho[layout.rotor_inertia(0)], base / (1.6 * 1.6)),
                "{rho:?}"
            );
            assert!(close(rho[layout.coulomb(0)], base), "{rho:?}");
            assert!(
                close(rho[layout.viscous(0).unwrap()], base / (0.4 * 0.4)),
                "{rho:?}"
            );
        }
        // A massless link, even with moments, adapts nothing of its own; its joint's rates follow its
        // armature alone.
        let spinner = Inertial {
            mass: 0.0,
            inertia: nalgebra::Matrix3::from_diagonal(&Vector3::new(0.2, 0.2, 0.3)),
            ..Inertial::zero()
        };
        let massless = RobotBuilder::new("m")
            .link("base")
            .body("spinner", spinner)
            .revolute("j", "base", "spinner", JointSpec::new())
            .build()
            .unwrap();
        let robot = Robot::new(massless)
            .with_actuators(Actuator::with_armature(0.2))
            .unwrap();
        let rho = adaptation_gains(&robot, &[0.2], 4.0, 60.0, Parameterization::Zhu13, false);
        let layout = ParameterLayout::new(Parameterization::Zhu13, 1, false);
        assert!(layout.body(0).all(|i| rho[i] == 0.0), "{rho:?}");
        assert!(close(rho[layout.coulomb(0)], beta2 * 0.2), "{rho:?}");
    }

    /// The floors of the body gains when a kind of inertia is missing from the whole robot.
    #[test]
    fn body_floors_fall_back_to_the_other_kind_then_to_the_rotor() {
        let inertia = |i: Inertial| RigidBodyInertia::new(&i);
        let r = BODY_GAIN_FLOOR_RATIO;
        // Point masses at their frames' origins: no moment anywhere, the mass sets both floors.
        let points = [
            inertia(Inertial::point_mass(2.0, [0.0; 3])),
            inertia(Inertial::point_mass(0.5, [0.0; 3])),
        ];
        assert_eq!(body_inertia_floors(&points, 7.0), [r * 2.0, r * 2.0]);
        // Moments without mass: the largest moment sets both.
        let spinning = inertia(Inertial {
            mass: 0.0,
            inertia: nalgebra::Matrix3::from_diagonal(&Vector3::new(0.1, 0.3, 0.2)),
            ..Inertial::zero()
        });
        assert_eq!(body_inertia_floors([&spinning], 7.0), [r * 0.3, r * 0.3]);
        // Nothing at all: the fallback, never negative.
        let nothing = [inertia(Inertial::zero())];
        assert_eq!(body_inertia_floors(&nothing, 7.0), [r * 7.0, r * 7.0]);
        assert_eq!(body_inertia_floors(&nothing, -1.0), [0.0, 0.0]);
        // Both kinds present: each its own.
        let rod = inertia(Inertial::solid_box(2.0, [0.0; 3], [0.6, 0.1, 0.1]));
        let m = rod.matrix();
        assert_eq!(body_inertia_floors([&rod], 7.0), [r * 2.0, r * m[(4, 4)]]);
    }

    /// A robot that moves no inertia at all is an error naming it; a robot without joints needs no
    /// armature; a raised joint carries its armature in its actuator.
    #[test]
    fn armature_floors_of_robots_that_move_nothing() {
        let ghost = RobotBuilder::new("ghost")
            .link("base")
            .link("shadow")
            .revolute("j", "base", "shadow", JointSpec::new())
            .build()
            .unwrap();
        let message = armature_floors(&Robot::new(ghost), &[0.0])
            .unwrap_err()
            .to_string();
        assert!(
            message.starts_with("robot 'ghost': no joint moves any inertia"),
            "{message}"
        );
        let bare = RobotBuilder::new("bare").link("base").build().unwrap();
        assert_eq!(
            armature_floors(&Robot::new(bare), &[]).unwrap(),
            Vec::<f64>::new()
        );
        let model = RobotBuilder::new("m")
            .link("base")
            .body(
                "arm",
                Inertial::solid_box(1.0, [0.2, 0.0, 0.0], [0.4, 0.05, 0.05]),
            )
            .link("sensor")
            .revolute("j1", "base", "arm", JointSpec::new().axis([0.0, 1.0, 0.0]))
            .revolute("j2", "arm", "sensor", JointSpec::new().xyz([0.4, 0.0, 0.0]))
            .build()
            .unwrap();
        let robot = Robot::new(model)
            .with_actuators(Actuator::with_armature(1e-12))
            .unwrap();
        let (raised_robot, raised) = with_armature_floors(robot.clone(), &[0.0, 0.0]).unwrap();
        assert_eq!(raised.len(), 1);
        assert_eq!(raised_robot.actuators()[0].rotor_inertia, 1e-12);
        let extra = raised[0].1;
        assert!(extra > 0.0);
        assert_eq!(raised_robot.actuators()[1].rotor_inertia, 1e-12 + extra);
        let d = effective_joint_inertias(&raised_robot, &[0.0, 0.0]).unwrap();
        assert!(
            (d[1] - ARMATURE_FLOOR_RATIO * d[0]).abs() <= 1e-12 * d[1],
            "{d:?}"
        );
    }

    /// The advice names the limiting gain and the factor to the control rate (`a Δt = 1`), by hand.
    #[test]
    fn advice_names_the_gain_and_the_factor() {
        let robot = rod_robot();
        let gains = JointGains {
            k_joint: 8.0,
            k_body: [100.0, 100.0, 100.0, 100.0, 100.0, 2.0],
            ..JointGains::default()
        };
        let settings = ControllerSettings::uniform(1, gains);
        let joint = LoopCheck {
            rate: 4.0,
            limiting_joint: Some(0),
            limiting_body: None,
        };
        assert_eq!(
            joint.advice(&robot, &settings, 1000.0),
            "limited by the k_joint of joint 'j' (8.000e0; safe below 2.000e3); \
             scale every velocity gain by 250.00 or raise control_rate to 4 Hz"
        );
        let body = LoopCheck {
            limiting_joint: None,
            limiting_body: Some(1),
            ..joint
        };
        assert_eq!(
            body.advice(&robot, &settings, 0.04),
            "limited by the k_body of link 'rod' (driven by joint 'j'; largest entry 1.000e2, \
             safe below 1.000e0); scale every velocity gain by 0.01 or raise control_rate to 4 Hz"
        );
        assert!(
            body.advice(&robot, &settings, 0.02)
                .contains("scale every velocity gain by 5.0e-3 or")
        );
        let none = LoopCheck {
            rate: 0.0,
            limiting_joint: None,
            limiting_body: None,
        };
        assert_eq!(
            none.advice(&robot, &settings, 1000.0),
            "limited by the no gain; scale every velocity gain by 1.00 or raise control_rate to 0 Hz"
        );
        // The loop itself: the rod's joint gain has the larger share here (8 against K_ωz = 2), and
        // the rate is (8 + 2) / (I_zz + I_m) = 10 / 2.
        let check = check_velocity_loop(&robot, &settings, &[0.3]).unwrap();
        assert!((check.rate - 5.0).abs() < 1e-12, "{check:?}");
        assert_eq!((check.limiting_joint, check.limiting_body), (Some(0), None));
    }

    /// Gains of the wrong length are an error naming them; no gain at all is a loop at rate 0.
    #[test]
    fn the_loop_check_of_wrong_or_zero_gains() {
        let robot = rod_robot();
        let two = ControllerSettings::uniform(2, JointGains::default());
        let message = check_velocity_loop(&robot, &two, &[0.0])
            .unwrap_err()
            .to_string();
        assert_eq!(
            message,
            "controller gains: expected 1 values (one per movable joint), got 2"
        );
        let zero = JointGains {
            k_joint: 0.0,
            k_body: [0.0; 6],
            ..JointGains::default()
        };
        let check =
            check_velocity_loop(&robot, &ControllerSettings::uniform(1, zero), &[0.0]).unwrap();
        assert_eq!(
            check,
            LoopCheck {
                rate: 0.0,
                limiting_joint: None,
                limiting_body: None
            }
        );
    }
}

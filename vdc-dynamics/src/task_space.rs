//! Required joint motion from tasks in space (theory note §3.2, Cartesian form): a frame follows a
//! [`TaskTrajectory`], and the joints of the chain from the root to it get the required rates whose
//! forward pass reproduces the required twist of the frame.
//!
//! Per step, for a task on frame {E} with world position `p`, rotation `R` and Jacobian `J` (6 × k, the
//! chain's k joints, world-aligned, rows `[v; ω]`):
//!
//! ```text
//! e_p = p_d − p,   e_o = log(R_d Rᵀ)            (rotation vector: an error on SO(3), no Euler angles)
//! w   = [v_d + λ e_p;  ω_d + λ e_o]              (the required twist of {E})
//! A   = J Jᵀ + μ² I                              (μ: the damping, 0 away from singularities)
//! z   = k_n (q_rest − q)                         (posture: acts in the null space of J)
//! q̇_r = z + Jᵀ A⁻¹ (w − J z)
//! ```
//!
//! Undamped and of full row rank, `J q̇_r = w` holds exactly, so the forward pass reproduces the required
//! twist at the frame; with more joints than rows `z` moves the chain only in the null space of `J`. The
//! VDC stability argument needs `d/dt V_r` to be the true derivative of `V_r`, so `q̈_r` is the exact time
//! derivative of that formula, written with the analytic `J̇` (never a difference quotient):
//!
//! ```text
//! ẇ   = [a_d + λ (v_d − v);  ω̇_d + λ J_l⁻¹(e_o) (ω_d − R_d Rᵀ ω)]     (v, ω = J q̇, measured)
//! x   = A⁻¹ (w − J z),   ẋ = A⁻¹ (ẇ − J̇ z − J ż − Ȧ x),   Ȧ = J̇ Jᵀ + J J̇ᵀ + d(μ²)/dt I
//! q̈_r = ż + J̇ᵀ x + Jᵀ ẋ,   ż = −k_n q̇
//! ```
//!
//! with `J_l⁻¹` the inverse left Jacobian of SO(3) (`d/dt log E = J_l⁻¹ ω_E` for `Ė = [ω_E]× E`, and
//! `ω_E = ω_d − E ω` for `E = R_d Rᵀ`).
//!
//! **Damping** (damped least squares near singular configurations): with `σ²` the smallest eigenvalue
//! of `J Jᵀ` (the smallest singular value squared) and `ε` the [`TaskSettings::singular_threshold`],
//! `μ² = μ_max² (1 − σ²/ε²)²` while `σ < ε`, else 0 — continuous with its first derivative at `σ = ε`,
//! and `d(μ²)/dt = −2 μ_max² (1 − σ²/ε²) (d σ²/dt)/ε²` with `d σ²/dt = uᵀ (J̇ Jᵀ + J J̇ᵀ) u` for the
//! eigenvector `u` of `σ²`. At a singular configuration the rates along the lost direction stay below
//! `|w|/(2 μ_max)`.
//!
//! **Rows**: a task may follow only some of the six rows of the world twist ([`TaskSettings::axes`];
//! a position-only task keeps the three rows of `v`, a planar one `x, y` and the rotation about `z`).
//! The unselected rows of `J`, `J̇`, `w` and `ẇ` are zero and those of `J Jᵀ` get a unit diagonal, so
//! that `A` stays invertible and `x` is zero there: the formulas above then hold for the selected rows
//! alone, and the task's dimension is the number of rows selected.

use nalgebra::{
    Cholesky, DVector, Matrix3, Matrix6, Matrix6xX, Rotation3, SymmetricEigen, UnitQuaternion,
    Vector3, Vector6,
};
use vdc_graph::{JointKind, KinematicsWorkspace, Model, Transform};

use crate::error::DynamicsError;
use crate::trajectory::{DesiredState, TaskState, TaskTrajectory};

/// Gains and options of one task.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskSettings {
    /// λ (1/s): bandwidth of the pose error in the required twist, `w = V_d + λ e`.
    pub lambda: f64,
    /// Track the orientation too (a 6-D task); `false`: the position of the origin only (3-D).
    pub orientation: bool,
    /// Which rows of the world twist `[v_x, v_y, v_z, ω_x, ω_y, ω_z]` the task follows (all by default;
    /// the angular rows count only with [`TaskSettings::orientation`]). A planar arm moving in the world
    /// x–y plane follows `[true, true, false, false, false, true]`: `x`, `y` and the rotation about `z`.
    /// At least one row must be selected.
    pub axes: [bool; 6],
    /// ε: the smallest singular value of `J` (mixed units: m per rad for the position rows) below which
    /// damping enters. Must be below 1.
    pub singular_threshold: f64,
    /// μ_max: the damping at an exactly singular configuration.
    pub max_damping: f64,
    /// k_n (1/s): rate of the posture term toward the rest configuration, in the null space of `J`.
    pub posture_gain: f64,
}

/// λ = 10/s, a 6-D task, damping from σ_min < ε = 0.04 up to μ_max = 0.04, posture gain 1/s.
impl Default for TaskSettings {
    fn default() -> Self {
        TaskSettings {
            lambda: 10.0,
            orientation: true,
            axes: [true; 6],
            singular_threshold: 0.04,
            max_damping: 0.04,
            posture_gain: 1.0,
        }
    }
}

impl TaskSettings {
    /// The rows of the world twist the task follows: [`TaskSettings::axes`], without the angular ones
    /// when [`TaskSettings::orientation`] is off.
    pub fn rows(&self) -> [bool; 6] {
        std::array::from_fn(|r| self.axes[r] && (r < 3 || self.orientation))
    }

    /// Whether the task follows any row of the orientation.
    pub fn follows_orientation(&self) -> bool {
        self.rows()[3..].iter().any(|&r| r)
    }
}

/// What a task's last control step found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskStatus {
    /// The desired pose and its derivatives.
    pub desired: TaskState,
    /// The frame's measured world pose `^I T_E`.
    pub pose: Transform,
    /// `e_p = p_d − p` (m, world axes), in the rows the task follows (zero in the others).
    pub position_error: Vector3<f64>,
    /// `e_o = log(R_d Rᵀ)` (rad, world axes), in the rows the task follows (zero in the others: all of
    /// it for a position-only task).
    pub orientation_error: Vector3<f64>,
    /// `sqrt(det(J Jᵀ))` over the task's rows: the product of the singular values of `J`.
    pub manipulability: f64,
    /// σ_min, the smallest singular value of `J` over the task's rows, which the damping follows (at most
    /// 1 for a task of fewer than six rows: its unused rows count as singular values of 1).
    pub smallest_singular_value: f64,
    /// The damping μ used (0 away from singular configurations).
    pub damping: f64,
}

impl Default for TaskStatus {
    fn default() -> Self {
        TaskStatus {
            desired: TaskState::default(),
            pose: Transform::identity(),
            position_error: Vector3::zeros(),
            orientation_error: Vector3::zeros(),
            manipulability: 0.0,
            smallest_singular_value: 0.0,
            damping: 0.0,
        }
    }
}

/// One frame following a [`TaskTrajectory`] with the joints of the chain from the root to it.
#[derive(Debug)]
pub struct Task {
    name: String,
    frame: usize,
    joints: Vec<usize>,
    trajectory: Box<dyn TaskTrajectory>,
    settings: TaskSettings,
    rest: Vec<f64>,
    /// Whether [`Task::set_rest`] chose the rest configuration (else the start is taken).
    rest_given: bool,
    status: TaskStatus,
    chain: ChainBuffers,
}

/// Per chain joint and per task, preallocated so that a step allocates nothing.
#[derive(Debug, Clone)]
struct ChainBuffers {
    jac: Matrix6xX<f64>,
    jac_dot: Matrix6xX<f64>,
    /// Per chain joint: world axis, origin, origin velocity and angular velocity of the body it drives.
    axis: Vec<Vector3<f64>>,
    origin: Vec<Vector3<f64>>,
    origin_rate: Vec<Vector3<f64>>,
    omega: Vec<Vector3<f64>>,
    qd: DVector<f64>,
    z: DVector<f64>,
    zd: DVector<f64>,
    jt_x: DVector<f64>,
    jdt_x: DVector<f64>,
    jt_xd: DVector<f64>,
}

impl ChainBuffers {
    fn new(k: usize) -> ChainBuffers {
        ChainBuffers {
            jac: Matrix6xX::zeros(k),
            jac_dot: Matrix6xX::zeros(k),
            axis: vec![Vector3::zeros(); k],
            origin: vec![Vector3::zeros(); k],
            origin_rate: vec![Vector3::zeros(); k],
            omega: vec![Vector3::zeros(); k],
            qd: DVector::zeros(k),
            z: DVector::zeros(k),
            zd: DVector::zeros(k),
            jt_x: DVector::zeros(k),
            jdt_x: DVector::zeros(k),
            jt_xd: DVector::zeros(k),
        }
    }
}

/// The frame's measured motion: pose, origin velocity and angular velocity (world).
struct FrameMotion {
    pose: Transform,
    velocity: Vector3<f64>,
    omega: Vector3<f64>,
}

impl Task {
    /// A task named `name` for the link frame `frame` of `model`, driven by the joints from the root to
    /// it. Errors: an unknown link, a link no joint moves, settings out of range.
    pub fn new(
        model: &Model,
        name: &str,
        frame: &str,
        trajectory: Box<dyn TaskTrajectory>,
        settings: TaskSettings,
    ) -> Result<Task, DynamicsError> {
        let index = model.frame_index(frame)?;
        check_settings(name, &settings)?;
        let mut joints = Vec::new();
        let mut body = model.frames()[index].body;
        // Up the tree from the frame's body to the root: the joints that move the frame.
        while body != 0 {
            let j = body - 1;
            joints.push(j);
            body = model.joints()[j].parent_body;
        }
        joints.reverse();
        if joints.is_empty() {
            return Err(DynamicsError::InvalidParameter {
                what: format!("task '{name}'"),
                message: format!("link '{frame}' is on the root body: no joint moves it"),
            });
        }
        let k = joints.len();
        Ok(Task {
            name: name.to_string(),
            frame: index,
            rest: vec![0.0; k],
            rest_given: false,
            chain: ChainBuffers::new(k),
            joints,
            trajectory,
            settings,
            status: TaskStatus::default(),
        })
    }

    /// The task's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Index into [`Model::frames`] of the frame that follows the task.
    pub fn frame(&self) -> usize {
        self.frame
    }

    /// The joints the task drives, root to frame (model indices).
    pub fn joints(&self) -> &[usize] {
        &self.joints
    }

    /// The task's gains and options.
    pub fn settings(&self) -> &TaskSettings {
        &self.settings
    }

    /// What the last control step found (the start, before the first step).
    pub fn status(&self) -> &TaskStatus {
        &self.status
    }

    /// The rest configuration of the chain's joints (in [`Task::joints`] order) the posture term pulls
    /// toward; the start configuration unless set by [`Task::set_rest`] (before or after the task is
    /// added to a controller).
    pub fn rest(&self) -> &[f64] {
        &self.rest
    }

    /// Sets the rest configuration (one value per joint of [`Task::joints`], finite).
    pub fn set_rest(&mut self, rest: &[f64]) -> Result<(), DynamicsError> {
        if rest.len() != self.rest.len() || rest.iter().any(|x| !x.is_finite()) {
            return Err(DynamicsError::InvalidParameter {
                what: format!("task '{}': rest configuration", self.name),
                message: format!(
                    "needs {} finite values, one per joint of the chain, got {rest:?}",
                    self.rest.len()
                ),
            });
        }
        self.rest.copy_from_slice(rest);
        self.rest_given = true;
        Ok(())
    }

    /// Anchors the task at the start `q0` (model order): the trajectory is told the frame's pose, and
    /// the rest configuration becomes the chain's start unless one was given.
    pub(crate) fn start(&mut self, model: &Model, kinematics: &KinematicsWorkspace, q0: &[f64]) {
        let pose = kinematics.frame_pose(model, self.frame).unwrap_or_default();
        self.trajectory.start_at(&pose);
        if !self.rest_given {
            for (r, &j) in self.rest.iter_mut().zip(&self.joints) {
                *r = q0[j];
            }
        }
        self.status.pose = pose;
        self.status.desired = self.trajectory.evaluate(0.0);
    }

    /// The required rates and accelerations of the chain's joints at `(t, q, q̇)`, written into `qd_r`
    /// and `qdd_r` (model order); `kinematics` is at `q`. The desired state of each chain joint becomes
    /// `(q, q̇_r, q̈_r)`: a task-driven joint has no desired position of its own.
    pub(crate) fn required_rates(
        &mut self,
        model: &Model,
        kinematics: &KinematicsWorkspace,
        t: f64,
        qd: &[f64],
        out: JointOutputs<'_>,
    ) -> Result<(), DynamicsError> {
        let desired = self.trajectory.evaluate(t);
        if !desired.is_finite() {
            return Err(DynamicsError::InvalidParameter {
                what: format!("task '{}'", self.name),
                message: format!("the desired pose or its derivatives at t = {t} s are not finite"),
            });
        }
        for (k, &j) in self.joints.iter().enumerate() {
            self.chain.qd[k] = qd[j];
        }
        let frame = self.chain_jacobians(model, kinematics);
        let (w, w_dot) = self.required_twist(&desired, &frame);
        self.status.desired = desired;
        self.status.pose = frame.pose;
        self.solve(w, w_dot, out)
    }

    /// Fills `J` and `J̇` of the chain (world-aligned, rows `[v; ω]`) from the world poses and the
    /// measured rates, and returns the frame's motion. Along the chain, with `c` the body a joint drives
    /// and `p` its parent: `ṗ_c = ṗ_p + ω_p × (p_c − p_p) (+ a q̇ prismatic)`, `ω_c = ω_p (+ z q̇
    /// revolute)`; then per column, with `ż = ω_c × z`:
    ///
    /// ```text
    /// revolute:  J = [z × (p − p_c); z]   J̇ = [ż × (p − p_c) + z × (ṗ − ṗ_c); ż]
    /// prismatic: J = [z; 0]               J̇ = [ż; 0]
    /// ```
    fn chain_jacobians(&mut self, model: &Model, kinematics: &KinematicsWorkspace) -> FrameMotion {
        let world = kinematics.body_poses();
        let c = &mut self.chain;
        let mut origin = world[0].translation;
        let mut rate = Vector3::<f64>::zeros();
        let mut omega = Vector3::<f64>::zeros();
        for (k, &j) in self.joints.iter().enumerate() {
            let joint = &model.joints()[j];
            let at = &world[joint.child_body];
            let axis = at.rotation * joint.axis;
            rate += omega.cross(&(at.translation - origin));
            if joint.kind == JointKind::Prismatic {
                rate += axis * c.qd[k];
            } else {
                omega += axis * c.qd[k];
            }
            origin = at.translation;
            (c.axis[k], c.origin[k], c.origin_rate[k], c.omega[k]) = (axis, origin, rate, omega);
        }
        let link = &model.frames()[self.frame];
        let pose = world[link.body].compose(&link.placement);
        let velocity = rate + omega.cross(&(pose.translation - origin));
        let rows = self.settings.rows();
        for (k, &j) in self.joints.iter().enumerate() {
            let (z, z_dot) = (c.axis[k], c.omega[k].cross(&c.axis[k]));
            let (column, column_dot) = if model.joints()[j].kind == JointKind::Prismatic {
                ([z, Vector3::zeros()], [z_dot, Vector3::zeros()])
            } else {
                let arm = pose.translation - c.origin[k];
                let arm_rate = velocity - c.origin_rate[k];
                (
                    [z.cross(&arm), z],
                    [z_dot.cross(&arm) + z.cross(&arm_rate), z_dot],
                )
            };
            // Unselected rows stay zero (as the buffers were made).
            for r in (0..6).filter(|&r| rows[r]) {
                c.jac[(r, k)] = column[r / 3][r % 3];
                c.jac_dot[(r, k)] = column_dot[r / 3][r % 3];
            }
        }
        FrameMotion {
            pose,
            velocity,
            omega,
        }
    }

    /// The required twist `w` of the frame and its exact time derivative `ẇ` (see the module's
    /// documentation), zero in the rows the task does not follow; records the pose errors there.
    fn required_twist(&mut self, d: &TaskState, m: &FrameMotion) -> (Vector6<f64>, Vector6<f64>) {
        let lambda = self.settings.lambda;
        let rows = self.settings.rows();
        let e_p = d.position - m.pose.translation;
        let v = d.velocity + e_p * lambda;
        let v_dot = d.acceleration + (d.velocity - m.velocity) * lambda;
        let (mut w, mut w_dot) = (Vector6::zeros(), Vector6::zeros());
        w.fixed_rows_mut::<3>(0).copy_from(&v);
        w_dot.fixed_rows_mut::<3>(0).copy_from(&v_dot);
        self.status.position_error = e_p;
        self.status.orientation_error = Vector3::zeros();
        if self.settings.follows_orientation() {
            let e = d.rotation * m.pose.rotation.transpose();
            let e_o = rotation_vector(&e);
            let e_o_dot = inverse_left_jacobian(&e_o, &(d.angular_velocity - e * m.omega));
            w.fixed_rows_mut::<3>(3)
                .copy_from(&(d.angular_velocity + e_o * lambda));
            w_dot
                .fixed_rows_mut::<3>(3)
                .copy_from(&(d.angular_acceleration + e_o_dot * lambda));
            self.status.orientation_error = e_o;
        }
        for r in (0..6).filter(|&r| !rows[r]) {
            w[r] = 0.0;
            w_dot[r] = 0.0;
            if r < 3 {
                self.status.position_error[r] = 0.0;
            } else {
                self.status.orientation_error[r - 3] = 0.0;
            }
        }
        (w, w_dot)
    }

    /// `q̇_r` and its exact derivative `q̈_r` from `w` and `ẇ` by damped least squares with the posture
    /// term (module documentation), written into the chain's joints of `out`.
    fn solve(
        &mut self,
        w: Vector6<f64>,
        w_dot: Vector6<f64>,
        out: JointOutputs<'_>,
    ) -> Result<(), DynamicsError> {
        let c = &mut self.chain;
        // J Jᵀ = Σ_k J_k J_kᵀ over the columns.
        let mut gram = Matrix6::zeros();
        for k in 0..c.jac.ncols() {
            gram.ger(1.0, &c.jac.column(k), &c.jac.column(k), 1.0);
        }
        // Unselected rows of J are zero; a unit diagonal there keeps A invertible and leaves x zero.
        let rows = self.settings.rows();
        for r in (0..6).filter(|&r| !rows[r]) {
            gram[(r, r)] = 1.0;
        }
        let damping = damping(&gram, &c.jac, &c.jac_dot, &self.settings).ok_or_else(|| {
            DynamicsError::InvalidParameter {
                what: format!("task '{}'", self.name),
                message: "the eigenvalues of J Jᵀ did not converge".to_string(),
            }
        })?;
        let mut a = gram;
        for r in 0..6 {
            a[(r, r)] += damping.mu2;
        }
        let Some(chol) = Cholesky::new(a) else {
            return Err(DynamicsError::InvalidParameter {
                what: format!("task '{}'", self.name),
                message: "J Jᵀ is singular and the damping is 0: give a positive max_damping"
                    .to_string(),
            });
        };
        let k_n = self.settings.posture_gain;
        for (k, &j) in self.joints.iter().enumerate() {
            c.z[k] = k_n * (self.rest[k] - out.q[j]);
            c.zd[k] = -k_n * c.qd[k];
        }
        // x = A⁻¹ (w − J z), then ẋ = A⁻¹ (ẇ − J̇ z − J ż − Ȧ x) with Ȧ x = J̇ (Jᵀ x) + J (J̇ᵀ x) + d(μ²)/dt x.
        let x = chol.solve(&(w - &c.jac * &c.z));
        c.jt_x.gemv_tr(1.0, &c.jac, &x, 0.0);
        c.jdt_x.gemv_tr(1.0, &c.jac_dot, &x, 0.0);
        let a_dot_x = &c.jac_dot * &c.jt_x + &c.jac * &c.jdt_x + x * damping.mu2_rate;
        let x_dot = chol.solve(&(w_dot - &c.jac_dot * &c.z - &c.jac * &c.zd - a_dot_x));
        c.jt_xd.gemv_tr(1.0, &c.jac, &x_dot, 0.0);
        for (k, &j) in self.joints.iter().enumerate() {
            out.qd_r[j] = c.z[k] + c.jt_x[k];
            out.qdd_r[j] = c.zd[k] + c.jdt_x[k] + c.jt_xd[k];
            out.desired[j] = DesiredState {
                position: out.q[j],
                velocity: out.qd_r[j],
                acceleration: out.qdd_r[j],
            };
        }
        self.status.manipulability = damping.manipulability;
        self.status.smallest_singular_value = damping.sigma2.sqrt();
        self.status.damping = damping.mu2.sqrt();
        Ok(())
    }
}

/// Where a task writes its joints' required motion (model order), and the measured positions.
pub(crate) struct JointOutputs<'a> {
    pub(crate) q: &'a [f64],
    pub(crate) qd_r: &'a mut [f64],
    pub(crate) qdd_r: &'a mut [f64],
    pub(crate) desired: &'a mut [DesiredState],
}

/// The damping of one step and what it was chosen from.
struct Damping {
    mu2: f64,
    mu2_rate: f64,
    manipulability: f64,
    sigma2: f64,
}

/// `μ²` and `d(μ²)/dt` from the smallest eigenvalue `σ²` of `gram = J Jᵀ` and its rate
/// `uᵀ (J̇ Jᵀ + J J̇ᵀ) u = 2 Σ_k (J_k·u)(J̇_k·u)` (module documentation); `None` if the eigenvalues do not
/// converge. The manipulability is `sqrt(Π σ_i²)`.
fn damping(
    gram: &Matrix6<f64>,
    jac: &Matrix6xX<f64>,
    jac_dot: &Matrix6xX<f64>,
    settings: &TaskSettings,
) -> Option<Damping> {
    let eigen = SymmetricEigen::try_new(*gram, f64::EPSILON, 1000)?;
    let (mut smallest, mut product) = (0, 1.0);
    for (i, value) in eigen.eigenvalues.iter().enumerate() {
        product *= value.max(0.0);
        if *value < eigen.eigenvalues[smallest] {
            smallest = i;
        }
    }
    let sigma2 = eigen.eigenvalues[smallest].max(0.0);
    let eps2 = settings.singular_threshold * settings.singular_threshold;
    let mut result = Damping {
        mu2: 0.0,
        mu2_rate: 0.0,
        manipulability: product.sqrt(),
        sigma2,
    };
    if sigma2 < eps2 {
        let u = eigen.eigenvectors.column(smallest);
        let mut sigma2_rate = 0.0;
        for k in 0..jac.ncols() {
            sigma2_rate += 2.0 * jac.column(k).dot(&u) * jac_dot.column(k).dot(&u);
        }
        let mu2_max = settings.max_damping * settings.max_damping;
        let s = 1.0 - sigma2 / eps2;
        result.mu2 = mu2_max * s * s;
        result.mu2_rate = -2.0 * mu2_max * s * sigma2_rate / eps2;
    }
    Some(result)
}

/// The rotation vector `φ` (axis times angle, angle in `[0, π]`) with `exp([φ]×) = e`.
fn rotation_vector(e: &Matrix3<f64>) -> Vector3<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*e)).scaled_axis()
}

/// `J_l⁻¹(φ) ψ = ψ − ½ φ × ψ + c φ × (φ × ψ)` with `c = 1/θ² − (1 + cos θ)/(2 θ sin θ)`, `θ = |φ|`
/// (series `1/12 + θ²/720` below θ = 1e-4, where the closed form loses digits). It is singular at a
/// half turn, where the rotation vector itself jumps.
fn inverse_left_jacobian(phi: &Vector3<f64>, psi: &Vector3<f64>) -> Vector3<f64> {
    let theta = phi.norm();
    let c = if theta < 1e-4 {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        1.0 / (theta * theta) - (1.0 + theta.cos()) / (2.0 * theta * theta.sin())
    };
    let cross = phi.cross(psi);
    psi - cross * 0.5 + phi.cross(&cross) * c
}

/// Refuses settings a task cannot run with.
fn check_settings(name: &str, s: &TaskSettings) -> Result<(), DynamicsError> {
    let checks = [
        ("lambda", s.lambda, s.lambda > 0.0),
        (
            "singular_threshold",
            s.singular_threshold,
            s.singular_threshold > 0.0 && s.singular_threshold < 1.0,
        ),
        ("max_damping", s.max_damping, s.max_damping >= 0.0),
        ("posture_gain", s.posture_gain, s.posture_gain >= 0.0),
    ];
    if !s.rows().iter().any(|&r| r) {
        return Err(DynamicsError::InvalidParameter {
            what: format!("task '{name}': axes"),
            message: "no row of the twist is selected: a task needs at least one".to_string(),
        });
    }
    match checks.iter().find(|(_, v, ok)| !(v.is_finite() && *ok)) {
        Some((key, value, _)) => Err(DynamicsError::InvalidParameter {
            what: format!("task '{name}': {key}"),
            message: format!(
                "{value} is out of range (lambda > 0, 0 < singular_threshold < 1, max_damping ≥ 0, posture_gain ≥ 0)"
            ),
        }),
        None => Ok(()),
    }
}

/// Every task of a controller with the kinematics they share, and which task drives each joint.
#[derive(Debug)]
pub(crate) struct TaskSpace {
    pub(crate) tasks: Vec<Task>,
    kinematics: KinematicsWorkspace,
    driver: Vec<Option<usize>>,
}

impl TaskSpace {
    pub(crate) fn new(model: &Model) -> TaskSpace {
        TaskSpace {
            tasks: Vec::new(),
            kinematics: KinematicsWorkspace::new(model),
            driver: vec![None; model.dof()],
        }
    }

    /// Adds `task`, anchored at `q0`. A joint may be driven by one task only.
    pub(crate) fn add(
        &mut self,
        model: &Model,
        mut task: Task,
        q0: &[f64],
    ) -> Result<(), DynamicsError> {
        if let Some(&j) = task.joints.iter().find(|&&j| self.driver[j].is_some()) {
            let other = self.driver[j].map_or("", |t| self.tasks[t].name.as_str());
            return Err(DynamicsError::InvalidParameter {
                what: format!("task '{}'", task.name),
                message: format!(
                    "joint '{}' is already driven by task '{other}': tasks may not share joints",
                    model.joints()[j].name
                ),
            });
        }
        if let Some(other) = self.tasks.iter().find(|t| t.name == task.name) {
            return Err(DynamicsError::InvalidParameter {
                what: format!("task '{}'", task.name),
                message: format!("a task named '{}' exists already", other.name),
            });
        }
        self.kinematics.update(model, q0)?;
        task.start(model, &self.kinematics, q0);
        for &j in &task.joints {
            self.driver[j] = Some(self.tasks.len());
        }
        self.tasks.push(task);
        Ok(())
    }

    /// Every task's required joint motion at `(t, q, q̇)`.
    pub(crate) fn step(
        &mut self,
        model: &Model,
        t: f64,
        qd: &[f64],
        out: JointOutputs<'_>,
    ) -> Result<(), DynamicsError> {
        if self.tasks.is_empty() {
            return Ok(());
        }
        self.kinematics.update(model, out.q)?;
        for task in &mut self.tasks {
            let out = JointOutputs {
                q: out.q,
                qd_r: &mut *out.qd_r,
                qdd_r: &mut *out.qdd_r,
                desired: &mut *out.desired,
            };
            task.required_rates(model, &self.kinematics, t, qd, out)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `J_l(φ) = I + (1 − cos θ)/θ² [φ]× + (θ − sin θ)/θ³ [φ]×²`, the left Jacobian of SO(3), written out
    /// (its coefficients by their series `1/2 − θ²/24` and `1/6 − θ²/120` below θ = 1e-2).
    fn left_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
        let theta = phi.norm();
        let k = phi.cross_matrix();
        let (a, b) = if theta < 1e-2 {
            (
                0.5 - theta * theta / 24.0,
                1.0 / 6.0 - theta * theta / 120.0,
            )
        } else {
            (
                (1.0 - theta.cos()) / (theta * theta),
                (theta - theta.sin()) / (theta * theta * theta),
            )
        };
        Matrix3::identity() + k * a + k * k * b
    }

    /// The inverse left Jacobian undoes the left Jacobian, in the closed form (θ from 1e-3 to 3) and in
    /// its series (θ below 1e-4), where the correction `c φ × (φ × ψ)` is what distinguishes it from
    /// `ψ − ½ φ × ψ` alone.
    #[test]
    fn the_inverse_left_jacobian_inverts_the_left_jacobian() {
        let direction = Vector3::new(0.3, -0.8, 0.52).normalize();
        let psi = Vector3::new(0.7, 0.2, -1.1);
        // At rest (θ = 0) the series gives J_l⁻¹ = I; the closed form would divide by zero.
        assert_eq!(inverse_left_jacobian(&Vector3::zeros(), &psi), psi);
        for theta in [5e-5, 1e-3, 0.3, 1.2, 2.5, 3.0] {
            let phi = direction * theta;
            let back = left_jacobian(&phi) * inverse_left_jacobian(&phi, &psi);
            let gap = (back - psi).amax();
            eprintln!("θ = {theta}: {gap:e}");
            // Measured: 5.0e-16 at most (θ = 3).
            assert!(gap < 2e-15, "θ = {theta}: {gap:e}");
            if theta > 0.1 {
                // The second-order term matters here: leaving it out is off by 7.2e-3 at θ = 0.3 and by
                // up to 0.50 at θ = 3 (measured).
                let first_order = psi - phi.cross(&psi) * 0.5;
                let off = (left_jacobian(&phi) * first_order - psi).amax();
                eprintln!("  without the second-order term: {off:e}");
                assert!(off > 3e-3, "θ = {theta}: {off:e}");
            }
        }
    }
}

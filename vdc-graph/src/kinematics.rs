//! Forward passes, root to tips: joint placements, world poses, generalized velocities at every cut and
//! their time derivatives (paper eqs. 1–3 and 14–16 in 6-D; theory note §3.2).
//!
//! All functions are loops over the model's depth-first order writing into caller-owned slices indexed by
//! body, so they allocate nothing and work for any tree. They run on the model's
//! [`CompiledJoint`]s, each loop body compiled once per joint class.
//! [`forward_pass`] is the one velocity and acceleration recursion: inverse dynamics, the controller's
//! required motion, the floating base and the analysis of the loop gains all run it.

use crate::joint::{CompiledJoint, JointClass};
use crate::model::Model;
use crate::spatial::{SpatialVector, Transform};

/// `placements[b] = ^{B_p}T_{B_b}(q)` for every non-root body; `placements[0]` is the identity.
pub fn update_placements(model: &Model, q: &[f64], placements: &mut [Transform]) {
    placements[0] = Transform::identity();
    for ((joint, q), placement) in model
        .compiled_joints()
        .iter()
        .zip(q)
        .zip(&mut placements[1..])
    {
        *placement = joint.placement_at(*q);
    }
}

/// `world[b] = ^{I}T_{B_b}` from the placements; the root is welded to the world at `root`.
pub fn update_world_poses(
    model: &Model,
    placements: &[Transform],
    root: &Transform,
    world: &mut [Transform],
) {
    world[0] = *root;
    for (j, joint) in model.compiled_joints().iter().enumerate() {
        let b = j + 1;
        world[b] = world[joint.parent].compose(&placements[b]);
    }
}

/// World pose of every link frame (fixed-joint children included), in [`Model::frames`] order.
pub fn link_world_poses(model: &Model, body_world: &[Transform], out: &mut [Transform]) {
    for (out, frame) in out.iter_mut().zip(model.frames()) {
        *out = body_world[frame.body].compose(&frame.placement);
    }
}

/// The root body's motion, which its joint to the world sets: a weld gives `V_0 = 0`, a floating base (a
/// free 6-DoF joint, `S = I₆`) the base's own velocity. The acceleration carries gravity folded in:
/// `d/dt V_0 + [^{B_0}R_I g; 0]` with `g` the gravity vector flipped ("up"), so that every body's gravity
/// term `G = M [^B R_I g; 0]` is part of its acceleration.
///
/// A controlled base (a free-flying one, with thrusters) has a required velocity `^{B_0}V_r` of its own,
/// apart from its measured `^{B_0}V`; `acceleration` is then `d/dt ^{B_0}V_r`. Everywhere else the two
/// velocities are the same.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// `^{B_0}V`, the measured (or actual) velocity.
    pub velocity: SpatialVector,
    /// `^{B_0}V_r`, the required velocity the children's required velocities are carried from.
    pub velocity_r: SpatialVector,
    /// `d/dt ^{B_0}V_r` (`d/dt ^{B_0}V` for the actual motion), gravity folded in.
    pub acceleration: SpatialVector,
}

impl Root {
    /// A root welded to the world, with gravity folded in as the acceleration `[g; 0]` ("up").
    pub fn fixed(up: SpatialVector) -> Root {
        Root {
            velocity: SpatialVector::zeros(),
            velocity_r: SpatialVector::zeros(),
            acceleration: up,
        }
    }
}

/// The joint rates the forward pass reads, one slice each in joint order.
#[derive(Debug, Clone, Copy)]
pub struct JointRates<'a> {
    /// Positions `q`.
    pub q: &'a [f64],
    /// Measured rates `q̇`: the frames move with the real robot.
    pub qd: &'a [f64],
    /// Required rates `q̇_r` (`q̇` itself for the actual motion).
    pub qd_r: &'a [f64],
    /// Required accelerations `q̈_r` (`q̈` for the actual motion).
    pub qdd_r: &'a [f64],
}

/// The per-body slices the forward pass writes.
#[derive(Debug)]
pub struct BodyMotion<'a> {
    /// `^{B_p}T_{B}(q)` (the root's stays as it is).
    pub placements: &'a mut [Transform],
    /// `^{B}V_r`.
    pub velocities_r: &'a mut [SpatialVector],
    /// `d/dt ^{B}V_r`.
    pub accelerations_r: &'a mut [SpatialVector],
    /// The measured `^{B}V`, when it differs from `V_r` (`None` when `q̇_r = q̇`).
    pub velocities: Option<&'a mut [SpatialVector]>,
}

/// What the forward pass does at each body once its motion is known, typically forming its net force.
pub trait BodyVisitor {
    /// Body `b` (0 for the root, first) moves with the measured `v`, the required `v_r` and `a_r`.
    fn visit(&mut self, b: usize, v: &SpatialVector, v_r: &SpatialVector, a_r: &SpatialVector);
}

/// Nothing to do at a body: the pass computes the motion only.
impl BodyVisitor for () {
    #[inline(always)]
    fn visit(&mut self, _: usize, _: &SpatialVector, _: &SpatialVector, _: &SpatialVector) {}
}

/// The forward pass: placements, required (or, with `q̇_r = q̇` and `q̈_r = q̈`, actual) velocities and
/// their time derivatives at every body, and the measured velocities when asked,
///
/// ```text
/// ^{B}V_r      = S q̇_r + U^T ^{B_p}V_r
/// d/dt ^{B}V_r = S q̈_r + U^T d/dt ^{B_p}V_r + (U^T ^{B_p}V_r) ×_m (S q̇)
/// ^{B}V        = S q̇   + U^T ^{B_p}V
/// ```
///
/// with `U = ^{B_p}U_{B}(q)`. The last term of the acceleration uses the measured `q̇` because the frames
/// move with the real robot. `visitor` sees every body, the root first, as soon as its motion is known.
pub fn forward_pass<V: BodyVisitor>(
    model: &Model,
    root: &Root,
    rates: JointRates<'_>,
    motion: &mut BodyMotion<'_>,
    visitor: &mut V,
) {
    // The slices as locals: their addresses and lengths stay in registers across the loop's stores.
    let JointRates { q, qd, qd_r, qdd_r } = rates;
    let BodyMotion {
        placements,
        velocities_r,
        accelerations_r,
        velocities,
    } = motion;
    let mut measured = velocities.as_deref_mut();
    velocities_r[0] = root.velocity_r;
    accelerations_r[0] = root.acceleration;
    if let Some(v) = measured.as_deref_mut() {
        v[0] = root.velocity;
    }
    visitor.visit(0, &root.velocity, &root.velocity_r, &root.acceleration);
    for (j, joint) in model.compiled_joints().iter().enumerate() {
        let (b, p) = (j + 1, joint.parent);
        let parent = Parent {
            v_r: &velocities_r[p],
            a_r: &accelerations_r[p],
            v: measured.as_deref().map(|m| &m[p]),
        };
        let rates = [q[j], qd[j], qd_r[j], qdd_r[j]];
        let step = crate::specialized!(joint.class, forward_step(joint, rates, parent));
        let v = match (measured.as_deref_mut(), step.v) {
            (Some(m), Some(v)) => {
                m[b] = v;
                v
            }
            _ => step.v_r,
        };
        visitor.visit(b, &v, &step.v_r, &step.a_r);
        placements[b] = step.x;
        velocities_r[b] = step.v_r;
        accelerations_r[b] = step.a_r;
    }
}

/// The parent body's motion as one step of [`forward_pass`] reads it.
struct Parent<'a> {
    v_r: &'a SpatialVector,
    a_r: &'a SpatialVector,
    v: Option<&'a SpatialVector>,
}

/// One body's motion from one step of [`forward_pass`].
struct Step {
    x: Transform,
    v_r: SpatialVector,
    a_r: SpatialVector,
    v: Option<SpatialVector>,
}

/// One step of [`forward_pass`] for a joint of class `C` at rates `[q, q̇, q̇_r, q̈_r]`.
#[inline(always)]
fn forward_step<const C: u8>(joint: &CompiledJoint, rates: [f64; 4], parent: Parent<'_>) -> Step {
    let class = JointClass::from_code(C);
    let [q, qd, qd_r, qdd_r] = rates;
    let x = joint.placement_as(class, q);
    let carried = joint.velocity_to_child_as(class, &x, parent.v_r);
    let mut a_r = joint.velocity_to_child_as(class, &x, parent.a_r);
    joint.add_motion_as(class, &mut a_r, qdd_r);
    joint.add_motion_cross_as(class, &mut a_r, &carried, qd);
    let mut v_r = carried;
    joint.add_motion_as(class, &mut v_r, qd_r);
    let v = parent.v.map(|parent_v| {
        let mut v = joint.velocity_to_child_as(class, &x, parent_v);
        joint.add_motion_as(class, &mut v, qd);
        v
    });
    Step { x, v_r, a_r, v }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const CHAIN: &str = r#"<robot name="c">
      <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.3" rpy="0.2 0 0"/><axis xyz="0 0.6 0.8"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/><origin xyz="0.4 0 0" rpy="0 0.5 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j3" type="continuous"><parent link="c"/><child link="d"/><origin xyz="0 0.2 0.1" rpy="0 0 0.7"/><axis xyz="1 0 0"/></joint>
    </robot>"#;

    /// The forward pass from a root at rest: placements, measured V, required V_r and d/dt V_r.
    fn pass(
        m: &Model,
        q: &[f64],
        qd: &[f64],
        qd_r: &[f64],
        qdd_r: &[f64],
    ) -> [Vec<SpatialVector>; 3] {
        let nb = m.bodies().len();
        let mut placements = vec![Transform::identity(); nb];
        let mut v = vec![SpatialVector::zeros(); nb];
        let mut v_r = v.clone();
        let mut a_r = v.clone();
        let mut motion = BodyMotion {
            placements: &mut placements,
            velocities_r: &mut v_r,
            accelerations_r: &mut a_r,
            velocities: Some(&mut v),
        };
        let rates = JointRates { q, qd, qd_r, qdd_r };
        forward_pass(
            m,
            &Root::fixed(SpatialVector::zeros()),
            rates,
            &mut motion,
            &mut (),
        );
        [v, v_r, a_r]
    }

    /// Finite differences of world poses give the body velocities, and of velocities the accelerations.
    #[test]
    fn velocities_and_accelerations_match_finite_differences() {
        let m = Model::from_urdf_str(CHAIN, "<string>").unwrap();
        let n = m.dof();
        let nb = n + 1;
        let q = [0.3, 0.1, -0.8];
        let qd = [0.7, -0.4, 1.1];
        let qdd = [-0.5, 0.9, 0.3];
        let h = 1e-6;
        let state = |t: f64| -> (Vec<Transform>, Vec<SpatialVector>) {
            let qt: Vec<f64> = (0..n)
                .map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t)
                .collect();
            let qdt: Vec<f64> = (0..n).map(|i| qd[i] + qdd[i] * t).collect();
            let mut pl = vec![Transform::identity(); nb];
            let mut w = vec![Transform::identity(); nb];
            update_placements(&m, &qt, &mut pl);
            update_world_poses(&m, &pl, &Transform::identity(), &mut w);
            let [v, _, _] = pass(&m, &qt, &qdt, &qdt, &qdt);
            (w, v)
        };
        let (w0, v0) = state(0.0);
        let (wp, vp) = state(h);
        let (wm, vm) = state(-h);
        // With q̇_r = q̇ and q̈_r = q̈ the required motion is the actual one.
        let [_, actual_v, actual_a] = pass(&m, &q, &qd, &qd, &qdd);
        for b in 1..nb {
            let r = w0[b].rotation;
            let dp = (wp[b].translation - wm[b].translation) / (2.0 * h);
            let dr = (wp[b].rotation - wm[b].rotation) / (2.0 * h);
            let omega_skew = r.transpose() * dr;
            let lin = r.transpose() * dp;
            let ang =
                nalgebra::Vector3::new(omega_skew[(2, 1)], omega_skew[(0, 2)], omega_skew[(1, 0)]);
            assert_relative_eq!(crate::spatial::linear(&v0[b]), lin, epsilon = 1e-7);
            assert_relative_eq!(crate::spatial::angular(&v0[b]), ang, epsilon = 1e-7);
            assert_relative_eq!(actual_v[b], v0[b], epsilon = 1e-14);
            let dv = (vp[b] - vm[b]) / (2.0 * h);
            assert_relative_eq!(actual_a[b], dv, epsilon = 1e-7);
        }

        // Required motion with q̇_r ≠ q̇: V_r is the velocity the bodies would have at the rates q̇_r
        // (a difference of poses along q̇_r), and d/dt V_r the rate of change of V_r(q(t), q̇_r(t)) as
        // the robot moves at q̇ while q̇_r changes at q̈_r.
        let qd_r = [-0.2, 0.6, 0.5];
        let qdd_r = [1.3, -0.7, 0.4];
        let required = |t: f64| -> (Vec<SpatialVector>, Vec<SpatialVector>) {
            let qt: Vec<f64> = (0..n).map(|i| q[i] + qd[i] * t).collect();
            let rt: Vec<f64> = (0..n).map(|i| qd_r[i] + qdd_r[i] * t).collect();
            let [_, vr, ar] = pass(&m, &qt, &qd, &rt, &qdd_r);
            (vr, ar)
        };
        let poses_along = |sign: f64| -> Vec<Transform> {
            let qs: Vec<f64> = (0..n).map(|i| q[i] + sign * h * qd_r[i]).collect();
            let mut pl = vec![Transform::identity(); nb];
            let mut w = vec![Transform::identity(); nb];
            update_placements(&m, &qs, &mut pl);
            update_world_poses(&m, &pl, &Transform::identity(), &mut w);
            w
        };
        let (vr, ar) = required(0.0);
        let (vr_after, _) = required(h);
        let (vr_before, _) = required(-h);
        let (wp, wm) = (poses_along(1.0), poses_along(-1.0));
        for b in 1..nb {
            let r = w0[b].rotation;
            let lin = r.transpose() * (wp[b].translation - wm[b].translation) / (2.0 * h);
            let skew = r.transpose() * (wp[b].rotation - wm[b].rotation) / (2.0 * h);
            let ang = nalgebra::Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
            assert_relative_eq!(crate::spatial::linear(&vr[b]), lin, epsilon = 1e-7);
            assert_relative_eq!(crate::spatial::angular(&vr[b]), ang, epsilon = 1e-7);
            let dvr = (vr_after[b] - vr_before[b]) / (2.0 * h);
            assert_relative_eq!(ar[b], dvr, epsilon = 1e-7);
            assert!((vr[b] - v0[b]).amax() > 0.1, "V_r must differ from V");
        }
    }
}

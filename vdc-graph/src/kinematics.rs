//! Forward passes, root to tips: joint placements, world poses, generalized velocities at every cut and
//! their time derivatives (paper eqs. 1–3 and 14–16 in 6-D; theory note §3.2).
//!
//! All functions are loops over the model's depth-first order writing into caller-owned slices indexed by
//! body, so they allocate nothing and work for any tree.

use crate::model::Model;
use crate::spatial::{SpatialVector, Transform, motion_cross};

/// `placements[b] = ^{B_p}T_{B_b}(q)` for every non-root body; `placements[0]` is the identity.
pub fn update_placements(model: &Model, q: &[f64], placements: &mut [Transform]) {
    placements[0] = Transform::identity();
    for (j, joint) in model.joints().iter().enumerate() {
        placements[joint.child_body] = joint.placement_at(q[j]);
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
    for joint in model.joints() {
        let b = joint.child_body;
        world[b] = world[joint.parent_body].compose(&placements[b]);
    }
}

/// World pose of every link frame (fixed-joint children included), in [`Model::frames`] order.
pub fn link_world_poses(model: &Model, body_world: &[Transform], out: &mut [Transform]) {
    for (out, frame) in out.iter_mut().zip(model.frames()) {
        *out = body_world[frame.body].compose(&frame.placement);
    }
}

/// Generalized velocity of every body frame, `^{B}V = S q̇ + ^{B_p}U_{B}^T ^{B_p}V`; the root is at rest.
pub fn propagate_velocities(
    model: &Model,
    placements: &[Transform],
    qd: &[f64],
    velocities: &mut [SpatialVector],
) {
    velocities[0] = SpatialVector::zeros();
    for (j, joint) in model.joints().iter().enumerate() {
        let b = joint.child_body;
        velocities[b] = placements[b].velocity_to_child(&velocities[joint.parent_body])
            + joint.motion_subspace * qd[j];
    }
}

/// Required (or, with `qd_r = qd` and `qdd_r = q̈`, actual) velocities and their time derivatives:
///
/// ```text
/// ^{B}V_r    = S q̇_r + U^T ^{B_p}V_r
/// d/dt ^{B}V_r = S q̈_r + U^T d/dt ^{B_p}V_r + (U^T ^{B_p}V_r) ×_m (S q̇)
/// ```
///
/// The last term uses the measured `q̇` because the frames move with the real robot. `root_acceleration`
/// is `d/dt V` of the root; passing `[g; 0]` with `g` the gravity vector flipped ("up") folds each body's
/// gravity term `G = M [^B R_I g; 0]` into its acceleration.
#[allow(clippy::too_many_arguments)]
pub fn propagate_required_motion(
    model: &Model,
    placements: &[Transform],
    qd: &[f64],
    qd_r: &[f64],
    qdd_r: &[f64],
    root_acceleration: &SpatialVector,
    velocities_r: &mut [SpatialVector],
    accelerations_r: &mut [SpatialVector],
) {
    velocities_r[0] = SpatialVector::zeros();
    accelerations_r[0] = *root_acceleration;
    for (j, joint) in model.joints().iter().enumerate() {
        let b = joint.child_body;
        let p = joint.parent_body;
        let s = &joint.motion_subspace;
        let carried = placements[b].velocity_to_child(&velocities_r[p]);
        velocities_r[b] = carried + s * qd_r[j];
        accelerations_r[b] = placements[b].velocity_to_child(&accelerations_r[p])
            + s * qdd_r[j]
            + motion_cross(&carried, &(s * qd[j]));
    }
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
            let mut v = vec![SpatialVector::zeros(); nb];
            update_placements(&m, &qt, &mut pl);
            update_world_poses(&m, &pl, &Transform::identity(), &mut w);
            propagate_velocities(&m, &pl, &qdt, &mut v);
            (w, v)
        };
        let (w0, v0) = state(0.0);
        let (wp, vp) = state(h);
        let (wm, vm) = state(-h);
        let mut pl = vec![Transform::identity(); nb];
        update_placements(&m, &q, &mut pl);
        let mut vr = vec![SpatialVector::zeros(); nb];
        let mut ar = vec![SpatialVector::zeros(); nb];
        propagate_required_motion(
            &m,
            &pl,
            &qd,
            &qd,
            &qdd,
            &SpatialVector::zeros(),
            &mut vr,
            &mut ar,
        );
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
            assert_relative_eq!(vr[b], v0[b], epsilon = 1e-14);
            let dv = (vp[b] - vm[b]) / (2.0 * h);
            assert_relative_eq!(ar[b], dv, epsilon = 1e-7);
        }
    }
}

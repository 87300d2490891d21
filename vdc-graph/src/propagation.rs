//! Backward pass, tips to root: from each body's net force to the force at every cut (paper eqs. 5–9 in
//! 6-D; theory note §3.3), and joint efforts `τ = Sᵀ F`.
//!
//! `^{B_i}F = ^{B_i}F* + Σ_k ^{B_i}U_{B_k} ^{B_k}F` over the children k of body i: a branching body
//! simply sums several terms. The joint subsystem is massless, so the force at its driven cut {T_k} is the
//! force at {B_k} carried across the joint; the sum above goes straight from {B_k} to {B_i}.
//!
//! Known external wrenches (a payload at the end effector, a measured contact force) enter before the
//! pass: map each into its body's frame with [`link_wrench_to_body`] or [`world_wrench_to_body`] and take
//! it off the net forces with [`subtract_external_wrenches`] (see [`crate::external`] for an example).

use crate::model::Model;
use crate::spatial::{SpatialVector, Transform};

pub use crate::external::{link_wrench_to_body, subtract_external_wrenches, world_wrench_to_body};

/// Turns net forces into cut forces in place.
///
/// On entry `forces[b]` is body b's net force `^{B}F*` (minus any external wrench the environment applies
/// to the body, in {B}: [`subtract_external_wrenches`]); on return it is the force at the body's driven cut `^{B}F`, i.e. what its joint exerts on it.
/// `forces[0]` ends as the wrench the root receives from the world through the base.
pub fn back_propagate_forces(
    model: &Model,
    placements: &[Transform],
    forces: &mut [SpatialVector],
) {
    for (j, joint) in model.compiled_joints().iter().enumerate().rev() {
        let b = j + 1;
        let carried = joint.force_to_parent(&placements[b], &forces[b]);
        forces[joint.parent] += carried;
    }
}

/// `τ_j = S_jᵀ ^{B_j}F` for every joint: torque (N·m) for revolute joints, force (N) for prismatic.
pub fn joint_efforts(model: &Model, cut_forces: &[SpatialVector], efforts: &mut [f64]) {
    for ((effort, joint), force) in efforts
        .iter_mut()
        .zip(model.compiled_joints())
        .zip(&cut_forces[1..])
    {
        *effort = joint.project(force);
    }
}

//! The backward pass, tips to root: from each body's net force to the force at every cut (paper eqs. 5–9
//! in 6-D; theory note §3.3), and joint efforts `τ = Sᵀ F`.
//!
//! `^{B_i}F = ^{B_i}F* + Σ_k ^{B_i}U_{B_k} ^{B_k}F` over the children k of body i: a branching body
//! simply sums several terms. The joint subsystem is massless, so the force at its driven cut {T_k} is the
//! force at {B_k} carried across the joint; the sum above goes straight from {B_k} to {B_i}.
//!
//! Known external wrenches (a payload at the end effector, a measured contact force) enter between the
//! two passes: map each into its body's frame with [`link_wrench_to_body`] or [`world_wrench_to_body`] and
//! take it off the net forces with [`subtract_external_wrenches`] (see [`crate::external`] for an example).

use crate::joint::{CompiledJoint, JointClass};
use crate::model::Model;
use crate::spatial::{SpatialVector, Transform};

pub use crate::external::{link_wrench_to_body, subtract_external_wrenches, world_wrench_to_body};

/// The backward pass: turns net forces into cut forces in place and writes the joint efforts.
///
/// On entry `forces[b]` is body b's net force `^{B}F*` (minus any external wrench the environment applies
/// to the body, in {B}: [`subtract_external_wrenches`]); on return it is the force at the body's driven
/// cut `^{B}F`, i.e. what its joint exerts on it, and `efforts[j] = S_jᵀ ^{B_j}F` (N·m for revolute
/// joints, N for prismatic). `forces[0]` ends as the wrench the root receives from its joint to the world:
/// through the weld of a fixed base, or (`S = I₆`) the six efforts of a floating one. `placements` are the
/// forward pass's.
pub fn back_propagate_forces(
    model: &Model,
    placements: &[Transform],
    forces: &mut [SpatialVector],
    efforts: &mut [f64],
) {
    backward_pass(model, placements, forces, |j, effort| efforts[j] = effort);
}

/// [`back_propagate_forces`] handing each joint's effort `S_jᵀ ^{B_j}F` to `effort(j, ·)` as soon as it is
/// known, tips to root, for a caller that adds terms of its own (a joint's rotor inertia and friction).
#[inline(always)]
pub fn backward_pass(
    model: &Model,
    placements: &[Transform],
    forces: &mut [SpatialVector],
    mut effort: impl FnMut(usize, f64),
) {
    for (j, joint) in model.compiled_joints().iter().enumerate().rev() {
        effort(
            j,
            crate::specialized!(joint.class, backward_step(joint, j, placements, forces)),
        );
    }
}

/// One step of [`backward_pass`] for joint `j` of class `C`: carries the cut force to the parent
/// and returns the joint's share `Sᵀ F`.
#[inline(always)]
fn backward_step<const C: u8>(
    joint: &CompiledJoint,
    j: usize,
    placements: &[Transform],
    forces: &mut [SpatialVector],
) -> f64 {
    let class = JointClass::from_code(C);
    let f = forces[j + 1];
    forces[joint.parent] += joint.force_to_parent_as(class, &placements[j + 1], &f);
    joint.project_as(class, &f)
}

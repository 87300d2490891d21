//! Forward passes, root to tips: joint placements, world poses, generalized velocities at every cut and
//! their time derivatives (paper eqs. 1–3 and 14–16 in 6-D; theory note §3.2).
//!
//! All functions are loops over the model's depth-first order writing into caller-owned slices indexed by
//! body, so they allocate nothing and work for any tree. They run on the model's [`CompiledJoint`]s: each
//! joint's constant placement, the parent body, and its motion matched as an enum — revolute about a
//! coordinate axis (the common case, where `S` picks one component and the placement needs one `sin`/`cos`
//! and a rotation of two columns), revolute about any axis (Rodrigues' formula with precomputed products),
//! or prismatic.

use nalgebra::{Matrix3, Vector3};

use crate::description::JointKind;
use crate::model::{Joint, Model};
use crate::spatial::{SpatialVector, Transform, sin_cos};

/// How a joint moves, in its driven body's frame {B}; precomputed once from the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointMotion {
    /// Revolute about the coordinate axis `axis` (0 = x, 1 = y, 2 = z) of {T}, times `sign` (±1):
    /// `S = sign · e_{3+axis}`.
    RevoluteAligned {
        /// Index of the coordinate axis.
        axis: usize,
        /// +1, or -1 for an axis pointing the negative way.
        sign: f64,
    },
    /// Revolute about a general unit axis `a`: `S = [0; a]`, and the placement rotation is
    /// `P + sin q · P (a×) + (1 - cos q) · P (a×)²` with `P` the constant rotation.
    Revolute {
        /// The unit axis `a`.
        axis: Vector3<f64>,
        /// `P (a×)`.
        sin_term: Matrix3<f64>,
        /// `P (a×)²`.
        versine_term: Matrix3<f64>,
    },
    /// Prismatic along a unit axis `a`: `S = [a; 0]`, translation `r + q · P a`.
    Prismatic {
        /// The unit axis `a`.
        axis: Vector3<f64>,
        /// `P a`: the direction of travel in the parent body's frame.
        direction: Vector3<f64>,
    },
}

/// The joint forms the numeric passes specialize their loop bodies for; [`JointClass::code`] is the
/// constant a generic loop body takes, so that every joint operation inside it is fixed at compile time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum JointClass {
    /// Revolute about x in a frame without constant rotation (`P = I`): a plain rotation about x.
    PlainX = 0,
    /// Revolute about y with `P = I`.
    PlainY = 1,
    /// Revolute about z with `P = I`.
    PlainZ = 2,
    /// Revolute about the x axis of a rotated joint frame.
    AlignedX = 3,
    /// Revolute about the y axis of a rotated joint frame.
    AlignedY = 4,
    /// Revolute about the z axis of a rotated joint frame.
    AlignedZ = 5,
    /// Revolute about a general axis.
    Revolute = 6,
    /// Prismatic along any axis.
    Prismatic = 7,
}

impl JointClass {
    /// The class's code (0–7).
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The class of a code (codes above 7 read as prismatic).
    #[inline(always)]
    pub const fn from_code(code: u8) -> JointClass {
        match code {
            0 => JointClass::PlainX,
            1 => JointClass::PlainY,
            2 => JointClass::PlainZ,
            3 => JointClass::AlignedX,
            4 => JointClass::AlignedY,
            5 => JointClass::AlignedZ,
            6 => JointClass::Revolute,
            _ => JointClass::Prismatic,
        }
    }
}

/// One movable joint in the form the numeric passes use: parent body, constant placement, motion.
///
/// Joint `j` drives body `j + 1`, so only the parent is stored. Every operation comes in two forms: one
/// that matches the joint's own [`CompiledJoint::class`], and one (`*_as`) that takes the class as an
/// argument, for loop bodies compiled once per class.
// `repr(C)` keeps what every pass reads together at the front, ahead of the larger `motion`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct CompiledJoint {
    /// The parent body.
    pub parent: usize,
    /// The specialized form.
    pub class: JointClass,
    /// True when the constant placement has no rotation (`P = I`), so that a revolute joint about a
    /// coordinate axis turns its body frame by a plain coordinate rotation.
    pub unrotated: bool,
    /// ±1: the direction of an axis-aligned revolute joint's axis (1 for the other classes).
    pub sign: f64,
    /// `^{B_p}T_{T}`: placement of the joint frame in the parent body's frame (constant).
    pub placement: Transform,
    /// The unit axis `a` in the joint frame (`S = [0; a]` revolute, `[a; 0]` prismatic).
    pub axis: Vector3<f64>,
    /// How the joint moves.
    pub motion: JointMotion,
}

/// `(sin_term, versine_term)` of a general revolute joint, `P (a×)` and `P (a×)²` (zero otherwise).
#[inline(always)]
fn rodrigues_terms(motion: &JointMotion) -> (Matrix3<f64>, Matrix3<f64>) {
    match motion {
        JointMotion::Revolute {
            sin_term,
            versine_term,
            ..
        } => (*sin_term, *versine_term),
        _ => (Matrix3::zeros(), Matrix3::zeros()),
    }
}

impl CompiledJoint {
    /// Compiles one joint of a model.
    pub fn new(joint: &Joint) -> CompiledJoint {
        let a = joint.axis;
        let p = joint.placement.rotation;
        let unrotated = p == Matrix3::identity();
        let aligned = (0..3).find(|&k| (0..3).all(|i| i == k || a[i] == 0.0) && a[k].abs() == 1.0);
        let (motion, class, sign) = match (joint.kind, aligned) {
            (JointKind::Prismatic, _) => (
                JointMotion::Prismatic {
                    axis: a,
                    direction: p * a,
                },
                JointClass::Prismatic,
                1.0,
            ),
            (_, Some(k)) => (
                JointMotion::RevoluteAligned {
                    axis: k,
                    sign: a[k],
                },
                JointClass::from_code(k as u8 + if unrotated { 0 } else { 3 }),
                a[k],
            ),
            (_, None) => {
                let k = crate::spatial::skew(&a);
                (
                    JointMotion::Revolute {
                        axis: a,
                        sin_term: p * k,
                        versine_term: p * k * k,
                    },
                    JointClass::Revolute,
                    1.0,
                )
            }
        };
        CompiledJoint {
            parent: joint.parent_body,
            placement: joint.placement,
            motion,
            unrotated,
            class,
            sign,
            axis: a,
        }
    }

    /// `^{B_p}T_{B}(q)`: placement of the driven body's frame in its parent body's frame.
    #[inline(always)]
    pub fn placement_at(&self, q: f64) -> Transform {
        self.placement_as(self.class, q)
    }

    /// [`CompiledJoint::placement_at`] for a joint of class `class`.
    #[inline(always)]
    pub fn placement_as(&self, class: JointClass, q: f64) -> Transform {
        let p = &self.placement;
        let t = p.translation;
        match class {
            JointClass::PlainX | JointClass::PlainY | JointClass::PlainZ => {
                let (s, c) = sin_cos(self.sign * q);
                let one = Matrix3::identity();
                let rotation = match class {
                    JointClass::PlainX => rotate_columns::<1, 2>(&one, s, c),
                    JointClass::PlainY => rotate_columns::<2, 0>(&one, s, c),
                    _ => rotate_columns::<0, 1>(&one, s, c),
                };
                Transform::new(rotation, t)
            }
            JointClass::AlignedX | JointClass::AlignedY | JointClass::AlignedZ => {
                let (s, c) = sin_cos(self.sign * q);
                let rotation = match class {
                    JointClass::AlignedX => rotate_columns::<1, 2>(&p.rotation, s, c),
                    JointClass::AlignedY => rotate_columns::<2, 0>(&p.rotation, s, c),
                    _ => rotate_columns::<0, 1>(&p.rotation, s, c),
                };
                Transform::new(rotation, t)
            }
            JointClass::Revolute => {
                let (sin_term, versine_term) = rodrigues_terms(&self.motion);
                let (s, c) = sin_cos(q);
                Transform::new(p.rotation + sin_term * s + versine_term * (1.0 - c), t)
            }
            JointClass::Prismatic => {
                let direction = match self.motion {
                    JointMotion::Prismatic { direction, .. } => direction,
                    _ => p.rotation * self.axis,
                };
                Transform::new(p.rotation, t + direction * q)
            }
        }
    }

    /// `^{T}T_{B}(q)`: the joint's own motion at coordinate `q` (a rotation about, or a translation along,
    /// its axis), without the constant placement.
    #[inline]
    pub fn motion_at(&self, q: f64) -> Transform {
        let one = Matrix3::identity();
        match self.class {
            JointClass::Prismatic => Transform::translation(self.axis * q),
            JointClass::Revolute => {
                let (s, c) = sin_cos(q);
                let k = crate::spatial::skew(&self.axis);
                Transform::new(one + k * s + k * k * (1.0 - c), Vector3::zeros())
            }
            class => {
                let (s, c) = sin_cos(self.sign * q);
                let rotation = match class {
                    JointClass::PlainX | JointClass::AlignedX => rotate_columns::<1, 2>(&one, s, c),
                    JointClass::PlainY | JointClass::AlignedY => rotate_columns::<2, 0>(&one, s, c),
                    _ => rotate_columns::<0, 1>(&one, s, c),
                };
                Transform::new(rotation, Vector3::zeros())
            }
        }
    }

    /// `^{B}V = ^{B_p}U_{B}^T ^{B_p}V` for this joint's placement `x` (from [`CompiledJoint::placement_at`]),
    /// with a plain coordinate rotation when the joint allows it.
    #[inline(always)]
    pub fn velocity_to_child(&self, x: &Transform, v: &SpatialVector) -> SpatialVector {
        self.velocity_to_child_as(self.class, x, v)
    }

    /// [`CompiledJoint::velocity_to_child`] for a joint of class `class`.
    #[inline(always)]
    pub fn velocity_to_child_as(
        &self,
        class: JointClass,
        x: &Transform,
        v: &SpatialVector,
    ) -> SpatialVector {
        let w = Vector3::new(v[3], v[4], v[5]);
        let lin = Vector3::new(v[0], v[1], v[2]) + w.cross(&x.translation);
        let r = &x.rotation;
        let (l, a) = match class {
            JointClass::PlainX => (
                rotate_back::<1, 2>(r[(1, 1)], r[(2, 1)], &lin),
                rotate_back::<1, 2>(r[(1, 1)], r[(2, 1)], &w),
            ),
            JointClass::PlainY => (
                rotate_back::<2, 0>(r[(2, 2)], r[(0, 2)], &lin),
                rotate_back::<2, 0>(r[(2, 2)], r[(0, 2)], &w),
            ),
            JointClass::PlainZ => (
                rotate_back::<0, 1>(r[(0, 0)], r[(1, 0)], &lin),
                rotate_back::<0, 1>(r[(0, 0)], r[(1, 0)], &w),
            ),
            _ => (r.tr_mul(&lin), r.tr_mul(&w)),
        };
        SpatialVector::new(l.x, l.y, l.z, a.x, a.y, a.z)
    }

    /// `^{B_p}F = ^{B_p}U_{B} ^{B}F` for this joint's placement `x`, with a plain coordinate rotation when
    /// the joint allows it.
    #[inline(always)]
    pub fn force_to_parent(&self, x: &Transform, f: &SpatialVector) -> SpatialVector {
        self.force_to_parent_as(self.class, x, f)
    }

    /// [`CompiledJoint::force_to_parent`] for a joint of class `class`.
    #[inline(always)]
    pub fn force_to_parent_as(
        &self,
        class: JointClass,
        x: &Transform,
        f: &SpatialVector,
    ) -> SpatialVector {
        let force = Vector3::new(f[0], f[1], f[2]);
        let moment = Vector3::new(f[3], f[4], f[5]);
        let r = &x.rotation;
        let (fo, mo) = match class {
            JointClass::PlainX => (
                rotate::<1, 2>(r[(1, 1)], r[(2, 1)], &force),
                rotate::<1, 2>(r[(1, 1)], r[(2, 1)], &moment),
            ),
            JointClass::PlainY => (
                rotate::<2, 0>(r[(2, 2)], r[(0, 2)], &force),
                rotate::<2, 0>(r[(2, 2)], r[(0, 2)], &moment),
            ),
            JointClass::PlainZ => (
                rotate::<0, 1>(r[(0, 0)], r[(1, 0)], &force),
                rotate::<0, 1>(r[(0, 0)], r[(1, 0)], &moment),
            ),
            _ => (r * force, r * moment),
        };
        let m = mo + x.translation.cross(&fo);
        SpatialVector::new(fo.x, fo.y, fo.z, m.x, m.y, m.z)
    }

    /// The motion subspace `S` (in {B}).
    #[inline]
    pub fn subspace(&self) -> SpatialVector {
        let mut s = SpatialVector::zeros();
        self.add_motion(&mut s, 1.0);
        s
    }

    /// `Sᵀ x`: the joint's share of a force (its effort), or of any spatial vector.
    #[inline(always)]
    pub fn project(&self, x: &SpatialVector) -> f64 {
        self.project_as(self.class, x)
    }

    /// [`CompiledJoint::project`] for a joint of class `class`.
    #[inline(always)]
    pub fn project_as(&self, class: JointClass, x: &SpatialVector) -> f64 {
        let a = &self.axis;
        match class {
            JointClass::PlainX | JointClass::AlignedX => self.sign * x[3],
            JointClass::PlainY | JointClass::AlignedY => self.sign * x[4],
            JointClass::PlainZ | JointClass::AlignedZ => self.sign * x[5],
            JointClass::Revolute => a.x * x[3] + a.y * x[4] + a.z * x[5],
            JointClass::Prismatic => a.x * x[0] + a.y * x[1] + a.z * x[2],
        }
    }

    /// `x += S · rate`.
    #[inline(always)]
    pub fn add_motion(&self, x: &mut SpatialVector, rate: f64) {
        self.add_motion_as(self.class, x, rate)
    }

    /// [`CompiledJoint::add_motion`] for a joint of class `class`.
    #[inline(always)]
    pub fn add_motion_as(&self, class: JointClass, x: &mut SpatialVector, rate: f64) {
        let a = &self.axis;
        match class {
            JointClass::PlainX | JointClass::AlignedX => x[3] += self.sign * rate,
            JointClass::PlainY | JointClass::AlignedY => x[4] += self.sign * rate,
            JointClass::PlainZ | JointClass::AlignedZ => x[5] += self.sign * rate,
            JointClass::Revolute => {
                x[3] += a.x * rate;
                x[4] += a.y * rate;
                x[5] += a.z * rate;
            }
            JointClass::Prismatic => {
                x[0] += a.x * rate;
                x[1] += a.y * rate;
                x[2] += a.z * rate;
            }
        }
    }

    /// `x += v ×_m (S · rate)`: the velocity-product term of an acceleration.
    #[inline(always)]
    pub fn add_motion_cross(&self, x: &mut SpatialVector, v: &SpatialVector, rate: f64) {
        self.add_motion_cross_as(self.class, x, v, rate)
    }

    /// [`CompiledJoint::add_motion_cross`] for a joint of class `class`.
    #[inline(always)]
    pub fn add_motion_cross_as(
        &self,
        class: JointClass,
        x: &mut SpatialVector,
        v: &SpatialVector,
        rate: f64,
    ) {
        match class {
            JointClass::PlainX | JointClass::AlignedX => {
                add_cross_aligned::<1, 2>(x, v, self.sign * rate)
            }
            JointClass::PlainY | JointClass::AlignedY => {
                add_cross_aligned::<2, 0>(x, v, self.sign * rate)
            }
            JointClass::PlainZ | JointClass::AlignedZ => {
                add_cross_aligned::<0, 1>(x, v, self.sign * rate)
            }
            JointClass::Revolute => {
                let eta = self.axis * rate;
                let lin = Vector3::new(v[0], v[1], v[2]).cross(&eta);
                let ang = Vector3::new(v[3], v[4], v[5]).cross(&eta);
                x[0] += lin.x;
                x[1] += lin.y;
                x[2] += lin.z;
                x[3] += ang.x;
                x[4] += ang.y;
                x[5] += ang.z;
            }
            JointClass::Prismatic => {
                // [v; ω] ×_m [a r; 0] = [ω × a r; 0].
                let lin = Vector3::new(v[3], v[4], v[5]).cross(&(self.axis * rate));
                x[0] += lin.x;
                x[1] += lin.y;
                x[2] += lin.z;
            }
        }
    }
}

/// `P R_axis(q)` for the coordinate axis whose two other columns are `I` and `K` (cyclic order):
/// the rotation mixes columns `I` and `K`, `(I, K) -> (c I + s K, c K - s I)`.
#[inline(always)]
fn rotate_columns<const I: usize, const K: usize>(
    p: &Matrix3<f64>,
    s: f64,
    c: f64,
) -> Matrix3<f64> {
    let mut r = *p;
    for row in 0..3 {
        let (ci, ck) = (p[(row, I)], p[(row, K)]);
        r[(row, I)] = ci * c + ck * s;
        r[(row, K)] = ck * c - ci * s;
    }
    r
}

/// `R u` for the rotation about the coordinate axis whose two other indices are `I` and `K` (cyclic),
/// with cosine `c` and sine `s`.
#[inline(always)]
fn rotate<const I: usize, const K: usize>(c: f64, s: f64, u: &Vector3<f64>) -> Vector3<f64> {
    let mut out = *u;
    out[I] = c * u[I] - s * u[K];
    out[K] = s * u[I] + c * u[K];
    out
}

/// `Rᵀ u` for the same rotation.
#[inline(always)]
fn rotate_back<const I: usize, const K: usize>(c: f64, s: f64, u: &Vector3<f64>) -> Vector3<f64> {
    let mut out = *u;
    out[I] = c * u[I] + s * u[K];
    out[K] = c * u[K] - s * u[I];
    out
}

/// `x += [v; ω] ×_m [0; e_axis r]` for the coordinate axis whose two other indices are `I` and `K`
/// (cyclic order): `u × e_axis = u_K e_I - u_I e_K`.
#[inline(always)]
fn add_cross_aligned<const I: usize, const K: usize>(
    x: &mut SpatialVector,
    v: &SpatialVector,
    r: f64,
) {
    x[I] += v[K] * r;
    x[K] -= v[I] * r;
    x[3 + I] += v[3 + K] * r;
    x[3 + K] -= v[3 + I] * r;
}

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

/// Generalized velocity of every body frame, `^{B}V = S q̇ + ^{B_p}U_{B}^T ^{B_p}V`; the root is at rest.
pub fn propagate_velocities(
    model: &Model,
    placements: &[Transform],
    qd: &[f64],
    velocities: &mut [SpatialVector],
) {
    velocities[0] = SpatialVector::zeros();
    for (j, joint) in model.compiled_joints().iter().enumerate() {
        let b = j + 1;
        let mut v = joint.velocity_to_child(&placements[b], &velocities[joint.parent]);
        joint.add_motion(&mut v, qd[j]);
        velocities[b] = v;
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
    for (j, joint) in model.compiled_joints().iter().enumerate() {
        let b = j + 1;
        let x = &placements[b];
        let carried = joint.velocity_to_child(x, &velocities_r[joint.parent]);
        let mut a = joint.velocity_to_child(x, &accelerations_r[joint.parent]);
        joint.add_motion(&mut a, qdd_r[j]);
        joint.add_motion_cross(&mut a, &carried, qd[j]);
        accelerations_r[b] = a;
        let mut v = carried;
        joint.add_motion(&mut v, qd_r[j]);
        velocities_r[b] = v;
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
        // With q̇_r = q̇ and q̈_r = q̈ the required motion is the actual one.
        let mut pl = vec![Transform::identity(); nb];
        update_placements(&m, &q, &mut pl);
        let mut actual_v = vec![SpatialVector::zeros(); nb];
        let mut actual_a = vec![SpatialVector::zeros(); nb];
        propagate_required_motion(
            &m,
            &pl,
            &qd,
            &qd,
            &qdd,
            &SpatialVector::zeros(),
            &mut actual_v,
            &mut actual_a,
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
            let mut pl = vec![Transform::identity(); nb];
            update_placements(&m, &qt, &mut pl);
            let mut vr = vec![SpatialVector::zeros(); nb];
            let mut ar = vec![SpatialVector::zeros(); nb];
            propagate_required_motion(
                &m,
                &pl,
                &qd,
                &rt,
                &qdd_r,
                &SpatialVector::zeros(),
                &mut vr,
                &mut ar,
            );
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

    /// Every compiled joint form agrees with the joint's own placement, subspace and cross product.
    #[test]
    fn compiled_joints_match_the_description() {
        let urdf = r#"<robot name="axes">
          <link name="l0"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/>
          <link name="l5"/><link name="l6"/><link name="l7"/><link name="l8"/><link name="l9"/>
          <joint name="x" type="revolute"><parent link="l0"/><child link="l1"/><origin xyz="0.1 0 0.3" rpy="0.2 -0.4 0.1"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
          <joint name="y" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="0 0.2 0" rpy="0.5 0 0.3"/><axis xyz="0 1 0"/></joint>
          <joint name="z" type="continuous"><parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0.1" rpy="0 0.7 0"/><axis xyz="0 0 1"/></joint>
          <joint name="mz" type="continuous"><parent link="l3"/><child link="l4"/><origin xyz="0 0 0.1" rpy="-0.3 0.2 0.9"/><axis xyz="0 0 -1"/></joint>
          <joint name="my" type="continuous"><parent link="l4"/><child link="l5"/><origin xyz="0 0 0.1"/><axis xyz="0 -1 0"/></joint>
          <joint name="g" type="continuous"><parent link="l5"/><child link="l6"/><origin xyz="0.1 0.1 0.1" rpy="1 2 3"/><axis xyz="0 0.6 0.8"/></joint>
          <joint name="p" type="prismatic"><parent link="l6"/><child link="l7"/><origin xyz="0 0.1 0" rpy="0.3 0.2 0.1"/><axis xyz="0.48 0.6 0.64"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
          <joint name="ux" type="continuous"><parent link="l7"/><child link="l8"/><origin xyz="0.2 0 0.1"/><axis xyz="1 0 0"/></joint>
          <joint name="uz" type="continuous"><parent link="l8"/><child link="l9"/><origin xyz="0 0.3 0"/><axis xyz="0 0 1"/></joint>
        </robot>"#;
        let m = Model::from_urdf_str(urdf, "<string>").unwrap();
        let v = SpatialVector::new(0.3, -0.7, 0.2, 1.1, -0.4, 0.9);
        for (joint, compiled) in m.joints().iter().zip(m.compiled_joints()) {
            for q in [-2.5, -0.3, 0.0, 0.8, 3.1] {
                let ours = compiled.placement_at(q);
                let theirs = joint.placement_at(q);
                assert_relative_eq!(ours.rotation, theirs.rotation, epsilon = 1e-14);
                assert_relative_eq!(ours.translation, theirs.translation, epsilon = 1e-14);
            }
            assert_relative_eq!(compiled.subspace(), joint.motion_subspace, epsilon = 0.0);
            let motion = compiled.motion_at(0.9);
            let expected = joint.motion(0.9);
            assert_relative_eq!(motion.rotation, expected.rotation, epsilon = 1e-14);
            assert_relative_eq!(motion.translation, expected.translation, epsilon = 1e-14);
            let x = compiled.placement_at(0.9);
            assert_relative_eq!(
                compiled.velocity_to_child(&x, &v),
                x.velocity_to_child(&v),
                epsilon = 1e-15
            );
            assert_relative_eq!(
                compiled.force_to_parent(&x, &v),
                x.force_to_parent(&v),
                epsilon = 1e-15
            );
            assert_relative_eq!(
                compiled.project(&v),
                joint.motion_subspace.dot(&v),
                epsilon = 1e-15
            );
            let mut x = v;
            compiled.add_motion_cross(&mut x, &v.map(|e| e * 0.5 - 0.1), 1.7);
            let expected = v + crate::spatial::motion_cross(
                &v.map(|e| e * 0.5 - 0.1),
                &(joint.motion_subspace * 1.7),
            );
            assert_relative_eq!(x, expected, epsilon = 1e-14);
        }
        let kinds: Vec<_> = m
            .compiled_joints()
            .iter()
            .map(|c| match c.motion {
                JointMotion::RevoluteAligned { axis, sign } => format!("{axis}{sign}"),
                JointMotion::Revolute { .. } => "r".to_string(),
                JointMotion::Prismatic { .. } => "p".to_string(),
            })
            .collect();
        assert_eq!(
            kinds,
            ["01", "11", "21", "2-1", "1-1", "r", "p", "01", "21"]
        );
        let classes: Vec<_> = m.compiled_joints().iter().map(|c| c.class).collect();
        use JointClass::*;
        assert_eq!(
            classes,
            [
                AlignedX, AlignedY, AlignedZ, AlignedZ, PlainY, Revolute, Prismatic, PlainX, PlainZ
            ]
        );
        for class in classes {
            assert_eq!(JointClass::from_code(class.code()), class);
        }
        let unrotated: Vec<_> = m.compiled_joints().iter().map(|c| c.unrotated).collect();
        assert_eq!(
            unrotated,
            [false, false, false, false, true, false, false, true, true]
        );
    }
}

//! The compiled joint: how one movable joint moves its body, in the form every numeric pass uses, and the
//! dispatch that compiles each pass's loop body once per joint class.
//!
//! A joint is matched as an enum: revolute about a coordinate axis (the common case, where `S` picks one
//! component and the placement needs one `sin`/`cos` and a rotation of two columns), with or without a
//! constant frame rotation, revolute about any axis (Rodrigues' formula with precomputed products), or
//! prismatic. The root body's own joint to the world is either a weld or a free 6-DoF joint (`S = I₆`);
//! it enters the passes as the root's velocity and acceleration ([`crate::kinematics::Root`]).

use nalgebra::{Matrix3, Vector3};

use crate::description::JointKind;
use crate::model::Joint;
use crate::spatial::{SpatialVector, Transform, sin_cos, skew};

/// `specialized!(class, f(args...))` calls `f::<C>(args...)` with `C` the code of the [`JointClass`]
/// `class`: each loop body is compiled once per class, with every joint operation inside it fixed at
/// compile time (a body `f::<C>` turns `C` back into its class with [`JointClass::from_code`]).
#[macro_export]
macro_rules! specialized {
    ($class:expr, $f:ident($($arg:expr),* $(,)?)) => {
        match $class {
            $crate::joint::JointClass::PlainX => $f::<0>($($arg),*),
            $crate::joint::JointClass::PlainY => $f::<1>($($arg),*),
            $crate::joint::JointClass::PlainZ => $f::<2>($($arg),*),
            $crate::joint::JointClass::AlignedX => $f::<3>($($arg),*),
            $crate::joint::JointClass::AlignedY => $f::<4>($($arg),*),
            $crate::joint::JointClass::AlignedZ => $f::<5>($($arg),*),
            $crate::joint::JointClass::Revolute => $f::<6>($($arg),*),
            $crate::joint::JointClass::Prismatic => $f::<7>($($arg),*),
        }
    };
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

/// One movable joint in the form the numeric passes use: parent body, class, constant placement, axis
/// and sign, and the products its class precomputes.
///
/// Joint `j` drives body `j + 1`, so only the parent is stored. Every operation comes in two forms: one
/// that matches the joint's own [`CompiledJoint::class`], and one (`*_as`) that takes the class as an
/// argument, for loop bodies compiled once per class ([`specialized!`](crate::specialized)).
// `repr(C)` keeps what every pass reads together at the front, ahead of the larger precomputed products.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct CompiledJoint {
    /// The parent body.
    pub parent: usize,
    /// The specialized form.
    pub class: JointClass,
    /// ±1: the direction of an axis-aligned revolute joint's axis (1 for the other classes).
    pub sign: f64,
    /// `^{B_p}T_{T}`: placement of the joint frame in the parent body's frame (constant).
    pub placement: Transform,
    /// The unit axis `a` in the joint frame (`S = [0; a]` revolute, `[a; 0]` prismatic).
    pub axis: Vector3<f64>,
    /// `P a`, with `P` the constant rotation: a prismatic joint's direction of travel in the parent
    /// body's frame.
    pub direction: Vector3<f64>,
    /// `P (a×)`: the sine term of a general revolute joint's rotation
    /// `P + sin q · P (a×) + (1 - cos q) · P (a×)²` (zero for the other classes).
    pub sin_term: Matrix3<f64>,
    /// `P (a×)²`: the versine term of the same rotation (zero for the other classes).
    pub versine_term: Matrix3<f64>,
}

impl CompiledJoint {
    /// Compiles one joint of a model.
    pub fn new(joint: &Joint) -> CompiledJoint {
        let a = joint.axis;
        let p = joint.placement.rotation;
        let unrotated = p == Matrix3::identity();
        let aligned = (0..3).find(|&k| (0..3).all(|i| i == k || a[i] == 0.0) && a[k].abs() == 1.0);
        let (class, sign) = match (joint.kind, aligned) {
            (JointKind::Prismatic, _) => (JointClass::Prismatic, 1.0),
            (_, Some(k)) => (
                JointClass::from_code(k as u8 + if unrotated { 0 } else { 3 }),
                a[k],
            ),
            (_, None) => (JointClass::Revolute, 1.0),
        };
        let (sin_term, versine_term) = if class == JointClass::Revolute {
            let k = skew(&a);
            (p * k, p * k * k)
        } else {
            (Matrix3::zeros(), Matrix3::zeros())
        };
        CompiledJoint {
            parent: joint.parent_body,
            class,
            sign,
            placement: joint.placement,
            axis: a,
            direction: p * a,
            sin_term,
            versine_term,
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
                let (s, c) = sin_cos(q);
                Transform::new(
                    p.rotation + self.sin_term * s + self.versine_term * (1.0 - c),
                    t,
                )
            }
            JointClass::Prismatic => Transform::new(p.rotation, t + self.direction * q),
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
                let k = skew(&self.axis);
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

    /// `^{B}V = ^{B_p}U_{B}^T ^{B_p}V` for this joint, of class `class`, at its placement `x` (from
    /// [`CompiledJoint::placement_at`]), with a plain coordinate rotation when the class allows it.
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

    /// `^{B_p}F = ^{B_p}U_{B} ^{B}F` for this joint, of class `class`, at its placement `x`, with a plain
    /// coordinate rotation when the class allows it.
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
        self.add_motion_as(self.class, &mut s, 1.0);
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

    /// `x += S · rate` for this joint, of class `class`.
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

    /// `x += v ×_m (S · rate)` for this joint, of class `class`: the velocity-product term of an
    /// acceleration.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;
    use approx::assert_relative_eq;

    /// The joint's motion written out: a rotation about its axis (Rodrigues, `Transform::rotation_about`) or
    /// a translation along it, and `S = [0; a]` or `[a; 0]`.
    fn motion_of(joint: &Joint, q: f64) -> (Transform, SpatialVector) {
        let a = joint.axis;
        if joint.kind == JointKind::Prismatic {
            let s = SpatialVector::new(a.x, a.y, a.z, 0.0, 0.0, 0.0);
            (Transform::translation(a * q), s)
        } else {
            let s = SpatialVector::new(0.0, 0.0, 0.0, a.x, a.y, a.z);
            (Transform::rotation_about(&a, q), s)
        }
    }

    /// Every compiled joint form agrees with the joint's motion written out: placement, subspace, the
    /// transforms of velocities and forces, and the cross product.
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
                let theirs = joint.placement.compose(&motion_of(joint, q).0);
                assert_relative_eq!(ours.rotation, theirs.rotation, epsilon = 1e-14);
                assert_relative_eq!(ours.translation, theirs.translation, epsilon = 1e-14);
            }
            let (expected, subspace) = motion_of(joint, 0.9);
            assert_relative_eq!(compiled.subspace(), subspace, epsilon = 0.0);
            let motion = compiled.motion_at(0.9);
            assert_relative_eq!(motion.rotation, expected.rotation, epsilon = 1e-14);
            assert_relative_eq!(motion.translation, expected.translation, epsilon = 1e-14);
            let x = compiled.placement_at(0.9);
            assert_relative_eq!(
                compiled.velocity_to_child_as(compiled.class, &x, &v),
                x.velocity_to_child(&v),
                epsilon = 1e-15
            );
            assert_relative_eq!(
                compiled.force_to_parent_as(compiled.class, &x, &v),
                x.force_to_parent(&v),
                epsilon = 1e-15
            );
            assert_relative_eq!(compiled.project(&v), subspace.dot(&v), epsilon = 1e-15);
            let mut x = v;
            compiled.add_motion_cross_as(compiled.class, &mut x, &v.map(|e| e * 0.5 - 0.1), 1.7);
            let expected =
                v + crate::spatial::motion_cross(&v.map(|e| e * 0.5 - 0.1), &(subspace * 1.7));
            assert_relative_eq!(x, expected, epsilon = 1e-14);
        }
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
        let signs: Vec<_> = m.compiled_joints().iter().map(|c| c.sign).collect();
        assert_eq!(signs, [1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0]);
    }
}

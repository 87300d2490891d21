//! 6-D spatial algebra in VDC's linear-first convention.
//!
//! A generalized velocity is `V = [v; ω]` (velocity of the frame's origin and angular velocity, both in the
//! frame) and a generalized force is `F = [f; m]` (force and moment about the frame's origin, in the frame).
//! A [`Transform`] holds the placement of a frame {B} in a frame {A}: `rotation = ^A R_B` and
//! `translation = ^A r_AB`. Its [`Transform::u_matrix`] is Zhu's force/velocity transformation matrix
//!
//! ```text
//!          [ ^A R_B              0      ]
//! ^A U_B = [                            ],   ^A F = ^A U_B ^B F,   ^B V = ^A U_B^T ^A V.
//!          [ (^A r_AB ×) ^A R_B  ^A R_B ]
//! ```
//!
//! The hot paths never build the 6×6 matrix: [`Transform::force_to_parent`] and
//! [`Transform::velocity_to_child`] apply it as a rotation and a cross product.

use nalgebra::{Matrix3, Matrix6, Rotation3, Unit, Vector3, Vector6};

/// A 6-D generalized velocity `[v; ω]` or force `[f; m]`.
pub type SpatialVector = Vector6<f64>;

/// The linear (first) half of a spatial vector.
#[inline(always)]
pub fn linear(x: &SpatialVector) -> Vector3<f64> {
    Vector3::new(x[0], x[1], x[2])
}

/// The angular (second) half of a spatial vector.
#[inline(always)]
pub fn angular(x: &SpatialVector) -> Vector3<f64> {
    Vector3::new(x[3], x[4], x[5])
}

/// Joins a linear and an angular half into a spatial vector.
#[inline(always)]
pub fn spatial(lin: &Vector3<f64>, ang: &Vector3<f64>) -> SpatialVector {
    Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}

/// `(sin x, cos x)`, inlined: one shared reduction by π/2 and two short polynomials, within a couple of
/// units in the last place of the library functions for `|x| < 10⁶` (beyond, it defers to them).
///
/// The joint placements need one sine and cosine per joint per pass; a library call there would also
/// make every live floating-point register spill around it.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // π/2 split in a 33-bit head (exact products with any reduction count below 2²⁰) and its remainder.
    const PIO2_HI: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
    const PIO2_LO: f64 = 6.077_100_506_506_192e-11;
    // Adding and subtracting 1.5·2⁵² rounds to the nearest integer.
    const ROUNDER: f64 = 6_755_399_441_055_744.0;
    if x.is_nan() || x.abs() >= 1e6 {
        return x.sin_cos();
    }
    let k = (x * std::f64::consts::FRAC_2_PI + ROUNDER) - ROUNDER;
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let z = r * r;
    // Taylor series to r¹⁷ and r¹⁸: on |r| ≤ π/4 the first omitted terms are below 1e-19.
    let sin = r + r
        * z
        * (-1.0 / 6.0
            + z * (1.0 / 120.0
                + z * (-1.0 / 5040.0
                    + z * (1.0 / 362_880.0
                        + z * (-1.0 / 39_916_800.0
                            + z * (1.0 / 6_227_020_800.0
                                + z * (-1.0 / 1_307_674_368_000.0
                                    + z * (1.0 / 355_687_428_096_000.0))))))));
    let cos = 1.0 - 0.5 * z
        + z * z
            * (1.0 / 24.0
                + z * (-1.0 / 720.0
                    + z * (1.0 / 40_320.0
                        + z * (-1.0 / 3_628_800.0
                            + z * (1.0 / 479_001_600.0
                                + z * (-1.0 / 87_178_291_200.0
                                    + z * (1.0 / 20_922_789_888_000.0
                                        + z * (-1.0 / 6_402_373_705_728_000.0))))))));
    // Quadrant k mod 4: (sin, cos) → (s, c), (c, -s), (-s, -c), (-c, s), chosen without branches.
    let quadrant = k as i64 as u64;
    let odd = (quadrant & 1).wrapping_neg();
    let sign = (quadrant & 2) << 62;
    let (sb, cb) = (sin.to_bits(), cos.to_bits());
    let s = (sb & !odd) | (cb & odd);
    let c = (cb & !odd) | ((sb ^ (1 << 63)) & odd);
    (f64::from_bits(s ^ sign), f64::from_bits(c ^ sign))
}

/// The skew matrix `(r ×)` with `(r ×) u = r × u`.
#[inline]
pub fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// Motion cross product, linear first: `[v; ω] ×_m [u; η] = [ω × u + v × η; ω × η]`.
#[inline]
pub fn motion_cross(a: &SpatialVector, b: &SpatialVector) -> SpatialVector {
    let (v, w) = (linear(a), angular(a));
    let (u, eta) = (linear(b), angular(b));
    spatial(&(w.cross(&u) + v.cross(&eta)), &w.cross(&eta))
}

/// Force cross product, linear first: `[v; ω] ×* [f; n] = [ω × f; ω × n + v × f]`.
#[inline]
pub fn force_cross(a: &SpatialVector, f: &SpatialVector) -> SpatialVector {
    let (v, w) = (linear(a), angular(a));
    let (force, moment) = (linear(f), angular(f));
    spatial(&w.cross(&force), &(w.cross(&moment) + v.cross(&force)))
}

/// Placement of a frame {B} relative to a frame {A}: `^A R_B` and `^A r_AB` (from A's origin to B's, in A).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// `^A R_B`: maps B-coordinates to A-coordinates.
    pub rotation: Matrix3<f64>,
    /// `^A r_AB`: B's origin seen from A's origin, in A.
    pub translation: Vector3<f64>,
}

/// The identity placement.
impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity placement (the two frames coincide).
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A placement from its rotation `^A R_B` and translation `^A r_AB`.
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// A URDF `<origin xyz rpy>`: translation `xyz`, rotation `Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let rotation = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner();
        Self::new(rotation, Vector3::from(xyz))
    }

    /// A rotation by `angle` about the unit `axis`, with no translation.
    pub fn rotation_about(axis: &Vector3<f64>, angle: f64) -> Self {
        let rotation = Rotation3::from_axis_angle(&Unit::new_unchecked(*axis), angle).into_inner();
        Self::new(rotation, Vector3::zeros())
    }

    /// A pure translation.
    pub fn translation(offset: Vector3<f64>) -> Self {
        Self::new(Matrix3::identity(), offset)
    }

    /// `^A T_C = ^A T_B · ^B T_C`, with `self = ^A T_B`.
    #[inline(always)]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * other.rotation,
            translation: self.translation + self.rotation * other.translation,
        }
    }

    /// `^B T_A` from `self = ^A T_B`.
    #[inline]
    pub fn inverse(&self) -> Transform {
        let rt = self.rotation.transpose();
        Transform {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// A point given in B, expressed in A.
    #[inline]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.translation + self.rotation * p
    }

    /// Zhu's `^A U_B` (6×6), mapping forces in B to forces in A.
    pub fn u_matrix(&self) -> Matrix6<f64> {
        let mut u = Matrix6::zeros();
        let lower_left = skew(&self.translation) * self.rotation;
        u.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        u.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotation);
        u.fixed_view_mut::<3, 3>(3, 0).copy_from(&lower_left);
        u
    }

    /// `^A F = ^A U_B ^B F`: a force at B expressed as the equivalent force at A.
    #[inline(always)]
    pub fn force_to_parent(&self, f_b: &SpatialVector) -> SpatialVector {
        let f = self.rotation * linear(f_b);
        let m = self.rotation * angular(f_b) + self.translation.cross(&f);
        spatial(&f, &m)
    }

    /// `^B F = (^A U_B)^{-1} ^A F`: a force at A expressed at B.
    #[inline(always)]
    pub fn force_to_child(&self, f_a: &SpatialVector) -> SpatialVector {
        let f = linear(f_a);
        let m = angular(f_a) - self.translation.cross(&f);
        spatial(&self.rotation.tr_mul(&f), &self.rotation.tr_mul(&m))
    }

    /// `^B V = ^A U_B^T ^A V`: the velocity of frame B on the same rigid body as A.
    #[inline(always)]
    pub fn velocity_to_child(&self, v_a: &SpatialVector) -> SpatialVector {
        let w = angular(v_a);
        let v = linear(v_a) + w.cross(&self.translation);
        spatial(&self.rotation.tr_mul(&v), &self.rotation.tr_mul(&w))
    }

    /// `^A V = (^A U_B^T)^{-1} ^B V`: the velocity of frame A from that of B on the same body.
    #[inline(always)]
    pub fn velocity_to_parent(&self, v_b: &SpatialVector) -> SpatialVector {
        let w = self.rotation * angular(v_b);
        let v = self.rotation * linear(v_b) - w.cross(&self.translation);
        spatial(&v, &w)
    }

    /// Largest absolute entry among the rotation and translation (for finiteness checks).
    pub fn is_finite(&self) -> bool {
        self.rotation.iter().all(|x| x.is_finite())
            && self.translation.iter().all(|x| x.is_finite())
    }
}

/// Reduces a 6×6 U-matrix to the planar 3×3 form on `[v_x, v_y, ω_z]` used by planar VDC papers.
///
/// Valid when both frames' z axes are parallel to the plane's normal; the entries are the rows and columns
/// 0, 1 and 5 of the spatial matrix.
pub fn planar_u(u: &Matrix6<f64>) -> Matrix3<f64> {
    const PLANAR: [usize; 3] = [0, 1, 5];
    Matrix3::from_fn(|r, c| u[(PLANAR[r], PLANAR[c])])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sample_transform() -> Transform {
        Transform::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -0.7, 1.1])
    }

    #[test]
    fn applied_forms_match_the_u_matrix() {
        let t = sample_transform();
        let u = t.u_matrix();
        let x = Vector6::new(0.1, -2.0, 0.7, 1.5, 0.3, -0.9);
        assert_relative_eq!(t.force_to_parent(&x), u * x, epsilon = 1e-14);
        assert_relative_eq!(t.velocity_to_child(&x), u.transpose() * x, epsilon = 1e-14);
        let inv = u.try_inverse().expect("U is invertible");
        assert_relative_eq!(t.force_to_child(&x), inv * x, epsilon = 1e-13);
        assert_relative_eq!(
            t.velocity_to_parent(&x),
            inv.transpose() * x,
            epsilon = 1e-13
        );
    }

    #[test]
    fn composition_and_inverse() {
        let a = sample_transform();
        let b = Transform::from_xyz_rpy([-1.0, 0.2, 0.1], [0.0, 0.3, -0.2]);
        assert_relative_eq!(
            a.compose(&b).u_matrix(),
            a.u_matrix() * b.u_matrix(),
            epsilon = 1e-13
        );
        assert_relative_eq!(
            a.inverse().u_matrix(),
            a.u_matrix().try_inverse().unwrap(),
            epsilon = 1e-13
        );
    }

    #[test]
    fn power_is_invariant() {
        let t = sample_transform();
        let v_a = Vector6::new(0.3, 0.1, -0.4, 0.2, -1.2, 0.8);
        let f_b = Vector6::new(2.0, -1.0, 0.5, 0.1, 0.4, -0.3);
        let p_a = v_a.dot(&t.force_to_parent(&f_b));
        let p_b = t.velocity_to_child(&v_a).dot(&f_b);
        assert_relative_eq!(p_a, p_b, epsilon = 1e-14);
    }

    #[test]
    fn cross_products_are_dual() {
        let a = Vector6::new(0.3, 0.1, -0.4, 0.2, -1.2, 0.8);
        let b = Vector6::new(-0.5, 0.7, 0.2, 0.9, 0.1, -0.3);
        let f = Vector6::new(2.0, -1.0, 0.5, 0.1, 0.4, -0.3);
        // (a ×_m b)·f = -b·(a ×* f)
        assert_relative_eq!(
            motion_cross(&a, &b).dot(&f),
            -b.dot(&force_cross(&a, &f)),
            epsilon = 1e-14
        );
    }

    #[test]
    fn urdf_rpy_is_fixed_axis_xyz() {
        let t = Transform::from_xyz_rpy([0.0; 3], [0.1, 0.2, 0.3]);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.1);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), 0.2);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3);
        assert_relative_eq!(t.rotation, (rz * ry * rx).into_inner(), epsilon = 1e-15);
    }

    #[test]
    fn sin_cos_matches_the_library() {
        let mut worst = 0.0f64;
        let mut x = -1000.0;
        while x < 1000.0 {
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
            x += 0.000_731;
        }
        for x in [
            0.0,
            -0.0,
            1e-300,
            1e-8,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
            -std::f64::consts::FRAC_PI_4,
            123_456.7,
            999_999.0,
            1e7,
            f64::INFINITY,
        ] {
            let (s, c) = sin_cos(x);
            let (ls, lc) = x.sin_cos();
            assert!(
                (s.is_nan() && ls.is_nan()) || (s - ls).abs().max((c - lc).abs()) <= 4.5e-16,
                "{x}"
            );
        }
        assert!(worst <= 4.5e-16, "worst error {worst:e}");
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }
}

//! The articulated-body inertia of the forward dynamics: a symmetric spatial inertia kept as three 3×3
//! blocks, carried to a parent body (`U I Uᵀ`) as a rotation of each block followed by the translation's
//! cross products, never as 6×6 products. Its own module because the dynamics workspace that every
//! algorithm shares holds one per body: so inverse and forward dynamics do not import each other.

use nalgebra::{Matrix3, Matrix6, Vector3};
use vdc_graph::joint::{CompiledJoint, JointClass};
use vdc_graph::spatial::{SpatialVector, Transform, angular, linear, spatial};

use crate::rigid_body::RigidBodyInertia;

/// A symmetric 3×3 matrix by its six independent entries.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Symmetric3 {
    pub(crate) xx: f64,
    pub(crate) yy: f64,
    pub(crate) zz: f64,
    pub(crate) xy: f64,
    pub(crate) xz: f64,
    pub(crate) yz: f64,
}

impl Symmetric3 {
    pub(crate) fn from_matrix(m: &Matrix3<f64>) -> Self {
        Self {
            xx: m[(0, 0)],
            yy: m[(1, 1)],
            zz: m[(2, 2)],
            xy: 0.5 * (m[(0, 1)] + m[(1, 0)]),
            xz: 0.5 * (m[(0, 2)] + m[(2, 0)]),
            yz: 0.5 * (m[(1, 2)] + m[(2, 1)]),
        }
    }

    pub(crate) fn to_matrix(self) -> Matrix3<f64> {
        Matrix3::new(
            self.xx, self.xy, self.xz, self.xy, self.yy, self.yz, self.xz, self.yz, self.zz,
        )
    }

    #[inline(always)]
    pub(crate) fn mul(&self, v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            self.xx * v.x + self.xy * v.y + self.xz * v.z,
            self.xy * v.x + self.yy * v.y + self.yz * v.z,
            self.xz * v.x + self.yz * v.y + self.zz * v.z,
        )
    }

    /// Column `k` (= row `k`).
    #[inline(always)]
    pub(crate) fn column(&self, k: usize) -> Vector3<f64> {
        match k {
            0 => Vector3::new(self.xx, self.xy, self.xz),
            1 => Vector3::new(self.xy, self.yy, self.yz),
            _ => Vector3::new(self.xz, self.yz, self.zz),
        }
    }

    /// `self -= a bᵀ` for `a bᵀ` known to be symmetric (here `a = u`, `b = u / d`).
    #[inline(always)]
    pub(crate) fn sub_outer(&mut self, a: &Vector3<f64>, b: &Vector3<f64>) {
        self.xx -= a.x * b.x;
        self.yy -= a.y * b.y;
        self.zz -= a.z * b.z;
        self.xy -= a.x * b.y;
        self.xz -= a.x * b.z;
        self.yz -= a.y * b.z;
    }

    /// `R S Rᵀ`.
    #[inline(always)]
    pub(crate) fn rotated(&self, r: &Matrix3<f64>) -> Symmetric3 {
        // M = R S, column by column; then only the upper triangle of M Rᵀ.
        let m0 = r * self.column(0);
        let m1 = r * self.column(1);
        let m2 = r * self.column(2);
        let row = |i: usize| Vector3::new(r[(i, 0)], r[(i, 1)], r[(i, 2)]);
        let (r0, r1, r2) = (row(0), row(1), row(2));
        // (M Rᵀ)_ij = Σ_k M_ik R_jk = (m0 R_j0 + m1 R_j1 + m2 R_j2)_i
        let c0 = m0 * r0.x + m1 * r0.y + m2 * r0.z;
        let c1 = m0 * r1.x + m1 * r1.y + m2 * r1.z;
        Symmetric3 {
            xx: c0.x,
            xy: c0.y,
            xz: c0.z,
            yy: c1.y,
            yz: c1.z,
            zz: m0.z * r2.x + m1.z * r2.y + m2.z * r2.z,
        }
    }

    /// Entry `(i, j)` of the full matrix.
    #[inline(always)]
    pub(crate) fn get(&self, i: usize, j: usize) -> f64 {
        match (i.min(j), i.max(j)) {
            (0, 0) => self.xx,
            (1, 1) => self.yy,
            (2, 2) => self.zz,
            (0, 1) => self.xy,
            (0, 2) => self.xz,
            _ => self.yz,
        }
    }

    /// Sets entry `(i, j)` (and `(j, i)`).
    #[inline(always)]
    pub(crate) fn set(&mut self, i: usize, j: usize, value: f64) {
        match (i.min(j), i.max(j)) {
            (0, 0) => self.xx = value,
            (1, 1) => self.yy = value,
            (2, 2) => self.zz = value,
            (0, 1) => self.xy = value,
            (0, 2) => self.xz = value,
            _ => self.yz = value,
        }
    }

    /// `R S Rᵀ` for the rotation by the angle with cosine `c` and sine `s` about the coordinate axis `J`
    /// whose two other indices are `I` and `K` in cyclic order (`R_II = R_KK = c`, `R_KI = s = -R_IK`).
    #[inline(always)]
    pub(crate) fn rotated_about<const I: usize, const K: usize, const J: usize>(
        &self,
        c: f64,
        s: f64,
    ) -> Symmetric3 {
        let (ii, kk, ik) = (self.get(I, I), self.get(K, K), self.get(I, K));
        let (ij, kj) = (self.get(I, J), self.get(K, J));
        let (cc, ss, cs) = (c * c, s * s, c * s);
        let mut out = *self;
        out.set(I, I, cc * ii - 2.0 * cs * ik + ss * kk);
        out.set(K, K, ss * ii + 2.0 * cs * ik + cc * kk);
        out.set(I, K, cs * (ii - kk) + (cc - ss) * ik);
        out.set(I, J, c * ij - s * kj);
        out.set(K, J, s * ij + c * kj);
        out
    }

    #[inline(always)]
    pub(crate) fn add_assign(&mut self, o: &Symmetric3) {
        self.xx += o.xx;
        self.yy += o.yy;
        self.zz += o.zz;
        self.xy += o.xy;
        self.xz += o.xz;
        self.yz += o.yz;
    }
}

/// A symmetric spatial inertia `[[A, B], [Bᵀ, C]]` (linear first), as the articulated-body algorithm
/// accumulates it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ArticulatedInertia {
    pub(crate) a: Symmetric3,
    pub(crate) b: Matrix3<f64>,
    pub(crate) c: Symmetric3,
}

impl Default for ArticulatedInertia {
    fn default() -> Self {
        Self {
            a: Symmetric3::default(),
            b: Matrix3::zeros(),
            c: Symmetric3::default(),
        }
    }
}

impl ArticulatedInertia {
    /// Becomes the rigid body's `M_A = [[m I, -(h×)], [(h×), I_O]]`, in place.
    #[inline(always)]
    pub(crate) fn set_rigid(&mut self, inertia: &RigidBodyInertia) {
        let m = inertia.mass;
        let h = inertia.first_moment;
        let io = &inertia.inertia_origin;
        self.a = Symmetric3 {
            xx: m,
            yy: m,
            zz: m,
            xy: 0.0,
            xz: 0.0,
            yz: 0.0,
        };
        self.b = Matrix3::new(0.0, h.z, -h.y, -h.z, 0.0, h.x, h.y, -h.x, 0.0);
        self.c = Symmetric3::from_matrix(io);
    }

    /// The full 6×6 matrix.
    pub(crate) fn to_matrix(self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&self.a.to_matrix());
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&self.b);
        m.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&self.b.transpose());
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&self.c.to_matrix());
        m
    }

    /// `I x`.
    #[inline(always)]
    pub(crate) fn mul(&self, x: &SpatialVector) -> SpatialVector {
        let (l, w) = (linear(x), angular(x));
        spatial(
            &(self.a.mul(&l) + self.b * w),
            &(self.b.tr_mul(&l) + self.c.mul(&w)),
        )
    }

    /// `I S`.
    #[inline(always)]
    pub(crate) fn mul_subspace(&self, class: JointClass, joint: &CompiledJoint) -> SpatialVector {
        let (sign, a) = (joint.sign, &joint.axis);
        let column = |k: usize| spatial(&(self.b.column(k) * sign), &(self.c.column(k) * sign));
        match class {
            JointClass::PlainX | JointClass::AlignedX => column(0),
            JointClass::PlainY | JointClass::AlignedY => column(1),
            JointClass::PlainZ | JointClass::AlignedZ => column(2),
            JointClass::Revolute => spatial(&(self.b * a), &self.c.mul(a)),
            JointClass::Prismatic => spatial(&self.a.mul(a), &self.b.tr_mul(a)),
        }
    }

    /// `I - u uᵀ / d`, given `u` and `u / d`.
    #[inline(always)]
    pub(crate) fn reduce(&mut self, u: &SpatialVector, u_over_d: &SpatialVector) {
        let (ul, uw) = (linear(u), angular(u));
        let (kl, kw) = (linear(u_over_d), angular(u_over_d));
        self.a.sub_outer(&ul, &kl);
        self.b -= ul * kw.transpose();
        self.c.sub_outer(&uw, &kw);
    }

    /// `self += U I Uᵀ` with `U = [[R, 0], [(r×) R, R]]` the transform `x` of the child's frame; the
    /// rotation is a plain rotation about a coordinate axis when `joint` says so.
    #[inline(always)]
    pub(crate) fn add_transformed(
        &mut self,
        child: &ArticulatedInertia,
        x: &Transform,
        class: JointClass,
    ) {
        let r = &x.rotation;
        // Rotation: A1 = R A Rᵀ, B1 = R B Rᵀ, C1 = R C Rᵀ.
        let (a1, b1, c1) = match class {
            JointClass::PlainX => child.rotated_about::<1, 2, 0>(r[(1, 1)], r[(2, 1)]),
            JointClass::PlainY => child.rotated_about::<2, 0, 1>(r[(2, 2)], r[(0, 2)]),
            JointClass::PlainZ => child.rotated_about::<0, 1, 2>(r[(0, 0)], r[(1, 0)]),
            _ => (
                child.a.rotated(r),
                r * child.b * r.transpose(),
                child.c.rotated(r),
            ),
        };
        self.add_translated(&a1, &b1, &c1, &x.translation);
    }

    /// The three blocks rotated about a coordinate axis (see [`Symmetric3::rotated_about`]).
    #[inline(always)]
    pub(crate) fn rotated_about<const I: usize, const K: usize, const J: usize>(
        &self,
        c: f64,
        s: f64,
    ) -> (Symmetric3, Matrix3<f64>, Symmetric3) {
        // R B Rᵀ: rows I and K mix, then columns I and K.
        let mut b = self.b;
        for col in 0..3 {
            let (bi, bk) = (b[(I, col)], b[(K, col)]);
            b[(I, col)] = c * bi - s * bk;
            b[(K, col)] = s * bi + c * bk;
        }
        for row in 0..3 {
            let (bi, bk) = (b[(row, I)], b[(row, K)]);
            b[(row, I)] = c * bi - s * bk;
            b[(row, K)] = s * bi + c * bk;
        }
        (
            self.a.rotated_about::<I, K, J>(c, s),
            b,
            self.c.rotated_about::<I, K, J>(c, s),
        )
    }

    /// `self += T [[A1, B1], [B1ᵀ, C1]] Tᵀ` with `T = [[I, 0], [(t×), I]]`:
    /// `A2 = A1`, `B2 = B1 - A1 (t×)`, `C2 = C1 + (t×) B1 + ((t×) B1)ᵀ - (t×) A1 (t×)`.
    #[inline(always)]
    pub(crate) fn add_translated(
        &mut self,
        a1: &Symmetric3,
        b1: &Matrix3<f64>,
        c1: &Symmetric3,
        t: &Vector3<f64>,
    ) {
        // With G = (t×) A1 (column j = t × A1_j): A1 (t×) = -Gᵀ.
        let g0 = t.cross(&a1.column(0));
        let g1 = t.cross(&a1.column(1));
        let g2 = t.cross(&a1.column(2));
        // K = (t×) B1, column j = t × B1_j.
        let k0 = t.cross(&b1.column(0));
        let k1 = t.cross(&b1.column(1));
        let k2 = t.cross(&b1.column(2));
        // -(t×) A1 (t×) = (t×) Gᵀ, column j = t × (row j of G) = t × (G_0j, G_1j, G_2j).
        let h0 = t.cross(&Vector3::new(g0.x, g1.x, g2.x));
        let h1 = t.cross(&Vector3::new(g0.y, g1.y, g2.y));
        let h2z = t.x * g1.z - t.y * g0.z;
        self.a.add_assign(a1);
        // B2 = B1 + Gᵀ, whose row i is g_i.
        self.b += b1 + Matrix3::new(g0.x, g0.y, g0.z, g1.x, g1.y, g1.z, g2.x, g2.y, g2.z);
        self.c.add_assign(&Symmetric3 {
            xx: c1.xx + 2.0 * k0.x + h0.x,
            yy: c1.yy + 2.0 * k1.y + h1.y,
            zz: c1.zz + 2.0 * k2.z + h2z,
            xy: c1.xy + k1.x + k0.y + h1.x,
            xz: c1.xz + k2.x + k0.z + h0.z,
            yz: c1.yz + k2.y + k1.z + h1.z,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::Rotation3;
    use vdc_graph::Inertial;

    fn matrix(i: &ArticulatedInertia) -> Matrix6<f64> {
        i.to_matrix()
    }

    fn sample() -> ArticulatedInertia {
        let body = RigidBodyInertia::new(&Inertial {
            mass: 2.5,
            com: Vector3::new(0.1, -0.05, 0.2),
            inertia: Matrix3::new(0.3, 0.02, -0.01, 0.02, 0.25, 0.03, -0.01, 0.03, 0.2),
        });
        let mut i = ArticulatedInertia::default();
        i.set_rigid(&body);
        // Make it a general articulated inertia (A no longer m·I).
        let u = SpatialVector::new(0.3, -0.2, 0.5, 0.1, 0.7, -0.4);
        i.reduce(&u, &(u * 0.4));
        i
    }

    #[test]
    fn block_operations_match_the_six_by_six_matrix() {
        let body = RigidBodyInertia::new(&Inertial {
            mass: 2.5,
            com: Vector3::new(0.1, -0.05, 0.2),
            inertia: Matrix3::new(0.3, 0.02, -0.01, 0.02, 0.25, 0.03, -0.01, 0.03, 0.2),
        });
        let mut rigid = ArticulatedInertia::default();
        rigid.set_rigid(&body);
        assert_relative_eq!(matrix(&rigid), body.matrix(), epsilon = 1e-15);
        let i = sample();
        let x = SpatialVector::new(0.4, 1.1, -0.6, 0.2, -0.9, 0.3);
        assert_relative_eq!(i.mul(&x), matrix(&i) * x, epsilon = 1e-14);
        let t = Transform::new(
            Rotation3::from_euler_angles(0.4, -0.7, 1.1).into_inner(),
            Vector3::new(0.3, -0.2, 0.5),
        );
        let u = t.u_matrix();
        let mut parent = sample();
        let before = matrix(&parent);
        parent.add_transformed(&i, &t, JointClass::Revolute);
        assert_relative_eq!(
            matrix(&parent),
            before + u * matrix(&i) * u.transpose(),
            epsilon = 1e-13
        );
        // Plain rotations about each coordinate axis take the short path.
        for axis in 0..3 {
            let joint = CompiledJoint {
                parent: 0,
                placement: Transform::translation(Vector3::new(0.3, -0.2, 0.5)),
                class: JointClass::from_code(axis as u8),
                sign: -1.0,
                axis: -Vector3::ith(axis, 1.0),
                direction: -Vector3::ith(axis, 1.0),
                sin_term: Matrix3::zeros(),
                versine_term: Matrix3::zeros(),
            };
            let x = joint.placement_at(0.7);
            let u = x.u_matrix();
            let mut parent = sample();
            let before = matrix(&parent);
            parent.add_transformed(&i, &x, joint.class);
            assert_relative_eq!(
                matrix(&parent),
                before + u * matrix(&i) * u.transpose(),
                epsilon = 1e-13
            );
        }
    }
}

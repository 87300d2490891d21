//! Rigid-body dynamics in VDC form (theory note §2): `M_A d/dt V + C_A(ω) V + G_A = F*`, and the linear
//! parameterizations `Y θ` used by adaptive control (Zhu's 13 parameters and the 10 physical ones).
//!
//! Gravity enters through the acceleration: `G_A = M_A [^A R_I g; 0]` with `g` the gravity vector flipped
//! ("up"), so every function here takes `ẋ` with `[^A R_I g; 0]` already added, as the kinematic passes
//! produce it when the root's acceleration is `[g; 0]`.

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3};
use vdc_graph::Inertial;
use vdc_graph::spatial::{
    SpatialVector, angular, force_cross, linear, motion_cross, skew, spatial,
};

/// Number of Zhu's inertial parameters per body.
pub const ZHU_PARAMETERS: usize = 13;
/// Number of physical inertial parameters per body (`m`, `m c`, `I_O`).
pub const PHYSICAL_PARAMETERS: usize = 10;

/// Zhu's 13-parameter vector `θ_A` (theory note §2.2).
pub type ZhuParameters = SVector<f64, ZHU_PARAMETERS>;
/// The 10 physical parameters `[m, m c_x, m c_y, m c_z, I_O xx, yy, zz, xy, xz, yz]`.
pub type PhysicalParameters = SVector<f64, PHYSICAL_PARAMETERS>;
/// Regressor for Zhu's parameters.
pub type ZhuRegressor = SMatrix<f64, 6, ZHU_PARAMETERS>;
/// Regressor for the physical parameters.
pub type PhysicalRegressor = SMatrix<f64, 6, PHYSICAL_PARAMETERS>;

/// The inertia of one rigid body in its frame {A}, with the derived quantities the dynamics uses.
// `repr(C)`: the dynamics read the mass, the first moment and `I_O`, kept together at the front.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct RigidBodyInertia {
    /// Mass `m`, kg.
    pub mass: f64,
    /// First moment `m c`, kg·m.
    pub first_moment: Vector3<f64>,
    /// Inertia about the frame origin, `I_O = I_C - m (c×)²`, kg·m².
    pub inertia_origin: Matrix3<f64>,
    /// Mass centre `c = ^A r_AC`, m.
    pub com: Vector3<f64>,
    /// Inertia about the mass centre, `I_C`, kg·m².
    pub inertia_com: Matrix3<f64>,
}

impl RigidBodyInertia {
    /// From a body's inertial data (in its frame).
    pub fn new(inertial: &Inertial) -> Self {
        let c = inertial.com;
        let cx = skew(&c);
        Self {
            mass: inertial.mass,
            com: c,
            first_moment: c * inertial.mass,
            inertia_com: inertial.inertia,
            inertia_origin: inertial.inertia - cx * cx * inertial.mass,
        }
    }

    /// `M_A` (6×6, constant, symmetric positive semi-definite).
    pub fn matrix(&self) -> Matrix6<f64> {
        self.matrix_6x6()
    }

    /// Back to the inertial data it was made from: mass, mass centre and inertia about it.
    pub fn inertial(&self) -> vdc_graph::Inertial {
        vdc_graph::Inertial {
            mass: self.mass,
            com: self.com,
            inertia: self.inertia_com,
        }
    }

    fn matrix_6x6(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        let hx = skew(&self.first_moment);
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * self.mass));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-hx));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx);
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&self.inertia_origin);
        m
    }

    /// `C_A(ω)` (6×6, skew-symmetric, theory note §2.1).
    pub fn coriolis_matrix(&self, omega: &Vector3<f64>) -> Matrix6<f64> {
        let w = skew(omega);
        let cx = skew(&self.com);
        let m = self.mass;
        let ic = self.inertia_com;
        let mut c = Matrix6::zeros();
        c.fixed_view_mut::<3, 3>(0, 0).copy_from(&(w * m));
        c.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-(w * cx) * m));
        c.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx * w * m));
        c.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(w * ic + ic * w - cx * w * cx * m));
        c
    }

    /// `M_A v`: the momentum `[p; L]` of the body moving with `v`.
    #[inline]
    pub fn momentum(&self, v: &SpatialVector) -> SpatialVector {
        let (lin, ang) = (linear(v), angular(v));
        let p = lin * self.mass - self.first_moment.cross(&ang);
        let l = self.first_moment.cross(&lin) + self.inertia_origin * ang;
        spatial(&p, &l)
    }

    /// `M_A a + v ×* (M_A v)`: the Newton–Euler net force of the body moving with `v` and accelerating
    /// with `a` (gravity folded in), equal to [`RigidBodyInertia::net_force`] with `x = v`.
    #[inline(always)]
    pub fn newton_euler(&self, v: &SpatialVector, a: &SpatialVector) -> SpatialVector {
        let (vl, w) = (linear(v), angular(v));
        let (al, aw) = (linear(a), angular(a));
        let h = &self.first_moment;
        let io = &self.inertia_origin;
        let p = vl * self.mass - h.cross(&w);
        let l = h.cross(&vl) + io * w;
        let f = al * self.mass - h.cross(&aw) + w.cross(&p);
        let n = h.cross(&al) + io * aw + w.cross(&l) + vl.cross(&p);
        spatial(&f, &n)
    }

    /// `v ×* (M_A v)`: the velocity-product (bias) force of the body moving with `v`.
    #[inline(always)]
    pub fn bias_force(&self, v: &SpatialVector) -> SpatialVector {
        let (vl, w) = (linear(v), angular(v));
        let h = &self.first_moment;
        let p = vl * self.mass - h.cross(&w);
        let l = h.cross(&vl) + self.inertia_origin * w;
        spatial(&w.cross(&p), &(w.cross(&l) + vl.cross(&p)))
    }

    /// `M_A ẋ + C_A(ω) x`: the net force the body needs, in Zhu's form with the measured angular velocity
    /// `omega` and any velocity-like `x` (required or actual) with its derivative `ẋ` (gravity folded in).
    /// With `x` the actual velocity this is exactly Newton–Euler.
    #[inline]
    pub fn net_force(
        &self,
        omega: &Vector3<f64>,
        x: &SpatialVector,
        x_dot: &SpatialVector,
    ) -> SpatialVector {
        let (xv, xw) = (linear(x), angular(x));
        let (av, aw) = (linear(x_dot), angular(x_dot));
        let h = self.first_moment;
        let a = av + omega.cross(&xv);
        let f = a * self.mass + aw.cross(&h) + omega.cross(&xw.cross(&h));
        let c = self.com;
        let n = h.cross(&a)
            + self.inertia_origin * aw
            + omega.cross(&(self.inertia_com * xw))
            + self.inertia_com * omega.cross(&xw)
            - h.cross(&omega.cross(&c.cross(&xw)));
        spatial(&f, &n)
    }

    /// `M_A ẋ + x ×* (M_A v)`: the same force with the skew "C" built from the momentum (theory note
    /// §2.2, 10-parameter form). Equal to [`RigidBodyInertia::net_force`] when `x = v`.
    #[inline]
    pub fn net_force_momentum_form(
        &self,
        v: &SpatialVector,
        x: &SpatialVector,
        x_dot: &SpatialVector,
    ) -> SpatialVector {
        self.momentum(x_dot) + force_cross(x, &self.momentum(v))
    }

    /// Zhu's 13 parameters of this body.
    pub fn zhu_parameters(&self) -> ZhuParameters {
        let m = self.mass;
        let r = self.com;
        let i = &self.inertia_com;
        ZhuParameters::from_column_slice(&[
            m,
            m * r.x,
            m * r.y,
            m * r.z,
            m * r.x * r.x,
            m * r.y * r.y,
            m * r.z * r.z,
            m * r.x * r.y - i[(0, 1)],
            m * r.x * r.z - i[(0, 2)],
            m * r.y * r.z - i[(1, 2)],
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)],
        ])
    }

    /// The 10 physical parameters of this body.
    pub fn physical_parameters(&self) -> PhysicalParameters {
        let h = self.first_moment;
        let i = &self.inertia_origin;
        PhysicalParameters::from_column_slice(&[
            self.mass,
            h.x,
            h.y,
            h.z,
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 2)],
        ])
    }
}

/// Zhu's regressor: `Y(ω, x, ẋ) θ = M ẋ + C(ω) x` for Zhu's 13 parameters θ (theory note §2.2).
pub fn zhu_regressor(
    omega: &Vector3<f64>,
    x: &SpatialVector,
    x_dot: &SpatialVector,
    y: &mut ZhuRegressor,
) {
    let (xv, xw) = (linear(x), angular(x));
    let (av, alpha) = (linear(x_dot), angular(x_dot));
    let a = av + omega.cross(&xv);
    y.fill(0.0);
    y.fixed_view_mut::<3, 1>(0, 0).copy_from(&a);
    let e = [Vector3::x(), Vector3::y(), Vector3::z()];
    for k in 0..3 {
        let lin = -e[k].cross(&alpha) - omega.cross(&e[k].cross(&xw));
        let ang = e[k].cross(&a);
        y.fixed_view_mut::<3, 1>(0, 1 + k).copy_from(&lin);
        y.fixed_view_mut::<3, 1>(3, 1 + k).copy_from(&ang);
    }
    // Terms of m r_i²: (I - e_i e_iᵀ) α - e_i × (ω × (e_i × ω_r)).
    for i in 0..3 {
        let mut col = alpha;
        col[i] = 0.0;
        col -= e[i].cross(&omega.cross(&e[i].cross(&xw)));
        y.fixed_view_mut::<3, 1>(3, 4 + i).copy_from(&col);
    }
    // Terms of m r_i r_j - I_ij for (x,y), (x,z), (y,z).
    for (k, (i, j)) in [(0usize, 1usize), (0, 2), (1, 2)].into_iter().enumerate() {
        let mut col = Vector3::zeros();
        col[i] -= alpha[j];
        col[j] -= alpha[i];
        col -= e[i].cross(&omega.cross(&e[j].cross(&xw)));
        col -= e[j].cross(&omega.cross(&e[i].cross(&xw)));
        y.fixed_view_mut::<3, 1>(3, 7 + k).copy_from(&col);
    }
    // Terms of I_ii: e_i α_i + ω × (e_i ω_r,i) + e_i (ω × ω_r)_i.
    let w_cross = omega.cross(&xw);
    for i in 0..3 {
        let mut col = omega.cross(&(e[i] * xw[i]));
        col[i] += alpha[i] + w_cross[i];
        y.fixed_view_mut::<3, 1>(3, 10 + i).copy_from(&col);
    }
}

/// `Y θ` and `s = Yᵀ e` for Zhu's regressor `Y(ω, x, ẋ)` ([`zhu_regressor`]) without forming `Y`: the
/// control step's model force and adaptation signal in one pass, allocation- and matrix-free.
///
/// With `a = ẋ_v + ω × x_v`, `α = ẋ_ω`, and θ read as `m = θ₁`, `h = θ₂…₄`, the symmetric `Q` with diagonal
/// `θ₅…₇` and off-diagonal `(xy, xz, yz) = θ₈…₁₀`, and `J = diag(θ₁₁…₁₃)`:
///
/// ```text
/// Y θ = [ m a - h × α - ω × (h × x_ω) ;
///         h × a + (tr(diag Q) I - Q + J) α + (Q ω) × x_ω + ω × (J x_ω) + J (ω × x_ω) ]
/// ```
///
/// `theta` and `s` hold the 13 parameters and signals of one body.
#[inline(always)]
pub fn zhu_force_and_signal(
    omega: &Vector3<f64>,
    x: &SpatialVector,
    x_dot: &SpatialVector,
    theta: &[f64],
    error: &SpatialVector,
    s: &mut [f64],
) -> SpatialVector {
    zhu_signal(omega, x, x_dot, error, s);
    zhu_force(omega, x, x_dot, theta)
}

/// `Y θ` of [`zhu_force_and_signal`] alone, for a controller that does not adapt.
#[inline(always)]
pub fn zhu_force(
    omega: &Vector3<f64>,
    x: &SpatialVector,
    x_dot: &SpatialVector,
    theta: &[f64],
) -> SpatialVector {
    let theta: &[f64; ZHU_PARAMETERS] = theta.try_into().expect("13 parameters");
    let w = omega;
    let (xv, xw) = (linear(x), angular(x));
    let (av, alpha) = (linear(x_dot), angular(x_dot));
    let a = av + w.cross(&xv);
    let m = theta[0];
    let h = Vector3::new(theta[1], theta[2], theta[3]);
    let (qxx, qyy, qzz) = (theta[4], theta[5], theta[6]);
    let (qxy, qxz, qyz) = (theta[7], theta[8], theta[9]);
    let (jx, jy, jz) = (theta[10], theta[11], theta[12]);
    let w_x_xw = w.cross(&xw);
    let f = a * m - h.cross(&alpha) - w.cross(&h.cross(&xw));
    let trace = qxx + qyy + qzz;
    let inertia_alpha = Vector3::new(
        (trace - qxx + jx) * alpha.x - qxy * alpha.y - qxz * alpha.z,
        -qxy * alpha.x + (trace - qyy + jy) * alpha.y - qyz * alpha.z,
        -qxz * alpha.x - qyz * alpha.y + (trace - qzz + jz) * alpha.z,
    );
    let q_w = Vector3::new(
        qxx * w.x + qxy * w.y + qxz * w.z,
        qxy * w.x + qyy * w.y + qyz * w.z,
        qxz * w.x + qyz * w.y + qzz * w.z,
    );
    let j_xw = Vector3::new(jx * xw.x, jy * xw.y, jz * xw.z);
    let j_w_x_xw = Vector3::new(jx * w_x_xw.x, jy * w_x_xw.y, jz * w_x_xw.z);
    let n = h.cross(&a) + inertia_alpha + q_w.cross(&xw) + w.cross(&j_xw) + j_w_x_xw;
    spatial(&f, &n)
}

/// `s = Yᵀ e` of [`zhu_force_and_signal`] alone, column by column of Zhu's regressor.
#[inline(always)]
pub fn zhu_signal(
    omega: &Vector3<f64>,
    x: &SpatialVector,
    x_dot: &SpatialVector,
    error: &SpatialVector,
    s: &mut [f64],
) {
    let s: &mut [f64; ZHU_PARAMETERS] = s.try_into().expect("13 signals");
    let w = omega;
    let (xv, xw) = (linear(x), angular(x));
    let (av, alpha) = (linear(x_dot), angular(x_dot));
    let (ev, ew) = (linear(error), angular(error));
    let a = av + w.cross(&xv);
    let w_x_xw = w.cross(&xw);
    s[0] = a.dot(&ev);
    let first = ev.cross(&alpha) - xw.cross(&ev.cross(w)) + a.cross(&ew);
    s[1] = first.x;
    s[2] = first.y;
    s[3] = first.z;
    let u = xw.cross(&ew);
    let ew_alpha = ew.dot(&alpha);
    s[4] = ew_alpha - ew.x * alpha.x + w.x * u.x;
    s[5] = ew_alpha - ew.y * alpha.y + w.y * u.y;
    s[6] = ew_alpha - ew.z * alpha.z + w.z * u.z;
    s[7] = -(ew.x * alpha.y + ew.y * alpha.x) + w.y * u.x + w.x * u.y;
    s[8] = -(ew.x * alpha.z + ew.z * alpha.x) + w.z * u.x + w.x * u.z;
    s[9] = -(ew.y * alpha.z + ew.z * alpha.y) + w.z * u.y + w.y * u.z;
    let ew_x_w = ew.cross(w);
    s[10] = ew.x * (alpha.x + w_x_xw.x) + xw.x * ew_x_w.x;
    s[11] = ew.y * (alpha.y + w_x_xw.y) + xw.y * ew_x_w.y;
    s[12] = ew.z * (alpha.z + w_x_xw.z) + xw.z * ew_x_w.z;
}

/// `Y θ` and `s = Yᵀ e` for the physical regressor `Y(v, x, ẋ)` ([`physical_regressor`]) without forming
/// `Y`: `Y θ = M(θ) ẋ + x ×* (M(θ) v)`, and `Yᵀ e = Y_Mᵀ(ẋ) e - Y_Mᵀ(v) (x ×_m e)` with `Y_M(u) θ = M(θ) u`.
///
/// `theta` and `s` hold the 10 parameters and signals of one body.
#[inline(always)]
pub fn physical_force_and_signal(
    v: &SpatialVector,
    x: &SpatialVector,
    x_dot: &SpatialVector,
    theta: &[f64],
    error: &SpatialVector,
    s: &mut [f64],
) -> SpatialVector {
    physical_signal(v, x, x_dot, error, s);
    physical_force(v, x, x_dot, theta)
}

/// `Y θ` of [`physical_force_and_signal`] alone, for a controller that does not adapt.
#[inline(always)]
pub fn physical_force(
    v: &SpatialVector,
    x: &SpatialVector,
    x_dot: &SpatialVector,
    theta: &[f64],
) -> SpatialVector {
    let theta: &[f64; PHYSICAL_PARAMETERS] = theta.try_into().expect("10 parameters");
    let m = theta[0];
    let h = Vector3::new(theta[1], theta[2], theta[3]);
    let (ixx, iyy, izz, ixy, ixz, iyz) =
        (theta[4], theta[5], theta[6], theta[7], theta[8], theta[9]);
    let momentum = |u: &SpatialVector| -> SpatialVector {
        let (lin, ang) = (linear(u), angular(u));
        let io_ang = Vector3::new(
            ixx * ang.x + ixy * ang.y + ixz * ang.z,
            ixy * ang.x + iyy * ang.y + iyz * ang.z,
            ixz * ang.x + iyz * ang.y + izz * ang.z,
        );
        spatial(&(lin * m - h.cross(&ang)), &(h.cross(&lin) + io_ang))
    };
    momentum(x_dot) + force_cross(x, &momentum(v))
}

/// `s = Yᵀ e` of [`physical_force_and_signal`] alone.
#[inline(always)]
pub fn physical_signal(
    v: &SpatialVector,
    x: &SpatialVector,
    x_dot: &SpatialVector,
    error: &SpatialVector,
    s: &mut [f64],
) {
    let s: &mut [f64; PHYSICAL_PARAMETERS] = s.try_into().expect("10 signals");
    // Y_Mᵀ(u) z, accumulated into s.
    let accumulate = |u: &SpatialVector, z: &SpatialVector, s: &mut [f64; PHYSICAL_PARAMETERS]| {
        let (lin, ang) = (linear(u), angular(u));
        let (zp, zl) = (linear(z), angular(z));
        s[0] += lin.dot(&zp);
        let first = zp.cross(&ang) + lin.cross(&zl);
        s[1] += first.x;
        s[2] += first.y;
        s[3] += first.z;
        s[4] += ang.x * zl.x;
        s[5] += ang.y * zl.y;
        s[6] += ang.z * zl.z;
        s[7] += ang.y * zl.x + ang.x * zl.y;
        s[8] += ang.z * zl.x + ang.x * zl.z;
        s[9] += ang.z * zl.y + ang.y * zl.z;
    };
    s.fill(0.0);
    accumulate(x_dot, error, s);
    accumulate(v, &(-motion_cross(x, error)), s);
}

/// The physical regressor: `Y(v, x, ẋ) θ = M ẋ + x ×* (M v)` for the 10 physical parameters.
pub fn physical_regressor(
    v: &SpatialVector,
    x: &SpatialVector,
    x_dot: &SpatialVector,
    y: &mut PhysicalRegressor,
) {
    // M u for unit parameters: columns of `momentum` as a linear map of θ, for u = ẋ and u = v.
    let mut mx = PhysicalRegressor::zeros();
    let mut mv = PhysicalRegressor::zeros();
    momentum_regressor(x_dot, &mut mx);
    momentum_regressor(v, &mut mv);
    for c in 0..PHYSICAL_PARAMETERS {
        let col = force_cross(x, &mv.column(c).into_owned());
        y.set_column(c, &(mx.column(c) + col));
    }
}

/// Columns k such that `M u = Σ_k θ_k col_k`.
fn momentum_regressor(u: &SpatialVector, out: &mut PhysicalRegressor) {
    let (lin, ang) = (linear(u), angular(u));
    out.fill(0.0);
    out.fixed_view_mut::<3, 1>(0, 0).copy_from(&lin);
    let e = [Vector3::x(), Vector3::y(), Vector3::z()];
    for k in 0..3 {
        // p += -(h × ω) = ω × h ; L += h × v.
        out.fixed_view_mut::<3, 1>(0, 1 + k)
            .copy_from(&ang.cross(&e[k]));
        out.fixed_view_mut::<3, 1>(3, 1 + k)
            .copy_from(&e[k].cross(&lin));
    }
    // I_O ω for the six independent entries.
    out[(3, 4)] = ang.x;
    out[(4, 5)] = ang.y;
    out[(5, 6)] = ang.z;
    out[(3, 7)] = ang.y;
    out[(4, 7)] = ang.x;
    out[(3, 8)] = ang.z;
    out[(5, 8)] = ang.x;
    out[(4, 9)] = ang.z;
    out[(5, 9)] = ang.y;
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::Vector6;

    fn body() -> RigidBodyInertia {
        let inertia = Matrix3::new(0.3, 0.02, -0.01, 0.02, 0.25, 0.03, -0.01, 0.03, 0.2);
        RigidBodyInertia::new(&Inertial {
            mass: 2.5,
            com: Vector3::new(0.1, -0.05, 0.2),
            inertia,
        })
    }

    fn vectors() -> (SpatialVector, SpatialVector, SpatialVector) {
        (
            Vector6::new(0.3, -0.2, 0.5, 0.7, -1.1, 0.4),
            Vector6::new(-0.4, 0.6, 0.1, 0.2, 0.9, -0.5),
            Vector6::new(1.2, 0.3, -0.7, -0.6, 0.2, 0.8),
        )
    }

    #[test]
    fn mass_matrix_constant_and_coriolis_skew() {
        let b = body();
        let m = b.matrix();
        assert_relative_eq!(m, m.transpose(), epsilon = 1e-15);
        assert!(m.cholesky().is_some());
        let c = b.coriolis_matrix(&Vector3::new(0.7, -1.1, 0.4));
        assert_relative_eq!(c + c.transpose(), Matrix6::zeros(), epsilon = 1e-14);
    }

    #[test]
    fn expanded_net_force_equals_matrix_form() {
        let b = body();
        let (v, x, xd) = vectors();
        let omega = angular(&v);
        let direct = b.matrix() * xd + b.coriolis_matrix(&omega) * x;
        assert_relative_eq!(b.net_force(&omega, &x, &xd), direct, epsilon = 1e-13);
        assert_relative_eq!(
            b.newton_euler(&v, &xd),
            b.net_force(&omega, &v, &xd),
            epsilon = 1e-13
        );
        assert_relative_eq!(
            b.bias_force(&v),
            force_cross(&v, &b.momentum(&v)),
            epsilon = 1e-13
        );
        // With x = v, both "C" forms give the Newton–Euler force.
        assert_relative_eq!(
            b.net_force(&omega, &v, &xd),
            b.net_force_momentum_form(&v, &v, &xd),
            epsilon = 1e-13
        );
    }

    #[test]
    fn regressors_reproduce_the_dynamics() {
        let b = body();
        let (v, x, xd) = vectors();
        let omega = angular(&v);
        let mut y = ZhuRegressor::zeros();
        zhu_regressor(&omega, &x, &xd, &mut y);
        assert_relative_eq!(
            y * b.zhu_parameters(),
            b.net_force(&omega, &x, &xd),
            epsilon = 1e-13
        );
        let theta = b.zhu_parameters().map(|p| p * 0.7 + 0.01);
        let e = Vector6::new(0.2, -0.5, 0.9, -0.3, 0.6, 0.1);
        let mut s = [0.0; ZHU_PARAMETERS];
        let f = zhu_force_and_signal(&omega, &x, &xd, theta.as_slice(), &e, &mut s);
        assert_relative_eq!(f, y * theta, epsilon = 1e-13);
        // The force alone, for a controller that does not adapt: the same product.
        let alone = zhu_force(&omega, &x, &xd, theta.as_slice());
        assert_relative_eq!(alone, y * theta, epsilon = 1e-13);
        let expected = y.transpose() * e;
        assert_relative_eq!(
            ZhuParameters::from_column_slice(&s),
            expected,
            epsilon = 1e-13
        );
        let mut y10 = PhysicalRegressor::zeros();
        physical_regressor(&v, &x, &xd, &mut y10);
        assert_relative_eq!(
            y10 * b.physical_parameters(),
            b.net_force_momentum_form(&v, &x, &xd),
            epsilon = 1e-13
        );
        let theta = b.physical_parameters().map(|p| p * 1.3 - 0.02);
        let mut s = [0.0; PHYSICAL_PARAMETERS];
        let f = physical_force_and_signal(&v, &x, &xd, theta.as_slice(), &e, &mut s);
        assert_relative_eq!(f, y10 * theta, epsilon = 1e-13);
        let alone = physical_force(&v, &x, &xd, theta.as_slice());
        assert_relative_eq!(alone, y10 * theta, epsilon = 1e-13);
        let expected = y10.transpose() * e;
        assert_relative_eq!(
            PhysicalParameters::from_column_slice(&s),
            expected,
            epsilon = 1e-13
        );
    }
}

//! Rigid-body dynamics in VDC form (theory note §2): `M_A d/dt V + C_A(ω) V + G_A = F*`, and the linear
//! parameterizations `Y θ` used by adaptive control (Zhu's 13 parameters and the 10 physical ones).
//!
//! Gravity enters through the acceleration: `G_A = M_A [^A R_I g; 0]` with `g` the gravity vector flipped
//! ("up"), so every function here takes `ẋ` with `[^A R_I g; 0]` already added, as the kinematic passes
//! produce it when the root's acceleration is `[g; 0]`.

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3};
use vdc_graph::Inertial;
use vdc_graph::spatial::{SpatialVector, angular, force_cross, linear, skew, spatial};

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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBodyInertia {
    /// Mass `m`, kg.
    pub mass: f64,
    /// Mass centre `c = ^A r_AC`, m.
    pub com: Vector3<f64>,
    /// First moment `m c`, kg·m.
    pub first_moment: Vector3<f64>,
    /// Inertia about the mass centre, `I_C`, kg·m².
    pub inertia_com: Matrix3<f64>,
    /// Inertia about the frame origin, `I_O = I_C - m (c×)²`, kg·m².
    pub inertia_origin: Matrix3<f64>,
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
        let mut y10 = PhysicalRegressor::zeros();
        physical_regressor(&v, &x, &xd, &mut y10);
        assert_relative_eq!(
            y10 * b.physical_parameters(),
            b.net_force_momentum_form(&v, &x, &xd),
            epsilon = 1e-13
        );
    }
}

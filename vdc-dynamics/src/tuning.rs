//! Gain diagnostics: how fast the controller's velocity feedback acts on the robot, compared with the
//! control rate.
//!
//! The velocity-error terms of the VDC law — `K (V_r - V)` on every body and `k_a (q̇_r - q̇)` on every
//! joint — act on the joint velocities as a damping matrix `D = Σ_b J_bᵀ K_b J_b + diag(k_a)`, where `J_b`
//! maps `q̇` to body b's velocity. Held over one control period `Δt` (zero-order hold) against the mass
//! matrix `M` (rotor inertias included), the velocity error evolves as `e ← (I - Δt M⁻¹ D) e`, which
//! diverges once the largest eigenvalue `a` of `M⁻¹ D` exceeds `2/Δt`. Light links with gains sized for
//! heavy ones are the usual cause; [`velocity_loop_rate`] finds it before a run.

use nalgebra::{DMatrix, SymmetricEigen};
use vdc_graph::kinematics::{propagate_velocities, update_placements};
use vdc_graph::spatial::{SpatialVector, Transform};

use crate::controller::ControllerSettings;
use crate::error::DynamicsError;
use crate::inverse_dynamics::mass_matrix;
use crate::robot::Robot;

/// The largest eigenvalue `a` (1/s) of `M(q)⁻¹ D(q)` at configuration `q`: the sampled velocity loop is
/// stable for `a Δt < 2` and well damped for `a Δt < 1`. O(n³); meant for set-up, not for the loop.
pub fn velocity_loop_rate(
    robot: &Robot,
    settings: &ControllerSettings,
    q: &[f64],
) -> Result<f64, DynamicsError> {
    let n = robot.dof();
    robot.check_joint_values("q", q)?;
    if settings.gains.len() != n {
        return Err(DynamicsError::WrongLength {
            what: "controller gains",
            expected: n,
            found: settings.gains.len(),
        });
    }
    if n == 0 {
        return Ok(0.0);
    }
    let model = robot.model();
    let nb = model.bodies().len();
    let mut placements = vec![Transform::identity(); nb];
    update_placements(model, q, &mut placements);
    // columns[j][b]: velocity of body b for a unit rate of joint j.
    let mut unit = vec![0.0; n];
    let mut columns = vec![vec![SpatialVector::zeros(); nb]; n];
    for (j, column) in columns.iter_mut().enumerate() {
        unit[j] = 1.0;
        propagate_velocities(model, &placements, &unit, column);
        unit[j] = 0.0;
    }
    let mut damping = DMatrix::zeros(n, n);
    for b in 1..nb {
        let k = &settings.gains[b - 1].k_body;
        for i in 0..n {
            let vi = &columns[i][b];
            if vi.iter().all(|x| *x == 0.0) {
                continue;
            }
            for l in i..n {
                let vl = &columns[l][b];
                let value: f64 = (0..6).map(|r| vi[r] * k[r] * vl[r]).sum();
                damping[(i, l)] += value;
                if l != i {
                    damping[(l, i)] += value;
                }
            }
        }
    }
    for (j, gains) in settings.gains.iter().enumerate() {
        damping[(j, j)] += gains.k_joint;
    }
    let mass = mass_matrix(robot, q)?;
    let Some(cholesky) = mass.cholesky() else {
        return Err(DynamicsError::InvalidParameter {
            what: "mass matrix".to_string(),
            message: "not positive definite at the initial configuration (a joint moves no inertia: give it a rotor inertia)".to_string(),
        });
    };
    let l = cholesky.l();
    let l_inv = l
        .clone()
        .try_inverse()
        .ok_or_else(|| DynamicsError::InvalidParameter {
            what: "mass matrix".to_string(),
            message: "singular".to_string(),
        })?;
    let scaled = &l_inv * damping * l_inv.transpose();
    let eigen = SymmetricEigen::new(scaled);
    Ok(eigen.eigenvalues.max().max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuator::Actuator;
    use crate::controller::JointGains;
    use vdc_graph::Model;

    #[test]
    fn one_joint_rate_is_gain_over_inertia() {
        // A rod turning about z through its mass centre: M = I_zz + I_m, D = K_ωz + k_a.
        let urdf = r#"<robot name="r"><link name="base"/>
          <link name="rod"><inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial></link>
          <joint name="j" type="continuous"><parent link="base"/><child link="rod"/><axis xyz="0 0 1"/></joint></robot>"#;
        let robot = Robot::new(Model::from_urdf_str(urdf, "<string>").unwrap())
            .with_actuators(Actuator::with_armature(1.5))
            .unwrap();
        let gains = JointGains {
            k_joint: 4.0,
            k_body: [100.0, 100.0, 100.0, 100.0, 100.0, 6.0],
            ..JointGains::default()
        };
        let settings = ControllerSettings::uniform(1, gains);
        let a = velocity_loop_rate(&robot, &settings, &[0.3]).unwrap();
        assert!((a - 10.0 / 2.0).abs() < 1e-12, "{a}");
    }
}

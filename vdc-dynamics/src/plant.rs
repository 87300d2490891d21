//! The simulated plant: the robot's true dynamics (forward dynamics with rotor inertia and friction)
//! integrated by fixed-step fourth-order Runge–Kutta under a zero-order-hold torque. It shares no code
//! path with the controller beyond the kinematic helpers; it is the stand-in for the real robot.

use vdc_graph::spatial::SpatialVector;

use crate::error::DynamicsError;
use crate::forward_dynamics::forward_dynamics;
use crate::inverse_dynamics::{DynamicsWorkspace, inverse_dynamics};
use crate::robot::Robot;

/// Largest |q| (rad or m) or |q̇| (rad/s or m/s) a plant may reach before the run counts as diverged.
pub const DIVERGENCE_LIMIT: f64 = 1e6;

/// The plant's state and preallocated buffers.
#[derive(Debug, Clone)]
pub struct Plant {
    robot: Robot,
    ws: DynamicsWorkspace,
    q: Vec<f64>,
    qd: Vec<f64>,
    time: f64,
    stage_q: Vec<f64>,
    stage_qd: Vec<f64>,
    dq: [Vec<f64>; 4],
    dqd: [Vec<f64>; 4],
    scratch: Vec<f64>,
}

impl Plant {
    /// A plant with the true robot, starting at rest or in motion at `(q0, qd0)`, time 0.
    pub fn new(robot: Robot, q0: &[f64], qd0: &[f64]) -> Result<Plant, DynamicsError> {
        robot.check_joint_values("initial q", q0)?;
        robot.check_joint_values("initial qd", qd0)?;
        let n = robot.dof();
        let ws = DynamicsWorkspace::new(&robot);
        let zeros = || vec![0.0; n];
        Ok(Plant {
            ws,
            q: q0.to_vec(),
            qd: qd0.to_vec(),
            time: 0.0,
            stage_q: zeros(),
            stage_qd: zeros(),
            dq: [zeros(), zeros(), zeros(), zeros()],
            dqd: [zeros(), zeros(), zeros(), zeros()],
            scratch: zeros(),
            robot,
        })
    }

    /// The true robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Joint positions (the measurement a real robot's encoders give).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Joint velocities.
    pub fn qd(&self) -> &[f64] {
        &self.qd
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Puts the plant in the state `(q, q̇)`, keeping its time; allocates nothing.
    pub fn set_state(&mut self, q: &[f64], qd: &[f64]) -> Result<(), DynamicsError> {
        self.robot.check_joint_values("q", q)?;
        self.robot.check_joint_values("qd", qd)?;
        self.q.copy_from_slice(q);
        self.qd.copy_from_slice(qd);
        Ok(())
    }

    /// Advances by `dt` with the torque held constant, in `substeps` RK4 steps.
    ///
    /// A state that stops being finite, or grows beyond any physical meaning (|q| or |q̇| above
    /// [`DIVERGENCE_LIMIT`]), ends the run with [`DynamicsError::Diverged`] naming the joint.
    pub fn advance(&mut self, tau: &[f64], dt: f64, substeps: usize) -> Result<(), DynamicsError> {
        let substeps = substeps.max(1);
        let h = dt / substeps as f64;
        for _ in 0..substeps {
            if let Err(e) = self.rk4_step(tau, h) {
                return Err(match e {
                    DynamicsError::NonFinite { what, joint, .. } => DynamicsError::Diverged {
                        time: self.time,
                        what,
                        joint,
                    },
                    other => other,
                });
            }
        }
        self.time += dt;
        let n = self.robot.dof();
        if let Some(j) = self
            .q
            .iter()
            .chain(&self.qd)
            .position(|x| x.is_nan() || x.abs() > DIVERGENCE_LIMIT)
        {
            return Err(DynamicsError::Diverged {
                time: self.time,
                what: if j < n { "q" } else { "qd" },
                joint: self.robot.model().joints()[j % n].name.clone(),
            });
        }
        Ok(())
    }

    fn rk4_step(&mut self, tau: &[f64], h: f64) -> Result<(), DynamicsError> {
        const STAGE: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
        let n = self.robot.dof();
        for k in 0..4 {
            for i in 0..n {
                let (dq_prev, dqd_prev) = if k == 0 {
                    (0.0, 0.0)
                } else {
                    (self.dq[k - 1][i], self.dqd[k - 1][i])
                };
                self.stage_q[i] = self.q[i] + STAGE[k] * h * dq_prev;
                self.stage_qd[i] = self.qd[i] + STAGE[k] * h * dqd_prev;
            }
            self.dq[k].copy_from_slice(&self.stage_qd);
            forward_dynamics(
                &self.robot,
                &mut self.ws,
                &self.stage_q,
                &self.stage_qd,
                tau,
                &mut self.dqd[k],
            )?;
        }
        for i in 0..n {
            self.q[i] += h / 6.0
                * (self.dq[0][i] + 2.0 * self.dq[1][i] + 2.0 * self.dq[2][i] + self.dq[3][i]);
            self.qd[i] += h / 6.0
                * (self.dqd[0][i] + 2.0 * self.dqd[1][i] + 2.0 * self.dqd[2][i] + self.dqd[3][i]);
        }
        Ok(())
    }

    /// Joint accelerations now, under `tau`.
    pub fn accelerations(&mut self, tau: &[f64], qdd: &mut [f64]) -> Result<(), DynamicsError> {
        forward_dynamics(&self.robot, &mut self.ws, &self.q, &self.qd, tau, qdd)
    }

    /// The true cut forces `^{B}F` (what each joint exerts on its body) and body velocities now, for the
    /// accelerations `qdd` the plant has under the applied torque, with the true robot they belong to. Unmeasurable on hardware; the stability
    /// certificate uses them.
    pub fn cut_forces(
        &mut self,
        qdd: &[f64],
    ) -> Result<(&Robot, &[SpatialVector], &[SpatialVector]), DynamicsError> {
        inverse_dynamics(
            &self.robot,
            &mut self.ws,
            &self.q,
            &self.qd,
            qdd,
            &mut self.scratch,
        )?;
        Ok((&self.robot, &self.ws.forces, &self.ws.velocities))
    }
}

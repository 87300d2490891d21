//! The dynamic robot model: the compiled kinematic model plus what dynamics needs on top of it — body
//! inertias in VDC form, joint actuators, gravity. Immutable once built; algorithms take it by reference
//! together with a preallocated workspace.

use nalgebra::{Matrix6, Vector3};
use vdc_graph::Model;

use crate::actuator::Actuator;
use crate::error::DynamicsError;
use crate::rigid_body::RigidBodyInertia;

/// Standard gravity pointing down the world z axis, m/s².
pub const EARTH_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// A robot ready for dynamics: kinematic model, inertias, actuators and gravity.
#[derive(Debug, Clone)]
pub struct Robot {
    model: Model,
    inertias: Vec<RigidBodyInertia>,
    inertia_matrices: Vec<Matrix6<f64>>,
    actuators: Vec<Actuator>,
    gravity: Vector3<f64>,
}

impl Robot {
    /// A robot with ideal actuators (no rotor inertia, no friction) under [`EARTH_GRAVITY`].
    pub fn new(model: Model) -> Robot {
        let inertias: Vec<RigidBodyInertia> = model
            .bodies()
            .iter()
            .map(|b| RigidBodyInertia::new(&b.inertial))
            .collect();
        let inertia_matrices = inertias.iter().map(RigidBodyInertia::matrix).collect();
        let actuators = vec![Actuator::ideal(); model.dof()];
        Robot {
            model,
            inertias,
            inertia_matrices,
            actuators,
            gravity: Vector3::from(EARTH_GRAVITY),
        }
    }

    /// Sets the gravity vector in world coordinates (m/s², e.g. `[0, 0, -9.81]`; zero for a space robot).
    pub fn with_gravity(mut self, gravity: [f64; 3]) -> Result<Robot, DynamicsError> {
        if !gravity.iter().all(|g| g.is_finite()) {
            return Err(DynamicsError::InvalidParameter {
                what: "gravity".to_string(),
                message: format!("{gravity:?} is not finite"),
            });
        }
        self.gravity = Vector3::from(gravity);
        Ok(self)
    }

    /// Gives every joint the same actuator.
    pub fn with_actuators(mut self, actuator: Actuator) -> Result<Robot, DynamicsError> {
        check_actuator("actuator", &actuator)?;
        self.actuators.fill(actuator);
        Ok(self)
    }

    /// Sets the actuator of one joint, by name.
    pub fn with_actuator(
        mut self,
        joint: &str,
        actuator: Actuator,
    ) -> Result<Robot, DynamicsError> {
        check_actuator(joint, &actuator)?;
        let j = self.model.joint_index(joint)?;
        self.actuators[j] = actuator;
        Ok(self)
    }

    /// Gives every joint that declares `<dynamics damping friction>` in its description that viscous
    /// damping and Coulomb friction (the latter smoothed over `coulomb_smoothing` rad/s or m/s, as the
    /// plant's law `k_c tanh(q̇/ε)`); rotor inertias and the other joints stay as they are. This is how
    /// the simulations take a URDF's friction by default.
    pub fn with_description_friction(
        mut self,
        coulomb_smoothing: f64,
    ) -> Result<Robot, DynamicsError> {
        for (actuator, joint) in self.actuators.iter_mut().zip(self.model.joints()) {
            if let Some(d) = joint.dynamics {
                let changed = Actuator {
                    viscous: d.damping,
                    coulomb: d.friction,
                    coulomb_smoothing,
                    ..*actuator
                };
                check_actuator(&joint.name, &changed)?;
                *actuator = changed;
            }
        }
        Ok(self)
    }

    /// The robot carrying a point mass `mass` (kg) at `centre` (m, in link `link`'s frame), merged into
    /// the inertia of the body that link belongs to: what a gripper holding a payload is.
    pub fn with_payload(
        mut self,
        link: &str,
        mass: f64,
        centre: [f64; 3],
    ) -> Result<Robot, DynamicsError> {
        if !(mass.is_finite() && mass >= 0.0 && centre.iter().all(|c| c.is_finite())) {
            return Err(DynamicsError::InvalidParameter {
                what: format!("payload at link '{link}'"),
                message: format!(
                    "mass {mass} kg must be finite and non-negative, centre {centre:?} finite"
                ),
            });
        }
        let frame = &self.model.frames()[self.model.frame_index(link)?];
        let body = frame.body;
        let at = frame.placement.rotation * Vector3::from(centre) + frame.placement.translation;
        let own = self.inertias[body].inertial();
        let point = vdc_graph::Inertial {
            mass,
            com: at,
            inertia: nalgebra::Matrix3::zeros(),
        };
        self.inertias[body] = RigidBodyInertia::new(&own.combined(&point));
        self.inertia_matrices[body] = self.inertias[body].matrix();
        Ok(self)
    }

    /// The kinematic model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Number of joint coordinates.
    pub fn dof(&self) -> usize {
        self.model.dof()
    }

    /// Body inertias, by body index.
    pub fn inertias(&self) -> &[RigidBodyInertia] {
        &self.inertias
    }

    /// Body inertia matrices `M_A`, by body index.
    pub fn inertia_matrices(&self) -> &[Matrix6<f64>] {
        &self.inertia_matrices
    }

    /// Joint actuators, by joint index.
    pub fn actuators(&self) -> &[Actuator] {
        &self.actuators
    }

    /// Gravity in world coordinates.
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Checks one value per joint, all finite; the error names the first bad joint.
    pub fn check_joint_values(
        &self,
        what: &'static str,
        values: &[f64],
    ) -> Result<(), DynamicsError> {
        if values.len() != self.dof() {
            return Err(DynamicsError::WrongLength {
                what,
                expected: self.dof(),
                found: values.len(),
            });
        }
        if let Some(j) = values.iter().position(|v| !v.is_finite()) {
            return Err(DynamicsError::NonFinite {
                what,
                joint: self.model.joints()[j].name.clone(),
                value: values[j],
            });
        }
        Ok(())
    }
}

fn check_actuator(what: &str, actuator: &Actuator) -> Result<(), DynamicsError> {
    if actuator.is_valid() {
        Ok(())
    } else {
        Err(DynamicsError::InvalidParameter {
            what: format!("actuator of {what}"),
            message: format!("{actuator:?}: every field must be finite and non-negative"),
        })
    }
}

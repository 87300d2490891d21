//! Virtual power flows, accompanying functions and the numerical stability certificate (theory note §5).
//!
//! Along a simulated run, with the plant's true parameters and true cut forces, every control step gives:
//! the virtual power flow `p = (V_r - V)ᵀ(F_r - F)` at every cut, evaluated from both sides; each
//! subsystem's non-negative accompanying function (`½ eᵀ M e + Σ (θ - θ̂)²/(2ρ)` for a body,
//! `½ I_m e_q² + Σ (θ_a - θ̂_a)²/(2ρ_a)` for a joint); and their sum `ν_total`, which the theorem says does
//! not increase.

use vdc_graph::spatial::SpatialVector;

use crate::controller::{Parameterization, VdcController};
use crate::robot::Robot;

/// What the certificate reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityReport {
    /// `ν_total` at the first control step.
    pub nu_initial: f64,
    /// `ν_total` at the last control step.
    pub nu_final: f64,
    /// Largest `ν_total` seen.
    pub nu_max: f64,
    /// Largest increase of `ν_total` over one control period, relative to `nu_initial` (negative when
    /// `ν_total` decreased at every step). When `nu_initial` is 0 — a non-adaptive run that starts on its
    /// trajectory — the increase is taken relative to `nu_max` instead, the only scale the run has.
    pub max_step_increase: f64,
    /// The same increase in absolute terms (J).
    pub max_step_increase_absolute: f64,
    /// Largest difference between the two sides' evaluation of a cut's virtual power flow (W).
    pub max_cut_mismatch: f64,
    /// Largest magnitude of a virtual power flow seen (W), for scale.
    pub max_abs_power_flow: f64,
    /// Number of control steps observed.
    pub steps: usize,
}

/// Accumulates the certificate along a run.
#[derive(Debug, Clone)]
pub struct StabilityMonitor {
    true_parameters: Vec<f64>,
    nu_initial: Option<f64>,
    nu_previous: f64,
    nu_max: f64,
    max_increase: f64,
    max_mismatch: f64,
    max_flow: f64,
    steps: usize,
}

impl StabilityMonitor {
    /// A monitor for `controller` acting on the plant `truth` (same model structure, true parameters).
    pub fn new(controller: &VdcController, truth: &Robot) -> StabilityMonitor {
        let mut true_parameters = Vec::with_capacity(controller.parameters().len());
        for inertia in truth.inertias().iter().skip(1) {
            match controller.settings().parameterization {
                Parameterization::Zhu13 => {
                    true_parameters.extend_from_slice(inertia.zhu_parameters().as_slice())
                }
                Parameterization::Physical10 => {
                    true_parameters.extend_from_slice(inertia.physical_parameters().as_slice())
                }
            }
        }
        for actuator in truth.actuators() {
            true_parameters.push(actuator.rotor_inertia);
            true_parameters.push(actuator.coulomb);
            if controller.actuator_parameters_per_joint() == 3 {
                true_parameters.push(actuator.viscous);
            }
        }
        StabilityMonitor {
            true_parameters,
            nu_initial: None,
            nu_previous: 0.0,
            nu_max: 0.0,
            max_increase: f64::NEG_INFINITY,
            max_mismatch: 0.0,
            max_flow: 0.0,
            steps: 0,
        }
    }

    /// Observes one control step: the controller's last snapshot, the plant's true cut forces and body
    /// velocities at that instant, and the measured joint state.
    pub fn observe(
        &mut self,
        controller: &VdcController,
        truth: &Robot,
        q: &[f64],
        qd: &[f64],
        true_forces: &[SpatialVector],
        true_velocities: &[SpatialVector],
    ) -> f64 {
        let snap = controller.snapshot();
        let model = truth.model();
        let estimates = controller.parameters();
        let mut nu = 0.0;
        // Parameter-error terms of every subsystem (bodies and joints alike).
        if controller.settings().adaptive {
            for ((theta, hat), rho) in self
                .true_parameters
                .iter()
                .zip(&estimates.estimate)
                .zip(&estimates.rho)
            {
                if *rho > 0.0 {
                    nu += (theta - hat).powi(2) / (2.0 * rho);
                }
            }
        }
        for (j, joint) in model.joints().iter().enumerate() {
            let b = joint.child_body;
            let e = snap.velocities_r[b] - true_velocities[b];
            nu += 0.5 * e.dot(&truth.inertias()[b].momentum(&e));
            let e_q = snap.qd_r[j] - qd[j];
            nu += 0.5 * truth.actuators()[j].rotor_inertia * e_q * e_q;

            // Flows at B_j and at T_j, the latter from both sides.
            let force_error = snap.forces_r[b] - true_forces[b];
            let p_bottom = e.dot(&force_error);
            let p_top_child = p_bottom - e_q * joint.motion_subspace.dot(&force_error);
            let p = joint.parent_body;
            let e_parent = snap.velocities_r[p] - true_velocities[p];
            let e_top = joint.placement.velocity_to_child(&e_parent);
            let force_error_top = model.compiled_joints()[j]
                .motion_at(q[j])
                .force_to_parent(&force_error);
            let p_top_parent = e_top.dot(&force_error_top);
            self.max_mismatch = self.max_mismatch.max((p_top_child - p_top_parent).abs());
            self.max_flow = self.max_flow.max(p_bottom.abs()).max(p_top_parent.abs());
        }
        match self.nu_initial {
            None => {
                self.nu_initial = Some(nu);
                self.nu_max = nu;
            }
            Some(_) => {
                self.max_increase = self.max_increase.max(nu - self.nu_previous);
                self.nu_max = self.nu_max.max(nu);
            }
        }
        self.nu_previous = nu;
        self.steps += 1;
        nu
    }

    /// The certificate so far.
    pub fn report(&self) -> StabilityReport {
        let nu_initial = self.nu_initial.unwrap_or(0.0);
        let increase = if self.max_increase.is_finite() {
            self.max_increase
        } else {
            0.0
        };
        let scale = if nu_initial > 0.0 {
            nu_initial
        } else {
            self.nu_max.max(f64::MIN_POSITIVE)
        };
        StabilityReport {
            nu_initial,
            nu_final: self.nu_previous,
            nu_max: self.nu_max,
            max_step_increase: increase / scale,
            max_step_increase_absolute: increase,
            max_cut_mismatch: self.max_mismatch,
            max_abs_power_flow: self.max_flow,
            steps: self.steps,
        }
    }
}

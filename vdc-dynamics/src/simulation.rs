//! The closed loop: the controller runs at its own rate on the plant's measured `(q, q̇)`, its torque is held
//! over the control period (zero-order hold) while the plant integrates in RK4 substeps; tracking
//! statistics and, optionally, the stability certificate are accumulated along the way.

use crate::controller::VdcController;
use crate::error::DynamicsError;
use crate::plant::Plant;
use crate::power::{StabilityMonitor, StabilityReport};
use crate::trajectory::DesiredState;

/// Timing of a closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationSettings {
    /// Simulated duration, s.
    pub duration: f64,
    /// Control rate, Hz.
    pub control_rate: f64,
    /// RK4 steps of the plant per control period.
    pub plant_substeps: usize,
    /// Compute the stability certificate (one extra forward and inverse dynamics per control step).
    pub certify: bool,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        Self {
            duration: 10.0,
            control_rate: 1000.0,
            plant_substeps: 2,
            certify: true,
        }
    }
}

impl SimulationSettings {
    /// Checks that the durations and rates make sense.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        let bad = |what: &str, message: String| {
            Err(DynamicsError::InvalidParameter {
                what: what.to_string(),
                message,
            })
        };
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return bad(
                "duration",
                format!("{} s must be positive and finite", self.duration),
            );
        }
        if !(self.control_rate.is_finite() && self.control_rate > 0.0) {
            return bad(
                "control_rate",
                format!("{} Hz must be positive and finite", self.control_rate),
            );
        }
        if self.plant_substeps == 0 {
            return bad("plant_substeps", "must be at least 1".to_string());
        }
        if self.duration * self.control_rate > 1e9 {
            return bad(
                "duration",
                "duration × control_rate exceeds 1e9 control steps".to_string(),
            );
        }
        Ok(())
    }

    /// Number of control periods (the run has one more control step, at `t = duration`).
    pub fn periods(&self) -> usize {
        (self.duration * self.control_rate).round().max(1.0) as usize
    }
}

/// Tracking statistics of one joint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointStatistics {
    /// Root mean square of `q_d - q` over the run (rad or m).
    pub rms_error: f64,
    /// Largest `|q_d - q|`.
    pub max_abs_error: f64,
    /// Largest `|q_d - q|` over the second half of the run.
    pub max_abs_error_tail: f64,
    /// Largest `|τ|` (N·m or N).
    pub max_abs_torque: f64,
}

/// What a run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationSummary {
    /// Control steps taken.
    pub steps: usize,
    /// Per joint, in model order.
    pub joints: Vec<JointStatistics>,
    /// The stability certificate, if requested.
    pub stability: Option<StabilityReport>,
}

/// One control step as the observer sees it.
#[derive(Debug)]
pub struct StepRecord<'a> {
    /// Step index.
    pub step: usize,
    /// Time, s.
    pub time: f64,
    /// Measured positions.
    pub q: &'a [f64],
    /// Measured velocities.
    pub qd: &'a [f64],
    /// Desired states.
    pub desired: &'a [DesiredState],
    /// Applied efforts.
    pub tau: &'a [f64],
    /// The controller (estimates, snapshot).
    pub controller: &'a VdcController,
    /// `ν_total` at this step, when certifying.
    pub nu_total: Option<f64>,
}

/// Runs the closed loop from the plant's current state. `observer` sees every control step (logging,
/// progress); it must not be slow if the run should be.
pub fn simulate(
    plant: &mut Plant,
    controller: &mut VdcController,
    settings: &SimulationSettings,
    observer: &mut dyn FnMut(&StepRecord<'_>),
) -> Result<SimulationSummary, DynamicsError> {
    settings.validate()?;
    let n = plant.robot().dof();
    if controller.robot().dof() != n {
        return Err(DynamicsError::WrongLength {
            what: "controller joints",
            expected: n,
            found: controller.robot().dof(),
        });
    }
    let periods = settings.periods();
    let dt = 1.0 / settings.control_rate;
    let tail_start = 0.5 * settings.duration;
    let mut tau = vec![0.0; n];
    let mut qdd = vec![0.0; n];
    let mut q = vec![0.0; n];
    let mut qd = vec![0.0; n];
    let mut stats = vec![JointStatistics::default(); n];
    let mut squared = vec![0.0; n];
    let mut monitor = settings
        .certify
        .then(|| StabilityMonitor::new(controller, plant.robot()));
    for step in 0..=periods {
        let t = step as f64 * dt;
        q.copy_from_slice(plant.q());
        qd.copy_from_slice(plant.qd());
        controller.step(t, &q, &qd, &mut tau)?;
        let nu_total = match monitor.as_mut() {
            Some(monitor) => {
                plant.accelerations(&tau, &mut qdd)?;
                let (truth, forces, velocities) = plant.cut_forces(&qdd)?;
                Some(monitor.observe(controller, truth, &q, &qd, forces, velocities))
            }
            None => None,
        };
        let desired = &controller.snapshot().desired;
        for j in 0..n {
            let error = (desired[j].position - q[j]).abs();
            let s = &mut stats[j];
            squared[j] += error * error;
            s.max_abs_error = s.max_abs_error.max(error);
            if t >= tail_start {
                s.max_abs_error_tail = s.max_abs_error_tail.max(error);
            }
            s.max_abs_torque = s.max_abs_torque.max(tau[j].abs());
        }
        observer(&StepRecord {
            step,
            time: t,
            q: &q,
            qd: &qd,
            desired,
            tau: &tau,
            controller,
            nu_total,
        });
        if step < periods {
            plant.advance(&tau, dt, settings.plant_substeps)?;
        }
    }
    let samples = (periods + 1) as f64;
    for (s, sq) in stats.iter_mut().zip(&squared) {
        s.rms_error = (sq / samples).sqrt();
    }
    Ok(SimulationSummary {
        steps: periods + 1,
        joints: stats,
        stability: monitor.map(|m| m.report()),
    })
}

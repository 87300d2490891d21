//! The scenario's `[tasks.NAME]` tables: a frame that follows a pose in space, driven by the joints of
//! the chain from the root to it.
//!
//! `frame = "LINK"` (omitted: NAME is an arm's name and its tip frame is used), `position = [x, y, z]`
//! and `rpy = [roll, pitch, yaw]` as formulas in `t` (m and rad, world coordinates; an omitted one holds
//! the frame's start), `relative = true` (a displacement and a rotation from the pose at t = 0),
//! `orientation = false` (the position only), and the gains `lambda`, `singular_threshold`,
//! `max_damping`, `posture_gain` of [`vdc_dynamics::TaskSettings`].

use std::collections::BTreeMap;

use serde::Deserialize;
use vdc_dynamics::task_space::{Task, TaskSettings};
use vdc_dynamics::trajectory::{ExpressionTrajectory, JointTrajectory, PoseTrajectory};
use vdc_graph::{Decomposition, Model};

use super::{Checker, JointSection, ScenarioError};

/// One `[tasks.NAME]` table as written.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TaskSection {
    frame: Option<String>,
    position: Option<Vec<String>>,
    rpy: Option<Vec<String>>,
    relative: Option<bool>,
    orientation: Option<bool>,
    lambda: Option<f64>,
    singular_threshold: Option<f64>,
    max_damping: Option<f64>,
    posture_gain: Option<f64>,
}

/// Every `[tasks.NAME]` table checked into a task of `model`; `lambda` is the default λ. A joint with a
/// `desired` under `[joints]` may not be driven by a task, and no two tasks may share a joint.
pub(super) fn build_tasks(
    check: &Checker<'_>,
    sections: &BTreeMap<String, TaskSection>,
    joints: &BTreeMap<String, JointSection>,
    model: &Model,
    lambda: f64,
) -> Result<Vec<Task>, ScenarioError> {
    let mut tasks: Vec<Task> = Vec::with_capacity(sections.len());
    let mut driver: Vec<Option<&str>> = vec![None; model.dof()];
    for (name, section) in sections {
        let task = build_task(check, name, section, model, lambda)?;
        for &j in task.joints() {
            let joint = &model.joints()[j].name;
            if let Some(other) = driver[j] {
                return Err(check.error(
                    &format!("tasks.{name}"),
                    format!("joint '{joint}' is driven by task '{other}' too: tasks may not share joints"),
                ));
            }
            driver[j] = Some(name.as_str());
            if joints.get(joint).is_some_and(|s| s.desired.is_some()) {
                return Err(check.error(
                    &format!("joints.{joint}.desired"),
                    format!(
                        "joint '{joint}' is driven by task '{name}' (tasks.{name}): give it no desired trajectory (initial and initial_velocity may stay)"
                    ),
                ));
            }
        }
        tasks.push(task);
    }
    Ok(tasks)
}

/// One task: its frame, its trajectory and its settings.
fn build_task(
    check: &Checker<'_>,
    name: &str,
    section: &TaskSection,
    model: &Model,
    lambda: f64,
) -> Result<Task, ScenarioError> {
    let key = |k: &str| format!("tasks.{name}.{k}");
    let frame = match &section.frame {
        Some(frame) => frame.clone(),
        None => arm_tip(check, name, model)?,
    };
    let position = section
        .position
        .as_ref()
        .map(|p| formulas(check, &key("position"), p))
        .transpose()?;
    let rpy = section
        .rpy
        .as_ref()
        .map(|r| formulas(check, &key("rpy"), r))
        .transpose()?;
    let orientation = section.orientation.unwrap_or(true);
    if !orientation && rpy.is_some() {
        return Err(check.error(
            &key("rpy"),
            "a position-only task (orientation = false) has no orientation to follow",
        ));
    }
    let defaults = TaskSettings::default();
    let positive = |k: &str, v: Option<f64>, default: f64| match v {
        Some(v) => check.positive(&key(k), v),
        None => Ok(default),
    };
    let non_negative = |k: &str, v: Option<f64>, default: f64| match v {
        Some(v) => check.non_negative(&key(k), v),
        None => Ok(default),
    };
    let settings = TaskSettings {
        lambda: positive("lambda", section.lambda, lambda)?,
        orientation,
        singular_threshold: positive(
            "singular_threshold",
            section.singular_threshold,
            defaults.singular_threshold,
        )?,
        max_damping: non_negative("max_damping", section.max_damping, defaults.max_damping)?,
        posture_gain: non_negative("posture_gain", section.posture_gain, defaults.posture_gain)?,
    };
    if settings.singular_threshold >= 1.0 {
        return Err(check.error(&key("singular_threshold"), "must be below 1"));
    }
    let trajectory = PoseTrajectory::new(position, rpy).relative(section.relative.unwrap_or(false));
    Task::new(model, name, &frame, Box::new(trajectory), settings).map_err(|e| {
        let at = if section.frame.is_some() {
            key("frame")
        } else {
            format!("tasks.{name}")
        };
        check.error(&at, e.to_string())
    })
}

/// The tip frame of the arm called `name`, for a task without `frame`.
fn arm_tip(check: &Checker<'_>, name: &str, model: &Model) -> Result<String, ScenarioError> {
    let decomposition = Decomposition::new(model);
    match decomposition.arms().iter().find(|a| a.name == name) {
        Some(arm) => Ok(model.frames()[arm.tip_frame].name.clone()),
        None => {
            let arms: Vec<&str> = decomposition
                .arms()
                .iter()
                .map(|a| a.name.as_str())
                .collect();
            Err(check.error(
                &format!("tasks.{name}"),
                format!(
                    "no frame given and robot '{}' has no arm named '{name}' (its arms: {}); give frame = \"LINK\"",
                    model.name(),
                    arms.join(", ")
                ),
            ))
        }
    }
}

/// Three formulas in `t` under `key`, each finite with its derivatives at `t = 0`.
fn formulas(
    check: &Checker<'_>,
    key: &str,
    texts: &[String],
) -> Result<[Box<dyn JointTrajectory>; 3], ScenarioError> {
    if texts.len() != 3 {
        return Err(check.error(key, format!("needs 3 formulas in t, got {}", texts.len())));
    }
    let parse = |i: usize| -> Result<Box<dyn JointTrajectory>, ScenarioError> {
        ExpressionTrajectory::parse(&texts[i])
            .and_then(|f| f.check_finite_at(0.0).map(|()| f))
            .map(|f| Box::new(f) as Box<dyn JointTrajectory>)
            .map_err(|e| check.error(key, format!("entry {}: {e}", i + 1)))
    };
    Ok([parse(0)?, parse(1)?, parse(2)?])
}

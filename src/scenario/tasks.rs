//! The scenario's `[tasks.NAME]` tables: a frame that follows a pose in space, driven by the joints of
//! the chain from the root to it.
//!
//! `frame = "LINK"` (omitted: NAME is an arm's name and its tip frame is used), `position = [x, y, z]`
//! and `rpy = [roll, pitch, yaw]` as formulas in `t` (m and rad, world coordinates; an omitted one holds
//! the frame's start), `relative = true` (a displacement and a rotation from the pose at t = 0),
//! `orientation = false` (the position only), or instead of the formulas
//! `waypoints = [{ t = 0.0, position = [x, y, z], rpy = [roll, pitch, yaw] }, ...]` (numbers; at least
//! two, times increasing, each key in every waypoint or in none; a smooth interpolation, see
//! [`PoseTrajectory::from_waypoints`]), `axes = ["x", "y", "yaw"]` (the rows of the world twist followed:
//! `x`, `y`, `z` of the position, `roll`, `pitch`, `yaw` the rotations about the world x, y, z axes; all
//! six by default), and the gains `lambda`, `singular_threshold`,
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
    waypoints: Option<Vec<WaypointSection>>,
    relative: Option<bool>,
    orientation: Option<bool>,
    axes: Option<Vec<String>>,
    lambda: Option<f64>,
    singular_threshold: Option<f64>,
    max_damping: Option<f64>,
    posture_gain: Option<f64>,
}

/// One entry of a task's `waypoints` list as written.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct WaypointSection {
    t: f64,
    position: Option<Vec<f64>>,
    rpy: Option<Vec<f64>>,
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
    let orientation = section.orientation.unwrap_or(true);
    let axes = match &section.axes {
        Some(names) => axis_rows(check, &key("axes"), names)?,
        None => [true; 6],
    };
    if !orientation && axes[3..].iter().any(|&a| a) && section.axes.is_some() {
        return Err(check.error(
            &key("axes"),
            "a position-only task (orientation = false) follows no rotation: leave roll, pitch and yaw out",
        ));
    }
    // Angles are wanted when some rotation row is followed.
    let orientation = orientation && axes[3..].iter().any(|&a| a);
    let trajectory = match &section.waypoints {
        Some(waypoints) => {
            for (formula, given) in [("position", &section.position), ("rpy", &section.rpy)] {
                if given.is_some() {
                    return Err(check.error(
                        &key(formula),
                        format!(
                            "give either formulas (position, rpy) or waypoints (tasks.{name}.waypoints), not both"
                        ),
                    ));
                }
            }
            waypoint_trajectory(check, &key("waypoints"), waypoints, orientation)?
        }
        None => {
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
            if !orientation && rpy.is_some() {
                return Err(check.error(
                    &key("rpy"),
                    "a position-only task (orientation = false, or axes without roll, pitch, yaw) has no orientation to follow",
                ));
            }
            PoseTrajectory::new(position, rpy)
        }
    };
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
        axes,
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
    let trajectory = trajectory.relative(section.relative.unwrap_or(false));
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

/// The `waypoints` list under `key` as a trajectory: at least two, times strictly increasing, `position`
/// and `rpy` each 3 finite numbers and given in every waypoint or in none (no `rpy` in a position-only
/// task). Errors name the waypoint by its index, `key[i]`, from 0.
fn waypoint_trajectory(
    check: &Checker<'_>,
    key: &str,
    waypoints: &[WaypointSection],
    orientation: bool,
) -> Result<PoseTrajectory, ScenarioError> {
    if waypoints.len() < 2 {
        return Err(check.error(
            key,
            format!(
                "needs at least 2 waypoints ({{ t = ..., position = [...], rpy = [...] }}), got {}",
                waypoints.len()
            ),
        ));
    }
    let mut times = Vec::with_capacity(waypoints.len());
    let mut positions = Vec::with_capacity(waypoints.len());
    let mut angles = Vec::with_capacity(waypoints.len());
    for (i, w) in waypoints.iter().enumerate() {
        let at = |k: &str| format!("{key}[{i}].{k}");
        let t = check.finite(&at("t"), w.t)?;
        if let Some(&previous) = times.last()
            && t <= previous
        {
            return Err(check.error(
                &at("t"),
                format!(
                    "waypoint times must increase: {t} s follows {previous} s (waypoint {})",
                    i - 1
                ),
            ));
        }
        times.push(t);
        for (part, given, list, first) in [
            (
                "position",
                &w.position,
                &mut positions,
                waypoints[0].position.is_some(),
            ),
            ("rpy", &w.rpy, &mut angles, waypoints[0].rpy.is_some()),
        ] {
            match given {
                Some(values) if first => list.push(check.vector3(&at(part), values)?),
                None if !first => {}
                Some(_) => {
                    return Err(check.error(
                        &at(part),
                        format!("waypoint {i} has a {part} but waypoint 0 has none: give it in every waypoint or in none"),
                    ));
                }
                None => {
                    return Err(check.error(
                        &format!("{key}[{i}]"),
                        format!("waypoint {i} has no {part} but waypoint 0 has one: give it in every waypoint or in none"),
                    ));
                }
            }
        }
    }
    if !orientation && !angles.is_empty() {
        return Err(check.error(
            &format!("{key}[0].rpy"),
            "a position-only task (orientation = false, or axes without roll, pitch, yaw) has no orientation to follow",
        ));
    }
    let positions = (!positions.is_empty()).then_some(positions.as_slice());
    let angles = (!angles.is_empty()).then_some(angles.as_slice());
    PoseTrajectory::from_waypoints(&times, positions, angles)
        .map_err(|e| check.error(key, e.to_string()))
}

/// The rows of the world twist named in `axes` (`x`, `y`, `z`, `roll`, `pitch`, `yaw`), each at most
/// once, at least one.
fn axis_rows(check: &Checker<'_>, key: &str, names: &[String]) -> Result<[bool; 6], ScenarioError> {
    const NAMES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];
    if names.is_empty() {
        return Err(check.error(
            key,
            "names no row: give some of \"x\", \"y\", \"z\", \"roll\", \"pitch\", \"yaw\"",
        ));
    }
    let mut rows = [false; 6];
    for name in names {
        let Some(r) = NAMES.iter().position(|n| n == name) else {
            return Err(check.error(
                key,
                format!(
                    "unknown axis {name:?} (the rows of the world twist: \"x\", \"y\", \"z\", \"roll\", \"pitch\", \"yaw\")"
                ),
            ));
        };
        if rows[r] {
            return Err(check.error(key, format!("axis {name:?} is named twice")));
        }
        rows[r] = true;
    }
    Ok(rows)
}

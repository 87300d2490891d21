//! Tasks in space against truths computed another way (theory note §3.2, Cartesian form):
//! - `q̈_r` is the time derivative of `q̇_r`: a central difference of `q̇_r` along a smooth joint path,
//!   for a 6-D task on a redundant chain (posture term on), a position-only task, and a run where the
//!   damping is always on (its rate enters);
//! - undamped on a square chain, the frame Jacobian of `vdc_graph` (itself checked against differences of
//!   the poses) maps `q̇_r` onto the required twist `[v_d + λ e_p; ω_d + λ e_o]`, and `exp(e_o) R = R_d`;
//! - a task on some rows of the twist (`TaskSettings::axes`) keeps `q̈_r` the derivative of `q̇_r`, and on
//!   a chain with as many joints as rows reproduces those rows of the required twist, the others free;
//! - bad tasks are errors naming the task, the joint or the setting.

use nalgebra::{Matrix6xX, Rotation3, Vector6};
use vdc_dynamics::task_space::{Task, TaskSettings, TaskStatus};
use vdc_dynamics::trajectory::{ConstantTrajectory, PoseTrajectory};
use vdc_dynamics::{ControllerSettings, JointGains, JointTrajectory, Robot, VdcController};
use vdc_graph::{Inertial, JacobianFrame, JointSpec, KinematicsWorkspace, Model, RobotBuilder};

/// A spatial chain of `joints` joints (at most 7) on general axes, with a prismatic third joint, and a
/// tool frame offset from the last body.
fn chain(joints: usize) -> Model {
    let rod = || Inertial::solid_cylinder(1.0, [0.0, 0.0, 0.1], 0.03, 0.2);
    let axes = [
        [0.0, 0.0, 1.0],
        [0.0, 1.0, 0.0],
        [0.3, 0.1, 1.0],
        [1.0, 0.0, 0.2],
        [0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 0.2, 1.0],
    ];
    let mut builder = RobotBuilder::new("chain").link("l0");
    for k in 0..joints {
        let (parent, child) = (format!("l{k}"), format!("l{}", k + 1));
        let spec = JointSpec::new()
            .xyz([0.02, -0.01, 0.2])
            .rpy([0.1 * k as f64, -0.2, 0.3])
            .axis(axes[k]);
        builder = builder.body(child.clone(), rod());
        builder = if k == 2 {
            builder.prismatic(format!("j{k}"), parent, child, spec.limits(-0.5, 0.5))
        } else {
            builder.revolute(format!("j{k}"), parent, child, spec.limits(-3.0, 3.0))
        };
    }
    let tip = format!("l{joints}");
    builder
        .frame(
            "tool",
            tip,
            JointSpec::new()
                .xyz([0.05, 0.02, 0.12])
                .rpy([0.2, 0.0, -0.1]),
        )
        .build()
        .unwrap()
}

/// A controller on `model` that does not adapt (a step changes nothing), every joint held at 0, no task.
fn bare_controller(model: &Model) -> VdcController {
    let n = model.dof();
    let hold: Vec<Box<dyn JointTrajectory>> = (0..n)
        .map(|_| Box::new(ConstantTrajectory(0.0)) as Box<dyn JointTrajectory>)
        .collect();
    let mut gains = ControllerSettings::uniform(n, JointGains::default());
    gains.adaptive = false;
    VdcController::new(Robot::new(model.clone()), gains, hold).unwrap()
}

/// [`bare_controller`] with one task on the tool.
fn controller(model: &Model, settings: TaskSettings, q0: &[f64]) -> VdcController {
    let mut c = bare_controller(model);
    let rpy = settings.orientation.then_some([
        "0.3*sin(1.3*t)",
        "0.2*t - 0.1*t^2",
        "0.4*cos(0.7*t) - 0.4",
    ]);
    let pose =
        PoseTrajectory::from_formulas(["0.05*sin(2*t)", "0.04*(1 - cos(1.5*t))", "-0.03*t"], rpy)
            .unwrap()
            .relative(true);
    let task = Task::new(model, "tool", "tool", Box::new(pose), settings).unwrap();
    c.add_task(task, q0).unwrap();
    c
}

/// A smooth joint path about `q0` that leaves the desired one: `q(t) = q0 + 0.3 sin(ω_j t + φ_j)`.
fn path(q0: &[f64], t: f64) -> (Vec<f64>, Vec<f64>) {
    let mut q = q0.to_vec();
    let mut qd = vec![0.0; q0.len()];
    for j in 0..q0.len() {
        let (w, phase) = (0.8 + 0.3 * j as f64, 0.5 * j as f64);
        q[j] += 0.3 * ((w * t + phase).sin() - phase.sin());
        qd[j] = 0.3 * w * (w * t + phase).cos();
    }
    (q, qd)
}

/// The largest `|q̈_r − (q̇_r(t+h) − q̇_r(t−h))/2h|` over a few times, relative to the largest `|q̈_r|`.
fn worst_derivative_error(model: &Model, settings: TaskSettings, q0: &[f64]) -> (f64, f64) {
    let mut c = controller(model, settings, q0);
    let n = model.dof();
    let mut tau = vec![0.0; n];
    let mut qd_r_at = |c: &mut VdcController, t: f64| {
        let (q, qd) = path(q0, t);
        c.step(t, &q, &qd, &mut tau).unwrap();
        (c.snapshot().qd_r.clone(), c.snapshot().qdd_r.clone())
    };
    let h = 1e-5;
    let (mut worst, mut largest): (f64, f64) = (0.0, 0.0);
    for t in [0.1, 0.7, 1.6, 2.9] {
        let (_, qdd_r) = qd_r_at(&mut c, t);
        let (plus, _) = qd_r_at(&mut c, t + h);
        let (minus, _) = qd_r_at(&mut c, t - h);
        for j in 0..n {
            let fd = (plus[j] - minus[j]) / (2.0 * h);
            worst = worst.max((qdd_r[j] - fd).abs());
            largest = largest.max(qdd_r[j].abs());
        }
    }
    eprintln!("q̈_r against differences: worst {worst:e} of up to {largest:e}");
    (worst, largest)
}

/// The world-aligned Jacobian of the tool frame at `q`, with the kinematics it was read from.
fn tool_jacobian(model: &Model, q: &[f64]) -> (KinematicsWorkspace, Matrix6xX<f64>) {
    let mut ws = KinematicsWorkspace::new(model);
    ws.update(model, q).unwrap();
    let mut jac = Matrix6xX::zeros(model.dof());
    let tool = model.frame_index("tool").unwrap();
    ws.frame_jacobian(model, tool, JacobianFrame::WorldAligned, &mut jac)
        .unwrap();
    (ws, jac)
}

/// The required twist `[v_d + λ e_p; ω_d + λ e_o]` of a task's last step, with the default `λ`.
fn required_twist(status: &TaskStatus) -> Vector6<f64> {
    let d = status.desired;
    let lambda = TaskSettings::default().lambda;
    let v = d.velocity + status.position_error * lambda;
    let w = d.angular_velocity + status.orientation_error * lambda;
    Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

const Q0: [f64; 7] = [0.2, -0.5, 0.1, 0.9, -0.4, 0.6, 0.3];

#[test]
fn required_acceleration_is_the_derivative_of_the_required_rate() {
    let model = chain(7);
    let six = TaskSettings::default();
    let (worst, largest) = worst_derivative_error(&model, six, &Q0);
    // Central differences with h = 1e-5: truncation ~h² |d³q̇_r/dt³|, relative to the largest |q̈_r|.
    // Measured 5.0e-9 of q̈_r up to 130 (the path passes near a singular configuration, undamped);
    // tolerance 1.5e-8 relative. A missing J̇ term or a wrong log-map derivative gives O(1).
    assert!(
        worst < 1.5e-8 * largest && largest > 0.1,
        "worst {worst:e}, largest {largest:e}"
    );
    let position = TaskSettings {
        orientation: false,
        ..TaskSettings::default()
    };
    let (worst, largest) = worst_derivative_error(&model, position, &Q0);
    // Measured 4.2e-9 of up to 7.5 (5.5e-10 relative); tolerance 1.7e-9 relative.
    assert!(
        worst < 1.7e-9 * largest && largest > 0.1,
        "worst {worst:e}, largest {largest:e}"
    );
}

#[test]
fn required_acceleration_stays_the_derivative_while_damped() {
    let model = chain(6);
    // A threshold above every singular value of this chain: μ² and its rate are never 0.
    let damped = TaskSettings {
        singular_threshold: 0.99,
        max_damping: 0.3,
        ..TaskSettings::default()
    };
    let (worst, largest) = worst_derivative_error(&model, damped, &Q0[..6]);
    // Measured 7.1e-10 of up to 6.1 (1.2e-10 relative); tolerance 3.5e-10 relative.
    assert!(
        worst < 3.5e-10 * largest && largest > 0.1,
        "worst {worst:e}, largest {largest:e}"
    );
    let mut c = controller(&model, damped, &Q0[..6]);
    let mut tau = [0.0; 6];
    c.step(0.3, &Q0[..6], &[0.1; 6], &mut tau).unwrap();
    assert!(c.tasks()[0].status().damping > 0.0);
}

#[test]
fn undamped_square_chain_reproduces_the_required_twist() {
    let model = chain(6);
    let q0 = &Q0[..6];
    let mut c = controller(&model, TaskSettings::default(), q0);
    let (q, qd) = path(q0, 0.8);
    let mut tau = [0.0; 6];
    c.step(0.8, &q, &qd, &mut tau).unwrap();
    let status = *c.tasks()[0].status();
    assert_eq!(
        status.damping, 0.0,
        "the test's configuration is far from singular"
    );
    let (ws, jac) = tool_jacobian(&model, &q);
    let tool = model.frame_index("tool").unwrap();
    let twist = &jac * nalgebra::DVector::from_column_slice(&c.snapshot().qd_r);
    let d = status.desired;
    let expected = required_twist(&status);
    let gap = (Vector6::from_iterator(twist.iter().copied()) - expected).amax();
    eprintln!("J q̇_r − w: {gap:e}");
    // A 6 × 6 solve of a well-conditioned J Jᵀ: round-off. Measured 2.3e-14; tolerance 7e-14.
    assert!(gap < 7e-14, "gap {gap:e}");
    let pose = ws.frame_pose(&model, tool).unwrap();
    assert!((status.pose.translation - pose.translation).amax() < 1e-15);
    assert!((d.position - pose.translation - status.position_error).amax() < 1e-15);
    // The orientation error is the rotation vector from R to R_d.
    let turned = Rotation3::new(status.orientation_error).into_inner() * pose.rotation;
    assert!((turned - d.rotation).amax() < 1e-14);
    assert!(status.orientation_error.norm() > 1e-3);
    // sqrt(det(J Jᵀ)) = |det J| for a square J: the product of the singular values.
    let square = nalgebra::Matrix6::from_iterator(jac.iter().copied());
    let expected = square.determinant().abs();
    let relative = (status.manipulability - expected).abs() / expected;
    eprintln!(
        "manipulability {} vs |det J| {expected}: {relative:e}",
        status.manipulability
    );
    // Measured 1.2e-15 relative (the eigenvalues of J Jᵀ against an LU determinant); tolerance 4e-15.
    assert!(
        relative <= 4e-15 && expected > 1e-4,
        "{} vs {expected}",
        status.manipulability
    );
}

/// On a redundant chain the required rates are the least-squares solution of the required twist plus the
/// posture term in the null space: `q̇_r = J⁺ w + (I − J⁺ J) k_n (q_rest − q)`, with `J⁺ = Jᵀ (J Jᵀ)⁻¹`
/// computed here from the frame Jacobian (undamped, far from a singularity). A rest configuration set
/// on the task before it is added is the one the posture term pulls toward.
#[test]
fn on_a_redundant_chain_the_posture_term_moves_the_null_space_alone() {
    let model = chain(7);
    let q0 = &Q0[..7];
    let settings = TaskSettings {
        posture_gain: 2.5,
        ..TaskSettings::default()
    };
    let mut c = bare_controller(&model);
    let pose = PoseTrajectory::from_formulas(["0.05*sin(2*t)", "0.02*t", "-0.03*t"], None)
        .unwrap()
        .relative(true);
    let mut task = Task::new(&model, "tool", "tool", Box::new(pose), settings).unwrap();
    let rest = [0.5, -0.2, 0.0, 0.4, 0.1, -0.3, 0.8];
    task.set_rest(&rest).unwrap();
    c.add_task(task, q0).unwrap();
    assert_eq!(c.tasks()[0].rest(), &rest);
    let (q, qd) = path(q0, 0.6);
    let mut tau = [0.0; 7];
    c.step(0.6, &q, &qd, &mut tau).unwrap();
    let status = *c.tasks()[0].status();
    assert_eq!(status.damping, 0.0);
    let (_, jac) = tool_jacobian(&model, &q);
    let twist = required_twist(&status);
    let pinv = jac.transpose() * (&jac * jac.transpose()).try_inverse().unwrap();
    let z = nalgebra::DVector::from_iterator(7, (0..7).map(|j| 2.5 * (rest[j] - q[j])));
    let null = nalgebra::DMatrix::identity(7, 7) - &pinv * &jac;
    let expected = &pinv * twist + &null * &z;
    let qd_r = nalgebra::DVector::from_column_slice(&c.snapshot().qd_r);
    let gap = (&qd_r - &expected).amax();
    eprintln!("q̇_r − (J⁺ w + N z): {gap:e}");
    // Measured 1.2e-14 (a 6 × 6 solve of a well-conditioned J Jᵀ and the pseudo-inverse formed here);
    // tolerance 4e-14.
    assert!(gap < 4e-14, "gap {gap:e}");
    // The posture term is not idle here: it moves the rates by more than round-off.
    assert!((&null * &z).amax() > 0.05, "{}", (&null * &z).amax());
}

/// The rows a task follows, its name, frame and settings as given, and the rest configuration's checks.
#[test]
fn a_task_keeps_what_it_was_given() {
    let all = TaskSettings::default();
    assert_eq!(all.rows(), [true; 6]);
    assert!(all.follows_orientation());
    let position = TaskSettings {
        orientation: false,
        ..TaskSettings::default()
    };
    assert_eq!(position.rows(), [true, true, true, false, false, false]);
    assert!(!position.follows_orientation());
    let some = TaskSettings {
        axes: [false, true, false, false, false, true],
        ..TaskSettings::default()
    };
    assert_eq!(some.rows(), [false, true, false, false, false, true]);
    assert!(some.follows_orientation());
    let flat = TaskSettings {
        axes: [true, true, false, false, false, false],
        ..TaskSettings::default()
    };
    assert!(!flat.follows_orientation());
    let model = chain(4);
    let hold = PoseTrajectory::from_formulas(["0", "0", "0"], None).unwrap();
    let settings = TaskSettings {
        lambda: 7.0,
        posture_gain: 0.3,
        ..TaskSettings::default()
    };
    let mut task = Task::new(&model, "grip", "l3", Box::new(hold), settings).unwrap();
    assert_eq!(task.name(), "grip");
    assert_eq!(task.frame(), model.frame_index("l3").unwrap());
    assert_ne!(task.frame(), model.frame_index("tool").unwrap());
    assert_eq!(task.joints(), &[0, 1, 2]);
    assert_eq!(
        (task.settings().lambda, task.settings().posture_gain),
        (7.0, 0.3)
    );
    for (bad, shown) in [
        (vec![0.1, 0.2], "[0.1, 0.2]"),
        (vec![0.1, f64::NAN, 0.3], "NaN"),
    ] {
        let err = task.set_rest(&bad).unwrap_err().to_string();
        assert!(
            err.starts_with("task 'grip': rest configuration") && err.contains(shown),
            "{err}"
        );
    }
    assert_eq!(task.rest(), &[0.0; 3]);
    task.set_rest(&[0.1, 0.2, 0.3]).unwrap();
    assert_eq!(task.rest(), &[0.1, 0.2, 0.3]);
}

/// `x`, `z` and the rotation about `y`: three rows of the six.
const SOME_ROWS: [bool; 6] = [true, false, true, false, true, false];

#[test]
fn a_task_on_some_rows_follows_them_alone() {
    let rows = TaskSettings {
        axes: SOME_ROWS,
        ..TaskSettings::default()
    };
    // Three rows on four joints (redundant: the posture term acts) keep q̈_r the derivative of q̇_r.
    let (worst, largest) = worst_derivative_error(&chain(4), rows, &Q0[..4]);
    // Measured 3.0e-9 of up to 13 (2.2e-10 relative); tolerance 6.6e-10 relative.
    assert!(
        worst < 6.6e-10 * largest && largest > 0.1,
        "worst {worst:e}, largest {largest:e}"
    );
    // Three rows on three joints: J q̇_r reproduces the required twist in those rows exactly; the other
    // rows are whatever the motion gives, and their errors are not reported.
    let model = chain(3);
    let q0 = &Q0[..3];
    let mut c = controller(&model, rows, q0);
    let (q, qd) = path(q0, 0.8);
    let mut tau = [0.0; 3];
    c.step(0.8, &q, &qd, &mut tau).unwrap();
    let status = *c.tasks()[0].status();
    assert_eq!(status.damping, 0.0, "far from singular");
    let mut ws = KinematicsWorkspace::new(&model);
    ws.update(&model, &q).unwrap();
    let mut jac = Matrix6xX::zeros(3);
    let tool = model.frame_index("tool").unwrap();
    ws.frame_jacobian(&model, tool, JacobianFrame::WorldAligned, &mut jac)
        .unwrap();
    let twist = jac * nalgebra::DVector::from_column_slice(&c.snapshot().qd_r);
    let d = status.desired;
    let lambda = TaskSettings::default().lambda;
    let v = d.velocity + status.position_error * lambda;
    let w = d.angular_velocity + status.orientation_error * lambda;
    let expected = Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
    let pose = ws.frame_pose(&model, tool).unwrap();
    // The full errors, the selected rows of which the status reports.
    let e_p = d.position - pose.translation;
    let e_o =
        Rotation3::from_matrix_unchecked(d.rotation * pose.rotation.transpose()).scaled_axis();
    let mut gap: f64 = 0.0;
    for r in 0..6 {
        let reported = if r < 3 {
            status.position_error[r]
        } else {
            status.orientation_error[r - 3]
        };
        let full = if r < 3 { e_p[r] } else { e_o[r - 3] };
        if SOME_ROWS[r] {
            gap = gap.max((twist[r] - expected[r]).abs());
            assert!(
                (reported - full).abs() < 1e-14,
                "row {r}: {reported} vs {full}"
            );
        } else {
            assert_eq!(reported, 0.0, "row {r}");
            assert!(
                full.abs() > 1e-4,
                "row {r} is not followed and drifts: {full}"
            );
        }
    }
    eprintln!("selected rows of J q̇_r − w: {gap:e}");
    // A 3 × 3 solve: round-off. Measured 3.3e-16; tolerance 1e-15.
    assert!(gap < 1e-15, "gap {gap:e}");
    let none = TaskSettings {
        axes: [false; 6],
        ..TaskSettings::default()
    };
    let hold = PoseTrajectory::from_formulas(["0", "0", "0"], None).unwrap();
    let err = Task::new(&model, "t", "tool", Box::new(hold), none).unwrap_err();
    assert!(
        err.to_string().starts_with("task 't': axes: no row"),
        "{err}"
    );
}

#[test]
fn bad_tasks_are_errors_naming_them() {
    let model = chain(4);
    let hold = || PoseTrajectory::from_formulas(["0", "0", "0"], None).unwrap();
    let err = Task::new(
        &model,
        "t",
        "nowhere",
        Box::new(hold()),
        TaskSettings::default(),
    )
    .unwrap_err();
    assert_eq!(err.to_string(), "robot 'chain': no link named 'nowhere'");
    let err = Task::new(&model, "t", "l0", Box::new(hold()), TaskSettings::default()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "task 't': link 'l0' is on the root body: no joint moves it"
    );
    let bad = TaskSettings {
        singular_threshold: 1.5,
        ..TaskSettings::default()
    };
    let err = Task::new(&model, "t", "tool", Box::new(hold()), bad).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("task 't': singular_threshold: 1.5 is out of range"),
        "{err}"
    );
    // The ends of each range: λ and the threshold open at 0, the threshold open at 1; no damping and
    // no posture term are allowed.
    for (key, bad) in [
        (
            "lambda",
            TaskSettings {
                lambda: 0.0,
                ..TaskSettings::default()
            },
        ),
        (
            "singular_threshold",
            TaskSettings {
                singular_threshold: 0.0,
                ..TaskSettings::default()
            },
        ),
        (
            "singular_threshold",
            TaskSettings {
                singular_threshold: 1.0,
                ..TaskSettings::default()
            },
        ),
    ] {
        let err = Task::new(&model, "t", "tool", Box::new(hold()), bad)
            .unwrap_err()
            .to_string();
        assert!(err.starts_with(&format!("task 't': {key}: ")), "{err}");
    }
    let free = TaskSettings {
        max_damping: 0.0,
        posture_gain: 0.0,
        ..TaskSettings::default()
    };
    assert!(Task::new(&model, "t", "tool", Box::new(hold()), free).is_ok());
    let mut c = controller(&model, TaskSettings::default(), &Q0[..4]);
    let second = Task::new(
        &model,
        "again",
        "l2",
        Box::new(hold()),
        TaskSettings::default(),
    )
    .unwrap();
    let err = c.add_task(second, &Q0[..4]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "task 'again': joint 'j0' is already driven by task 'tool': tasks may not share joints"
    );
    assert_eq!(c.tasks().len(), 1);
    assert_eq!(c.tasks()[0].joints(), &[0, 1, 2, 3]);
    assert_eq!(c.tasks()[0].rest(), &Q0[..4]);
    // Two arms of a torso: a second task of the same name is refused even on joints of its own.
    let rod = || Inertial::solid_cylinder(1.0, [0.0, 0.0, 0.1], 0.03, 0.2);
    let arms = RobotBuilder::new("two")
        .link("torso")
        .body("left", rod())
        .body("right", rod())
        .revolute(
            "jl",
            "torso",
            "left",
            JointSpec::new().axis([0.0, 1.0, 0.0]),
        )
        .revolute(
            "jr",
            "torso",
            "right",
            JointSpec::new().xyz([0.0, 0.3, 0.0]),
        )
        .build()
        .unwrap();
    let hold2: Vec<Box<dyn JointTrajectory>> = vec![
        Box::new(ConstantTrajectory(0.0)),
        Box::new(ConstantTrajectory(0.0)),
    ];
    let gains = ControllerSettings::uniform(2, JointGains::default());
    let mut c = VdcController::new(Robot::new(arms.clone()), gains, hold2).unwrap();
    let axes = [true, false, false, false, false, false];
    let one_row = || TaskSettings {
        axes,
        ..TaskSettings::default()
    };
    let left = Task::new(&arms, "hand", "left", Box::new(hold()), one_row()).unwrap();
    c.add_task(left, &[0.0, 0.0]).unwrap();
    let right = Task::new(&arms, "hand", "right", Box::new(hold()), one_row()).unwrap();
    let err = c.add_task(right, &[0.0, 0.0]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "task 'hand': a task named 'hand' exists already"
    );
    let other = Task::new(&arms, "other", "right", Box::new(hold()), one_row()).unwrap();
    c.add_task(other, &[0.0, 0.0]).unwrap();
    assert_eq!(c.tasks().len(), 2);
}

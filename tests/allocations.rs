//! The real-time hot path allocates nothing once warmed up: inverse and forward dynamics, the VDC control
//! step (adaptive and not, both parameterizations, formula, spline and constant trajectories), and one
//! simulator control period (control step, certificate and plant integration), and the frame kinematics
//! (placements, Jacobians, mass centre, random configurations).
//!
//! A counting global allocator (this test binary's own) counts the allocations each thread makes, and the
//! bytes they ask for, so the tests can run in parallel. The set-up of a closed-loop run asks for memory
//! in proportion to the robot's size (no dense matrix of the whole robot).

#![allow(unsafe_code)]

#[path = "../benches/common/mod.rs"]
mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

use vdc::dynamics::trajectory::{ConstantTrajectory, ExpressionTrajectory, SampledTrajectory};
use vdc::dynamics::{
    Actuator, ControllerSettings, DynamicsWorkspace, JointGains, JointTrajectory, Parameterization,
    Plant, Robot, SimulationSettings, Simulator, VdcController, forward_dynamics, inverse_dynamics,
};
use vdc::graph::Model;
use vdc::scenario::Scenario;

/// Counts allocations per thread, then defers to the system allocator.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    static BYTES: Cell<usize> = const { Cell::new(0) };
}

fn count(bytes: usize) {
    // `try_with`: the thread-locals may already be gone while a thread shuts down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
    let _ = BYTES.try_with(|c| c.set(c.get().saturating_add(bytes)));
}

// SAFETY: every method forwards to `System` with the caller's arguments unchanged; counting touches only a
// const-initialized thread-local `Cell`, which never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count(layout.size());
        // SAFETY: forwarded as received.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count(layout.size());
        // SAFETY: forwarded as received.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count(new_size);
        // SAFETY: forwarded as received.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded as received.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations the current thread makes while `f` runs.
fn allocations(mut f: impl FnMut()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

/// Bytes the current thread asks for while `f` runs (every allocation and reallocation, freed or not).
fn bytes_asked(f: impl FnOnce()) -> usize {
    let before = BYTES.with(Cell::get);
    f();
    BYTES.with(Cell::get) - before
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The paper's robot, a 9-joint arm whose two fingers are prismatic joints, and a 55-joint humanoid
/// (revolute joints only, general axes among them).
fn robots() -> Vec<Model> {
    [
        "robots/dual_arm_3link/robot.urdf",
        "tests/data/urdf/panda.urdf",
        "tests/data/urdf/romeo.urdf",
    ]
    .iter()
    .map(|p| Model::from_urdf_file(root().join(p)).unwrap())
    .collect()
}

/// A deterministic, varied joint state.
fn state(n: usize, k: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let wave = |phase: f64| -> Vec<f64> {
        (0..n)
            .map(|j| (0.7 * j as f64 + phase + k as f64).sin())
            .collect()
    };
    (wave(0.1), wave(1.3), wave(2.9))
}

/// Actuators with every term on: rotor inertia, smoothed Coulomb and viscous friction.
fn actuator() -> Actuator {
    Actuator {
        rotor_inertia: 0.5,
        coulomb: 0.3,
        viscous: 0.1,
        coulomb_smoothing: 0.01,
    }
}

#[test]
fn inverse_and_forward_dynamics_allocate_nothing() {
    for model in robots() {
        let robot = Robot::new(model).with_actuators(actuator()).unwrap();
        let n = robot.dof();
        let mut ws = DynamicsWorkspace::new(&robot);
        let mut out = vec![0.0; n];
        let states: Vec<_> = (0..4).map(|k| state(n, k)).collect();
        let (q, qd, qdd) = &states[0];
        inverse_dynamics(&robot, &mut ws, q, qd, qdd, &mut out).unwrap();
        forward_dynamics(&robot, &mut ws, q, qd, qdd, &mut out).unwrap();
        let count = allocations(|| {
            for (q, qd, x) in &states {
                inverse_dynamics(&robot, &mut ws, q, qd, x, &mut out).unwrap();
                forward_dynamics(&robot, &mut ws, q, qd, x, &mut out).unwrap();
            }
        });
        assert_eq!(count, 0, "{}: dynamics allocated", robot.model().name());
    }
}

#[test]
fn frame_kinematics_allocate_nothing() {
    use vdc::graph::nalgebra::{Matrix3xX, Matrix6xX};
    use vdc::graph::{JacobianFrame, KinematicsWorkspace, SplitMix64, random_configuration_into};
    for model in robots() {
        let n = model.dof();
        let mut ws = KinematicsWorkspace::new(&model);
        let mut jacobian = Matrix6xX::zeros(n);
        let mut com_jacobian = Matrix3xX::zeros(n);
        let mut rng = SplitMix64::new(5);
        let mut q = vec![0.0; n];
        let tip = model.frames().last().unwrap().name.clone();
        let count = allocations(|| {
            for _ in 0..4 {
                random_configuration_into(&model, &mut rng, &mut q).unwrap();
                ws.frame_placement(&model, &q, &tip).unwrap();
                for frame in [0, model.frames().len() - 1] {
                    for expressed in [JacobianFrame::WorldAligned, JacobianFrame::Local] {
                        ws.frame_jacobian(&model, frame, expressed, &mut jacobian)
                            .unwrap();
                    }
                }
                ws.center_of_mass_jacobian(&model, &mut com_jacobian)
                    .unwrap();
            }
        });
        assert_eq!(count, 0, "{}: kinematics allocated", model.name());
    }
}

/// One trajectory per joint, cycling through the three allocation-free kinds.
fn trajectories(n: usize) -> Vec<Box<dyn JointTrajectory>> {
    (0..n)
        .map(|j| -> Box<dyn JointTrajectory> {
            match j % 3 {
                0 => Box::new(
                    ExpressionTrajectory::parse(&format!(
                        "3 * pi / 8 - pi / 8 * sin(pi * t / 5 - pi / 2) + 0.0{j} * t^2"
                    ))
                    .unwrap(),
                ),
                1 => Box::new(
                    SampledTrajectory::new(&[0.0, 0.5, 1.0, 2.0], &[0.0, 0.4, -0.2, 0.1]).unwrap(),
                ),
                _ => Box::new(ConstantTrajectory(0.2)),
            }
        })
        .collect()
}

#[test]
fn long_and_deep_formulas_evaluate_without_allocating() {
    let product = (1..=250)
        .map(|k| format!("cos({}*t)", 0.001 * f64::from(k)))
        .collect::<Vec<_>>()
        .join("*");
    // 100 levels of `(t + …)`, 200 waiting operations: past the small evaluation stack, on the large one.
    let deep = format!("{}t{}", "(t + ".repeat(100), ")".repeat(100));
    for text in [format!("0.1*{product}"), deep] {
        let formula = ExpressionTrajectory::parse(&text).unwrap();
        let mut sum = 0.0;
        let count = allocations(|| {
            for k in 0..100 {
                sum += formula.evaluate(0.01 * f64::from(k)).acceleration;
            }
        });
        assert!(sum.is_finite());
        assert_eq!(count, 0, "{} allocations evaluating a formula", count);
    }
}

#[test]
fn control_steps_allocate_nothing() {
    for model in robots() {
        let robot = Robot::new(model).with_actuators(actuator()).unwrap();
        let n = robot.dof();
        for parameterization in [Parameterization::Zhu13, Parameterization::Physical10] {
            for adaptive in [true, false] {
                for viscous in [false, true] {
                    let settings = ControllerSettings {
                        parameterization,
                        adaptive,
                        viscous,
                        coulomb_smoothing: 0.01,
                        ..ControllerSettings::uniform(n, JointGains::default())
                    };
                    let mut controller =
                        VdcController::new(robot.clone(), settings, trajectories(n)).unwrap();
                    let mut tau = vec![0.0; n];
                    let states: Vec<_> = (0..5).map(|k| state(n, k)).collect();
                    controller
                        .step(0.0, &states[0].0, &states[0].1, &mut tau)
                        .unwrap();
                    let count = allocations(|| {
                        for (k, (q, qd, _)) in states.iter().enumerate().skip(1) {
                            controller.step(k as f64 * 1e-3, q, qd, &mut tau).unwrap();
                        }
                    });
                    assert_eq!(
                        count,
                        0,
                        "{}: control step ({parameterization:?}, adaptive {adaptive}, viscous {viscous}) allocated",
                        robot.model().name()
                    );
                }
            }
        }
    }
}

#[test]
fn a_simulator_period_allocates_nothing() {
    // The paper's scenario as `vdc simulate` runs it (formula trajectories, friction, certificate).
    for certify in [true, false] {
        let mut scenario =
            Scenario::load(&root().join("robots/dual_arm_3link/scenario.toml")).unwrap();
        let mut controller = VdcController::new(
            scenario.plant.clone(),
            scenario.controller.clone(),
            std::mem::take(&mut scenario.trajectories),
        )
        .unwrap();
        let mut plant = Plant::new(
            scenario.plant.clone(),
            &scenario.initial_q,
            &scenario.initial_qd,
        )
        .unwrap();
        let settings = SimulationSettings {
            certify,
            ..scenario.simulation
        };
        let mut simulator = Simulator::new(&mut plant, &mut controller, &settings).unwrap();
        let mut observed = 0usize;
        let mut observer = |_: &vdc::dynamics::StepRecord<'_>| observed += 1;
        for _ in 0..3 {
            assert!(simulator.step_period(&mut observer).unwrap());
        }
        let count = allocations(|| {
            for _ in 0..20 {
                assert!(simulator.step_period(&mut observer).unwrap());
            }
        });
        assert_eq!(count, 0, "a simulator period (certify {certify}) allocated");
        assert_eq!(simulator.steps_taken(), 23);
    }
}

#[test]
fn the_counter_counts() {
    let count = allocations(|| {
        std::hint::black_box(vec![1.0f64; 8]);
    });
    assert_eq!(count, 1);
}

/// External loads and a friction law of one's own act in every integration stage: still nothing.
#[test]
fn plant_with_loads_and_a_friction_law_allocates_nothing() {
    use vdc::dynamics::ExternalLoad;
    let model = Model::from_urdf_file(root().join("robots/dual_arm_3link/robot.urdf")).unwrap();
    let robot = Robot::new(model).with_actuators(actuator()).unwrap();
    let n = robot.dof();
    let mut plant = Plant::new(robot.clone(), &vec![0.1; n], &vec![0.0; n]).unwrap();
    // A 1 kg payload at the left arm's tool frame.
    let load =
        ExternalLoad::weight(robot.model(), "left_tool", 1.0, [0.0; 3], [0.0, 0.0, -9.81]).unwrap();
    plant.add_load(load).unwrap();
    let tau = vec![0.0; n];
    plant.advance(&tau, 1e-3, 2).unwrap();
    let count = allocations(|| plant.advance(&tau, 1e-3, 2).unwrap());
    assert_eq!(count, 0, "a plant with a payload allocated");
    plant.clear_loads();
    plant.set_friction_model(|_j: usize, qd: f64| 0.1 * qd);
    plant.advance(&tau, 1e-3, 2).unwrap();
    let count = allocations(|| plant.advance(&tau, 1e-3, 2).unwrap());
    assert_eq!(count, 0, "a plant with a friction law allocated");
}

/// Bytes asked for while setting up a closed-loop run of a generated chain of `n` links as `vdc simulate`
/// does: the scenario read (model, derived gains), the controller, the sampled-loop check, the plant and
/// the simulator.
fn set_up_bytes(n: usize) -> usize {
    let robot =
        std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("chain_{n}.urdf"));
    std::fs::write(&robot, common::chain_urdf(n)).unwrap();
    let text = common::scenario_toml(&robot, 0.01, "j1");
    let file = robot.with_extension("toml");
    bytes_asked(|| {
        let mut scenario = Scenario::parse(&text, &file).unwrap();
        let mut controller = VdcController::new(
            scenario.controller_robot(),
            scenario.controller.clone(),
            std::mem::take(&mut scenario.trajectories),
        )
        .unwrap();
        vdc::dynamics::gains::check_velocity_loop(
            &scenario.plant,
            &scenario.controller,
            &scenario.initial_q,
        )
        .unwrap();
        let mut plant = Plant::new(
            scenario.plant.clone(),
            &scenario.initial_q,
            &scenario.initial_qd,
        )
        .unwrap();
        let simulator = Simulator::new(&mut plant, &mut controller, &scenario.simulation).unwrap();
        assert_eq!(simulator.steps_taken(), 0);
    })
}

#[test]
fn setting_up_a_run_asks_for_memory_in_proportion_to_the_robot() {
    // Linear memory gives a ratio of 4 between 2 000 and 500 links; one dense n × n matrix of the robot
    // (the eigen-decomposition the loop check once made) alone would give 16. Measured: RATIO.
    let (small, large) = (set_up_bytes(500), set_up_bytes(2_000));
    let ratio = large as f64 / small as f64;
    eprintln!("set-up: {small} bytes for 500 links, {large} for 2 000 (ratio {ratio:.2})");
    assert!(ratio < 5.0, "ratio {ratio:.2}: {small} and {large} bytes");
}

#[test]
fn a_floating_base_simulator_period_allocates_nothing() {
    // The paper's robot as a space robot: floating-base plant, base measured by the controller, momentum
    // and base statistics every period, certificate on.
    let mut scenario = Scenario::load(&root().join("robots/dual_arm_3link/space.toml")).unwrap();
    assert!(scenario.base.is_floating());
    let mut controller = VdcController::new(
        scenario.plant.clone(),
        scenario.controller.clone(),
        std::mem::take(&mut scenario.trajectories),
    )
    .unwrap();
    let mut plant = Plant::new(
        scenario.plant.clone(),
        &scenario.initial_q,
        &scenario.initial_qd,
    )
    .unwrap()
    .with_floating_base(&scenario.base.initial)
    .unwrap();
    let mut simulator = Simulator::new(&mut plant, &mut controller, &scenario.simulation).unwrap();
    let mut observer = |_: &vdc::dynamics::StepRecord<'_>| {};
    for _ in 0..3 {
        assert!(simulator.step_period(&mut observer).unwrap());
    }
    let count = allocations(|| {
        for _ in 0..20 {
            assert!(simulator.step_period(&mut observer).unwrap());
        }
    });
    assert_eq!(count, 0, "a floating-base simulator period allocated");
}

#[test]
fn a_free_flying_simulator_period_allocates_nothing() {
    // The quad-arm torso flying its base along a desired pose: the base's required motion, its wrench
    // command, its adaptation, the wrench held on the plant and the pose statistics every period,
    // certificate on.
    let path = root().join("robots/quad_arm_torso/free_flying_motion.toml");
    let mut scenario = Scenario::load(&path).unwrap();
    let mut controller = VdcController::new(
        scenario.plant.clone(),
        scenario.controller.clone(),
        std::mem::take(&mut scenario.trajectories),
    )
    .unwrap();
    scenario.fly_base(&mut controller).unwrap();
    assert!(controller.base_control().is_some());
    let mut plant = Plant::new(
        scenario.plant.clone(),
        &scenario.initial_q,
        &scenario.initial_qd,
    )
    .unwrap()
    .with_floating_base(&scenario.base.initial)
    .unwrap();
    let mut simulator = Simulator::new(&mut plant, &mut controller, &scenario.simulation).unwrap();
    let mut observer = |_: &vdc::dynamics::StepRecord<'_>| {};
    for _ in 0..3 {
        assert!(simulator.step_period(&mut observer).unwrap());
    }
    let count = allocations(|| {
        for _ in 0..20 {
            assert!(simulator.step_period(&mut observer).unwrap());
        }
    });
    assert_eq!(count, 0, "a free-flying simulator period allocated");
}

#[test]
fn a_simulator_period_with_tasks_in_space_allocates_nothing() {
    // Two hands of the four-arm robot following poses (a 6-D circle and a held pose): Jacobians, their
    // derivatives, the damping's eigenvalues and the solves every period, certificate on.
    let mut scenario =
        Scenario::load(&root().join("robots/quad_arm_torso/task_circle.toml")).unwrap();
    let mut controller = VdcController::new(
        scenario.controller_robot(),
        scenario.controller.clone(),
        std::mem::take(&mut scenario.trajectories),
    )
    .unwrap();
    for task in std::mem::take(&mut scenario.tasks) {
        controller.add_task(task, &scenario.initial_q).unwrap();
    }
    assert_eq!(controller.tasks().len(), 2);
    let mut plant = Plant::new(
        scenario.plant.clone(),
        &scenario.initial_q,
        &scenario.initial_qd,
    )
    .unwrap();
    let mut simulator = Simulator::new(&mut plant, &mut controller, &scenario.simulation).unwrap();
    let mut observer = |_: &vdc::dynamics::StepRecord<'_>| {};
    for _ in 0..3 {
        assert!(simulator.step_period(&mut observer).unwrap());
    }
    let count = allocations(|| {
        for _ in 0..20 {
            assert!(simulator.step_period(&mut observer).unwrap());
        }
    });
    assert_eq!(count, 0, "a simulator period with tasks allocated");
}

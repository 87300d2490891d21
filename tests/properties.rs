//! Properties that hold for any robot, checked at random states of several robots: inverse dynamics is
//! affine in the accelerations, the mass matrix is symmetric positive definite, U-matrices conserve power
//! and compose along chains, and forward dynamics inverts inverse dynamics with rotor inertia and
//! friction.

use std::path::PathBuf;

use nalgebra::{DMatrix, Matrix6};
use vdc::dynamics::{
    Actuator, DynamicsWorkspace, Robot, forward_dynamics, inverse_dynamics, mass_matrix,
};
use vdc::graph::kinematics::{link_world_poses, update_placements, update_world_poses};
use vdc::graph::{Decomposition, Model, SpatialVector, Transform};

/// Relative tolerance of every comparison: |a − b| ≤ TOLERANCE · (1 + scale).
const TOLERANCE: f64 = 1e-9;
/// Random states per robot.
const SAMPLES: usize = 8;

const ROBOTS: [&str; 5] = [
    "robots/dual_arm_3link/robot.urdf",
    "robots/quad_arm_torso/robot.urdf",
    "robots/legged_manipulator/robot.urdf",
    "tests/data/urdf/panda.urdf",
    "tests/data/urdf/tiago.urdf",
];

/// The actuator of the round-trip test: rotor inertia, Coulomb and viscous friction, smooth Coulomb law.
const ACTUATOR: Actuator = Actuator {
    rotor_inertia: 0.5,
    coulomb: 0.3,
    viscous: 0.1,
    coulomb_smoothing: 0.02,
};

/// A small deterministic generator (SplitMix64), so that every run draws the same states.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }

    fn vector(&mut self, n: usize, half_range: f64) -> Vec<f64> {
        (0..n)
            .map(|_| self.uniform(-half_range, half_range))
            .collect()
    }

    fn spatial(&mut self) -> SpatialVector {
        SpatialVector::from_fn(|_, _| self.uniform(-2.0, 2.0))
    }
}

fn models() -> Vec<(String, Model)> {
    ROBOTS
        .iter()
        .map(|relative| {
            let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(relative);
            let model = Model::from_urdf_file(&path).unwrap_or_else(|e| panic!("{e}"));
            (relative.to_string(), model)
        })
        .collect()
}

fn assert_close(what: &str, a: f64, b: f64, scale: f64) {
    let err = (a - b).abs();
    assert!(
        err <= TOLERANCE * (1.0 + scale),
        "{what}: {a:.15e} vs {b:.15e} (error {err:.3e}, scale {scale:.3e})"
    );
}

fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn assert_matrices_close(what: &str, a: &Matrix6<f64>, b: &Matrix6<f64>) {
    let scale = a.amax().max(b.amax());
    for r in 0..6 {
        for c in 0..6 {
            assert_close(&format!("{what}[{r}, {c}]"), a[(r, c)], b[(r, c)], scale);
        }
    }
}

#[test]
fn inverse_dynamics_is_affine_in_the_accelerations() {
    for (name, model) in models() {
        let robot = Robot::new(model)
            .with_actuators(ACTUATOR)
            .expect("valid actuator");
        let n = robot.dof();
        let mut ws = DynamicsWorkspace::new(&robot);
        let mut rng = Rng::new(1);
        let id = |ws: &mut DynamicsWorkspace, q: &[f64], qd: &[f64], qdd: &[f64]| {
            let mut tau = vec![0.0; n];
            inverse_dynamics(&robot, ws, q, qd, qdd, &mut tau).unwrap();
            tau
        };
        for s in 0..SAMPLES {
            let q = rng.vector(n, 3.0);
            let qd = rng.vector(n, 2.0);
            let a = rng.vector(n, 5.0);
            let b = rng.vector(n, 5.0);
            let sum: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x + y).collect();
            let t_sum = id(&mut ws, &q, &qd, &sum);
            let t_b = id(&mut ws, &q, &qd, &b);
            let t_a = id(&mut ws, &q, &qd, &a);
            let t_0 = id(&mut ws, &q, &qd, &vec![0.0; n]);
            let scale = [&t_sum, &t_b, &t_a, &t_0]
                .iter()
                .fold(0.0f64, |m, t| m.max(max_abs(t)));
            for j in 0..n {
                assert_close(
                    &format!("{name} sample {s} joint {j}"),
                    t_sum[j] - t_b[j],
                    t_a[j] - t_0[j],
                    scale,
                );
            }
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for (name, model) in models() {
        let plain = Robot::new(model.clone());
        let with_rotors = Robot::new(model)
            .with_actuators(Actuator::with_armature(0.5))
            .unwrap();
        let n = plain.dof();
        let mut rng = Rng::new(2);
        for s in 0..SAMPLES {
            let q = rng.vector(n, 3.0);
            let m = mass_matrix(&plain, &q).unwrap();
            let scale = m.amax();
            for r in 0..n {
                for c in 0..r {
                    assert_close(
                        &format!("{name} sample {s} M[{r}, {c}] vs M[{c}, {r}]"),
                        m[(r, c)],
                        m[(c, r)],
                        scale,
                    );
                }
            }
            // Positive semi-definite for every robot (xᵀ M x is twice a kinetic energy) ...
            for _ in 0..4 {
                let x = DMatrix::from_vec(n, 1, rng.vector(n, 1.0));
                let energy = (x.transpose() * &m * &x)[(0, 0)];
                assert!(
                    energy >= -TOLERANCE * (1.0 + scale),
                    "{name} sample {s}: xᵀ M x = {energy:e} < 0"
                );
            }
            // ... definite when every joint moves some mass (tiago has massless leaves) ...
            let massive = (0..n).all(|k| m[(k, k)] > 1e-9 * (1.0 + scale));
            if massive {
                assert!(
                    m.clone().cholesky().is_some(),
                    "{name} sample {s}: M is not positive definite"
                );
            }
            // ... and always with rotor inertia on the diagonal.
            let mr = mass_matrix(&with_rotors, &q).unwrap();
            for k in 0..n {
                assert_close(
                    &format!("{name} sample {s} armature on M[{k}, {k}]"),
                    mr[(k, k)] - m[(k, k)],
                    0.5,
                    scale,
                );
            }
            assert!(
                mr.cholesky().is_some(),
                "{name} sample {s}: M + armature is not positive definite"
            );
        }
    }
}

#[test]
fn u_matrices_conserve_power() {
    for (name, model) in models() {
        let decomposition = Decomposition::new(&model);
        let mut rng = Rng::new(3);
        for s in 0..SAMPLES {
            let q = rng.vector(model.dof(), 3.0);
            for nt in decomposition.u_matrices(&model, &q) {
                let u = nt.transform.u_matrix();
                let v_a = rng.spatial();
                let f_b = rng.spatial();
                let what = format!("{name} sample {s} ^{{{}}}U_{{{}}}", nt.from, nt.to);
                // (Uᵀ V)·F = V·(U F), with the matrix ...
                let by_velocity = (u.transpose() * v_a).dot(&f_b);
                let by_force = v_a.dot(&(u * f_b));
                let scale = by_velocity.abs().max(by_force.abs());
                assert_close(&what, by_velocity, by_force, scale);
                // ... and with the applied forms the passes use, which must equal the matrix.
                let applied_velocity = nt.transform.velocity_to_child(&v_a).dot(&f_b);
                let applied_force = v_a.dot(&nt.transform.force_to_parent(&f_b));
                assert_close(
                    &format!("{what} applied"),
                    applied_velocity,
                    by_force,
                    scale,
                );
                assert_close(&format!("{what} applied"), applied_force, by_force, scale);
            }
        }
    }
}

#[test]
fn u_matrices_compose_along_chains() {
    for (name, model) in models() {
        let decomposition = Decomposition::new(&model);
        let nb = model.bodies().len();
        let mut placements = vec![Transform::identity(); nb];
        let mut world = vec![Transform::identity(); nb];
        let mut links = vec![Transform::identity(); model.frames().len()];
        let mut rng = Rng::new(4);
        for s in 0..SAMPLES {
            let q = rng.vector(model.dof(), 3.0);
            update_placements(&model, &q, &mut placements);
            update_world_poses(&model, &placements, &Transform::identity(), &mut world);
            link_world_poses(&model, &world, &mut links);
            for (j, joint) in model.joints().iter().enumerate() {
                let what = format!("{name} sample {s} joint {}", joint.name);
                let b = joint.child_body;
                let p = joint.parent_body;
                // ^{B_p}U_{B_j} = ^{B_p}U_{T_j} ^{T_j}U_{B_j}
                assert_matrices_close(
                    &format!("{what}: ^Bp U_T ^T U_B"),
                    &placements[b].u_matrix(),
                    &(joint.placement.u_matrix() * joint.motion(q[j]).u_matrix()),
                );
                // ^I U_{B_j} = ^I U_{B_p} ^{B_p}U_{B_j}
                assert_matrices_close(
                    &format!("{what}: ^I U_Bp ^Bp U_B"),
                    &world[b].u_matrix(),
                    &(world[p].u_matrix() * placements[b].u_matrix()),
                );
            }
            // ^I U_link = ^I U_body ^body U_link for every link, fixed-joint children included.
            for (f, frame) in model.frames().iter().enumerate() {
                assert_matrices_close(
                    &format!("{name} sample {s} link {}", frame.name),
                    &links[f].u_matrix(),
                    &(world[frame.body].u_matrix() * frame.placement.u_matrix()),
                );
            }
            // Along every arm, the product of the per-joint U-matrices from the arm's root body to its
            // tip body is ^{root}U_{tip} from the world poses.
            for arm in decomposition.arms() {
                let mut product = Matrix6::identity();
                for &j in &arm.joints {
                    product *= placements[model.joints()[j].child_body].u_matrix();
                }
                let direct = world[arm.root_body]
                    .inverse()
                    .compose(&world[arm.tip_body])
                    .u_matrix();
                assert_matrices_close(
                    &format!(
                        "{name} sample {s} arm ending at {}",
                        model.bodies()[arm.tip_body].name
                    ),
                    &product,
                    &direct,
                );
            }
        }
    }
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics_with_rotors_and_friction() {
    for (name, model) in models() {
        let robot = Robot::new(model).with_actuators(ACTUATOR).unwrap();
        let n = robot.dof();
        let mut ws = DynamicsWorkspace::new(&robot);
        let mut rng = Rng::new(5);
        let mut qdd = vec![0.0; n];
        let mut tau_back = vec![0.0; n];
        let mut qdd_back = vec![0.0; n];
        for s in 0..SAMPLES {
            let q = rng.vector(n, 3.0);
            // Some velocities inside the smoothing band of the Coulomb law, some far outside it.
            let qd: Vec<f64> = (0..n)
                .map(|k| {
                    if k % 3 == 0 {
                        rng.uniform(-0.05, 0.05)
                    } else {
                        rng.uniform(-2.0, 2.0)
                    }
                })
                .collect();
            let tau = rng.vector(n, 5.0);
            // ID(FD(τ)) = τ
            forward_dynamics(&robot, &mut ws, &q, &qd, &tau, &mut qdd).unwrap();
            inverse_dynamics(&robot, &mut ws, &q, &qd, &qdd, &mut tau_back).unwrap();
            let scale = max_abs(&tau).max(max_abs(&tau_back));
            for j in 0..n {
                assert_close(
                    &format!("{name} sample {s} ID(FD(tau))[{j}]"),
                    tau_back[j],
                    tau[j],
                    scale,
                );
            }
            // FD(ID(q̈)) = q̈
            let target = rng.vector(n, 5.0);
            inverse_dynamics(&robot, &mut ws, &q, &qd, &target, &mut tau_back).unwrap();
            forward_dynamics(&robot, &mut ws, &q, &qd, &tau_back, &mut qdd_back).unwrap();
            let scale = max_abs(&target).max(max_abs(&qdd_back));
            for j in 0..n {
                assert_close(
                    &format!("{name} sample {s} FD(ID(qdd))[{j}]"),
                    qdd_back[j],
                    target[j],
                    scale,
                );
            }
        }
    }
}

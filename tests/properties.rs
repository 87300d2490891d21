//! Properties that hold for any robot, checked at random states of several robots: inverse dynamics is
//! affine in the accelerations, the mass matrix is symmetric positive definite, U-matrices move velocities
//! and forces as the rigid-motion laws do, and forward dynamics inverts inverse dynamics with rotor
//! inertia and friction.

use std::path::PathBuf;

use nalgebra::DMatrix;
use vdc::dynamics::{
    Actuator, DynamicsWorkspace, Robot, forward_dynamics, inverse_dynamics, mass_matrix,
};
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
            // ... definite on the joints that move some mass. A joint that moves none (tiago's massless
            // leaves) has a zero row and column — checked, not skipped — and the rest stays definite.
            let massive: Vec<usize> = (0..n)
                .filter(|&k| m[(k, k)] > 1e-9 * (1.0 + scale))
                .collect();
            for k in (0..n).filter(|k| !massive.contains(k)) {
                for c in 0..n {
                    assert_close(
                        &format!("{name} sample {s} massless joint {k}: M[{k}, {c}]"),
                        m[(k, c)],
                        0.0,
                        scale,
                    );
                }
            }
            let reduced = DMatrix::from_fn(massive.len(), massive.len(), |r, c| {
                m[(massive[r], massive[c])]
            });
            assert!(
                reduced.cholesky().is_some(),
                "{name} sample {s}: M is not positive definite on its {} massive joints",
                massive.len()
            );
            if !name.contains("tiago") {
                assert_eq!(massive.len(), n, "{name}: every joint moves mass");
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

/// The rigid-motion laws written out with 3-vectors: a frame {B} placed at `(R, r)` in {A} sees the
/// velocity `^A V = [v; ω]` as `^B V = [Rᵀ(v + ω × r); Rᵀ ω]`, and a force `^B F = [f; m]` acts on {A}
/// as `^A F = [R f; R m + r × R f]`.
fn rigid_motion(
    transform: &Transform,
    v_a: &SpatialVector,
    f_b: &SpatialVector,
) -> (SpatialVector, SpatialVector) {
    let (rot, r) = (transform.rotation, transform.translation);
    let (v, omega) = (v_a.fixed_rows::<3>(0), v_a.fixed_rows::<3>(3));
    let (f, m) = (f_b.fixed_rows::<3>(0), f_b.fixed_rows::<3>(3));
    let v_b = rot.transpose() * (v + omega.cross(&r));
    let omega_b = rot.transpose() * omega;
    let f_a = rot * f;
    let m_a = rot * m + r.cross(&f_a);
    (
        SpatialVector::new(v_b.x, v_b.y, v_b.z, omega_b.x, omega_b.y, omega_b.z),
        SpatialVector::new(f_a.x, f_a.y, f_a.z, m_a.x, m_a.y, m_a.z),
    )
}

/// Every U-matrix of the decomposition — as a matrix and in the applied forms the passes use — moves
/// velocities and forces as the rigid-motion laws do (from which power conservation follows). Link poses
/// themselves are checked against Pinocchio in `conformance.rs`.
#[test]
fn u_matrices_move_velocities_and_forces_as_a_rigid_body_does() {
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
                let (v_b, f_a) = rigid_motion(&nt.transform, &v_a, &f_b);
                let by_matrix = [u.transpose() * v_a, u * f_b];
                let applied = [
                    nt.transform.velocity_to_child(&v_a),
                    nt.transform.force_to_parent(&f_b),
                ];
                for (k, expected) in [v_b, f_a].iter().enumerate() {
                    let scale = expected.amax();
                    for i in 0..6 {
                        assert_close(
                            &format!("{what} matrix {k}[{i}]"),
                            by_matrix[k][i],
                            expected[i],
                            scale,
                        );
                        assert_close(
                            &format!("{what} applied {k}[{i}]"),
                            applied[k][i],
                            expected[i],
                            scale,
                        );
                    }
                }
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

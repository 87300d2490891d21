"""Type stubs of the vdc extension module (every call documented as in the Rust docstrings)."""

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from typing import Any, Optional, TypedDict, Union

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
#: One value per movable joint: an array or sequence in :attr:`Model.joint_names` order, or a mapping
#: from every joint name to its value.
JointValues = Union[npt.ArrayLike, Mapping[str, float]]
#: A (4, 4) homogeneous matrix ``[[R, p], [0, 0, 0, 1]]``.
Pose = npt.ArrayLike
#: A desired trajectory: an expression in ``t``, a constant, or ``f(t) -> (position, velocity, acceleration)``.
Trajectory = Union[str, float, Callable[[float], tuple[float, float, float]]]
StrPath = Union[str, PathLike[str]]

EARTH_GRAVITY: list[float]

class VdcError(Exception):
    """Base class of every error raised by vdc."""

class UrdfError(VdcError):
    """The robot description (URDF file or string) cannot be read or is invalid."""

class UnknownNameError(VdcError):
    """A joint, link or frame name does not address the robot."""

class DynamicsError(VdcError):
    """The dynamics, the controller or the simulation refused a parameter, a state or an input array."""

class TrajectoryError(VdcError):
    """A desired trajectory (an expression or a callable) is unusable."""

class ScenarioError(VdcError):
    """A scenario file is unreadable or holds an unusable value."""

class OutputError(VdcError):
    """An output file or folder of a simulation could not be written."""

class JointLimits(TypedDict):
    lower: float
    upper: float
    effort: float
    velocity: float

class JointInfo(TypedDict):
    name: str
    type: str
    parent: str
    child: str
    axis: FloatArray
    limits: Optional[JointLimits]

class ArmInfo(TypedDict):
    name: str
    joints: list[str]
    hand: list[str]
    root: str
    tip: str
    tip_frame: str

class CutInfo(TypedDict):
    name: str
    joint: str
    side: str
    body: str
    driving: tuple[str, str]
    driven: tuple[str, str]
    placement: FloatArray

class Model:
    """A robot model: bodies (links merged across fixed joints), movable joints and link frames, in one
    depth-first order that every array of this package follows. It never changes once built."""

    @staticmethod
    def from_urdf(path: StrPath) -> Model:
        """Reads and validates a URDF file. Raises :class:`UrdfError` naming the file and the element at fault."""
    @staticmethod
    def from_urdf_string(text: str, source: str = "<string>") -> Model:
        """Reads and validates URDF text; ``source`` names it in messages."""
    @property
    def name(self) -> str:
        """The robot's name (the URDF ``<robot name>``)."""
    @property
    def source(self) -> str:
        """Where the description came from: the file path or the ``source`` label."""
    @property
    def dof(self) -> int:
        """Number of movable joints (the length of every joint array)."""
    @property
    def joint_names(self) -> list[str]:
        """Names of the movable joints, in model order: the order of every joint array in and out."""
    @property
    def joints(self) -> list[JointInfo]:
        """The movable joints in model order: name, type, parent and child body frames, axis, limits."""
    @property
    def frames(self) -> list[str]:
        """Names of every link frame (fixed-joint children included), in model order."""
    @property
    def bodies(self) -> list[str]:
        """Names of the bodies (the link frame of each rigid body after merging fixed joints), root first."""
    @property
    def arms(self) -> list[ArmInfo]:
        """The arms: serial chains of movable joints from the base or a branching body to a tip."""
    @property
    def warnings(self) -> list[str]:
        """Findings that did not stop loading (e.g. a link without inertia), one line each."""
    @property
    def total_mass(self) -> float:
        """The mass of the whole robot, every body (the root included), kg."""
    def random_configuration(self, seed: int) -> FloatArray:
        """A configuration drawn uniformly within the joint limits, the same for the same ``seed``."""
    def joint_index(self, name: str) -> int:
        """Index of a movable joint in model order. Raises :class:`UnknownNameError`."""
    def joint_vector(self, values: Mapping[str, float]) -> FloatArray:
        """A joint array in model order from a mapping joint name -> value (joints left out are 0)."""

class Decomposition:
    """The virtual decomposition of a model: object and joint subsystems, cutting points, arms, and the
    U-matrices ``^A U_B`` (``^A F = ^A U_B ^B F``, ``^B V = ^A U_B^T ^A V``)."""

    def __init__(self, model: Model) -> None:
        """Decomposes ``model``."""
    @property
    def subsystems(self) -> list[tuple[str, str]]:
        """Every subsystem as a ``(kind, name)`` pair, ``kind`` being ``"object"`` or ``"joint"``."""
    @property
    def cuts(self) -> list[CutInfo]:
        """Every cutting point: name (``T_<joint>``/``B_<joint>``), joint, side, body, driving and driven
        subsystems, and its placement (4x4) in the body frame."""
    @property
    def arms(self) -> list[ArmInfo]:
        """The arms: name, joints (root to tip), hand joints below the tip, root and tip bodies,
        end-effector frame."""
    def u_matrices(self, q: Optional[JointValues] = None) -> dict[tuple[str, str], FloatArray]:
        """Every U-matrix at ``q`` (zeros when omitted): ``(from, to) -> (6, 6)`` array of ``^from U_to``."""
    def to_text(self) -> str:
        """The decomposition as text (what ``vdc inspect`` prints)."""
    def to_dot(self) -> str:
        """The decomposition graph in Graphviz DOT."""

class Actuator:
    """A joint actuator: rotor inertia and friction ``coulomb*tanh(qd/coulomb_smoothing) + viscous*qd``
    (exact sign when ``coulomb_smoothing`` is 0). SI units."""

    def __init__(
        self,
        rotor_inertia: float = 0.0,
        coulomb: float = 0.0,
        viscous: float = 0.0,
        coulomb_smoothing: float = 0.0,
    ) -> None:
        """An actuator; every parameter defaults to 0 (ideal). Checked when a :class:`Robot` takes it."""
    @property
    def rotor_inertia(self) -> float:
        """Rotor inertia reflected to the joint."""
    @property
    def coulomb(self) -> float:
        """Coulomb friction level."""
    @property
    def viscous(self) -> float:
        """Viscous friction coefficient."""
    @property
    def coulomb_smoothing(self) -> float:
        """Velocity scale of the smoothed Coulomb law (0: exact sign)."""
    def friction(self, qd: float) -> float:
        """The friction effort at joint velocity ``qd``."""

class Robot:
    """A robot ready for dynamics: its model, gravity and joint actuators, with preallocated workspaces."""

    def __init__(
        self,
        model: Model,
        gravity: Optional[npt.ArrayLike] = None,
        actuators: Union[Actuator, Mapping[str, Actuator], None] = None,
    ) -> None:
        """A robot from ``model`` under ``gravity`` (m/s^2, world frame; default ``[0, 0, -9.81]``), with
        one :class:`Actuator` for every joint or a mapping joint name -> :class:`Actuator` (ideal by default)."""
    @property
    def model(self) -> Model:
        """The robot's model."""
    @property
    def dof(self) -> int:
        """Number of movable joints."""
    @property
    def joint_names(self) -> list[str]:
        """Names of the movable joints, in the order of every joint array."""
    @property
    def gravity(self) -> FloatArray:
        """Gravity in the world frame, m/s^2."""
    @property
    def actuators(self) -> list[Actuator]:
        """The actuators, one per joint in model order."""
    def inverse_dynamics(self, q: JointValues, qd: JointValues, qdd: JointValues) -> FloatArray:
        """Joint efforts that produce accelerations ``qdd`` at state ``(q, qd)``: rigid-body dynamics under
        gravity plus the actuators' rotor inertia and friction."""
    def forward_dynamics(self, q: JointValues, qd: JointValues, tau: JointValues) -> FloatArray:
        """Joint accelerations under efforts ``tau`` at state ``(q, qd)``. Raises :class:`DynamicsError`
        for a joint that moves no inertia."""
    def mass_matrix(self, q: JointValues) -> FloatArray:
        """The joint-space mass matrix ``M(q)`` (n x n, rigid bodies only: no rotor inertia)."""
    def floating_inverse_dynamics(
        self,
        base_pose: Pose,
        base_velocity: npt.ArrayLike,
        base_acceleration: npt.ArrayLike,
        q: JointValues,
        qd: JointValues,
        qdd: JointValues,
    ) -> tuple[FloatArray, FloatArray]:
        """Floating-base inverse dynamics: returns ``(base_wrench, tau)``, the wrench ``[f; m]`` on the base
        (base frame, moment about its origin) and the joint efforts. Base velocity ``[v; w]`` and its
        acceleration are in the base frame; the pose is 4x4 in the world."""
    def floating_forward_dynamics(
        self,
        base_pose: Pose,
        base_velocity: npt.ArrayLike,
        q: JointValues,
        qd: JointValues,
        base_wrench: npt.ArrayLike,
        tau: JointValues,
    ) -> tuple[FloatArray, FloatArray]:
        """Floating-base forward dynamics: returns ``(base_acceleration, qdd)`` under the wrench on the base
        (base frame; zeros for a free-floating robot) and the joint efforts."""
    def frame_placement(self, frame: str, q: JointValues, base_pose: Optional[Pose] = None) -> FloatArray:
        """The world placement (4x4) of link frame ``frame`` at ``q``; ``base_pose`` places the root body."""
    def frame_placements(self, q: JointValues, base_pose: Optional[Pose] = None) -> dict[str, FloatArray]:
        """The world placement (4x4) of every link frame at ``q``, by frame name."""

    def frame_jacobian(self, frame: str, q: JointValues, expressed: str = "world") -> FloatArray:
        """The Jacobian (6 x n, rows ``[v; w]``) of link frame ``frame`` at ``q``, in world coordinates
        (``"world"``, Pinocchio's LOCAL_WORLD_ALIGNED) or the frame's own (``"local"``)."""
    def center_of_mass(self, q: JointValues) -> FloatArray:
        """The mass centre (3,) of the bodies that move, in world coordinates, at ``q``."""
    def center_of_mass_jacobian(self, q: JointValues) -> tuple[FloatArray, FloatArray]:
        """The mass centre (3,) and its Jacobian (3 x n) at ``q``."""

class Plant:
    """The simulated robot: true dynamics integrated by RK4 with the efforts held over each step."""

    def __init__(
        self,
        robot: Robot,
        q0: JointValues,
        qd0: Optional[JointValues] = None,
        *,
        base_pose: Optional[Pose] = None,
        base_velocity: Optional[npt.ArrayLike] = None,
    ) -> None:
        """The plant of ``robot`` (the truth) at ``(q0, qd0)`` (``qd0`` zeros by default), time 0. With
        ``base_pose`` (4x4, world) or ``base_velocity`` (``[v; w]``, base frame) the root link floats
        free, driven only by :meth:`set_base_wrench`."""
    @property
    def base(self) -> Optional[tuple[FloatArray, FloatArray]]:
        """A floating base's ``(pose 4x4, velocity [v; w])`` now; ``None`` for a fixed base."""
    @property
    def base_acceleration(self) -> Optional[FloatArray]:
        """A floating base's acceleration ``d/dt [v; w]`` (base frame), as an IMU reads it; ``None`` if fixed."""
    def set_base_wrench(self, wrench: npt.ArrayLike) -> None:
        """Holds the wrench ``[f; n]`` (base frame, about its origin) on a floating base from the next advance."""
    def momentum(self) -> Optional[dict[str, Any]]:
        """A floating robot's momentum (world frame): ``linear``, ``angular`` (about the mass centre), their
        scales ``linear_scale``, ``angular_scale``, and the external impulse since the base was freed,
        ``linear_impulse``, ``angular_impulse``; ``None`` for a fixed base."""
    @property
    def q(self) -> FloatArray:
        """Joint positions now."""
    @property
    def qd(self) -> FloatArray:
        """Joint velocities now."""
    @property
    def time(self) -> float:
        """Simulated time, s."""
    def advance(self, tau: JointValues, dt: float, substeps: int = 1) -> None:
        """Advances by ``dt`` seconds with ``tau`` held, in ``substeps`` RK4 steps. Raises
        :class:`DynamicsError` when the state diverges, naming the joint."""
    def set_state(self, q: JointValues, qd: JointValues) -> None:
        """Puts the plant in the state ``(q, qd)``, keeping its time."""


class Controller:
    """The adaptive VDC controller of a robot, stepped by the caller: ``tau = controller.step(t, q, qd)``."""

    def __init__(
        self,
        robot: Robot,
        trajectories: Mapping[str, Trajectory],
        gains: Optional[Mapping[str, Any]] = None,
        *,
        adaptive: bool = True,
        parameterization: str = "zhu13",
        bounds: Optional[Mapping[str, float]] = None,
        coulomb_smoothing: float = 0.0,
        viscous: bool = False,
    ) -> None:
        """A controller for ``robot`` (its model of the plant) tracking ``trajectories``: every joint name
        mapped to an expression in ``t`` (str), a number (held) or ``f(t) -> (position, velocity,
        acceleration)``. ``gains`` maps ``lambda``, ``k_joint``, ``k_body`` (number or 6 entries) or
        ``k_body_bandwidth``, ``rho``, ``rho_body``, ``rho_joint`` for every joint, and ``joints`` to a
        mapping joint name -> the same keys for one joint. ``bounds`` maps ``initial_fraction``,
        ``lower_fraction``, ``upper_fraction``. ``parameterization`` is ``"zhu13"`` or ``"physical10"``."""
    def step(self, t: float, q: JointValues, qd: JointValues) -> FloatArray:
        """One control step from the measured time ``t`` (increasing) and state ``(q, qd)``: the efforts."""
    def desired(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The desired ``(position, velocity, acceleration)`` of every joint at time ``t``."""
    @property
    def joint_names(self) -> list[str]:
        """Names of the joints, in the order of every array."""
    @property
    def parameters(self) -> FloatArray:
        """The current estimates: per body its parameters, then per joint its actuator's."""
    @property
    def nominal_parameters(self) -> FloatArray:
        """The nominal parameters, in the order of :attr:`parameters`."""
    @property
    def gains(self) -> dict[str, dict[str, Any]]:
        """The gains of every joint: lambda, k_joint, k_body (6), rho_body, rho_joint."""
    def set_base_motion(self, pose: Pose, velocity: npt.ArrayLike, acceleration: Optional[npt.ArrayLike] = None) -> None:
        """Tells the controller a floating base's measured pose (4x4), velocity and acceleration (base frame)."""
    def set_free_flying(
        self,
        desired_position: Optional[Sequence[Trajectory]] = None,
        desired_rpy: Optional[Sequence[Trajectory]] = None,
        *,
        initial_pose: Optional[Pose] = None,
        gains: Optional[Mapping[str, Any]] = None,
        control_rate: float = 1000.0,
    ) -> None:
        """Makes the floating base free-flying along a desired pose (three trajectories each for the world
        position and roll, pitch, yaw; omitted: hold ``initial_pose``), its parameters adapted; ``gains``
        maps ``lambda``, ``k_body``, ``rho`` (unset: the library's rule)."""
    @property
    def base_wrench(self) -> Optional[FloatArray]:
        """A free-flying base's wrench command ``[f; n]`` of the last step (base frame); ``None`` otherwise."""
    @property
    def base_control(self) -> Optional[dict[str, Any]]:
        """A free-flying base's ``position_error``, ``orientation_error`` and ``angle_error`` of the last step."""
    @property
    def base_parameters(self) -> Optional[FloatArray]:
        """A free-flying base's current estimates; ``None`` otherwise."""
    @property
    def base_nominal_parameters(self) -> Optional[FloatArray]:
        """A free-flying base's nominal parameters (the root link's); ``None`` otherwise."""

class SimulationResult(TypedDict):
    summary: dict[str, Any]
    joint_names: list[str]
    time: FloatArray
    q: FloatArray
    qd: FloatArray
    q_desired: FloatArray
    qd_desired: FloatArray
    tau: FloatArray
    nu_total: Optional[FloatArray]
    warnings: list[str]
    figures: list[str]
    out: Optional[str]

def simulate(
    scenario: StrPath,
    out: Optional[StrPath] = None,
    *,
    adaptive: Optional[bool] = None,
    certificate: bool = True,
    figures: bool = True,
) -> SimulationResult:
    """Runs a scenario file's closed loop (as ``vdc simulate``): the summary (``summary.json`` as a dict)
    and the trajectory as arrays, one row per control step. With ``out`` also writes
    ``trajectory.csv``, ``summary.json`` and the figures (unless ``figures`` is false)."""

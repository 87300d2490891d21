"""Virtual Decomposition Control (VDC) for multi-arm, multi-joint robots described by URDF.

The package binds the ``vdc`` Rust library: :class:`Model` (a validated URDF robot),
:class:`Decomposition` (subsystems, cuts, arms, U-matrices), :class:`Robot` (inverse and forward
dynamics, mass matrix, floating base, frame placements), :class:`Plant` (the simulated robot),
:class:`Controller` (adaptive VDC stepped from a loop of your own) and :func:`simulate` (a scenario
file's closed-loop run). Joint arrays are float64 NumPy arrays in :attr:`Model.joint_names` order;
inputs may also be sequences or mappings joint name -> value. Every error is a :class:`VdcError`
subclass carrying the library's one-line message.
"""

from ._vdc import (
    EARTH_GRAVITY,
    Actuator,
    Controller,
    Decomposition,
    DynamicsError,
    Model,
    OutputError,
    Plant,
    Robot,
    ScenarioError,
    TrajectoryError,
    UnknownNameError,
    UrdfError,
    VdcError,
    simulate,
)

__all__ = [
    "EARTH_GRAVITY",
    "Actuator",
    "Controller",
    "Decomposition",
    "DynamicsError",
    "Model",
    "OutputError",
    "Plant",
    "Robot",
    "ScenarioError",
    "TrajectoryError",
    "UnknownNameError",
    "UrdfError",
    "VdcError",
    "simulate",
]

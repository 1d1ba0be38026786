"""varistiff: modelling, simulation and control of variable stiffness actuators.

Implements Albu-Schaeffer et al., "Dynamic Modelling and Control of Variable Stiffness
Actuators" (DLR): joint models, simulation, gain-scheduled vibration damping and presets.
"""

from varistiff._core import __version__
from varistiff.dispatch import simulate  # noqa: I001 (after the modules it dispatches to)
from varistiff.elements import ElasticElement
from varistiff.errors import (
    ConvergenceError,
    InfeasibleError,
    MissingDependencyError,
    ParameterError,
    ResourceError,
    SimulationError,
    SimulationInterrupted,
    UrdfError,
    VaristiffError,
)
from varistiff.joints import Joint, builtin_joints, joint
from varistiff.long_run import RunControl
from varistiff.observer import Observer
from varistiff.results import SimulationResult
from varistiff.rigid_body import RigidBody, builtin_robots, load_rigid_body, robot_urdf
from varistiff.robot import Robot, one_link_robot, robot
from varistiff.robot_results import RobotResult
from varistiff.scenario import (
    ConstantTorque,
    Dissipation,
    Gravity,
    Hold,
    IdealAdjuster,
    InitialState,
    KinematicAdjuster,
    PdServoAdjuster,
    PlantOptions,
    Pulse,
    Ramp,
    RectVelocity,
    Scenario,
    SensorNoise,
    SineTorque,
    Step,
    Wall,
)
from varistiff.simulation import ControllerSpec, SimSettings, simulate_batch
from varistiff.stepping import Controller, Plant, VectorPlant
from varistiff.testbed import TestBed

# Identification and cam synthesis import SciPy: loaded on first use (PEP 562).
_LAZY = {
    "identify": "varistiff.identification",
    "IdentifyResult": "varistiff.identification",
    "design_cam": "varistiff.identification",
    "CamDesign": "varistiff.identification",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'varistiff' has no attribute {name!r}")

__all__ = [
    "__version__",
    "ConvergenceError",
    "ElasticElement",
    "InfeasibleError",
    "MissingDependencyError",
    "Joint",
    "ParameterError",
    "ResourceError",
    "RunControl",
    "Observer",
    "SimulationInterrupted",
    "SimulationError",
    "UrdfError",
    "VaristiffError",
    "RigidBody",
    "builtin_robots",
    "load_rigid_body",
    "robot_urdf",
    "builtin_joints",
    "joint",
    "robot",
    "one_link_robot",
    "ConstantTorque",
    "ControllerSpec",
    "Dissipation",
    "Gravity",
    "Hold",
    "IdealAdjuster",
    "InitialState",
    "KinematicAdjuster",
    "PdServoAdjuster",
    "PlantOptions",
    "Pulse",
    "Ramp",
    "RectVelocity",
    "Robot",
    "RobotResult",
    "Scenario",
    "SensorNoise",
    "SimSettings",
    "SimulationResult",
    "SineTorque",
    "Step",
    "TestBed",
    "Wall",
    "simulate",
    "simulate_batch",
    "Plant",
    "Controller",
    "VectorPlant",
    "identify",
    "IdentifyResult",
    "design_cam",
    "CamDesign",
]

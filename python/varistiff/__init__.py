"""varistiff: modelling, simulation and control of variable stiffness actuators.

Implements Albu-Schaeffer et al., "Dynamic Modelling and Control of Variable Stiffness
Actuators" (DLR): joint models, simulation, gain-scheduled vibration damping and presets.
"""

from varistiff._core import __version__
from varistiff.elements import ElasticElement
from varistiff.errors import (
    ConvergenceError,
    InfeasibleError,
    ParameterError,
    ResourceError,
    SimulationError,
    SimulationInterrupted,
    VaristiffError,
)
from varistiff.joints import Joint, builtin_joints, joint
from varistiff.long_run import RunControl
from varistiff.results import SimulationResult
from varistiff.scenario import (
    ConstantTorque,
    Dissipation,
    Gravity,
    Hold,
    InitialState,
    Pulse,
    Ramp,
    RectVelocity,
    SensorNoise,
    Step,
    Wall,
)
from varistiff.simulation import ControllerSpec, simulate, simulate_batch

__all__ = [
    "__version__",
    "ConvergenceError",
    "ElasticElement",
    "InfeasibleError",
    "Joint",
    "ParameterError",
    "ResourceError",
    "RunControl",
    "SimulationInterrupted",
    "SimulationError",
    "VaristiffError",
    "builtin_joints",
    "joint",
    "ConstantTorque",
    "ControllerSpec",
    "Dissipation",
    "Gravity",
    "Hold",
    "InitialState",
    "Pulse",
    "Ramp",
    "RectVelocity",
    "SensorNoise",
    "SimulationResult",
    "Step",
    "Wall",
    "simulate",
    "simulate_batch",
]

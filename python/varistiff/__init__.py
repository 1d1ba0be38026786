"""varistiff: modelling, simulation and control of variable stiffness actuators.

Implements Albu-Schaeffer et al., "Dynamic Modelling and Control of Variable Stiffness
Actuators" (DLR): joint models, simulation, gain-scheduled vibration damping and presets.
"""

import importlib
import importlib.util
import sys

from varistiff._core import __version__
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
from varistiff.model.elements import ElasticElement
from varistiff.model.joints import Joint, builtin_joints, joint
from varistiff.model.observer import Observer
from varistiff.model.rigid_body import RigidBody, builtin_robots, load_rigid_body, robot_urdf
from varistiff.model.scenario import (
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
from varistiff.results.joint import SimulationResult
from varistiff.results.robot import RobotResult
from varistiff.sim.dispatch import simulate
from varistiff.sim.joint import ControllerSpec, SimSettings, simulate_batch
from varistiff.sim.long_run import RunControl
from varistiff.sim.robot import Robot, one_link_robot, robot
from varistiff.sim.testbed import TestBed
from varistiff.stepping import Controller, Plant, VectorPlant

# Module paths before the layout by layer (issue 25), old -> new, both under ``varistiff``.
# ``from varistiff.scenario import Step``, ``import varistiff.simulation`` and ``vs.control``
# keep working, without a warning: each old name is the new module itself (one object in
# ``sys.modules``), found lazily by the finder below. ``results`` and ``bench`` are packages
# now; their ``__getattr__`` answers for the former modules.
_MOVED = {
    "elements": "model.elements",
    "joints": "model.joints",
    "presets": "model.presets",
    "rigid_body": "model.rigid_body",
    "control": "model.control",
    "observer": "model.observer",
    "scenario": "model.scenario",
    "joint_curve": "model.joint_curve",
    "config": "model.config",
    "model_errors": "model.model_errors",
    "joint_toml": "files.joint_toml",
    "robot_toml": "files.robot_toml",
    "joint_file": "files.joint_file",
    "robot_file": "files.robot_file",
    "toml_file": "files.toml_file",
    "toml_lines": "files.toml_lines",
    "jsonio": "files.jsonio",
    "simulation": "sim.joint",
    "robot": "sim.robot",
    "dispatch": "sim.dispatch",
    "long_run": "sim.long_run",
    "log_stream": "sim.log_stream",
    "stream_metrics": "sim.stream_metrics",
    "progress": "sim.progress",
    "interrupts": "sim.interrupts",
    "sampled_loop": "sim.sampled_loop",
    "testbed": "sim.testbed",
    "results": "results.joint",
    "robot_results": "results.robot",
    "signal_result": "results.signal_result",
    "signal_buffer": "results.signal_buffer",
    "decimate": "results.decimate",
    "plots": "results.plots",
    "robot_plots": "results.robot_plots",
    "metrics": "results.metrics",
    "robustness": "studies.robustness",
    "robot_robustness": "studies.robot_robustness",
    "collision_study": "studies.collision",
    "bench": "bench.baselines",
    "bench_arm": "bench.arm",
    "bench_precision": "bench.precision",
    "bench_results": "bench.results",
    "bench_stepping": "bench.stepping",
}
#: The old names the finder serves (``results`` and ``bench`` name packages now).
_ALIASED = frozenset(o for o, n in _MOVED.items() if n.partition(".")[0] != o)


class _MovedFinder:
    """A meta-path finder and loader: ``varistiff.<old>`` is the module ``varistiff.<new>``."""

    @staticmethod
    def find_spec(fullname, path=None, target=None):
        if fullname.startswith("varistiff.") and fullname[len("varistiff."):] in _ALIASED:
            return importlib.util.spec_from_loader(fullname, _MovedFinder)
        return None

    @staticmethod
    def create_module(spec):
        module = importlib.import_module("varistiff." + _MOVED[spec.name[len("varistiff."):]])
        spec.loader_state = module.__spec__  # the import system sets the alias's spec on it
        return module

    @staticmethod
    def exec_module(module):
        module.__spec__ = module.__spec__.loader_state


sys.meta_path.append(_MovedFinder)
# An old name whose module is loaded already is bound now: an import through the finder
# would also bind it as an attribute of the package, and ``varistiff.robot`` is ``vs.robot()``.
for _old in _ALIASED:
    if "varistiff." + _MOVED[_old] in sys.modules:
        sys.modules.setdefault("varistiff." + _old, sys.modules["varistiff." + _MOVED[_old]])
del _old

# Identification and cam synthesis import SciPy: loaded on first use (PEP 562).
_LAZY = {
    "identify": "varistiff.identification",
    "IdentifyResult": "varistiff.identification",
    "design_cam": "varistiff.identification",
    "CamDesign": "varistiff.identification",
}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in _ALIASED:
        return importlib.import_module("varistiff." + _MOVED[name])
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

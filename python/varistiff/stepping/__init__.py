"""Step a joint or a robot from Python: :class:`Plant`, :class:`Controller` and
:class:`VectorPlant` (N copies at once on all cores). See docs/stepping.md."""

from varistiff.stepping.plant import Controller, Plant
from varistiff.stepping.types import Command, Detection, JointState, Measurement, RobotState
from varistiff.stepping.vector import VectorPlant

__all__ = ["Command", "Controller", "Detection", "JointState", "Measurement", "Plant", "RobotState",
           "VectorPlant"]

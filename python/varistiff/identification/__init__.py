"""From measurements to a joint: identification of elastic elements and compliance
friction, torque from deflection, cam synthesis (issue 15; docs/identify.md)."""

from .cam_design import CamDesign, design_cam
from .data import read_table
from .fit import identify
from .models import KINDS, NEEDS_SEVERAL_SIGMA
from .result import IdentifyResult

__all__ = [
    "CamDesign",
    "design_cam",
    "KINDS", "NEEDS_SEVERAL_SIGMA", "IdentifyResult", "identify", "read_table"]

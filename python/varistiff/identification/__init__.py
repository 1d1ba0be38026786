"""From measurements to a joint: identification of elastic elements and compliance
friction, torque from deflection, cam synthesis (issue 15; docs/identify.md).

The fitting modules import SciPy and pandas; they load on first use so that the CLI
(which reads ``KINDS`` to build its parser) starts fast.
"""

from .models import KINDS, NEEDS_SEVERAL_SIGMA

_LAZY = {
    "identify": ".fit",
    "IdentifyResult": ".result",
    "design_cam": ".cam_design",
    "CamDesign": ".cam_design",
    "read_table": ".data",
    "tau_hat": ".torque_estimate",
    "simulate_loops": ".loops",
}

__all__ = ["KINDS", "NEEDS_SEVERAL_SIGMA", *_LAZY]


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

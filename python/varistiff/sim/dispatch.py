"""``varistiff.simulate``: one entry point for a single joint and for a robot."""

from __future__ import annotations

import inspect
from typing import Any

from varistiff.sim import joint as simulation
from varistiff.sim.robot import Robot, simulate_robot


def simulate(joint: Any = None, controller: Any = None, **kwargs: Any) -> Any:
    """Simulates a joint (a :class:`varistiff.Joint`, a built-in joint name or a joint
    file; the keywords of :func:`varistiff.sim.joint.simulate`, whose signature this
    function reports) or a robot (a :class:`varistiff.Robot`; the keywords of
    :func:`varistiff.sim.robot.simulate_robot`). The default controller is the core's: the
    paper's (12) (``"state-feedback"``, robust design) for a joint, and (12) designed mode
    by mode for the loop sampled at the control rate (``"modal"``, sampling-aware) for a
    robot, so that both defaults keep their damping as sampled (tests/test_safe_defaults.py).
    Every run reports ``params["min_sampled_damping"]`` and warns below 0.3
    (:mod:`varistiff.sim.sampled_loop`). Returns a
    :class:`varistiff.SimulationResult`, or a :class:`varistiff.RobotResult` with per-joint
    signals."""
    if isinstance(joint, Robot):
        if controller is not None:
            kwargs["controller"] = controller
        return simulate_robot(joint, **kwargs)
    if controller is not None:
        kwargs["controller"] = controller
    return simulation.simulate(joint, **kwargs)


# The joint's keywords are the checked, typed ones (tests/test_config_fields.py).
simulate.__signature__ = inspect.signature(simulation.simulate)  # type: ignore[attr-defined]

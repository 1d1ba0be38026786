"""``varistiff.simulate``: one entry point for a single joint and for a robot."""

from __future__ import annotations

from typing import Any

from varistiff import simulation
from varistiff.robot import Robot, simulate_robot


def simulate(system: Any, controller: Any = None, **kwargs: Any) -> Any:
    """Simulates a joint (a :class:`varistiff.Joint` or built-in joint name; see
    :func:`varistiff.simulation.simulate`, default controller ``"state-feedback"``) or a
    robot (a :class:`varistiff.Robot`; see :func:`varistiff.robot.simulate_robot`, default
    controller ``"pd"``). Returns a :class:`varistiff.SimulationResult` or a
    :class:`varistiff.RobotResult` with per-joint signals."""
    if isinstance(system, Robot):
        return simulate_robot(system, "pd" if controller is None else controller, **kwargs)
    if controller is None:
        return simulation.simulate(system, **kwargs)
    return simulation.simulate(system, controller, **kwargs)

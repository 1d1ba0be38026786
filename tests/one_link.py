"""A one-link robot whose link has the joint's own link inertia J_q about the axis, with
mass ``m`` (kg) and its centre ``com`` (m) below the axis: the single joint as a robot."""

from __future__ import annotations

from pathlib import Path

import varistiff as vs


def one_link_robot(tmp_path: Path, joint: vs.Joint, m: float = 1.0, com: float = 0.3) -> vs.Robot:
    """The robot of ``joint`` on that link, from a URDF written to ``tmp_path``."""
    return vs.one_link_robot(joint, tmp_path / "one.urdf", mass=m, com=com)

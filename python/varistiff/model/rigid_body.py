"""Rigid-body dynamics of robots read from URDF: the link side
``M(q) ddq + C(q, dq) dq + g(q) = tau`` of the n-joint model (the paper's (6) per joint).

The built-in robots ship as URDF files inside the package (``varistiff/data/robots``);
wherever a built-in name is accepted, a path to any URDF file works too. Provenance of the
built-in numbers: ``docs/parameters.md``, section "Robots".

>>> body = load_rigid_body("planar_2r")
>>> body.n, body.joint_names
(2, ['joint1', 'joint2'])
"""

from __future__ import annotations

import os
from importlib.resources import files
from pathlib import Path

from varistiff._core import RigidBody
from varistiff.errors import ParameterError, UrdfError
from varistiff.paths import user_path

__all__ = ["RigidBody", "builtin_robots", "load_rigid_body", "robot_urdf"]

_ROBOTS = "data/robots"


def _robots_dir() -> Path:
    return Path(str(files("varistiff").joinpath(_ROBOTS)))


def builtin_robots() -> list[str]:
    """Names of the built-in robots, sorted (e.g. ``["arm7", "planar_2r"]``)."""
    return sorted(p.stem for p in _robots_dir().glob("*.urdf"))


def robot_urdf(name_or_path: str | os.PathLike[str]) -> Path:
    """The URDF file of a built-in robot name, or ``name_or_path`` itself if it is a file.

    Raises ``ParameterError`` (listing the built-ins) for an unknown name and
    ``UrdfError`` (``kind="file"``) for a path that looks like a file but does not exist.
    """
    text = os.fspath(name_or_path)
    if text in builtin_robots():
        return _robots_dir() / f"{text}.urdf"
    path = user_path(text)
    if path.is_file():
        return path.resolve()
    if path.suffix.lower() in (".urdf", ".xml") or os.sep in text or "/" in text:
        raise UrdfError(
            f"file '{text}': cannot read the file: no such file",
            element=text,
            problem="cannot read the file: no such file",
            kind="file",
        )
    raise ParameterError(
        f"robot = {text!r} is neither a built-in robot ({', '.join(builtin_robots())}) "
        "nor a URDF file",
        parameter="robot",
    )


def load_rigid_body(name_or_path: str | os.PathLike[str]) -> RigidBody:
    """The rigid-body model of a built-in robot or of a URDF file (see :func:`robot_urdf`)."""
    return RigidBody.from_urdf(str(robot_urdf(name_or_path)))

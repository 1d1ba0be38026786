"""Robot files: a URDF and one VSA transmission per joint as TOML (``schema_version = 1``).

Layout::

    schema_version = 1
    urdf = "planar_2r"          # a built-in robot name, or a URDF path relative to this file
    joints = "vs_joint"         # one joint for every joint (built-in name or joint file), or

    [joints]                    # one per URDF joint, by the URDF's joint name:
    shoulder = "vs_joint"       #   a built-in joint name,
    elbow = "elbow.toml"        #   a joint file (path relative to this file), or
    [joints.wrist]              #   the tables of a joint file inline (schema_version
    name = "wrist"              #   optional there: this file's applies)
    [joints.wrist.element]
    kind = "linear"
    ...

Every error is a :class:`~varistiff.errors.ParameterError` (or the
:class:`~varistiff.errors.UrdfError` of a bad URDF) naming the file, the line and the key;
unknown keys, a joint missing from ``[joints]``, a wrong ``schema_version`` and text that
is not TOML are errors too. ``Robot.to_toml`` writes a file that reads back to the same
robot (a built-in joint by its name, any other joint inline).

The format itself is :mod:`varistiff.files.robot_toml`, which takes the robot class as an
argument so that ``Robot.from_file`` can use it; this module is its functions for
:class:`~varistiff.sim.robot.Robot` (it imports :mod:`varistiff.sim.robot`, never the reverse).
"""

from __future__ import annotations

from pathlib import Path

from varistiff.files import robot_toml
from varistiff.files.robot_toml import (  # noqa: F401 - the format's names, public here
    SCHEMA_VERSION,
    dumps,
    looks_like_robot_file,
    save,
    to_dict,
)
from varistiff.sim.robot import Robot


def from_dict(
    data: dict, source: str = "<robot>", base: Path | None = None, text: str | None = None
) -> Robot:
    """A :class:`~varistiff.sim.robot.Robot` from the parsed tables of a robot file."""
    return robot_toml.from_dict(Robot, data, source, base, text)


def loads(text: str, source: str = "<string>", base: Path | None = None) -> Robot:
    """A robot from the text of a robot file."""
    return robot_toml.loads(Robot, text, source, base)


def load(path: str | Path) -> Robot:
    """A robot from a robot file at ``path``."""
    return robot_toml.load(Robot, path)

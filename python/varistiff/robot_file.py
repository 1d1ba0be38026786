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
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from varistiff import joint_file, toml_file
from varistiff.errors import UrdfError
from varistiff.paths import user_path

if TYPE_CHECKING:
    from varistiff.joints import Joint
    from varistiff.robot import Robot

SCHEMA_VERSION = 1
_TOP_KEYS = ("schema_version", "urdf", "joints")


def looks_like_robot_file(arg: Any) -> bool:
    """Whether a ``--robot`` argument names a robot file (a ``.toml`` path)."""
    return isinstance(arg, (str, Path)) and Path(arg).suffix.lower() == ".toml"


_Ctx = joint_file._Ctx  # file name, directory, text (for line numbers)


def _urdf(ctx: _Ctx, value: Any) -> Path:
    from varistiff.rigid_body import builtin_robots, robot_urdf

    if not isinstance(value, str):
        raise ctx.fail("urdf", f"= {value!r} has the wrong type: a robot name or URDF path")
    if value in builtin_robots():
        return robot_urdf(value)
    path = user_path(value)
    if not path.is_absolute() and ctx.base is not None:
        path = ctx.base / path
    if not path.is_file():
        raise ctx.fail(
            "urdf",
            f"= {value!r}: no such file ({path}); valid are a built-in robot "
            f"({', '.join(builtin_robots())}) or a URDF path relative to the robot file",
        )
    return path.resolve()


def _one_joint(ctx: _Ctx, key: str, value: Any, default_name: str) -> Joint:
    from varistiff.joints import builtin_joints, joint

    if isinstance(value, dict):
        data = dict(value)
        data.setdefault("schema_version", SCHEMA_VERSION)
        data.setdefault("name", default_name)
        return joint_file.from_dict(data, ctx.source, ctx.base, ctx.text, prefix=f"{key}.")
    if not isinstance(value, str):
        raise ctx.fail(
            key,
            f"= {value!r} has the wrong type: a built-in joint name, a joint file path or "
            "a table of joint-file keys is required",
        )
    if value in builtin_joints():
        return joint(value)
    if joint_file.looks_like_path(value):
        path = user_path(value)
        if not path.is_absolute() and ctx.base is not None:
            path = ctx.base / path
        return joint_file.load(path)  # its errors name the joint file itself
    raise ctx.fail(
        key,
        f"= {value!r} is neither a built-in joint ({', '.join(builtin_joints())}) nor a "
        "joint file (.toml)",
    )


def from_dict(
    data: dict, source: str = "<robot>", base: Path | None = None, text: str | None = None
) -> Robot:
    """A :class:`~varistiff.robot.Robot` from the parsed tables of a robot file."""
    from varistiff.rigid_body import RigidBody
    from varistiff.robot import Robot

    ctx = _Ctx(source, base, text)
    joint_file._table(ctx, data, "", _TOP_KEYS, "")
    if "schema_version" not in data:
        raise ctx.fail("schema_version", f"is missing (must be {SCHEMA_VERSION})")
    sv = data["schema_version"]
    if isinstance(sv, bool) or not isinstance(sv, int) or sv != SCHEMA_VERSION:
        raise ctx.fail(
            "schema_version", f"= {sv!r} is not supported: valid is {SCHEMA_VERSION}", sv,
            SCHEMA_VERSION, SCHEMA_VERSION,
        )  # fmt: skip
    if "urdf" not in data:
        raise ctx.fail("urdf", "is missing (a built-in robot name or a URDF path)")
    urdf = _urdf(ctx, data["urdf"])
    try:
        names = list(RigidBody.from_urdf(str(urdf)).joint_names)
    except UrdfError as exc:
        raise UrdfError(
            f"{ctx.where('urdf')}: urdf: {exc}", exc.element, exc.problem, exc.kind
        ) from None
    if "joints" not in data:
        raise ctx.fail("joints", "is missing (a joint for all, or a table by joint name)")
    spec = data["joints"]
    if isinstance(spec, dict):
        joint_file._table(ctx, spec, "joints", tuple(names), "joints.")
        missing = [n for n in names if n not in spec]
        if missing:
            raise ctx.fail(
                f"joints.{missing[0]}",
                f"is missing: one transmission per joint ({', '.join(names)})",
            )
        joints: Any = [_one_joint(ctx, f"joints.{n}", spec[n], n) for n in names]
    else:
        joints = _one_joint(ctx, "joints", spec, "joint")
    return Robot(urdf, joints)


def loads(text: str, source: str = "<string>", base: Path | None = None) -> Robot:
    """A robot from the text of a robot file."""
    return from_dict(toml_file.parse(text, source), source, base, text)


def load(path: str | Path) -> Robot:
    """A robot from a robot file at ``path``."""
    text, p, name = toml_file.read(path, "robot")
    return loads(text, name, p.parent)


def _joint_entry(j: Joint) -> Any:
    """A built-in joint's name when ``j`` equals it exactly, else its tables inline."""
    from varistiff.joints import builtin_joints, joint

    text = joint_file.dumps(j)
    for name in builtin_joints():
        if joint_file.dumps(joint(name)) == text:
            return name
    data = joint_file.to_dict(j)
    del data["schema_version"]
    return data


def to_dict(robot: Robot) -> dict[str, Any]:
    """The tables of a robot file for ``robot``: the URDF as a built-in robot name when it
    is one, else as an absolute path; every joint by its URDF joint name."""
    from varistiff.rigid_body import builtin_robots, robot_urdf

    urdf = str(Path(robot.urdf).resolve())
    for name in builtin_robots():
        if str(robot_urdf(name).resolve()) == urdf:
            urdf = name
            break
    joints = {n: _joint_entry(j) for n, j in zip(robot.joint_names, robot.joints, strict=True)}
    return {"schema_version": SCHEMA_VERSION, "urdf": urdf, "joints": joints}


def dumps(robot: Robot) -> str:
    """The robot file text of ``robot``."""
    import tomli_w

    return tomli_w.dumps(to_dict(robot))


def save(robot: Robot, path: str | Path) -> None:
    """Writes ``robot`` as a robot file at ``path``."""
    Path(path).write_text(dumps(robot), encoding="utf-8")

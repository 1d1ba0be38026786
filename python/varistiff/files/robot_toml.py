"""The robot-file format behind :mod:`varistiff.files.robot_file` (its layout is there): TOML
tables to a robot and back. The robot class is an argument (``cls``): this module sits
below :mod:`varistiff.sim.robot`, whose ``Robot.from_file``, ``to_toml`` and ``save`` and
``robot()`` use it; :mod:`varistiff.files.robot_file` sits above both and fills in ``Robot``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

from varistiff.errors import UrdfError
from varistiff.files import joint_file, joint_toml, toml_file
from varistiff.model.joints import Joint, builtin_joints, joint
from varistiff.model.rigid_body import RigidBody, builtin_robots, robot_urdf
from varistiff.paths import user_path

#: The robot class built (``varistiff.sim.robot.Robot``; not imported: it imports this module).
R = TypeVar("R")

SCHEMA_VERSION = 1
_TOP_KEYS = ("schema_version", "urdf", "joints")


def looks_like_robot_file(arg: Any) -> bool:
    """Whether a ``--robot`` argument names a robot file (a ``.toml`` path)."""
    return isinstance(arg, (str, Path)) and Path(arg).suffix.lower() == ".toml"


_Ctx = joint_toml._Ctx  # file name, directory, text (for line numbers)


def _urdf(ctx: _Ctx, value: Any) -> Path:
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
    cls: type[R],
    data: dict,
    source: str = "<robot>",
    base: Path | None = None,
    text: str | None = None,
) -> R:
    """A ``cls`` (:class:`~varistiff.sim.robot.Robot`) from the parsed tables of a robot file."""
    ctx = _Ctx(source, base, text)
    joint_toml._table(ctx, data, "", _TOP_KEYS, "")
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
        joint_toml._table(ctx, spec, "joints", tuple(names), "joints.")
        missing = [n for n in names if n not in spec]
        if missing:
            raise ctx.fail(
                f"joints.{missing[0]}",
                f"is missing: one transmission per joint ({', '.join(names)})",
            )
        joints: Any = [_one_joint(ctx, f"joints.{n}", spec[n], n) for n in names]
    else:
        joints = _one_joint(ctx, "joints", spec, "joint")
    return cls(urdf, joints)


def loads(cls: type[R], text: str, source: str = "<string>", base: Path | None = None) -> R:
    """A ``cls`` from the text of a robot file."""
    return from_dict(cls, toml_file.parse(text, source), source, base, text)


def load(cls: type[R], path: str | Path) -> R:
    """A ``cls`` from a robot file at ``path``."""
    text, p, name = toml_file.read(path, "robot")
    return loads(cls, text, name, p.parent)


def _joint_entry(j: Joint) -> Any:
    """A built-in joint's name when ``j`` equals it exactly, else its tables inline."""
    text = joint_file.dumps(j)
    for name in builtin_joints():
        if joint_file.dumps(joint(name)) == text:
            return name
    data = joint_file.to_dict(j)
    del data["schema_version"]
    return data


def to_dict(robot: Any) -> dict[str, Any]:
    """The tables of a robot file for ``robot``: the URDF as a built-in robot name when it
    is one, else as an absolute path; every joint by its URDF joint name."""
    urdf = str(Path(robot.urdf).resolve())
    for name in builtin_robots():
        if str(robot_urdf(name).resolve()) == urdf:
            urdf = name
            break
    joints = {n: _joint_entry(j) for n, j in zip(robot.joint_names, robot.joints, strict=True)}
    return {"schema_version": SCHEMA_VERSION, "urdf": urdf, "joints": joints}


def dumps(robot: Any) -> str:
    """The robot file text of ``robot``."""
    import tomli_w

    return tomli_w.dumps(to_dict(robot))


def save(robot: Any, path: str | Path) -> None:
    """Writes ``robot`` as a robot file at ``path``."""
    Path(path).write_text(dumps(robot), encoding="utf-8")

"""``varistiff robots``, ``varistiff robot show ROBOT [--json|--toml] [--joints ...]`` and
``varistiff robot dynamics ROBOT --q ... [--dq ...]``.

ROBOT is a built-in name, a URDF path or a robot file (.toml). ``robot show --json`` prints
``name``, ``n``, ``joints`` (names in q order) and ``urdf`` (the file read); the text
output names each joint's transmission too; ``robot show --toml`` prints a robot file
(reads back with ``--robot FILE``; ``--joints`` chooses the transmissions as for
simulate); ``robot dynamics --json`` prints ``M`` (n x n), ``h`` (= C dq + g), ``g`` and
``dg_dq`` (n x n). Everything is computed before anything is printed, so bad input
(wrong number of values, NaN, a bad URDF) exits 2 with one line and no partial output.
"""

from __future__ import annotations

import argparse
import math

from varistiff.errors import ParameterError
from varistiff.files.robot_file import load, looks_like_robot_file
from varistiff.model.rigid_body import builtin_robots, load_rigid_body
from varistiff.sim.robot import robot

from ._common import dumps
from .simulate_robot_cmd import joints_arg


def _vector(option: str):
    """An argparse type: comma-separated finite numbers."""

    def parse(text: str) -> list[float]:
        values = []
        for part in text.split(","):
            try:
                v = float(part)
            except ValueError:
                raise argparse.ArgumentTypeError(
                    f"{option} = {text!r}: {part.strip()!r} is not a number"
                ) from None
            if not math.isfinite(v):
                raise argparse.ArgumentTypeError(f"{option} = {text!r}: {part} is not finite")
            values.append(v)
        return values

    return parse


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    p = sub.add_parser("robots", help="list the built-in robots")
    p.add_argument("--json", action="store_true", help="print a JSON list")
    p.set_defaults(func=_list)
    r = sub.add_parser("robot", help="inspect a robot (built-in name or URDF path)")
    rsub = r.add_subparsers(dest="robot_command", required=True, parser_class=type(r))
    show = rsub.add_parser("show", help="print a robot's name, joints and URDF file")
    show.add_argument(
        "robot", help="built-in robot name (see `varistiff robots`), URDF path or robot file"
    )
    show.add_argument("--json", action="store_true", help="print a JSON object")
    show.add_argument(
        "--toml", action="store_true", help="print a robot file (reads back with --robot FILE)"
    )
    show.add_argument(
        "--joints",
        default=None,
        help="one joint for all joints, or one per joint, comma-separated (default: the "
        "robot file's, else vs_joint)",
    )
    show.set_defaults(func=_show)
    dyn = rsub.add_parser(
        "dynamics", help="print M(q), h = C(q, dq) dq + g(q), g(q) and dg/dq at one state"
    )
    dyn.add_argument("robot", help="built-in robot name, URDF path or robot file")
    dyn.add_argument(
        "--q",
        required=True,
        type=_vector("--q"),
        help="joint positions (rad), comma-separated, one per joint; "
        "write --q=-0.1,0.2 when the first value is negative",
    )
    dyn.add_argument(
        "--dq",
        type=_vector("--dq"),
        default=None,
        help="joint velocities (rad/s), comma-separated (default: zeros)",
    )
    dyn.add_argument("--json", action="store_true", help="print a JSON object")
    dyn.set_defaults(func=_dynamics)


def _list(args: argparse.Namespace) -> int:
    names = builtin_robots()
    if args.json:
        print(dumps(names))
    else:
        for name in names:
            print(name)
    return 0


def _body(name_or_path: str):
    """The rigid body of ``--robot``-like input (a robot file: its URDF)."""
    if looks_like_robot_file(name_or_path):
        return load(name_or_path).rigid_body
    return load_rigid_body(name_or_path)


def _show(args: argparse.Namespace) -> int:
    arm = robot(args.robot, joints=joints_arg(args.joints))
    if args.toml:
        print(arm.to_toml(), end="")
        return 0
    body, path = arm.rigid_body, arm.urdf
    info = {"name": body.name, "n": body.n, "joints": body.joint_names, "urdf": str(path)}
    if args.json:
        print(dumps(info))
    else:
        print(f"{'name':8s} {body.name}")
        print(f"{'n':8s} {body.n}")
        print(f"{'urdf':8s} {path}")
        for i, (joint, vsa) in enumerate(zip(body.joint_names, arm.joints, strict=True), 1):
            print(f"{'joint ' + str(i):8s} {joint} ({vsa.name})")
    return 0


def _check_count(option: str, values: list[float], n: int, robot: str) -> None:
    if len(values) != n:
        raise ParameterError(
            f"{option} has {len(values)} values; robot {robot!r} has {n} joints",
            parameter=option.lstrip("-"),
            value=float(len(values)),
            valid_min=float(n),
            valid_max=float(n),
        )


def _dynamics(args: argparse.Namespace) -> int:
    body = _body(args.robot)
    n = body.n
    dq = args.dq if args.dq is not None else [0.0] * n
    _check_count("--q", args.q, n, body.name)
    _check_count("--dq", dq, n, body.name)
    out = {
        "M": body.mass_matrix(args.q),
        "h": body.nonlinear_effects(args.q, dq),
        "g": body.gravity(args.q),
        "dg_dq": body.gravity_jacobian(args.q),
    }
    if args.json:
        print(dumps(out))
        return 0
    names = body.joint_names
    width = max(12, *(len(s) + 1 for s in names))
    print(f"robot {body.name}, n = {n}")
    print(f"{'joint':{width}s}{'q':>12s}{'dq':>12s}{'h':>14s}{'g':>14s}")
    for i, name in enumerate(names):
        print(
            f"{name:{width}s}{args.q[i]:12.5g}{dq[i]:12.5g}"
            f"{out['h'][i]:14.6g}{out['g'][i]:14.6g}"
        )
    for key, unit in (("M", "kg m^2"), ("dg_dq", "N m/rad")):
        print(f"\n{key} ({unit}):")
        for row in out[key]:
            print("  " + "".join(f"{v:13.5g}" for v in row))
    return 0

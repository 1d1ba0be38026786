"""``varistiff joints``, ``varistiff joint show NAME [--json|--toml]`` and
``varistiff joint curve JOINT --sigma S [--points N] [--json]`` (phi, tau, k_phi over the
deflection range; JOINT a built-in name or a joint file)."""

from __future__ import annotations

import argparse

from varistiff.model.joint_curve import curve
from varistiff.model.joints import builtin_joints, joint

from ._common import bounded_int, dumps, finite_float

#: Most deflections of ``joint curve`` (a curve, not a data set: 10^6 points are 24 MB).
MAX_POINTS = 1_000_000


_points = bounded_int("--points", 2, MAX_POINTS)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    p = sub.add_parser("joints", help="list the built-in joints")
    p.set_defaults(func=_list)
    j = sub.add_parser("joint", help="inspect a built-in joint")
    jsub = j.add_subparsers(dest="joint_command", required=True, parser_class=type(j))
    show = jsub.add_parser("show", help="print a joint's parameters")
    show.add_argument("name", help="built-in joint name (see `varistiff joints`) or joint file")
    show.add_argument("--json", action="store_true", help="print a JSON object")
    show.add_argument(
        "--toml", action="store_true", help="print a joint file (reads back with --joint FILE)"
    )
    show.set_defaults(func=_show)
    cur = jsub.add_parser("curve", help="print phi, tau and k_phi over the deflection range")
    cur.add_argument("joint", help="built-in joint name or joint file (.toml)")
    cur.add_argument(
        "--sigma",
        required=True,
        type=finite_float("--sigma"),
        help="adjuster position (m for a cam roller, else rad), within the joint's sigma range",
    )
    cur.add_argument("--points", type=_points, default=41,
                     help=f"deflections (2..{MAX_POINTS}, default 41)")
    cur.add_argument("--json", action="store_true", help="print a JSON object")
    cur.set_defaults(func=_curve)


def _list(args: argparse.Namespace) -> int:
    for name in builtin_joints():
        j = joint(name)
        print(f"{name:12s} {j.element.kind}")
    return 0


def _show(args: argparse.Namespace) -> int:
    j = joint(args.name)
    if args.toml:
        print(j.to_toml(), end="")
        return 0
    params = j.params()
    if args.json:
        print(dumps(params))
    else:
        for key, value in params.items():
            print(f"{key:14s} {value}")
    return 0


def _curve(args: argparse.Namespace) -> int:
    c = curve(joint(args.joint), args.sigma, args.points)
    if args.json:
        print(dumps(c))
        return 0
    print(f"# {c['joint']} ({c['kind']}), sigma = {c['sigma']:g}, |phi| <= {c['phi_limit']:.6g}")
    print(f"{'phi (rad)':>14s} {'tau (N m)':>14s} {'k_phi (N m/rad)':>16s}")
    for p, t, k in zip(c["phi"], c["tau"], c["k_phi"], strict=True):
        print(f"{p:14.6g} {t:14.6g} {k:16.6g}")
    return 0

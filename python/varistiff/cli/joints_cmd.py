"""``varistiff joints`` and ``varistiff joint show NAME [--json]``."""

from __future__ import annotations

import argparse

from varistiff.joints import builtin_joints, joint

from ._common import dumps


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

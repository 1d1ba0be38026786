"""``varistiff identify DATA.csv --element KIND|auto [--json] [--out joint.toml] [--plot F]``."""

from __future__ import annotations

import argparse

from varistiff.identification.models import KINDS

from ._common import dumps, finite_float


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    p = sub.add_parser("identify", help="identify an elastic element (and friction) from data")
    p.add_argument("data", help="CSV with columns phi, sigma, tau (optionally dphi or t)")
    p.add_argument("--element", choices=(*KINDS, "auto"), default="auto")
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.add_argument("--out", default=None, help="write a joint file (TOML)")
    p.add_argument(
        "--inertias-from",
        default=None,
        help="joint (name or file) whose inertias the joint file takes "
        "(default: the built-in joint of the identified kind)",
    )
    p.add_argument("--plot", default=None, help="write the fit plots (PNG)")
    p.add_argument(
        "--v-s",
        type=finite_float("--v-s"),
        default=1e-3,
        help="smoothing velocity of the Coulomb friction term (rad/s, > 0)",
    )
    p.add_argument("--no-friction", action="store_true", help="do not fit friction terms")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from varistiff.identification import identify  # here: SciPy; the CLI starts without it

    res = identify(
        args.data,
        element=args.element,
        v_s=args.v_s,
        friction=False if args.no_friction else None,
    )
    if args.out:
        res.joint(args.inertias_from).save(args.out)
    if args.plot:
        res.plot(args.plot)
    if args.json:
        print(dumps(res.to_dict()))
    else:
        print(res.report())
        if args.out:
            print(f"joint file     {args.out}")
    return 0

"""``varistiff design cam --target TARGET.csv --spring-rate K [--preload X0] [--json]
[--out joint.toml]``."""

from __future__ import annotations

import argparse

from ._common import dumps, finite_float


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    d = sub.add_parser("design", help="synthesise a mechanism for a wanted characteristic")
    dsub = d.add_subparsers(dest="design_command", required=True, parser_class=type(d))
    p = dsub.add_parser("cam", help="cam lift for a target torque-deflection curve")
    p.add_argument("--target", required=True, help="CSV with columns phi, tau (phi >= 0)")
    p.add_argument("--spring-rate", required=True, type=finite_float("--spring-rate"),
                   help="spring rate k (N/m, > 0)")
    p.add_argument("--preload", type=finite_float("--preload"), default=None,
                   help="spring preload sigma0 at which the target holds (m, > 0; default: "
                   "half the travel used at the target)")
    p.add_argument("--travel", type=finite_float("--travel"), default=0.03,
                   help="usable spring compression (m, > 0)")
    p.add_argument("--cam-radius", type=finite_float("--cam-radius"), default=0.03,
                   help="radius at which the roller runs on the cam (m, > 0)")
    p.add_argument("--roller-radius", type=finite_float("--roller-radius"), default=0.005,
                   help="roller radius (m, >= 0)")
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.add_argument("--out", default=None, help="write a joint file (TOML)")
    p.add_argument("--inertias-from", default="vs_joint",
                   help="joint (name or file) whose inertias the joint file takes")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from varistiff.identification.cam_design import design_cam  # here: SciPy; CLI starts without

    d = design_cam(args.target, args.spring_rate, args.preload, travel=args.travel,
                   cam_radius=args.cam_radius, roller_radius=args.roller_radius)
    if args.out:
        d.joint(args.inertias_from).save(args.out)
    if args.json:
        print(dumps(d.to_dict()))
    else:
        lo, hi = d.element.sigma_range
        print(f"spring rate      {d.spring_rate:.6g} N/m")
        print(f"preload          {d.preload:.6g} m (sigma range {lo:.6g} .. {hi:.6g} m)")
        print(f"lift at phi_max  {d.lift[-1]:.6g} m at {d.phi[-1]:.6g} rad")
        print(f"travel used      {d.travel_used:.6g} of {d.travel:.6g} m")
        print(f"convex radius    {d.min_convex_radius:.6g} m (roller {d.roller_radius:.6g} m)")
        if args.out:
            print(f"joint file       {args.out}")
    return 0

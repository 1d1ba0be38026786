"""``varistiff preset --joint NAME --torque T --stiffness K [--json]``."""

from __future__ import annotations

import argparse

from varistiff.model.joints import joint
from varistiff.model.presets import preset

from ._common import dumps, finite_float


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    p = sub.add_parser("preset", help="sigma_d and phi_d for a desired torque and stiffness")
    p.add_argument("--joint", required=True, help="built-in joint name or joint file (.toml)")
    p.add_argument("--torque", required=True, type=finite_float("--torque"), help="N m")
    p.add_argument("--stiffness", required=True, type=finite_float("--stiffness"), help="N m/rad")
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    p = preset(joint(args.joint), args.torque, args.stiffness)
    data = {"sigma": p.sigma, "phi": p.phi, "torque": p.torque, "stiffness": p.stiffness}
    if args.json:
        print(dumps(data))
    else:
        print(f"sigma = {p.sigma:.10g}\nphi   = {p.phi:.10g} rad")
    return 0

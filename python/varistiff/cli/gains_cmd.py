"""``varistiff gains --joint NAME --preset P [--torque T] [--link-inertia J] [--json]``."""

from __future__ import annotations

import argparse

from varistiff.control import design_gains
from varistiff.joints import joint

from ._common import dumps, finite_float, fraction


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("gains", help="gains, closed-loop poles and damping of controller (12)")
    p.add_argument("--joint", required=True, help="built-in joint name or joint file (.toml)")
    p.add_argument("--preset", required=True, type=fraction, help="0..1 of the sigma range")
    p.add_argument("--torque", type=finite_float("--torque"), default=0.0, help="N m")
    p.add_argument(
        "--link-inertia",
        type=finite_float("--link-inertia"),
        default=None,
        help="J_q (kg m^2); default: the joint's",
    )
    p.add_argument("--dg-dq", type=finite_float("--dg-dq"), default=0.0, help="N m/rad")
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    rep = design_gains(joint(args.joint), args.preset, args.torque, args.link_inertia, args.dg_dq)
    data = rep.as_dict()
    if args.json:
        print(dumps(data))
        return 0
    print(f"k_phi = {rep.k_phi:.6g} N m/rad   J_theta = {rep.J_theta:g}   J_q = {rep.J_q:g}")
    print(f"kp = {rep.kp:.6g}  kd = {rep.kd:.6g}  kt = {rep.kt:.6g}  ks = {rep.ks:.6g}")
    for re, im in rep.poles:
        print(f"pole {re:+.4g} {im:+.4g}j")
    print("damping " + ", ".join(f"{z:.4f}" for z in rep.damping))
    print(f"bounds active: {rep.bounds_active}")
    return 0

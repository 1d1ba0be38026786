"""``varistiff gains --joint NAME --preset P [--torque T] [--link-inertia J] [--json]``, and
``varistiff gains --robot NAME|PATH --joints ... --preset P --q a,b,... --controller
state-feedback|modal [--control-rate HZ] [--[no-]sampling-aware] --json`` for a robot (the
gain matrices at a configuration, the damping of the coupled closed loop and of that loop
sampled at the control rate). Both report ``min_sampled_damping`` and warn on stderr when it
is below 0.3 (:mod:`varistiff.sim.sampled_loop`)."""

from __future__ import annotations

import argparse

from varistiff import _core
from varistiff.errors import ParameterError
from varistiff.model.config import defaults
from varistiff.model.control import design_gains
from varistiff.model.joints import joint
from varistiff.sim import sampled_loop
from varistiff.sim.robot import SCHEDULED_ROBOT_CONTROLLERS, robot, robot_gains

from ._common import dumps, finite_float, fraction
from .simulate_robot_cmd import _floats, joints_arg


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    p = sub.add_parser("gains", help="gains, closed-loop poles and damping of controller (12)")
    p.add_argument("--joint", help="built-in joint name or joint file (.toml); or --robot")
    p.add_argument("--preset", required=True, type=fraction, help="0..1 of the sigma range")
    p.add_argument(
        "--robot", help="built-in robot name, URDF path or robot file (.toml; instead of --joint)"
    )
    p.add_argument(
        "--joints",
        default=None,
        help="with --robot: one joint or one per joint (default: the robot file's, else vs_joint)",
    )
    p.add_argument("--q", help="with --robot: configuration a,b,... (rad; default 0)")
    p.add_argument(
        "--controller",
        choices=SCHEDULED_ROBOT_CONTROLLERS,
        default=None,
        help="with --robot: decentralised (state-feedback) or modal design (default: the "
        "core's robot default, modal)",
    )
    p.add_argument(
        "--control-rate",
        type=finite_float("--control-rate"),
        default=None,
        help="the rate of the sampled loop in sampled_damping / min_sampled_damping (Hz; "
        "default the core's)",
    )
    p.add_argument(
        "--sampling-aware",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="with --robot: gains designed for the loop sampled at --control-rate (default: "
        "the core's robot default, on)",
    )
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


def _robot_case(args: argparse.Namespace) -> tuple[dict, str, list[str]]:
    """A robot's gains at ``--q``: the gain matrices, M, B, K, dg/dq, the damping of the
    coupled loop and of that loop sampled at the control rate."""
    arm = robot(args.robot, joints=joints_arg(args.joints))
    run = defaults("robot")
    data = robot_gains(
        arm,
        _floats("--q", args.q),
        args.preset,
        run["controller"] if args.controller is None else args.controller,
        control_rate=args.control_rate,
        sampling_aware=(
            run["sampling_aware"] if args.sampling_aware is None else args.sampling_aware
        ),
    )
    data["min_sampled_damping"] = min(data["sampled_damping"])
    lines = []
    for key in ("Kp", "Kd", "Kt", "Ks", "M", "B", "K", "dg_dq"):
        lines.append(f"{key} =")
        lines += ["  " + "  ".join(f"{v:+.5g}" for v in row) for row in data[key]]
    lines.append("damping " + ", ".join(f"{z:.4f}" for z in data["damping"]))
    lines.append(f"sampled damping at {data['control_rate']:g} Hz "
                 + ", ".join(f"{z:.4f}" for z in data["sampled_damping"]))  # fmt: skip
    lines.append("bounds active: " + ", ".join(str(a) for a in data["bounds_active"]))
    return data, f"gains --robot {args.robot}", lines


def _joint_case(args: argparse.Namespace) -> tuple[dict, str, list[str]]:
    """A joint's gains (12) at the operating point ``--torque``, ``--link-inertia``,
    ``--dg-dq``: gains, poles, damping, and the loop sampled at the control rate."""
    rep = design_gains(joint(args.joint), args.preset, args.torque, args.link_inertia, args.dg_dq)
    data = rep.as_dict()
    rate = args.control_rate
    if rate is None:
        rate = 1.0 / defaults("config")["control_dt"]
    data["control_rate"] = rate
    data["min_sampled_damping"] = _core.min_sampled_damping(
        rep.J_theta, rep.J_q, [rep.k_phi], [rep.dg_dq], [rep.kp], [rep.kd], [rep.kt], [rep.ks],
        1.0 / rate)  # fmt: skip
    lines = [
        f"k_phi = {rep.k_phi:.6g} N m/rad   J_theta = {rep.J_theta:g}   J_q = {rep.J_q:g}",
        f"kp = {rep.kp:.6g}  kd = {rep.kd:.6g}  kt = {rep.kt:.6g}  ks = {rep.ks:.6g}",
        *(f"pole {re:+.4g} {im:+.4g}j" for re, im in rep.poles),
        "damping " + ", ".join(f"{z:.4f}" for z in rep.damping),
        f"bounds active: {rep.bounds_active}",
    ]
    return data, f"gains --joint {args.joint}", lines


def _run(args: argparse.Namespace) -> int:
    """One path for a joint and a robot: each computes its design (a joint's scalar gains
    at an operating point, a robot's gain matrices at a configuration); the sampled-loop
    check, the warning and the output are shared."""
    if args.robot is None and args.joint is None:
        raise ParameterError("gains needs --joint NAME or --robot NAME|PATH", "--joint")
    data, label, lines = (_robot_case if args.robot is not None else _joint_case)(args)
    sampled_loop.warn_if_poor(data["min_sampled_damping"], label, data["control_rate"])
    print(dumps(data) if args.json else "\n".join(lines))
    return 0

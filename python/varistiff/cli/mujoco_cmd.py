"""``varistiff mujoco plugin-path`` (the plugin's shared library, for
``mujoco.mj_loadPluginLibrary`` or MuJoCo's ``simulate --plugin``), ``varistiff mujoco
export --robot NAME|PATH --out model.xml [...]`` (an MJCF of the robot with a varistiff
actuator on every joint) and ``varistiff mujoco contact [--robot planar_2r|arm7]
[--joints J] [--out DIR] [--duration T] [--observer [--observer-gain K] [--threshold
T|auto] [--band LOW:HIGH] [--reaction none|stiffness|float|retract]] [--json]`` (the contact
scenario: the arm moves through a box under motor PD, state feedback and the modal
controller at the stiffest and the softest preset, optionally with the plugin's collision
observer; docs/mujoco.md)."""

from __future__ import annotations

import argparse
import inspect
import math
from pathlib import Path

from varistiff.errors import ParameterError
from varistiff.model.config import defaults
from varistiff.mujoco import contact, export_mjcf, parse_obstacle, plugin_path
from varistiff.sim.robot import robot

from ._common import dumps
from .simulate_robot_cmd import _floats, _observer, add_observer_options, joints_arg

#: The shortest contact run: the box is hit at about 0.74 s and the impulse is taken
#: over the 0.3 s after.
MIN_CONTACT_DURATION = 1.05


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    p = sub.add_parser("mujoco", help="the MuJoCo actuator plugin and MJCF export")
    msub = p.add_subparsers(dest="mujoco_command", required=True, parser_class=type(p))
    path = msub.add_parser("plugin-path", help="print the plugin's shared library path")
    path.set_defaults(func=_plugin_path)
    e = msub.add_parser("export", help="write an MJCF of a robot with varistiff actuators")
    e.add_argument("--robot", required=True, help="built-in robot, URDF path or robot file")
    e.add_argument("--joints", help="one joint for all, or comma-separated, one per joint")
    e.add_argument(
        "--controller",
        default="none",
        choices=("none", "pd", "state-feedback", "modal"),
        help="run by the plugin at --control-rate (default none)",
    )
    e.add_argument(
        "--design", default=defaults("robot")["design"], choices=("paper", "robust"),
        help="design of (12) (default: the core's robot default, paper)",
    )
    e.add_argument(
        "--sampling-aware",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="design the scheduled gains for the loop sampled at --control-rate (default: the "
        "core's robot default, on, as varistiff simulate --robot; --no-sampling-aware: the "
        "paper's continuous design)",
    )
    e.add_argument(
        "--dynamics",
        default="robot",
        choices=("robot", "mujoco"),
        help="the controllers' M(q) and gravity: the robot's URDF model (default) or "
        "MuJoCo's own (mj_fullM, mj_rne)",
    )
    e.add_argument(
        "--model",
        default=inspect.signature(export_mjcf).parameters["model"].default,
        choices=("reduced", "full"),
        help="the transmission's equations: reduced (6)-(7) (default) or full (4), with the "
        "deflection armature on each joint (docs/mujoco.md)",
    )
    e.add_argument("--preset", default="1", help="preset fraction(s) a or a,b,... (1 stiffest)")
    cfg = defaults("config")
    e.add_argument(
        "--control-rate", type=float, default=1.0 / cfg["control_dt"],
        help="Hz (default: the core's, 1000)",
    )
    e.add_argument(
        "--timestep", type=float, default=cfg["physics_dt"],
        help="MuJoCo's RK4 step (s; default: the core's physics step, 1e-4)",
    )
    e.add_argument(
        "--reference",
        default="ctrl",
        choices=("ctrl", "step", "hold"),
        help="q_d from data.ctrl (default), a smooth step to --q1 from 0.5 s, or hold",
    )
    e.add_argument("--q0", help="start of --reference step, the held q of hold (rad; default 0)")
    e.add_argument("--q1", help="target of --reference step, a or a,b,... (rad)")
    e.add_argument(
        "--obstacle",
        action="append",
        default=[],
        help="box:x,y,z:sx,sy,sz, a fixed box (centre, edge lengths; m); repeatable",
    )
    e.add_argument("--floor", action="store_true", help="add a floor plane at z = -2 m")
    e.add_argument("--no-gravity", action="store_true", help="gravity off")
    e.add_argument(
        "--no-prune",
        action="store_true",
        help="keep every MuJoCo stage on (default: the stages the model cannot use are "
        "disabled, e.g. contacts when no two geoms can touch; docs/mujoco.md)",
    )
    e.add_argument("--out", required=True, help="the MJCF file to write")
    e.set_defaults(func=_export)
    c = msub.add_parser(
        "contact",
        help="the contact scenario: the arm through a box, controllers and presets compared",
    )
    c.add_argument(
        "--robot",
        default="planar_2r",
        help="planar_2r (default: its first joint swings into a box) or arm7 (its base "
        "joint turns the bent wrist into a box)",
    )
    c.add_argument(
        "--joints",
        default=None,
        help="one joint for all, or comma-separated, one per joint (default: the scenario's, "
        "qa_joint on planar_2r, vs_joint on arm7)",
    )
    c.add_argument(
        "--presets",
        default=None,
        help="the preset fractions compared, a,b,... in [0, 1] (default: the scenario's "
        "stiffest and softest, 1,0.1 on planar_2r, 1,0.3 on arm7)",
    )
    c.add_argument(
        "--duration", default="2", help=f"s (default 2, at least {MIN_CONTACT_DURATION})"
    )
    c.add_argument(
        "--out",
        default=None,
        help="write DIR/contact.json, DIR/contact.png (contact force and link error) and "
        "DIR/frame.png (a rendered frame; MUJOCO_GL, default egl)",
    )
    c.add_argument(
        "--observer",
        action="store_true",
        help="run the plugin's momentum observer in every case (collision detection from "
        "the spring's torque, docs/safety.md): 'collision' in each case of contact.json, "
        "with the delay after MuJoCo's first contact",
    )
    # no --observer-torque: the plugin has no spring-torque reading of its own
    add_observer_options(c, sensor=False, auto="calibrated per case on the same run without "
                         "the box")
    c.add_argument("--json", action="store_true", help="print a JSON object")
    c.set_defaults(func=_contact)


def _plugin_path(args: argparse.Namespace) -> int:
    print(plugin_path())
    return 0


def _export(args: argparse.Namespace) -> int:
    obstacles = [parse_obstacle(t) for t in args.obstacle]
    preset = _floats("--preset", args.preset)
    q0 = _floats("--q0", args.q0)
    q1 = _floats("--q1", args.q1)
    if preset is None:
        raise ParameterError("--preset is empty", "--preset")
    _need_mujoco("export")
    export_mjcf(
        args.robot,
        joints=joints_arg(args.joints),
        controller=args.controller,
        preset=preset,
        design=args.design,
        dynamics=args.dynamics,
        model=args.model,
        control_rate=args.control_rate,
        timestep=args.timestep,
        reference=args.reference,
        q0=q0,
        q1=q1,
        obstacles=obstacles,
        floor=args.floor,
        gravity=not args.no_gravity,
        prune=not args.no_prune,
        path=args.out,
        **({} if args.sampling_aware is None else {"sampling_aware": args.sampling_aware}),
    )
    print(args.out)
    return 0


def _need_mujoco(command: str) -> None:
    try:
        import mujoco  # noqa: F401
    except ImportError:
        raise ParameterError(
            f"varistiff mujoco {command} needs the mujoco package: pip install "
            "'varistiff[mujoco]'",
            "mujoco",
        ) from None


def _duration(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ParameterError(f"--duration = {text!r} is not a number (s)", "--duration") from None
    if not (math.isfinite(value) and value >= MIN_CONTACT_DURATION):
        raise ParameterError(
            f"--duration = {text} must be a finite number >= {MIN_CONTACT_DURATION} s (the box "
            "is hit at about 0.74 s, the impulse is taken over the 0.3 s after)",
            "--duration",
        )
    return value


def _contact(args: argparse.Namespace) -> int:
    sc = contact.scenario(args.robot)
    duration = _duration(args.duration)
    joints = sc.joint if args.joints is None else joints_arg(args.joints)
    robot(sc.robot, joints=joints)  # an unknown joint or a wrong count: one line, exit 2
    presets = _floats("--presets", args.presets)
    if presets is not None and not all(0.0 <= p <= 1.0 for p in presets):
        raise ParameterError(
            f"--presets = {args.presets!r}: every preset must be in [0, 1] (1 = stiffest)",
            "--presets",
        )
    observer = _observer(args)
    if observer is not None:
        observer.core_threshold(robot(sc.robot, joints=joints).n)  # one per joint
    _need_mujoco("contact")
    if args.out is not None:
        Path(args.out).mkdir(parents=True, exist_ok=True)
    report = contact.run(
        cases=contact.default_cases(sc.robot, presets),
        joint=joints,
        out=args.out,
        duration=duration,
        robot_name=sc.robot,
        observer=observer,
        reaction=args.reaction,
    )
    if args.json:
        print(dumps(report))
        return 0
    label = joints if isinstance(joints, str) else ",".join(joints)
    print(f"{sc.robot} through a box ({label}, {duration:g} s):")
    head = ("controller", "preset", "peak N", "impulse N s", "pushing N", "E after J")
    head += ("max err rad",)
    if observer is not None:
        head += ("detect delay ms", "r error N m")
    print("  ".join(f"{h:>14s}" for h in head))
    for case in report["cases"]:
        row: tuple[str, ...] = (
            case["controller"],
            f"{case['preset']:g}",
            f"{case['peak_force']:.1f}",
            f"{case['impulse']:.3g}",
            f"{case['pushing_force']:.3g}",
            f"{case['energy_after']:.3g}",
            f"{case['max_link_error']:.3g}",
        )
        col = case.get("collision")
        if col is not None:
            delay = col["delay"]
            row += (
                "none" if delay is None else f"{1e3 * delay:.1f}",
                f"{max(col['residual_error']):.3g}",
            )
        print("  ".join(f"{v:>14s}" for v in row))
    if args.out is not None:
        print(f"wrote {Path(args.out) / 'contact.json'}, {Path(args.out) / 'contact.png'}")
        print(f"frame: {report['frame']}")
    return 0

"""``varistiff mujoco plugin-path`` (the plugin's shared library, for
``mujoco.mj_loadPluginLibrary`` or MuJoCo's ``simulate --plugin``) and ``varistiff mujoco
export --robot NAME|PATH --out model.xml [...]`` (an MJCF of the robot with a varistiff
actuator on every joint; docs/mujoco.md)."""

from __future__ import annotations

import argparse

from varistiff.errors import ParameterError
from varistiff.mujoco import export_mjcf, parse_obstacle, plugin_path

from .simulate_robot_cmd import _floats, joints_arg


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
    e.add_argument("--design", default="paper", choices=("paper", "robust"))
    e.add_argument("--preset", default="1", help="preset fraction(s) a or a,b,... (1 stiffest)")
    e.add_argument("--control-rate", type=float, default=1000.0, help="Hz (default 1000)")
    e.add_argument("--timestep", type=float, default=1e-4, help="MuJoCo's RK4 step (s)")
    e.add_argument(
        "--reference",
        default="ctrl",
        choices=("ctrl", "step", "hold"),
        help="q_d from data.ctrl (default), a smooth step to --q1 from 0.5 s, or hold",
    )
    e.add_argument("--q1", help="target of --reference step, a or a,b,... (rad)")
    e.add_argument(
        "--obstacle",
        action="append",
        default=[],
        help="box:x,y,z:sx,sy,sz, a fixed box (centre, edge lengths; m); repeatable",
    )
    e.add_argument("--floor", action="store_true", help="add a floor plane at z = -2 m")
    e.add_argument("--no-gravity", action="store_true", help="gravity off")
    e.add_argument("--out", required=True, help="the MJCF file to write")
    e.set_defaults(func=_export)


def _plugin_path(args: argparse.Namespace) -> int:
    print(plugin_path())
    return 0


def _export(args: argparse.Namespace) -> int:
    obstacles = [parse_obstacle(t) for t in args.obstacle]
    preset = _floats("--preset", args.preset)
    q1 = _floats("--q1", args.q1)
    if preset is None:
        raise ParameterError("--preset is empty", "--preset")
    try:
        import mujoco  # noqa: F401
    except ImportError:
        raise ParameterError(
            "varistiff mujoco export needs the mujoco package: pip install 'varistiff[mujoco]'",
            "mujoco",
        ) from None
    export_mjcf(
        args.robot,
        joints=joints_arg(args.joints),
        controller=args.controller,
        preset=preset,
        design=args.design,
        control_rate=args.control_rate,
        timestep=args.timestep,
        reference=args.reference,
        q1=q1,
        obstacles=obstacles,
        floor=args.floor,
        gravity=not args.no_gravity,
        path=args.out,
    )
    print(args.out)
    return 0

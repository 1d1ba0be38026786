"""``varistiff simulate``: one run, written as trajectory.csv, summary.json and plots.

Long runs (docs/reliability.md): ``--log-rate`` decimates the log, ``--stream`` writes it as
the run goes (bounded memory; metrics computed on the fly), ``--memory-limit`` sets the
memory check, ``--quiet`` hides the progress bar. Ctrl-C writes the partial outputs
(``"partial": true`` in summary.json) and exits 130.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from varistiff import _core
from varistiff.errors import ParameterError, SimulationError
from varistiff.model.config import defaults
from varistiff.model.joints import joint as resolve_joint
from varistiff.model.scenario import Hold, Ramp, Step
from varistiff.optimal.commands import read, replay
from varistiff.results import metrics
from varistiff.results.decimate import envelope_indices
from varistiff.results.joint import SimulationResult
from varistiff.results.plots import save
from varistiff.sim.joint import CONTROLLERS, ControllerSpec
from varistiff.sim.log_stream import open_log
from varistiff.sim.long_run import log_every_for, log_samples, parse_bytes
from varistiff.sim.robot import one_link_robot
from varistiff.sim.stream_metrics import RunningMetrics
from varistiff.sim.testbed import TestBed

from . import simulate_robot_cmd
from ._common import dumps, finite_float, fraction
from .simulate_run import RunCase, execute, write_trajectory


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    p = sub.add_parser("simulate", help="simulate a joint and write trajectory, summary, plots")
    p.add_argument("--joint", help="built-in joint name or joint file (.toml); or --robot")
    p.add_argument(
        "--preset",
        type=fraction,
        default=1.0,
        help="stiffness preset, fraction 0..1 of the sigma range (1 = stiffest)",
    )
    p.add_argument("--reference", choices=("hold", "step", "ramp"), default="step")
    p.add_argument(
        "--amplitude",
        type=finite_float("--amplitude"),
        default=0.5,
        help="step size (rad) or ramp rate (rad/s)",
    )
    _add_run_arguments(p)
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--no-plot", action="store_true", help="skip the plots")
    simulate_robot_cmd.add_arguments(p)
    _add_long_run_arguments(p)
    p.set_defaults(func=_run)


def _add_run_arguments(p: argparse.ArgumentParser) -> None:
    """The run's options: duration, controller, model, rates, integrator, design, commands."""
    cfg = defaults("config")
    p.add_argument(
        "--duration", type=finite_float("--duration"), default=cfg["duration"], help="s"
    )
    p.add_argument(
        "--controller",
        choices=(*CONTROLLERS, "modal"),
        default=None,
        help="default: the core's (state-feedback for a joint, modal for a robot); modal: "
        "robots only (--robot)",
    )
    p.add_argument(
        "--model", choices=("reduced", "full"), default=defaults("plant")["model"]
    )
    p.add_argument(
        "--control-rate", type=finite_float("--control-rate"), default=1.0 / cfg["control_dt"]
    )
    p.add_argument(
        "--physics-rate", type=finite_float("--physics-rate"), default=1.0 / cfg["physics_dt"]
    )
    p.add_argument(
        "--integrator",
        choices=("rk4", "semi-implicit", "adaptive"),
        default=cfg["integrator"],
        help="physics integrator (adaptive: error-controlled Dormand-Prince 5(4) with "
        "--rtol, --atol; it lands on every control tick and locates end-stop contacts)",
    )
    p.add_argument(
        "--rtol",
        type=finite_float("--rtol"),
        default=cfg["rtol"],
        help="relative tolerance of --integrator adaptive (in [1e-13, 0.1])",
    )
    p.add_argument(
        "--atol",
        type=finite_float("--atol"),
        default=cfg["atol"],
        help="absolute tolerance of --integrator adaptive (rad, rad/s, J; in [1e-15, 1])",
    )
    p.add_argument(
        "--design",
        choices=("robust", "paper"),
        default=None,
        help="design of --controller state-feedback (default: the core's, robust; paper: "
        "the paper's (14) as published, what the C ABI runs)",
    )
    p.add_argument(
        "--commands",
        default=None,
        help="with --controller none: play this command file (t, tau_m, sigma_d[, sigma]; "
        "e.g. optimize throw's commands.csv) open loop; the table sets the control rate and "
        "the duration",
    )


def _add_long_run_arguments(p: argparse.ArgumentParser) -> None:
    """Long runs and the test bed: log rate, streaming, format, memory limit, quiet."""
    p.add_argument(
        "--log-rate",
        type=finite_float("--log-rate"),
        default=None,
        help="samples per second in the log (Hz, dividing the control rate; default: all)",
    )
    p.add_argument(
        "--stream",
        action="store_true",
        help="write the trajectory while the run goes (bounded memory, any duration)",
    )
    p.add_argument(
        "--format",
        choices=("csv", "parquet"),
        default="csv",
        help="trajectory file format (parquet needs pyarrow)",
    )
    p.add_argument(
        "--memory-limit",
        default=None,
        help="largest log in memory, bytes or 512M/2G/inf (default: env "
        "VARISTIFF_MEMORY_LIMIT, else half the available memory)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--testbed",
        action="store_true",
        help="run on the test-bed plant (encoders, noise, delay, friction, model mismatch, "
        "full model; docs/reproduce.md); the joint is the controller's nominal model",
    )
    p.add_argument(
        "--testbed-seed", type=int, default=0, help="seed of the test bed (with --testbed)"
    )


def _run_commands(args: argparse.Namespace) -> int:
    """``--commands FILE``: the command table played open loop (varistiff.optimal.commands)."""
    if args.controller != "none":
        raise ParameterError(
            f"--commands plays a command table open loop: it needs --controller none, not "
            f"{args.controller}", "--controller")
    if args.testbed or args.stream:
        raise ParameterError("--commands takes neither --testbed nor --stream", "--commands")
    read(args.commands)  # a malformed file: exit 2 before anything is written
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    j = resolve_joint(args.joint)
    error = None
    try:
        result = replay(j, args.commands, model=args.model, physics_rate=args.physics_rate)
    except SimulationError as exc:
        result, error = exc.partial, exc
    traj = out_dir / f"trajectory.{'parquet' if args.format == 'parquet' else 'csv'}"
    write_trajectory(result, traj, args.format)
    final = {k: float(result[k][-1]) for k in ("t", "theta", "q", "sigma", "dtheta", "dq")}
    summary = {
        "parameters": result.params,
        "completed": result.completed,
        "error": result.error,
        "commands": str(args.commands),
        "final": final,
        "trajectory": {"path": str(traj), "streamed": False},
    }
    (out_dir / "summary.json").write_text(dumps(summary) + "\n")
    if not args.no_plot and result.n_samples:
        save(_for_plot(result).plot(title=f"{args.joint}, commands {Path(args.commands).name}"),
             str(out_dir / "trajectory"))
    if error is not None:
        raise error
    print(json.dumps({"out": str(out_dir), "final": final}, default=str))
    return 0


def _reference(args):
    # the core's default step and ramp timing (the C ABI's vst_reference_default)
    if args.reference == "hold":
        return Hold(0.0), None
    if args.reference == "ramp":
        d = defaults("reference", "ramp")
        return Ramp(0.0, args.amplitude, d["t0"], d["duration"]), d["t0"] + d["duration"]
    d = defaults("reference", "step")
    return Step(0.0, args.amplitude, d["t0"], d["duration"]), d["t0"] + d["duration"]


def summary_metrics(result, t_move_end: float | None, step: float | None) -> dict[str, float]:
    """The metrics of docs/metrics.md for one run (shared with the sweep's rows)."""
    return metrics.run_summary(result, t_move_end, step)


def _run_one_link(args: argparse.Namespace) -> int:
    """``--joint J --observer``: the joint as the one-link robot (no gravity), whose URDF
    is written to the output directory, run as ``--robot`` (the observer is the robot's)."""
    if args.commands is not None or args.testbed:
        raise ParameterError("--observer runs the joint as the one-link robot: without "
                             "--commands or --testbed", "--observer")  # fmt: skip
    joint = resolve_joint(args.joint)
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    args.robot = str(out_dir / "one_link.urdf")
    one_link_robot(joint, args.robot)
    args.joints = args.joint
    return execute(args, simulate_robot_cmd.robot_case(args))


def _run(args: argparse.Namespace) -> int:
    """One path for a joint and a robot (:mod:`.simulate_run`): each builds its case from
    the options that describe its scenario; the commands' open-loop tables differ in
    their files (a joint's and a robot's columns)."""
    if args.robot is None and args.joint is None:
        raise ParameterError("simulate needs --joint NAME or --robot NAME|PATH", "--joint")
    _core.check_tolerance(args.rtol, args.atol)
    if args.memory_limit is not None:
        parse_bytes(args.memory_limit, "--memory-limit")
    if args.robot is not None:
        if args.testbed:
            raise ParameterError("--testbed is for a single joint (--joint), not --robot",
                                 "--testbed")  # fmt: skip
        if args.commands is not None:
            return simulate_robot_cmd.run_commands(args)
        return execute(args, simulate_robot_cmd.robot_case(args))
    if getattr(args, "observer", False):
        return _run_one_link(args)  # no --controller: the robots' default
    if getattr(args, "wall", None) is not None:
        raise ParameterError("--wall is for --robot, or --joint with --observer (the one-link "
                             "robot)", "--wall")  # fmt: skip
    if args.controller is None:
        args.controller = defaults("controller")["kind"]
    if args.controller == "modal":
        raise ParameterError(
            "--controller modal designs coupled gains for a robot: use it with --robot",
            "--controller",
        )
    j = resolve_joint(args.joint)  # a bad name or joint file: exit 2 before anything is written
    if args.commands is not None:
        return _run_commands(args)
    return execute(args, _joint_case(args, j))


def _joint_case(args: argparse.Namespace, j) -> RunCase:
    """A joint's run: the reference of ``--reference``/``--amplitude``, the test bed, the
    design; metrics from the log, or on the fly when streamed."""
    reference, t_move = _reference(args)
    step = args.amplitude if args.reference == "step" else None
    kw: dict = dict(preset=args.preset, reference=reference, integrator=args.integrator)
    if args.testbed:
        kw["testbed"] = TestBed(seed=args.testbed_seed)
    controller = args.controller
    if args.design is not None:
        controller = ControllerSpec(kind=args.controller, design=args.design)

    def stream(traj: Path):
        writer = open_log(traj, args.format)
        running = _running_metrics(args, t_move, step)

        def sink(seg):
            writer.write(seg)
            running.update(seg)

        def close(result):
            writer.close()
            return running.result(), writer.samples

        return sink, close

    def extra(result) -> dict:
        if not args.stream:
            return {}
        return {"metrics_note": "streamed: achieved_damping is approximate "
                                "(docs/reliability.md)"}  # fmt: skip

    return RunCase(
        system=j,
        controller=controller,
        kwargs=kw,
        title=f"{args.joint}, {args.controller}, preset {args.preset:g}",
        metrics=lambda result: summary_metrics(result, t_move, step),
        stream=stream,
        plot=lambda result, title: _for_plot(result).plot(title=title),
        extra=extra,
    )


#: Signals drawn by ``SimulationResult.plot`` (the decimation keeps their extremes).
PLOT_SIGNALS = ("theta", "q", "q_d", "dtheta", "dq", "tau", "k_phi")


def _for_plot(result):
    """The result, or its min/max envelope when it is long (plots stay fast and still show
    every spike; see varistiff.results.decimate)."""
    idx = envelope_indices([result[c] for c in PLOT_SIGNALS])
    if len(idx) == result.n_samples:
        return result
    return SimulationResult({c: result[c][idx] for c in result}, result.params, result.error)


def _running_metrics(args, t_move, step):
    j = resolve_joint(args.joint)
    k = log_every_for(args.log_rate, args.control_rate, 1)
    n = log_samples(args.duration, args.control_rate, k) or 0
    return RunningMetrics(
        t_move, step, args.amplitude if step is not None else 0.0, n, j.J_theta, j.J_q
    )

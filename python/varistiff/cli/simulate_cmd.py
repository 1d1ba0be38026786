"""``varistiff simulate``: one run, written as trajectory.csv, summary.json and plots."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from varistiff import metrics
from varistiff.config import defaults
from varistiff.errors import ParameterError, SimulationError
from varistiff.progress import run_with_progress
from varistiff.scenario import Hold, Ramp, Step
from varistiff.simulation import CONTROLLERS, simulate

from . import simulate_robot_cmd
from ._common import dumps, finite_float, fraction


def add_parser(sub: argparse._SubParsersAction) -> None:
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
    cfg = defaults("config")
    p.add_argument(
        "--duration", type=finite_float("--duration"), default=cfg["duration"], help="s"
    )
    p.add_argument(
        "--controller",
        choices=(*CONTROLLERS, "modal"),
        default="state-feedback",
        help="modal: robots only (--robot)",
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
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--no-plot", action="store_true", help="skip the plots")
    simulate_robot_cmd.add_arguments(p)
    p.set_defaults(func=_run)


def _reference(args):
    if args.reference == "hold":
        return Hold(0.0), None
    if args.reference == "ramp":
        return Ramp(0.0, args.amplitude, 0.5, 1.0), 0.5 + 1.0
    return Step(0.0, args.amplitude, 0.5, 0.5), 1.0


def summary_metrics(result, t_move_end: float | None, step: float | None) -> dict[str, float]:
    """The metrics of docs/metrics.md for one run."""
    t_end = float(result["t"][-1]) if result.n_samples else 0.0
    out = {
        "stiffness_variation": metrics.stiffness_variation(result),
        "bounds_active_fraction": metrics.bounds_active_fraction(result),
        "achieved_damping": metrics.mean_achieved_damping(
            result, result.params["J_theta"], result.params["J_q"]
        ),
        "E_diss_final": float(result["E_diss"][-1]) if result.n_samples else float("nan"),
    }
    if t_move_end is not None and t_end > t_move_end:
        q_final = float(result["q_d"][-1])
        out["residual_rms"] = metrics.residual_link_oscillation(result, t_end - 1.0)
        if step is not None:
            out["settling_time"] = metrics.settling_time(result, t_move_end, q_final, step)
            out["overshoot"] = metrics.overshoot(result, t_move_end, 0.0, q_final)
    return out


def _run(args: argparse.Namespace) -> int:
    if args.robot is not None:
        return simulate_robot_cmd.run_robot(args)
    if args.joint is None:
        raise ParameterError("simulate needs --joint NAME or --robot NAME|PATH", "--joint")
    if args.controller == "modal":
        raise ParameterError(
            "--controller modal designs coupled gains for a robot: use it with --robot",
            "--controller",
        )
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    reference, t_move = _reference(args)
    step = args.amplitude if args.reference == "step" else None
    error = None

    def run():
        return simulate(
            args.joint,
            args.controller,
            preset=args.preset,
            reference=reference,
            duration=args.duration,
            model=args.model,
            control_rate=args.control_rate,
            physics_rate=args.physics_rate,
        )

    try:
        result = run_with_progress(f"simulating {args.joint} for {args.duration:g} s", run)
    except SimulationError as exc:  # keep what was computed, then report
        result, error = exc.partial, exc
    result.to_csv(out_dir / "trajectory.csv")
    summary = {
        "parameters": result.params,
        "completed": result.completed,
        "error": result.error,
        "metrics": summary_metrics(result, t_move, step),
    }
    (out_dir / "summary.json").write_text(dumps(summary) + "\n")
    if not args.no_plot and result.n_samples:
        from varistiff.plots import save

        save(
            result.plot(title=f"{args.joint}, {args.controller}, preset {args.preset:g}"),
            str(out_dir / "trajectory"),
        )
    if error is not None:
        raise error
    print(json.dumps({"out": str(out_dir), **summary["metrics"]}, default=str))
    return 0

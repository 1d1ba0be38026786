"""``varistiff robustness --joint NAME | --robot NAME|PATH --cases N [--seed S]
[--preset P] [--scenario step|impact|collision] [--design robust|paper|both]
[--reactions LIST] [--errors testbed|robustness] [--contact pulse|wall] [--band LOW:HIGH]
[--workers N | --scheduler ADDR]
[--json] [--plot FILE] [--out DIR] [--quiet]``.
A joint's cases and a robot's run through the sweep engine on one code path (the
robustness study kind, :mod:`varistiff.sweep.robustness_kind`; the physics of a case are
``varistiff.studies.robustness``'s or ``varistiff.studies.robot_robustness``'s): in this process by
default, on Dask with ``--workers`` or ``--scheduler``. ``--out DIR`` writes
DIR/summary.json and DIR/cases.parquet (one row per case, the columns of ``varistiff
sweep``'s). ``--scenario collision`` is the collision study of docs/safety.md
(:mod:`varistiff.studies.collision`): one controller (motor PD), its case axis the
reactions (``--reactions``, default all; cases.parquet's ``controller`` column), its
model errors a drawn test bench per case or (``--errors robustness``) the other
scenarios' draws, its contact a torque pulse or (``--contact wall``) a wall in the move's
way, its observer with ``--band`` band-passed.
Ctrl-C prints the study over the cases that finished (marked partial; also in
DIR/summary.json and DIR/cases.parquet with ``--out``) and exits 130."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rich.console import Console
from rich.table import Table

from varistiff.errors import ParameterError, SimulationInterrupted, VaristiffError
from varistiff.files.joint_file import looks_like_path
from varistiff.model.joints import builtin_joints
from varistiff.model.observer import REACTIONS, Observer
from varistiff.results.plots import _mpl
from varistiff.studies import robot_robustness, robustness
from varistiff.sweep.robustness_kind import (
    COLLISION_CONTACTS,
    COLLISION_ERRORS,
    SCENARIOS,
    check_reactions,
)

from ._common import band, bounded_int, dumps, fraction
from .sweep_cmd import _Bar

#: The statistics per controller that --json prints (those the study has).
_KEYS = (
    "stable_fraction",
    "settling_time_median",
    "settled_fraction",
    "residual_rms_median",
    "static_error_median",
    "energy_decay_median",
    "faster_than_pd_fraction",
)


def _seed(text: str) -> int:
    return bounded_int("seed", 0, robustness.SEED_MAX)(text)


_cases = bounded_int("cases", 1, 100000)
_workers = bounded_int("workers", 1, 1024)


def _dask_options(args: argparse.Namespace) -> dict:
    """``workers`` / ``scheduler`` of the study (both None: in this process), checked."""
    if args.workers is None and args.scheduler is None:
        return {}
    if args.workers is not None and args.scheduler is not None:
        raise ParameterError("give --workers or --scheduler, not both", "--scheduler")
    if args.scheduler is not None and not args.scheduler.strip():
        raise ParameterError("--scheduler is empty: give tcp://HOST:PORT", "--scheduler")
    try:
        import distributed  # noqa: F401
    except ImportError as exc:
        raise VaristiffError(
            f"--workers and --scheduler need dask.distributed ({exc}): "
            "pip install 'varistiff[sweep]'"
        ) from None
    return {"workers": args.workers, "scheduler": args.scheduler}


def _case_bar(args: argparse.Namespace, dask: dict, label: str):
    """On Dask, the sweep's bar of cases (rate, ETA) on a terminal; in this process the
    study's own bar of simulated time (None here)."""
    import contextlib

    if not dask:
        return contextlib.nullcontext()
    return _Bar(f"robustness {label}", not args.quiet and sys.stderr.isatty())


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    p = sub.add_parser("robustness", help="Monte-Carlo robustness study under model errors")
    p.add_argument("--joint", default=None, help="built-in joint name or joint file (.toml)")
    p.add_argument(
        "--robot",
        default=None,
        help="instead of --joint: a built-in robot (planar_2r, arm7), URDF or robot file; "
        "compares the robot controllers (varistiff.studies.robot_robustness)",
    )
    p.add_argument("--cases", type=_cases, default=50, help="number of drawn cases")
    p.add_argument("--seed", type=_seed, default=0, help="random seed, 0 .. 2^32 - 1")
    p.add_argument("--preset", type=fraction, default=0.5, help="stiffness preset fraction, 0 .. 1")
    p.add_argument(
        "--scenario",
        choices=SCENARIOS,
        default="step",
        help="settle-then-step, a hard impact on the link at rest (adds energy decay), or "
        "the collision study (docs/safety.md: detection, false positives, reactions)",
    )
    p.add_argument(
        "--reactions",
        default=None,
        help="with --scenario collision: the reactions compared, comma-separated, of "
        + ", ".join(REACTIONS)
        + " (default: all)",
    )
    p.add_argument(
        "--errors",
        choices=COLLISION_ERRORS,
        default=None,
        help="with --scenario collision: the model errors, a drawn test bench per case "
        "(default) or the other scenarios' drawn errors",
    )
    p.add_argument(
        "--contact",
        choices=COLLISION_CONTACTS,
        default=None,
        help="with --scenario collision: a torque pulse during the move (default) or a wall "
        "in the move's way (the clamping contact; its amplitude axis is the wall's stiffness)",
    )
    p.add_argument(
        "--band",
        default=None,
        metavar="LOW:HIGH",
        help="with --scenario collision: the observer's band-pass on the residual (Hz; LOW >= "
        "0, HIGH > LOW or inf; default none)",
    )
    p.add_argument(
        "--design",
        choices=("robust", "paper", "both"),
        default=None,
        help="design of state-feedback (default: the core's, robust; both: the paper's "
        "design added as state-feedback-paper)",
    )
    p.add_argument(
        "--workers",
        type=_workers,
        default=None,
        help="run on a Dask LocalCluster of N worker processes (default: in this process)",
    )
    p.add_argument("--scheduler", default=None, help="run on the Dask cluster at tcp://HOST:PORT")
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.add_argument("--plot", default=None, help="write a box plot of settling times (PNG)")
    p.add_argument(
        "--out",
        default=None,
        help="also write DIR/summary.json and DIR/cases.parquet (one row per case)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)


def _system(args: argparse.Namespace):
    """(the study function, its label) of ``--joint`` or ``--robot``, checked."""
    if args.robot is None and args.joint is None:
        raise ParameterError("one of --joint or --robot is required", "joint")
    if args.robot is not None and args.joint is not None:
        raise ParameterError("--joint and --robot exclude each other: give one", "robot")
    if args.robot is not None:
        if args.plot is not None:
            raise ParameterError("--plot is not available with --robot", "plot")
        return robot_robustness, args.robot
    if args.joint not in builtin_joints() and not looks_like_path(args.joint):
        raise ParameterError(
            f"joint = {args.joint!r} is unknown: valid names are {', '.join(builtin_joints())}",
            "joint",
        )
    return robustness, args.joint


def _collision_options(args: argparse.Namespace) -> dict:
    """The study's ``controllers`` and ``reactions`` for the scenario, checked."""
    if args.scenario != "collision":
        for flag in ("reactions", "errors", "contact", "band"):
            if getattr(args, flag) is not None:
                raise ParameterError(f"--{flag} is for --scenario collision only", f"--{flag}")
        return {}
    if args.design is not None:
        raise ParameterError(
            "--design is not used by --scenario collision (it runs motor PD)", "--design"
        )
    if args.plot is not None:
        raise ParameterError("--plot is not available with --scenario collision", "--plot")
    reactions = None
    if args.reactions is not None:
        reactions = check_reactions([r.strip() for r in args.reactions.split(",")])
    pass_band = band(args.band)
    if pass_band is not None:
        pass_band = Observer(band=pass_band).band  # checked as the observer checks it
    return {"controllers": None, "reactions": reactions, "errors": args.errors,
            "contact": args.contact, "band": pass_band}  # fmt: skip


def _run(args: argparse.Namespace) -> int:
    physics, label = _system(args)
    collision = _collision_options(args)
    dask = _dask_options(args)
    out_dir = None
    if args.out is not None:
        out_dir = Path(args.out)
        out_dir.mkdir(parents=True, exist_ok=True)
    try:
        with _case_bar(args, dask, label) as bar:
            res = physics.study(
                label,
                args.cases,
                args.seed,
                progress=bar if bar is not None else (False if args.quiet else None),
                preset=args.preset,
                scenario=args.scenario,
                cases_file=None if out_dir is None else out_dir / "cases.parquet",
                **({"controllers": physics.design_controllers(args.design)} | collision),
                **dask,
            )
        partial = False
    except SimulationInterrupted as exc:
        res, partial = exc.result, True
    except OSError as exc:  # e.g. a scheduler that does not answer
        if args.scheduler is None:
            raise
        raise ParameterError(f"--scheduler {args.scheduler}: {exc}", "--scheduler") from None
    if args.plot:
        _plot(res, args.plot)
    if out_dir is not None:
        (out_dir / "summary.json").write_text(dumps({"partial": partial, **res}) + "\n")
    _report(args, res, label)
    if partial:
        axis = "reaction" if "reactions" in res and "controllers" not in res else "controller"
        done = min(v["cases_finished"] for v in res[f"{axis}s"].values())
        where = f"; partial outputs in {out_dir}" if out_dir is not None else ""
        print(
            f"varistiff: interrupted after {done} of {args.cases} cases per {axis}{where}",
            file=sys.stderr,
        )
        return 130
    return 0


def _report(args: argparse.Namespace, res, label: str) -> None:
    if args.scenario == "collision":
        if args.json:
            print(dumps(res))
        else:
            print_collision(res, label, args)
        return
    if args.json:
        slim = {
            **res,
            "controllers": {
                k: {m: v[m] for m in _KEYS if m in v} for k, v in res["controllers"].items()
            },
        }
        print(dumps(slim))
        return
    title = (
        f"robustness of {res.get('robot', label)} ({args.scenario}, preset {args.preset}): "
        f"{args.cases} cases, seed {args.seed}"
    )
    if res.get("partial"):
        title += " (partial: interrupted)"
    print_table(title, res["controllers"], res.get("scenario") == "impact")


def _plot(res, path: str) -> None:
    import numpy as np

    plt = _mpl()
    fig, axes = plt.subplots(1, 2, figsize=(3.0 + 1.6 * len(res["controllers"]), 4.0))
    names = list(res["controllers"])
    ts = [np.array(res["controllers"][n]["settling_times"]) for n in names]
    rr = [np.array(res["controllers"][n]["residual_rms"]) for n in names]
    axes[0].boxplot([t[np.isfinite(t)] for t in ts], tick_labels=names)
    axes[0].set_ylabel("2 % settling time (s)")
    axes[1].boxplot([np.maximum(r[np.isfinite(r)], 1e-12) for r in rr], tick_labels=names)
    axes[1].set_yscale("log")
    axes[1].set_ylabel("residual link RMS (rad)")
    for a in axes:
        a.tick_params(axis="x", labelrotation=20)
    where = f", {res['scenario']} at preset {res['preset']}" if "scenario" in res else ""
    fig.suptitle(f"{res['joint']}: {res['cases']} cases with model errors{where}")
    fig.tight_layout()
    try:
        fig.savefig(path, dpi=130)
    except ValueError as exc:  # an unknown file format: bad input, not a bug
        raise ParameterError(f"--plot = {path!r}: {exc}", "--plot") from None
    finally:
        plt.close(fig)


def print_table(title: str, controllers: dict, impact: bool) -> None:
    """The study's statistics per controller as a rich table on stdout (the impact scenario
    adds the energy decay and how often it is 2x faster than motor PD)."""
    table = Table(title=title)
    cols = ["controller", "stable", "settled", "settling median (s)", "residual RMS median"]
    if impact:
        cols += ["energy decay median (s)", "2x faster than PD"]
    for col in cols:
        table.add_column(col)
    for k, v in controllers.items():
        row = [
            k,
            f"{v['stable_fraction']:.0%}",
            f"{v['settled_fraction']:.0%}",
            f"{v['settling_time_median']:.3g}",
            f"{v['residual_rms_median']:.2e}",
        ]
        if impact:
            f = v.get("faster_than_pd_fraction")
            row += [f"{v['energy_decay_median']:.3g}", "-" if f is None else f"{f:.0%}"]
        table.add_row(*row)
    Console().print(table)


def _ms(x) -> str:
    return "-" if x is None else f"{1e3 * x:.1f}"


def print_collision(res, label: str, args: argparse.Namespace) -> None:
    """The collision study's figures as rich tables on stdout: detection per impact
    amplitude, then the reactions."""
    c = res["collision"]
    title = (
        f"collision study of {res.get('robot', label)} (preset {args.preset}): "
        f"{args.cases} draws x {len(res['reactions'])} reactions, seed {args.seed}"
    )
    if res.get("partial"):
        title += " (partial: interrupted)"
    table = Table(title=title)
    wall = c.get("contact") == "wall"
    first = "wall stiffness (N m/rad)" if wall else "impact (N m, 20 ms)"
    for col in (first, "cases", "detected", "delay median (ms)", "worst (ms)"):
        table.add_column(col)
    for v in c["amplitudes"].values():
        table.add_row(
            f"{v['amplitude']:g}",
            str(v["cases"]),
            f"{v['detected_fraction']:.0%}",
            _ms(v["delay_median"]),
            _ms(v["delay_worst"]),
        )
    console = Console()
    console.print(table)
    smallest = c["smallest_detected"]
    fph = c["false_positives_per_hour"]
    console.print(
        f"smallest impact detected in >= 99 %: "
        f"{'none' if smallest is None else f'{smallest:g} ' + ('N m/rad' if wall else 'N m')}"
        "; delay median "
        f"{_ms(c['delay_median'])} ms, worst {_ms(c['delay_worst'])} ms; false positives: "
        f"{c['false_positives']:g} in {c['free_seconds']:.0f} s of collision-free motion "
        f"({'-' if fph is None else f'{fph:.3g}'} per hour)"
    )
    rt = Table(title="after the detection, per reaction (median / worst)")
    for col in ("reaction", "peak spring torque (N m)", "over none's", "link excursion (rad)",
                "path deviation (rad)", "clamp torque (N m)", "over none's"):  # fmt: skip
        rt.add_column(col)

    def pair(v, key: str, f: str) -> str:
        med, worst = v[f"{key}_median"], v[f"{key}_worst"]
        return "-" if med is None else f"{med:{f}} / {worst:{f}}"

    for name, v in res["reactions"].items():
        ratio = v.get("peak_spring_torque_over_none_median")
        rt.add_row(
            name,
            pair(v, "peak_spring_torque", ".3g"),
            "-" if ratio is None else f"{ratio:.2f}",
            pair(v, "link_excursion", ".3f"),
            pair(v, "path_deviation", ".3f"),
            pair(v, "clamp_torque", ".3g"),
            "-" if v.get("clamp_torque_over_none_median") is None
            else f"{v['clamp_torque_over_none_median']:.2f}",
        )
    console.print(rt)

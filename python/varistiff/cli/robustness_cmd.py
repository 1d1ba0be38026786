"""``varistiff robustness --joint NAME --cases N [--seed S] [--json] [--plot FILE]``."""

from __future__ import annotations

import argparse

from rich.console import Console
from rich.table import Table

from varistiff.errors import ParameterError

from ._common import dumps


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"cases = {text!r} is not an integer") from None
    if not 1 <= value <= 100000:
        raise argparse.ArgumentTypeError(f"cases = {value} is outside the valid range [1, 100000]")
    return value


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("robustness", help="Monte-Carlo robustness study under model errors")
    p.add_argument("--joint", required=True, help="built-in joint name or joint file (.toml)")
    p.add_argument("--cases", type=_positive_int, default=50, help="number of drawn cases")
    p.add_argument("--seed", type=int, default=0, help="random seed")
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.add_argument("--plot", default=None, help="write a box plot of settling times (PNG)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from varistiff.joint_file import looks_like_path
    from varistiff.joints import builtin_joints
    from varistiff.progress import run_with_progress
    from varistiff.robustness import study

    if args.joint not in builtin_joints() and not looks_like_path(args.joint):
        raise ParameterError(
            f"joint = {args.joint!r} is unknown: valid names are {', '.join(builtin_joints())}",
            "joint",
        )
    res = run_with_progress(
        f"{args.cases} cases x 3 controllers", lambda: study(args.joint, args.cases, args.seed)
    )
    if args.plot:
        _plot(res, args.plot)
    if args.json:
        slim = {
            **res,
            "controllers": {
                k: {
                    m: v[m]
                    for m in (
                        "stable_fraction",
                        "settling_time_median",
                        "settled_fraction",
                        "residual_rms_median",
                    )
                }
                for k, v in res["controllers"].items()
            },
        }
        print(dumps(slim))
        return 0
    table = Table(title=f"robustness of {args.joint}: {args.cases} cases, seed {args.seed}")
    for col in ("controller", "stable", "settled", "settling median (s)", "residual RMS median"):
        table.add_column(col)
    for k, v in res["controllers"].items():
        table.add_row(
            k,
            f"{v['stable_fraction']:.0%}",
            f"{v['settled_fraction']:.0%}",
            f"{v['settling_time_median']:.3g}",
            f"{v['residual_rms_median']:.2e}",
        )
    Console().print(table)
    return 0


def _plot(res, path: str) -> None:
    import numpy as np

    from varistiff.plots import _mpl

    plt = _mpl()
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    names = list(res["controllers"])
    ts = [np.array(res["controllers"][n]["settling_times"]) for n in names]
    rr = [np.array(res["controllers"][n]["residual_rms"]) for n in names]
    axes[0].boxplot([t[np.isfinite(t)] for t in ts], tick_labels=names)
    axes[0].set_ylabel("2 % settling time (s)")
    axes[1].boxplot([np.maximum(r[np.isfinite(r)], 1e-12) for r in rr], tick_labels=names)
    axes[1].set_yscale("log")
    axes[1].set_ylabel("residual link RMS (rad)")
    fig.suptitle(f"{res['joint']}: {res['cases']} cases with model errors")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)

"""The robustness study (:mod:`varistiff.robustness`, docs/robustness.md) as a study kind:
the one code path of its cases, for ``varistiff robustness`` (in this process or on Dask)
and ``varistiff sweep`` alike.

Its cases are the Monte-Carlo draws times the controllers: case id = controller index x
draws + draw index. Each case is built by :func:`varistiff.robustness.case_run` and
measured by robustness.py's own metrics, in any scenario (step, impact), at any preset,
for any controllers (the command's state-feedback, pd, fixed-gain, and the paper's design
beside or instead of the robust one) and error sources. :func:`summary` turns the rows
into the command's per-controller statistics.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

from varistiff import robustness as R
from varistiff.errors import SimulationInterrupted, VaristiffError

#: Metrics of every robustness case; the impact scenario adds ``energy_decay``.
METRICS = ("stable", "settling_time", "residual_rms")


@dataclass(frozen=True)
class Options:
    """What a robustness study runs: ``scenario`` ("step" or "impact"), ``preset``
    (fraction of the sigma range, [0, 1]), ``controllers`` ((name, kind or dict of
    :class:`~varistiff.ControllerSpec` fields) pairs, in order), ``sources`` (the error
    sources left on, :data:`varistiff.robustness.SOURCES`; None: all)."""

    scenario: str = "step"
    preset: float = R.PRESET
    controllers: tuple[tuple[str, Any], ...] = tuple(R.CONTROLLERS.items())
    sources: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        # one form per controller (a table with its kind), so that a study file written
        # from these options reads back equal, in the same order
        ctrls = tuple(
            (name, {"kind": spec} if isinstance(spec, str) else dict(spec))
            for name, spec in self.controllers
        )
        object.__setattr__(self, "controllers", ctrls)

    @property
    def names(self) -> list[str]:
        """The controllers' names (the ``controller`` column), in case-id order."""
        return [n for n, _ in self.controllers]

    @property
    def metrics(self) -> tuple[str, ...]:
        """The metric columns of its cases."""
        return (*METRICS, "energy_decay") if self.scenario == "impact" else METRICS

    def case_seconds(self) -> float:
        """The simulated duration of one case (s)."""
        return R.IMPACT_DURATION if self.scenario == "impact" else R.DURATION

    def to_dict(self) -> dict[str, Any]:
        """The [robustness] table of a study file."""
        out: dict[str, Any] = {"scenario": self.scenario, "preset": self.preset}
        if self.sources is not None:
            out["sources"] = list(self.sources)
        out["controllers"] = dict(self.controllers)
        return out


@functools.lru_cache(maxsize=8)
def _draws(n: int, seed: int, sources: tuple[str, ...] | None) -> list:
    return [R.restrict(c, sources) for c in R.draw_cases(n, seed)]


def run_order(study, ids) -> list[int]:
    """``ids`` in the order to run them: draw by draw, every controller of a draw
    together, so that an interrupted study compares the controllers on the same draws."""
    return sorted(ids, key=lambda i: (i % study.draws, i // study.draws))


def run_robustness_chunk(study, case_ids, make_row, fail, trajectory, control=None):
    """Rows (and trajectories) of robustness cases ``case_ids``: one ``simulate_batch``.
    Ctrl-C (or ``control.cancel()``) raises :class:`~varistiff.sweep.run.ChunkInterrupted`
    with the rows of the cases that finished."""
    from varistiff.simulation import simulate_batch
    from varistiff.sweep.run import ChunkInterrupted, _joint_of

    opts: Options = study.robustness
    nominal = _joint_of(study.joint_tables)
    draws = _draws(study.draws, study.seed, opts.sources)
    ctrls = dict(opts.controllers)
    cases = [study.case(i) for i in case_ids]
    rows = [make_row(study, c) for c in cases]
    entries = [
        R.case_run(
            nominal, draws[c.values["draw"]], ctrls[c.values["controller"]],
            preset=opts.preset, scenario=opts.scenario,
        )
        for c in cases
    ]
    trajectories: dict[int, bytes] = {}
    stopped = None
    try:
        results = simulate_batch(entries, raise_on_error=False, progress=False, control=control)
    except SimulationInterrupted as exc:
        results, stopped = exc.result, exc
    except VaristiffError as exc:
        return [fail(r, exc) for r in rows], trajectories
    measure = R.impact_metrics if opts.scenario == "impact" else R._metrics
    done = []
    for row, r in zip(rows, results, strict=True):
        if r.params.get("interrupted"):  # not finished: not a case of the partial study
            continue
        m = measure(r)
        row.update({k: m[k] for k in opts.metrics}, completed=bool(r.completed))
        row["stable"] = 1.0 if m["stable"] else 0.0
        if r.error is not None:  # kept in the statistics, as the robustness command does
            row.update(error=r.error.replace("\n", " "), error_class="SimulationError")
        if study.trajectories:
            trajectories[row["case_id"]] = trajectory(r)
        done.append(row)
    if stopped is not None:
        raise ChunkInterrupted(done, trajectories)
    return done, trajectories


def _rows_of(table) -> list[dict[str, Any]]:
    if isinstance(table, list):
        return table
    df = table.to_pandas() if hasattr(table, "to_pandas") else table
    return df.to_dict("records")


def summary(table, study=None, partial: bool = False) -> dict[str, dict[str, Any]]:
    """Per-controller statistics of robustness cases (rows as dicts, or a pyarrow table or
    pandas frame of cases.parquet), as :func:`varistiff.robustness.study` reports them:
    over each controller's finished draws in draw order. ``study``: gives the controllers'
    order and the scenario (None: read from the rows). A case whose configuration failed
    (an error other than a run's SimulationError) raises it as a VaristiffError."""
    rows = sorted(_rows_of(table), key=lambda r: r["case_id"])
    for r in rows:
        if r.get("error_class") not in (None, "SimulationError") and not _isnan(r["error_class"]):
            raise VaristiffError(f"robustness case {r['case_id']}: {r['error']}")
    if study is not None:
        names, impact = study.robustness.names, study.robustness.scenario == "impact"
    else:
        names = list(dict.fromkeys(r["controller"] for r in rows))
        impact = bool(rows) and "energy_decay" in rows[0]
    per: dict[str, list[dict[str, Any]]] = {n: [] for n in names}
    for r in sorted(rows, key=lambda r: r["draw"]):
        per[r["controller"]].append(
            {"stable": r["stable"] == 1.0, **{k: r[k] for k in METRICS[1:]},
             **({"energy_decay": r["energy_decay"]} if impact else {})}
        )
    return R.statistics(per, impact, partial)


def _isnan(x: Any) -> bool:
    return isinstance(x, float) and math.isnan(x)


def study_file():
    """The shipped robustness study file (``varistiff/data/studies/robustness.toml``)."""
    from importlib import resources

    return resources.files("varistiff") / "data" / "studies" / "robustness.toml"


def robustness_study(
    joint: str, n_cases: int, seed: int = 0, options: Options | None = None
):
    """The shipped robustness study with its joint (built-in name or joint file), draws,
    seed and options replaced: what ``varistiff robustness --joint J --cases N --seed S``
    (with its ``--preset``, ``--scenario``, ``--design``) runs."""
    import dataclasses

    from varistiff.sweep.study import dumps, load

    s = dataclasses.replace(
        load(study_file()), joint_tables=_joint_tables(joint), system_label=joint,
        draws=n_cases, seed=seed, robustness=options or Options(),
    )
    return dataclasses.replace(s, text=dumps(s))


def _joint_tables(joint: str) -> dict[str, Any]:
    from varistiff import joint_file
    from varistiff.joints import joint as resolve_joint

    return joint_file.to_dict(resolve_joint(joint))


__all__ = ["METRICS", "Options", "robustness_study", "run_order", "summary", "study_file"]

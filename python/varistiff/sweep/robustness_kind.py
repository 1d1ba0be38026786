"""The Monte-Carlo robustness study (docs/robustness.md) as a study kind of the sweep
engine: the one code path of its cases for a single joint and a robot alike, for
``varistiff robustness`` (in this process or on Dask) and ``varistiff sweep``.

Its cases are the drawn sets of model errors times the controllers: case id = controller
index x draws + draw index; they run draw by draw, every controller of a draw together.
How one case is simulated and measured is the system's physics, registered in
:mod:`varistiff.sweep.kinds` (the single joint's :mod:`varistiff.studies.robustness`, the robot's
:mod:`varistiff.studies.robot_robustness`): ``controllers`` (the default set), ``sources``,
``extra_metrics`` (metrics beyond :data:`METRICS`), ``duration(scenario)`` (simulated
seconds of a case), ``named_controller(name)`` and ``controller_fields`` (the study file's
controller entries), and ``run_cases(study, cases, control)`` -> (one
:class:`Outcome` or None (not finished) per case, interrupted). Everything else here,
the rows, the statistics (:func:`summary`) and the run in this process or on Dask
(:func:`run_study`), is the same for both.

The collision scenario (docs/safety.md, "The study") has its own physics, registered as
:data:`COLLISION_KIND` for each system (:mod:`varistiff.studies.collision`): its case axis is
the reactions (:attr:`Options.names`; the ``controller`` column of its rows holds the
reaction), it runs one controller, and its physics give its metrics and statistics
(``summary(rows, study, partial)``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np

from varistiff.errors import ParameterError, SimulationInterrupted, VaristiffError
from varistiff.model.observer import REACTIONS, Observer
from varistiff.sweep import engine, in_process, kinds, store
from varistiff.sweep import fields as F
from varistiff.sweep import study as S
from varistiff.sweep.run import ChunkInterrupted

KIND = "robustness"
#: Metrics of every robustness case; the physics may add some (a robot's
#: ``static_error``), the impact scenario adds ``energy_decay``.
METRICS = ("stable", "settling_time", "residual_rms")
SCENARIOS = ("step", "impact", "collision")
#: The physics key of the collision scenario in :mod:`varistiff.sweep.kinds`.
COLLISION_KIND = "robustness.collision"
#: The collision scenario's model errors (the first the default): a drawn test bench per
#: case, or the other scenarios' drawn errors (:mod:`varistiff.studies.collision`).
COLLISION_ERRORS = ("testbed", "robustness")
#: The collision scenario's contacts (the first the default): a torque pulse during the
#: move, or a wall in the move's way (a clamping contact; :mod:`varistiff.studies.collision`).
COLLISION_CONTACTS = ("pulse", "wall")
PRESET = 0.5
SEED_MAX = 2**32 - 1


def physics(system: str, scenario: str = "step") -> Any:
    """The physics of a robustness case on ``system`` (``"joint"`` or ``"robot"``) in
    ``scenario`` (the collision scenario has its own)."""
    return kinds.physics(COLLISION_KIND if scenario == "collision" else KIND, system)


def check_reactions(reactions: Any) -> tuple[str, ...]:
    """``reactions`` as a tuple: a non-empty sequence of distinct names of
    :data:`~varistiff.model.observer.REACTIONS` (else a :class:`ParameterError`)."""
    if isinstance(reactions, str) or not reactions:
        raise ParameterError(
            f"reactions = {reactions!r} must be a non-empty list of: " + ", ".join(REACTIONS),
            "reactions",
        )
    out = tuple(reactions)
    for r in out:
        if r not in REACTIONS:
            raise ParameterError(
                f"reaction = {r!r} is unknown: valid are " + ", ".join(REACTIONS), "reactions"
            )
    if len(set(out)) != len(out):
        raise ParameterError(f"reactions = {list(out)!r} names a reaction twice", "reactions")
    return out


@dataclass(frozen=True)
class Outcome:
    """One finished case: its ``metrics`` (``stable`` and the kind's metrics), whether the
    run ``completed``, its ``error`` (None, or the message of ``error_class``) and the
    run ``result`` (for its trajectory)."""

    metrics: dict[str, Any]
    completed: bool
    error: str | None = None
    error_class: str = "SimulationError"
    result: Any = None


@dataclass(frozen=True)
class Options:
    """What a robustness study runs: ``scenario`` ("step", "impact" or "collision"), ``preset``
    (fraction of the sigma range, [0, 1]), ``controllers`` ((name, spec) pairs in order:
    a joint's kind or dict of :class:`~varistiff.ControllerSpec` fields, a robot's
    keywords of :func:`varistiff.simulate`; empty: the system's default set), ``sources``
    (the error sources left on; None: all), ``system`` ("joint" or "robot", whose physics
    runs the cases), ``joints`` (a robot's joints as joint-file tables, one per joint;
    empty: every joint the study's joint), ``reactions`` (the collision scenario's
    case axis, a subset of :data:`~varistiff.model.observer.REACTIONS` in order; its one
    controller defaults to the collision physics' motor PD), ``errors`` (the collision
    scenario's model errors, one of :data:`COLLISION_ERRORS`; ``sources`` only with
    "robustness"), ``contact`` (the collision scenario's contact, one of
    :data:`COLLISION_CONTACTS`) and ``band`` (the observer's band-pass ``(low_hz,
    high_hz)`` in the collision scenario, see :class:`varistiff.Observer`; None: none)."""

    scenario: str = "step"
    preset: float = PRESET
    controllers: tuple[tuple[str, Any], ...] = ()
    sources: tuple[str, ...] | None = None
    system: str = "joint"
    joints: tuple[Any, ...] = dataclasses.field(default=(), compare=False, repr=False)
    reactions: tuple[str, ...] = REACTIONS
    errors: str = COLLISION_ERRORS[0]
    contact: str = COLLISION_CONTACTS[0]
    band: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        ph = physics(self.system, self.scenario)
        ctrls = self.controllers or tuple(ph.controllers.items())
        # one form per controller (a table with its kind), so that a study file written
        # from these options reads back equal, in the same order
        ctrls = tuple(
            (name, {"kind": spec} if isinstance(spec, str) else dict(spec)) for name, spec in ctrls
        )
        object.__setattr__(self, "controllers", ctrls)
        object.__setattr__(self, "reactions", check_reactions(self.reactions))
        if self.scenario == "collision" and len(ctrls) != 1:
            raise ParameterError(
                f"the collision scenario runs one controller: {len(ctrls)} given "
                f"({', '.join(n for n, _ in ctrls)})",
                "controllers",
            )
        if self.errors not in COLLISION_ERRORS:
            raise ParameterError(
                f"errors = {self.errors!r} is unknown: valid are {', '.join(COLLISION_ERRORS)}",
                "errors",
            )
        if self.contact not in COLLISION_CONTACTS:
            raise ParameterError(
                f"contact = {self.contact!r} is unknown: valid are "
                + ", ".join(COLLISION_CONTACTS),
                "contact",
            )
        if self.band is not None:
            object.__setattr__(self, "band", Observer(band=self.band).band)
        if self.scenario != "collision" and (self.band is not None or self.contact != "pulse"):
            raise ParameterError("contact and band are for scenario = 'collision' only", "band")
        if self.scenario == "collision" and self.errors == "testbed" and self.sources is not None:
            raise ParameterError(
                "sources are for errors = 'robustness': the test bed has its own errors",
                "sources",
            )

    @property
    def names(self) -> list[str]:
        """The case axis (the ``controller`` column), in case-id order: the controllers'
        names, or the collision scenario's reactions."""
        if self.scenario == "collision":
            return list(self.reactions)
        return [n for n, _ in self.controllers]

    @property
    def metrics(self) -> tuple[str, ...]:
        """The metric columns of its cases."""
        ph = physics(self.system, self.scenario)
        if self.scenario == "collision":
            return tuple(ph.metrics)
        out = (*METRICS, *ph.extra_metrics)
        return (*out, "energy_decay") if self.scenario == "impact" else out

    @property
    def default_metric(self) -> str:
        """The metric of a study file's ``output.metric`` when it names none."""
        return "delay" if self.scenario == "collision" else "settling_time"

    def case_seconds(self) -> float:
        """The simulated duration of one case (s)."""
        return physics(self.system, self.scenario).duration(self.scenario)

    def run_order(self, draws: int, ids) -> list[int]:
        """``ids`` draw by draw, every controller of a draw together, so that an
        interrupted study compares the controllers on the same draws."""
        return sorted(ids, key=lambda i: (i % draws, i // draws))

    def run_chunk(self, study, case_ids, make_row, fail, trajectory, control=None):
        """Rows (and trajectories) of cases ``case_ids`` (:func:`run_robustness_chunk`)."""
        return run_robustness_chunk(study, case_ids, make_row, fail, trajectory, control)

    def to_dict(self) -> dict[str, Any]:
        """The [robustness] table of a study file."""
        out: dict[str, Any] = {"scenario": self.scenario, "preset": self.preset}
        if self.sources is not None:
            out["sources"] = list(self.sources)
        out["controllers"] = dict(self.controllers)
        if self.scenario == "collision":
            out["reactions"] = list(self.reactions)
            out["errors"] = self.errors
            # the defaults unwritten: the digests of the studies before these keys stay
            if self.contact != COLLISION_CONTACTS[0]:
                out["contact"] = self.contact
            if self.band is not None:
                out["band"] = list(self.band)
        return out


def run_order(study, ids) -> list[int]:
    """``ids`` in the order to run them (:meth:`Options.run_order`)."""
    return study.robustness.run_order(study.draws, ids)


def run_robustness_chunk(study, case_ids, make_row, fail, trajectory, control=None):
    """Rows (and trajectories) of robustness cases ``case_ids``, simulated by the
    system's physics. Ctrl-C (or ``control.cancel()``) raises :class:`ChunkInterrupted`
    with the rows of the cases that finished."""
    opts: Options = study.robustness
    cases = [study.case(i) for i in case_ids]
    rows = [make_row(study, c) for c in cases]
    try:
        outcomes, stopped = physics(study.system, opts.scenario).run_cases(study, cases, control)
    except VaristiffError as exc:  # the chunk's configuration: every case records it
        return [fail(r, exc) for r in rows], {}
    trajectories: dict[int, bytes] = {}
    done = []
    for row, o in zip(rows, outcomes, strict=True):
        if o is None:  # not finished: not a case of the partial study
            continue
        m = o.metrics
        row.update({k: m[k] for k in opts.metrics}, completed=bool(o.completed))
        row["stable"] = 1.0 if m["stable"] else 0.0
        if o.error is not None:  # kept in the statistics, as the robustness command does
            row.update(error=o.error.replace("\n", " "), error_class=o.error_class)
        if study.trajectories and o.result is not None:
            trajectories[row["case_id"]] = trajectory(o.result)
        done.append(row)
    if stopped:
        raise ChunkInterrupted(done, trajectories)
    return done, trajectories


# Statistics ------------------------------------------------------------------------------
def median(x: np.ndarray) -> float:
    """The median of the finite values (nan if there is none)."""
    return float(np.nanmedian(x)) if np.any(np.isfinite(x)) else float("nan")


def faster_fraction(t: np.ndarray, t_ref: np.ndarray, factor: float = 2.0) -> float:
    """Fraction of cases whose energy decay ``t`` is at least ``factor`` times faster than
    ``t_ref`` of the same case (a finite ``t`` against a reference that never decays
    counts as faster; a ``t`` that never decays never does)."""
    t, t_ref = np.asarray(t, float), np.asarray(t_ref, float)
    if len(t) == 0:
        return float("nan")
    ok = np.isfinite(t) & (~np.isfinite(t_ref) | (factor * t <= t_ref))
    return float(np.mean(ok))


def statistics(
    per: dict[str, list[dict[str, Any]]],
    impact: bool,
    partial: bool = False,
    extra: tuple[str, ...] = (),
) -> dict[str, dict[str, Any]]:
    """Per-controller statistics: ``per`` maps each controller's name to the metrics of its
    finished cases (dicts of ``stable``, ``settling_time``, ``residual_rms``, the
    ``extra`` metrics (each reported as its median) and, for the impact scenario,
    ``energy_decay``), in draw order."""
    out: dict[str, Any] = {}
    decay: dict[str, np.ndarray] = {}
    for ctrl, ms in per.items():
        n = len(ms)
        ts = np.array([m["settling_time"] for m in ms], float)
        rr = np.array([m["residual_rms"] for m in ms], float)
        stable = np.array([m["stable"] for m in ms], bool)
        entry = {
            "stable_fraction": float(np.mean(stable)) if n else float("nan"),
            "settling_time_median": median(ts),
            "settled_fraction": float(np.mean(np.isfinite(ts))) if n else float("nan"),
            "residual_rms_median": median(rr),
        }
        for k in extra:
            entry[f"{k}_median"] = median(np.array([m[k] for m in ms], float))
        entry.update(settling_times=ts.tolist(), residual_rms=rr.tolist())
        if impact:
            ed = np.array([m["energy_decay"] for m in ms], float)
            entry["energy_decay_median"] = median(ed)
            entry["energy_decays"] = ed.tolist()
            if not partial:
                decay[ctrl] = ed
        if partial:
            entry["cases_finished"] = n
        out[ctrl] = entry
    if "pd" in decay:
        for ctrl, ed in decay.items():
            if ctrl != "pd":
                out[ctrl]["faster_than_pd_fraction"] = faster_fraction(ed, decay["pd"])
    return out


def _rows_of(table) -> list[dict[str, Any]]:
    if isinstance(table, list):
        return table
    df = table.to_pandas() if hasattr(table, "to_pandas") else table
    return df.to_dict("records")


#: cases.parquet columns that are no metric.
_NOT_METRICS = ("case_id", "seed", "controller", "draw", "completed", "error", "error_class")


def summary(table, study=None, partial: bool = False) -> dict[str, dict[str, Any]]:
    """Per-controller statistics of robustness cases (rows as dicts, or a pyarrow table or
    pandas frame of cases.parquet), as ``varistiff robustness`` reports them: over each
    controller's finished draws in draw order. ``study``: gives the controllers' order,
    the scenario and the metrics (None: read from the rows). A case whose configuration
    failed (an error other than a run's SimulationError) raises it as a VaristiffError.
    A collision study's: its physics' figures (``collision`` and ``reactions``)."""
    if study is not None and study.robustness.scenario == "collision":
        ph = physics(study.system, "collision")
        return ph.summary(_rows_of(table), study, partial=partial)
    rows = sorted(_rows_of(table), key=lambda r: r["case_id"])
    for r in rows:
        if r.get("error_class") not in (None, "SimulationError") and not _isnan(r["error_class"]):
            raise VaristiffError(f"robustness case {r['case_id']}: {r['error']}")
    if study is not None:
        names, metrics = study.robustness.names, study.robustness.metrics
    else:
        names = list(dict.fromkeys(r["controller"] for r in rows))
        metrics = tuple(k for k in rows[0] if k not in _NOT_METRICS) if rows else METRICS
    impact = "energy_decay" in metrics
    extra = tuple(k for k in metrics if k not in (*METRICS, "energy_decay"))
    per: dict[str, list[dict[str, Any]]] = {n: [] for n in names}
    for r in sorted(rows, key=lambda r: r["draw"]):
        per[r["controller"]].append(
            {"stable": r["stable"] == 1.0, **{k: r[k] for k in metrics if k != "stable"}}
        )
    return statistics(per, impact, partial, extra)


def _isnan(x: Any) -> bool:
    return isinstance(x, float) and math.isnan(x)


# Checks and the study file ---------------------------------------------------------------
def check_study_args(n_cases: Any, seed: Any) -> None:
    """n_cases in [0, 100000] and seed in [0, 2^32 - 1], integers (ParameterError)."""
    for name, v, hi in (("n_cases", n_cases, 100_000), ("seed", seed, SEED_MAX)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 0 <= v <= hi:
            raise ParameterError(
                f"{name} = {v!r} must be an integer in [0, {hi}]", name, None, 0.0, float(hi)
            )


def check_options(preset: Any, scenario: Any) -> None:
    """scenario one of :data:`SCENARIOS`, preset a number in [0, 1] (ParameterError)."""
    if scenario not in SCENARIOS:
        raise ParameterError(
            f"scenario = {scenario!r} is unknown: valid are {', '.join(SCENARIOS)}", "scenario"
        )
    ok = isinstance(preset, (int, float, np.floating)) and not isinstance(preset, bool)
    if not ok or not 0.0 <= float(preset) <= 1.0:
        raise ParameterError(
            f"preset = {preset!r} must be a number in [0, 1]", "preset", None, 0.0, 1.0
        )


def parse_options(ctx, data: dict, system: str) -> Options:
    """The [robustness] table of a study file: scenario, preset, sources and controllers
    (name = a controller of the system's default set, or a table of its fields), all
    optional (docs/sweeps.md); the collision scenario's ``reactions`` (an array of
    :data:`~varistiff.model.observer.REACTIONS`) and its one controller."""
    tab = S._table(ctx, data, "robustness")
    keys = ("scenario", "preset", "sources", "controllers", "reactions", "errors", "contact",
            "band")
    S._keys(ctx, tab, keys, "robustness")
    kw: dict[str, Any] = {"system": system}
    if "scenario" in tab:
        kw["scenario"] = S._checked(
            ctx, "robustness.scenario", F.Field("str", choices=SCENARIOS), tab["scenario"]
        )
    ph = physics(system, kw.get("scenario", "step"))
    if "reactions" in tab:
        if kw.get("scenario") != "collision":
            raise ctx.fail("robustness.reactions", 'is for scenario = "collision" only')
        rs = tab["reactions"]
        if not isinstance(rs, list) or not rs:
            raise ctx.fail("robustness.reactions", "has the wrong type: an array of names", rs)
        f = F.Field("str", choices=REACTIONS)
        kw["reactions"] = tuple(S._checked(ctx, "robustness.reactions", f, x) for x in rs)
        if len(set(kw["reactions"])) != len(rs):
            raise ctx.fail("robustness.reactions", "names a reaction twice", rs)
    if "errors" in tab:
        if kw.get("scenario") != "collision":
            raise ctx.fail("robustness.errors", 'is for scenario = "collision" only')
        f = F.Field("str", choices=COLLISION_ERRORS)
        kw["errors"] = S._checked(ctx, "robustness.errors", f, tab["errors"])
    if "contact" in tab:
        if kw.get("scenario") != "collision":
            raise ctx.fail("robustness.contact", 'is for scenario = "collision" only')
        f = F.Field("str", choices=COLLISION_CONTACTS)
        kw["contact"] = S._checked(ctx, "robustness.contact", f, tab["contact"])
    if "band" in tab:
        if kw.get("scenario") != "collision":
            raise ctx.fail("robustness.band", 'is for scenario = "collision" only')
        b = tab["band"]
        ok = isinstance(b, list) and len(b) == 2
        ok = ok and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in b)
        if not ok:
            raise ctx.fail("robustness.band", "has the wrong type: [low_hz, high_hz]", b)
        try:
            kw["band"] = Observer(band=tuple(float(x) for x in b)).band
        except ParameterError as e:
            raise ctx.fail("robustness.band", str(e), b) from None
    if "preset" in tab:
        kw["preset"] = S._checked(ctx, "robustness.preset", F.SCENARIO["preset"], tab["preset"])
    if "sources" in tab:
        src = tab["sources"]
        if not isinstance(src, list):
            raise ctx.fail("robustness.sources", "has the wrong type: an array of names", src)
        f = F.Field("str", choices=ph.sources)
        kw["sources"] = tuple(sorted({S._checked(ctx, "robustness.sources", f, x) for x in src}))
    if "controllers" in tab:
        ctrls = S._table(ctx, tab, "controllers")
        if not ctrls:
            raise ctx.fail("robustness.controllers", "is empty: name at least one controller")
        fields, kind_key = ph.controller_fields, ph.controller_kind_key
        names = F.Field("str", choices=tuple(ph.controllers))
        out = []
        for name, spec in ctrls.items():
            key = f"robustness.controllers.{name}"
            if isinstance(spec, dict):
                S._keys(ctx, spec, tuple(fields), key)
                if kind_key not in spec:
                    raise ctx.fail(
                        f"{key}.{kind_key}", "is missing (a controller kind is required)"
                    )
                spec = {k: S._checked(ctx, f"{key}.{k}", fields[k], v) for k, v in spec.items()}
                spec.update({k: tuple(v) for k, v in spec.items() if isinstance(v, list)})
                kinds_f = F.Field("str", choices=ph.controller_kinds)
                S._checked(ctx, f"{key}.{kind_key}", kinds_f, spec[kind_key])
            else:
                spec = ph.named_controller(S._checked(ctx, key, names, spec))
            out.append((name, spec))
        kw["controllers"] = tuple(out)
        if kw.get("scenario") == "collision" and len(out) != 1:
            raise ctx.fail("robustness.controllers", "names more than one controller: the "
                           "collision scenario runs one")  # fmt: skip
    return Options(**kw)


kinds.register_kind(KIND, parse_options)


def study_file():
    """The shipped robustness study file (``varistiff/data/studies/robustness.toml``)."""
    return resources.files("varistiff") / "data" / "studies" / "robustness.toml"


def study_of(
    system: str,
    label: str,
    joint_tables: dict[str, Any],
    n_cases: int,
    seed: int,
    options: Options,
    robot_urdf: str | None = None,
) -> S.Study:
    """The shipped robustness study with its system (``system`` "joint" or "robot",
    ``label`` its name, the joint's tables and a robot's URDF text), draws, seed and
    options replaced."""
    s = dataclasses.replace(
        S.load(study_file()),
        system=system,
        joint_tables=joint_tables,
        robot_urdf=robot_urdf,
        system_label=label,
        draws=n_cases,
        seed=seed,
        robustness=options,
        metric=options.default_metric,
    )
    return dataclasses.replace(s, text=S.dumps(s))


def robustness_study(joint: str, n_cases: int, seed: int = 0, options: Options | None = None):
    """The shipped robustness study with its joint (built-in name or joint file), draws,
    seed and options replaced: what ``varistiff robustness --joint J --cases N --seed S``
    (with its ``--preset``, ``--scenario``, ``--design``) runs."""
    return study_of(
        "joint", joint, physics("joint").joint_tables(joint), n_cases, seed, options or Options()
    )


# The run -----------------------------------------------------------------------------------
def run_study(
    study: S.Study,
    head: dict[str, Any],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    control: Any = None,
    progress: Any = None,
    cases_file: Any = None,
) -> dict[str, Any]:
    """Runs robustness ``study`` (a joint's or a robot's) and returns ``head`` with its
    per-controller statistics (:func:`summary`) under ``controllers`` (the collision
    scenario: its physics' ``collision`` and ``reactions`` instead): in this process by
    default (:func:`varistiff.sweep.in_process.run_rows`), or on Dask with ``workers`` (a
    LocalCluster of that many processes) or ``scheduler`` (``tcp://HOST:PORT``); the
    result is the same. progress: None (a bar on a terminal), False, or a callable
    ``(done, total)`` of cases. Ctrl-C (or ``control.cancel()``) raises
    :class:`SimulationInterrupted` whose ``result`` is the study over the cases that
    finished (``"partial": True``). cases_file: also write the finished cases, one row per
    case and controller, to this Parquet file (the columns of ``varistiff sweep``'s
    cases.parquet), also when interrupted."""
    if cases_file is not None:
        # an empty file first: it loads Parquet's writer now (~0.3 s), not after a Ctrl-C
        store.write_cases(cases_file, [], study)
    if workers is None and scheduler is None:
        rows, stopped = in_process.run_rows(study, control=control, progress=progress)
    else:
        rows, stopped = engine.run_rows(
            study,
            scheduler=scheduler,
            workers=workers,
            control=control,
            progress=progress if callable(progress) else None,
        )
    if cases_file is not None:
        store.write_cases(cases_file, rows, study)
    opts = study.robustness
    if opts.scenario == "collision":
        stats = physics(study.system, opts.scenario).summary(rows, study, partial=stopped)
    else:
        stats = {"controllers": summary(rows, study, partial=stopped)}
    out: dict[str, Any] = {**head, **stats}
    if stopped:
        out["partial"] = True
        done = min((sum(r["controller"] == n for r in rows) for n in opts.names), default=0)
        axis = "reaction" if opts.scenario == "collision" else "controller"
        raise SimulationInterrupted(
            f"robustness study interrupted: {done} of {study.draws} cases per {axis} finished",
            out,
        )
    return out


__all__ = [
    "COLLISION_ERRORS",
    "COLLISION_KIND",
    "METRICS",
    "Options",
    "Outcome",
    "check_reactions",
    "faster_fraction",
    "robustness_study",
    "run_order",
    "run_study",
    "statistics",
    "study_file",
    "study_of",
    "summary",
]

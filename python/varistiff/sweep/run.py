"""Running the cases of a study: what one Dask task does with its chunk of cases.

A chunk of single-joint cases runs as one ``simulate_batch`` (the core's parallel batch);
robot cases run one by one. A case that fails records its typed error (``error``,
``error_class``) and NaN metrics; it never fails the chunk.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import io
import json
import math
import tempfile
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from varistiff.errors import SimulationError, VaristiffError
from varistiff.files import joint_file
from varistiff.model.config import defaults
from varistiff.model.control import GainBounds
from varistiff.model.scenario import Dissipation, Hold, Ramp, Step
from varistiff.results import metrics as M
from varistiff.sim.joint import ControllerSpec, simulate_batch
from varistiff.sim.robot import Robot, simulate_robot
from varistiff.sim.sampled_loop import PoorlyDampedWarning
from varistiff.sweep import fields as F
from varistiff.sweep.study import METRICS, Case, Study, StudyError


class ChunkInterrupted(KeyboardInterrupt):
    """Ctrl-C (or ``RunControl.cancel()``) during a chunk run in this process: ``rows``
    and ``trajectories`` of the cases that finished before it."""

    def __init__(self, rows: list[dict], trajectories: dict[int, bytes]) -> None:
        super().__init__(f"chunk interrupted after {len(rows)} cases")
        self.rows, self.trajectories = rows, trajectories


def case_seconds(study: Study) -> float:
    """A rough cost of one case on one core (s), for the chunk size: about 1 us per
    physics step (RK4) of a single joint, plus the metrics."""
    s = study.base["scenario"]
    steps = s["duration"] * s["physics_rate"]
    if study.kind == "robustness":
        steps = study.robustness.case_seconds() * 1e4
    per_step = 1e-6
    if study.system == "robot":
        per_step *= 10.0
    return steps * per_step + 2e-3


def _set(cfg: dict, path: str, value: Any) -> None:
    node = cfg
    *head, last = path.split(".")
    for p in head:
        node = node.setdefault(p, {})
    node[last] = value


def case_config(study: Study, case: Case) -> dict[str, Any]:
    """The study's configuration with the case's values applied: sections ``scenario``,
    ``controller``, ``dissipation`` and ``joint`` (joint-file tables)."""
    cfg = copy.deepcopy(study.base)
    cfg["joint"] = copy.deepcopy(study.joint_tables)
    for path, value in case.values.items():
        f = F.lookup(path, study.joint_tables)
        if f is not None:  # a drawn value (normal) may leave the field's range
            why = F.check_value(f, value)
            if why is not None:
                raise StudyError(f"case {case.case_id}: {path} = {value!r} {why}", path, value)
        _set(cfg, path, value)
    return cfg


@functools.lru_cache(maxsize=64)
def _joint(tables_json: str):
    return joint_file.from_dict(json.loads(tables_json), source="study joint")


def joint_of(tables: dict):
    """The joint of joint-file ``tables`` (built once per worker and tables)."""
    return _joint(json.dumps(tables, sort_keys=True))


def _controller(c: dict[str, Any]):
    c = dict(c)
    if "bounds" in c:
        c["bounds"] = GainBounds(**{k: tuple(v) for k, v in c["bounds"].items()})
    for k in ("xi", "ratios"):
        if k in c:
            c[k] = tuple(c[k])
    return ControllerSpec(**c)


def _reference(s: dict[str, Any]):
    if s["reference"] == "hold":
        return Hold(0.0)
    cls = Step if s["reference"] == "step" else Ramp
    return cls(0.0, s["amplitude"], s["t0"], s["move_duration"])


def joint_kwargs(cfg: dict[str, Any]) -> dict[str, Any]:
    """The :func:`varistiff.simulate_batch` case of a single-joint configuration."""
    s = cfg["scenario"]
    return dict(
        joint=joint_of(cfg["joint"]),
        controller=_controller(cfg["controller"]),
        preset=s["preset"],
        reference=_reference(s),
        duration=s["duration"],
        model=s["model"],
        control_rate=s["control_rate"],
        physics_rate=s["physics_rate"],
        integrator=s["integrator"],
        dissipation=Dissipation(**cfg["dissipation"]) if cfg["dissipation"] else None,
    )


def joint_metrics(r, s: dict[str, Any]) -> dict[str, float]:
    """The metrics of ``varistiff simulate`` (docs/metrics.md, :func:`metrics.run_summary`)
    for one run, NaN where a metric does not apply (every row has every column)."""
    t_move = None if s["reference"] == "hold" else s["t0"] + s["move_duration"]
    step = s["amplitude"] if s["reference"] == "step" else None
    return {**dict.fromkeys(METRICS["joint"], math.nan), **M.run_summary(r, t_move, step)}


def _robot_metrics(r, s: dict[str, Any]) -> dict[str, float]:
    """Per-joint metrics of docs/metrics.md, the worst joint's (max over joints)."""
    t = r["t"]
    q, qd = r.joint("q"), r.joint("q_d")
    out = dict.fromkeys(METRICS["robot"], math.nan)
    if len(t) == 0:
        return out
    out["tracking_rms_max"] = float(np.max(np.sqrt(np.mean((q - qd) ** 2, axis=1))))
    t_move = s["t0"] + s["move_duration"]
    if s["reference"] == "step" and t[-1] > t_move:
        per = [{"t": t, "q": q[i], "q_d": qd[i]} for i in range(r.n)]
        out["residual_rms"] = max(M.residual_link_oscillation(p, t[-1] - 1.0) for p in per)
        out["settling_time"] = max(
            M.settling_time(p, t_move, float(p["q_d"][-1]), s["amplitude"]) for p in per
        )
        out["overshoot"] = max(
            M.overshoot(p, t_move, float(p["q_d"][0]), float(p["q_d"][-1])) for p in per
        )
    return out


@functools.lru_cache(maxsize=8)
def urdf_file(text: str) -> str:
    """The URDF text in a file of this worker (workers need no access to the client's
    files)."""
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    path = Path(tempfile.gettempdir()) / f"varistiff-sweep-{digest}.urdf"
    if not path.exists():
        tmp = path.with_suffix(f".{np.random.default_rng().integers(1 << 30)}.tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    return str(path)


def _run_robot(study: Study, cfg: dict[str, Any]):
    robot = Robot(urdf_file(study.robot_urdf), joint_of(cfg["joint"]))
    s, c = cfg["scenario"], cfg["controller"]
    robot_fields = {
        "kind",
        "kp",
        "kd",
        "feed_forward",
        "k_tot",
        "mech_ratio",
        "gravity_compensation",
    }
    unsupported = sorted(set(c) - robot_fields)
    if unsupported:
        raise StudyError(
            f"controller.{unsupported[0]} is not available for robots",
            f"controller.{unsupported[0]}",
        )
    return simulate_robot(
        robot,
        c.get("kind", defaults("robot")["controller"]),
        preset=s["preset"],
        reference=s["reference"],
        amplitude=s["amplitude"],
        t0=s["t0"],
        move_duration=s["move_duration"],
        duration=s["duration"],
        model=s["model"],
        control_rate=s["control_rate"],
        physics_rate=s["physics_rate"],
        integrator=s["integrator"],
        kp=c.get("kp"),
        kd=c.get("kd"),
        spring_damping=cfg["dissipation"].get("d_phi", 0.0),
        feed_forward=c.get("feed_forward"),
        k_tot=c.get("k_tot"),
        mech_ratio=c.get("mech_ratio"),
        # the single joint's "auto" is the robot's default (online with k_tot)
        gravity_compensation=None
        if c.get("gravity_compensation") == "auto"
        else c.get("gravity_compensation"),
        raise_on_error=True,
    )


def _row(study: Study, case: Case) -> dict[str, Any]:
    row: dict[str, Any] = {"case_id": case.case_id, "seed": case.seed}
    row.update({p: case.values[p] for p in study.swept})
    row.update(dict.fromkeys(study.metrics, math.nan))
    row.update(completed=False, error=None, error_class=None)
    return row


def _fail(row: dict[str, Any], exc: BaseException) -> dict[str, Any]:
    row.update(error=str(exc).replace("\n", " "), error_class=type(exc).__name__)
    return row


def _trajectory(result) -> bytes:
    import pyarrow as pa  # optional (varistiff[sweep]): imported on first use
    import pyarrow.parquet as pq

    table = pa.table({c: np.asarray(result[c]) for c in result})
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()


def run_chunk(
    study: Study, case_ids: list[int], control: Any = None
) -> tuple[list[dict], dict[int, bytes]]:
    """Runs the cases ``case_ids`` of ``study``; returns their rows and, when the study
    asks for them, their trajectories as parquet bytes by case id. ``control``: a
    ``RunControl`` that stops a robustness chunk (:class:`ChunkInterrupted`)."""
    if study.kind != "simulate":  # a registered kind (varistiff.sweep.kinds) runs its own
        return study.robustness.run_chunk(study, case_ids, _row, _fail, _trajectory, control)
    cases = [study.case(i) for i in case_ids]
    rows = [_row(study, c) for c in cases]
    trajectories: dict[int, bytes] = {}
    cfgs: list[dict | None] = []
    for row, case in zip(rows, cases, strict=True):
        try:
            cfgs.append(case_config(study, case))
        except VaristiffError as exc:
            _fail(row, exc)
            cfgs.append(None)
    if study.system == "robot":
        results = []
        for row, cfg in zip(rows, cfgs, strict=True):
            if cfg is None:
                results.append(None)
                continue
            try:
                with warnings.catch_warnings():  # a study's cases vary designs on purpose
                    warnings.simplefilter("ignore", PoorlyDampedWarning)
                    results.append(_run_robot(study, cfg))
            except VaristiffError as exc:
                _fail(row, exc)
                results.append(None)
        measure = _robot_metrics
    else:
        results = _run_joint_batch(rows, cfgs)
        measure = joint_metrics
    for row, cfg, r in zip(rows, cfgs, results, strict=True):
        if r is None:
            continue
        if r.error is not None:
            _fail(row, _error_of(r))
            continue
        row.update(measure(r, cfg["scenario"]))
        row["completed"] = bool(r.completed)
        if study.trajectories:
            trajectories[row["case_id"]] = _trajectory(r)
    return rows, trajectories


def _error_of(r) -> VaristiffError:
    return SimulationError(r.error, "simulation")


def _run_joint_batch(rows: list[dict], cfgs: list[dict | None]) -> list:
    """One ``simulate_batch`` over the chunk's valid cases. A case whose configuration the
    core rejects makes the whole batch fail before it runs; then each case runs alone so
    that only that case records the error."""
    results: list = [None] * len(cfgs)
    kws = {}
    for i, cfg in enumerate(cfgs):
        if cfg is None:
            continue
        try:
            kws[i] = joint_kwargs(cfg)
        except VaristiffError as exc:
            _fail(rows[i], exc)
    if not kws:
        return results
    try:
        out = simulate_batch(list(kws.values()), raise_on_error=False, progress=False)
        for i, r in zip(kws, out, strict=True):
            results[i] = r
        return results
    except VaristiffError:
        pass
    for i, kw in kws.items():
        try:
            results[i] = simulate_batch([kw], raise_on_error=False, progress=False)[0]
        except VaristiffError as exc:
            _fail(rows[i], exc)
    return results

"""The robustness study (:mod:`varistiff.robustness`, docs/robustness.md) as a sweep: its
cases are the Monte-Carlo draws times the controllers, case id = controller index x draws
+ draw index, and each case is built and measured by robustness.py's own functions, so the
per-controller statistics over cases.parquet equal ``varistiff robustness``'s for the same
joint, seed and case count.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from varistiff import robustness as R
from varistiff.errors import VaristiffError


@functools.lru_cache(maxsize=4)
def _draws(n: int, seed: int) -> list:
    return R.draw_cases(n, seed)


def batch_entry(nominal, draw, controller: str) -> dict[str, Any]:
    """The ``simulate_batch`` case of one draw under one controller (as in
    :func:`varistiff.robustness.study`)."""
    from varistiff.scenario import InitialState, Step
    from varistiff.simulation import ControllerSpec

    sigma = nominal.element.sigma_from_fraction(R.PRESET)
    phi0 = 0.5 * nominal.element.phi_limit(sigma)
    return dict(
        joint=R._plant(nominal, draw),
        controller_joint=nominal,
        controller=ControllerSpec(kind=controller, extra={"delay_steps": draw.delay_steps}),
        sigma=sigma,
        reference=Step(0.0, R.STEP_SIZE, R.STEP_T0, R.STEP_DURATION),
        duration=R.DURATION,
        initial=InitialState(theta=phi0),
        dissipation=draw.dissipation,
        noise=draw.noise,
        model=R.MODEL,
    )


def run_robustness_chunk(study, case_ids, make_row, fail, trajectory):
    """Rows (and trajectories) of robustness cases ``case_ids``: one ``simulate_batch``."""
    from varistiff.simulation import simulate_batch
    from varistiff.sweep.run import _joint_of

    nominal = _joint_of(study.joint_tables)
    draws = _draws(study.draws, study.seed)
    cases = [study.case(i) for i in case_ids]
    rows = [make_row(study, c) for c in cases]
    entries = [
        batch_entry(nominal, draws[c.values["draw"]], c.values["controller.kind"]) for c in cases
    ]
    trajectories: dict[int, bytes] = {}
    try:
        results = simulate_batch(entries, raise_on_error=False, progress=False)
    except VaristiffError as exc:
        return [fail(r, exc) for r in rows], trajectories
    for row, r in zip(rows, results, strict=True):
        m = R._metrics(r)
        row.update(
            stable=1.0 if m["stable"] else 0.0,
            settling_time=m["settling_time"],
            residual_rms=m["residual_rms"],
            completed=bool(r.completed),
        )
        if r.error is not None:  # kept in the statistics, as the robustness command does
            row.update(error=r.error.replace("\n", " "), error_class="SimulationError")
        if study.trajectories:
            trajectories[row["case_id"]] = trajectory(r)
    return rows, trajectories


def summary(table) -> dict[str, dict[str, float]]:
    """Per-controller statistics of a robustness sweep's cases (a pyarrow table or a
    pandas frame of cases.parquet), defined as in :func:`varistiff.robustness.study`."""
    df = table.to_pandas() if hasattr(table, "to_pandas") else table
    out: dict[str, dict[str, float]] = {}
    for ctrl in R.CONTROLLERS:
        d = df[df["controller.kind"] == ctrl].sort_values("draw")
        ts = d["settling_time"].to_numpy(dtype=float)
        rr = d["residual_rms"].to_numpy(dtype=float)
        stable = d["stable"].to_numpy(dtype=float) == 1.0
        n = len(d)
        out[ctrl] = {
            "stable_fraction": float(np.mean(stable)) if n else math.nan,
            "settling_time_median": float(np.nanmedian(ts)) if np.any(np.isfinite(ts))
            else math.nan,
            "settled_fraction": float(np.mean(np.isfinite(ts))) if n else math.nan,
            "residual_rms_median": float(np.nanmedian(rr)) if np.any(np.isfinite(rr))
            else math.nan,
        }
    return out


def study_file():
    """The shipped robustness study file (``varistiff/data/studies/robustness.toml``)."""
    from importlib import resources

    return resources.files("varistiff") / "data" / "studies" / "robustness.toml"


def robustness_study(joint: str, n_cases: int, seed: int = 0):
    """The shipped robustness study with its joint (built-in name or joint file), draws
    and seed replaced: what ``varistiff robustness --joint J --cases N --seed S`` runs."""
    import tomli_w

    from varistiff import toml_file
    from varistiff.sweep.study import loads

    path = study_file()
    data = toml_file.parse(path.read_text(encoding="utf-8"), str(path))
    data["system"]["joint"] = joint
    data["random"].update(draws=n_cases, seed=seed)
    return loads(tomli_w.dumps(data), str(path))

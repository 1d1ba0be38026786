"""The damping of a run's loop *as sampled* at its control rate, with the torque held
(docs/control.md, "The sampled loop"): the figure ``min_sampled_damping`` that every run
carries in ``params`` (and ``summary.json``), and the :class:`PoorlyDampedWarning` when it
is below ``MIN_SAMPLED_DAMPING`` (0.3) or negative (unstable).

The continuous analysis can call a loop fine that the controller, run every control period,
makes poorly damped or unstable: a light link at a stiff preset against a 1 kHz rate. For
the joint the check reads the gains (12) the controller actually used from the log, at up to
``POINTS`` samples; for a robot it designs the run's controller at its start and target
configurations (the coupled loop, :func:`varistiff.sim.robot.robot_gains`). Controllers without
a designed loop (``none``; for robots every kind not in
:data:`varistiff.sim.robot.SCHEDULED_ROBOT_CONTROLLERS`, the core's) have no figure (None).
"""

from __future__ import annotations

import functools
import struct
import warnings
from typing import Any

import numpy as np

from varistiff import _core
from varistiff.results.joint import COLUMNS

#: Damping ratio below which a run warns (the core's ``MIN_SAMPLED_DAMPING``).
MIN_SAMPLED_DAMPING: float = float(_core.MIN_SAMPLED_DAMPING)
#: Log samples the joint's check reads at most (evenly spaced, the last one included).
POINTS = 200


class PoorlyDampedWarning(UserWarning):
    """The loop as sampled at the run's control rate is poorly damped or unstable."""


#: The signals the joint's check reads, in this order, and their rows in a joint's buffer.
_READ = ("k_phi", "q_d", "kp", "kd", "kt", "ks")
_ROWS = [COLUMNS.index(k) for k in _READ]
#: The same as a column, to pick rows and samples in one indexing (broadcast).
_ROW_INDEX = np.array(_ROWS)[:, None]

#: Verdicts by their exact inputs (:func:`joint_run`); at most ``VERDICT_CACHE_SIZE``.
_VERDICTS: dict[bytes, float | None] = {}
VERDICT_CACHE_SIZE = 256
#: Logs of at most this many numbers key a ``memo`` whole (:func:`joint_run`), which keeps
#: at most ``MEMO_SIZE`` of them (4 KB each).
_WHOLE = 512
MEMO_SIZE = 16


def evict_oldest(cache: dict, keep: int) -> None:
    """Drops the oldest entries of ``cache`` until at most ``keep`` remain (tolerating
    another thread changing it meanwhile: a cache entry lost is only a miss)."""
    while len(cache) > keep:
        try:
            del cache[next(iter(cache))]
        except (KeyError, RuntimeError, StopIteration):
            return


@functools.lru_cache(maxsize=64)
def _spaced(n: int) -> np.ndarray:
    """:data:`POINTS` sorted distinct indices of ``n`` > ``POINTS`` samples, evenly spaced,
    the first and the last included: ``np.unique`` of the truncated ``linspace`` (whose
    spacing (n - 1) / (POINTS - 1) > 1 already makes them distinct: ``np.unique`` only
    where they are not). Kept per ``n``, read-only (a run repeated with the same log length
    costs ~0.1 us here instead of ~90 us)."""
    idx = np.linspace(0, n - 1, POINTS).astype(int)
    if np.any(idx[1:] <= idx[:-1]):
        idx = np.unique(idx)
    idx.flags.writeable = False
    return idx


def joint_run(
    signals: Any, params: dict[str, Any], memo: dict[bytes, float | None] | None = None
) -> float | None:
    """min_sampled_damping of a joint run: its logged gains, stiffness and q_d at up to
    :data:`POINTS` samples, on the controller's linearised joint (8)-(9) sampled at the
    control period. None for open loop or an empty log.

    The figure is a function of exactly these inputs (the samples read, J_theta, J_q,
    m g l, the control period and the assumed damping): it is computed once per distinct
    set of them, bit for bit, and kept (a short run repeated with the same arguments logs
    the same samples, so it reads the verdict back; any other sample is another key).
    ``memo``: the verdicts of runs of this very ``params`` object, which the caller keeps
    unchanged (then only the log keys them: a short log by all its signals); default: the
    module's, keyed by the scalar inputs too.
    """
    ctrl = params.get("controller") or {}
    if ctrl.get("kind") == "none":
        return None
    buffer = getattr(signals, "buffer", None)
    joint_buffer = getattr(signals, "names", None) is COLUMNS and isinstance(buffer, np.ndarray)
    if memo is not None and joint_buffer and buffer.size <= _WHOLE:
        # a short log: the key is all of it (one call), the inputs read only when new
        key = b"B" + buffer.tobytes()
        if key in memo:
            return memo[key]
        value = joint_run(signals, params)
        evict_oldest(memo, MEMO_SIZE - 1)
        memo[key] = value
        return value
    if joint_buffer:
        # a joint's result: one copy of the samples read, (6, <= POINTS)
        n = buffer.shape[1]
        rows = buffer[_ROWS] if n <= POINTS else buffer[_ROW_INDEX, _spaced(n)]
    else:
        rows = np.array([np.asarray(signals[k], dtype=float) for k in _READ])
        n = rows.shape[1]
        if n > POINTS:  # evenly spaced, the last one included
            rows = rows[:, _spaced(n)]
    if n == 0:
        return None
    grav = params.get("gravity") or {}
    mgl = ctrl.get("mgl")
    if mgl is None:
        mgl = float(grav.get("mass", 0.0)) * float(grav.get("g", 9.81)) * float(
            grav.get("com", 0.0))
    scalars = (
        float(params["J_theta"]),
        float(params["J_q"]),
        float(mgl),
        1.0 / float(params["control_rate"]),
        float(ctrl.get("damping", 0.0)),
    )
    key = struct.pack("<5d", *scalars) + np.ascontiguousarray(rows).tobytes()
    if key in _VERDICTS:
        return _VERDICTS[key]
    k_phi, q_d, kp, kd, kt, ks = rows
    value = _core.min_sampled_damping(
        scalars[0],
        scalars[1],
        k_phi.tolist(),
        (mgl * np.cos(q_d)).tolist(),
        kp.tolist(),
        kd.tolist(),
        kt.tolist(),
        ks.tolist(),
        scalars[3],
        scalars[4],
    )
    value = None if value is None else float(value)
    evict_oldest(_VERDICTS, VERDICT_CACHE_SIZE - 1)
    _VERDICTS[key] = value
    return value


def warn_if_poor(value: float | None, what: str, rate: float) -> None:
    """A :class:`PoorlyDampedWarning` when ``value`` is below :data:`MIN_SAMPLED_DAMPING`."""
    if value is None or value >= MIN_SAMPLED_DAMPING:
        return
    state = "unstable" if value < 0.0 else "poorly damped"
    warnings.warn(
        f"{what}: the loop sampled at {rate:g} Hz is {state} (min_sampled_damping = "
        f"{value:.3f} < {MIN_SAMPLED_DAMPING}); a faster control rate, the sampling-aware "
        "design or the modal controller (robots) damps it",
        PoorlyDampedWarning,
        stacklevel=4,
    )

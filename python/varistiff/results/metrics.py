"""Metrics of a simulation result (definitions in docs/metrics.md).

All functions take a :class:`~varistiff.results.joint.SimulationResult` (or any mapping of
signals) and return plain floats; ``nan`` means "not defined for this run" (for example no
settling inside the window), never a silent failure.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def _window(r: Any, t0: float | None, t1: float | None) -> np.ndarray:
    t = np.asarray(r["t"])
    m = np.ones_like(t, dtype=bool)
    if t0 is not None:
        m &= t >= t0
    if t1 is not None:
        m &= t <= t1
    return m


def settling_after(t: Any, err: Any, t_from: float, tol: float, t_end=None) -> float:
    """Time after ``t_from`` from which ``|err|`` stays within ``tol`` until ``t_end``
    (s; None: the end): 0 if it is never outside, ``nan`` if it is outside at the end or
    the window holds no sample. ``t``, ``err``: samples of the same length. The settling
    of every metric here (a single joint, a robot's worst joint, a robustness case)."""
    t = np.asarray(t)
    m = _window({"t": t}, t_from, t_end)
    t = t[m]
    outside = np.nonzero(np.abs(np.asarray(err)[m]) > tol)[0]
    if len(t) == 0:
        return float("nan")
    if len(outside) == 0:
        return 0.0
    last = outside[-1]
    if last == len(t) - 1:
        return float("nan")
    return float(t[last + 1] - t_from)


def settling_time(
    r: Any, t_step: float, q_final: float, step_size: float, band: float = 0.02, t_end=None
) -> float:
    """2 % settling time: time after ``t_step`` from which |q - q_final| stays within
    ``band * |step_size|`` until ``t_end`` (s). ``nan`` if it never settles."""
    err = np.asarray(r["q"]) - q_final
    return settling_after(r["t"], err, t_step, band * abs(step_size), t_end)


def overshoot(r: Any, t_step: float, q_start: float, q_final: float, t_end=None) -> float:
    """Overshoot of the link beyond the step target ``q_final`` (rad) of a step from
    ``q_start`` (rad) at ``t_step`` (s), until ``t_end`` (s, None: the end), as a fraction
    of the step size (>= 0; 0 without overshoot). ``r``: a result (signals ``t``, ``q``)."""
    m = _window(r, t_step, t_end)
    q = np.asarray(r["q"])[m]
    size = q_final - q_start
    if size == 0 or len(q) == 0:
        return float("nan")
    return float(max(0.0, np.max((q - q_final) * np.sign(size))) / abs(size))


def deviation_rms(x: Any, axis: int | None = None) -> float:
    """RMS of ``x``'s deviation from its mean (over ``axis``; None: all of ``x``), over
    every element: the residual oscillation of a signal (``nan`` for no sample)."""
    x = np.asarray(x)
    if x.size == 0:
        return float("nan")
    mean = np.mean(x) if axis is None else np.mean(x, axis=axis, keepdims=True)
    return float(np.sqrt(np.mean((x - mean) ** 2)))


def residual_rms(r: Any, t0: float, t1: float | None = None, signal: str = "q") -> float:
    """RMS of a signal's deviation from its mean over [t0, t1]: the residual oscillation
    after a move (rad for q)."""
    return deviation_rms(np.asarray(r[signal])[_window(r, t0, t1)])


def residual_link_oscillation(r: Any, t0: float, t1: float | None = None) -> float:
    """RMS of the link's deviation from the desired link position over [t0, t1] (rad)."""
    m = _window(r, t0, t1)
    return deviation_rms(np.asarray(r["q"])[m] - np.asarray(r["q_d"])[m])


def energy_decay_time(r: Any, t_impact: float, fraction: float = 0.05) -> float:
    """Time after ``t_impact`` until the oscillation energy (kinetic + potential above its
    final value) first stays below ``fraction`` of its peak (s); ``nan`` if never."""
    m = _window(r, t_impact, None)
    t = np.asarray(r["t"])[m]
    e = np.asarray(r["E_kin"])[m] + np.asarray(r["E_pot"])[m]
    if len(e) < 3:
        return float("nan")
    e = e - e[-1]
    peak = np.max(e)
    if peak <= 0:
        return float("nan")
    above = np.nonzero(e > fraction * peak)[0]
    last = above[-1]
    if last == len(t) - 1:
        return float("nan")
    return float(t[last + 1] - t_impact)


def stiffness_variation(r: Any, t0: float | None = None, t1: float | None = None) -> float:
    """max(k_phi) / min(k_phi) (>= 1) over [t0, t1] (s; None: the start, the end)."""
    k = np.asarray(r["k_phi"])[_window(r, t0, t1)]
    if len(k) == 0 or np.min(k) <= 0:
        return float("nan")
    return float(np.max(k) / np.min(k))


def bounds_active_fraction(r: Any) -> float:
    """Fraction of logged steps in which a gain bound was active, in [0, 1] (NaN for an
    empty log)."""
    b = np.asarray(r["bounds_active"])
    return float(np.mean(b > 0.5)) if len(b) else float("nan")


def closed_loop_matrices(j_theta, j_q, k_phi, kp, kd, kt, ks, dg_dq=0.0) -> np.ndarray:
    """A matrices of the linearised closed loop (8)-(9) with controller (12), one per
    element of the (broadcast) arrays ``k_phi`` (N m/rad) and gains ``kp`` (N m/rad),
    ``kd`` (N m s/rad), ``kt``, ``ks`` (1, s); shape (..., 4, 4). ``j_theta``, ``j_q``
    (kg m^2) and ``dg_dq`` (N m/rad) are scalars. States x = (theta, dtheta, q, dq)."""
    arrays = (np.asarray(v, float) for v in (k_phi, kp, kd, kt, ks))
    k, kp, kd, kt, ks = np.broadcast_arrays(*arrays)
    a = np.zeros(k.shape + (4, 4))
    # tau = k (theta - q), dtau = k (dtheta - dq); u = -kp theta - kd dtheta - kt tau - ks dtau
    a[..., 0, 1] = 1.0
    a[..., 2, 3] = 1.0
    a[..., 1, 0] = (-k - kp - kt * k) / j_theta
    a[..., 1, 1] = (-kd - ks * k) / j_theta
    a[..., 1, 2] = (k + kt * k) / j_theta
    a[..., 1, 3] = (ks * k) / j_theta
    a[..., 3, 0] = k / j_q
    a[..., 3, 2] = (-k - dg_dq) / j_q
    return a


def damping_ratios(poles: np.ndarray) -> np.ndarray:
    """Damping ratios -Re(p) / |p| of poles (any shape; 1 for a real pole), sorted along
    the last axis."""
    mag = np.abs(poles)
    zeta = np.where(mag > 0, -poles.real / np.maximum(mag, 1e-300), 1.0)
    zeta = np.where(np.abs(poles.imag) < 1e-12 * np.maximum(mag, 1.0), 1.0, zeta)
    return np.sort(zeta, axis=-1)


def closed_loop_damping(j_theta: float, j_q: float, k_phi: float, gains, dg_dq: float = 0.0):
    """Damping ratios of the linearised closed loop (8)-(9) with controller (12), from the
    eigenvalues of its A matrix (computed here independently of the core's scheduler).
    Returns the sorted damping ratios of the four poles (1 for a real pole)."""
    kp, kd, kt, ks = gains
    poles = np.linalg.eigvals(closed_loop_matrices(j_theta, j_q, k_phi, kp, kd, kt, ks, dg_dq))
    return damping_ratios(poles), poles


#: Steps of a run at which :func:`mean_achieved_damping` evaluates the closed loop (about).
DAMPING_SAMPLES = 200


def mean_achieved_damping(r: Any, j_theta: float, j_q: float) -> float:
    """Mean over logged steps of the smallest closed-loop damping ratio of the linearised
    loop at that step's k_phi and gains (nan where no state feedback is used), over about
    :data:`DAMPING_SAMPLES` evenly spaced state-feedback steps. The eigenvalue problems
    are solved as one stacked ``numpy.linalg.eigvals`` call (the same LAPACK routine per
    matrix as one call each)."""
    kp, kd, kt, ks = (np.asarray(r[g]) for g in ("kp", "kd", "kt", "ks"))
    k = np.asarray(r["k_phi"])
    used = (np.abs(kp) + np.abs(kd) + np.abs(kt) + np.abs(ks)) > 0
    if not np.any(used):
        return float("nan")
    idx = np.nonzero(used)[0]
    idx = idx[:: max(1, len(idx) // DAMPING_SAMPLES)]
    a = closed_loop_matrices(j_theta, j_q, k[idx], kp[idx], kd[idx], kt[idx], ks[idx])
    return float(np.mean(damping_ratios(np.linalg.eigvals(a))[:, 0]))


def run_summary(r: Any, t_move_end: float | None, step: float | None) -> dict[str, float]:
    """The metrics of docs/metrics.md for one single-joint run ``r``: what ``varistiff
    simulate`` writes to summary.json and a sweep records per case. ``t_move_end`` (s):
    the end of the reference's move (None: a hold); ``step`` (rad): the step size (None:
    not a step). ``residual_rms`` (last second) is present only when the run goes past the
    move, ``settling_time`` and ``overshoot`` only for a step."""
    n = r.n_samples
    t_end = float(r["t"][-1]) if n else 0.0
    out = {
        "stiffness_variation": stiffness_variation(r),
        "bounds_active_fraction": bounds_active_fraction(r),
        "achieved_damping": mean_achieved_damping(r, r.params["J_theta"], r.params["J_q"]),
        "E_diss_final": float(r["E_diss"][-1]) if n else float("nan"),
    }
    if t_move_end is not None and t_end > t_move_end:
        q_final = float(r["q_d"][-1])
        out["residual_rms"] = residual_link_oscillation(r, t_end - 1.0)
        if step is not None:
            out["settling_time"] = settling_time(r, t_move_end, q_final, step)
            out["overshoot"] = overshoot(r, t_move_end, 0.0, q_final)
    return out


def robot_run_summary(r: Any, t_move_end: float | None) -> dict[str, Any]:
    """The metrics of :func:`run_summary` for a robot run ``r`` (a
    :class:`~varistiff.RobotResult`), under the same keys: each joint's link measured as a
    single joint's (its own step from q0_i to q1_i), the arm's figure the worst joint's
    (``settling_time``, ``overshoot``, ``residual_rms``: the largest; nan where a joint never
    settles), and every joint's in ``*_per_joint``. ``t_move_end`` (s): the end of the move
    (None: a hold, no step metrics)."""
    n = r.n_samples
    t = np.asarray(r["t"])
    t_end = float(t[-1]) if n else 0.0
    out: dict[str, Any] = {"E_diss_final": float(r["E_diss"][-1]) if n else float("nan")}
    if t_move_end is None or t_end <= t_move_end:
        return out
    q0, q1 = r.params.get("q0"), r.params.get("q1")
    per: dict[str, list[float]] = {"residual_rms": [], "settling_time": [], "overshoot": []}
    for i in range(1, r.n + 1):
        view = {"t": t, "q": r[f"q_{i}"], "q_d": r[f"q_d_{i}"]}
        q_final = float(view["q_d"][-1])
        per["residual_rms"].append(residual_link_oscillation(view, t_end - 1.0))
        if q1 is not None:
            step = float(q1[i - 1]) - float(q0[i - 1])
            per["settling_time"].append(settling_time(view, t_move_end, q_final, step))
            per["overshoot"].append(overshoot(view, t_move_end, float(q0[i - 1]), q_final))
    for key, values in per.items():
        if values:
            out[key] = float(np.max(values))  # nan if any joint is nan: it never settles
            out[f"{key}_per_joint"] = values
    return out

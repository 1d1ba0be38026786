"""The summary metrics of ``varistiff simulate`` (docs/metrics.md) computed on the fly from
a streamed log, segment by segment, in bounded memory.

Exact (equal to the metrics of the whole log): ``stiffness_variation``,
``bounds_active_fraction``, ``E_diss_final``, ``residual_rms`` (over the last second: a
rolling tail of one second of samples is kept), ``settling_time`` and ``overshoot``.
Approximate: ``achieved_damping``, the mean of the smallest closed-loop damping ratio over
about 200 samples: the whole-log metric takes every (n_used // 200)-th sample of the steps
with state feedback, the streamed one every (n_expected // 200)-th logged sample with state
feedback, with n_expected the run's planned sample count.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from varistiff.results import metrics


class RunningMetrics:
    """Accumulates the metrics of ``summary_metrics`` over streamed segments.

    t_move_end: end of the reference's move (s) or None; step: the step size (rad) or None;
    q_final: the reference's final value (rad); expected_samples: planned samples of the run
    (for the damping subsample); J_theta, J_q: inertias (kg m^2) for the damping ratios.
    """

    def __init__(
        self,
        t_move_end: float | None,
        step: float | None,
        q_final: float,
        expected_samples: int,
        j_theta: float,
        j_q: float,
        q_start: float = 0.0,
    ) -> None:
        self.t_move_end, self.step, self.q_final = t_move_end, step, q_final
        self.q_start = q_start
        self.j = (j_theta, j_q)
        self.stride = max(1, int(expected_samples) // 200)
        self.n = 0
        self.k_min, self.k_max = math.inf, -math.inf
        self.n_bounds = 0
        self.e_diss_last = math.nan
        self.t_last = math.nan
        self.q_d_last = math.nan
        self.tail: dict[str, np.ndarray] = {"t": np.empty(0), "e": np.empty(0)}
        self.zetas: list[float] = []
        # settling: time of the first sample after the last one outside the band
        self.last_outside_next: float | None = None
        self.pending_outside = False
        self.any_after = False
        self.over = 0.0

    def update(self, seg: Mapping[str, np.ndarray]) -> None:
        """Folds in one logged segment (arrays ``t`` (s), ``q``, ``q_d`` (rad), ``k_phi``
        (N m/rad), ``bounds_active``, ``E_diss`` (J), ... in time order); empty: no-op."""
        t = np.asarray(seg["t"])
        if len(t) == 0:
            return
        q, q_d, k = np.asarray(seg["q"]), np.asarray(seg["q_d"]), np.asarray(seg["k_phi"])
        i0 = self.n
        self.n += len(t)
        self.k_min = min(self.k_min, float(np.min(k)))
        self.k_max = max(self.k_max, float(np.max(k)))
        self.n_bounds += int(np.count_nonzero(np.asarray(seg["bounds_active"]) > 0.5))
        self.e_diss_last = float(seg["E_diss"][-1])
        self.t_last, self.q_d_last = float(t[-1]), float(q_d[-1])
        self._tail(t, q - q_d)
        self._damping(seg, i0)
        if self.t_move_end is not None:
            self._step(t, q)

    def _tail(self, t: np.ndarray, e: np.ndarray) -> None:
        tt = np.concatenate([self.tail["t"], t])
        ee = np.concatenate([self.tail["e"], e])
        keep = tt >= tt[-1] - 1.0 - 1e-9  # a little more than the metric's window
        self.tail = {"t": tt[keep], "e": ee[keep]}

    def _damping(self, seg: Mapping[str, np.ndarray], i0: int) -> None:
        g = [np.asarray(seg[n]) for n in ("kp", "kd", "kt", "ks")]
        used = (np.abs(g[0]) + np.abs(g[1]) + np.abs(g[2]) + np.abs(g[3])) > 0
        idx = np.arange(i0, i0 + len(used))
        pick = np.nonzero(used & (idx % self.stride == 0))[0]
        k = np.asarray(seg["k_phi"])
        for i in pick:
            gains = (g[0][i], g[1][i], g[2][i], g[3][i])
            self.zetas.append(float(metrics.closed_loop_damping(*self.j, k[i], gains)[0][0]))

    def _step(self, t: np.ndarray, q: np.ndarray) -> None:
        after = t >= self.t_move_end
        if not np.any(after):
            return
        ta, qa = t[after], q[after]
        self.any_after = True
        if self.pending_outside:  # the previous segment ended outside the band
            self.last_outside_next = float(ta[0])
            self.pending_outside = False
        if self.step is not None:
            tol = 0.02 * abs(self.step)
            out = np.nonzero(np.abs(qa - self.q_final) > tol)[0]
            if len(out):
                if out[-1] + 1 < len(ta):
                    self.last_outside_next = float(ta[out[-1] + 1])
                else:
                    self.pending_outside = True
            size = self.q_final - self.q_start
            if size != 0:
                self.over = max(self.over, float(np.max((qa - self.q_final) * np.sign(size))))

    def result(self) -> dict[str, float]:
        """The metrics (same keys as ``simulate_cmd.summary_metrics``)."""
        nan = float("nan")
        out = {
            "stiffness_variation": self.k_max / self.k_min
            if self.n and self.k_min > 0
            else nan,
            "bounds_active_fraction": self.n_bounds / self.n if self.n else nan,
            "achieved_damping": float(np.mean(self.zetas)) if self.zetas else nan,
            "E_diss_final": self.e_diss_last if self.n else nan,
        }
        if self.t_move_end is not None and self.n and self.t_last > self.t_move_end:
            tt, ee = self.tail["t"], self.tail["e"]
            e = ee[tt >= self.t_last - 1.0]
            out["residual_rms"] = float(np.sqrt(np.mean((e - np.mean(e)) ** 2))) if len(e) else nan
            if self.step is not None:
                if not self.any_after:
                    ts = nan
                elif self.pending_outside:
                    ts = nan
                elif self.last_outside_next is None:
                    ts = 0.0
                else:
                    ts = self.last_outside_next - self.t_move_end
                out["settling_time"] = ts
                size = self.q_final - self.q_start
                out["overshoot"] = self.over / abs(size) if size != 0 else nan
        return out

"""The run metrics (docs/metrics.md): the stacked ``mean_achieved_damping`` equals one
eigenvalue problem per step written out here, and ``varistiff simulate``'s summary and a
sweep's row are one implementation (issue 13)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import varistiff as vs
from varistiff.cli.simulate_cmd import summary_metrics
from varistiff.results import metrics as M
from varistiff.sweep.run import joint_metrics


def _loop_damping(r, j_theta: float, j_q: float) -> float:
    """The definition, one 4 x 4 closed loop (8)-(9), (12) per sampled step."""
    kp, kd, kt, ks, k = (np.asarray(r[c]) for c in ("kp", "kd", "kt", "ks", "k_phi"))
    used = np.nonzero((np.abs(kp) + np.abs(kd) + np.abs(kt) + np.abs(ks)) > 0)[0]
    if len(used) == 0:
        return math.nan
    vals = []
    for i in used[:: max(1, len(used) // 200)]:
        a = np.array([
            [0.0, 1.0, 0.0, 0.0],
            [(-k[i] - kp[i] - kt[i] * k[i]) / j_theta, (-kd[i] - ks[i] * k[i]) / j_theta,
             (k[i] + kt[i] * k[i]) / j_theta, ks[i] * k[i] / j_theta],
            [0.0, 0.0, 0.0, 1.0],
            [k[i] / j_q, 0.0, -k[i] / j_q, 0.0],
        ])
        zetas = []
        for p in np.linalg.eigvals(a):
            real = abs(p.imag) < 1e-12 * max(abs(p), 1.0)
            zetas.append(1.0 if real or abs(p) == 0 else -p.real / abs(p))
        vals.append(min(zetas))
    return float(np.mean(vals))


@pytest.mark.parametrize("name", ["qa_joint", "vs_joint", "sea"])
@pytest.mark.parametrize("preset", [0.1, 1.0])
def test_stacked_damping_equals_one_eigenproblem_per_step(name, preset):
    r = vs.simulate(name, "state-feedback", preset=preset, reference=vs.Step(0.0, 0.3, 0.5, 0.5),
                    duration=1.5)
    j_theta, j_q = r.params["J_theta"], r.params["J_q"]
    got = M.mean_achieved_damping(r, j_theta, j_q)
    assert 0.0 < got <= 1.0
    assert got == pytest.approx(_loop_damping(r, j_theta, j_q), rel=1e-12, abs=0)


def test_closed_loop_damping_batched_equals_scalar():
    k = np.array([20.0, 150.0, 900.0])
    g = (np.array([30.0, 5.0, 0.0]), np.array([2.0, 1.0, 0.5]), np.array([0.1, 0.0, -0.2]),
         np.array([0.01, 0.02, 0.0]))
    a = M.closed_loop_matrices(0.1, 0.05, k, *g)
    assert a.shape == (3, 4, 4)
    zeta = M.damping_ratios(np.linalg.eigvals(a))
    for i in range(3):
        z, _ = M.closed_loop_damping(0.1, 0.05, k[i], tuple(x[i] for x in g))
        np.testing.assert_allclose(zeta[i], z, rtol=1e-12, atol=0)


@pytest.mark.parametrize(
    "reference, t_move, step",
    [(vs.Step(0.0, 0.3, 0.5, 0.5), 1.0, 0.3), (vs.Ramp(0.0, 0.3, 0.5, 0.5), 1.0, None),
     (vs.Hold(0.0), None, None)],
)
def test_simulate_summary_and_sweep_row_are_one_implementation(reference, t_move, step):
    r = vs.simulate("vs_joint", "state-feedback", reference=reference, duration=2.0)
    summary = summary_metrics(r, t_move, step)
    kind = type(reference).__name__.lower()
    s = {"reference": kind, "t0": 0.5, "move_duration": 0.5, "amplitude": 0.3}
    row = joint_metrics(r, s)
    assert set(row) == {"settling_time", "overshoot", "residual_rms", "stiffness_variation",
                        "bounds_active_fraction", "achieved_damping", "E_diss_final"}
    for key, value in row.items():
        if key in summary:
            assert value == summary[key], key
        else:
            assert math.isnan(value), key
    assert ("settling_time" in summary) == (kind == "step")
    assert ("residual_rms" in summary) == (kind != "hold")

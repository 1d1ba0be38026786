"""The throw against a model written by hand without ``varistiff.optimal`` (issue 29's
independent comparison; benchmarks/throw_independent.py, docs/optimal-control.md "An
independent model"): the same problem has the same optimum. Coarse grids (the N = 100
figures are the benchmark's)."""

from __future__ import annotations

import numpy as np
import pytest

casadi = pytest.importorskip("casadi")

import varistiff as vs  # noqa: E402

from benchmarks.throw_independent import (  # noqa: E402
    Independent,
    as_solution,
    first_start,
    ours,
    spring,
)


@pytest.mark.parametrize("name", ["qa_joint", "vs_joint"])
def test_hand_written_laws_equal_the_core(name):
    """The hand-written element laws against the core's torque (1e-12 relative)."""
    el = vs.joint(name).element
    phi, sigma = casadi.SX.sym("phi"), casadi.SX.sym("sigma")
    f = casadi.Function("tau", [phi, sigma], [spring(casadi, el.params(), phi, sigma)])
    lo, hi = el.sigma_range
    for p in np.linspace(-0.9, 0.9, 7) * el.phi_max:
        for s in np.linspace(lo, hi, 4):
            assert float(f(p, s)) == pytest.approx(float(el.torque(p, s)), rel=1e-12, abs=1e-12)


def _both(name, intervals, substeps):
    """Both models from the same start, then each from the other's optimum."""
    p = ours(name, intervals, substeps)
    ind = Independent(name, intervals, p.substeps, p.horizon)
    mine = p.solve("variable", max_guesses=1)
    other = ind.solve(*first_start(p))
    there = ind.solve(mine.x.T.copy(), mine.u.T.copy())
    back = p.solve("variable", extra_starts=[as_solution(p, other["x"], other["u"])], guesses=False)
    print(
        f"{name}: ours {mine.value:.8f} (the independent model from it "
        f"{there['value']:.8f}), independent {other['value']:.8f} (ours from it "
        f"{back.value:.8f})"
    )
    assert mine.converged and other["converged"] and there["converged"] and back.converged
    return mine.value, other["value"], there["value"], back.value


@pytest.mark.parametrize(
    ("name", "intervals", "substeps"), [("qa_joint", 20, 2), ("planar_2r", 10, 3)]
)
def test_optima_are_optima_of_both_models(name, intervals, substeps):
    """QA-Joint (link speed) and planar_2r (tip speed) on coarse grids: our optimum is an
    optimum of the hand-written model (started there, IPOPT stays, to 1e-6) and the other
    way round, so the best of both is the same number, within the issue's 1 % and far
    below. (From the same start the two may end in different local optima: 3 % and 1 %
    apart on these grids; at N = 100 the QA-Joint's agree to 3e-7, the benchmark.)"""
    mine, other, there, back = _both(name, intervals, substeps)
    assert there == pytest.approx(mine, rel=1e-6)
    assert back == pytest.approx(other, rel=1e-6)
    assert max(mine, back) == pytest.approx(max(other, there), rel=1e-6)

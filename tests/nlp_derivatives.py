"""The throw NLP's own derivatives against CasADi's AD of the whole NLP, shared by the
joint's and the robot's tests (tests/test_optimal_throw*.py)."""

from __future__ import annotations

from typing import Any

import numpy as np


def check_against_casadis_own(p: Any, kind: str, rng: np.random.Generator) -> int:
    """Asserts that ``p``'s NLP of ``kind`` gets IPOPT's constraint Jacobian and Hessian of
    the Lagrangian equal to CasADi's AD of the whole NLP (to 1e-9 relative, the Jacobian
    function's g to 1e-12), at its first start perturbed by 1e-3 with random multipliers;
    returns the NLP's number of constraint rows."""
    import casadi

    s = p._solver(kind)
    nlp, d = s["nlp"], s["derivatives"]
    x0, u0 = p._guesses(kind)[0]
    w0 = np.concatenate([x0.ravel(order="F"), u0.ravel(order="F")])
    w0 = w0 + 1e-3 * rng.standard_normal(w0.size)
    lam_g = rng.standard_normal(s["lbg"].size)
    w, g, f = nlp["x"], nlp["g"], nlp["f"]
    lf = casadi.MX.sym("lf")
    lg = casadi.MX.sym("lg", g.shape[0])
    ref_j = casadi.Function("j", [w], [casadi.jacobian(g, w)])
    ref_h = casadi.Function("h", [w, lf, lg],
                            [casadi.triu(casadi.hessian(lf * f + casadi.dot(lg, g), w)[0])])
    p0 = casadi.DM(0, 1)
    gj, mine_j = d["jac_g"](w0, p0)
    assert np.allclose(np.asarray(gj).ravel(), np.asarray(casadi.Function(
        "g", [w], [g])(w0)).ravel(), rtol=0, atol=1e-12)
    mine_h = d["hess_lag"](w0, p0, 0.7, lam_g)
    for mine, ref in ((mine_j, ref_j(w0)), (mine_h, ref_h(w0, 0.7, lam_g))):
        a, b = np.asarray(casadi.densify(mine)), np.asarray(casadi.densify(ref))
        assert a.shape == b.shape
        assert np.abs(a - b).max() <= 1e-9 * max(np.abs(b).max(), 1.0), (kind, a.shape)
    return s["lbg"].size

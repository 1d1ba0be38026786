"""The throw against an independently written model (issue 29: "the same problem ... a
CasADi model written without our derivatives: our solve at least as fast, and the same
optimum within 1 %"; docs/optimal-control.md, "An independent model").

    python -m benchmarks.throw_independent [--system qa_joint|vs_joint|planar_2r] [--intervals N]
        [--substeps M] [--paired] [--no-cross] [--rounds K] [--json F]

The independent model is written here by hand from the joint's and the URDF's parameters,
without ``varistiff.optimal`` (neither its element laws ``elements.py`` nor its link
dynamics ``links.py``) and without the core: the element law in closed form (QA-Joint:
tau = 2 a exp(-b sigma) sinh(b phi); VS-Joint's circular cam: tau = k (sigma + f) f',
f = rho - sqrt(rho^2 - r^2 phi^2)), and planar_2r's links as the textbook two-link arm in
the vertical x-z plane (link 1: m1 = 2 kg, centre of mass c1 = 0.25 m, I1 = 0.04211666667
kg m^2 about it; link 2: m2 = 1 kg, c2 = 0.25 m, I2 = 0.02105833333 kg m^2, joint 2 at
l1 = 0.5 m, the tip l2 = 0.5 m beyond it; q = 0 hanging down, gravity 9.81 m/s^2):

    M11 = I1 + m1 c1^2 + I2 + m2 (l1^2 + c2^2 + 2 l1 c2 cos q2)
    M12 = I2 + m2 (c2^2 + l1 c2 cos q2),    M22 = I2 + m2 c2^2
    h1 = -m2 l1 c2 sin q2 (2 dq1 dq2 + dq2^2),    h2 = m2 l1 c2 sin q2 dq1^2
    g1 = (m1 c1 + m2 l1) g sin q1 + m2 c2 g sin(q1 + q2),    g2 = m2 c2 g sin(q1 + q2)
    v_tip,x = -l1 cos q1 dq1 - l2 cos(q1 + q2) (dq1 + dq2).

The NLP is the same problem as ``ThrowProblem`` (the variable-stiffness throw, reduced
model, T = 0.4 s): multiple shooting, N intervals of M classical RK4 substeps, the same
bounds and path constraints (torque, motor speed and deflection at every substep end,
the adjuster law, the start at rest with free presets; planar_2r: the adjuster bound
|sigma_d - sigma| <= dsigma_max T_a at the nodes and the 0.5 % deflection margin), in
physical units, written as one SX graph (CasADi's AD for the derivatives, IPOPT with the
same options). Both solves start from the same point: ``ThrowProblem``'s first start.
Reports both optima, their relative difference and the solve times (wall and CPU), and
per IPOPT iteration the CPU, the CPU in the Hessian, the constraint Jacobian and the
constraints, and the rest (IPOPT's own linear algebra and CasADi's overhead).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import time

import numpy as np

G = 9.81
#: planar_2r's parameters, read off python/varistiff/data/robots/planar_2r.urdf by hand.
M1, C1, I1, L1 = 2.0, 0.25, 0.04211666667, 0.5
M2, C2, I2, L2 = 1.0, 0.25, 0.02105833333, 0.5
T_A = 0.01  # the kinematic adjuster's time constant (s), the core's default
IPOPT = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False,
         "ipopt.max_iter": 1000, "ipopt.tol": 1e-8, "ipopt.mu_strategy": "adaptive",
         "ipopt.constr_viol_tol": 1e-9}


def spring(ca, element_params: dict, phi, sigma):
    """The element's torque tau(phi, sigma) (N m), by hand (QA-Joint or circular cam)."""
    p = element_params
    if p["kind"] == "quasi_antagonistic":
        return 2.0 * p["a"] * ca.exp(-p["b"] * sigma) * ca.sinh(p["b"] * phi)
    if p["kind"] == "cam_roller" and p["profile"] == "circular_groove":
        rho, r = p["rho"], p["radius"]
        root = ca.sqrt(rho * rho - r * r * phi * phi)
        return p["k"] * (sigma + rho - root) * (r * r * phi / root)
    raise ValueError(f"no hand-written law for {p}")


def planar_2r_links(ca, q, dq, tau):
    """ddq of planar_2r's links under joint torques tau (closed form above)."""
    c2, s2 = ca.cos(q[1]), ca.sin(q[1])
    s1, s12 = ca.sin(q[0]), ca.sin(q[0] + q[1])
    m11 = I1 + M1 * C1 ** 2 + I2 + M2 * (L1 ** 2 + C2 ** 2 + 2 * L1 * C2 * c2)
    m12 = I2 + M2 * (C2 ** 2 + L1 * C2 * c2)
    m22 = I2 + M2 * C2 ** 2
    h1 = -M2 * L1 * C2 * s2 * (2 * dq[0] * dq[1] + dq[1] ** 2)
    h2 = M2 * L1 * C2 * s2 * dq[0] ** 2
    g1 = (M1 * C1 + M2 * L1) * G * s1 + M2 * C2 * G * s12
    g2 = M2 * C2 * G * s12
    r1, r2 = tau[0] - h1 - g1, tau[1] - h2 - g2
    det = m11 * m22 - m12 * m12
    return ca.vertcat((m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det)


def planar_2r_tip_vx(ca, q, dq):
    """The tip's x velocity (m/s)."""
    return -L1 * ca.cos(q[0]) * dq[0] - L2 * ca.cos(q[0] + q[1]) * (dq[0] + dq[1])


class Independent:
    """The variable-stiffness throw of ``system`` ("qa_joint", "vs_joint" or "planar_2r"
    with vs_joint in both joints), written by hand. States per node (theta, q, sigma,
    dtheta, dq), blocks of n; controls (tau_m, sigma_d)."""

    def __init__(self, system: str, intervals: int, substeps: int, horizon: float = 0.4,
                 scaled: bool = True, paired: bool = False):
        import casadi as ca
        import varistiff as vs  # the joints' parameters only (not their laws)

        self.robot = system == "planar_2r"
        j = vs.joint("vs_joint" if self.robot else system)
        self.n = n = 2 if self.robot else 1
        self.params = j.element.params()
        lo, hi = (float(s) for s in j.element.sigma_range)
        inr, lim = j.inertias, j.limits
        jt, jq = inr["J_theta"], inr["J_q"]
        tmax, dmax, vmax = lim["tau_theta_max"], lim["dtheta_max"], lim["dsigma_max"]
        pmax = float(j.element.phi_max) * (0.995 if self.robot else 1.0)
        N, M = intervals, substeps
        h = horizon / N / M

        x, u = ca.SX.sym("x", 5 * n), ca.SX.sym("u", 2 * n)
        th, q, sg, dth, dq = (x[i * n:(i + 1) * n] for i in range(5))
        tm, sd = u[:n], u[n:]
        tau = ca.vertcat(*[spring(ca, self.params, th[i] - q[i], sg[i]) for i in range(n)])
        if self.robot:
            ddq = planar_2r_links(ca, q, dq, tau)
            dsg = (sd - sg) / T_A
        else:
            ddq = tau / jq
            dsg = vmax * ca.tanh((sd - sg) / (vmax * T_A))
        f = ca.Function("f", [x, u], [ca.vertcat(dth, dq, dsg, (tm - tau) / jt, ddq)])

        # the unknowns: physical, or scaled (tau_m by tau_theta_max, sigma and sigma_d to
        # [0, 1] over the range: unscaled, IPOPT does not converge on the QA-Joint)
        one = np.ones(n)
        sx = np.concatenate([one, one, (hi - lo) * one, one, one]) if scaled else np.ones(5 * n)
        ox = np.concatenate([0 * one, 0 * one, lo * one, 0 * one, 0 * one]) if scaled else \
            np.zeros(5 * n)
        su = np.concatenate([tmax * one, (hi - lo) * one]) if scaled else np.ones(2 * n)
        ou = np.concatenate([0 * one, lo * one]) if scaled else np.zeros(2 * n)
        self.sx, self.ox, self.su, self.ou = sx, ox, su, ou
        Xs = ca.SX.sym("X", 5 * n, N + 1)
        Us = ca.SX.sym("U", 2 * n, N)
        X = ca.repmat(ca.DM(ox), 1, N + 1) + ca.repmat(ca.DM(sx), 1, N + 1) * Xs
        U = ca.repmat(ca.DM(ou), 1, N) + ca.repmat(ca.DM(su), 1, N) * Us
        g, lbg, ubg = [], [], []

        def bound(e, lo_, hi_):
            g.append(e)
            lbg.extend([lo_] * e.numel())
            ubg.extend([hi_] * e.numel())

        def limit(e, lim):  # |e| <= lim: one row, or two as ThrowProblem writes it
            if not paired:
                bound(e, -lim, lim)
                return
            for i in range(e.numel()):
                bound(ca.vertcat(e[i] - lim, -e[i] - lim), -math.inf, 0.0)

        for k in range(N):
            xk = X[:, k]
            for s in range(M):
                k1 = f(xk, U[:, k])
                k2 = f(xk + 0.5 * h * k1, U[:, k])
                k3 = f(xk + 0.5 * h * k2, U[:, k])
                k4 = f(xk + h * k3, U[:, k])
                xk = xk + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
                if s < M - 1:  # inside the interval: deflection and motor speed
                    limit(xk[:n] - xk[n:2 * n], pmax)
                    limit(xk[3 * n:4 * n], dmax)
            bound(xk - X[:, k + 1], 0.0, 0.0)
        first = 0 if self.robot else 1
        for k in range(first, N + 1):
            limit(X[:n, k] - X[n:2 * n, k], pmax)
        if self.robot:
            for k in range(N):
                bound(U[n:, k] - X[2 * n:3 * n, k], -vmax * T_A, vmax * T_A)
            # the start at rest at q0 = 0: no gravity torque, the springs relaxed
            bound(ca.vertcat(*[spring(ca, self.params, X[i, 0], X[2 * n + i, 0])
                               for i in range(n)]), 0.0, 0.0)
            value = planar_2r_tip_vx(ca, X[n:2 * n, N], X[4 * n:, N])
        else:
            value = X[4 * n, N]
        lbX = np.full((5 * n, N + 1), -np.inf)
        ubX = np.full((5 * n, N + 1), np.inf)
        lbX[:, 0] = ubX[:, 0] = 0.0  # at rest at q = 0
        if self.robot:
            lbX[:n, 0], ubX[:n, 0] = -np.inf, np.inf  # the motors where the springs hold
        lbX[2 * n:3 * n, :], ubX[2 * n:3 * n, :] = lo, hi
        lbX[3 * n:4 * n, 1:], ubX[3 * n:4 * n, 1:] = -dmax, dmax
        lbU = np.vstack([np.full((n, N), -tmax), np.full((n, N), lo)])
        ubU = np.vstack([np.full((n, N), tmax), np.full((n, N), hi)])
        self.scale = dmax * (L1 + L2) if self.robot else dmax
        w = ca.vertcat(ca.vec(Xs), ca.vec(Us))
        self.value = ca.Function("value", [w], [value])
        lbX, ubX = (lbX - ox[:, None]) / sx[:, None], (ubX - ox[:, None]) / sx[:, None]
        lbU, ubU = (lbU - ou[:, None]) / su[:, None], (ubU - ou[:, None]) / su[:, None]
        t0 = time.perf_counter()
        self.solver = ca.nlpsol("independent", "ipopt",
                                {"x": w, "f": -value / self.scale, "g": ca.vertcat(*g)},
                                dict(IPOPT, expand=True))
        self.build_time = time.perf_counter() - t0
        self.lbx = np.concatenate([lbX.ravel(order="F"), lbU.ravel(order="F")])
        self.ubx = np.concatenate([ubX.ravel(order="F"), ubU.ravel(order="F")])
        self.lbg, self.ubg = np.array(lbg), np.array(ubg)
        self.shape = (5 * n, N + 1, 2 * n, N)

    def solve(self, x0: np.ndarray, u0: np.ndarray) -> dict:
        """Solves from the physical guess (x0: 5n x (N + 1), u0: 2n x N)."""
        x0 = (x0 - self.ox[:, None]) / self.sx[:, None]
        u0 = (u0 - self.ou[:, None]) / self.su[:, None]
        w0 = np.concatenate([x0.ravel(order="F"), u0.ravel(order="F")])
        t0, c0 = time.perf_counter(), time.process_time()
        r = self.solver(x0=w0, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        st = self.solver.stats()
        self.last_stats = st
        w = np.asarray(r["x"]).ravel()
        g = np.asarray(r["g"]).ravel()
        viol = max(np.maximum(self.lbx - w, 0).max(), np.maximum(w - self.ubx, 0).max(),
                   np.maximum(self.lbg - g, 0).max(), np.maximum(g - self.ubg, 0).max())
        nx, n1, nu, N = self.shape
        X = self.ox[:, None] + self.sx[:, None] * w[:nx * n1].reshape((nx, n1), order="F")
        U = self.ou[:, None] + self.su[:, None] * w[nx * n1:].reshape((nu, N), order="F")
        return {"value": float(self.value(w)), "converged": bool(st["success"]),
                "status": st["return_status"], "iterations": int(st["iter_count"]),
                "max_violation": float(viol), "wall_s": wall, "cpu_s": cpu,
                **per_iteration(st, cpu),
                "sigma_start": X[2 * self.n:3 * self.n, 0].tolist(), "x": X, "u": U}


def per_iteration(st: dict, cpu: float) -> dict:
    """CPU per IPOPT iteration and the CPU per iteration in the Hessian, the constraint
    Jacobian and the constraints, and the rest (ms), from the solver's statistics."""
    it = max(int(st.get("iter_count", 0)), 1)
    out = {"cpu_ms_per_iteration": 1e3 * cpu / it}
    rest = out["cpu_ms_per_iteration"]
    for key, fn in (("hess", "nlp_hess_l"), ("jac_g", "nlp_jac_g"), ("g", "nlp_g"),
                    ("f", "nlp_f"), ("grad_f", "nlp_grad_f")):
        out[f"{key}_ms_per_iteration"] = v = 1e3 * st.get(f"t_proc_{fn}", math.nan) / it
        rest -= v if math.isfinite(v) else 0.0
    out["rest_ms_per_iteration"] = rest
    return out


def ours(system: str, intervals: int, substeps: int, horizon: float = 0.4):
    """varistiff's problem (``ThrowProblem``) on the same system."""
    import varistiff as vs
    from varistiff.optimal.throw import ThrowProblem

    s = vs.robot("planar_2r") if system == "planar_2r" else vs.joint(system)
    return ThrowProblem(s, horizon=horizon, intervals=intervals, substeps=substeps,
                        objective="tip-speed" if system == "planar_2r" else "link-speed")


def first_start(p) -> tuple[np.ndarray, np.ndarray]:
    """``ThrowProblem``'s first start of the variable problem, in physical units."""
    x, u = p._guesses("variable")[0]
    n = p.n
    lo, w = p._sigma_scale()
    x, u = x.copy(), u.copy()
    x[2 * n:3 * n] = lo[:, None] + w[:, None] * x[2 * n:3 * n]
    u[:n] *= p._lim["tau_theta_max"][:, None]
    u[n:] = lo[:, None] + w[:, None] * u[n:]
    return x, u


def as_solution(p, x: np.ndarray, u: np.ndarray):
    """Physical nodes and controls (5n x (N + 1), 2n x N) as a start of ``p``."""
    from varistiff.optimal.throw import Solution

    return Solution("variable", math.nan, np.linspace(0, p.horizon, p.intervals + 1), x.T.copy(),
                    u.T.copy(), False, math.nan, "", 0, 0, 0.0)


def compare(system: str, intervals: int, substeps: int | None = None,
            scaled: bool = True, cross: bool = True, paired: bool = False) -> dict:
    """Both solves from the same start: values, their difference, times; with ``cross``
    each model also started from the other's optimum (where the two optima differ: is
    each a local optimum of the other model?)."""
    p = ours(system, intervals, substeps)
    t0 = time.perf_counter()
    p._solver("variable")
    build_ours = time.perf_counter() - t0
    w0, c0 = time.perf_counter(), time.process_time()
    mine = p.solve("variable", max_guesses=1)
    ours_wall, ours_cpu = time.perf_counter() - w0, time.process_time() - c0
    ours_stats = p._solver("variable")["solver"].stats()
    ind = Independent(system, intervals, p.substeps, p.horizon, scaled, paired)
    other = ind.solve(*first_start(p))
    crossed = {}
    if cross:
        x_ours = mine.x.T.copy()
        crossed["independent_from_ours"] = {
            k: v for k, v in ind.solve(x_ours, mine.u.T.copy()).items() if k not in "xu"}
        back = p.solve("variable", extra_starts=[as_solution(p, other["x"], other["u"])],
                       guesses=False)
        crossed["ours_from_independent"] = {
            "value": back.value, "converged": back.converged, "iterations": back.iterations}
    other = {k: v for k, v in other.items() if k not in "xu"}
    return {
        "system": system, "intervals": intervals, "substeps": p.substeps,
        "ours": {"value": mine.value, "converged": mine.converged,
                 "iterations": mine.iterations, "max_violation": mine.max_violation,
                 "wall_s": ours_wall, "cpu_s": ours_cpu, "build_wall_s": build_ours,
                 **per_iteration(ours_stats, ours_cpu),
                 "sigma_start": mine.sigma_start.tolist(),
                 "rows": int(p._solver("variable")["lbg"].size)},
        "independent": dict(other, build_wall_s=ind.build_time, scaled=scaled, paired=paired,
                            rows=int(ind.lbg.size)),
        "relative_difference": (mine.value - other["value"]) / abs(other["value"]),
        "cross": crossed,
        "load_average": os.getloadavg(),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--system", default="planar_2r",
                    choices=("qa_joint", "vs_joint", "planar_2r"))
    ap.add_argument("--intervals", type=int, default=100)
    ap.add_argument("--substeps", type=int, default=None)
    ap.add_argument("--json", default=None)
    ap.add_argument("--unscaled", action="store_true",
                    help="the independent model's unknowns in physical units")
    ap.add_argument("--paired", action="store_true",
                    help="the independent model's two-sided path and node bounds as two "
                    "one-sided rows each, as ThrowProblem writes them (the same NLP rows)")
    ap.add_argument("--no-cross", action="store_true",
                    help="skip the solves of each model from the other's optimum")
    ap.add_argument("--rounds", type=int, default=1,
                    help="repeat both solves K times in this process (the cross solves in the "
                    "first round only) and report the medians per iteration: on a shared "
                    "machine one round's figures move by 10 to 20 %%")
    a = ap.parse_args()
    out = compare(a.system, a.intervals, a.substeps, not a.unscaled, cross=not a.no_cross,
                  paired=a.paired)
    if a.rounds > 1:
        runs = [out] + [compare(a.system, a.intervals, a.substeps, not a.unscaled, cross=False,
                                paired=a.paired) for _ in range(a.rounds - 1)]
        key = "cpu_ms_per_iteration"
        mine = [r["ours"][key] for r in runs]
        theirs = [r["independent"][key] for r in runs]
        out["rounds"] = {
            "ours_ms_per_iteration": mine, "independent_ms_per_iteration": theirs,
            "ours_median": statistics.median(mine),
            "independent_median": statistics.median(theirs),
            "ratio_median": statistics.median(m / t for m, t in zip(mine, theirs, strict=True)),
            "ours_cpu_s": [r["ours"]["cpu_s"] for r in runs],
            "independent_cpu_s": [r["independent"]["cpu_s"] for r in runs],
        }
    text = json.dumps(out, indent=2)
    print(text)
    if a.json:
        with open(a.json, "w") as fh:
            fh.write(text + "\n")


if __name__ == "__main__":
    main()

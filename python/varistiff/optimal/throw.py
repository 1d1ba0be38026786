"""The fastest throw: the optimal control problem of docs/optimal-control.md.

On a joint (the core's reduced model (6) or full model (4), no gravity, no losses), find
the motor torque tau_m and the adjuster set-point sigma_d, piecewise constant over N
intervals of the horizon T, and the preset sigma(0) (free: the adjuster is set before the
throw), that maximise the link speed dq(T), starting at rest, subject to

* |tau_m| <= tau_theta_max, sigma_d in the sigma range;
* |dtheta| <= dtheta_max and |phi| <= phi_max(sigma) at every integration substep;
* the adjuster as the simulator's kinematic law, dsigma = v tanh((sigma_d - sigma)/(v T_a))
  with v = dsigma_max (so |dsigma| <= dsigma_max holds by construction) and T_a the core's
  default time constant.

Multiple shooting, with each interval integrated by M classical RK4 substeps (the
simulator's integrator), solved by IPOPT with exact first and second derivatives from
CasADi's algorithmic differentiation of the element laws (:mod:`.elements`). Three
problems answer the designer's question: ``variable`` (the above), ``fixed`` (sigma_d held
at the free preset sigma(0): the best fixed stiffness, optimised over the preset) and
``rigid`` (the link stiffly attached to the same motor, inertia J_theta + J_q).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from varistiff.config import defaults
from varistiff.errors import ConvergenceError, InfeasibleError, ParameterError
from varistiff.optimal import elements as ca_elements
from varistiff.optimal import require_casadi

OBJECTIVES = ("link-speed", "tip-speed", "distance")
#: Objectives implemented for a single joint.
JOINT_OBJECTIVES = ("link-speed",)
MODELS = ("reduced", "full")
#: Largest integration substep (s): intervals are split into ceil(dt / this) RK4 steps.
MAX_SUBSTEP = 2e-3
#: A solution is converged when IPOPT succeeds and no constraint is violated by more.
FEASIBILITY_TOL = 1e-6


@dataclass
class Solution:
    """One solved problem. ``t`` (N + 1 nodes, s); ``x`` (N + 1 rows of theta, q, sigma,
    dtheta, dq; rigid: theta = q, sigma = nan); ``u`` (N rows of tau_m (N m), sigma_d);
    ``value``: dq(T) (rad/s)."""

    kind: str
    value: float
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    converged: bool
    max_violation: float
    status: str
    starts: int
    converged_starts: int
    solve_time: float
    iterations: int = 0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def sigma0(self) -> float:
        """The preset at the start (sigma unit)."""
        return float(self.x[0, 2])


def _check(name: str, value: float, lo: float, hi: float, open_lo: bool = True) -> float:
    v = float(value)
    bad = not math.isfinite(v) or v > hi or (v <= lo if open_lo else v < lo)
    if bad:
        rng = f"({lo:g}, {hi:g}]" if open_lo else f"[{lo:g}, {hi:g}]"
        raise ParameterError(f"{name} = {value} is outside the valid range {rng}", name, v, lo, hi)
    return v


class ThrowProblem:
    """The throw on ``joint`` (a :class:`~varistiff.joints.Joint`).

    horizon: T (s, in (0, 10]); intervals: N (2..2000); model: ``"reduced"`` or ``"full"``;
    objective: ``"link-speed"``; limits: overrides of the joint's ``tau_theta_max`` (N m,
    > 0, finite), ``dtheta_max`` (rad/s, > 0, may be inf), ``dsigma_max`` (sigma unit/s,
    > 0, may be inf); release_angle: q(T) (rad) required at the release, None: free;
    substeps: RK4 steps per interval (None: interval / 2 ms rounded up).
    """

    def __init__(
        self,
        joint: Any,
        horizon: float = 0.4,
        intervals: int = 100,
        model: str = "reduced",
        objective: str = "link-speed",
        limits: dict[str, float] | None = None,
        release_angle: float | None = None,
        substeps: int | None = None,
    ) -> None:
        if objective not in OBJECTIVES:
            raise ParameterError(
                f"objective = {objective!r} is unknown: valid are {', '.join(OBJECTIVES)}",
                "objective",
            )
        if objective not in JOINT_OBJECTIVES:
            raise ParameterError(
                f"objective = {objective!r} is not implemented for a joint yet: valid is "
                f"{', '.join(JOINT_OBJECTIVES)}",
                "objective",
            )
        if model not in MODELS:
            raise ParameterError(
                f"model = {model!r} is unknown: valid are {', '.join(MODELS)}", "model"
            )
        self.joint = joint
        self.horizon = _check("horizon", horizon, 0.0, 10.0)
        if isinstance(intervals, bool) or int(intervals) != intervals or not 2 <= intervals <= 2000:
            raise ParameterError(
                f"intervals = {intervals} is outside the valid range [2, 2000]",
                "intervals", intervals, 2, 2000,
            )
        self.intervals = int(intervals)
        self.model = model
        self.objective = objective
        lim = dict(joint.limits)
        for k, v in (limits or {}).items():
            if k not in lim:
                raise ParameterError(f"limit {k!r} is unknown: valid are {', '.join(lim)}", k)
            if v is not None:
                lim[k] = float(v)
        for k, v in lim.items():
            if math.isnan(v) or v <= 0.0:
                raise ParameterError(f"{k} = {v} is outside the valid range (0, inf]", k, v, 0.0)
        if not math.isfinite(lim["tau_theta_max"]):
            raise ParameterError(
                "tau_theta_max = inf: the throw needs a finite motor torque limit",
                "tau_theta_max", lim["tau_theta_max"],
            )
        self.limits = lim
        self.release_angle = (
            None if release_angle is None else _check("release_angle", release_angle, -1e3, 1e3,
                                                      open_lo=False)
        )
        dt = self.horizon / self.intervals
        self.substeps = int(substeps) if substeps is not None else max(
            1, math.ceil(dt / MAX_SUBSTEP - 1e-9))
        if not 1 <= self.substeps <= 1000:
            raise ParameterError(f"substeps = {substeps} is outside [1, 1000]", "substeps")
        el = joint.element
        ca_elements.check_supported(el)
        self.element = el
        self.sigma_range = tuple(float(s) for s in el.sigma_range)
        self.adjuster_time_constant = float(defaults("adjuster", "kinematic")["time_constant"])
        self._solvers: dict[str, Any] = {}
        self._spring: Any = None

    # ---------------------------------------------------------------- model
    @property
    def dt(self) -> float:
        """Interval length T / N (s): the control period of the replay."""
        return self.horizon / self.intervals

    def _sigma_scale(self) -> tuple[float, float]:
        lo, hi = self.sigma_range
        return lo, (hi - lo) if hi > lo else 1.0

    def rhs(self, ca: Any, x: Any, u: Any) -> Any:
        """dx/dt of the joint, x = (theta, q, z, dtheta, dq) with sigma = lo + w z,
        u = (tau_m, z_d) (the core's plant, docs/optimal-control.md)."""
        inr = self.joint.inertias
        jt, jq = inr["J_theta"], inr["J_q"]
        lo, w = self._sigma_scale()
        theta, q, z, dtheta, dq = (x[i] for i in range(5))
        tau_m, zd = u[0], u[1]
        sigma = lo + w * z
        phi = theta - q
        if self._spring is None:
            self._spring = ca_elements.spring_function(self.element)
        tau, _, _, j_r, dj_r = self._spring(phi, sigma)
        e = w * (zd - z)
        v, ta = self.limits["dsigma_max"], self.adjuster_time_constant
        dsigma = v * ca.tanh(e / (v * ta)) if math.isfinite(v) else e / ta
        if self.model == "reduced":
            ddtheta = (tau_m - tau) / jt
            ddq = tau / jq
        else:
            alpha = inr["gear_ratio"] / (inr["gear_ratio"] + 1.0)
            jr_in = inr["J_r"]
            jphi = alpha * alpha * inr["J_c"] + jr_in * j_r * j_r
            dphi = dtheta - dq
            c = 0.5 * (2.0 * jr_in * j_r * dj_r) * dphi * dphi
            f_theta = tau_m - tau - c
            f_q = tau + c
            det = jt * jq + jphi * (jt + jq)
            ddtheta = ((jq + jphi) * f_theta + jphi * f_q) / det
            ddq = (jphi * f_theta + (jt + jphi) * f_q) / det
        return ca.vertcat(dtheta, dq, dsigma / w, ddtheta, ddq)

    def _step_function(self, ca: Any, rigid: bool) -> Any:
        """One interval: M RK4 substeps. Returns (x_next, path) with path <= 0 holding
        the deflection and motor-speed constraints at every substep end."""
        nx = 2 if rigid else 5
        x, u = ca.SX.sym("x", nx), ca.SX.sym("u", 1 if rigid else 2)
        tmax = self.limits["tau_theta_max"]
        dmax = self.limits["dtheta_max"]
        inr = self.joint.inertias
        if rigid:
            j = inr["J_theta"] + inr["J_q"]

            def f(xx):
                return ca.vertcat(xx[1], tmax * u[0] / j)
        else:
            uu = ca.vertcat(tmax * u[0], u[1])

            def f(xx):
                return self.rhs(ca, xx, uu)
        h = self.dt / self.substeps
        lo, w = self._sigma_scale()
        path = []
        xk = x
        for i in range(self.substeps):
            k1 = f(xk)
            k2 = f(xk + 0.5 * h * k1)
            k3 = f(xk + 0.5 * h * k2)
            k4 = f(xk + h * k3)
            xk = xk + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if i == self.substeps - 1:
                break  # the interval's end is the next node: bounded there, in the NLP
            if rigid:
                speed = xk[1]
            else:
                speed = xk[3]
                phi = xk[0] - xk[1]
                pmax = ca_elements.phi_max_expr(self.element, lo + w * xk[2])
                path += [phi - pmax, -phi - pmax]
            if math.isfinite(dmax):
                path += [speed / dmax - 1.0, -speed / dmax - 1.0]
        return ca.Function("F", [x, u], [xk, ca.vertcat(*path) if path else ca.SX(0, 1)])

    def _solver(self, kind: str) -> dict[str, Any]:
        """The NLP of ``kind``; "variable" and "fixed" share one solver and differ in the
        bounds of the constraint sigma_d = sigma(0) (free, or equal)."""
        if kind in self._solvers:
            return self._solvers[kind]
        if kind in ("variable", "fixed") and ("variable" in self._solvers or
                                              "fixed" in self._solvers):
            other = self._solvers.get("variable") or self._solvers["fixed"]
            s = dict(other)
            s["lbg"], s["ubg"] = other["lbg"].copy(), other["ubg"].copy()
            a, b = s["hold_rows"]  # (0, 0) without an adjuster: nothing to hold
            free = kind == "variable"
            s["lbg"][a:b] = -np.inf if free else 0.0
            s["ubg"][a:b] = np.inf if free else 0.0
            self._solvers[kind] = s
            return s
        ca = require_casadi()
        rigid = kind == "rigid"
        n = self.intervals
        nx, nu = (2, 1) if rigid else (5, 2)
        F = self._step_function(ca, rigid)
        X = ca.MX.sym("X", nx, n + 1)
        U = ca.MX.sym("U", nu, n)
        xn, path = F.map(n)(X[:, :n], U)
        g = [ca.vec(xn - X[:, 1:])]
        lbg = [np.zeros(nx * n)]
        ubg = [np.zeros(nx * n)]
        npath = path.shape[0] * n
        if npath:
            g.append(ca.vec(path))
            lbg.append(np.full(npath, -np.inf))
            ubg.append(np.zeros(npath))
        if not rigid:  # the deflection limit at the nodes (linear in the states)
            lo, wz = self._sigma_scale()
            phi = X[0, 1:] - X[1, 1:]
            pmax = ca_elements.phi_max_expr(self.element, lo + wz * X[2, 1:])
            g.append(ca.vec(ca.vertcat(phi - pmax, -phi - pmax)))
            lbg.append(np.full(2 * n, -np.inf))
            ubg.append(np.zeros(2 * n))
        hold_rows = (0, 0)
        adjustable = self.sigma_range[1] > self.sigma_range[0]
        if not rigid and adjustable:  # sigma_d = sigma(0): equal ("fixed") or free
            a = sum(len(b) for b in lbg)
            hold_rows = (a, a + n)
            g.append(ca.vec(U[1, :] - X[2, 0]))
            free = kind == "variable"
            lbg.append(np.full(n, -np.inf if free else 0.0))
            ubg.append(np.full(n, np.inf if free else 0.0))
        if self.release_angle is not None:
            g.append(X[0 if rigid else 1, n] - self.release_angle)  # q(T)
            lbg.append(np.zeros(1))
            ubg.append(np.zeros(1))
        dmax = self.limits["dtheta_max"]
        vref = dmax if math.isfinite(dmax) else 1.0
        speed = X[nx - 1, n]
        w = ca.vertcat(ca.vec(X), ca.vec(U))
        nlp = {"x": w, "f": -speed / vref, "g": ca.vertcat(*g)}
        opts = {
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "print_time": False,
            "expand": True,
            # a start whose rollout leaves an element's domain evaluates to NaN once: IPOPT
            # backs off; the warning would break the CLI's one line on stderr
            "show_eval_warnings": False,
            "ipopt.max_iter": 1000,
            "ipopt.tol": 1e-8,
            "ipopt.mu_strategy": "adaptive",
            "ipopt.constr_viol_tol": 1e-9,
        }
        solver = ca.nlpsol(f"throw_{kind}", "ipopt", nlp, opts)
        # bounds: start at rest (the preset free), controls in range
        lbX = np.full((nx, n + 1), -np.inf)
        ubX = np.full((nx, n + 1), np.inf)
        lbX[:, 0] = ubX[:, 0] = 0.0
        if math.isfinite(dmax):  # the motor speed limit at the nodes
            spd = 1 if rigid else 3
            lbX[spd, 1:], ubX[spd, 1:] = -dmax, dmax
        if not rigid:
            z_hi = 1.0 if self.sigma_range[1] > self.sigma_range[0] else 0.0
            lbX[2, :], ubX[2, :] = 0.0, z_hi
        lbU = np.full((nu, n), -1.0)
        ubU = np.full((nu, n), 1.0)
        if not rigid:
            lbU[1, :], ubU[1, :] = 0.0, z_hi
        s = {
            "solver": solver,
            "F": F,
            "nx": nx,
            "nu": nu,
            "lbx": np.concatenate([lbX.ravel(order="F"), lbU.ravel(order="F")]),
            "ubx": np.concatenate([ubX.ravel(order="F"), ubU.ravel(order="F")]),
            "lbg": np.concatenate(lbg),
            "ubg": np.concatenate(ubg),
            "hold_rows": hold_rows,
        }
        self._solvers[kind] = s
        return s

    # ---------------------------------------------------------------- guesses
    def rollout(self, kind: str, u: np.ndarray, z0: float = 0.0) -> np.ndarray:
        """States at the nodes (nx x (N + 1), scaled) under scaled controls ``u``."""
        s = self._solver(kind)
        x = np.zeros((s["nx"], self.intervals + 1))
        if kind != "rigid":
            x[2, 0] = z0
        for k in range(self.intervals):
            xn, _ = s["F"](x[:, k], u[:, k])
            x[:, k + 1] = np.asarray(xn).ravel()
        return x

    def _guesses(self, kind: str) -> list[tuple[np.ndarray, np.ndarray]]:
        n = self.intervals
        t = (np.arange(n) + 0.5) / n
        out = []
        z_hi = 1.0 if self.sigma_range[1] > self.sigma_range[0] else 0.0
        if kind == "rigid":
            u = np.ones((1, n))
            return [(self.rollout(kind, u), u)]
        # wind up, then throw: half the horizon each way, at an amplitude whose static
        # deflection stays well inside the limit (a rollout leaving the element's domain
        # would start IPOPT from NaN)
        presets = ((0.0, 0.5, 1.0) if kind == "fixed" else (0.5,)) if z_hi else (0.0,)
        lo, w = self._sigma_scale()
        tmax = self.limits["tau_theta_max"]
        for z0 in presets:
            sigma0 = lo + w * z0 * z_hi
            edge = abs(float(self.element.torque(self.element.phi_limit(sigma0), sigma0)))
            amp = min(0.3, 0.5 * edge / tmax)
            u = np.zeros((2, n))
            u[0] = np.where(t < 0.5, -amp, amp)
            u[1] = z0 * z_hi
            out.append((self.rollout(kind, u, z0 * z_hi), u))
        return out

    # ---------------------------------------------------------------- solve
    def _violation(self, s: dict[str, Any], w: np.ndarray, g: np.ndarray) -> float:
        vx = np.maximum(s["lbx"] - w, 0.0).max(initial=0.0)
        vx = max(vx, np.maximum(w - s["ubx"], 0.0).max(initial=0.0))
        vg = np.maximum(s["lbg"] - g, 0.0).max(initial=0.0)
        vg = max(vg, np.maximum(g - s["ubg"], 0.0).max(initial=0.0))
        return float(max(vx, vg))

    def solve(self, kind: str = "variable", extra_starts: list[Solution] | None = None,
              guesses: bool = True) -> Solution:
        """Solves ``kind`` ("variable", "fixed" or "rigid") from several starts and returns
        the best converged solution. Raises :class:`InfeasibleError` when no start finds a
        feasible point, :class:`ConvergenceError` when feasible starts do not converge."""
        if kind not in ("variable", "fixed", "rigid"):
            raise ParameterError(f"kind = {kind!r} is unknown", "kind")
        s = self._solver(kind)
        n = self.intervals
        starts = self._guesses(kind) if guesses else []
        for sol in extra_starts or []:
            starts.append(self._scaled(sol))
        t0 = time.perf_counter()
        best, tried, ok = None, [], 0
        iters = 0
        for x0, u0 in starts:
            w0 = np.concatenate([x0.ravel(order="F"), u0.ravel(order="F")])
            r = s["solver"](x0=w0, lbx=s["lbx"], ubx=s["ubx"], lbg=s["lbg"], ubg=s["ubg"])
            st = s["solver"].stats()
            iters += int(st.get("iter_count", 0))
            w = np.asarray(r["x"]).ravel()
            g = np.asarray(r["g"]).ravel()
            viol = self._violation(s, w, g)
            value = -float(r["f"])
            conv = bool(st["success"]) and viol <= FEASIBILITY_TOL
            ok += conv
            tried.append((conv, value, viol, st["return_status"], w, st.get("iter_count", 0)))
        elapsed = time.perf_counter() - t0
        conv_runs = [c for c in tried if c[0]]
        if conv_runs:
            best = max(conv_runs, key=lambda c: c[1])
        else:
            best = min(tried, key=lambda c: c[2])
            if best[2] > FEASIBILITY_TOL:
                raise InfeasibleError(
                    f"the throw problem ({kind}) is infeasible: no start found a feasible point "
                    f"(smallest constraint violation {best[2]:.3g}, IPOPT: {best[3]})",
                    "limits", best[2],
                )
            raise ConvergenceError(
                f"the {kind} throw problem did not converge from any start (IPOPT: {best[3]})",
                kind,
            )
        conv, value, viol, status, w, _ = best
        nx, nu = s["nx"], s["nu"]
        X = w[: nx * (n + 1)].reshape((nx, n + 1), order="F")
        U = w[nx * (n + 1):].reshape((nu, n), order="F")
        return self._physical(kind, X, U, conv, viol, status, len(starts), ok, elapsed, iters)

    def _physical(self, kind, X, U, conv, viol, status, starts, ok, elapsed, iters) -> Solution:
        n = self.intervals
        tmax = self.limits["tau_theta_max"]
        lo, w = self._sigma_scale()
        t = np.linspace(0.0, self.horizon, n + 1)
        if kind == "rigid":
            x = np.column_stack([X[0], X[0], np.full(n + 1, np.nan), X[1], X[1]])
            u = np.column_stack([tmax * U[0], np.full(n, np.nan)])
        else:
            # IPOPT may relax the bounds by its tolerance (1e-8): clipped back into range
            s_lo, s_hi = self.sigma_range
            sig = np.clip(lo + w * X[2], s_lo, s_hi)
            x = np.column_stack([X[0], X[1], sig, X[3], X[4]])
            u = np.column_stack([np.clip(tmax * U[0], -tmax, tmax),
                                 np.clip(lo + w * U[1], s_lo, s_hi)])
        vmax = float(x[-1, 4])
        return Solution(kind, vmax, t, x, u, conv, viol, status, starts, ok, elapsed, iters)

    def _scaled(self, sol: Solution) -> tuple[np.ndarray, np.ndarray]:
        lo, w = self._sigma_scale()
        x = sol.x.T.copy()
        x[2] = (x[2] - lo) / w
        u = sol.u.T.copy()
        u[0] /= self.limits["tau_theta_max"]
        u[1] = (u[1] - lo) / w
        return x, u

    def rigid_closed_form(self) -> float:
        """dq(T) of the rigid actuator: maximal torque until the speed limit,
        min(tau_theta_max T / (J_theta + J_q), dtheta_max) (rad/s)."""
        inr = self.joint.inertias
        j = inr["J_theta"] + inr["J_q"]
        return min(self.limits["tau_theta_max"] * self.horizon / j, self.limits["dtheta_max"])

    def compare(self) -> dict[str, Any]:
        """The designer's comparison: variable stiffness optimum, best fixed preset,
        rigid actuator, and the gain (link speed over the rigid link speed). Raises
        :class:`InfeasibleError` when the variable-stiffness throw is infeasible; a fixed
        or rigid reference that is infeasible on its own (a release angle it cannot reach)
        is None, and so is the gain without the rigid reference."""
        try:
            fixed = self.solve("fixed")
        except InfeasibleError:
            fixed = None
        if fixed is None:
            variable = self.solve("variable", extra_starts=[], guesses=True)
        else:
            variable = self.solve("variable", extra_starts=[fixed])
        if fixed is not None and fixed.value > variable.value:
            # the fixed optimum is a feasible point of the variable problem: never worse
            variable = Solution(
                "variable", fixed.value, fixed.t, fixed.x, fixed.u, fixed.converged,
                fixed.max_violation, fixed.status, variable.starts, variable.converged_starts,
                variable.solve_time, variable.iterations, {"from": "fixed optimum"})
        try:
            rigid = self.solve("rigid")
        except InfeasibleError:
            rigid = None
        gain = None if rigid is None else variable.value / rigid.value
        return {"variable": variable, "fixed": fixed, "rigid": rigid, "gain": gain}

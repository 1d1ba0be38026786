"""The fastest throw: the optimal control problem of docs/optimal-control.md.

On a joint, or on a robot with a VSA in every joint (the core's reduced model (6)-(7) or
full model (4) per joint, no losses), find the motor torques tau_m and the adjuster
set-points sigma_d, piecewise constant over N intervals of the horizon T, and the presets
sigma(0) (free: the adjusters are set before the throw), that maximise the objective at T,
starting at rest, subject to

* |tau_m,i| <= tau_theta_max,i, sigma_d,i in the sigma range;
* |dtheta_i| <= dtheta_max,i and |phi_i| <= phi_max,i(sigma_i) at every integration
  substep;
* the adjuster as the simulator's kinematic law: for a joint dsigma = v tanh((sigma_d -
  sigma)/(v T_a)) with v = dsigma_max (the joint simulator's rate-limited adjuster, so
  |dsigma| <= dsigma_max by construction); for a robot the robot plant's law dsigma =
  (sigma_d - sigma)/T_a (no rate limit in the core's robot plant) with |sigma_d - sigma| <=
  dsigma_max T_a at every node, which bounds |dsigma| by dsigma_max over the interval.
  T_a is the core's default time constant.

A joint is the one-link robot of its own link inertia J_q (no gravity): both share this
one problem; the link side is a :mod:`.links` model (constant inertia, or a URDF's rigid
links M(q) ddq + h(q, dq) = tau as CasADi expressions). Objectives: ``link-speed`` (the
joint's dq(T); a robot's dq_k(T) of one joint k, default the last), ``tip-speed`` (robot:
the tip's velocity along a direction d, default the base's +x) and ``distance`` (robot:
where a ball released from the tip at T lands, measured from the base along the
horizontal direction d, on the floor z = ``ground``, default the tip's height at the
start).

Multiple shooting, with each interval integrated by M classical RK4 substeps (the
simulator's integrator), solved by IPOPT with exact first and second derivatives from
CasADi's algorithmic differentiation of the element laws (:mod:`.elements`) and of the link
dynamics. Three problems answer the designer's question: ``variable`` (the above),
``fixed`` (sigma_d held at the free presets sigma(0): the best fixed stiffness, optimised
over the presets) and ``rigid`` (the links stiffly attached to the same motors: motor
inertia J_theta added to the link side).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from varistiff.errors import ConvergenceError, InfeasibleError, ParameterError
from varistiff.model.config import defaults
from varistiff.model.presets import deflection_for_torque
from varistiff.optimal import elements as ca_elements
from varistiff.optimal import require_casadi
from varistiff.optimal.links import ConstantInertia, UrdfChain
from varistiff.sim.robot import Robot

OBJECTIVES = ("link-speed", "tip-speed", "distance")
#: Objectives implemented for a single joint (it has no geometry: no tip, no range).
JOINT_OBJECTIVES = ("link-speed",)
MODELS = ("reduced", "full")
#: Largest integration substep (s): intervals are split into ceil(dt / this) RK4 steps.
MAX_SUBSTEP = 2e-3
#: A solution is converged when IPOPT succeeds and no constraint is violated by more.
FEASIBILITY_TOL = 1e-6
#: The interval's Jacobian and Hessian get their common subexpressions shared (ca.cse) up
#: to this many SX nodes (planar_2r's Hessian: 3e4; arm7's: 2e6, where it would take 23 s).
CSE_MAX_NODES = 200_000
#: IPOPT's iteration limit per start (``solver_options={"ipopt.max_iter": K}``, ``--max-iter``).
MAX_ITER = 1000
#: The built-in starts' amplitude is capped or halved at most this many times (its
#: rollout outside the limits, or not finite): the last rollout is the start.
START_HALVINGS = 10
LIMIT_KEYS = ("tau_theta_max", "dtheta_max", "dsigma_max")
#: IPOPT's return status for a (locally) proven infeasible problem: the only one that makes
#: an unsolved throw an :class:`InfeasibleError` (others are a :class:`ConvergenceError`).
INFEASIBLE_STATUS = "Infeasible_Problem_Detected"


@dataclass
class Solution:
    """One solved problem. ``t`` (N + 1 nodes, s); ``x`` (N + 1 rows of theta, q, sigma,
    dtheta, dq, each a block of n joints; rigid: theta = q, sigma = nan); ``u`` (N rows of
    tau_m (N m), sigma_d, blocks of n); ``value``: the objective at T (link-speed rad/s,
    tip-speed m/s, distance m)."""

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
    def n(self) -> int:
        """Number of joints."""
        return self.x.shape[1] // 5

    def block(self, name: str) -> np.ndarray:
        """The (N + 1) x n block ``name`` of the states (theta, q, sigma, dtheta, dq) or the
        N x n block of the controls (tau_m, sigma_d)."""
        n = self.n
        if name in ("tau_m", "sigma_d"):
            i = ("tau_m", "sigma_d").index(name)
            return self.u[:, i * n:(i + 1) * n]
        i = ("theta", "q", "sigma", "dtheta", "dq").index(name)
        return self.x[:, i * n:(i + 1) * n]

    @property
    def sigma0(self) -> float:
        """The first joint's preset at the start (sigma unit)."""
        return float(self.x[0, 2 * self.n])

    @property
    def sigma_start(self) -> np.ndarray:
        """The presets at the start, one per joint (sigma unit)."""
        return self.block("sigma")[0].copy()


def _check(name: str, value: float, lo: float, hi: float, open_lo: bool = True) -> float:
    v = float(value)
    bad = not math.isfinite(v) or v > hi or (v <= lo if open_lo else v < lo)
    if bad:
        rng = f"({lo:g}, {hi:g}]" if open_lo else f"[{lo:g}, {hi:g}]"
        raise ParameterError(f"{name} = {value} is outside the valid range {rng}", name, v, lo, hi)
    return v


def _vector3(name: str, v: Any) -> np.ndarray:
    try:
        a = np.asarray(v, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {v!r} must be three numbers", name) from None
    if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) == 0.0:
        raise ParameterError(f"{name} = {v!r} must be three finite numbers, not all 0", name)
    return a / np.linalg.norm(a)


class ThrowProblem:
    """The throw on ``system``: a :class:`~varistiff.model.joints.Joint` or a
    :class:`~varistiff.sim.robot.Robot`.

    horizon: T (s, in (0, 10]); intervals: N (2..2000); model: ``"reduced"`` or ``"full"``;
    objective: ``"link-speed"``, ``"tip-speed"`` or ``"distance"`` (the last two for a
    robot); limits: overrides of every joint's ``tau_theta_max`` (N m, > 0, finite),
    ``dtheta_max`` (rad/s, > 0, may be inf), ``dsigma_max`` (sigma unit/s, > 0, may be
    inf); release_angle: the release's angle required at T, None: free: for a joint the
    link angle q(T) (rad, [-1000, 1000]); for a robot the elevation of the tip's velocity
    at T above the horizontal (rad, (-pi/2, pi/2); the launch angle of the ball),
    measured in the vertical plane through the horizontal part of ``direction``
    (d_h . v) sin(a) = (up . v) cos(a), (d_h . v) cos(a) + (up . v) sin(a) >= 0, the
    velocity's part across that plane free; "up" is against gravity (the base's +z
    without gravity);
    substeps: RK4 steps per interval (None: interval / 2 ms rounded up).

    Robot only: link: the joint k (1..n, default n) whose dq_k(T) is ``link-speed``;
    direction: the unit vector d (base frame, default (1, 0, 0)) of ``tip-speed`` (d . v)
    and of ``distance`` (horizontal: its vertical part is removed); ground: the floor's
    height z (m) for ``distance`` (default the tip's height at the start; the release must
    be at or above it); q0: the start configuration (rad, one or n values, default 0), at
    rest with the springs holding gravity; tip: the end-effector link (default the URDF's
    outermost link, see :class:`.links.UrdfChain`).

    deflection_margin: the optimiser keeps |phi| <= (1 - margin) phi_max (-, in [0, 0.5);
    default 0 for a joint, 0.005 for a robot): the core's plant has a stiff end stop just
    beyond phi_max, which an optimum riding the limit touches between the substep ends in
    a 10 kHz replay (on planar_2r 0.3 % off the optimiser's value without the margin,
    3e-6 with it).

    solver_options: IPOPT options over the defaults, keys ``"ipopt.NAME"`` (e.g.
    ``{"ipopt.max_iter": 200}``); a solve that stops early is not converged.
    """

    def __init__(
        self,
        system: Any,
        horizon: float = 0.4,
        intervals: int = 100,
        model: str = "reduced",
        objective: str = "link-speed",
        limits: dict[str, float] | None = None,
        release_angle: float | None = None,
        substeps: int | None = None,
        *,
        link: int | None = None,
        direction: Any = None,
        ground: float | None = None,
        q0: Any = None,
        tip: str | None = None,
        deflection_margin: float | None = None,
        solver_options: dict[str, Any] | None = None,
    ) -> None:
        if objective not in OBJECTIVES:
            raise ParameterError(
                f"objective = {objective!r} is unknown: valid are {', '.join(OBJECTIVES)}",
                "objective",
            )
        self.is_robot = isinstance(system, Robot)
        if not self.is_robot and objective not in JOINT_OBJECTIVES:
            raise ParameterError(
                f"objective = {objective!r} is not implemented for a joint yet: valid is "
                f"{', '.join(JOINT_OBJECTIVES)}",
                "objective",
            )
        if model not in MODELS:
            raise ParameterError(
                f"model = {model!r} is unknown: valid are {', '.join(MODELS)}", "model"
            )
        self.horizon = _check("horizon", horizon, 0.0, 10.0)
        if isinstance(intervals, bool) or int(intervals) != intervals or not 2 <= intervals <= 2000:
            raise ParameterError(
                f"intervals = {intervals} is outside the valid range [2, 2000]",
                "intervals", intervals, 2, 2000,
            )
        self.intervals = int(intervals)
        self.model = model
        self.objective = objective
        if self.is_robot:
            self.robot: Robot | None = system
            self.joint = None
            self.joints = tuple(system.joints)
            self.links: Any = UrdfChain(system.urdf, tip=tip,
                                        gravity=tuple(system.rigid_body.gravity_vector))
        else:
            for name, v in (("link", link), ("direction", direction), ("ground", ground),
                            ("q0", q0), ("tip", tip)):
                if v is not None:
                    raise ParameterError(f"{name} is for a robot (--robot): a single joint has "
                                         "no geometry", name)
            self.robot = None
            self.joint = system
            self.joints = (system,)
            self.links = ConstantInertia(system.inertias["J_q"])
        self.n = len(self.joints)
        self._lim = self._limits(limits)
        # the JSON's ``limits``: numbers for a joint, one value per joint for a robot
        self.limits: dict[str, Any] = (
            {k: float(v[0]) for k, v in self._lim.items()} if not self.is_robot
            else {k: [float(x) for x in v] for k, v in self._lim.items()})
        if release_angle is None:
            self.release_angle = None
        elif self.is_robot:  # the elevation of the tip's velocity: inside (-pi/2, pi/2)
            a = float(release_angle)
            if not math.isfinite(a) or abs(a) >= 0.5 * math.pi:
                raise ParameterError(
                    f"release_angle = {release_angle} is outside the valid range (-pi/2, pi/2) "
                    "(rad: the elevation of the tip's velocity)", "release_angle", a,
                    -0.5 * math.pi, 0.5 * math.pi)
            self.release_angle = a
        else:
            self.release_angle = _check("release_angle", release_angle, -1e3, 1e3,
                                        open_lo=False)
        dt = self.horizon / self.intervals
        self.substeps = int(substeps) if substeps is not None else max(
            1, math.ceil(dt / MAX_SUBSTEP - 1e-9))
        if not 1 <= self.substeps <= 1000:
            raise ParameterError(f"substeps = {substeps} is outside [1, 1000]", "substeps")
        self.elements = [j.element for j in self.joints]
        for el in self.elements:
            ca_elements.check_supported(el)
        self.element = self.elements[0]
        self.sigma_ranges = [tuple(float(s) for s in el.sigma_range) for el in self.elements]
        self.sigma_range = self.sigma_ranges[0]
        self._adjustable = np.array([hi > lo for lo, hi in self.sigma_ranges])
        self._lo = np.array([lo for lo, _ in self.sigma_ranges])
        self._w = np.array([hi - lo if hi > lo else 1.0 for lo, hi in self.sigma_ranges])
        self.adjuster_time_constant = float(defaults("adjuster", "kinematic")["time_constant"])
        #: the joint's simulator limits the adjuster's rate itself; the robot plant does not
        self.rate_limited_adjuster = not self.is_robot
        self._robot_options(link, direction, ground, q0)
        margin = (0.005 if self.is_robot else 0.0) if deflection_margin is None else \
            deflection_margin
        self.deflection_margin = _check("deflection_margin", margin, 0.0, 0.4999, open_lo=False)
        self._check_start_holds()
        self.solver_options = dict(solver_options or {})
        for k in self.solver_options:
            if not isinstance(k, str) or not k.startswith("ipopt."):
                raise ParameterError(f"solver_options: {k!r} is not an IPOPT option "
                                     "('ipopt.NAME')", "solver_options")
        self._solvers: dict[str, Any] = {}
        self._steps: dict[tuple[bool, bool], Any] = {}  # the interval functions F, by
        # (rigid, one_row)
        self._springs: list[Any] | None = None
        self._objective_fn: Any = None

    def _limits(self, limits: dict[str, float] | None) -> dict[str, np.ndarray]:
        lim = {k: np.array([float(j.limits[k]) for j in self.joints]) for k in LIMIT_KEYS}
        for k, v in (limits or {}).items():
            if k not in lim:
                raise ParameterError(f"limit {k!r} is unknown: valid are {', '.join(lim)}", k)
            if v is not None:
                lim[k] = np.full(len(self.joints), float(v))
        for k, v in lim.items():
            for x in v:
                if math.isnan(x) or x <= 0.0:
                    raise ParameterError(f"{k} = {x} is outside the valid range (0, inf]", k, x,
                                         0.0)
        if not np.all(np.isfinite(lim["tau_theta_max"])):
            raise ParameterError(
                "tau_theta_max = inf: the throw needs a finite motor torque limit",
                "tau_theta_max", math.inf,
            )
        return lim

    def _robot_options(self, link, direction, ground, q0) -> None:
        n = self.n
        self.link = n if link is None else link
        if isinstance(self.link, bool) or int(self.link) != self.link or not 1 <= self.link <= n:
            raise ParameterError(f"link = {link} is outside the valid range [1, {n}]", "link",
                                 link, 1, n)
        self.link = int(self.link)
        if q0 is None:
            self.q0 = np.zeros(n)
        else:
            a = np.atleast_1d(np.asarray(q0, dtype=float))
            a = np.full(n, a[0]) if a.size == 1 else a
            if a.shape != (n,) or not np.all(np.isfinite(a)) or np.any(np.abs(a) > 100.0):
                raise ParameterError(f"q0 = {q0!r} must be one or {n} finite angles (rad, |q0| "
                                     "<= 100)", "q0")
            self.q0 = a
        self.direction = _vector3("direction", (1.0, 0.0, 0.0) if direction is None else direction)
        self.g_start = np.asarray(self.links.gravity_torque(self.q0), dtype=float)
        # the vertical and the horizontal part of d: the frame of the release's elevation
        self._vertical, self._horizontal = None, None
        if self.is_robot:
            g = np.asarray(self.links.gravity, dtype=float)
            gn = float(np.linalg.norm(g))
            up = -g / gn if gn > 0.0 else np.array([0.0, 0.0, 1.0])
            dh = self.direction - float(self.direction @ up) * up
            self._vertical = up
            if np.linalg.norm(dh) >= 1e-9:
                self._horizontal = dh / np.linalg.norm(dh)
        self.ground = None
        if self.objective == "distance":
            g = self.links.gravity
            gn = float(np.linalg.norm(g))
            if gn == 0.0:
                raise ParameterError("distance needs gravity: the robot has none", "objective")
            up = -g / gn
            d = self.direction - float(self.direction @ up) * up
            if np.linalg.norm(d) < 1e-9:
                raise ParameterError(f"direction = {direction!r} is vertical: distance needs a "
                                     "horizontal direction", "direction")
            self.direction = d / np.linalg.norm(d)
            self._up, self._g = up, gn
            ca = require_casadi()
            z0 = float(np.asarray(ca.evalf(self.links.tip(ca, ca.DM(self.q0)))).ravel() @ up)
            self.ground = z0 if ground is None else _check("ground", ground, -1e3, 1e3,
                                                         open_lo=False)
        elif ground is not None:
            raise ParameterError("ground is for the distance objective", "ground")
        if self.is_robot and self._horizontal is None and self.release_angle is not None:
            raise ParameterError(f"direction = {direction!r} is vertical: the release angle is "
                                 "measured from its horizontal part", "direction")

    def _check_start_holds(self) -> None:
        """An :class:`InfeasibleError` when some joint's spring cannot hold gravity at q0 at
        any preset (11 presets over the range, the deflection inside its bound)."""
        for i, el in enumerate(self.elements):
            g = float(self.g_start[i])
            if g == 0.0:
                continue
            lo, hi = self.sigma_ranges[i]
            best = max(abs(float(el.torque((1.0 - self.deflection_margin) * el.phi_limit(s),
                                           s))) for s in np.linspace(lo, hi, 11))
            if abs(g) > 1.1 * best:  # a margin for a maximum between the presets
                raise InfeasibleError(
                    f"the throw problem is infeasible: at q0 = {self.q0.tolist()} joint {i + 1} "
                    f"must hold g = {g:.4g} N m, its spring gives at most {best:.4g} N m",
                    "q0", abs(g), None, best)

    # ---------------------------------------------------------------- model
    @property
    def dt(self) -> float:
        """Interval length T / N (s): the control period of the replay."""
        return self.horizon / self.intervals

    def _sigma_scale(self) -> tuple[np.ndarray, np.ndarray]:
        """sigma = lo + w z per joint (z in [0, 1] over the range)."""
        return self._lo, self._w

    def rhs(self, ca: Any, x: Any, u: Any) -> Any:
        """dx/dt, x = (theta, q, sigma, dtheta, dq) in blocks of n, u = (tau_m, sigma_d),
        in physical units (the core's plant, docs/optimal-control.md). The NLP's unknowns
        are scaled (sigma = lo + w z, tau_m = tau_theta_max u): :meth:`_step_function`
        scales once per interval, RK4 being invariant under the affine change."""
        n = self.n
        if self._springs is None:
            self._springs = [ca_elements.spring_function(el) for el in self.elements]
        theta, q, sig, dtheta, dq = (x[i * n:(i + 1) * n] for i in range(5))
        tau_m, sd = u[:n], u[n:2 * n]
        ta = self.adjuster_time_constant
        f_theta, f_q, arm, coupling, dz = [], [], [], [], []
        full = self.model == "full"
        for i, j in enumerate(self.joints):
            inr = j.inertias
            b = inr["J_theta"]
            sigma = sig[i]
            tau, _, _, j_r, dj_r = self._springs[i](theta[i] - q[i], sigma)
            e = sd[i] - sigma
            v = self._lim["dsigma_max"][i]
            if self.rate_limited_adjuster and math.isfinite(v):
                dsigma = v * ca.tanh(e * (1.0 / (v * ta)))
            else:
                dsigma = e * (1.0 / ta)
            dz.append(dsigma)
            if full:
                alpha = inr["gear_ratio"] / (inr["gear_ratio"] + 1.0)
                jphi = alpha * alpha * inr["J_c"] + inr["J_r"] * j_r * j_r
                dphi = dtheta[i] - dq[i]
                c = inr["J_r"] * j_r * dj_r * dphi * dphi
                ft = tau_m[i] - tau - c
                a = b + jphi
                f_theta.append(ft / a)
                coupling.append(jphi / a)
                arm.append(jphi * b / a)
                f_q.append(tau + c + jphi * ft / a)
            else:
                f_theta.append((tau_m[i] - tau) / b)
                f_q.append(tau)
        ddq = self.links.forward(ca, q, dq, ca.vertcat(*f_q), ca.vertcat(*arm) if full else None)
        ddtheta = [f_theta[i] + (coupling[i] * ddq[i] if full else 0.0) for i in range(n)]
        return ca.vertcat(dtheta, dq, ca.vertcat(*dz), ca.vertcat(*ddtheta), ddq)

    def _phi_bound(self, i: int, sigma: Any) -> Any:
        """The deflection bound of joint i the optimiser keeps: (1 - margin) phi_max."""
        return (1.0 - self.deflection_margin) * ca_elements.phi_max_expr(self.elements[i], sigma)

    def _constant_phi_bound(self, i: int) -> float | None:
        """Joint i's deflection bound (1 - margin) phi_max (rad) when it does not depend
        on sigma (QA-Joint, VS-Joint, linear), else None (the two-motor elements)."""
        return self._constant_phi_bounds[i]

    @cached_property
    def _constant_phi_bounds(self) -> tuple[float | None, ...]:
        """:meth:`_constant_phi_bound` of every joint, found once (the NLP's build asks
        for it per substep and joint)."""
        ca = require_casadi()
        sigma = ca.SX.sym("sigma")
        out: list[float | None] = []
        for i in range(self.n):
            b = self._phi_bound(i, sigma)
            out.append(None if ca.depends_on(b, sigma)
                       else float(ca.Function("b", [sigma], [b])(0.0)))
        return tuple(out)

    @property
    def _one_row(self) -> bool:
        """A joint's NLP with a constant deflection bound (QA-Joint, VS-Joint, SEA) writes
        each two-sided path bound as one row with both bounds, the deflection at the
        nodes as a bound of its unknowns (:meth:`_phi_nodes`), and has no free rows:
        IPOPT's KKT system is then smaller than the hand-written model's
        (docs/optimal-control.md, "Speed"). A robot's and a two-motor element's joint
        (phi_max(sigma)) keep the two one-sided rows and the shared variable and fixed
        NLP (one row ends planar_2r in another local optimum, see :meth:`_step_function`;
        on qbmove the variable solve from the first start ends 0.5 % off)."""
        return not self.is_robot and all(self._constant_phi_bound(i) is not None
                                         for i in range(self.n))

    def _phi_nodes(self, rigid: bool) -> bool:
        """The NLP's node unknowns hold the deflection phi = theta - q in place of theta
        (a joint's variable and fixed problems with a constant deflection bound): the
        bound at the nodes is then a bound of the unknowns, not a row of g."""
        return not rigid and self._one_row

    def _to_nodes(self, x: np.ndarray, rigid: bool, back: bool = False) -> np.ndarray:
        """States (nx x (N + 1), scaled) to the NLP's node unknowns (:meth:`_phi_nodes`:
        theta replaced by phi = theta - q), or ``back``."""
        if not self._phi_nodes(rigid):
            return x
        n = self.n
        x = np.array(x, dtype=float, copy=True)
        x[:n] += x[n:2 * n] if back else -x[n:2 * n]
        return x

    def _node_step(self, ca: Any, F: Any) -> Any:
        """F on the NLP's node unknowns with phi in place of theta (:meth:`_phi_nodes`)."""
        n = self.n
        xp, u = ca.SX.sym("x", F.size1_in(0)), ca.SX.sym("u", F.size1_in(1))
        xn, path = F(ca.vertcat(xp[:n] + xp[n:2 * n], xp[n:]), u)
        xn = ca.vertcat(xn[:n] - xn[n:2 * n], xn[n:])
        return ca.Function("F_nodes", [xp, u], [xn, path])

    def _path_bounds(self, rigid: bool, one_row: bool) -> tuple[np.ndarray, np.ndarray]:
        """The bounds of one interval's path rows of :meth:`_step_function`, in its order
        (substep, joint, deflection then motor speed)."""
        dmax = self._lim["dtheta_max"]
        lb, ub = [], []
        for _ in range(self.substeps - 1):
            for i in range(self.n):
                if not rigid:
                    b = self._constant_phi_bound(i) if one_row else None
                    lb += [-b] if b is not None else [-math.inf] * 2
                    ub += [b] if b is not None else [0.0] * 2
                if math.isfinite(dmax[i]):
                    lb += [-1.0] if one_row else [-math.inf] * 2
                    ub += [1.0] if one_row else [0.0] * 2
        return np.array(lb), np.array(ub)

    def _rigid_rhs(self, ca: Any, x: Any, tau_m: Any) -> Any:
        """The rigid actuator: q = theta, (M(q) + diag(J_theta)) ddq + h = tau_m."""
        n = self.n
        q, dq = x[:n], x[n:]
        b = ca.DM([j.inertias["J_theta"] for j in self.joints])
        return ca.vertcat(dq, self.links.forward(ca, q, dq, tau_m, b))

    def objective_expr(self, ca: Any, q: Any, dq: Any) -> tuple[Any, list[Any]]:
        """The objective at the release state (q, dq) as a CasADi expression, and the
        expressions that must be >= 0 there (distance: the release above the floor)."""
        if self.objective == "link-speed":
            return dq[self.link - 1], []
        p = self.links.tip(ca, q)
        v = ca.jtimes(p, q, dq)
        d = ca.DM(self.direction)
        if self.objective == "tip-speed":
            return ca.dot(d, v), []
        up = ca.DM(self._up)
        h = ca.dot(up, p) - self.ground
        vz = ca.dot(up, v)
        g = self._g
        # flight time to the floor, h >= 0 (a constraint); 1e-12 keeps the square root
        # differentiable, fmax keeps it real where the constraint is still violated
        t_land = (vz + ca.sqrt(ca.fmax(vz * vz + 2.0 * g * h, 0.0) + 1e-12)) / g
        return ca.dot(d, p) + ca.dot(d, v) * t_land, [h]

    def release_expr(self, ca: Any, q: Any, dq: Any) -> tuple[Any, Any]:
        """The robot's release angle a at (q, dq) as two expressions: (d_h . v) sin(a) -
        (up . v) cos(a) (= 0: the tip's velocity v at elevation a) and (d_h . v) cos(a) +
        (up . v) sin(a) (>= 0: forwards, not backwards)."""
        v = ca.jtimes(self.links.tip(ca, q), q, dq)
        vh = ca.dot(ca.DM(self._horizontal), v)
        vz = ca.dot(ca.DM(self._vertical), v)
        s, c = math.sin(self.release_angle), math.cos(self.release_angle)
        return vh * s - vz * c, vh * c + vz * s

    def release_elevation(self, velocity: Any) -> float | None:
        """The elevation (rad) of a robot's tip velocity above the horizontal, in the
        vertical plane through the horizontal part of the direction d (None for a joint
        or a vertical d)."""
        if not self.is_robot or self._horizontal is None:
            return None
        v = np.asarray(velocity, dtype=float)
        return float(math.atan2(float(v @ self._vertical), float(v @ self._horizontal)))

    def objective_value(self, q: np.ndarray, dq: np.ndarray) -> dict[str, Any]:
        """The objective (and, for a robot, the tip's position and velocity) at (q, dq)."""
        ca = require_casadi()
        if self._objective_fn is None:
            qs, vs = ca.SX.sym("q", self.n), ca.SX.sym("dq", self.n)
            val, _ = self.objective_expr(ca, qs, vs)
            outs = [val]
            if self.is_robot:
                p = self.links.tip(ca, qs)
                outs += [p, ca.jtimes(p, qs, vs)]
            self._objective_fn = ca.Function("objective", [qs, vs], outs)
        r = self._objective_fn(np.asarray(q, float), np.asarray(dq, float))
        r = r if isinstance(r, (list, tuple)) else [r]
        out: dict[str, Any] = {"value": float(r[0])}
        if self.is_robot:
            out["tip_position"] = np.asarray(r[1]).ravel().tolist()
            out["tip_velocity"] = np.asarray(r[2]).ravel().tolist()
            out["release_elevation"] = self.release_elevation(out["tip_velocity"])
        return out

    def _reference_scale(self) -> float:
        """A typical size of the objective, to scale the NLP's cost to about 1."""
        dmax = self._lim["dtheta_max"]
        vref = float(np.min(dmax)) if np.all(np.isfinite(dmax)) else 1.0
        if self.objective == "link-speed":
            k = self.link - 1
            return float(dmax[k]) if math.isfinite(dmax[k]) else 1.0
        ca = require_casadi()
        reach = float(np.linalg.norm(np.asarray(ca.evalf(self.links.tip(ca, ca.DM(self.q0))))))
        vt = vref * max(reach, 0.1)
        return vt if self.objective == "tip-speed" else max(vt * vt / 9.81, 0.1)

    def _step_function(self, ca: Any, rigid: bool, one_row: bool = False) -> Any:
        """One interval: M RK4 substeps in physical units from the scaled node x and
        controls u. Returns (x_next, path), x_next scaled; the path rows hold the
        deflection and motor-speed constraints at every substep end inside the interval,
        <= 0 (two rows per two-sided bound: one row with both bounds is the same
        constraint set, but IPOPT's iterates differ and may end in another local optimum:
        on planar_2r at N = 100 13.1433 m/s instead of 13.1506). ``one_row`` (a joint's
        NLP, :meth:`_one_row`): one row per two-sided bound with a constant width, phi in
        [-b, b] and dtheta / dtheta_max in [-1, 1] (bounds from :meth:`_path_bounds`)."""
        n = self.n
        nx = 2 * n if rigid else 5 * n
        x, u = ca.SX.sym("x", nx), ca.SX.sym("u", n if rigid else 2 * n)
        tmax = ca.DM(self._lim["tau_theta_max"])
        dmax = self._lim["dtheta_max"]
        lo, w = self._sigma_scale()
        lo_dm, w_dm = ca.DM(lo), ca.DM(w)
        # dx/dt once, as a function with its common subexpressions shared (ca.cse, CasADi
        # >= 3.6), inlined into the RK4 stages
        xs, us = ca.SX.sym("xs", nx), ca.SX.sym("us", u.shape[0])
        if rigid:
            dx = self._rigid_rhs(ca, xs, us)
            x0, u0 = x, tmax * u
        else:
            dx = self.rhs(ca, xs, us)
            x0 = ca.vertcat(x[:2 * n], lo_dm + w_dm * x[2 * n:3 * n], x[3 * n:])
            u0 = ca.vertcat(tmax * u[:n], lo_dm + w_dm * u[n:])
        cse = getattr(ca, "cse", None)
        fr = ca.Function("rhs", [xs, us], [cse(dx) if cse is not None else dx])

        def f(xx):
            return fr(xx, u0)
        h = self.dt / self.substeps
        path = []
        xk = x0
        for s in range(self.substeps):
            k1 = f(xk)
            k2 = f(xk + 0.5 * h * k1)
            k3 = f(xk + 0.5 * h * k2)
            k4 = f(xk + h * k3)
            xk = xk + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if s == self.substeps - 1:
                break  # the interval's end is the next node: bounded there, in the NLP
            for i in range(n):
                if rigid:
                    speed = xk[n + i]
                else:
                    speed = xk[3 * n + i]
                    phi = xk[i] - xk[n + i]
                    if one_row and self._constant_phi_bound(i) is not None:
                        path.append(phi)
                    else:
                        pmax = self._phi_bound(i, xk[2 * n + i])
                        path += [phi - pmax, -phi - pmax]
                if math.isfinite(dmax[i]):
                    path += ([speed / dmax[i]] if one_row else
                             [speed / dmax[i] - 1.0, -speed / dmax[i] - 1.0])
        xn = xk if rigid else ca.vertcat(xk[:2 * n], (xk[2 * n:3 * n] - lo_dm) / w_dm,
                                         xk[3 * n:])
        return ca.Function("F", [x, u], [xn, ca.vertcat(*path) if path else ca.SX(0, 1)])

    def _interval_derivatives(self, ca: Any, F: Any, X: Any, U: Any, w: Any,
                              g_rest: list[Any], f: Any) -> dict[str, Any]:
        """IPOPT's constraint Jacobian and Hessian of the Lagrangian, exact, with the
        intervals' parts from one SX function each (the interval's Jacobian and its
        Hessian of lam' (x_next, path), by CasADi's AD on the interval's SX graph, then
        mapped over the N intervals) and the rest (the few constraints at the nodes, the
        objective) by CasADi's AD on the MX graph. The same derivatives as CasADi's own on
        the whole graph, which through the map's MX calls cost three times as much per
        iteration (docs/optimal-control.md, "Speed"). A joint's (its NLP expanded to SX)
        are expanded too: 10 % fewer instructions than CasADi's own AD of the expanded NLP
        (the interval's common subexpressions shared), and 0.3 s to build instead of 0.4."""
        N = self.intervals
        nx, nu = X.shape[0], U.shape[0]
        xs, us = ca.SX.sym("x", nx), ca.SX.sym("u", nu)
        xn, path = F(xs, us)
        out = ca.vertcat(xn, path)
        no = out.shape[0]
        wb = ca.vertcat(xs, us)
        jb = ca.jacobian(out, wb)
        lam = ca.SX.sym("lam", no)
        hb = ca.triu(ca.hessian(ca.dot(lam, out), wb)[0])
        cse = getattr(ca, "cse", lambda e: e)

        def shared(e: list[Any]) -> list[Any]:  # ca.cse: 3 % fewer, but 23 s on arm7's H
            return cse(e) if sum(ca.n_nodes(x) for x in e) <= CSE_MAX_NODES else e
        # the interval's values with its Jacobian: one graph (IPOPT asks for g with it)
        jf = ca.Function("interval_jac", [xs, us], shared([out, jb])).map(N)
        hf = ca.Function("interval_hess", [xs, us, lam], shared([hb])).map(N)
        nw = w.shape[0]

        def col(c: np.ndarray, k: np.ndarray) -> np.ndarray:  # block column -> w's index
            return np.where(c < nx, k * nx + c, nx * (N + 1) + k * nu + (c - nx))

        ks = np.arange(N)
        # the Jacobian of the map's rows (interval k: rows k no .. (k + 1) no - 1, its
        # continuity, then its path rows): the intervals' blocks and -I on the next node
        jr, jc = (np.asarray(v) for v in jb.sparsity().get_triplet())
        rows = np.concatenate([(ks[:, None] * no + jr[None, :]).ravel(),
                               (ks[:, None] * no + np.arange(nx)[None, :]).ravel()])
        cols = np.concatenate([col(jc[None, :], ks[:, None]).ravel(),
                               ((ks[:, None] + 1) * nx + np.arange(nx)[None, :]).ravel()])
        outs, jnz = jf(X[:, :N], U)
        vals = ca.vertcat(jnz.nz[:], ca.DM.ones(N * nx) * -1.0)
        nmap = N * no
        j_map = self._assemble(ca, nmap, nw, rows, cols, vals)
        gr = ca.vertcat(*g_rest)
        p = ca.MX.sym("p", 0, 1)
        jac = ca.vertcat(j_map, ca.jacobian(gr, w))
        g_int = ca.vec(outs - ca.vertcat(X[:, 1:], ca.MX.zeros(no - nx, N)))  # the NLP's g[0]
        jac_g = ca.Function("nlp_jac_g", [w, p], [ca.vertcat(g_int, gr), jac])
        # the Hessian: the intervals' blocks (upper triangles stay upper: every x column
        # of w precedes every u column) plus the rest's
        lam_f = ca.MX.sym("lam_f")
        lam_g = ca.MX.sym("lam_g", nmap + gr.shape[0])
        lam_blocks = ca.reshape(lam_g[:nmap], no, N)
        hr, hc = (np.asarray(v) for v in hb.sparsity().get_triplet())
        h_map = self._assemble(ca, nw, nw, col(hr[None, :], ks[:, None]).ravel(),
                               col(hc[None, :], ks[:, None]).ravel(),
                               hf(X[:, :N], U, lam_blocks).nz[:])
        h_rest = ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g[nmap:], gr), w)[0])
        hess = ca.Function("nlp_hess_l", [w, p, lam_f, lam_g], [h_map + h_rest])
        if not self.is_robot:  # a joint's NLP is expanded to SX: its derivatives too
            jac_g, hess = jac_g.expand(), hess.expand()
        return {"jac_g": jac_g, "hess_lag": hess}

    @staticmethod
    def _assemble(ca: Any, nrow: int, ncol: int, rows: np.ndarray, cols: np.ndarray,
                  vals: Any) -> Any:
        """The sparse MX matrix with the nonzeros ``vals`` at (rows, cols), no duplicates."""
        order = np.lexsort((rows, cols))
        sp = ca.Sparsity.triplet(nrow, ncol, rows[order].tolist(), cols[order].tolist())
        return ca.MX(sp, vals[order.tolist()])

    def _solver(self, kind: str) -> dict[str, Any]:
        """The NLP of ``kind``. A robot's "variable" and "fixed" share one solver and
        differ in the bounds of the constraints sigma_d,i = sigma_i(0) (free, or equal); a
        joint's "variable" has its own, without those rows (free rows cost IPOPT time)."""
        if kind in self._solvers:
            return self._solvers[kind]
        if kind in ("variable", "fixed") and not self._one_row and (
                "variable" in self._solvers or "fixed" in self._solvers):
            return self._shared_solver(kind)
        ca = require_casadi()
        rigid = kind == "rigid"
        N, n = self.intervals, self.n
        nx, nu = (2 * n, n) if rigid else (5 * n, 2 * n)
        F = self._step(rigid, self._one_row)
        if self._phi_nodes(rigid):
            F = self._node_step(ca, F)
        X = ca.MX.sym("X", nx, N + 1)
        U = ca.MX.sym("U", nu, N)
        g, lbg, ubg = self._dynamics_rows(ca, F, X, U, rigid)
        hold_rows = self._hold_rows(ca, kind, X, U, g, lbg, ubg)
        value = self._end_rows(ca, X, rigid, g, lbg, ubg)
        vref = self._reference_scale()
        w = ca.vertcat(ca.vec(X), ca.vec(U))
        nlp = {"x": w, "f": -value / vref, "g": ca.vertcat(*g)}
        opts = self._ipopt_options()
        # g[0]: the intervals' rows, rebuilt there from the interval's own values
        derivatives = self._interval_derivatives(ca, F, X, U, w, g[1:], -value / vref)
        opts.update(derivatives)
        opts.update(self.solver_options)
        solver = ca.nlpsol(f"throw_{kind}", "ipopt", nlp, opts)
        lbx, ubx = self._variable_bounds(rigid, nx, nu)
        s = {
            "solver": solver,
            "F": F,
            "nx": nx,
            "nu": nu,
            "lbx": lbx,
            "ubx": ubx,
            "lbg": np.concatenate(lbg),
            "ubg": np.concatenate(ubg),
            "hold_rows": hold_rows,
            "vref": vref,
            "nlp": nlp,  # for tests: the derivatives against CasADi's own
            "derivatives": derivatives,
        }
        self._solvers[kind] = s
        return s

    def _shared_solver(self, kind: str) -> dict[str, Any]:
        """"variable" or "fixed" from the other's solver: the same NLP, the hold rows'
        bounds free or zero."""
        other = self._solvers.get("variable") or self._solvers["fixed"]
        s = dict(other)
        s["lbg"], s["ubg"] = other["lbg"].copy(), other["ubg"].copy()
        a, b = s["hold_rows"]  # (0, 0) without an adjuster: nothing to hold
        free = kind == "variable"
        s["lbg"][a:b] = -np.inf if free else 0.0
        s["ubg"][a:b] = np.inf if free else 0.0
        self._solvers[kind] = s
        return s

    def _dynamics_rows(self, ca: Any, F: Any, X: Any, U: Any,
                       rigid: bool) -> tuple[list[Any], list[np.ndarray], list[np.ndarray]]:
        """The constraint rows g and their bounds: continuity and the path of every
        interval, the deflection limit at the nodes and, for a robot, the start at rest and
        the adjuster's rate."""
        N, n = self.intervals, self.n
        nx = X.shape[0]
        xn, path = F.map(N)(X[:, :N], U)
        # interval by interval: continuity, then the path rows (g[0]: the rows whose
        # derivatives :meth:`_interval_derivatives` builds from the interval's own)
        g = [ca.vec(ca.vertcat(xn - X[:, 1:], path))]
        plb, pub = self._path_bounds(rigid, self._one_row)
        lbg = [np.tile(np.concatenate([np.zeros(nx), plb]), N)]
        ubg = [np.tile(np.concatenate([np.zeros(nx), pub]), N)]
        lo, wz = self._sigma_scale()
        first = 0 if self.is_robot else 1  # a joint starts at phi = 0; a robot where g(q0) says
        if not rigid and not self._phi_nodes(rigid):  # the deflection limit at the nodes
            for i in range(n):
                phi = X[i, first:] - X[n + i, first:]
                m = N + 1 - first
                b = self._constant_phi_bound(i) if self._one_row else None
                if b is not None:  # one row: -b <= phi <= b
                    g.append(ca.vec(phi))
                    lbg.append(np.full(m, -b))
                    ubg.append(np.full(m, b))
                    continue
                sig = lo[i] + wz[i] * X[2 * n + i, first:]
                pmax = self._phi_bound(i, sig)
                g.append(ca.vec(ca.vertcat(phi - pmax, -phi - pmax)))
                lbg.append(np.full(2 * m, -np.inf))
                ubg.append(np.zeros(2 * m))
        if not rigid and self.is_robot:
            # the start at rest: the springs hold gravity, tau_i(phi_i(0), sigma_i(0)) = g_i(q0)
            assert self._springs is not None  # built with the step function
            for i in range(n):
                tau0 = self._springs[i](X[i, 0] - X[n + i, 0], lo[i] + wz[i] * X[2 * n + i, 0])[0]
                g.append(tau0 - self.g_start[i])
                lbg.append(np.zeros(1))
                ubg.append(np.zeros(1))
            # the robot plant's adjuster: |sigma_d - sigma| <= dsigma_max T_a at each node
            for i in range(n):
                v = self._lim["dsigma_max"][i]
                if self._adjustable[i] and math.isfinite(v):
                    e = v * self.adjuster_time_constant / wz[i]
                    g.append(ca.vec(U[n + i, :] - X[2 * n + i, :N]))
                    lbg.append(np.full(N, -e))
                    ubg.append(np.full(N, e))
        return g, lbg, ubg

    def _hold_rows(self, ca: Any, kind: str, X: Any, U: Any, g: list[Any],
                   lbg: list[np.ndarray], ubg: list[np.ndarray]) -> tuple[int, int]:
        """Appends the rows sigma_d,i = sigma_i(0) (equal for "fixed", free for
        "variable") and returns their range in g ((0, 0): no adjuster)."""
        N, n = self.intervals, self.n
        rigid = kind == "rigid"
        hold_rows = (0, 0)
        adj = [i for i in range(n) if self._adjustable[i]]
        if self._one_row and kind == "variable":
            adj = []  # a joint's variable problem has its own NLP: no free rows
        if not rigid and adj:  # sigma_d = sigma(0): equal ("fixed") or free
            a = sum(len(b) for b in lbg)
            hold_rows = (a, a + N * len(adj))
            for i in adj:
                g.append(ca.vec(U[n + i, :] - X[2 * n + i, 0]))
            free = kind == "variable"
            lbg.append(np.full(N * len(adj), -np.inf if free else 0.0))
            ubg.append(np.full(N * len(adj), np.inf if free else 0.0))
        return hold_rows

    def _end_rows(self, ca: Any, X: Any, rigid: bool, g: list[Any], lbg: list[np.ndarray],
                  ubg: list[np.ndarray]) -> Any:
        """Appends the rows at the release (its angle, and the objective's own
        constraints) and returns the objective's value at T."""
        N, n = self.intervals, self.n
        qs = 0 if rigid else n
        dqs = n if rigid else 4 * n
        if self.release_angle is not None and not self.is_robot:
            g.append(X[qs, N] - self.release_angle)  # q(T)
            lbg.append(np.zeros(1))
            ubg.append(np.zeros(1))
        elif self.release_angle is not None:  # the elevation of the tip's velocity at T
            q_s, dq_s = ca.SX.sym("q", n), ca.SX.sym("dq", n)
            along, across = self.release_expr(ca, q_s, dq_s)
            rel = ca.Function("release", [q_s, dq_s], [along, across])
            e_along, e_across = rel(X[qs:qs + n, N], X[dqs:dqs + n, N])
            g += [e_along, e_across]
            lbg += [np.zeros(1), np.zeros(1)]
            ubg += [np.zeros(1), np.full(1, np.inf)]
        # the objective as a function of symbols (CasADi differentiates w.r.t. symbols only)
        q_s, dq_s = ca.SX.sym("q", n), ca.SX.sym("dq", n)
        val_s, above_s = self.objective_expr(ca, q_s, dq_s)
        obj = ca.Function("objective", [q_s, dq_s], [val_s, ca.vertcat(*above_s)])
        value, above = obj(X[qs:qs + n, N], X[dqs:dqs + n, N])
        if above.shape[0]:
            g.append(above)
            lbg.append(np.zeros(above.shape[0]))
            ubg.append(np.full(above.shape[0], np.inf))
        return value

    def _ipopt_options(self) -> dict[str, Any]:
        """IPOPT's and CasADi's options of every throw NLP."""
        return {
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "print_time": False,
            # a joint's NLP expanded to SX; a robot's kept as MX calls of the interval
            # function (0.2 s to build instead of 9 s); both with the interval's own
            # derivatives (_interval_derivatives)
            "expand": not self.is_robot,
            # a start whose rollout leaves an element's domain evaluates to NaN once: IPOPT
            # backs off; the warning would break the CLI's one line on stderr
            "show_eval_warnings": False,
            "ipopt.max_iter": MAX_ITER,
            "ipopt.tol": 1e-8,
            "ipopt.mu_strategy": "adaptive",
            "ipopt.constr_viol_tol": 1e-9,
        }

    def _variable_bounds(self, rigid: bool, nx: int, nu: int) -> tuple[np.ndarray, np.ndarray]:
        """The bounds of the NLP's variables (X then U, column by column): the start at
        rest (the presets free), the motor speed limits, the controls in range."""
        N, n = self.intervals, self.n
        qs = 0 if rigid else n
        lbX = np.full((nx, N + 1), -np.inf)
        ubX = np.full((nx, N + 1), np.inf)
        lbX[:, 0] = ubX[:, 0] = 0.0
        lbX[qs:qs + n, 0] = ubX[qs:qs + n, 0] = self.q0
        if not rigid:
            if self.is_robot:  # the motors where the springs hold gravity (a constraint)
                lbX[:n, 0], ubX[:n, 0] = -np.inf, np.inf
            elif self._phi_nodes(rigid):  # phi(0) = 0, |phi| <= b at the other nodes
                lbX[:n, 0] = ubX[:n, 0] = 0.0
                b = np.array([self._constant_phi_bound(i) for i in range(n)])
                lbX[:n, 1:], ubX[:n, 1:] = -b[:, None], b[:, None]
            else:
                lbX[:n, 0] = ubX[:n, 0] = self.q0
        dmax = self._lim["dtheta_max"]
        spd = n if rigid else 3 * n
        for i in range(n):  # the motor speed limits at the nodes
            if math.isfinite(dmax[i]):
                lbX[spd + i, 1:], ubX[spd + i, 1:] = -dmax[i], dmax[i]
        z_hi = self._adjustable.astype(float)
        if not rigid:
            lbX[2 * n:3 * n, :] = 0.0
            ubX[2 * n:3 * n, :] = z_hi[:, None]
        lbU = np.full((nu, N), -1.0)
        ubU = np.full((nu, N), 1.0)
        if not rigid:
            lbU[n:, :] = 0.0
            ubU[n:, :] = z_hi[:, None]
        return (np.concatenate([lbX.ravel(order="F"), lbU.ravel(order="F")]),
                np.concatenate([ubX.ravel(order="F"), ubU.ravel(order="F")]))

    # ---------------------------------------------------------------- guesses
    def _step(self, rigid: bool, one_row: bool = False) -> Any:
        """The interval function F of :meth:`_step_function` (built once): the rollouts
        of the starts need it (two-row path) without the NLP's derivatives."""
        if (rigid, one_row) not in self._steps:
            self._steps[rigid, one_row] = self._step_function(require_casadi(), rigid, one_row)
        return self._steps[rigid, one_row]

    def rollout(self, kind: str, u: np.ndarray, z0: Any = 0.0,
                theta0: np.ndarray | None = None) -> np.ndarray:
        """States at the nodes (nx x (N + 1), scaled) under scaled controls ``u``, from
        rest at q0 (presets z0, motors at theta0, default q0)."""
        return self._rollout(kind, u, z0, theta0)[0]

    def _rollout(self, kind: str, u: np.ndarray, z0: Any = 0.0,
                 theta0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`rollout` and the path rows of every interval (columns; <= 0 inside the
        deflection and motor-speed limits, see :meth:`_step_function`)."""
        rigid = kind == "rigid"
        F = self._step(rigid)
        n = self.n
        x = np.zeros((2 * n if rigid else 5 * n, self.intervals + 1))
        if rigid:
            x[:n, 0] = self.q0
        else:
            x[:n, 0] = self.q0 if theta0 is None else theta0
            x[n:2 * n, 0] = self.q0
            x[2 * n:3 * n, 0] = z0
        paths = []
        for k in range(self.intervals):
            xn, path = F(x[:, k], u[:, k])
            x[:, k + 1] = np.asarray(xn).ravel()
            paths.append(np.asarray(path).ravel())
        return x, np.column_stack(paths)

    def start_excess(self, kind: str, x: np.ndarray, path: np.ndarray) -> np.ndarray:
        """Per joint, how far a rollout (:meth:`_rollout`, not rigid) goes towards the
        limits the NLP imposes: the largest of |dtheta_i| / dtheta_max,i and |phi_i| /
        ((1 - margin) phi_max,i(sigma_i)) over the nodes after the start and the substeps
        (1: at a limit; > 1: outside; nan: the rollout left the element's domain)."""
        n = self.n
        dmax = self._lim["dtheta_max"]
        lo, w = self._sigma_scale()
        out = np.zeros(n)
        # the path rows per substep: (phi - b, -phi - b) and, if finite, (dtheta / dmax - 1,
        # -dtheta / dmax - 1) per joint, b the deflection bound (see _step_function)
        rows = [i for i in range(n) for _ in range(2 + 2 * math.isfinite(dmax[i]))]
        kinds = [r for i in range(n)
                 for r in ("phi",) * 2 + ("speed",) * (2 * math.isfinite(dmax[i]))]
        per = len(rows)
        for i, el in enumerate(self.elements):
            speed = np.abs(x[3 * n + i, 1:]) / dmax[i] if math.isfinite(dmax[i]) else [0.0]
            sig = lo[i] + w[i] * x[2 * n + i, 1:]
            bound = (1.0 - self.deflection_margin) * np.array(
                [el.phi_limit(float(s)) if math.isfinite(s) else math.nan for s in sig])
            phi = np.abs(x[i, 1:] - x[n + i, 1:]) / bound
            sub = [0.0]
            for r in range(per if path.size else 0):
                if rows[r] != i:
                    continue
                v = path[r::per].ravel()
                if kinds[r] == "speed":
                    sub.append(float(np.max(v)) + 1.0)  # |dtheta| / dmax at the substeps
                else:  # phi - b, -phi - b <= 0: the ratio |phi| / b from the nodes' b
                    b = float(np.nanmin(bound)) if np.isfinite(bound).any() else math.nan
                    sub.append(float(np.max(v)) / b + 1.0 if b > 0.0 else math.nan)
            vals = np.concatenate([np.atleast_1d(speed), phi, sub])
            out[i] = math.nan if not np.all(np.isfinite(vals)) else float(np.max(vals))
        return out

    def _throw_signs(self) -> np.ndarray:
        """Per joint, the sign of the motion that throws along the objective at q0."""
        if self.objective == "link-speed" or not self.is_robot:
            return np.ones(self.n)
        ca = require_casadi()
        q = ca.SX.sym("q", self.n)
        jac = ca.Function("J", [q], [ca.jacobian(self.links.tip(ca, q), q)])
        d = np.asarray(jac(self.q0)).T @ self.direction
        return np.where(d < 0.0, -1.0, 1.0)

    def _guesses(self, kind: str) -> list[tuple[np.ndarray, np.ndarray]]:
        N, n = self.intervals, self.n
        t = (np.arange(N) + 0.5) / N
        out = []
        tmax = self._lim["tau_theta_max"]
        sign = self._throw_signs()
        hold = self.g_start / tmax  # the motor torques that hold gravity at q0 (scaled)
        if kind == "rigid":
            for u in (np.tile((hold + sign)[:, None], (1, N)),
                      hold[:, None] + sign[:, None] * np.where(t < 0.25, -1.0, 1.0)):
                u = np.clip(u, -1.0, 1.0)
                out.append((self.rollout(kind, u), u))
            return out if self.is_robot else out[:1]
        # wind up, then throw: half the horizon each way, at an amplitude whose static
        # deflection stays well inside the limit (a rollout leaving the element's domain
        # would start IPOPT from NaN: then halved). A start whose rollout leaves the motor
        # speed or deflection limits starts IPOPT far from feasible (arm7 at the planar
        # amplitude: motors at 8 to 12 rad/s against 3, docs/optimal-control.md), so the
        # joints outside get their amplitude capped: J_theta ddtheta = tau_m - tau, and
        # the spring's torque tau opposes the motor while it winds up, so the scaled
        # amplitude a held over half the horizon gives at most |dtheta| <= a tau_theta_max
        # (T/2) / J_theta: the cap a <= dtheta_max J_theta / (tau_theta_max T/2), applied
        # to the joints outside. Where the rollout is still outside with every such joint
        # at or below its cap (the spring returning its energy, a joint driven by its
        # neighbours' motion), all amplitudes are halved. Starts inside are not changed.
        inertia = np.array([j.inertias["J_theta"] for j in self.joints])
        cap = self._lim["dtheta_max"] * inertia / (tmax * 0.5 * self.horizon)
        z_hi = self._adjustable.astype(float)
        presets = (0.0, 0.5, 1.0) if kind == "fixed" else (0.5,)
        if not self._adjustable.any():
            presets = (0.0,)
        lo, w = self._sigma_scale()
        for zp in presets:
            z0 = zp * z_hi
            sigma0 = lo + w * z0
            amp = np.empty(n)
            theta0 = self.q0.copy()
            for i, el in enumerate(self.elements):
                edge = abs(float(el.torque(el.phi_limit(sigma0[i]), sigma0[i])))
                amp[i] = min(0.3, 0.5 * edge / tmax[i])
                if self.is_robot and self.g_start[i] != 0.0:
                    try:
                        theta0[i] += deflection_for_torque(el, float(self.g_start[i]), sigma0[i])
                    except InfeasibleError:  # not at this preset: start at the limit
                        theta0[i] += math.copysign(el.phi_limit(sigma0[i]), self.g_start[i])
            for _ in range(START_HALVINGS):
                u = np.zeros((2 * n, N))
                u[:n] = hold[:, None] + (sign * amp)[:, None] * np.where(t < 0.5, -1.0, 1.0)
                u[n:] = z0[:, None]
                x, path = self._rollout(kind, u, z0, theta0)
                if not np.all(np.isfinite(x)):
                    amp *= 0.5
                    continue
                over = ~(self.start_excess(kind, x, path) <= 1.0)  # nan: outside too
                if not over.any():
                    break
                above = over & (amp > cap)
                if above.any():
                    amp[above] = cap[above]
                else:  # below the caps: halved everywhere (the links' coupling)
                    amp *= 0.5
            out.append((x, u))
        return out

    # ---------------------------------------------------------------- solve
    def _violation(self, s: dict[str, Any], w: np.ndarray, g: np.ndarray) -> float:
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(g))):
            return math.inf  # IPOPT stopped at an invalid number: nothing feasible here
        vx = np.maximum(s["lbx"] - w, 0.0).max(initial=0.0)
        vx = max(vx, np.maximum(w - s["ubx"], 0.0).max(initial=0.0))
        vg = np.maximum(s["lbg"] - g, 0.0).max(initial=0.0)
        vg = max(vg, np.maximum(g - s["ubg"], 0.0).max(initial=0.0))
        return float(max(vx, vg))

    def solve(self, kind: str = "variable", extra_starts: list[Solution] | None = None,
              guesses: bool = True, max_guesses: int | None = None) -> Solution:
        """Solves ``kind`` ("variable", "fixed" or "rigid") from several starts and returns
        the best converged solution. ``max_guesses``: use only the first so many of the
        built-in starts (>= 1; None: all). When no start converges: raises
        :class:`InfeasibleError` when IPOPT detected an infeasible problem
        (``Infeasible_Problem_Detected``) and no start found a feasible point, else
        :class:`ConvergenceError` (its ``status``: IPOPT's return status of the start
        closest to feasible, ``iterations``: IPOPT's iterations over all starts; e.g. an
        iteration limit ``ipopt.max_iter`` reached)."""
        if kind not in ("variable", "fixed", "rigid"):
            raise ParameterError(f"kind = {kind!r} is unknown", "kind")
        if max_guesses is not None and (isinstance(max_guesses, bool) or int(max_guesses) < 1):
            raise ParameterError(f"max_guesses = {max_guesses} must be >= 1", "max_guesses",
                                 max_guesses, 1)
        s = self._solver(kind)
        N = self.intervals
        starts = self._guesses(kind) if guesses else []
        if max_guesses is not None:
            starts = starts[:int(max_guesses)]
        for sol in extra_starts or []:
            starts.append(self._scaled(sol))
        t0 = time.perf_counter()
        best, tried, ok = None, [], 0
        iters = 0
        for x0, u0 in starts:
            x0 = self._to_nodes(x0, kind == "rigid")
            w0 = np.concatenate([x0.ravel(order="F"), u0.ravel(order="F")])
            r = s["solver"](x0=w0, lbx=s["lbx"], ubx=s["ubx"], lbg=s["lbg"], ubg=s["ubg"])
            st = s["solver"].stats()
            iters += int(st.get("iter_count", 0))
            w = np.asarray(r["x"]).ravel()
            g = np.asarray(r["g"]).ravel()
            viol = self._violation(s, w, g)
            value = -float(r["f"]) * s["vref"]
            conv = bool(st["success"]) and viol <= FEASIBILITY_TOL
            ok += conv
            tried.append((conv, value, viol, st["return_status"], w, st.get("iter_count", 0)))
        elapsed = time.perf_counter() - t0
        conv_runs = [c for c in tried if c[0]]
        if conv_runs:
            best = max(conv_runs, key=lambda c: c[1])
        else:
            self._raise_unsolved(kind, tried, iters)
        conv, value, viol, status, w, _ = best
        nx, nu = s["nx"], s["nu"]
        X = self._to_nodes(w[: nx * (N + 1)].reshape((nx, N + 1), order="F"), kind == "rigid",
                           back=True)
        U = w[nx * (N + 1):].reshape((nu, N), order="F")
        return self._physical(kind, X, U, conv, viol, status, len(starts), ok, elapsed, iters)

    @staticmethod
    def _raise_unsolved(kind: str, tried: list[tuple], iters: int) -> None:
        """No start converged: an :class:`InfeasibleError` when IPOPT proved (locally) that
        no feasible point is near (``Infeasible_Problem_Detected``) and no start found one,
        else a :class:`ConvergenceError` naming IPOPT's statuses and the iterations (an
        iteration limit, a restoration failure or an invalid number prove nothing)."""
        best = min(tried, key=lambda c: c[2])  # the start closest to feasible
        statuses = sorted({c[3] for c in tried})
        feasible = best[2] <= FEASIBILITY_TOL
        if not feasible and INFEASIBLE_STATUS in statuses:
            raise InfeasibleError(
                f"the throw problem ({kind}) is infeasible: IPOPT detected an infeasible "
                f"problem and no start found a feasible point (smallest constraint violation "
                f"{best[2]:.3g}; IPOPT: {', '.join(statuses)})",
                "limits", best[2],
            )
        where = ("a feasible point was found" if feasible else
                 f"smallest constraint violation {best[2]:.3g}")
        raise ConvergenceError(
            f"the {kind} throw problem did not converge from any of {len(tried)} start(s) "
            f"in {iters} IPOPT iterations (IPOPT: {', '.join(statuses)}; {where}): "
            "not a result; raise the iteration limit or give a better start",
            kind, best[2], status=best[3], iterations=iters,
        )

    def _physical(self, kind, X, U, conv, viol, status, starts, ok, elapsed, iters) -> Solution:
        N, n = self.intervals, self.n
        tmax = self._lim["tau_theta_max"]
        lo, w = self._sigma_scale()
        t = np.linspace(0.0, self.horizon, N + 1)
        if kind == "rigid":
            q, dq = X[:n].T, X[n:].T
            x = np.hstack([q, q, np.full((N + 1, n), np.nan), dq, dq])
            u = np.hstack([np.clip(tmax * U.T, -tmax, tmax), np.full((N, n), np.nan)])
        else:
            # IPOPT may relax the bounds by its tolerance (1e-8): clipped back into range
            s_lo = np.array([a for a, _ in self.sigma_ranges])
            s_hi = np.array([b for _, b in self.sigma_ranges])
            sig = np.clip(lo + w * X[2 * n:3 * n].T, s_lo, s_hi)
            x = np.hstack([X[:n].T, X[n:2 * n].T, sig, X[3 * n:4 * n].T, X[4 * n:].T])
            u = np.hstack([np.clip(tmax * U[:n].T, -tmax, tmax),
                           np.clip(lo + w * U[n:].T, s_lo, s_hi)])
        ev = self.objective_value(x[-1, n:2 * n], x[-1, 4 * n:])
        extra = {k: v for k, v in ev.items() if k != "value"}
        extra["link_speeds"] = x[-1, 4 * n:].tolist()
        return Solution(kind, ev["value"], t, x, u, conv, viol, status, starts, ok, elapsed, iters,
                        extra)

    def _scaled(self, sol: Solution) -> tuple[np.ndarray, np.ndarray]:
        n = self.n
        lo, w = self._sigma_scale()
        x = sol.x.T.copy()
        x[2 * n:3 * n] = (x[2 * n:3 * n] - lo[:, None]) / w[:, None]
        u = sol.u.T.copy()
        u[:n] /= self._lim["tau_theta_max"][:, None]
        u[n:] = (u[n:] - lo[:, None]) / w[:, None]
        return x, u

    def rigid_closed_form(self) -> float | None:
        """dq(T) of the rigid joint: maximal torque until the speed limit,
        min(tau_theta_max T / (J_theta + J_q), dtheta_max) (rad/s); None for a robot."""
        if self.is_robot:
            return None
        inr = self.joint.inertias
        j = inr["J_theta"] + inr["J_q"]
        return min(self.limits["tau_theta_max"] * self.horizon / j, self.limits["dtheta_max"])

    def compare(self) -> dict[str, Any]:
        """The designer's comparison: variable stiffness optimum, best fixed preset,
        rigid actuator, and the gain (the objective over the rigid actuator's). Raises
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
                variable.solve_time, variable.iterations,
                dict(fixed.extra, **{"from": "fixed optimum"}))
        try:
            rigid = self.solve("rigid")
        except InfeasibleError:
            rigid = None
        gain = None if rigid is None or rigid.value <= 0.0 else variable.value / rigid.value
        return {"variable": variable, "fixed": fixed, "rigid": rigid, "gain": gain}


def preset_fraction(el: Any, sigma: float) -> float:
    """The preset fraction of ``sigma`` on element ``el`` (1 = stiffest, 0 = softest)."""
    soft, stiff = el.sigma_from_fraction(0.0), el.sigma_from_fraction(1.0)
    return 1.0 if stiff == soft else float((sigma - soft) / (stiff - soft))


def stiffness_profile(problem: ThrowProblem, sol: Solution, i: int = 0) -> dict[str, Any]:
    """k_phi(0, sigma_i(t)) of joint ``i`` (from 0) along the optimum: start, end,
    extremes, and a description."""
    el = problem.elements[i]
    sig = sol.block("sigma")[:, i]
    k = np.asarray(el.stiffness(np.zeros_like(sig), sig))
    k0, k1 = float(k[0]), float(k[-1])
    rel = (k1 - k0) / max(k0, 1e-300)
    if abs(rel) < 0.05 and (k.max() - k.min()) < 0.05 * k0:
        desc = "constant stiffness"
    elif rel > 0.05:
        desc = "soft first, then stiff"
    elif rel < -0.05:
        desc = "stiff first, then soft"
    else:
        desc = "stiffness changed and returned"
    return {
        "description": desc,
        "k_phi0_start": k0,
        "k_phi0_end": k1,
        "k_phi0_min": float(k.min()),
        "k_phi0_max": float(k.max()),
        "preset_start": preset_fraction(el, float(sig[0])),
        "preset_end": preset_fraction(el, float(sig[-1])),
    }

"""The link side of the throw as CasADi expressions: M(q) ddq + h(q, dq) = tau.

Two link models share one interface (:meth:`forward`, :meth:`tip`):

* :class:`ConstantInertia`: the single joint, J_q ddq = tau (no gravity, no geometry): the
  one-link robot of the joint's own link inertia;
* :class:`UrdfChain`: the rigid links of a URDF (a kinematic tree of revolute and
  continuous joints; fixed joints merge their link into the moving body they hang from),
  read here in Python with the core's conventions (``crates/varistiff-core/src/rigid/
  urdf.rs``: joint order depth first in document order, rpy = Rz Ry Rx, axis normalised,
  gravity 9.81 m/s^2 along the base's -z). The dynamics is a Newton-Euler recursion (RNEA)
  in body coordinates, the mass matrix by the composite-rigid-body algorithm and the
  forward dynamics by the tree's L' D L factorisation (Featherstone, Rigid Body Dynamics
  Algorithms, 2008), written with constants as numbers so that zero and unit factors emit
  no operation; CasADi differentiates them exactly. ``tests/test_optimal_throw_robot.py``
  checks M(q), h(q, dq), g(q) and the RNEA against the core's
  :class:`varistiff.model.rigid_body.RigidBody` to 1e-10, and the tip's position and velocity
  against Pinocchio.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from varistiff.errors import ParameterError, UrdfError
from varistiff.optimal import require_casadi

#: Gravitational acceleration of the base frame (m/s^2), the core's default.
GRAVITY = (0.0, 0.0, -9.81)


def _floats(text: str | None, default: tuple[float, ...], what: str) -> np.ndarray:
    if text is None:
        return np.array(default, dtype=float)
    try:
        v = np.array([float(x) for x in text.split()], dtype=float)
    except ValueError:
        raise UrdfError(
            f"{what}: {text!r} is not a list of numbers",
            element=what,
            problem="not a number",
            kind="number",
        ) from None
    if v.shape != (len(default),) or not np.all(np.isfinite(v)):
        raise UrdfError(
            f"{what}: {text!r} must be {len(default)} finite numbers",
            element=what,
            problem="not finite",
            kind="number",
        )
    return v


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    """The URDF rotation Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _origin(el: ET.Element | None, what: str) -> tuple[np.ndarray, np.ndarray]:
    """(rotation, translation) of an ``<origin>`` (identity when absent)."""
    if el is None:
        return np.eye(3), np.zeros(3)
    xyz = _floats(el.get("xyz"), (0.0, 0.0, 0.0), what)
    rpy = _floats(el.get("rpy"), (0.0, 0.0, 0.0), what)
    return rpy_matrix(*rpy), xyz


@dataclass
class Body:
    """One moving body: the frame of its joint (placement in the parent body's frame,
    ``rot``, ``pos``; unit ``axis`` in that frame), its mass (kg), centre of mass (m, body
    frame) and inertia about the centre (kg m^2, body frame)."""

    name: str
    parent: int | None
    rot: np.ndarray
    pos: np.ndarray
    axis: np.ndarray
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))


def _skew_steiner(m: float, c: np.ndarray) -> np.ndarray:
    """m (|c|^2 I - c c'): the parallel-axis term."""
    return m * (float(c @ c) * np.eye(3) - np.outer(c, c))


def _mass_properties(
    bodies: list[Body],
    links: list[str],
    inertials: dict[str, ET.Element | None],
    placed: dict[str, tuple[int | None, np.ndarray, np.ndarray]],
) -> None:
    """Sets each body's mass (kg), centre of mass (m, in its frame) and inertia about it
    (kg m^2) from the inertials of the links ``placed`` on it (URDF links of zero mass or
    without an inertial add nothing)."""
    # mass properties, accumulated about each body's origin in its frame
    acc = [[0.0, np.zeros(3), np.zeros((3, 3))] for _ in bodies]
    for lk in links:
        body, rot, pos = placed[lk]
        inr = inertials[lk]
        if body is None or inr is None:
            continue
        m_el = inr.find("mass")
        mass = float(m_el.get("value", "0")) if m_el is not None else 0.0
        i_el = inr.find("inertia")
        g = {
            k: float(i_el.get(k, "0")) if i_el is not None else 0.0
            for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        }
        i_in = np.array(
            [
                [g["ixx"], g["ixy"], g["ixz"]],
                [g["ixy"], g["iyy"], g["iyz"]],
                [g["ixz"], g["iyz"], g["izz"]],
            ]
        )
        ro, po = _origin(inr.find("origin"), lk)
        fr, fp = rot @ ro, pos + rot @ po
        a = acc[body]
        a[0] += mass
        a[1] = a[1] + mass * fp
        a[2] = a[2] + fr @ i_in @ fr.T + _skew_steiner(mass, fp)
    for b, (m, first, i_o) in zip(bodies, acc, strict=True):
        b.mass = m
        b.com = first / m if m > 0.0 else np.zeros(3)
        b.inertia = i_o - _skew_steiner(m, b.com)


class ConstantInertia:
    """The single joint's link: J_q ddq = tau (kg m^2, > 0), no gravity, no geometry."""

    def __init__(self, j_q: float) -> None:
        self.n = 1
        self.j_q = float(j_q)
        self.joint_names = ["joint"]
        self.gravity = np.zeros(3)

    def forward(self, ca: Any, q: Any, dq: Any, tau: Any, armature: Any = None) -> Any:
        """ddq (rad/s^2) under the link torques ``tau`` (N m) with ``armature`` added to
        the diagonal (kg m^2)."""
        m = self.j_q if armature is None else self.j_q + armature[0]
        return tau / m

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """g(q) (N m): none."""
        return np.zeros(1)

    def tip(self, ca: Any, q: Any) -> Any:  # pragma: no cover - guarded by the problem
        """None: a :class:`ParameterError` (a single joint has no tip)."""
        raise ParameterError("a single joint has no tip: use link-speed", "objective")


class UrdfChain:
    """The rigid links of a URDF file as CasADi expressions (see the module docstring).

    path: the URDF file; tip: the link whose frame origin is the end effector (default the
    link with the most joints between it and the root, the last such in the file; for
    planar_2r the ``tip`` link 0.5 m beyond joint2); gravity: m/s^2 in the base frame.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        tip: str | None = None,
        gravity: tuple[float, float, float] = GRAVITY,
    ) -> None:
        try:
            root = ET.parse(os.fspath(path)).getroot()
        except (OSError, ET.ParseError) as exc:
            raise UrdfError(
                f"file '{path}': {exc}", element=str(path), problem=str(exc), kind="file"
            ) from None
        self.name = root.get("name", "")
        links = [lk.get("name", "") for lk in root.findall("link")]
        inertials = {lk.get("name", ""): lk.find("inertial") for lk in root.findall("link")}
        joints = root.findall("joint")
        parent_of: dict[str, ET.Element] = {}
        children: dict[str, list[ET.Element]] = {lk: [] for lk in links}
        for j in joints:
            p = j.find("parent").get("link") if j.find("parent") is not None else None
            c = j.find("child").get("link") if j.find("child") is not None else None
            if p not in children or c not in children:
                raise UrdfError(
                    f"joint {j.get('name')!r}: unknown link",
                    element=j.get("name"),
                    problem="unknown link",
                    kind="link",
                )
            parent_of[c] = j
            children[p].append(j)
        roots = [lk for lk in links if lk not in parent_of]
        if len(roots) != 1:
            raise UrdfError(
                f"URDF {path}: {len(roots)} root links, expected one",
                element=str(path),
                problem="not a tree",
                kind="tree",
            )
        self.bodies: list[Body] = []
        # link -> (moving body index or None for the base, pose of the link in that body)
        placed: dict[str, tuple[int | None, np.ndarray, np.ndarray]] = {
            roots[0]: (None, np.eye(3), np.zeros(3))
        }
        depth = {roots[0]: 0}
        stack = list(reversed(children[roots[0]]))
        while stack:
            j = stack.pop()
            name = j.get("name", "")
            p, c = j.find("parent").get("link"), j.find("child").get("link")
            body, rp, pp = placed[p]
            ro, po = _origin(j.find("origin"), name)
            rot, pos = rp @ ro, pp + rp @ po
            kind = j.get("type")
            if kind == "fixed":
                placed[c] = (body, rot, pos)
                depth[c] = depth[p]
            elif kind in ("revolute", "continuous"):
                ax = j.find("axis")
                axis = _floats(None if ax is None else ax.get("xyz"), (1.0, 0.0, 0.0), name)
                if np.linalg.norm(axis) == 0.0:
                    raise UrdfError(
                        f"joint {name!r}: zero axis", element=name, problem="zero axis", kind="axis"
                    )
                self.bodies.append(Body(name, body, rot, pos, axis / np.linalg.norm(axis)))
                placed[c] = (len(self.bodies) - 1, np.eye(3), np.zeros(3))
                depth[c] = depth[p] + 1
            else:
                raise UrdfError(
                    f"joint {name!r}: type {kind!r} is not supported (revolute, continuous, fixed)",
                    element=name,
                    problem="unsupported",
                    kind="joint_type",
                )
            stack.extend(reversed(children[c]))
        _mass_properties(self.bodies, links, inertials, placed)
        self.n = len(self.bodies)
        if self.n == 0:
            raise ParameterError(f"robot {self.name!r} has no revolute joint", "robot")
        self.joint_names = [b.name for b in self.bodies]
        self.gravity = np.asarray(gravity, dtype=float)
        if tip is None:
            deepest = max(depth.values())
            tip = [lk for lk in links if depth.get(lk) == deepest][-1]
        if tip not in placed or placed[tip][0] is None:
            moving = [lk for lk in links if lk in placed and placed[lk][0] is not None]
            raise ParameterError(
                f"tip = {tip!r} is not a moving link of {self.name!r}: valid "
                f"are {', '.join(moving)}",
                "tip",
            )
        self.tip_link = tip
        self._tip = placed[tip]

    # ------------------------------------------------------------------ kinematics
    def _rotation(self, ca: Any, axis: np.ndarray, angle: Any) -> Any:
        """Rodrigues: the rotation by ``angle`` about the unit ``axis`` (CasADi)."""
        k = ca.DM(
            np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        )
        return ca.DM.eye(3) + ca.sin(angle) * k + (1.0 - ca.cos(angle)) * (k @ k)

    def frames(self, ca: Any, q: Any) -> list[tuple[Any, Any]]:
        """World rotation and origin of every body frame at q."""
        out: list[tuple[Any, Any]] = []
        for i, b in enumerate(self.bodies):
            if b.parent is None:
                rp, pp = ca.DM.eye(3), ca.DM.zeros(3)
            else:
                rp, pp = out[b.parent]
            r = rp @ ca.DM(b.rot) @ self._rotation(ca, b.axis, q[i])
            out.append((r, pp + rp @ ca.DM(b.pos)))
        return out

    def tip(self, ca: Any, q: Any) -> Any:
        """The tip's position in the base frame (m) at q."""
        body, _rot, pos = self._tip
        r, p = self.frames(ca, q)[body]
        return p + r @ ca.DM(pos)

    # ------------------------------------------------------------------ dynamics
    # The dynamics in body coordinates (each body's vectors in its own joint frame), with
    # numbers kept as Python floats: a zero or a unit factor (an axis along a coordinate
    # axis, a centre of mass on one, a diagonal inertia, a body at rest in M(q)'s columns)
    # emits no operation, and M(q) depends on the relative angles only. On planar_2r this
    # is about half the world-coordinate recursion's instructions.
    def _joint_rotation(self, ca: Any, i: int, angle: Any) -> list[list[Any]]:
        """^pR_i: body i's axes in its parent's frame, the fixed placement times the
        rotation by ``angle`` about the unit axis, as a 3 x 3 list (floats where constant):
        R = c (I - a a') + s [a]x + a a'."""
        a = self.bodies[i].axis
        c, sn = ca.cos(angle), ca.sin(angle)
        k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        aa = np.outer(a, a)
        rj = [[_add(_add(_mul(float(np.eye(3)[r, col] - aa[r, col]), c),
                         _mul(float(k[r, col]), sn)), float(aa[r, col]))
               for col in range(3)] for r in range(3)]
        return _matmat(self.bodies[i].rot, rj)

    def _recursion(self, ca: Any, rots: list[Any], dq: list[Any], ddq: list[Any],
                   gravity: bool, want: list[int] | None = None) -> list[Any]:
        """Newton-Euler in body coordinates: joint torques (moments about each joint's
        axis at its origin) for the rotations ``rots`` (^pR_i), speeds and accelerations
        (lists, floats where constant); only the joints in ``want`` (default all)."""
        n = self.n
        w: list[Any] = [None] * n
        dw: list[Any] = [None] * n
        ao: list[Any] = [None] * n
        f: list[Any] = [None] * n
        m: list[Any] = [None] * n
        g0 = [-float(x) for x in self.gravity] if gravity else [0.0, 0.0, 0.0]
        for i, b in enumerate(self.bodies):
            e = _transpose(rots[i])  # parent frame -> body i
            if b.parent is None:
                wp, dwp, aop = [0.0] * 3, [0.0] * 3, g0
            else:
                wp, dwp, aop = w[b.parent], dw[b.parent], ao[b.parent]
            ax = [float(x) for x in b.axis]
            pos = [float(x) for x in b.pos]
            wpi = _matvec(e, wp)
            wi = _vadd(wpi, _vscale(dq[i], ax))
            dwi = _vadd(_vadd(_matvec(e, dwp), _vscale(ddq[i], ax)),
                        _cross(wpi, _vscale(dq[i], ax)))
            aoi = _matvec(e, _vadd(aop, _vadd(_cross(dwp, pos), _cross(wp, _cross(wp, pos)))))
            c = [float(x) for x in b.com]
            inr = [[float(x) for x in row] for row in b.inertia]
            ac = _vadd(aoi, _vadd(_cross(dwi, c), _cross(wi, _cross(wi, c))))
            fi = _vscale(b.mass, ac)
            mi = _vadd(_vadd(_matvec(inr, dwi), _cross(wi, _matvec(inr, wi))), _cross(c, fi))
            w[i], dw[i], ao[i], f[i], m[i] = wi, dwi, aoi, fi, mi
        tau: list[Any] = [0.0] * n
        want_set = set(range(n)) if want is None else set(want)
        for i in reversed(range(n)):
            if i in want_set:
                tau[i] = _dot([float(x) for x in self.bodies[i].axis], m[i])
            p = self.bodies[i].parent
            if p is not None:
                r = rots[i]  # body i -> parent
                fp = _matvec(r, f[i])
                pos = [float(x) for x in self.bodies[i].pos]
                f[p] = _vadd(f[p], fp)
                m[p] = _vadd(m[p], _vadd(_matvec(r, m[i]), _cross(pos, fp)))
        return tau

    def _scalars(self, ca: Any, v: Any) -> list[Any]:
        """The n entries of ``v`` as a list, numbers as floats (their zeros emit nothing)."""
        if isinstance(v, (int, float, np.ndarray, list, tuple)) or isinstance(v, ca.DM):
            return [float(x) for x in np.asarray(ca.DM(v) if isinstance(v, ca.DM) else v,
                                                 dtype=float).ravel()]
        out = []
        for i in range(self.n):
            x = v[i]
            out.append(float(x) if x.is_constant() else x)
        return out

    def _rotations(self, ca: Any, q: Any) -> list[Any]:
        qs = self._scalars(ca, q)
        return [self._joint_rotation(ca, i, qs[i]) for i in range(self.n)]

    def rnea(self, ca: Any, q: Any, dq: Any, ddq: Any, gravity: bool = True) -> Any:
        """Inverse dynamics tau = M(q) ddq + h(q, dq) (N m), h with gravity when
        ``gravity``: Newton-Euler in body coordinates, moments about each joint origin."""
        tau = self._recursion(ca, self._rotations(ca, q), self._scalars(ca, dq),
                              self._scalars(ca, ddq), gravity)
        return ca.vertcat(*tau)

    def _mass_entries(self, ca: Any, rots: list[Any]) -> list[list[Any]]:
        """M(q) as an n x n list by the composite-rigid-body algorithm in body coordinates
        (Featherstone, 6.2): each subtree's mass, first moment h and inertia about its
        root joint's origin, then per joint i the force and moment of a unit acceleration
        about its axis, a x h and I_o a, carried to the ancestors j: M_ij = a_j . moment.
        Only the entries on and above the diagonal are computed, mirrored below it."""
        n = self.n
        comp = []
        for b in self.bodies:
            c = np.asarray(b.com, dtype=float)
            i_o = b.inertia + _skew_steiner(b.mass, c)
            comp.append([float(b.mass), [float(x) for x in b.mass * c],
                         [[float(x) for x in row] for row in i_o]])
        for i in reversed(range(n)):
            p = self.bodies[i].parent
            if p is None:
                continue
            m, h, i_o = comp[i]
            r = rots[i]
            pos = [float(x) for x in self.bodies[i].pos]
            rh = _matvec(r, h)
            rir = _matmat(_matmat(r, i_o), _transpose(r))
            # about the parent's origin: + (2 pos.h) E - h pos' - pos h' + m (|pos|^2 E - pos pos')
            ph = _dot(pos, rh)
            pp = float(np.dot(pos, pos))
            for a_ in range(3):
                for b_ in range(3):
                    e = 1.0 if a_ == b_ else 0.0
                    shift = _add(_add(_mul(2.0 * e, ph), _mul(-pos[b_], rh[a_])),
                                 _add(_mul(-pos[a_], rh[b_]), m * (pp * e - pos[a_] * pos[b_])))
                    rir[a_][b_] = _add(rir[a_][b_], shift)
            cp = comp[p]
            cp[0] += m
            cp[1] = _vadd(cp[1], _vadd(rh, [m * x for x in pos]))
            cp[2] = [[_add(cp[2][a_][b_], rir[a_][b_]) for b_ in range(3)] for a_ in range(3)]
        out: list[list[Any]] = [[0.0] * n for _ in range(n)]
        for i in range(n):
            ax = [float(x) for x in self.bodies[i].axis]
            _m, h, i_o = comp[i]
            force, moment = _cross(ax, h), _matvec(i_o, ax)
            out[i][i] = _dot(ax, moment)
            j = i
            while self.bodies[j].parent is not None:
                r = rots[j]
                pos = [float(x) for x in self.bodies[j].pos]
                force = _matvec(r, force)
                moment = _vadd(_matvec(r, moment), _cross(pos, force))
                j = self.bodies[j].parent
                out[j][i] = out[i][j] = _dot([float(x) for x in self.bodies[j].axis], moment)
        return out

    def mass_matrix(self, ca: Any, q: Any) -> Any:
        """M(q) (kg m^2): the composite-rigid-body algorithm (the upper triangle,
        mirrored)."""
        e = self._mass_entries(ca, self._rotations(ca, q))
        return ca.vertcat(*[ca.horzcat(*row) for row in e])

    def bias(self, ca: Any, q: Any, dq: Any) -> Any:
        """h(q, dq) = C(q, dq) dq + g(q) (N m)."""
        return self.rnea(ca, q, dq, ca.DM.zeros(self.n), gravity=True)

    def forward(self, ca: Any, q: Any, dq: Any, tau: Any, armature: Any = None) -> Any:
        """ddq = (M(q) + diag(armature))^-1 (tau - h(q, dq)) (rad/s^2), by the tree's
        L' D L factorisation of M (Featherstone, Rigid Body Dynamics Algorithms, 6.5: no
        fill-in, no pivoting: M is positive definite)."""
        n = self.n
        rots = self._rotations(ca, q)
        h = self._recursion(ca, rots, self._scalars(ca, dq), [0.0] * n, True)
        mm = self._mass_entries(ca, rots)
        if armature is not None:
            arm = self._scalars(ca, armature)
            for i in range(n):
                mm[i][i] = _add(mm[i][i], arm[i])
        ts = self._scalars(ca, tau)
        b = [_add(ts[i], _mul(-1.0, h[i])) for i in range(n)]
        parent = [bd.parent for bd in self.bodies]
        # factorise in place: mm[k][k] -> D_k, mm[k][i] (i an ancestor of k) -> L_ki
        for k in reversed(range(n)):
            i = parent[k]
            while i is not None:
                a = _div(mm[k][i], mm[k][k])
                j = i
                while j is not None:
                    mm[i][j] = _add(mm[i][j], _mul(-1.0, _mul(a, mm[k][j])))
                    j = parent[j]
                mm[k][i] = a
                i = parent[i]
        # L' y = b (leaves first), then D z = y, then L x = z (root first)
        for k in reversed(range(n)):
            i = parent[k]
            while i is not None:
                b[i] = _add(b[i], _mul(-1.0, _mul(mm[k][i], b[k])))
                i = parent[i]
        x = [_div(b[k], mm[k][k]) for k in range(n)]
        for k in range(n):
            i = parent[k]
            while i is not None:
                x[k] = _add(x[k], _mul(-1.0, _mul(mm[k][i], x[i])))
                i = parent[i]
        return ca.vertcat(*x)

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """g(q) (N m) as numbers."""
        ca = require_casadi()
        qs = ca.DM(np.asarray(q, dtype=float))
        g = self.rnea(ca, qs, ca.DM.zeros(self.n), ca.DM.zeros(self.n), gravity=True)
        return np.asarray(ca.evalf(g)).ravel()


# ---------------------------------------------------------------------- scalar algebra
# Vectors and matrices as Python lists whose entries are floats (constants) or CasADi
# scalars: a zero or unit factor emits no operation.
def _num(x: Any) -> bool:
    return isinstance(x, (int, float))


def _mul(a: Any, b: Any) -> Any:
    if _num(a) and _num(b):
        return float(a) * float(b)
    if _num(a):
        a, b = b, a
    if _num(b):
        if b == 0.0:
            return 0.0
        if b == 1.0:
            return a
        if b == -1.0:
            return -a
    return a * b


def _add(a: Any, b: Any) -> Any:
    if _num(a) and _num(b):
        return float(a) + float(b)
    if _num(a) and a == 0.0:
        return b
    if _num(b) and b == 0.0:
        return a
    return a + b


def _div(a: Any, b: Any) -> Any:
    if _num(a) and a == 0.0:
        return 0.0
    return a / b


def _dot(a: list[Any], b: list[Any]) -> Any:
    out: Any = 0.0
    for x, y in zip(a, b, strict=True):
        out = _add(out, _mul(x, y))
    return out


def _vadd(a: list[Any], b: list[Any]) -> list[Any]:
    return [_add(x, y) for x, y in zip(a, b, strict=True)]


def _vscale(k: Any, v: list[Any]) -> list[Any]:
    return [_mul(k, x) for x in v]


def _cross(a: list[Any], b: list[Any]) -> list[Any]:
    return [_add(_mul(a[1], b[2]), _mul(-1.0, _mul(a[2], b[1]))),
            _add(_mul(a[2], b[0]), _mul(-1.0, _mul(a[0], b[2]))),
            _add(_mul(a[0], b[1]), _mul(-1.0, _mul(a[1], b[0])))]


def _matvec(m: Any, v: list[Any]) -> list[Any]:
    return [_dot([m[r][c] for c in range(3)], v) for r in range(3)]


def _matmat(a: Any, b: Any) -> list[list[Any]]:
    return [[_dot([a[r][k] for k in range(3)], [b[k][c] for k in range(3)]) for c in range(3)]
            for r in range(3)]


def _transpose(m: list[list[Any]]) -> list[list[Any]]:
    return [[m[c][r] for c in range(3)] for r in range(3)]

"""The link side of the throw as CasADi expressions: M(q) ddq + h(q, dq) = tau.

Two link models share one interface (:meth:`forward`, :meth:`tip`):

* :class:`ConstantInertia`: the single joint, J_q ddq = tau (no gravity, no geometry): the
  one-link robot of the joint's own link inertia;
* :class:`UrdfChain`: the rigid links of a URDF (a kinematic tree of revolute and
  continuous joints; fixed joints merge their link into the moving body they hang from),
  read here in Python with the core's conventions (``crates/varistiff-core/src/rigid/
  urdf.rs``: joint order depth first in document order, rpy = Rz Ry Rx, axis normalised,
  gravity 9.81 m/s^2 along the base's -z). The dynamics is a Newton-Euler recursion (RNEA)
  in world coordinates, the mass matrix its columns (CRBA by unit accelerations), so that
  CasADi differentiates them exactly. ``tests/test_optimal_throw_robot.py`` checks M(q),
  h(q, dq), g(q) and the RNEA against the core's :class:`varistiff.rigid_body.RigidBody`
  to 1e-10, and the tip's position and velocity against Pinocchio.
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
        # mass properties, accumulated about each body's origin in its frame
        acc = [[0.0, np.zeros(3), np.zeros((3, 3))] for _ in self.bodies]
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
        for b, (m, first, i_o) in zip(self.bodies, acc, strict=True):
            b.mass = m
            b.com = first / m if m > 0.0 else np.zeros(3)
            b.inertia = i_o - _skew_steiner(m, b.com)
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
    def rnea(self, ca: Any, q: Any, dq: Any, ddq: Any, gravity: bool = True) -> Any:
        """Inverse dynamics tau = M(q) ddq + h(q, dq) (N m), h with gravity when
        ``gravity``: Newton-Euler in world coordinates, moments about each joint origin."""
        fr = self.frames(ca, q)
        n = self.n
        g = ca.DM(self.gravity if gravity else np.zeros(3))
        w, dw, ao, axes = [], [], [], []
        force, moment = [None] * n, [None] * n
        for i, b in enumerate(self.bodies):
            r, o = fr[i]
            a = r @ ca.DM(b.axis)  # the axis is unmoved by its own rotation
            if b.parent is None:
                wp, dwp, aop, op = ca.DM.zeros(3), ca.DM.zeros(3), -g, ca.DM.zeros(3)
            else:
                wp, dwp, aop, op = w[b.parent], dw[b.parent], ao[b.parent], fr[b.parent][1]
            wi = wp + a * dq[i]
            dwi = dwp + a * ddq[i] + ca.cross(wp, a * dq[i])
            rr = o - op
            aoi = aop + ca.cross(dwp, rr) + ca.cross(wp, ca.cross(wp, rr))
            rc = r @ ca.DM(b.com)
            ac = aoi + ca.cross(dwi, rc) + ca.cross(wi, ca.cross(wi, rc))
            inr = r @ ca.DM(b.inertia) @ r.T
            f = b.mass * ac
            m = inr @ dwi + ca.cross(wi, inr @ wi) + ca.cross(rc, f)
            w.append(wi)
            dw.append(dwi)
            ao.append(aoi)
            axes.append(a)
            force[i], moment[i] = f, m
        tau = [None] * n
        for i in reversed(range(n)):
            tau[i] = ca.dot(axes[i], moment[i])
            p = self.bodies[i].parent
            if p is not None:
                force[p] = force[p] + force[i]
                moment[p] = moment[p] + moment[i] + ca.cross(fr[i][1] - fr[p][1], force[i])
        return ca.vertcat(*tau)

    def mass_matrix(self, ca: Any, q: Any) -> Any:
        """M(q) (kg m^2): the RNEA's columns under unit accelerations, no velocity, no
        gravity (symmetrised: the two halves agree to rounding)."""
        n = self.n
        zero = ca.DM.zeros(n)
        cols = [self.rnea(ca, q, zero, ca.DM(np.eye(n)[:, j]), gravity=False) for j in range(n)]
        m = ca.horzcat(*cols)
        return 0.5 * (m + m.T)

    def bias(self, ca: Any, q: Any, dq: Any) -> Any:
        """h(q, dq) = C(q, dq) dq + g(q) (N m)."""
        return self.rnea(ca, q, dq, ca.DM.zeros(self.n), gravity=True)

    def forward(self, ca: Any, q: Any, dq: Any, tau: Any, armature: Any = None) -> Any:
        """ddq = (M(q) + diag(armature))^-1 (tau - h(q, dq)) (rad/s^2)."""
        m = self.mass_matrix(ca, q)
        if armature is not None:
            m = m + ca.diag(armature)
        return ca.solve(m, tau - self.bias(ca, q, dq))

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """g(q) (N m) as numbers."""
        ca = require_casadi()
        qs = ca.DM(np.asarray(q, dtype=float))
        g = self.rnea(ca, qs, ca.DM.zeros(self.n), ca.DM.zeros(self.n), gravity=True)
        return np.asarray(ca.evalf(g)).ravel()

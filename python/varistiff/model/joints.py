"""Joints: an elastic element with the inertias of model (4) and the motor torque limit."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from varistiff import _core
from varistiff.files import joint_toml
from varistiff.model.elements import ElasticElement


class Joint:
    """An immutable, validated joint.

    element: the elastic element; j_theta: motor inertia on the link side (kg m^2, > 0);
    j_q: link inertia (kg m^2, > 0); j_c: circular-spline inertia (kg m^2, >= 0);
    j_r: roller inertia in its coordinate (kg, >= 0); j_sigma: adjuster inertia (>= 0);
    gear_ratio: harmonic-drive ratio n (> 0); tau_theta_max: motor torque limit (N m, > 0).
    dtheta_max: motor speed limit, link side (rad/s, > 0); dsigma_max: adjuster speed limit
    (sigma unit/s, > 0); None (and for tau_theta_max, inf) means none: the core's default.
    The simulator does not enforce the speed limits; the optimal control of explosive
    motions (:mod:`varistiff.optimal`) does.
    """

    def __init__(
        self,
        element: ElasticElement,
        j_theta: float,
        j_q: float,
        j_c: float = 0.0,
        j_r: float = 0.0,
        j_sigma: float = 0.0,
        gear_ratio: float = 100.0,
        tau_theta_max: float = math.inf,
        name: str = "custom",
        dtheta_max: float | None = None,
        dsigma_max: float | None = None,
    ) -> None:
        speed = {k: v for k, v in (("dtheta_max", dtheta_max), ("dsigma_max", dsigma_max))
                 if v is not None}  # absent: the core's default
        self._core = _core.Joint(
            element._core, j_theta, j_q, j_c, j_r, j_sigma, gear_ratio, tau_theta_max, **speed
        )
        self.name = name
        #: Dissipation read from a joint file's [dissipation] table (else None); pass it
        #: to ``simulate(..., dissipation=joint.dissipation)``.
        self.dissipation = None

    @classmethod
    def from_inertias(
        cls, element: ElasticElement, inertias: Mapping[str, float], name: str = "custom",
        **limits: float,
    ) -> Joint:
        """A joint of ``element`` with ``inertias`` named as :attr:`inertias` names them
        (J_theta, J_q, J_c, J_r, J_sigma, gear_ratio, tau_theta_max; units as in
        :class:`Joint`); ``limits``: ``dtheta_max``, ``dsigma_max`` (absent: the core's)."""
        i = inertias
        return cls(
            element,
            j_theta=i["J_theta"],
            j_q=i["J_q"],
            j_c=i["J_c"],
            j_r=i["J_r"],
            j_sigma=i["J_sigma"],
            gear_ratio=i["gear_ratio"],
            tau_theta_max=i["tau_theta_max"],
            name=name,
            **limits,
        )

    @classmethod
    def _wrap(cls, core: Any, name: str) -> Joint:
        obj = cls.__new__(cls)
        obj._core = core
        obj.name = name
        obj.dissipation = None
        return obj

    @classmethod
    def from_file(cls, path: Any) -> Joint:
        """A joint from a TOML joint file (see :mod:`varistiff.files.joint_file`)."""
        return joint_toml.load(cls, path)

    def to_toml(self) -> str:
        """The joint as joint-file text; ``Joint.from_file`` reads it back exactly."""
        return joint_toml.dumps(self)

    def save(self, path: Any) -> None:
        """Writes the joint as a TOML joint file."""
        joint_toml.save(self, path)

    @property
    def element(self) -> ElasticElement:
        """The joint's elastic element."""
        return ElasticElement(self._core.element)

    @property
    def inertias(self) -> dict[str, float]:
        """J_theta, J_q, J_c, J_r, J_sigma, gear_ratio, tau_theta_max."""
        return dict(self._core.inertias())

    @property
    def limits(self) -> dict[str, float]:
        """The motor limits: tau_theta_max (N m), dtheta_max (rad/s), dsigma_max (sigma
        unit/s); inf where there is none."""
        return dict(self._core.limits())

    @property
    def J_theta(self) -> float:  # noqa: N802 - the paper's name
        """Motor inertia J_theta reflected to the joint (kg m^2, > 0)."""
        return self.inertias["J_theta"]

    @property
    def J_q(self) -> float:  # noqa: N802 - the paper's name
        """Link inertia J_q (kg m^2, > 0)."""
        return self.inertias["J_q"]

    def params(self) -> dict[str, Any]:
        """Every parameter: the element's own names, inertias, sigma and phi limits."""
        el = self.element
        out: dict[str, Any] = {"name": self.name}
        out.update(el.params())
        out.update(self.inertias)
        lo, hi = el.sigma_range
        out["sigma_min"] = lo
        out["sigma_max"] = hi
        out["phi_max"] = el.phi_max
        return out

    def __repr__(self) -> str:
        return f"Joint({self.name!r}, {self.element.kind})"


def builtin_joints() -> list[str]:
    """Names of the built-in parameter sets (see docs/parameters.md)."""
    return list(_core.Joint.builtin_names())


def joint(name: str) -> Joint:
    """A built-in joint by name, e.g. ``joint("vs_joint")``, or a joint file's path
    (``joint("my_joint.toml")``)."""
    if name not in builtin_joints() and joint_toml.looks_like_path(name):
        return joint_toml.load(Joint, name)
    return Joint._wrap(_core.Joint.builtin(name), name)

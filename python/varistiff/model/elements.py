"""Elastic elements: the torque-deflection law of a joint and its stiffness adjuster.

All evaluations are vectorised: ``phi`` (rad) and ``sigma`` (the adjuster position, unit per
element) broadcast against each other like numpy arrays. Points outside the valid ranges
raise :class:`~varistiff.errors.ParameterError`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from varistiff import _core

_FIELDS = (
    "potential",
    "tau",
    "k_phi",
    "dk_dphi",
    "dtau_dsigma",
    "dv_dsigma",
    "j_r",
    "dj_r_dphi",
)


class ElasticElement:
    """An immutable, validated elastic element; build it with the constructors below."""

    def __init__(self, core: Any) -> None:
        self._core = core

    # Constructors ------------------------------------------------------------------------
    @classmethod
    def cam_roller_circular(
        cls, k: float, rho: float, radius: float, sigma_min: float, sigma_max: float, phi_max: float
    ) -> ElasticElement:
        """VS-Joint cam-roller-spring with a circular-groove cam (paper eqs. (3), (7), (10)).

        k: spring rate (N/m, > 0); rho: groove radius (m, > 0); radius: cam contact radius
        (m, > 0); sigma_min, sigma_max: spring preload range (m, 0 <= min < max);
        phi_max: deflection limit (rad, 0 < phi_max < rho/radius).
        """
        return cls(_core.Element.cam_roller_circular(k, rho, radius, sigma_min, sigma_max, phi_max))

    @classmethod
    def cam_roller_polynomial(
        cls,
        k: float,
        coeffs: tuple[float, float, float, float],
        sigma_min: float,
        sigma_max: float,
        phi_max: float,
    ) -> ElasticElement:
        """Cam-roller-spring with the even polynomial lift f = c2 phi^2 + c4 phi^4 + c6 phi^6
        + c8 phi^8 (m); c2 > 0, the others >= 0."""
        return cls(
            _core.Element.cam_roller_polynomial(k, list(coeffs), sigma_min, sigma_max, phi_max)
        )

    @classmethod
    def cam_roller_spline(
        cls,
        k: float,
        phi_samples: Any,
        f_samples: Any,
        sigma_min: float,
        sigma_max: float,
        phi_max: float,
    ) -> ElasticElement:
        """Cam-roller-spring with a smooth (C2 cubic) spline through samples of the cam lift
        f(phi) (m) at phi >= 0 (rad): at least 4 samples, phi strictly increasing from 0,
        f(0) = 0, f non-decreasing; the profile is extended evenly to phi < 0."""
        core = _core.Element.cam_roller_spline(
            k,
            [float(x) for x in np.ravel(phi_samples)],
            [float(x) for x in np.ravel(f_samples)],
            sigma_min,
            sigma_max,
            phi_max,
        )
        return cls(core)

    @classmethod
    def cam_roller_from_function(
        cls,
        k: float,
        lift,
        sigma_min: float,
        sigma_max: float,
        phi_max: float,
        n_samples: int = 65,
    ) -> ElasticElement:
        """Cam-roller-spring whose lift is a Python callable ``lift(phi) -> f`` (m): the
        callable is sampled once on [0, phi_max] and a spline is laid through the samples,
        so the simulation never calls back into Python."""
        phi = np.linspace(0.0, float(phi_max), int(n_samples))
        f = np.array([float(lift(x)) for x in phi])
        return cls.cam_roller_spline(k, phi, f, sigma_min, sigma_max, phi_max)

    @classmethod
    def sinh_antagonistic(
        cls, k: float, a: float, sigma_max: float, deflection_limit: float
    ) -> ElasticElement:
        """Antagonistic sinh springs (qbmove): tau = 2 k sinh(a phi) cosh(a sigma); k (N m,
        > 0), a (1/rad, > 0), co-contraction sigma in [0, sigma_max] (rad), one spring's
        deflection limit (rad, > sigma_max)."""
        return cls(_core.Element.sinh_antagonistic(k, a, sigma_max, deflection_limit))

    @classmethod
    def bavs(
        cls, ka: float, kb: float, ke: float, sigma_max: float, deflection_limit: float
    ) -> ElasticElement:
        """Bidirectional antagonistic with cams (BAVS): ka, kb (N m, 0 < ka <= kb), ke
        (1/rad, > 0), sigma in [0, sigma_max] (rad), deflection limit (rad)."""
        return cls(_core.Element.bavs(ka, kb, ke, sigma_max, deflection_limit))

    @classmethod
    def quasi_antagonistic(
        cls, a: float, b: float, sigma_min: float, sigma_max: float, phi_max: float
    ) -> ElasticElement:
        """QA-Joint law tau = 2 a e^{-b sigma} sinh(b phi) (paper eqs. (19)-(20)).

        a: torque scale (N m, > 0); b: exponent (1/rad, > 0); sigma range (rad,
        sigma_min < sigma_max; larger sigma is softer); phi_max: deflection limit (rad, > 0).
        """
        return cls(_core.Element.quasi_antagonistic(a, b, sigma_min, sigma_max, phi_max))

    @classmethod
    def linear(cls, k: float, phi_max: float) -> ElasticElement:
        """Linear spring (SEA): k (N m/rad, > 0), phi_max (rad, > 0)."""
        return cls(_core.Element.linear(k, phi_max))

    # Properties --------------------------------------------------------------------------
    @property
    def kind(self) -> str:
        """Element kind, e.g. ``"cam_roller"``."""
        return self._core.kind

    @property
    def sigma_range(self) -> tuple[float, float]:
        """Valid adjuster interval (sigma_min, sigma_max)."""
        return tuple(self._core.sigma_range)

    @property
    def sigma_stiffest(self) -> float:
        """Adjuster position of the stiffest preset (the paper's 100 % preset)."""
        return self._core.sigma_stiffest

    @property
    def phi_max(self) -> float:
        """Largest deflection limit over the sigma range (rad)."""
        return self._core.phi_max_overall

    def phi_limit(self, sigma: float) -> float:
        """Deflection limit |phi| <= phi_limit(sigma) (rad) at preset sigma."""
        return self._core.phi_max(float(sigma))

    def sigma_from_fraction(self, fraction: float) -> float:
        """Adjuster position of a preset fraction in [0, 1] (1 = stiffest)."""
        return self._core.sigma_from_fraction(float(fraction))

    def params(self) -> dict[str, Any]:
        """The element's parameters under its own names."""
        return dict(self._core.params())

    # Evaluation --------------------------------------------------------------------------
    def evaluate(self, phi: Any, sigma: Any) -> dict[str, np.ndarray]:
        """Potential and derivatives at (phi, sigma): keys potential (J), tau (N m),
        k_phi (N m/rad), dk_dphi, dtau_dsigma, dv_dsigma, j_r, dj_r_dphi."""
        p, s = np.broadcast_arrays(np.asarray(phi, dtype=float), np.asarray(sigma, dtype=float))
        shape = p.shape
        out = self._core.evaluate(np.ascontiguousarray(p).ravel(), np.ascontiguousarray(s).ravel())
        return {k: np.asarray(out[k]).reshape(shape) for k in _FIELDS}

    def torque(self, phi: Any, sigma: Any) -> np.ndarray:
        """Joint torque tau = dV/dphi (N m) at deflections ``phi`` (rad, |phi| <=
        ``phi_limit(sigma)``) and presets ``sigma`` (the element's unit, inside
        ``sigma_range``); vectorised, broadcasting ``phi`` against ``sigma``."""
        return self.evaluate(phi, sigma)["tau"]

    def stiffness(self, phi: Any, sigma: Any) -> np.ndarray:
        """Instantaneous stiffness k_phi = dtau/dphi (N m/rad) at ``phi`` (rad) and
        ``sigma``, as :meth:`torque`."""
        return self.evaluate(phi, sigma)["k_phi"]

    def potential(self, phi: Any, sigma: Any) -> np.ndarray:
        """Potential energy V (J) at ``phi`` (rad) and ``sigma``, as :meth:`torque`."""
        return self.evaluate(phi, sigma)["potential"]

    def __repr__(self) -> str:
        return f"ElasticElement({self.kind}, {self.params()})"

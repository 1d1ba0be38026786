"""A test-bed plant: what a real bench adds to the ideal simulation (paper Sec. V.B).

The paper's Figs. 16 and 17 are experiments on the DLR joint test bed; Fig. 15 is a bench
measurement. ``simulate(..., testbed=True)`` (CLI ``--testbed``) runs the controller with
its nominal model against a plant that carries what a bench has: encoder resolution on
theta and q, sensor noise, one control step of delay, motor (gear) friction, the low
friction and intrinsic damping of the compliance mechanism, a link bearing friction, the
full model (4) as the plant and a model mismatch drawn (seeded) within stated tolerances.
The torque the controller feeds back is always the estimate from the measured deflection
through its own (nominal) element, tau_hat = tau(theta_m - q_m, sigma_m) (Sec. V.B; the
core's ``torque_estimate`` in ``control/state_feedback.rs``): there is no torque sensor.

Every number, its reasoning and which are assumptions: docs/parameters.md, "The test bed".
The pieces are the core's own options (``SensorNoise``, ``Dissipation``, ``delay_steps``,
``controller_joint``); this module only fixes their values.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from varistiff.errors import ParameterError
from varistiff.model.joints import Joint
from varistiff.model.model_errors import perturbed_joint
from varistiff.model.scenario import Dissipation, SensorNoise


@dataclass(frozen=True)
class TestBed:
    """The bench's imperfections (defaults: docs/parameters.md, "The test bed").

    motor_encoder_counts: counts per motor revolution (integer >= 1), before the gear of
    ratio n, so the motor angle theta resolves 2 pi / (counts n) rad.
    link_encoder_counts: counts per link revolution of the link-side encoder (>= 1); q
    resolves 2 pi / counts rad.
    position_noise: Gaussian noise on theta and q before quantisation (std in counts, >= 0).
    dtheta_std, dq_std: velocity noise (rad/s, >= 0), the residue of differentiating and
    filtering the encoders.
    delay_steps: control steps between measurement and applied torque (0..16).
    motor_coulomb, motor_viscous: gear friction as a fraction of tau_theta_max (N m per
    N m, and N m s/rad per N m), >= 0.
    compliance_friction: Coulomb friction of the compliance mechanism as a fraction of the
    element's peak torque (at the stiffest preset and phi_max), >= 0 (the hysteresis and dead
    zone of Fig. 15). compliance_damping_ratio: intrinsic damping of the spring, as the
    damping ratio of J_q on k_phi(0) at the stiffest preset, >= 0.
    link_coulomb: link bearing friction, a fraction of tau_theta_max, >= 0.
    v_s: Coulomb smoothing velocity (rad/s, > 0).
    j_theta_tol, j_q_tol, stiffness_tol: model mismatch: the plant's J_theta, J_q and
    torque map are the nominal ones times a factor drawn uniformly in 1 +- tol (0 <= tol
    < 0.5).
    model: the plant's model, ``"full"`` ((4), the real joint) or ``"reduced"``.
    seed: seeds the mismatch draw and the sensor noise (integer in [0, 2^32 - 1]).
    """

    __test__ = False  # not a pytest test class despite its name

    motor_encoder_counts: int = 2**14
    link_encoder_counts: int = 2**17
    position_noise: float = 0.5
    dtheta_std: float = 1e-3
    dq_std: float = 5e-3
    delay_steps: int = 1
    motor_coulomb: float = 0.005
    motor_viscous: float = 0.005
    compliance_friction: float = 0.002
    compliance_damping_ratio: float = 0.005
    link_coulomb: float = 0.0005
    v_s: float = 1e-3
    j_theta_tol: float = 0.05
    j_q_tol: float = 0.10
    stiffness_tol: float = 0.03
    model: str = "full"
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("motor_encoder_counts", "link_encoder_counts"):
            _check_int(name, getattr(self, name), 1, 2**40)
        _check_int("delay_steps", self.delay_steps, 0, 16)
        _check_int("seed", self.seed, 0, 2**32 - 1)
        for name in (
            "position_noise",
            "dtheta_std",
            "dq_std",
            "motor_coulomb",
            "motor_viscous",
            "compliance_friction",
            "compliance_damping_ratio",
            "link_coulomb",
        ):
            _check_float(name, getattr(self, name), 0.0, math.inf)
        _check_float("v_s", self.v_s, 0.0, math.inf, strict=True)
        for name in ("j_theta_tol", "j_q_tol", "stiffness_tol"):
            _check_float(name, getattr(self, name), 0.0, 0.5, strict_hi=True)
        if self.model not in ("full", "reduced"):
            raise ParameterError(
                f"testbed model = {self.model!r} is unknown: valid are full, reduced",
                "testbed.model",
            )

    def resolution(self, joint: Joint) -> tuple[float, float]:
        """The encoder steps (rad) of theta and q on ``joint``."""
        n = joint.inertias["gear_ratio"]
        return (
            2 * math.pi / (self.motor_encoder_counts * max(n, 1.0)),
            2 * math.pi / self.link_encoder_counts,
        )

    def factors(self) -> dict[str, float]:
        """The drawn mismatch factors (plant / nominal) of J_theta, J_q and the torque map."""
        rng = np.random.default_rng(self.seed)
        u = rng.uniform(-1.0, 1.0, 3)
        return {
            "J_theta": float(1 + self.j_theta_tol * u[0]),
            "J_q": float(1 + self.j_q_tol * u[1]),
            "stiffness": float(1 + self.stiffness_tol * u[2]),
        }

    def noise(self, joint: Joint) -> SensorNoise:
        """The sensors: quantised, noisy encoders and noisy velocities."""
        d_theta, d_q = self.resolution(joint)
        return SensorNoise(
            theta_std=self.position_noise * d_theta,
            q_std=self.position_noise * d_q,
            dtheta_std=self.dtheta_std,
            dq_std=self.dq_std,
            theta_quant=d_theta,
            q_quant=d_q,
            seed=self.seed,
        )

    def dissipation(self, joint: Joint) -> Dissipation:
        """Friction and damping of the bench's joint (absolute values for ``joint``)."""
        el = joint.element
        s = el.sigma_stiffest
        tau_peak = float(abs(el.torque(el.phi_limit(s), s)))
        k0 = float(el.stiffness(0.0, s))
        tmax = joint.inertias["tau_theta_max"]
        return Dissipation(
            d_phi=2 * self.compliance_damping_ratio * math.sqrt(k0 * joint.J_q),
            tau_f_phi=self.compliance_friction * tau_peak,
            b_theta=self.motor_viscous * tmax,
            fc_theta=self.motor_coulomb * tmax,
            b_q=0.0,
            fc_q=self.link_coulomb * tmax,
            v_s=self.v_s,
        )

    def plant(self, joint: Joint) -> Joint:
        """The bench's joint: ``joint`` with the drawn mismatch."""
        f = self.factors()
        return perturbed_joint(
            joint, f"{joint.name}-testbed", f["stiffness"], f["J_theta"], f["J_q"]
        )

    def describe(self, joint: Joint) -> dict[str, Any]:
        """Every setting and the absolute values it gives on ``joint`` (for params/summary)."""
        d_theta, d_q = self.resolution(joint)
        return {
            **asdict(self),
            "theta_resolution": d_theta,
            "q_resolution": d_q,
            "mismatch_factors": self.factors(),
            "dissipation": self.dissipation(joint).to_dict(),
        }


def resolve(testbed: Any) -> TestBed | None:
    """``None``/``False`` -> None, ``True`` -> the default bench, a TestBed as is."""
    if testbed is None or testbed is False:
        return None
    if testbed is True:
        return TestBed()
    if isinstance(testbed, TestBed):
        return testbed
    raise ParameterError(
        f"testbed = {testbed!r} must be True, False, None or a varistiff.TestBed", "testbed"
    )


def apply(bed: TestBed, joint: Joint, controller: Any, given: dict[str, Any]) -> dict[str, Any]:
    """The simulate keywords of a run of ``joint`` (the controller's nominal model) on the
    bench: plant joint, controller_joint, controller (with the delay), dissipation, noise,
    model. ``given`` holds the caller's values of those keywords; setting any of them as
    well as the test bed is ambiguous and a :class:`ParameterError`."""
    for name in ("dissipation", "noise", "controller_joint"):
        if given.get(name) is not None:
            raise ParameterError(
                f"{name} and testbed are both given: the test bed sets {name} itself",
                name,
            )
    if controller.delay_steps != 0 or "delay_steps" in controller.extra:
        raise ParameterError(
            "the controller's delay_steps and testbed are both given: the test bed sets "
            "the delay itself",
            "delay_steps",
        )
    return {
        "joint": bed.plant(joint),
        "controller_joint": joint,
        "controller": dataclasses.replace(controller, delay_steps=bed.delay_steps),
        "dissipation": bed.dissipation(joint),
        "noise": bed.noise(joint),
        "model": bed.model,
    }


def _check_int(name: str, v: Any, lo: int, hi: int) -> None:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
        raise ParameterError(
            f"testbed {name} = {v!r} must be an integer in [{lo}, {hi}]",
            f"testbed.{name}",
            None,
            float(lo),
            float(hi),
        )


def _check_float(
    name: str, v: Any, lo: float, hi: float, strict: bool = False, strict_hi: bool = False
) -> None:
    ok = isinstance(v, (int, float, np.floating)) and not isinstance(v, bool) and math.isfinite(v)
    ok = ok and (v > lo if strict else v >= lo) and (v < hi if strict_hi else v <= hi)
    if not ok:
        raise ParameterError(
            f"testbed {name} = {v!r} must be a finite number in {'(' if strict else '['}"
            f"{lo:g}, {hi:g}{')' if strict_hi else ']'}",
            f"testbed.{name}",
            None,
            lo,
            hi,
        )

"""The model errors a robustness study draws and the test bed applies: a scaled stiffness
map, drawn friction and damping, seeded sensor noise, and each error source switched on
alone (docs/robustness.md). The physics below the studies: the single joint's
(:mod:`varistiff.studies.robustness`), the robot's (:mod:`varistiff.studies.robot_robustness`)
and the test bed (:mod:`varistiff.sim.testbed`) draw their errors here."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from varistiff.errors import ParameterError
from varistiff.model.elements import TORQUE_SCALES, ElasticElement
from varistiff.model.joints import Joint
from varistiff.model.scenario import Dissipation, SensorNoise

ENCODER_COUNTS = 2**18  # per revolution: quantisation step 2 pi / 2^18 rad


def scaled_element(el: ElasticElement, factor: float) -> ElasticElement:
    """The element with its torque (and stiffness) map scaled by ``factor`` (> 0): its
    spec with every torque-scale parameter (the core's listing, ``TORQUE_SCALES``)
    multiplied by ``factor``."""
    spec = el.spec()
    for name in TORQUE_SCALES[spec["kind"]]:
        spec[name] = factor * spec[name]
    return ElasticElement.from_spec(spec)


def perturbed_joint(
    joint: Joint,
    name: str,
    stiffness: float = 1.0,
    j_theta: float = 1.0,
    j_q: float = 1.0,
    tau_theta_max: float | None = None,
) -> Joint:
    """``joint`` with a case's model errors, named ``name``: its element's torque map scaled
    by ``stiffness`` (> 0), J_theta and J_q by the factors ``j_theta`` and ``j_q`` (> 0),
    the motor torque limit ``tau_theta_max`` (N m, > 0) when given; the other inertias and
    the gear ratio as they are, the speed limits the core's defaults."""
    i = joint.inertias
    i.update(J_theta=i["J_theta"] * j_theta, J_q=i["J_q"] * j_q)
    if tau_theta_max is not None:
        i["tau_theta_max"] = tau_theta_max
    return Joint.from_inertias(scaled_element(joint.element, stiffness), i, name)


def drawn_dissipation(rng: np.random.Generator) -> Dissipation:
    """The friction and damping of one case, five uniform draws from ``rng`` in a fixed
    order (spring damping, motor viscous and Coulomb, link viscous and Coulomb)."""
    return Dissipation(
        d_phi=float(rng.uniform(0.0, 0.2)),
        b_theta=float(rng.uniform(0.0, 1.0)),
        fc_theta=float(rng.uniform(0.0, 0.5)),
        b_q=float(rng.uniform(0.0, 0.2)),
        fc_q=float(rng.uniform(0.0, 0.2)),
        v_s=1e-2,
    )


def case_noise(seed: int, i: int) -> SensorNoise:
    """Sensor noise and encoder quantisation of case ``i`` of the study seeded ``seed``."""
    quant = 2 * np.pi / ENCODER_COUNTS
    return SensorNoise(
        theta_std=1e-5,
        q_std=1e-5,
        dtheta_std=1e-3,
        dq_std=1e-3,
        theta_quant=quant,
        q_quant=quant,
        seed=seed * 100003 + i,
    )


def check_sources(sources: Iterable[str], valid: tuple[str, ...]) -> set[str]:
    """``sources`` as a set, each one of ``valid`` (else a :class:`ParameterError`)."""
    on = set(sources)
    bad = sorted(on - set(valid))
    if bad:
        raise ParameterError(
            f"source = {bad[0]!r} is unknown: valid are {', '.join(valid)}", "sources"
        )
    return on


def _kept(obj: object, on: bool, names: tuple[str, ...]) -> dict[str, float]:
    """The fields ``names`` of ``obj`` as they are when ``on``, else 0."""
    return {k: getattr(obj, k) if on else 0.0 for k in names}


def restricted_dissipation(d: Dissipation, on: set[str]) -> Dissipation:
    """``d`` with the viscous friction and spring damping only if "friction" is ``on``,
    the Coulomb friction only if "coulomb" is."""
    return Dissipation(
        **_kept(d, "friction" in on, ("d_phi", "b_theta", "b_q")),
        **_kept(d, "coulomb" in on, ("fc_theta", "fc_q")),
        v_s=d.v_s,
    )


def restricted_noise(n: SensorNoise, on: set[str]) -> SensorNoise:
    """``n`` with its Gaussian noise only if "noise" is ``on``, its quantisation only if
    "quantisation" is."""
    return SensorNoise(
        **_kept(n, "noise" in on, ("theta_std", "q_std", "dtheta_std", "dq_std")),
        **_kept(n, "quantisation" in on, ("theta_quant", "q_quant")),
        seed=n.seed,
    )

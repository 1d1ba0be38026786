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


def restricted_dissipation(d: Dissipation, on: set[str]) -> Dissipation:
    """``d`` with the viscous friction and spring damping only if "friction" is ``on``,
    the Coulomb friction only if "coulomb" is."""
    fric, coul = "friction" in on, "coulomb" in on
    return Dissipation(
        d_phi=d.d_phi if fric else 0.0,
        b_theta=d.b_theta if fric else 0.0,
        fc_theta=d.fc_theta if coul else 0.0,
        b_q=d.b_q if fric else 0.0,
        fc_q=d.fc_q if coul else 0.0,
        v_s=d.v_s,
    )


def restricted_noise(n: SensorNoise, on: set[str]) -> SensorNoise:
    """``n`` with its Gaussian noise only if "noise" is ``on``, its quantisation only if
    "quantisation" is."""
    noisy, quant = "noise" in on, "quantisation" in on
    return SensorNoise(
        theta_std=n.theta_std if noisy else 0.0,
        q_std=n.q_std if noisy else 0.0,
        dtheta_std=n.dtheta_std if noisy else 0.0,
        dq_std=n.dq_std if noisy else 0.0,
        theta_quant=n.theta_quant if quant else 0.0,
        q_quant=n.q_quant if quant else 0.0,
        seed=n.seed,
    )

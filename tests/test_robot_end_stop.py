"""A robot's default end stop in a resting contact: arm7's wrist pressed into its stop by a
constant 80 N m (its spring gives at most about 54 N m) while the default controller holds
the arm. The stop is critically damped for the wrist link itself, so the default RK4 at
10 kHz integrates the contact (an end stop damped for the single joint's 0.25 kg m^2 link,
1000 times the wrist's, blew up at t = 2.0013 s on the reduced model), and the adaptive
integrator is not held to microsecond steps (4.6 million evaluations over 10 s before)."""

from __future__ import annotations

import pytest
import varistiff as vs

DURATION = 3.0
PUSH = {7: vs.ConstantTorque(80.0, 2.0)}


@pytest.mark.parametrize("model", ["reduced", "full"])
def test_the_wrist_rests_in_its_end_stop_at_the_default_step(model):
    arm = vs.robot("arm7")
    r = vs.simulate(arm, preset=1.0, duration=DURATION, model=model, log_rate=10,
                    disturbance=PUSH)  # fmt: skip
    assert r.completed, r.error
    assert r.params["end_stop_hits"] >= 1
    a = vs.simulate(arm, preset=1.0, duration=DURATION, model=model, log_rate=10,
                    disturbance=PUSH, integrator="adaptive", rtol=1e-6, atol=1e-6)  # fmt: skip
    assert a.completed, a.error
    # one 7-evaluation step per 1 ms tick is the floor; the contact costs less than 2x it
    floor = 7 * round(DURATION / 1e-3)
    assert a.params["work"]["evaluations"] < 2 * floor, a.params["work"]

"""A controller written in Python (the slow, flexible path): a motor PD with gravity
compensation, called every control step with the measurement and the reference."""

import math

import varistiff as vs

MGL = 1.0 * 9.81 * 0.2


def my_pd(meas, ref):
    return 500.0 * (ref["q"] - meas["theta"]) - 20.0 * meas["dtheta"] + MGL * math.sin(ref["q"])


r = vs.simulate(
    "qa_joint",
    my_pd,
    reference=vs.Step(0.0, 0.4, 0.2, 0.5),
    duration=2.0,
    gravity=vs.Gravity(mass=1.0, com=0.2),
)
print("link angle at the end:", r.q[-1])

"""Quick start: a built-in joint, its stiffness, a preset, a simulation and its plot."""

import varistiff as vs
from varistiff.model.presets import preset, stiffness_range

joint = vs.joint("vs_joint")
el = joint.element
print("k_phi at 100 % preset, phi = 0 and 0.1 rad:", el.stiffness([0.0, 0.1], el.sigma_stiffest))
print("feasible stiffness at 20 N m:", stiffness_range(joint, 20.0))
print("preset for 20 N m at 250 N m/rad:", preset(joint, 20.0, 250.0))

result = vs.simulate(
    joint,
    "state-feedback",
    preset=0.1,
    reference=vs.Step(q0=0.0, q1=0.5, t0=0.5, duration=0.5),
    duration=3.0,
)
print(result.to_pandas().tail())
result.plot(title="vs_joint, 10 % preset").savefig("quickstart.png")

# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Quickstart
#
# A variable stiffness actuator (VSA) has a positioning motor (angle `theta`), a link
# (angle `q`) and a nonlinear spring between them whose stiffness is set by a small second
# motor (the preset `sigma`). The deflection is `phi = theta - q`, the spring torque `tau`
# and the stiffness `k_phi = dtau/dphi`. This page takes a built-in joint through its
# stiffness, a preset, a simulation under the paper's state-feedback controller (12), and
# the results. Units are SI throughout (rad, N m, N m/rad, s).

# %%
import numpy as np
import varistiff as vs
from varistiff.model.presets import preset, stiffness_range

print("varistiff", vs.__version__)
print("built-in joints:", vs.builtin_joints())

# %% [markdown]
# ## A joint and its elastic element
#
# `vs.joint(name)` returns a built-in parameter set; its `element` is the spring mechanism.
# `torque` and `stiffness` are vectorised over the deflection `phi` (rad) at a preset
# `sigma` (the element's own unit: m of spring compression for the VS-Joint's cam).

# %%
joint = vs.joint("vs_joint")
el = joint.element
phi = np.linspace(-0.1, 0.1, 5)
print("sigma range:", el.sigma_range, "stiffest at", el.sigma_stiffest)
print("k_phi at the stiffest preset (N m/rad):", el.stiffness(phi, el.sigma_stiffest))
print("k_phi at 10 % preset (N m/rad):", el.stiffness(phi, el.sigma_from_fraction(0.1)))

# %% [markdown]
# ## A preset for a torque and a stiffness
#
# The presets (15)-(18) find `sigma_d` and `phi_d` that give a wanted stiffness at a wanted
# torque, inside the band of stiffness that is feasible at that torque.

# %%
print("feasible stiffness at 20 N m:", stiffness_range(joint, 20.0))
p = preset(joint, torque=20.0, stiffness=250.0)
print(p)

# %% [markdown]
# ## A simulation
#
# `vs.simulate` runs the full model (4) under a controller; `"state-feedback"` is the
# paper's gain-scheduled vibration damping controller (12) with its gains re-optimised at
# every control step (14). The reference is a smooth 0.5 rad step.

# %%
result = vs.simulate(
    joint,
    "state-feedback",
    preset=0.1,
    reference=vs.Step(q0=0.0, q1=0.5, t0=0.5, duration=0.5),
    duration=3.0,
)
df = result.to_pandas()
print(f"{len(df)} samples of {len(df.columns)} signals")
print("final link angle q (rad):", result.q[-1])
assert abs(result.q[-1] - 0.5) < 1e-3  # the link has settled on the reference
df[["t", "q_d", "q", "theta", "tau", "k_phi"]].tail()

# %%
fig = result.plot(title="vs_joint, 10 % preset")

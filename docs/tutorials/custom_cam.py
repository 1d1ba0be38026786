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
# # A custom cam joint
#
# The VS-Joint's spring acts through a cam: a roller pressed by a spring of rate `k_s`
# (N/m) with preload `sigma` (m) runs on a cam whose lift `f(phi)` (m) sets the torque
# `tau = k_s (sigma + f) f'` and the stiffness `k_phi = k_s (f'^2 + (sigma + f) f'')`.
# Here we design our own cam from samples of its lift, build a joint with it, check its
# characteristic, save it as a joint file, and simulate it.

# %%
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import varistiff as vs

# %% [markdown]
# ## The cam from samples
#
# The lift must be smooth, even and non-decreasing in `|phi|`; a C2 spline goes through
# the samples. Arguments: spring rate `k_s` (N/m, > 0), the samples, the preset range
# `sigma_min`, `sigma_max` (m) and the deflection limit `phi_max` (rad).

# %%
phi_s = np.linspace(0.0, 0.3, 13)
lift = 0.02 * phi_s**2 + 0.3 * phi_s**4  # m
element = vs.ElasticElement.cam_roller_spline(50_000.0, phi_s, lift, 0.002, 0.03, 0.25)
joint = vs.Joint(element, j_theta=0.5, j_q=0.5, tau_theta_max=100.0, name="my_cam_joint")

# %% [markdown]
# The cam is progressive: the stiffness grows with the deflection, and with the preload.

# %%
phi = np.linspace(-0.25, 0.25, 201)
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.5))
for frac in (0.0, 0.5, 1.0):
    sigma = element.sigma_from_fraction(frac)
    ax1.plot(phi, element.torque(phi, sigma), label=f"sigma = {1e3 * sigma:.1f} mm")
    ax2.plot(phi, element.stiffness(phi, sigma))
ax1.set(xlabel="phi (rad)", ylabel="tau (N m)")
ax2.set(xlabel="phi (rad)", ylabel="k_phi (N m/rad)")
ax1.legend()
fig.tight_layout()

# %% [markdown]
# A check against the formula: at `phi = 0` the lift's slope is zero, so
# `k_phi(0) = k_s sigma f''(0) = k_s sigma 2 c2` with `c2 = 0.02 m/rad^2`. The spline only
# interpolates the polynomial, so its curvature at 0 is off by about 1 % with 13 samples;
# sampling the lift function densely (`cam_roller_from_function`, 65 samples) closes most
# of the gap.

# %%
sigma = element.sigma_from_fraction(1.0)
exact = 50_000.0 * sigma * 2 * 0.02
dense = vs.ElasticElement.cam_roller_from_function(
    50_000.0, lambda x: 0.02 * x**2 + 0.3 * x**4, 0.002, 0.03, 0.25
)
for label, e in (("13 samples", element), ("65 samples", dense)):
    k0 = float(e.stiffness([0.0], sigma)[0])
    print(f"{label}: k_phi(0) = {k0:.4f} N m/rad, formula {exact:.4f}, error {k0 / exact - 1:+.2%}")
err13 = abs(float(element.stiffness([0.0], sigma)[0]) / exact - 1)
err65 = abs(float(dense.stiffness([0.0], sigma)[0]) / exact - 1)
assert err65 < err13 < 0.02

# %% [markdown]
# ## A joint file
#
# The joint saves as TOML (schema version 1) and loads back; the file can go under version
# control and be given to the CLI: `varistiff simulate --joint my_cam_joint.toml ...`.

# %%
path = Path(tempfile.mkdtemp()) / "my_cam_joint.toml"
joint.save(path)
print(path.read_text()[:400])
again = vs.Joint.from_file(path)
assert again.params() == joint.params()

# %% [markdown]
# ## Simulated under the paper's controller
#
# The gain-scheduled state feedback (12) designs its gains for the local stiffness at every
# control step, so it works on a cam it has never seen.

# %%
r = vs.simulate(again, reference=vs.Step(0.0, 0.3, 0.5, 0.5), duration=2.0)
print("final link angle:", r.q[-1], "rad")
print("stiffness range in the run:", r.k_phi.min(), "to", r.k_phi.max(), "N m/rad")
assert abs(r.q[-1] - 0.3) < 1e-3
fig = r.plot(title="my_cam_joint")

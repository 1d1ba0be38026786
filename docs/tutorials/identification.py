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
# # From bench measurements to a joint
#
# The paper checks its compliance model on a test bench (Sec. V.B, Fig. 15): slow loading
# and unloading loops with the motor held show the torque-deflection characteristic `tau(phi)`
# at each preset `sigma`, and the friction of the compliance mechanism as a dead zone. This
# page does what a user with a bench does: measure, identify the elastic element and its
# friction, save the joint as a file, and simulate with it. The bench here is simulated
# (a VS-Joint whose mechanism has friction, measured by a torque sensor with noise); a real
# bench writes the same CSV columns `phi, sigma, tau, dphi` (rad, element unit, N m, rad/s).

# %%
import tempfile
from pathlib import Path

import numpy as np
import varistiff as vs
from varistiff.identification.loops import loop_rate, simulate_loops

truth = vs.joint("vs_joint")
el = truth.element
sigmas = [el.sigma_from_fraction(f) for f in (0.2, 0.5, 0.9)]
peak = float(el.torque(0.85 * el.phi_limit(sigmas[1]), sigmas[1]))
tau_f = 0.005 * peak  # compliance friction: 0.5 % of the peak torque (N m)
v_s = 0.02 * 0.35 * min(el.phi_limit(s) for s in sigmas) * min(loop_rate(truth, s) for s in sigmas)
bench = simulate_loops(truth, sigmas, tau_f_phi=tau_f, v_s=v_s, noise=0.001 * peak, every=20)
print(bench.head(3))
print(len(bench), "samples at", len(sigmas), "presets")

# %% [markdown]
# ## Identification
#
# `vs.identify` fits every element family it knows by least squares and keeps the one with
# the smallest BIC (`element="auto"`); for the cam roller it lays a spline through the cam
# lift. The friction of the mechanism is fitted with the same smoothed Coulomb law the
# simulator uses (smoothing velocity `v_s`, rad/s).

# %%
res = vs.identify(bench, element="auto", v_s=v_s)
print("element:", res.kind)
print(f"friction: true {tau_f:.4g} N m, identified {res.friction['tau_f_phi']:.4g} N m")
assert abs(res.friction["tau_f_phi"] / tau_f - 1.0) < 0.05

# %% [markdown]
# The identified characteristic against the true one at the middle preset: the torque and
# the stiffness `k_phi = dtau/dphi` over the measured deflections.

# %%
joint = res.joint(inertias_from="vs_joint", name="identified_vs_joint")
phi = np.linspace(0.02, 0.15, 6)
s = sigmas[1]
err_tau = np.max(np.abs(joint.element.torque(phi, s) / el.torque(phi, s) - 1.0))
err_k = np.max(np.abs(joint.element.stiffness(phi, s) / el.stiffness(phi, s) - 1.0))
print(f"largest relative error: torque {err_tau:.2e}, stiffness {err_k:.2e}")
assert err_tau < 0.01 and err_k < 0.05

# %% [markdown]
# ## A joint file, and a simulation with it
#
# The joint (element, inertias, identified friction) goes to a TOML file that every
# `--joint` of the CLI accepts; as the controller's model it also provides the torque
# estimate from the deflection that replaces a torque sensor.

# %%
path = Path(tempfile.mkdtemp()) / "identified.toml"
joint.save(path)
ident = vs.Joint.from_file(path)
step = vs.Step(0.0, 0.3, 0.2, 0.3)
run = vs.simulate(truth, reference=step, duration=1.5, sigma=s, controller_joint=ident,
                  dissipation=vs.Dissipation(tau_f_phi=tau_f, v_s=v_s))
print(f"true plant, identified controller model: final q = {run.q[-1]:.5f} rad (q_d = 0.3)")
assert run.completed and abs(run.q[-1] - 0.3) < 5e-3

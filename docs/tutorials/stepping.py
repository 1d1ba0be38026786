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
# # Stepping a joint from Python, and a hand-written policy
#
# `vs.simulate` runs a whole experiment in the core. Reinforcement learning, MPC or a
# hardware-in-the-loop prototype need the other way round: a plant that you advance one
# control period at a time while Python decides each next command. `vs.Plant` is that
# plant (the simulator's own, with its integrator, clock and sensors), `vs.Controller`
# the simulator's controllers, and `varistiff.gym` wraps both as Gymnasium environments.
# No learning library is needed here: the policy below is six lines of PD.

# %%
import gymnasium as gym
import matplotlib.pyplot as plt
import numpy as np
import varistiff as vs
import varistiff.gym  # noqa: F401 (registers varistiff/Joint-v0, varistiff/Arm-v0)

# %% [markdown]
# ## Plant and controller, period by period
#
# Both take `vs.simulate`'s keywords. Stepped for 3 s, they give the simulation itself
# (the tests hold them to 1e-12 rad, for a joint and for the 7-joint arm).

# %%
kw = dict(preset=0.5, reference=vs.Step(q1=0.4, t0=0.2, duration=0.5))
plant = vs.Plant("vs_joint", **kw)
ctrl = vs.Controller("vs_joint", "state-feedback", **kw)
q = []
for _k in range(3000):
    q.append(plant.state.q)
    plant.step(ctrl.step(plant.measure()))  # one control period, 1 ms
ref = vs.simulate("vs_joint", "state-feedback", duration=3.0, **kw)
print("largest difference to vs.simulate:", np.max(np.abs(np.array(q) - ref["q"][:3000])), "rad")

# %% [markdown]
# ## The Gymnasium environment
#
# `varistiff/Joint-v0` observes `[q, theta, dq, dtheta, phi, sigma (normalised), target]`
# and takes two actions in [-1, 1]: the motor torque (times the joint's torque limit) and
# the stiffness command (across the adjuster's range). The reward is minus the squared
# link error, with small penalties on speed and torque (`varistiff.gym.task`).
#
# A hand-written policy: a PD law on the link error through the torque action, and the
# stiffest preset.

# %%
env = gym.make("varistiff/Joint-v0")


def policy(obs, kp=0.5, kd=0.05):
    """Actions for one observation (7,) or a batch (N, 7)."""
    q, theta, dq, dtheta, phi, sigma, target = np.moveaxis(obs, -1, 0)
    torque = np.clip(kp * (target - q) - kd * dq - 0.05 * dtheta, -1.0, 1.0)
    return np.stack([torque, np.ones_like(torque)], axis=-1)


obs, info = env.reset(seed=3)
trace, total = [obs], 0.0
for _ in range(1000):
    obs, reward, terminated, truncated, info = env.step(policy(obs))
    trace.append(obs)
    total += reward
    if terminated or truncated:
        break
trace = np.array(trace)
print(f"return {total:.2f}; target {obs[-1]:.3f} rad, final link angle {obs[0]:.3f} rad")

# %%
t = np.arange(len(trace)) / 500.0  # the environment's default control rate, 500 Hz
fig, ax = plt.subplots(figsize=(6, 3))
ax.plot(t, trace[:, 0], label="link q")
ax.plot(t, trace[:, 1], label="motor theta", lw=0.8)
ax.axhline(trace[0, -1], color="k", ls="--", label="target")
ax.set_xlabel("t (s)")
ax.set_ylabel("rad")
ax.legend()
plt.show()

# %% [markdown]
# ## Many joints at once
#
# `gymnasium.make_vec(..., vectorization_mode="vector_entry_point")` steps all copies in
# one core call on all cores (`vs.VectorPlant` underneath); copy i is the single
# environment seeded with `seed + i`.

# %%
venv = gym.make_vec("varistiff/Joint-v0", num_envs=256, vectorization_mode="vector_entry_point")
obs, info = venv.reset(seed=0)
for _ in range(1000):
    obs, reward, terminated, truncated, info = venv.step(policy(obs))
print("median final link error:", float(np.median(np.abs(obs[:, 0] - obs[:, -1]))), "rad")

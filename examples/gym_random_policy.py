"""A random policy on the varistiff Gymnasium environments (pip install varistiff[gym]):
one episode of ``varistiff/Joint-v0``, then 64 copies of ``varistiff/Arm-v0`` stepped in
one core call through the vector entry point."""

import gymnasium as gym
import numpy as np
import varistiff.gym  # noqa: F401 (registers varistiff/Joint-v0 and varistiff/Arm-v0)

env = gym.make("varistiff/Joint-v0", episode_length=500)
obs, info = env.reset(seed=0)
env.action_space.seed(0)
total, steps = 0.0, 0
while True:
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    total += reward
    steps += 1
    if terminated or truncated:
        break
print(f"Joint-v0: {steps} steps, return {total:.3f}, target {obs[-1]:.3f} rad, "
      f"final link angle {obs[0]:.3f} rad")

venv = gym.make_vec("varistiff/Arm-v0", num_envs=64, vectorization_mode="vector_entry_point")
obs, info = venv.reset(seed=0)
rng = np.random.default_rng(0)
returns = np.zeros(64)
for _ in range(200):
    actions = rng.uniform(-1, 1, venv.action_space.shape)
    obs, reward, terminated, truncated, info = venv.step(actions)
    returns += reward
print(f"Arm-v0 x 64: mean return over 200 steps {returns.mean():.3f}, "
      f"all finite: {bool(np.all(np.isfinite(obs)))}")

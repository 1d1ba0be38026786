"""The Gymnasium environments (varistiff.gym): Gymnasium's own checker, reproducible
seeded resets, the vector environment equal to N single ones, typed errors for bad
actions and a diverging episode ending ``terminated``."""

from __future__ import annotations

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import varistiff.gym  # noqa: E402,F401 (registers the environments)
from varistiff.errors import ParameterError  # noqa: E402

IDS = ["varistiff/Joint-v0", "varistiff/Arm-v0"]


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_env_checker_passes(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id, episode_length=50)
    check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", IDS)
def test_seeded_resets_are_reproducible(env_id):
    def rollout(seed):
        env = gym.make(env_id, testbed=True) if env_id.endswith("Joint-v0") else gym.make(
            env_id)
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs]
        for _ in range(20):
            out.append(env.step(env.action_space.sample())[0])
        return np.array(out)

    a, b, c = rollout(5), rollout(5), rollout(6)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert np.ptp(a[:, 0]) > 0  # the link moves


@pytest.mark.parametrize("env_id", IDS)
def test_vector_env_equals_n_single_envs(env_id):
    n = 4
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point",
                        episode_length=15)
    singles = [gym.make(env_id, episode_length=15) for _ in range(n)]
    obs, _ = venv.reset(seed=11)
    for i, e in enumerate(singles):
        np.testing.assert_array_equal(e.reset(seed=11 + i)[0], obs[i])
    rng = np.random.default_rng(0)
    for _ in range(15):
        acts = rng.uniform(-1, 1, (n, *venv.single_action_space.shape))
        obs, rew, term, trunc, _ = venv.step(acts)
        for i, e in enumerate(singles):
            o, r, te, tr, _ = e.step(acts[i])
            np.testing.assert_array_equal(o, obs[i])
            assert r == rew[i] and te == term[i] and tr == trunc[i]
    assert trunc.all()  # the episode length; the next step resets them (autoreset)
    obs, rew, *_ = venv.step(np.zeros((n, *venv.single_action_space.shape)))
    assert np.all(rew == 0.0) and np.all(obs[:, 0] == 0.0)


@pytest.mark.parametrize("bad", [[np.nan, 0.0], [1.5, 0.0], [0.0, 0.0, 0.0]])
def test_bad_actions_are_typed_errors_and_the_state_stays_finite(bad):
    env = gym.make("varistiff/Joint-v0")
    env.reset(seed=0)
    with pytest.raises(ParameterError):
        env.step(np.array(bad))
    obs, *_ = env.step(np.zeros(2))
    assert np.all(np.isfinite(obs))
    venv = gym.make_vec("varistiff/Joint-v0", num_envs=2,
                        vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    with pytest.raises(ParameterError):
        venv.step(np.array([bad, bad]) if len(bad) == 2 else np.zeros((3, 2)))


def test_a_diverging_episode_ends_terminated():
    env = gym.make("varistiff/Joint-v0", max_speed=5.0, target_range=0.1)
    env.reset(seed=1)
    steps = 0
    while steps < 2000:  # full torque on the free link: it runs away
        obs, reward, terminated, truncated, info = env.step(np.array([1.0, 1.0]))
        steps += 1
        if terminated or truncated:
            break
    assert terminated and not truncated and steps < 2000
    assert reward < -50 and np.all(np.isfinite(obs))
    venv = gym.make_vec("varistiff/Joint-v0", num_envs=2,
                        vectorization_mode="vector_entry_point", max_speed=5.0)
    venv.reset(seed=1)
    for _ in range(2000):
        _, _, term, _, _ = venv.step(np.array([[1.0, 1.0], [0.0, 0.0]]))
        if term[0]:
            break
    assert term[0] and not term[1]


def test_render_gives_an_rgb_frame():
    env = gym.make("varistiff/Arm-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    assert frame.std() > 0


@pytest.mark.parametrize("joint", ["vs_joint", "qa_joint"])
def test_the_position_action_servos_the_motor_and_leaves_the_link_mode_to_the_policy(joint):
    # action 0 = the target as a motor position reference, the stiffest preset: the motor
    # PD (the core's pd gains) holds theta at theta_d, and the link swings about it on the
    # spring, lightly damped (the paper's Fig. 14: motor PD does not damp the link)
    env = gym.make("varistiff/Joint-v0", action="position", joint=joint,
                   preset_range=(1.0, 1.0))
    check = env.unwrapped
    obs, info = env.reset(seed=3)
    target = float(info["target"][0])
    a = np.array([target / check.task.position_range, 1.0])
    rows = np.array([env.step(a)[0] for _ in range(1000)])  # 2 s at 500 Hz
    q, theta = rows[-500:, 0], rows[-500:, 1]
    assert abs(theta.mean() - target) < 2e-3  # the servo
    assert abs(q.mean() - target) < 0.05  # the link swings about the motor...
    assert np.ptp(q) > 0.05  # ...undamped by the motor PD


def test_the_position_action_vector_env_equals_single_envs_and_passes_the_checker():
    from gymnasium.utils.env_checker import check_env

    check_env(gym.make("varistiff/Joint-v0", action="position", episode_length=50).unwrapped,
              skip_render_check=True)
    n = 3
    venv = gym.make_vec("varistiff/Arm-v0", num_envs=n, vectorization_mode="vector_entry_point",
                        action="position")
    singles = [gym.make("varistiff/Arm-v0", action="position") for _ in range(n)]
    venv.reset(seed=2)
    for i, e in enumerate(singles):
        e.reset(seed=2 + i)
    rng = np.random.default_rng(1)
    for _ in range(10):
        acts = rng.uniform(-1, 1, (n, *venv.single_action_space.shape))
        obs, rew, *_ = venv.step(acts)
        for i, e in enumerate(singles):
            o, r, *_ = e.step(acts[i])
            np.testing.assert_array_equal(o, obs[i])
            assert r == rew[i]


def test_an_unknown_action_kind_is_a_typed_error():
    with pytest.raises(ParameterError, match="action = 'velocity'"):
        gym.make("varistiff/Joint-v0", action="velocity")

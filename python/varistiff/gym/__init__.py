"""Gymnasium environments (``pip install varistiff[gym]``), registered on import:

- ``varistiff/Joint-v0``: one VSA joint reaching for a target angle;
- ``varistiff/Arm-v0``: a built-in robot (``robot=``, default ``planar_2r``) reaching for
  target joint angles.

Both have a vector entry point: ``gymnasium.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point")`` steps all N copies in one core call. The task,
observation, action and reward: :mod:`varistiff.gym.task`; the options:
:mod:`varistiff.gym.envs`; docs/stepping.md.
"""

from __future__ import annotations

try:
    import gymnasium
except ImportError as e:  # pragma: no cover - the optional extra is missing
    from varistiff.errors import MissingDependencyError

    raise MissingDependencyError(
        "varistiff.gym needs gymnasium: pip install 'varistiff[gym]'"
    ) from e

from varistiff.gym.envs import VsaEnv, VsaVectorEnv

IDS = ("varistiff/Joint-v0", "varistiff/Arm-v0")

for _id, _single, _vector in zip(
    IDS,
    ("varistiff.gym.envs:joint_env", "varistiff.gym.envs:arm_env"),
    ("varistiff.gym.envs:joint_vector_env", "varistiff.gym.envs:arm_vector_env"),
    strict=True,
):
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point=_single, vector_entry_point=_vector)

__all__ = ["IDS", "VsaEnv", "VsaVectorEnv"]

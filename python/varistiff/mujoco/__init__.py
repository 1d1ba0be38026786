"""varistiff in MuJoCo: the actuator plugin ``varistiff.vsa`` (a shared library shipped
in this package, built from crates/varistiff-mujoco) and the MJCF export of our robots.

``load()`` registers the plugin with the ``mujoco`` package (``pip install
varistiff[mujoco]``); afterwards ``mujoco.MjModel.from_xml_path`` reads any MJCF that
uses it. :func:`export_mjcf` writes such an MJCF from a varistiff robot. Attributes,
integration caveat and timesteps: docs/mujoco.md.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

import numpy as np

from varistiff.errors import MissingDependencyError, ParameterError, ResourceError
from varistiff.model.presets import deflection_for_torque

from .export import ROBOT_CONTROLLERS, Obstacle, export_mjcf, joint_config, parse_obstacle

__all__ = [
    "spring_potential",
    "PLUGIN_NAME",
    "ROBOT_CONTROLLERS",
    "Obstacle",
    "export_mjcf",
    "joint_config",
    "load",
    "observer_state",
    "parse_obstacle",
    "plugin_path",
    "start_at",
]

PLUGIN_NAME = "varistiff.vsa"
_LIBRARY = "libvaristiff_mujoco.so"
_loaded: set[str] = set()


def plugin_path() -> Path:
    """The plugin's shared library (``libvaristiff_mujoco.so`` beside this module). A
    :class:`ResourceError` when it is missing (a source checkout builds it with
    ``scripts/build_mujoco_plugin.sh``)."""
    path = Path(__file__).resolve().parent / _LIBRARY
    if not path.is_file():
        raise ResourceError(
            f"the MuJoCo plugin {path} is missing: in a source checkout build it with "
            "scripts/build_mujoco_plugin.sh before maturin build (a wheel built so ships "
            "it; one built from the sdist does not)",
            "plugin_path",
        )
    return path


def _mujoco():
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise MissingDependencyError(
            "the MuJoCo plugin needs the mujoco package: pip install 'varistiff[mujoco]'",
            "mujoco",
        ) from exc
    return mujoco


def _share_libmujoco(mujoco) -> None:
    """Makes the loaded libmujoco's symbols global: the Python bindings load it privately
    (RTLD_LOCAL), and the plugin resolves mj_*, mju_* and mjp_* against it at load."""
    folder = Path(mujoco.__file__).parent
    libs = sorted(folder.glob("libmujoco.so*"))
    if not libs:
        raise ResourceError(f"no libmujoco.so* beside {mujoco.__file__}", "mujoco")
    flags = os.RTLD_GLOBAL | getattr(os, "RTLD_NOLOAD", 0)
    try:
        ctypes.CDLL(str(libs[0]), mode=flags)
    except OSError:  # not loaded under that name yet: load it (the same file) globally
        ctypes.CDLL(str(libs[0]), mode=os.RTLD_GLOBAL)


def spring_potential(model, data, instance: int = 0):
    """The springs' potential energies V(phi, sigma) (end stops included, J), one per
    actuator of plugin ``instance``, at the plugin's last evaluation (call
    ``mujoco.mj_forward`` first for the current state). From ``data.plugin_state``, whose
    layout is [k, sub-step, pending, tau_theta[n], sigma[n], V[n], the observer's block
    (:func:`observer_state`)]."""
    adr = int(model.plugin_stateadr[instance])
    n = len(_actuators(model, instance))
    return data.plugin_state[adr + 3 + 2 * n : adr + 3 + 3 * n].copy()


def observer_state(model, data, instance: int = 0) -> dict:
    """The plugin's collision observer (attribute ``observer_gain``; docs/safety.md) at
    its last control instant, from ``data.plugin_state``: ``r`` and ``r_filtered`` (the
    residual and the band-passed residual, N m, one per actuator), ``threshold_auto``
    (the core's automatic threshold of the residual so far, N m: read it at the end of a
    collision-free calibration run), and the first detection ``detected`` (bool),
    ``t_detect`` (s), ``joint`` (0-based), ``sign`` and ``r_detect`` (N m), and
    ``q_retract`` (rad, the retract reaction's held reference, set at the detection);
    zeros without an observer."""
    adr = int(model.plugin_stateadr[instance])
    n = len(_actuators(model, instance))
    st = data.plugin_state[adr : adr + int(model.plugin_statenum[instance])]
    head = 3 + 3 * n
    det = st[head + 3 * n : head + 3 * n + 5]
    return {
        "r": st[head : head + n].copy(),
        "r_filtered": st[head + n : head + 2 * n].copy(),
        "threshold_auto": st[head + 2 * n : head + 3 * n].copy(),
        "detected": bool(det[0] != 0.0),
        "t_detect": float(det[1]) if det[0] else None,
        "joint": int(det[2]) if det[0] else None,
        "sign": float(det[3]) if det[0] else None,
        "r_detect": float(det[4]) if det[0] else None,
        "q_retract": st[head + 3 * n + 5 : head + 4 * n + 5].copy(),
    }


def _actuators(model, instance: int) -> list[int]:
    return [i for i in range(model.nu) if int(model.actuator_plugin[i]) == instance]


def start_at(model, data, q0, joints, instance: int = 0) -> None:
    """Puts the joints driven by plugin ``instance`` at rest at ``q0`` (rad, one per
    actuator in actuator order), each spring deflected to hold gravity there (MuJoCo's
    bias force at rest, ``mj_rne``, inverted at the adjuster's preset held in
    ``data.plugin_state``): a start at equilibrium instead of relaxed springs that let
    the arm sag. ``joints``: the :class:`varistiff.Joint` of each actuator (or a
    :class:`varistiff.Robot`). Call
    at time 0, after ``mujoco.MjData`` or ``mj_resetData``: it ends with ``mj_forward``,
    whose evaluation runs the controller's first step on this state. The rest of ``data``
    is left as it is."""
    import mujoco

    joints = list(getattr(joints, "joints", joints))
    acts = _actuators(model, instance)
    q0 = [float(v) for v in (q0 if hasattr(q0, "__len__") else [q0] * len(acts))]
    if len(q0) != len(acts) or len(joints) != len(acts):
        raise ParameterError(
            f"start_at: instance {instance} drives {len(acts)} actuators, given "
            f"{len(q0)} angles and {len(joints)} joints",
            "q0",
        )
    for a, q in zip(acts, q0, strict=True):
        j = int(model.actuator_trnid[a, 0])
        data.qpos[model.jnt_qposadr[j]] = q
        data.qvel[model.jnt_dofadr[j]] = 0.0
    # gravity at rest without mj_forward (which would run the plugin's controller on the
    # springs before their preload)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    mujoco.mj_comVel(model, data)
    gravity = np.zeros(model.nv)
    mujoco.mj_rne(model, data, 0, gravity)
    adr = int(model.plugin_stateadr[instance])
    n = len(acts)
    sigma = data.plugin_state[adr + 3 + n : adr + 3 + 2 * n]
    for i, (a, joint) in enumerate(zip(acts, joints, strict=True)):
        j = int(model.actuator_trnid[a, 0])
        g = float(gravity[model.jnt_dofadr[j]])
        act = int(model.actuator_actadr[a])
        data.act[act] = deflection_for_torque(joint, g, float(sigma[i]))
        data.act[act + 1] = 0.0
    data.plugin_state[adr + 2] = 1  # the controller's next evaluation: on this state
    mujoco.mj_forward(model, data)


def load() -> Path:
    """Registers the plugin ``varistiff.vsa`` with MuJoCo (once per process;
    ``mujoco.mj_loadPluginLibrary``) and returns its path."""
    mujoco = _mujoco()
    path = plugin_path()
    if str(path) not in _loaded:
        _share_libmujoco(mujoco)
        mujoco.mj_loadPluginLibrary(str(path))
        _loaded.add(str(path))
    return path

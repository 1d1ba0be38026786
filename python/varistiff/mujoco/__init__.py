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

from varistiff.errors import MissingDependencyError, ResourceError

from .export import ROBOT_CONTROLLERS, Obstacle, export_mjcf, parse_obstacle

__all__ = [
    "spring_potential",
    "PLUGIN_NAME",
    "ROBOT_CONTROLLERS",
    "Obstacle",
    "export_mjcf",
    "load",
    "parse_obstacle",
    "plugin_path",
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
    layout is [k, sub-step, pending, tau_theta[n], sigma[n], V[n]]."""
    adr = int(model.plugin_stateadr[instance])
    num = int(model.plugin_statenum[instance])
    n = (num - 3) // 3
    return data.plugin_state[adr + 3 + 2 * n : adr + num].copy()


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

"""From our robots to MJCF: the robot's URDF read by MuJoCo, a varistiff actuator
(``varistiff.vsa``, one shared plugin instance) on every joint, capsule links that can
touch things, optional boxes to hit and a floor. ``varistiff mujoco export`` writes it.

MuJoCo's XML writer prints six significant digits; the inertias, frames and axes are
written back at full precision, so the MuJoCo links are the URDF's (the agreement with
``varistiff simulate`` is tested to 1e-9 rad, tests/test_mujoco_plugin.py).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tomli_w

from varistiff.errors import ParameterError
from varistiff.files import joint_toml
from varistiff.model.config import defaults
from varistiff.model.joints import builtin_joints, joint
from varistiff.model.observer import Observer, require_deflection
from varistiff.sim.robot import Robot, robot

#: The core's defaults (the robots' design, the control rate and physics step), read once.
_ROBOT, _CONFIG = defaults("robot"), defaults("config")
ROBOT_CONTROLLERS = ("none", "pd", "state-feedback", "modal")
DESIGNS = ("paper", "robust")
REFERENCES = ("ctrl", "step", "hold")
DYNAMICS = ("robot", "mujoco")
MODELS = ("reduced", "full")


@dataclass(frozen=True)
class Obstacle:
    """A fixed box: centre ``pos`` (m, world frame) and edge lengths ``size`` (m, > 0)."""

    pos: tuple[float, float, float]
    size: tuple[float, float, float]


def parse_obstacle(text: str) -> Obstacle:
    """``box:x,y,z:sx,sy,sz`` (centre and edge lengths, m) as an :class:`Obstacle`."""
    parts = text.split(":")
    try:
        if len(parts) != 3 or parts[0] != "box":
            raise ValueError
        pos = tuple(float(v) for v in parts[1].split(","))
        size = tuple(float(v) for v in parts[2].split(","))
        if len(pos) != 3 or len(size) != 3:
            raise ValueError
    except ValueError:
        raise ParameterError(
            f"--obstacle = {text!r} is not box:x,y,z:sx,sy,sz (centre and edge lengths, m)",
            "--obstacle",
        ) from None
    if not all(math.isfinite(v) for v in pos + size) or min(size) <= 0.0:
        raise ParameterError(
            f"--obstacle = {text!r}: the centre must be finite and the edges > 0",
            "--obstacle",
        )
    return Obstacle(pos, size)  # type: ignore[arg-type]


def _numbers(values: Any) -> str:
    return " ".join(repr(float(v)) for v in values)


def _per_joint(name: str, value: float | Sequence[float] | None, n: int) -> str | None:
    if value is None:
        return None
    values = [float(value)] * n if isinstance(value, (int, float)) else [float(v) for v in value]
    if len(values) not in (1, n):
        raise ParameterError(f"{name} needs 1 or {n} values, got {len(values)}", name)
    return _numbers(values)


_INERTIAS = ("J_theta", "J_q", "J_c", "J_r", "J_sigma", "gear_ratio")


def _tables(j: Any) -> dict[str, Any]:
    """A joint's element and inertia tables of its joint file (no name, no dissipation)."""
    data = joint_toml.to_dict(j)
    return {"element": data["element"], "inertias": data["inertias"]}


def _is_builtin(j: Any) -> bool:
    """Whether ``j`` is a built-in joint unchanged (its name and every parameter)."""
    name = getattr(j, "name", None)
    return name in builtin_joints() and _tables(j) == _tables(joint(name))


def _joint_spec(j: Any, where: str) -> tuple[str, list[float], float]:
    """(element spec as the TOML of its joint file's [element] table, inertias (6),
    tau_theta_max) of ``j``: any element kind of the core (the C ABI's
    ``vst_joint_create_from_spec``)."""
    diss = getattr(j, "dissipation", None)
    losses = {} if diss is None else diss.to_dict()
    losses.pop("v_s", None)  # the Coulomb smoothing velocity, no loss itself
    if any(float(v) != 0.0 for v in losses.values()):
        raise ParameterError(
            f"{where}: the MuJoCo plugin models no losses (the joint's [dissipation] table)",
            "joints",
        )
    tables = _tables(j)
    inertias = tables["inertias"]
    return (
        tomli_w.dumps(tables["element"]),
        [float(inertias[k]) for k in _INERTIAS],
        float(inertias["tau_theta_max"]),
    )


def joint_config(joints: Sequence[Any]) -> dict[str, str]:
    """The plugin's joint attributes for ``joints`` (one :class:`varistiff.Joint` per
    actuator, e.g. ``robot.joints``; or built-in names and joint-file paths): ``joint``
    (built-in names) when every joint is an unchanged built-in, else ``element_spec`` (each
    joint's [element] table as TOML, separated by ';'), ``inertias`` and ``tau_theta_max``
    for all: a joint file resolved into its numbers, the plugin reads no files. Joints the
    plugin cannot model are a :class:`ParameterError`: losses ([dissipation])."""
    js = [joint(j) if isinstance(j, str) else j for j in joints]
    if not js:
        raise ParameterError("joint_config needs at least one joint", "joints")
    if all(_is_builtin(j) for j in js):
        names = [j.name for j in js]
        return {"joint": " ".join(names) if len(set(names)) > 1 else names[0]}
    rows = [
        _joint_spec(j, f"joint {i + 1} ({getattr(j, 'name', '?')})") for i, j in enumerate(js)
    ]
    return {
        "element_spec": ";".join(r[0] for r in rows),
        "inertias": " ".join(_numbers(r[1]) for r in rows),
        "tau_theta_max": " ".join(repr(r[2]) for r in rows),
    }


def _full_precision(spec: Any, root: ET.Element) -> None:
    """Writes the spec's bodies, inertials and joints back at full precision."""
    bodies = {b.name: b for b in spec.bodies if b.name}
    joints = {j.name: j for j in spec.joints if j.name}
    for el in root.iter("body"):
        b = bodies.get(el.get("name", ""))
        if b is None:
            continue
        for attr, value in (("pos", b.pos), ("quat", b.quat)):
            if el.get(attr) is not None:
                el.set(attr, _numbers(value))
        inertial = el.find("inertial")
        if inertial is not None:
            # the writer's eigen-decomposition (diaginertia, quat) at 6 digits, replaced
            # by the URDF's full inertia tensor in the inertial frame
            full = [float(v) for v in b.fullinertia]
            inertial.set("pos", _numbers(b.ipos))
            inertial.set("mass", repr(float(b.mass)))
            if all(math.isfinite(v) for v in full):
                for attr in ("quat", "diaginertia"):
                    inertial.attrib.pop(attr, None)
                inertial.set("fullinertia", _numbers(full))
    for el in root.iter("joint"):
        j = joints.get(el.get("name", ""))
        if j is not None:
            for attr, value in (("pos", j.pos), ("axis", j.axis)):
                if el.get(attr) is not None:
                    el.set(attr, _numbers(value))


def _deflection_armatures(root: ET.Element, arm: Robot, preset: Any) -> None:
    """The full model's armature a = J_phi J_theta / (J_theta + J_phi) of each driven joint
    at rest (phi = 0, the preset's sigma), as the joint's MJCF ``armature``: MuJoCo adds it
    to the link, the plugin applies the rest of a(phi) explicitly."""
    sigma = arm.sigma_from_fraction(preset)
    by_name = {el.get("name"): el for el in root.iter("joint")}
    for name, j, s in zip(arm.joint_names, arm.joints, sigma, strict=True):
        by_name[name].set("armature", repr(float(j._core.deflection_armature(0.0, float(s)))))


def _capsules(root: ET.Element, radius: float) -> None:
    """A capsule per moving body from its origin to each child's origin (the last link:
    to twice its centre of mass), so that the links can touch things. Mass 0: the links'
    inertia stays the URDF's."""
    for el in root.iter("body"):
        ends = []
        for child in el.findall("body"):
            ends.append([float(v) for v in child.get("pos", "0 0 0").split()])
        if not ends:
            frames = [f for f in el.findall("frame") if f.get("pos")]
            if frames:
                ends.append([float(v) for v in frames[0].get("pos", "").split()])
            else:
                inertial = el.find("inertial")
                if inertial is not None and inertial.get("pos"):
                    ends.append([2.0 * float(v) for v in inertial.get("pos", "").split()])
        for end in ends:
            if math.hypot(*end) < 1e-9:
                continue
            ET.SubElement(
                el,
                "geom",
                {
                    "type": "capsule",
                    "fromto": "0 0 0 " + _numbers(end),
                    "size": repr(radius),
                    "mass": "0",
                    "rgba": "0.3 0.5 0.8 1",
                },
            )


def _add_geoms(world: ET.Element, obstacles: Sequence[Obstacle], floor: bool) -> None:
    """The fixed obstacle boxes and the floor plane of :func:`export_mjcf`'s world."""
    for k, ob in enumerate(obstacles):
        ET.SubElement(
            world,
            "geom",
            {
                "name": f"obstacle{k}",
                "type": "box",
                "pos": _numbers(ob.pos),
                "size": _numbers(s / 2.0 for s in ob.size),
                "rgba": "0.8 0.3 0.3 1",
            },
        )
    if floor:
        ET.SubElement(
            world,
            "geom",
            {"name": "floor", "type": "plane", "pos": "0 0 -2", "size": "3 3 0.1"},
        )


def _geoms_can_touch(m: Any) -> bool:
    """Whether any two geoms of the compiled model ``m`` can ever make a contact: an explicit
    ``<pair>``, or two geoms on different (welded) bodies whose contype and conaffinity
    match and that MuJoCo's parent filter does not exclude (a body and its parent, neither
    the world). Their distance is not looked at: "can touch" in some pose."""
    import mujoco

    if m.npair:
        return True
    parent_filter = not m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_FILTERPARENT
    weld = m.body_weldid
    for g1 in range(m.ngeom):
        for g2 in range(g1 + 1, m.ngeom):
            t1, a1 = m.geom_contype[g1], m.geom_conaffinity[g1]
            t2, a2 = m.geom_contype[g2], m.geom_conaffinity[g2]
            if not (t1 & a2 or t2 & a1):
                continue
            w1, w2 = weld[m.geom_bodyid[g1]], weld[m.geom_bodyid[g2]]
            if w1 == w2:
                continue
            p1, p2 = weld[m.body_parentid[w1]], weld[m.body_parentid[w2]]
            if parent_filter and w1 and w2 and (w1 == p2 or w2 == p1):
                continue
            return True
    return False


def unused_stages(xml: str) -> dict[str, str]:
    """The MuJoCo flags (``<option><flag>`` attributes, "disable") of the stages the model
    of ``xml`` (links and geoms, no plugin) cannot use, so that disabling them changes
    none of its physics; none unless no two geoms can touch (:func:`_geoms_can_touch`),
    then ``contact``; with no tendon or flex also ``constraint`` when nothing else makes a
    constraint (no equality, joint limit or friction loss) and ``spring`` and ``damper``
    (which together skip all of ``mj_passive``) when no joint has stiffness or damping and
    there is no gravity compensation or fluid; none when ``xml`` does not compile on its
    own (e.g. mesh files found only beside the URDF). docs/mujoco.md, "What the export
    disables"."""
    import mujoco

    try:
        m = mujoco.MjModel.from_xml_string(xml)
    except ValueError:  # e.g. meshes the text alone does not locate: disable nothing
        return {}
    if _geoms_can_touch(m):
        return {}
    flags = {"contact": "disable"}
    if m.ntendon or m.nflex:
        return flags
    if not (m.neq or m.jnt_limited.any() or m.dof_frictionloss.any()):
        flags["constraint"] = "disable"
    if not (
        m.jnt_stiffness.any()
        or m.dof_damping.any()
        or m.body_gravcomp.any()
        or m.opt.density
        or m.opt.viscosity
    ):
        flags["spring"] = flags["damper"] = "disable"
    return flags


def _add_plugin(root: ET.Element, joint_names: Sequence[str], config: dict[str, Any]) -> None:
    """The varistiff plugin instance (its ``config``, None values left out) as the model's
    second element, and one plugin actuator per joint (``actdim`` 2: theta and sigma)."""
    ext = ET.Element("extension")
    plugin = ET.SubElement(ext, "plugin", {"plugin": "varistiff.vsa"})
    instance = ET.SubElement(plugin, "instance", {"name": "vsa"})
    for key, value in config.items():
        if value is not None:
            ET.SubElement(instance, "config", {"key": key, "value": value})
    root.insert(1, ext)
    actuator = ET.SubElement(root, "actuator")
    for name in joint_names:
        ET.SubElement(
            actuator,
            "plugin",
            {
                "name": f"vsa_{name}",
                "joint": name,
                "plugin": "varistiff.vsa",
                "instance": "vsa",
                "actdim": "2",
            },
        )


#: The reactions the plugin applies (the core's; retract at the core's default distance
#: unless the MJCF's ``retract_distance`` says otherwise).
PLUGIN_REACTIONS = ("none", "stiffness", "float", "retract")


def _observer_config(observer: Any, reaction: str, n: int) -> dict[str, str | None]:
    """The plugin's observer attributes (observer_gain, observer_threshold,
    observer_band, reaction) of a :class:`varistiff.Observer`, None for none."""
    if reaction not in PLUGIN_REACTIONS:
        raise ParameterError(
            f"reaction = {reaction!r} is not one the MuJoCo plugin applies: valid are "
            + ", ".join(PLUGIN_REACTIONS),
            "reaction",
        )
    if observer is None:
        if reaction != "none":
            raise ParameterError(f"reaction = {reaction!r} needs an observer", "reaction")
        return {}
    if not isinstance(observer, Observer):
        raise ParameterError(
            f"observer = {observer!r} must be a varistiff.Observer or None", "observer"
        )
    require_deflection(observer, "the MuJoCo plugin")
    threshold = observer.core_threshold(n)
    if threshold is None:
        raise ParameterError(
            "observer threshold = 'auto' needs a calibration run (varistiff.mujoco.contact "
            "performs one): give the thresholds in N m",
            "observer.threshold",
        )
    band = observer.band
    return {
        "observer_gain": repr(float(observer.gain)),
        "observer_threshold": _per_joint("observer_threshold", threshold, n),
        "observer_band": None if band is None else _numbers(band),
        "reaction": reaction,
    }


def export_mjcf(
    robot_name_or_path: str | Path | Robot,
    joints: Any = None,
    controller: str = "none",
    *,
    preset: float | Sequence[float] = 1.0,
    design: str = _ROBOT["design"],
    control_rate: float = 1.0 / _CONFIG["control_dt"],
    timestep: float = _CONFIG["physics_dt"],
    reference: str = "ctrl",
    q0: float | Sequence[float] | None = None,
    q1: float | Sequence[float] | None = None,
    t0: float = _ROBOT["t0"],
    move_duration: float = _ROBOT["move_duration"],
    sampling_aware: bool = _ROBOT["sampling_aware"],
    dynamics: str = "robot",
    model: str = "reduced",
    observer: Any = None,
    reaction: str = "none",
    obstacles: Sequence[Obstacle] = (),
    floor: bool = False,
    link_radius: float = 0.03,
    gravity: bool = True,
    prune: bool = True,
    path: str | Path | None = None,
) -> str:
    """The MJCF text of a robot (built-in name, URDF or robot file, as
    :func:`varistiff.sim.robot`; or a :class:`Robot`) with a varistiff actuator on every joint.

    controller: ``none``, ``pd``, ``state-feedback`` or ``modal`` (the plugin runs it at
    ``control_rate`` Hz, its command held); design ``paper``/``robust``; sampling_aware:
    the scheduled gains designed for the loop sampled at ``control_rate`` (default the
    core's robot default, on, as :func:`varistiff.simulate_robot`'s: the same default on
    both sides runs the same loop; False: the paper's continuous design); preset: one
    fraction for all joints or one per joint (1 = stiffest). reference: ``ctrl`` (q_d from
    ``data.ctrl``, derivatives 0), ``step`` (C4 smooth step from ``q0`` (default 0) to
    ``q1`` from ``t0`` lasting ``move_duration``, the CLI's) or ``hold`` (at ``q0``). The
    reference's ``q0`` is not the model's start: set ``data.qpos`` (and ``data.act``)
    for that, e.g. with :func:`varistiff.mujoco.start_at`. timestep (s): MuJoCo's RK4 step,
    an integer fraction of the control period (the spring is explicit in MuJoCo:
    docs/mujoco.md gives the timestep per joint). dynamics: where the controllers take
    M(q), gravity and the reference's rigid-body torque from, ``robot`` (the robot's URDF
    model) or ``mujoco`` (MuJoCo's ``mj_fullM`` and ``mj_rne`` on the model itself).
    model: the transmission's model, ``reduced`` ((6)-(7)) or ``full`` ((4): the motor's
    momentum as actuator state, and each joint's ``armature`` set to the deflection
    armature J_phi J_theta / (J_theta + J_phi) at rest; docs/mujoco.md).
    observer: a :class:`varistiff.Observer` (gain K_O, numeric thresholds, band) run by
    the plugin at the control rate, or None (docs/safety.md, "In MuJoCo"); ``"auto"``
    thresholds need a calibration run, which :mod:`varistiff.mujoco.contact` performs.
    reaction (with an observer): ``none``, ``stiffness`` (the softest presets),
    ``float`` (motor torque g(q) only) or ``retract`` (every link reference held 0.1 rad
    times r / max abs(r) past the q at detection; a controller other than ``none``), from
    the control step after a detection.
    obstacles: fixed boxes; floor: a plane at z = -2 m. prune: disable the MuJoCo stages
    the model cannot use, which changes none of its physics (:func:`unused_stages`:
    contacts when no two geoms can touch, e.g. planar_2r without obstacle or floor; the
    constraint solver when nothing else constrains; the passive forces when there are
    none); False when geoms, limits or damping are to be added to the MJCF afterwards.
    Writes the file when ``path`` is given.
    """
    import mujoco

    for name, value, valid in (
        ("controller", controller, ROBOT_CONTROLLERS),
        ("design", design, DESIGNS),
        ("reference", reference, REFERENCES),
        ("dynamics", dynamics, DYNAMICS),
        ("model", model, MODELS),
    ):
        if value not in valid:
            raise ParameterError(f"{name} = {value!r}: valid are " + ", ".join(valid), name)
    if not (timestep > 0 and math.isfinite(timestep)):
        raise ParameterError(f"timestep = {timestep} must be > 0 (s)", "timestep", timestep)
    arm = (
        robot_name_or_path
        if isinstance(robot_name_or_path, Robot)
        else robot(robot_name_or_path, joints=joints)
    )
    urdf = arm.urdf.resolve()
    spec = mujoco.MjSpec.from_file(str(urdf))
    root = ET.fromstring(spec.to_xml())
    _full_precision(spec, root)
    for j in root.iter("joint"):  # the plugin's torque is not clipped; no joint limits
        for attr in ("range", "limited", "actuatorfrcrange", "actuatorfrclimited"):
            j.attrib.pop(attr, None)
    _capsules(root, link_radius)
    if model == "full":
        _deflection_armatures(root, arm, preset)
    option = ET.Element(
        "option",
        {"timestep": repr(float(timestep)), "integrator": "RK4"},
    )
    if not gravity:
        option.set("gravity", "0 0 0")
    root.insert(1, option)
    world = root.find("worldbody")
    assert world is not None
    _add_geoms(world, obstacles, floor)
    if prune:
        flags = unused_stages(ET.tostring(root, encoding="unicode"))
        if flags:
            ET.SubElement(option, "flag", flags)
    config = {
        **joint_config(arm.joints),
        "preset": _per_joint("preset", preset, arm.n),
        "controller": controller,
        "design": design,
        "robot": str(urdf),
        "control_rate": repr(float(control_rate)),
        "reference": reference,
        "q0": _per_joint("q0", q0, arm.n),
        "q1": _per_joint("q1", q1, arm.n),
        "t0": repr(float(t0)),
        "move_duration": repr(float(move_duration)),
        "sampling_aware": "true" if sampling_aware else "false",
        "dynamics": dynamics,
        "model": model,
    }
    config.update(_observer_config(observer, reaction, arm.n))
    if reference == "step" and q1 is None:
        raise ParameterError("reference 'step' needs q1 (rad)", "q1")
    _add_plugin(root, arm.joint_names, config)
    ET.indent(root)
    text = ET.tostring(root, encoding="unicode") + "\n"
    if path is not None:
        Path(path).write_text(text)
    return text

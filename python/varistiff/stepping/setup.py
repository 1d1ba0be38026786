"""How a stepped plant and controller are built: exactly as ``varistiff.simulate``
builds them, from the same keywords, so that stepping reproduces a simulation."""

from __future__ import annotations

from typing import Any

from varistiff.errors import ParameterError
from varistiff.model.joints import Joint
from varistiff.sim import joint as simulation
from varistiff.sim import testbed as _testbed
from varistiff.sim.joint import ControllerSpec
from varistiff.sim.robot import _RUN, Robot, _check_model_errors, _vector

#: ``simulate``'s keywords that shape a joint's plant and controller.
JOINT_KEYWORDS = ("preset", "sigma", "reference", "disturbance", "initial", "model",
                  "gravity", "dissipation", "adjuster", "control_rate", "physics_rate",
                  "integrator", "rtol", "atol", "noise", "testbed", "controller_joint")


def as_system(system: Any) -> Joint | Robot:
    """A :class:`Joint` (or a built-in joint name) or a :class:`Robot`."""
    if isinstance(system, (Joint, Robot)):
        return system
    if isinstance(system, str):
        return simulation._as_joint(system)
    raise ParameterError(
        f"system = {system!r} must be a varistiff.Joint, a built-in joint name or a "
        "varistiff.Robot", "system",
    )


def joint_setup(joint: Joint, controller: Any, kw: dict[str, Any]):
    """(plant joint, controller joint or None, controller spec, core spec dict, control
    period s) of ``simulate(joint, controller, **kw)``."""
    unknown = sorted(set(kw) - set(JOINT_KEYWORDS))
    if unknown:
        raise ParameterError(
            f"unknown keyword {unknown[0]!r}: valid are {', '.join(JOINT_KEYWORDS)}", unknown[0]
        )
    defaults = {k: simulation._BATCH_DEFAULTS[k] for k in JOINT_KEYWORDS
                if k in simulation._BATCH_DEFAULTS}
    args = {**defaults, **{k: v for k, v in kw.items() if k not in ("testbed",
                                                                     "controller_joint")}}
    ctrl = ControllerSpec(kind=controller) if isinstance(controller, str) else controller
    if not isinstance(ctrl, ControllerSpec):
        raise ParameterError(
            f"controller = {controller!r} must be a built-in controller's name or a "
            "ControllerSpec", "controller",
        )
    plant_joint, controller_joint = joint, kw.get("controller_joint")
    bed = _testbed.resolve(kw.get("testbed"))
    if bed is not None:
        tb = _testbed.apply(bed, joint, ctrl, dict(
            dissipation=args["dissipation"], noise=args["noise"],
            controller_joint=controller_joint))
        plant_joint, controller_joint, ctrl = tb["joint"], tb["controller_joint"], tb["controller"]
        args.update(dissipation=tb["dissipation"], noise=tb["noise"], model=tb["model"])
    spec, _params = simulation._spec(plant_joint, ctrl, duration=0.0, log_every=1, **args)
    return plant_joint, controller_joint, ctrl, spec, spec["config"]["control_dt"]


#: ``simulate_robot``'s keywords that shape a robot's plant.
ROBOT_PLANT_KEYWORDS = ("preset", "q0", "model", "physics_rate", "integrator", "rtol",
                        "atol", "spring_damping", "dissipation", "noise", "control_rate", "impact",
                        "impact_time", "disturbance")


def robot_plant_args(robot: Robot, kw: dict[str, Any]) -> dict[str, Any]:
    """The arguments of ``_core.RobotPlant`` for ``simulate(robot, **kw)``'s plant."""
    if kw.get("testbed") is not None:
        raise ParameterError("testbed is available for single joints only", "testbed")
    kw = {k: v for k, v in kw.items() if k != "testbed"}
    unknown = sorted(set(kw) - set(ROBOT_PLANT_KEYWORDS))
    if unknown:
        raise ParameterError(
            f"unknown keyword {unknown[0]!r}: valid are {', '.join(ROBOT_PLANT_KEYWORDS)}",
            unknown[0],
        )
    n = robot.n
    q0 = _vector("q0", 0.0 if kw.get("q0") is None else kw["q0"], n)
    dissipation, noise = kw.get("dissipation"), kw.get("noise")
    impact, disturbance = _external_torques(robot, kw)
    return dict(
        urdf=str(robot.urdf),
        joints=[j._core for j in robot.joints],
        sigma=robot.sigma_from_fraction(kw.get("preset", 1.0)),
        q0=q0,
        model=kw.get("model"),
        physics_rate=kw.get("physics_rate"),
        integrator=kw.get("integrator"),
        rtol=kw.get("rtol"),
        atol=kw.get("atol"),
        spring_damping=float(kw.get("spring_damping", 0.0)),
        dissipation=None if dissipation is None else dissipation.to_dict(),
        noise=None if noise is None else noise.to_dict(),
        impact=impact,
        disturbances=disturbance,
    )


def _external_torques(robot: Robot, kw: dict[str, Any]):
    """The core's ``impact`` tuple and ``disturbances`` list of ``simulate(robot, impact=,
    impact_time=, disturbance=)``, checked as ``simulate`` checks them."""
    n = robot.n
    impact, disturbance = kw.get("impact"), kw.get("disturbance")
    _check_model_errors(dict(
        noise=None, dissipation=None, controller_robot=None, delay_steps=0, observer=None,
        reaction="none", robot=robot, disturbance=disturbance, impact=impact))
    core_impact = None
    if impact is not None:
        link, torque, width = impact
        if not 1 <= int(link) <= n:
            raise ParameterError(f"impact joint {link} does not exist: valid are 1..{n}",
                                 "impact")
        core_impact = (int(link) - 1, float(torque),
                       float(kw.get("impact_time", _RUN["impact_time"])), float(width))
    dists = None if not disturbance else [
        (int(j) - 1, d.to_dict()) for j, d in sorted(disturbance.items())]
    return core_impact, dists

"""``simulate`` and ``simulate_batch``: run a joint under a controller (Rust core).

Defaults follow the paper: reduced model (6)-(7), the gain-scheduled state-feedback
controller (12) at 1 kHz under zero-order hold, RK4 physics at 10 kHz.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from varistiff import long_run
from varistiff.control import GainBounds
from varistiff.errors import ParameterError, SimulationError
from varistiff.joints import Joint
from varistiff.joints import joint as builtin_joint
from varistiff.results import SimulationResult
from varistiff.scenario import Dissipation, Gravity, Hold, InitialState, SensorNoise

CONTROLLERS = ("state-feedback", "pd", "fixed-gain", "none")


@dataclass(frozen=True)
class ControllerSpec:
    """A built-in controller and its settings.

    kind: ``"state-feedback"`` (the paper's scheduled (12)), ``"fixed-gain"`` ((12) with
    gains designed once at ``design_preset``), ``"pd"`` (motor PD only, Fig. 14) or
    ``"none"`` (zero motor torque). bounds: gain bounds of (14). xi, ratios: damping targets
    and pole-frequency ratios. k_tot: desired total stiffness (15) (N m/rad) instead of a
    fixed preset. kp, kd: gains of the motor PD. feed_forward: ``"full"`` ((11), (13)) or
    ``"none"`` (feedback only, theta_d from (18)). gravity_compensation: ``"desired"``
    (g(q_d)), ``"online"`` (g(q) measured) or ``"auto"`` (the default: online when a total
    stiffness k_tot is specified, since kp -> 0 as k_tot -> 0 (16) and the link can then not
    be held by g(q_d), as the paper says after (16); desired otherwise). schedule_on:
    ``"measured"`` or ``"nominal"`` k_phi.
    """

    kind: str = "state-feedback"
    bounds: GainBounds | None = None
    xi: tuple[float, float] | None = None
    ratios: tuple[float, float] | None = None
    k_tot: float | None = None
    mech_ratio: float = 3.0
    kp: float = 2000.0
    kd: float = 50.0
    feed_forward: str = "full"
    gravity_compensation: str = "auto"
    schedule_on: str = "measured"
    design_preset: float = 1.0
    extra: dict[str, Any] = field(default_factory=dict)

    def _gravity_compensation(self) -> str:
        if self.gravity_compensation == "auto":
            return "online" if self.k_tot is not None else "desired"
        return self.gravity_compensation

    def to_dict(self, joint: Joint, sigma: float) -> dict[str, Any]:
        if self.kind not in CONTROLLERS:
            raise ParameterError(
                f"controller = {self.kind!r} is unknown: valid are {', '.join(CONTROLLERS)}",
                "controller",
            )
        d: dict[str, Any] = {
            "kind": self.kind,
            "sigma": sigma,
            "kp": self.kp,
            "kd": self.kd,
            "feed_forward": self.feed_forward,
            "gravity_compensation": self._gravity_compensation(),
            "schedule_on": self.schedule_on,
            "k_tot": self.k_tot,
            "mech_ratio": self.mech_ratio,
            "xi": None if self.xi is None else list(self.xi),
            "ratios": None if self.ratios is None else list(self.ratios),
        }
        if self.bounds is not None:
            d["gains_min"] = None if self.bounds.min is None else list(self.bounds.min)
            d["gains_max"] = None if self.bounds.max is None else list(self.bounds.max)
        if self.kind == "fixed-gain":
            el = joint.element
            s_design = el.sigma_from_fraction(self.design_preset)
            d["design_k_phi"] = float(el.stiffness(0.0, s_design))
        d.update(self.extra)
        return d


def _as_joint(j: Joint | str) -> Joint:
    return builtin_joint(j) if isinstance(j, str) else j


def _spec(
    joint: Joint,
    controller: ControllerSpec,
    preset: float | None,
    sigma: float | None,
    reference: Any,
    disturbance: Any,
    duration: float,
    initial: InitialState | None,
    model: str,
    gravity: Gravity | None,
    dissipation: Dissipation | None,
    adjuster: Any,
    control_rate: float,
    physics_rate: float,
    integrator: str,
    noise: SensorNoise | None,
    log_every: int,
) -> tuple[dict[str, Any], dict[str, Any]]:
    el = joint.element
    if sigma is None:
        sigma = el.sigma_from_fraction(1.0 if preset is None else preset)
    for name, rate in (("control_rate", control_rate), ("physics_rate", physics_rate)):
        if not (
            isinstance(rate, (int, float)) and rate > 0 and rate == rate and rate != float("inf")
        ):
            raise ParameterError(f"{name} = {rate} must be a finite number > 0 (Hz)", name, rate)
    spec = {
        "plant": {
            "model": model,
            "gravity": None if gravity is None else gravity.to_dict(),
            "dissipation": None if dissipation is None else dissipation.to_dict(),
            "adjuster": adjuster,
        },
        "scenario": {
            "reference": (reference or Hold()).to_dict(),
            "disturbance": None if disturbance is None else disturbance.to_dict(),
            "initial": None if initial is None else initial.to_dict(),
        },
        "config": {
            "duration": duration,
            "physics_dt": 1.0 / physics_rate,
            "control_dt": 1.0 / control_rate,
            "integrator": integrator,
            "noise": None if noise is None else noise.to_dict(),
            "log_every": log_every,
        },
        "controller": controller.to_dict(joint, sigma),
    }
    params = {
        "joint": joint.params(),
        "controller": spec["controller"],
        "preset": preset,
        "sigma": sigma,
        "model": model,
        "duration": duration,
        "control_rate": control_rate,
        "physics_rate": physics_rate,
        "integrator": integrator,
        "reference": spec["scenario"]["reference"],
        "disturbance": spec["scenario"]["disturbance"],
        "gravity": spec["plant"]["gravity"],
        "dissipation": spec["plant"]["dissipation"],
        "initial": spec["scenario"]["initial"],
        "noise": spec["config"]["noise"],
        "J_theta": joint.J_theta,
        "J_q": joint.J_q,
    }
    return spec, params


def _result(outcome, params: dict[str, Any], raise_on_error: bool) -> SimulationResult:
    signals, msg, _cls, hits = outcome
    params = dict(params, end_stop_hits=int(hits))
    res = SimulationResult(signals, params=params, error=msg)
    if msg is not None and raise_on_error:
        err = SimulationError(msg, "simulation")
        err.partial = res
        raise err
    return res


def simulate(
    joint: Joint | str,
    controller: str | ControllerSpec | Callable[[dict, dict], Any] = "state-feedback",
    *,
    preset: float | None = 1.0,
    sigma: float | None = None,
    reference: Any = None,
    disturbance: Any = None,
    duration: float = 3.0,
    initial: InitialState | None = None,
    model: str = "reduced",
    gravity: Gravity | None = None,
    dissipation: Dissipation | None = None,
    adjuster: dict[str, Any] | None = None,
    control_rate: float = 1000.0,
    physics_rate: float = 10000.0,
    integrator: str = "rk4",
    noise: SensorNoise | None = None,
    log_every: int = 1,
    controller_joint: Joint | None = None,
    raise_on_error: bool = True,
    log_rate: float | None = None,
    memory_limit: float | str | None = None,
    stream: Any = None,
    progress: bool | None = None,
    control: Any = None,
) -> SimulationResult:
    """Simulates ``joint`` for ``duration`` s and returns the named signals.

    controller: a name in ``CONTROLLERS``, a :class:`ControllerSpec`, or a Python callable
    ``f(measurement: dict, reference: dict) -> tau_theta`` (or ``(tau_theta, sigma_d)``),
    the slow, flexible path. preset: stiffness preset as a fraction of the sigma range
    (1 = stiffest), or give ``sigma`` directly. model: ``"reduced"`` ((6)-(7)) or ``"full"``
    ((4)). control_rate, physics_rate (Hz): the physics rate must be an integer multiple.
    controller_joint: the controller's model of the joint, when it differs from the plant.
    A run that diverges raises :class:`SimulationError` whose ``partial`` attribute holds the
    signals computed until then (or returns them with ``raise_on_error=False``).

    Long runs (docs/reliability.md): ``log_every`` (integer >= 1) logs every k-th control
    step, or ``log_rate`` (Hz, dividing the control rate) sets k = control_rate / log_rate.
    Before the run, the log's memory (samples x 26 signals x 8 bytes) is checked against
    ``memory_limit`` (bytes or "2G"; default ``VARISTIFF_MEMORY_LIMIT``, else half the
    available memory): beyond it a :class:`ResourceError`. ``stream``: a file path (``.csv``,
    or ``.parquet`` with pyarrow) or a callable receiving the log in segments (dicts of
    arrays) as the run goes, so memory stays bounded for any duration; the returned result
    then holds only the last segment (< 8192 samples) and ``params["stream"]`` the file and
    its sample count. Ctrl-C raises :class:`SimulationInterrupted` (a KeyboardInterrupt)
    whose ``result`` is the partial result. ``progress``: a progress bar on stderr (default:
    when stderr is a terminal and the run lasts more than ~2 s). ``control``: a
    :class:`RunControl` to cancel the run from another thread or read its progress.
    """
    j = _as_joint(joint)
    py_controller = None
    if callable(controller) and not isinstance(controller, ControllerSpec):
        py_controller, controller = controller, ControllerSpec(kind="none")
    elif isinstance(controller, str):
        controller = ControllerSpec(kind=controller)
    spec, params = _spec(
        j,
        controller,
        preset,
        sigma,
        reference,
        disturbance,
        duration,
        initial,
        model,
        gravity,
        dissipation,
        adjuster,
        control_rate,
        physics_rate,
        integrator,
        noise,
        long_run.log_every_for(log_rate, control_rate, log_every),
    )
    cj = None if controller_joint is None else controller_joint._core
    out = long_run.run_simulate(
        j._core,
        spec,
        cj,
        py_controller,
        memory_limit=memory_limit,
        stream=stream,
        progress=progress,
        control=control,
        label=f"simulating {j.name}",
        params=params,
    )
    return long_run.finish_single(out, _result, params, raise_on_error)


def simulate_batch(
    cases: Sequence[dict[str, Any]],
    raise_on_error: bool = False,
    *,
    memory_limit: float | str | None = None,
    progress: bool | None = None,
    control: Any = None,
) -> list[SimulationResult]:
    """Runs many simulations in parallel on all cores. Each case is a dict of
    :func:`simulate`'s keyword arguments plus ``joint`` (and optionally ``controller``,
    ``controller_joint``); Python-callable controllers are not allowed here. Results are
    identical to running the cases one by one. The memory check sums the cases' logs
    (``memory_limit`` as in :func:`simulate`; a case may set ``log_rate``); Ctrl-C raises
    :class:`SimulationInterrupted` whose ``result`` is the list of results (finished runs
    complete, the others partial)."""
    joints, specs, params, cjoints = [], [], [], []
    for case in cases:
        case = dict(case)
        j = _as_joint(case.pop("joint"))
        ctrl = case.pop("controller", "state-feedback")
        if isinstance(ctrl, str):
            ctrl = ControllerSpec(kind=ctrl)
        if not isinstance(ctrl, ControllerSpec):
            raise ParameterError("simulate_batch takes built-in controllers only", "controller")
        cj = case.pop("controller_joint", None)
        kw = dict(
            preset=1.0,
            sigma=None,
            reference=None,
            disturbance=None,
            duration=3.0,
            initial=None,
            model="reduced",
            gravity=None,
            dissipation=None,
            adjuster=None,
            control_rate=1000.0,
            physics_rate=10000.0,
            integrator="rk4",
            noise=None,
            log_every=1,
        )
        log_rate = case.pop("log_rate", None)
        unknown = set(case) - set(kw)
        if unknown:
            raise ParameterError(f"unknown simulate arguments: {sorted(unknown)}", "case")
        kw.update(case)
        kw["log_every"] = long_run.log_every_for(log_rate, kw["control_rate"], kw["log_every"])
        spec, p = _spec(j, ctrl, **kw)
        joints.append(j._core)
        specs.append(spec)
        params.append(p)
        cjoints.append((cj or j)._core)
    outs, stopped = long_run.run_batch(
        joints, specs, cjoints, memory_limit=memory_limit, progress=progress, control=control
    )
    return long_run.finish_batch(outs, stopped, _result, params, raise_on_error)

"""``simulate`` and ``simulate_batch``: run a joint under a controller (Rust core).

Every default is the core's (``varistiff_core::spec``): the full model (4), the
gain-scheduled state-feedback controller (12) at 1 kHz under zero-order hold, RK4 physics
at 10 kHz, 3 s.
"""

from __future__ import annotations

import dataclasses
import inspect
import weakref
from collections.abc import Callable, Sequence
from dataclasses import field
from typing import Any

from varistiff import _core
from varistiff.errors import ParameterError, SimulationError
from varistiff.model.config import DEFAULTS, check_keys, core_config, defaults, plain
from varistiff.model.control import GainBounds
from varistiff.model.joints import Joint
from varistiff.model.joints import joint as builtin_joint
from varistiff.model.scenario import (
    Dissipation,
    Gravity,
    Hold,
    InitialState,
    PlantOptions,
    Scenario,
    SensorNoise,
    adjuster_from,
)
from varistiff.results.joint import SimulationResult
from varistiff.results.signal_result import copy_plain
from varistiff.sim import long_run, sampled_loop
from varistiff.sim import testbed as _testbed
from varistiff.sim.long_run import work_dict
from varistiff.sim.sampled_loop import evict_oldest

#: The built-in controllers' names (the core's ``ControllerKind``).
CONTROLLERS: tuple[str, ...] = tuple(DEFAULTS["controller_kinds"])

_KIND = defaults("controller")["kind"]
_PLANT = defaults("plant")
_CONFIG = defaults("config")


@core_config("controller")
class ControllerSpec:
    """A built-in controller and its settings (the core's ``ControllerSpec``).

    kind: ``"state-feedback"`` (the paper's scheduled (12)), ``"fixed-gain"`` ((12) with
    gains designed once at ``design_preset``, a preset fraction in [0, 1]), ``"pd"`` (motor
    PD only, Fig. 14, gains ``kp`` N m/rad and ``kd`` N m s/rad) or ``"none"`` (constant
    motor torque ``tau``, N m). bounds: gain bounds of (14). xi, ratios: damping targets
    and pole-frequency ratios. k_tot: desired total stiffness (15) (N m/rad, > 0) instead
    of a fixed preset, with ``mech_ratio`` (> 0) of (16). feed_forward: ``"full"`` ((11),
    (13)) or ``"none"`` (feedback only, theta_d from (18)). gravity_compensation:
    ``"desired"`` (g(q_d)), ``"online"`` (g(q) measured) or ``"auto"`` (the core's default:
    online when a total stiffness k_tot is specified, since kp -> 0 as k_tot -> 0 (16) and
    the link can then not be held by g(q_d), as the paper says after (16); desired
    otherwise). schedule_on: ``"measured"`` or ``"nominal"`` k_phi. damping: spring damping
    assumed by the linearisation (N m s/rad, >= 0). delay_steps: commands applied this many
    control steps late (0..16). mgl: the controller's gravity model m g l (N m; None: the
    plant's). max_iter: iterations of the gain optimisation (14) per step. design:
    ``"robust"`` (the core's default: bandwidth floor at the stiffest preset and integral
    action with anti-windup, docs/control.md Sec. 9) or ``"paper"`` (the paper's design (14)
    as published); used by "state-feedback" only. integral_ratio: optional integral action
    of the robust design on the link error (integral pole over the slower target frequency,
    0..100; 0, the default: off). sampling_aware ("state-feedback", "fixed-gain"): design
    the gains for the loop sampled at the run's control rate with the torque held, the
    sampled eigenvalues at exp(s T) of the design's targets s (docs/control.md Sec. 8);
    False, the default: the paper's continuous design. extra: further fields of the core's
    spec by name (unknown names are an error).
    """

    kind: str
    bounds: GainBounds | None
    xi: tuple[float, float] | None
    ratios: tuple[float, float] | None
    k_tot: float | None
    mech_ratio: float
    kp: float
    kd: float
    tau: float
    feed_forward: str
    gravity_compensation: str
    schedule_on: str
    design_preset: float
    damping: float
    delay_steps: int
    mgl: float | None
    max_iter: int
    design: str
    integral_ratio: float
    sampling_aware: bool
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self, sigma: float | None = None) -> dict[str, Any]:
        """The dict the core parses, holding the adjuster set-point ``sigma``."""
        if self.kind not in CONTROLLERS:
            raise ParameterError(
                f"controller = {self.kind!r} is unknown: valid are {', '.join(CONTROLLERS)}",
                "controller",
            )
        # the fields' conversion once per (frozen) instance: most of a short run's spec
        # cost; `extra` is a dict the caller may still change, so it is converted each time
        base = self.__dict__.get("_core_fields")
        if base is None:
            base = {k: plain(getattr(self, k)) for k in _CONTROLLER_FIELDS}
            object.__setattr__(self, "_core_fields", base)
        d = {k: _copied(v) for k, v in base.items()}
        d["sigma"] = sigma
        d.update(plain(self.extra))
        return d


#: ``v`` with its lists and dicts copied (a converted field handed to a caller).
_copied = copy_plain


#: The controller spec's fields the core parses (besides sigma), in the core's order.
_CONTROLLER_FIELDS = tuple(k for k in defaults("controller") if k != "sigma")

#: One spec per built-in controller name: ``simulate(joint, "pd")`` builds none per call.
_SPEC_OF_KIND: dict[str, ControllerSpec] = {}


def _spec_of_kind(kind: str) -> ControllerSpec:
    spec = _SPEC_OF_KIND.get(kind)
    if spec is None:
        spec = ControllerSpec(kind=kind)
        if kind in CONTROLLERS:  # unknown names raise later, and are not kept
            _SPEC_OF_KIND[kind] = spec
    return spec


@core_config("config")
class SimSettings:
    """How to run: ``duration`` (s, >= 0), ``physics_dt`` (s, > 0), ``control_dt`` (s, an
    integer multiple of ``physics_dt``), ``integrator`` (``"rk4"`` or
    ``"semi-implicit"``), ``log_every`` (log every n-th control instant, >= 1), ``noise``
    (a :class:`SensorNoise`, or None for ideal sensors)."""

    duration: float
    physics_dt: float
    control_dt: float
    integrator: str
    log_every: int
    noise: SensorNoise | None
    rtol: float
    atol: float


def _as_joint(j: Joint | str) -> Joint:
    return builtin_joint(j) if isinstance(j, str) else j


def _dt(name: str, rate: float | None, default_dt: float) -> float:
    """The period of ``rate`` (Hz), or the core's default period."""
    if rate is None:
        return default_dt
    if not (
        isinstance(rate, (int, float)) and rate > 0 and rate == rate and rate != float("inf")
    ):
        raise ParameterError(f"{name} = {rate} must be a finite number > 0 (Hz)", name, rate)
    return 1.0 / rate


#: The core dicts of the configs a short run builds the same way each time (defaults,
#: scalar settings), by a key of their arguments; each call gets its own copy.
_CONVERTED: dict[tuple, dict[str, Any]] = {}


def _converted(key: tuple, make: Callable[[], Any]) -> dict[str, Any]:
    """``make().to_dict()``, converted once per ``key`` (at most 256 kept). The key holds
    the arguments' reprs, so that 1 and 1.0, or 0.0 and -0.0, stay apart."""
    d = _CONVERTED.get(key)
    if d is None:
        d = make().to_dict()
        if len(_CONVERTED) < 256:
            _CONVERTED[key] = d
    return _copied(d)


#: Types of the arguments a cached spec's key holds (exactly these: 1 and 1.0, True and 1
#: stay apart by their types; a zero float by its repr, so that 0.0 and -0.0 do too).
_SCALARS = frozenset((float, int, str, bool, type(None)))
#: At most this many (joint, controller, settings) sets keep their converted spec.
SPEC_CACHE_SIZE = 256


class _CachedSpec:
    """A run's converted spec and its shared params, for one set of arguments; weak
    references to the joint and controller it was made from (their ids are in the key; a
    dead reference is a miss) and the joint's core object and name, to check a hit;
    ``verdicts``: the sampled-damping check's verdicts of these params by log."""

    __slots__ = ("joint", "core", "name", "controller", "spec", "parsed", "params", "verdicts")

    def __init__(self, joint, controller, spec, params) -> None:
        self.joint, self.core, self.name = weakref.ref(joint), joint._core, joint.name
        self.controller = weakref.ref(controller)
        self.spec, self.params = spec, params
        self.parsed = _core.parse_spec(spec)  # the glue's typed spec: no dict per run
        self.verdicts: dict[bytes, float | None] = {}


def _scalar_config_key(obj: Any) -> tuple | None:
    """The part of a cached spec's key for an optional config ``obj`` (a reference): ``()``
    for None; for a frozen dataclass whose fields are all plain scalars (``vs.Step``,
    ``vs.Ramp``, ...) its class's full name and its field values (by value: two equal
    references share a spec); None (not cached) for anything else."""
    if obj is None:
        return ()
    params = getattr(type(obj), "__dataclass_params__", None)
    if params is None or not params.frozen:
        return None
    values = tuple(getattr(obj, f.name) for f in dataclasses.fields(obj))
    if not _SCALARS.issuperset(map(type, values)):
        return None
    cls = type(obj)
    return (f"{cls.__module__}.{cls.__qualname__}", *values)


#: Converted specs by (joint id, controller id, settings) (:func:`_cached_spec`).
_SPECS: dict[tuple, _CachedSpec] = {}


def _cached_spec(joint: Joint, controller: ControllerSpec, scalars: tuple, make):
    """The :class:`_CachedSpec` of a run whose optional configs are all None but for a
    reference of plain scalars, made by ``make()`` (``_spec``'s (spec, params)) once per
    distinct joint object (and its name), controller object and ``scalars`` (preset,
    sigma, duration, model, control_rate, physics_rate, integrator, log_every, rtol, atol,
    then the reference's :func:`_scalar_config_key`; by value and type); None when an
    argument is not a plain scalar or the joint carries its own dissipation or the
    controller ``extra`` fields (a dict the caller may change): then ``_spec`` converts
    per call. Spec and params are never handed out: the core reads the parsed spec, a
    result copies the params on first access."""
    if getattr(joint, "dissipation", None) is not None or controller.extra:
        return None
    types = tuple(map(type, scalars))
    if not _SCALARS.issuperset(types):
        return None
    if 0.0 in scalars:  # 0.0 == -0.0: these by their reprs
        scalars = tuple(map(repr, scalars))
    key = (id(joint), id(controller), scalars, types)
    hit = _SPECS.get(key)
    if (
        hit is not None
        and hit.joint() is joint
        and hit.core is joint._core
        and hit.name == joint.name
        and hit.controller() is controller
    ):
        return hit
    spec, params = make()
    try:
        entry = _CachedSpec(joint, controller, spec, params)
    except (TypeError, ValueError):
        # an object without weak references, or a spec the core rejects: not cached, so
        # the run converts per call and fails as it always did (its checks in their order)
        return None
    evict_oldest(_SPECS, SPEC_CACHE_SIZE - 1)
    _SPECS[key] = entry
    return entry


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
    control_rate: float | None,
    physics_rate: float | None,
    integrator: str,
    noise: SensorNoise | None,
    log_every: int,
    rtol: float = _CONFIG["rtol"],
    atol: float = _CONFIG["atol"],
) -> tuple[dict[str, Any], dict[str, Any]]:
    el = joint.element
    if dissipation is None:  # a joint file's [dissipation] table (identified friction)
        dissipation = getattr(joint, "dissipation", None)
    if sigma is None:
        sigma = el.sigma_from_fraction(1.0 if preset is None else preset)
    control_dt = _dt("control_rate", control_rate, _CONFIG["control_dt"])
    physics_dt = _dt("physics_rate", physics_rate, _CONFIG["physics_dt"])
    if gravity is None and dissipation is None and adjuster is None:
        plant = _converted(("plant", repr(model)), lambda: PlantOptions(model, None, None, None))
    else:
        plant = PlantOptions(model, gravity, dissipation, adjuster_from(adjuster)).to_dict()
    if reference is None and disturbance is None and initial is None:
        scenario = _converted(("scenario",), lambda: Scenario(Hold(), None, None))
    else:
        scenario = Scenario(reference or Hold(), disturbance, initial).to_dict()
    settings = (duration, physics_dt, control_dt, integrator, log_every, rtol, atol)
    if noise is None and all(isinstance(v, (int, float, str)) for v in settings):
        config = _converted(
            ("config", *map(repr, settings)),
            lambda: SimSettings(*settings[:5], None, *settings[5:]),
        )
    else:
        config = SimSettings(*settings[:5], noise, *settings[5:]).to_dict()
    spec = {
        "plant": plant,
        "scenario": scenario,
        "config": config,
        "controller": controller.to_dict(sigma),
    }
    params = {
        "joint": joint.params(),
        "controller": spec["controller"],
        "preset": preset,
        "sigma": sigma,
        "model": model,
        "duration": duration,
        "control_rate": 1.0 / control_dt if control_rate is None else control_rate,
        "physics_rate": 1.0 / physics_dt if physics_rate is None else physics_rate,
        "integrator": integrator,
        "rtol": rtol,
        "atol": atol,
        "reference": spec["scenario"]["reference"],
        "disturbance": spec["scenario"]["disturbance"],
        "gravity": spec["plant"]["gravity"],
        "dissipation": spec["plant"]["dissipation"],
        "adjuster": spec["plant"]["adjuster"],
        "initial": spec["scenario"]["initial"],
        "noise": spec["config"]["noise"],
        "J_theta": joint.J_theta,
        "J_q": joint.J_q,
    }
    return spec, params


def _result(
    outcome, params: dict[str, Any], raise_on_error: bool, base: dict[str, Any] | None = None
) -> SimulationResult:
    """The result of a core outcome; ``base``: the run's shared params (copied on first
    access), ``params`` then its own entries after them."""
    signals, msg, _cls, counts = outcome
    params = dict(params, end_stop_hits=int(counts[0]), work=work_dict(counts))
    res = SimulationResult(signals, params=params, error=msg, _from_core=True,
                           _params_base=base)  # fmt: skip
    if msg is not None and raise_on_error:
        err = SimulationError(msg, "simulation")
        err.partial = res
        raise err
    return res


def _control_rate(control_rate: float | None) -> float:
    """The control rate in Hz: as given, or the core's default."""
    return 1.0 / _CONFIG["control_dt"] if control_rate is None else control_rate


def simulate(
    joint: Joint | str,
    controller: str | ControllerSpec | Callable[[dict, dict], Any] = _KIND,
    *,
    preset: float | None = 1.0,
    sigma: float | None = None,
    reference: Any = None,
    disturbance: Any = None,
    duration: float = _CONFIG["duration"],
    initial: InitialState | None = None,
    model: str = _PLANT["model"],
    gravity: Gravity | None = None,
    dissipation: Dissipation | None = None,
    adjuster: Any = None,
    control_rate: float | None = None,
    physics_rate: float | None = None,
    integrator: str = _CONFIG["integrator"],
    noise: SensorNoise | None = None,
    log_every: int = _CONFIG["log_every"],
    controller_joint: Joint | None = None,
    raise_on_error: bool = True,
    log_rate: float | None = None,
    memory_limit: float | str | None = None,
    stream: Any = None,
    progress: bool | None = None,
    control: Any = None,
    testbed: Any = None,
    rtol: float = _CONFIG["rtol"],
    atol: float = _CONFIG["atol"],
) -> SimulationResult:
    """Simulates ``joint`` for ``duration`` s (>= 0) and returns the named signals.

    controller: a name in ``CONTROLLERS``, a :class:`ControllerSpec`, or a Python callable
    ``f(measurement: dict, reference: dict) -> tau_theta`` (or ``(tau_theta, sigma_d)``),
    the slow, flexible path. preset: stiffness preset as a fraction of the sigma range, in
    [0, 1] (1 = stiffest), or give ``sigma`` directly (the element's unit, inside
    ``joint.element.sigma_range``). reference: a reference of :mod:`varistiff.model.scenario`
    (None: hold q = 0 rad); disturbance: an external torque of it (None: none); initial: an
    :class:`InitialState` (None: at rest at the preset). model: ``"full"`` ((4), the default) or
    ``"reduced"`` ((6)-(7)). adjuster: an adjuster config of :mod:`varistiff.model.scenario` (or
    a dict with its ``kind``). control_rate, physics_rate (Hz, None: the core's 1 kHz and
    10 kHz): the physics rate must be an integer multiple. integrator: ``"rk4"`` (default,
    fixed step), ``"semi-implicit"`` or ``"adaptive"`` (error-controlled Dormand-Prince
    5(4) with ``rtol``, ``atol``: steps land on every control tick and disturbance edge,
    end-stop contacts are located; ``params["work"]`` counts evaluations, accepted and
    rejected steps, and gives the largest accepted step ``h_max`` in s).
    controller_joint: the controller's model of the joint, when it differs from the plant.
    dissipation: default the joint's own (``joint.dissipation``, from a joint file), else none.
    A run that diverges raises :class:`SimulationError` whose ``partial`` attribute holds the
    signals computed until then (or returns them with ``raise_on_error=False``).

    Long runs (docs/reliability.md): ``log_every`` (integer >= 1) logs every k-th control
    step, or ``log_rate`` (Hz, dividing the control rate) sets k = control_rate / log_rate.
    Before the run, the log's memory (samples x ``len(COLUMNS)`` x 8 bytes) is checked against
    ``memory_limit`` (bytes or "2G"; default ``VARISTIFF_MEMORY_LIMIT``, else half the
    available memory): beyond it a :class:`ResourceError`. ``stream``: a file path (``.csv``,
    or ``.parquet`` with pyarrow) or a callable receiving the log in segments (dicts of
    arrays) as the run goes, so memory stays bounded for any duration; the returned result
    then holds only the last segment (< 8192 samples) and ``params["stream"]`` the file and
    its sample count. Ctrl-C raises :class:`SimulationInterrupted` (a KeyboardInterrupt)
    whose ``result`` is the partial result. ``progress``: a progress bar on stderr (default:
    when stderr is a terminal and the run lasts more than ~2 s). ``control``: a
    :class:`RunControl` to cancel the run from another thread or read its progress.

    testbed: ``True`` or a :class:`~varistiff.sim.testbed.TestBed` runs ``joint`` as the
    controller's nominal model against a test-bed plant (encoders, noise, delay, friction,
    model mismatch; docs/reproduce.md); it sets ``dissipation``, ``noise``,
    ``controller_joint``, ``model`` and the delay itself (built-in controllers only).
    """
    j = _as_joint(joint)
    py_controller = None
    if callable(controller) and not isinstance(controller, ControllerSpec):
        py_controller, controller = controller, ControllerSpec(kind="none")
    elif isinstance(controller, str):
        controller = _spec_of_kind(controller)
    bed = _testbed.resolve(testbed)
    if bed is not None:
        if py_controller is not None:
            raise ParameterError("testbed takes built-in controllers only", "testbed")
        tb = _testbed.apply(bed, j, controller, dict(
            dissipation=dissipation, noise=noise, controller_joint=controller_joint))
        j, controller_joint, controller = tb["joint"], tb["controller_joint"], tb["controller"]
        dissipation, noise, model = tb["dissipation"], tb["noise"], tb["model"]
    every = long_run.log_every_for(log_rate, _control_rate(control_rate), log_every)

    def make() -> tuple[dict[str, Any], dict[str, Any]]:
        return _spec(
            j, controller, preset, sigma, reference, disturbance, duration, initial, model,
            gravity, dissipation, adjuster, control_rate, physics_rate, integrator, noise,
            every, rtol, atol,
        )  # fmt: skip

    cached = None
    ref_key = _scalar_config_key(reference)
    if bed is None and py_controller is None and not isinstance(joint, str) and (
            ref_key is not None) and all(v is None for v in (
                disturbance, initial, gravity, dissipation, adjuster, noise)):
        cached = _cached_spec(j, controller, (
            preset, sigma, duration, model, control_rate, physics_rate, integrator, every,
            rtol, atol, *ref_key), make)  # fmt: skip
    if cached is not None:  # the shared params, copied by the result on first access
        spec, base, parsed, verdicts = cached.spec, cached.params, cached.parsed, cached.verdicts
    else:
        (spec, base), parsed, verdicts = make(), None, None
    params: dict[str, Any] = {}
    if bed is not None:
        params["testbed"] = bed.describe(controller_joint)
    cj = None if controller_joint is None else controller_joint._core
    out = long_run.run_simulate(
        j._core, spec, cj, py_controller, memory_limit=memory_limit, stream=stream,
        progress=progress, control=control, label=f"simulating {j.name}", params=params,
        parsed=parsed, buffer=stream is None,
    )  # fmt: skip
    res = long_run.finish_single(
        out, lambda o, p, r: _result(o, p, r, base), params, raise_on_error
    )
    xi = sampled_loop.joint_run(res, base, verdicts)  # its verdict kept per distinct input
    res._set_param("min_sampled_damping", xi)
    sampled_loop.warn_if_poor(xi, f"simulate({j.name})", base["control_rate"])
    return res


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
        ctrl = case.pop("controller", _KIND)
        if isinstance(ctrl, str):
            ctrl = ControllerSpec(kind=ctrl)
        if not isinstance(ctrl, ControllerSpec):
            raise ParameterError("simulate_batch takes built-in controllers only", "controller")
        cj = case.pop("controller_joint", None)
        kw = dict(_BATCH_DEFAULTS)
        log_rate = case.pop("log_rate", None)
        bed = _testbed.resolve(case.pop("testbed", None))
        check_keys(case, kw, "simulate_batch case")
        kw.update(case)
        if bed is not None:
            tb = _testbed.apply(bed, j, ctrl, dict(
                dissipation=kw["dissipation"], noise=kw["noise"], controller_joint=cj))
            j, cj, ctrl = tb["joint"], tb["controller_joint"], tb["controller"]
            kw.update(dissipation=tb["dissipation"], noise=tb["noise"], model=tb["model"])
        kw["log_every"] = long_run.log_every_for(
            log_rate, _control_rate(kw["control_rate"]), kw["log_every"]
        )
        spec, p = _spec(j, ctrl, **kw)
        if bed is not None:
            p["testbed"] = bed.describe(cj)
        joints.append(j._core)
        specs.append(spec)
        params.append(p)
        cjoints.append((cj or j)._core)
    outs, stopped = long_run.run_batch(
        joints, specs, cjoints, memory_limit=memory_limit, progress=progress, control=control
    )
    return long_run.finish_batch(outs, stopped, _result, params, raise_on_error)


#: simulate's keyword defaults that simulate_batch's cases share (read, not repeated).
_BATCH_DEFAULTS = {
    name: p.default
    for name, p in inspect.signature(simulate).parameters.items()
    if p.kind is p.KEYWORD_ONLY
    and name
    not in ("controller_joint", "raise_on_error", "log_rate", "memory_limit", "stream",
            "progress", "control", "testbed")
}

"""The typed boundary, in the style of python-control's kwargs_test.py: every field of every
configuration object reaches the core, and nothing accepts an unknown key or keyword."""

from __future__ import annotations

import dataclasses
import inspect
import math

import numpy as np
import pytest
import varistiff as vs
from varistiff import _core
from varistiff.model import control, scenario
from varistiff.model.config import DEFAULTS, UnknownFieldError, defaults, plain
from varistiff.sim import joint as simulation
from varistiff.sim.joint import _spec

#: Every typed configuration class of the Python API.
CONFIGS = [
    obj
    for mod in (scenario, control, simulation)
    for obj in vars(mod).values()
    if inspect.isclass(obj) and hasattr(obj, "core_section") and obj.__module__ == mod.__name__
]
#: Fields that exist on one side only, on purpose.
PYTHON_ONLY = {"ControllerSpec": {"extra"}}
CORE_ONLY = {"ControllerSpec": {"sigma"}}  # set by simulate from preset / sigma
#: Values for required fields, and a second valid value for the string-valued fields.
REQUIRED = {"tau": 1.0, "amplitude": 2.0, "t0": 0.1, "q_wall": 0.3, "mass": 1.0, "com": 0.2}
OTHER = {
    "model": "reduced",
    "integrator": "semi-implicit",
    "shape": "rectangular",
    "kind": "pd",
    "feed_forward": "none",
    "gravity_compensation": "online",
    "schedule_on": "nominal",
    "design": "paper",
}


def test_the_configs_are_all_found():
    names = {c.__name__ for c in CONFIGS}
    assert {"Step", "ConstantTorque", "Pulse", "Wall", "Gravity", "Dissipation"} <= names
    assert {"SensorNoise", "InitialState", "GainBounds", "ControllerSpec"} <= names
    assert {"IdealAdjuster", "KinematicAdjuster", "PdServoAdjuster", "Hold"} <= names
    assert {"PlantOptions", "Scenario", "SimSettings"} <= names


def _make(cls, **kw):
    fields = {f.name for f in dataclasses.fields(cls)}
    req = {k: v for k, v in REQUIRED.items() if k in fields and k not in kw}
    return cls(**req, **kw)


def _echo(obj):
    return _core.parse_config(obj.core_section, obj.to_dict())


def _lists(v):
    """``v`` with every tuple a list (the core echoes fixed-size arrays as tuples)."""
    if isinstance(v, dict):
        return {k: _lists(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_lists(x) for x in v]
    return v


#: A non-default value of the fields that hold other configs.
NESTED = {
    "gravity": vs.Gravity(1.0, 0.1),
    "dissipation": vs.Dissipation(b_q=0.1),
    "adjuster": vs.IdealAdjuster(),
    "reference": vs.Step(),
    "disturbance": vs.Pulse(1.0, 0.2),
    "initial": vs.InitialState(q=0.1),
    "noise": vs.SensorNoise(seed=1),
}


def _other(name, value):
    """A valid value different from ``value``."""
    if name in NESTED:
        return NESTED[name]
    if name in OTHER:
        return OTHER[name]
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + 1
    if value is None:
        if name in ("min", "max"):
            return (1.0, 2.0, -0.5, 0.0) if name == "min" else (1e3, 1e2, 1.0, 1.0)
        return (0.5, 0.25) if name in ("xi", "ratios") else 0.75
    if isinstance(value, float):
        return 7.0 if math.isinf(value) else value + 0.125
    raise AssertionError(f"no other value for {name} = {value!r}")


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_python_fields_mirror_the_core_fields(cls):
    py = {f.name for f in dataclasses.fields(cls)} - PYTHON_ONLY.get(cls.__name__, set())
    core = set(defaults(cls.core_section, cls.core_kind)) - CORE_ONLY.get(cls.__name__, set())
    assert py == core


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_defaults_are_the_cores(cls):
    core = defaults(cls.core_section, cls.core_kind)
    for f in dataclasses.fields(cls):
        if f.name in core and f.default is not dataclasses.MISSING:
            assert f.default == core[f.name] or (
                isinstance(f.default, float) and math.isnan(f.default)
            ), f.name
    echo = _echo(_make(cls))
    for k, v in core.items():
        if k not in REQUIRED and k not in CORE_ONLY.get(cls.__name__, set()):
            assert echo[k] == v, k


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_every_field_changed_alone_reaches_the_core(cls):
    base = _make(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    names = [n for n in names if n not in PYTHON_ONLY.get(cls.__name__, set())]
    for name in names:
        if name == "bounds":
            value = vs.model.control.GainBounds(min=(1.0, 2.0, -0.5, 0.0))
            want = {"min": [1.0, 2.0, -0.5, 0.0], "max": None}
        else:
            value = _other(name, getattr(base, name))
            want = plain(value)
        echo = _echo(dataclasses.replace(base, **{name: value}))
        assert _lists(echo[name]) == _lists(want), name
        for other in names:  # and nothing else changed
            if other != name:
                assert echo[other] == _echo(base)[other], (name, other)


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_an_unknown_keyword_is_a_typed_error_listing_the_valid_ones(cls):
    with pytest.raises(UnknownFieldError) as info:
        _make(cls, no_such_field=1.0)
    assert isinstance(info.value, vs.ParameterError) and isinstance(info.value, TypeError)
    assert "no_such_field" in str(info.value) and info.value.parameter.endswith("no_such_field")
    for f in dataclasses.fields(cls):
        assert f.name in str(info.value)


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_the_core_rejects_an_unknown_key_of_every_config(cls):
    d = _make(cls).to_dict()
    d["no_such_key"] = 1.0
    with pytest.raises(vs.ParameterError) as info:
        _core.parse_config(cls.core_section, d)
    assert info.value.parameter.endswith("no_such_key"), info.value.parameter
    assert "unknown field `no_such_key`" in str(info.value)


def _full_spec():
    """The spec dict of a simulate call that sets every section."""
    j = vs.joint("vs_joint")
    spec, _ = _spec(
        j,
        vs.ControllerSpec(bounds=vs.model.control.GainBounds()),
        1.0,
        None,
        vs.Step(),
        vs.Pulse(1.0, 0.2),
        0.2,
        vs.InitialState(),
        "full",
        vs.Gravity(1.0, 0.1),
        vs.Dissipation(),
        vs.KinematicAdjuster(),
        None,
        None,
        "rk4",
        vs.SensorNoise(),
        1,
    )
    return j, spec


def _sub_dicts(d, path=()):
    yield path, d
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _sub_dicts(v, (*path, k))


def test_the_simulator_rejects_an_unknown_key_at_every_level():
    j, spec = _full_spec()
    paths = [p for p, _ in _sub_dicts(spec)]
    assert len(paths) >= 12
    for path in paths:
        _, bad = _full_spec()
        target = bad
        for k in path:
            target = target[k]
        target["bogus"] = 0.0
        with pytest.raises(vs.ParameterError) as info:
            _core.simulate(j._core, bad, None, None)
        assert info.value.parameter == ".".join(("spec", *path, "bogus")), path
        assert "expected" in str(info.value) or "no fields" in str(info.value)


def test_an_unknown_enum_value_lists_the_valid_ones():
    j, spec = _full_spec()
    spec["config"]["integrator"] = "midpoint"
    with pytest.raises(vs.ParameterError, match="rk4.*semi-implicit") as info:
        _core.simulate(j._core, spec, None, None)
    assert info.value.parameter == "spec.config.integrator"


def test_every_simulate_keyword_reaches_the_core():
    j, spec = _full_spec()
    echo = _core.parse_config("spec", spec)
    assert echo["config"]["duration"] == 0.2
    assert echo["plant"]["gravity"] == {"mass": 1.0, "com": 0.1, "g": 9.81}
    assert echo["scenario"]["disturbance"]["kind"] == "pulse"
    assert echo["controller"]["sigma"] == j.element.sigma_from_fraction(1.0)
    changed = dict(
        duration=0.5,
        model="reduced",
        control_rate=500.0,
        physics_rate=5000.0,
        integrator="semi-implicit",
        rtol=1e-7,
        atol=1e-9,
        log_every=2,
        reference=vs.Hold(0.25),
        disturbance=vs.ConstantTorque(1.0),
        initial=vs.InitialState(q=0.01),
        gravity=vs.Gravity(2.0, 0.1),
        dissipation=vs.Dissipation(b_q=0.5),
        adjuster=vs.IdealAdjuster(),
        noise=vs.SensorNoise(seed=3),
        sigma=0.012,
        preset=0.5,
    )
    keywords = set(inspect.signature(vs.simulate).parameters) - {
        "joint",
        "controller",
        "controller_joint",
        "raise_on_error",
        "testbed",  # expands into noise, dissipation, controller_joint (test_experiments.py)
    } - RUN_CONTROL
    assert keywords == set(changed), "a new simulate keyword needs a case here"
    base = _core.parse_config("spec", _spec(j, vs.ControllerSpec(), **_base_kw())[0])
    for name, value in changed.items():
        kw = _base_kw()
        kw[name] = value
        if name == "preset":
            kw["sigma"] = None
        echo = _core.parse_config("spec", _spec(j, vs.ControllerSpec(), **kw)[0])
        assert echo != base, name


#: simulate's keywords that steer the run rather than configure it (log decimation by rate,
#: memory limit, streaming, progress, cancellation): tested in tests/test_long_runs.py.
RUN_CONTROL = {"log_rate", "memory_limit", "stream", "progress", "control"}


def _base_kw():
    return {
        name: p.default
        for name, p in inspect.signature(vs.simulate).parameters.items()
        if p.kind is p.KEYWORD_ONLY
        and name not in ("controller_joint", "raise_on_error", "testbed")
        and name not in RUN_CONTROL
    }


@pytest.mark.parametrize(
    "kind, field, value",
    [
        ("none", "tau", 0.5),
        ("pd", "kp", 500.0),
        ("pd", "kd", 5.0),
        ("state-feedback", "delay_steps", 2),
        ("state-feedback", "mgl", 0.5),
        ("state-feedback", "damping", 0.5),
        ("state-feedback", "xi", (0.3, 0.3)),
        ("state-feedback", "ratios", (0.5, 1.5)),
        ("state-feedback", "k_tot", 150.0),
        ("state-feedback", "feed_forward", "none"),
        ("state-feedback", "schedule_on", "nominal"),
        ("state-feedback", "gravity_compensation", "online"),
        ("state-feedback", "bounds", vs.model.control.GainBounds(max=(50.0, 5.0, 1.0, 0.01))),
        ("fixed-gain", "design_preset", 0.2),
    ],
)
def test_each_controller_field_changes_the_run(kind, field, value):
    def run(**kw):
        c = vs.ControllerSpec(kind=kind, **kw)
        return vs.simulate(
            "vs_joint",
            c,
            preset=0.5,
            reference=vs.Step(0.0, 0.3, 0.05, 0.2),
            duration=0.4,
            gravity=vs.Gravity(0.5, 0.2),
            initial=vs.InitialState(theta=0.02),
        )

    a, b = run(), run(**{field: value})
    assert not np.array_equal(a.q, b.q), field


def test_mech_ratio_and_max_iter_reach_the_controller():
    def run(**kw):
        ref = vs.Step(0, 0.3, 0.05, 0.2)
        return vs.simulate("vs_joint", vs.ControllerSpec(**kw), preset=0.5, reference=ref,
                           duration=0.3)

    base = run(k_tot=150.0)
    assert not np.array_equal(base.kp, run(k_tot=150.0, mech_ratio=1.5).kp)
    # with tight bounds (14) is solved iteratively, so the iteration budget matters
    tight = vs.model.control.GainBounds(max=(5.0, 0.5, 0.5, 0.001))
    assert not np.array_equal(run(bounds=tight).kp, run(bounds=tight, max_iter=1).kp)


def test_simulate_batch_rejects_an_unknown_case_key():
    with pytest.raises(UnknownFieldError, match="durration"):
        vs.simulate_batch([{"joint": "vs_joint", "durration": 1.0}])


def test_an_adjuster_dict_is_checked_like_the_config():
    with pytest.raises(UnknownFieldError, match="time_const"):
        vs.simulate("vs_joint", duration=0.01, adjuster={"kind": "kinematic", "time_const": 1})
    r = vs.simulate("vs_joint", duration=0.01, adjuster={"kind": "kinematic"})
    assert r.params["adjuster"] == {"kind": "kinematic", **defaults("adjuster", "kinematic")}


def test_defaults_are_read_from_the_core_not_written_in_python():
    assert DEFAULTS["config"]["duration"] == inspect.signature(vs.simulate).parameters[
        "duration"
    ].default
    assert inspect.signature(vs.simulate).parameters["model"].default == "full"
    assert DEFAULTS["plant"]["model"] == "full"


def test_the_controller_names_are_the_cores():
    for name in simulation.CONTROLLERS:
        assert _core.parse_config("controller", {"kind": name})["kind"] == name
    with pytest.raises(vs.ParameterError) as info:
        _core.parse_config("controller", {"kind": "lqr"})
    for name in simulation.CONTROLLERS:
        assert f"`{name}`" in str(info.value)

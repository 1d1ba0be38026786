"""The per-call caches of ``vs.simulate`` (issue 27, docs/performance.md): a run repeated
with the same arguments reuses its converted spec and its sampled-damping verdict, and
gives the same result, bit for bit, as a run that converts everything anew; any changed
argument, joint or controller object gets its own conversion; the safety warning comes on
every call; a result's params and signals stay its own."""

from __future__ import annotations

import dataclasses
import pickle
import warnings

import numpy as np
import pytest
import varistiff as vs
from varistiff import _core
from varistiff.sim import joint as sim_joint
from varistiff.sim import sampled_loop

D = 0.005  # s: a few control periods


@pytest.fixture(autouse=True)
def _empty_caches():
    sim_joint._SPECS.clear()
    sampled_loop._VERDICTS.clear()
    yield
    sim_joint._SPECS.clear()
    sampled_loop._VERDICTS.clear()


def _uncached(j, controller="state-feedback", **kw):
    """The run with every cache bypassed: a controller with ``extra`` fields is never
    cached (its dict may change), and an empty ``extra`` changes no field."""
    spec = controller if isinstance(controller, vs.ControllerSpec) else sim_joint.ControllerSpec(
        kind=controller)
    spec = dataclasses.replace(spec, extra={"kind": spec.kind})
    sampled_loop._VERDICTS.clear()
    r = vs.simulate(j, spec, **kw)
    assert not sim_joint._SPECS or all(e.controller is not spec
                                       for e in sim_joint._SPECS.values())
    return r


def test_a_repeated_run_reuses_its_spec_and_equals_an_uncached_run_bit_for_bit():
    j = vs.joint("vs_joint")
    a = vs.simulate(j, "state-feedback", duration=D)
    assert len(sim_joint._SPECS) == 1
    b = vs.simulate(j, "state-feedback", duration=D)
    assert len(sim_joint._SPECS) == 1  # the same entry
    c = _uncached(j, duration=D)
    for r in (b, c):
        assert np.array_equal(a.buffer, r.buffer)
        assert r.params == a.params
    # the reference the whole run is judged by: the link settles to q = 0 from rest
    assert a.completed and np.all(np.isfinite(a.buffer))


@pytest.mark.parametrize("change", [
    dict(duration=2 * D), dict(preset=0.5), dict(sigma=None, preset=0.0),
    dict(control_rate=2000.0), dict(physics_rate=20000.0), dict(model="reduced"),
    dict(integrator="semi-implicit"), dict(log_every=2),
])
def test_a_changed_argument_gets_its_own_conversion(change):
    j = vs.joint("vs_joint")
    base = dict(duration=D, preset=1.0)
    a = vs.simulate(j, **base)
    b = vs.simulate(j, **{**base, **change})
    assert len(sim_joint._SPECS) == 2
    ref = _uncached(j, **{**base, **change})
    assert np.array_equal(b.buffer, ref.buffer) and b.params == ref.params
    for k, v in change.items():
        if k in b.params and v is not None:
            assert b.params[k] == v
    # a joint held at rest may log the same signals; the changed argument shows
    assert b.params != a.params or b.buffer.shape != a.buffer.shape


def test_int_and_float_and_signed_zero_arguments_are_told_apart():
    j = vs.joint("vs_joint")
    vs.simulate(j, duration=D, preset=1.0)
    vs.simulate(j, duration=D, preset=1)
    vs.simulate(j, duration=D, preset=0.0)
    vs.simulate(j, duration=D, preset=-0.0)
    assert len(sim_joint._SPECS) == 4
    r = vs.simulate(j, duration=D, preset=1)
    assert type(r.params["preset"]) is int and len(sim_joint._SPECS) == 4


def test_a_scalar_reference_is_cached_by_value_and_equals_an_uncached_run():
    j = vs.joint("vs_joint")
    step = vs.Step(q0=0.0, q1=0.3, t0=0.001, duration=0.002)
    a = vs.simulate(j, reference=step, duration=D)
    b = vs.simulate(j, reference=dataclasses.replace(step), duration=D)  # equal, another object
    assert len(sim_joint._SPECS) == 1
    ref = _uncached(j, reference=step, duration=D)
    for r in (a, b):
        assert np.array_equal(r.buffer, ref.buffer) and r.params == ref.params
    # the run took this step: q_d goes from q0 to q1 within the run
    assert a["q_d"][0] == 0.0 and a["q_d"][-1] == pytest.approx(0.3)
    # another value, a signed zero, another reference type and no reference: own entries
    vs.simulate(j, reference=dataclasses.replace(step, q1=0.2), duration=D)
    vs.simulate(j, reference=dataclasses.replace(step, q0=-0.0), duration=D)
    ramp = vs.Ramp(q0=0.0, rate=0.3, t0=0.001, duration=0.002)
    c = vs.simulate(j, reference=ramp, duration=D)
    vs.simulate(j, duration=D)
    assert len(sim_joint._SPECS) == 5
    assert c.params["reference"]["kind"] == "ramp"
    assert np.array_equal(c.buffer, _uncached(j, reference=ramp, duration=D).buffer)


def test_a_reference_holding_arrays_is_not_cached():
    assert sim_joint._scalar_config_key(None) == ()
    assert sim_joint._scalar_config_key(vs.Step(0.0, 0.1, 0.0, 0.1))[1:] == (0.0, 0.1, 0.0, 0.1)

    @dataclasses.dataclass(frozen=True)
    class Holder:
        q: tuple

    @dataclasses.dataclass
    class Mutable:
        q: float

    assert sim_joint._scalar_config_key(Holder((0.0, 1.0))) is None
    assert sim_joint._scalar_config_key(Mutable(0.0)) is None
    assert sim_joint._scalar_config_key({"kind": "step"}) is None


def test_the_sampled_check_reads_the_evenly_spaced_samples_of_np_unique():
    # the kept indices are those of np.unique(linspace) (distinct, sorted, both ends)
    for n in (sampled_loop.POINTS + 1, 201, 202, 399, 400, 401, 3001, 10**6 + 7):
        idx = sampled_loop._spaced(n)
        ref = np.unique(np.linspace(0, n - 1, sampled_loop.POINTS).astype(int))
        assert idx.dtype == ref.dtype and np.array_equal(idx, ref)
        assert idx[0] == 0 and idx[-1] == n - 1 and not idx.flags.writeable
    # and the verdict read through them equals one from the rows picked by hand
    r = vs.simulate(vs.joint("vs_joint"), duration=0.5)
    assert r.buffer.shape[1] > sampled_loop.POINTS
    sampled_loop._VERDICTS.clear()
    rows = {k: np.asarray(r[k])[sampled_loop._spaced(r.buffer.shape[1])]
            for k in sampled_loop._READ}
    direct = sampled_loop.joint_run(rows, r.params)
    sampled_loop._VERDICTS.clear()
    assert sampled_loop.joint_run(r, r.params) == direct == r.params["min_sampled_damping"]


def test_another_joint_object_or_name_or_controller_object_gets_a_new_conversion():
    j1, j2 = vs.joint("vs_joint"), vs.joint("vs_joint")
    a = vs.simulate(j1, duration=D)
    b = vs.simulate(j2, duration=D)  # equal parameters, another object
    assert len(sim_joint._SPECS) == 2 and np.array_equal(a.buffer, b.buffer)
    other = vs.joint("qa_joint")
    c = vs.simulate(other, duration=D)
    assert c.params["joint"] == other.params() != a.params["joint"]
    j1.name = "renamed"
    assert vs.simulate(j1, duration=D).params["joint"]["name"] == "renamed"
    pd1 = vs.ControllerSpec(kind="pd", kp=50.0, kd=1.0)
    pd2 = vs.ControllerSpec(kind="pd", kp=80.0, kd=1.0)
    r1, r2 = vs.simulate(j2, pd1, duration=D), vs.simulate(j2, pd2, duration=D)
    assert r1.params["controller"]["kp"] == 50.0 and r2.params["controller"]["kp"] == 80.0
    assert np.array_equal(r2.buffer, _uncached(j2, pd2, duration=D).buffer)


def test_a_result_params_are_its_own():
    j = vs.joint("vs_joint")
    a = vs.simulate(j, duration=D)
    a.params["controller"]["kp"] = -1.0
    a.params["joint"]["name"] = "changed"
    a.params["extra"] = 1
    b = vs.simulate(j, duration=D)
    assert b.params["controller"]["kp"] != -1.0 and b.params["joint"]["name"] == "vs_joint"
    assert "extra" not in b.params
    assert b.params["min_sampled_damping"] == a.params["min_sampled_damping"]
    assert list(b.params)[-3:] == ["end_stop_hits", "work", "min_sampled_damping"]


def test_the_sampled_damping_warning_comes_on_every_call_and_its_verdict_follows_the_rate():
    j = vs.joint("vs_joint")
    seen = []
    for _ in range(3):  # the poorly damped PD loop (Fig. 14's controller) at 1 kHz
        with pytest.warns(sampled_loop.PoorlyDampedWarning):
            seen.append(vs.simulate(j, "pd", duration=D).params["min_sampled_damping"])
    assert seen[0] == seen[1] == seen[2] < sampled_loop.MIN_SAMPLED_DAMPING
    fast = vs.simulate(j, "pd", duration=D, control_rate=10_000.0, physics_rate=100_000.0)
    xi = fast.params["min_sampled_damping"]
    assert xi != seen[0]  # another period, another verdict (not the cached one)
    with warnings.catch_warnings():
        warnings.simplefilter("error", sampled_loop.PoorlyDampedWarning)
        vs.simulate(j, "state-feedback", duration=D)  # well damped: no warning, twice
        vs.simulate(j, "state-feedback", duration=D)


def test_the_memoised_verdict_equals_the_direct_computation():
    j = vs.joint("vs_joint")
    for kind, d in (("pd", D), ("state-feedback", 0.3), ("fixed-gain", 0.3)):
        r = vs.simulate(j, kind, duration=d)
        p = r.params
        n = r.n_samples
        idx = (slice(None) if n <= sampled_loop.POINTS
               else np.unique(np.linspace(0, n - 1, sampled_loop.POINTS).astype(int)))
        g = p["gravity"] or {}
        mgl = p["controller"]["mgl"]
        if mgl is None:
            mgl = g.get("mass", 0.0) * g.get("g", 9.81) * g.get("com", 0.0)
        direct = _core.min_sampled_damping(
            p["J_theta"], p["J_q"], r.k_phi[idx].tolist(), (mgl * np.cos(r.q_d[idx])).tolist(),
            *[r[k][idx].tolist() for k in ("kp", "kd", "kt", "ks")],
            1.0 / p["control_rate"], p["controller"]["damping"])
        assert p["min_sampled_damping"] == direct
        sampled_loop._VERDICTS.clear()
        assert sampled_loop.joint_run(r, p) == direct  # computed again
        assert sampled_loop.joint_run(r, p, {}) == direct
        assert sampled_loop.joint_run(dict(r), p) == direct  # a plain mapping too


def test_the_result_signals_are_row_views_made_once_and_pickle():
    r = vs.simulate(vs.joint("vs_joint"), duration=D)
    assert r.q is r.q is r["q"] is r.q_1
    assert r.q.base is r.buffer and r.buffer.shape == (len(r.names), r.n_samples)
    assert set(r) == set(r.names) and "q" in r and "nope" not in r
    back = pickle.loads(pickle.dumps(r))
    assert np.array_equal(back.buffer, r.buffer) and back.params == r.params
    assert back.q.base is back.buffer
    np.testing.assert_array_equal(r.to_pandas()["q"].to_numpy(), r.q)


def test_a_string_joint_is_not_cached_and_gives_the_same_result():
    a = vs.simulate("vs_joint", duration=D)
    assert not sim_joint._SPECS
    assert np.array_equal(a.buffer, vs.simulate(vs.joint("vs_joint"), duration=D).buffer)


def test_the_cache_keeps_no_joint_alive_and_a_dead_one_is_a_miss():
    import gc
    import weakref

    j = vs.joint("vs_joint")
    vs.simulate(j, duration=D)
    ref = weakref.ref(j)
    del j
    gc.collect()
    assert ref() is None  # the entry holds weak references only
    for name in ("qa_joint", "vs_joint", "qa_joint"):  # a reused id must not hit
        k = vs.joint(name)
        assert vs.simulate(k, duration=D).params["joint"] == k.params()
        del k
        gc.collect()


def test_a_python_controller_is_not_cached():
    j = vs.joint("vs_joint")
    r = vs.simulate(j, lambda m, ref: 0.0, duration=D)
    assert not sim_joint._SPECS and r.completed and r.params["min_sampled_damping"] is None


def test_a_spec_the_core_rejects_is_not_cached_and_fails_as_before():
    j = vs.joint("vs_joint")
    for _ in range(2):
        with pytest.raises(vs.errors.ParameterError, match="integrator"):
            vs.simulate(j, duration=D, integrator="midpoint")
    assert not sim_joint._SPECS


def test_the_glue_takes_a_parsed_spec_and_hands_the_log_as_one_buffer():
    j = vs.joint("vs_joint")
    spec, _ = sim_joint._spec(
        j, sim_joint.ControllerSpec(kind="state-feedback"), 1.0, None, vs.Step(0.0, 0.2, 0.0),
        None, 0.02, None, "full", None, None, None, None, None, "rk4", None, 1)
    a = _core.simulate(j._core, spec, None, None)
    b = _core.simulate(j._core, _core.parse_spec(spec), None, None, None, None, True)
    assert isinstance(b[0], np.ndarray) and b[0].shape == (len(_core.SIGNAL_NAMES), 21)
    assert b[0].flags.c_contiguous and a[1:] == b[1:]
    for i, name in enumerate(_core.SIGNAL_NAMES):
        assert np.array_equal(a[0][name], b[0][i])
    assert np.ptp(b[0][_core.SIGNAL_NAMES.index("q")]) > 0  # it moved: a real comparison
    with pytest.raises(vs.errors.ParameterError, match="spec.config.nope"):
        _core.parse_spec({**spec, "config": {**spec["config"], "nope": 1}})

"""The element spec (core ``ElementSpec``) through Python: a lossless, bit-identical round
trip for every kind and profile, the per-kind constructors built through it with the
core's parameter lists, typed key errors, the generic torque scaling of the robustness
study, and the docs' kind table generated from the core's listing."""

from __future__ import annotations

import inspect
from pathlib import Path

import numpy as np
import pytest
import varistiff as vs
from varistiff.errors import ParameterError
from varistiff.model import elements
from varistiff.model.config import UnknownFieldError
from varistiff.model.model_errors import scaled_element

DOCS = Path(__file__).resolve().parents[1] / "docs" / "elements.md"


def _all_elements():
    out = {n: vs.joint(n).element for n in vs.builtin_joints()}
    phi = np.linspace(0.0, 0.25, 9)
    out["spline_cam"] = vs.ElasticElement.cam_roller_spline(
        1e5, phi, 0.02 * phi**2 + 0.1 * phi**4, 0.002, 0.03, 0.25
    )
    out["polynomial_cam"] = vs.ElasticElement.cam_roller_polynomial(
        5e4, (0.05, 0.3, 0.0, 0.0), 0.001, 0.03, 0.25
    )
    return out


ELEMENTS = _all_elements()


def _grid(el):
    lo, hi = el.sigma_range
    sig = np.linspace(lo, hi, 4)
    frac = np.linspace(-0.95, 0.95, 9)
    s = np.repeat(sig, frac.size)
    p = np.concatenate([frac * el.phi_limit(x) for x in sig])
    return p, s


def test_every_kind_and_profile_is_covered():
    kinds = {e.kind for e in ELEMENTS.values()}
    assert kinds == set(elements.KINDS)
    profiles = {e.spec()["profile"]["kind"] for e in ELEMENTS.values() if e.kind == "cam_roller"}
    assert profiles == set(elements.PROFILES)


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_spec_round_trip_is_lossless_and_bit_identical(name):
    el = ELEMENTS[name]
    spec = el.spec()
    back = vs.ElasticElement.from_spec(spec)
    assert back.spec() == spec
    assert back.params() == el.params()
    p, s = _grid(el)
    a, b = el.evaluate(p, s), back.evaluate(p, s)
    for key in ("tau", "k_phi", "potential"):
        assert np.array_equal(a[key], b[key]), key


@pytest.mark.parametrize("kind", elements.KINDS)
def test_default_spec_is_the_builtin_joints_element(kind):
    spec = elements.default_spec(kind)
    match = [n for n in vs.builtin_joints() if vs.joint(n).element.kind == kind]
    assert match, kind
    assert vs.joint(match[0]).element.spec() == spec


def test_constructors_take_the_cores_parameters():
    for kind in ("quasi_antagonistic", "linear", "sinh_antagonistic", "bavs"):
        sig = tuple(inspect.signature(getattr(vs.ElasticElement, kind)).parameters)
        assert sig == elements.PARAMS[kind], kind
    for ctor, prof in [
        ("cam_roller_circular", "circular_groove"),
        ("cam_roller_polynomial", "polynomial"),
        ("cam_roller_spline", "spline"),
    ]:
        sig = set(inspect.signature(getattr(vs.ElasticElement, ctor)).parameters)
        want = set(elements.PARAMS["cam_roller"]) - {"profile"} | set(elements.PROFILE_PARAMS[prof])
        assert sig == want, ctor
        # every parameter's unit and range in the docstring come from the core
        doc = getattr(vs.ElasticElement, ctor).__doc__
        for p in elements.element_kinds()["profiles"]:
            if p["kind"] == prof:
                assert all(f"{q['name']}: {q['doc']}" in doc for q in p["params"])


QA = {"kind": "quasi_antagonistic", "a": 15.0, "b": 8.0, "sigma_min": 0.0, "sigma_max": 0.3,
      "phi_max": 0.2}


@pytest.mark.parametrize(
    "spec,cls,param,needle",
    [
        ({**QA, "c": 1.0}, UnknownFieldError, "element.c", "unknown key"),
        ({k: v for k, v in QA.items() if k != "b"}, ParameterError, "element.b", "is missing"),
        ({**QA, "a": "big"}, ParameterError, "element.a", "wrong type"),
        ({**QA, "kind": "rubber"}, ParameterError, "element.kind", "valid kinds are"),
        ({**QA, "a": -1.0}, ParameterError, "a", "> 0"),
        (
            {**elements.default_spec("cam_roller"), "profile": {"kind": "polynomial",
                                                                 "coeffs": [1.0, 2.0]}},
            ParameterError, "element.profile.coeffs", "exactly 4",
        ),
        (
            {**elements.default_spec("cam_roller"), "profile": {"kind": "circular_groove",
                                                                 "rho": 0.01, "r": 1.0}},
            UnknownFieldError, "element.profile.r", "unknown key",
        ),
    ],
)
def test_spec_errors_are_typed_and_name_the_key(spec, cls, param, needle):
    with pytest.raises(cls) as exc:
        vs.ElasticElement.from_spec(spec)
    assert exc.value.parameter == param
    assert needle in str(exc.value)


def test_the_core_rejects_what_python_does_not_check():
    # the glue parses with the core's serde types too: a key error past the Python check
    with pytest.raises(ParameterError) as exc:
        vs._core.Element.from_spec({**QA, "c": 1.0})
    assert exc.value.parameter == "element.c"


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_scaled_element_scales_torque_and_stiffness(name):
    el = ELEMENTS[name]
    sc = scaled_element(el, 1.3)
    assert sc.sigma_range == el.sigma_range and sc.phi_max == el.phi_max
    p, s = _grid(el)
    a, b = el.evaluate(p, s), sc.evaluate(p, s)
    for key in ("tau", "k_phi", "potential"):
        np.testing.assert_allclose(b[key], 1.3 * a[key], rtol=1e-12, atol=1e-300)


def test_docs_table_of_kinds_is_the_cores_listing():
    table = elements.kinds_table()
    assert table in DOCS.read_text(), (
        "docs/elements.md: the element-kind table is stale; paste the output of "
        "python -c 'import varistiff.model.elements as e; print(e.kinds_table(), end=\"\")'"
    )

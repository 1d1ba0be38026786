"""CLI and bad input of identify and design cam; the cam synthesis round trip."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import varistiff as vs
from varistiff.errors import InfeasibleError, ParameterError
from varistiff.identification import identify
from varistiff.identification.cam_design import design_cam

QA = vs.ElasticElement.quasi_antagonistic(15.0, 8.0, 0.0, 0.3, 0.25)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "varistiff", *map(str, args)],
                          capture_output=True, text=True)


def _qa_csv(path, n=60, sigmas=(0.0, 0.1, 0.2)):
    phi = np.tile(np.linspace(-0.2, 0.2, n), len(sigmas))
    sig = np.repeat(sigmas, n)
    pd.DataFrame({"phi": phi, "sigma": sig, "tau": QA.torque(phi, sig)}).to_csv(path, index=False)
    return path


def test_identify_cli_json_and_joint_file_then_simulate(tmp_path):
    data = _qa_csv(tmp_path / "d.csv")
    out = tmp_path / "j.toml"
    plot = tmp_path / "fit.png"
    p = _cli("identify", data, "--element", "quasi_antagonistic", "--json", "--out", out,
             "--plot", plot)
    assert p.returncode == 0, p.stderr
    rep = json.loads(p.stdout)
    assert rep["element"] == "quasi_antagonistic"
    assert abs(rep["params"]["a"] / 15.0 - 1) < 1e-6 and rep["rmse"] < 1e-6
    assert plot.stat().st_size > 10_000
    j = vs.Joint.from_file(out)
    assert j.element.kind == "quasi_antagonistic"
    s = _cli("simulate", "--joint", out, "--duration", "1.0", "--amplitude", 0.1, "--out",
             tmp_path / "sim",
             "--no-plot")
    assert s.returncode == 0, s.stderr
    assert (tmp_path / "sim" / "trajectory.csv").exists()
    text = _cli("identify", data, "--element", "auto")
    assert text.returncode == 0 and "smallest BIC" in text.stdout


def _bad_tables(tmp_path):
    good = pd.read_csv(_qa_csv(tmp_path / "g.csv"))
    nan = good.copy()
    nan.loc[3, "tau"] = np.nan
    inf = good.copy()
    inf.loc[5, "phi"] = np.inf
    return {
        "missing column": (good.drop(columns="sigma"), "quasi_antagonistic", "missing column"),
        "extra column": (good.assign(temp=1.0), "quasi_antagonistic", "unknown column"),
        "nan": (nan, "quasi_antagonistic", "must be finite"),
        "inf": (inf, "quasi_antagonistic", "must be finite"),
        "too few": (good.iloc[:6], "quasi_antagonistic", "too few"),
        "no rows": (good.iloc[:0], "auto", "too few"),
        "single sigma": (good[good.sigma == 0.1], "bavs", "single sigma"),
        "unknown kind": (good, "rubber", "unknown"),
    }


@pytest.mark.parametrize(
    "case",
    ["missing column", "extra column", "nan", "inf", "too few", "no rows", "single sigma"],
)
def test_bad_identify_input_typed_error_and_one_line_exit_2(tmp_path, case):
    table, kind, needle = _bad_tables(tmp_path)[case]
    with pytest.raises(ParameterError) as exc:
        identify(table, element=kind)
    assert needle in str(exc.value)
    path = tmp_path / "bad.csv"
    table.to_csv(path, index=False)
    p = _cli("identify", path, "--element", kind)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and needle in p.stderr, p.stderr


def test_unreadable_or_non_csv_data_is_exit_2(tmp_path):
    p = _cli("identify", tmp_path / "nope.csv")
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1


# Cam synthesis ----------------------------------------------------------------------------
def _target(tmp_path, tau_fn, phi_end=0.2, n=25):
    phi = np.linspace(0.0, phi_end, n)
    path = tmp_path / "target.csv"
    pd.DataFrame({"phi": phi, "tau": tau_fn(phi)}).to_csv(path, index=False)
    return path


@pytest.mark.parametrize(
    "label,tau_fn",
    [
        ("qa_sinh", lambda p: QA.torque(p, 0.1)),
        ("linear", lambda p: 300.0 * p),
        ("softening", lambda p: 40.0 * np.tanh(8.0 * p)),
    ],
)
def test_cam_synthesis_round_trip_within_one_percent(tmp_path, label, tau_fn):
    target = _target(tmp_path, tau_fn)
    d = design_cam(target, 1e5, roller_radius=0.0)
    phi = np.linspace(1e-4, 0.2, 4001)
    got = d.element.torque(phi, d.preload)  # the core's forward model of the designed cam
    want = tau_fn(phi)
    assert np.max(np.abs(got / want - 1.0)) < 0.01, label
    assert np.all(np.diff(d.lift) >= 0) and d.lift[0] == 0.0
    assert d.travel_used < d.travel
    # the CLI writes the same cam as a joint file
    out = tmp_path / "cam.toml"
    p = _cli("design", "cam", "--target", target, "--spring-rate", 1e5, "--roller-radius", 0,
             "--json", "--out", out)
    assert p.returncode == 0, p.stderr
    j = vs.Joint.from_file(out)
    assert np.allclose(j.element.torque(phi, d.preload), got, rtol=1e-12)
    assert json.loads(p.stdout)["preload"] == pytest.approx(d.preload)


def test_explicit_preload_is_the_design_sigma(tmp_path):
    target = _target(tmp_path, lambda p: 300.0 * p)
    d = design_cam(target, 1e5, preload=0.004)
    assert d.preload == 0.004 and d.element.sigma_range[0] == 0.004
    phi = np.linspace(0.01, 0.2, 50)
    assert np.allclose(d.element.torque(phi, 0.004), 300.0 * phi, rtol=0.01)


@pytest.mark.parametrize(
    "label,tau_fn,kw,err,needle",
    [
        ("not monotonic", lambda p: np.sin(20 * p), {}, ParameterError, "not strictly increasing"),
        ("travel", lambda p: 300.0 * p, {"preload": 0.029}, InfeasibleError, "travel"),
        ("travel default", lambda p: 3e4 * p, {}, InfeasibleError, "travel"),
        ("curvature", lambda p: 40.0 * np.tanh(8.0 * p), {"roller_radius": 0.3},
         InfeasibleError, "curvature"),
    ],
)
def test_bad_or_infeasible_cam_design_typed_error_and_exit_2(tmp_path, label, tau_fn, kw, err,
                                                             needle):
    target = _target(tmp_path, tau_fn)
    with pytest.raises(err) as exc:
        design_cam(target, 1e5, **kw)
    assert needle in str(exc.value)
    args = ["design", "cam", "--target", target, "--spring-rate", 1e5]
    for k, v in kw.items():
        args += [f"--{k.replace('_', '-')}", v]
    p = _cli(*args)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and needle in p.stderr, p.stderr


def test_designing_for_the_vs_joint_curve_gives_back_its_circular_groove():
    """The lift is unique given k and the preload: synthesising the VS-Joint's own torque
    curve returns its cam f = rho - sqrt(rho^2 - (R phi)^2), a path of curvature 1/rho."""
    from varistiff.identification.cam_design import path_curvature

    el = vs.joint("vs_joint").element
    p = el.params()
    s0 = el.sigma_range[0]
    phi = np.linspace(0.0, el.phi_max, 41)
    d = design_cam({"phi": phi, "tau": el.torque(phi, s0)}, p["k"], s0, travel=0.1,
                   cam_radius=p["radius"])
    circ = p["rho"] - np.sqrt(p["rho"] ** 2 - (p["radius"] * d.phi) ** 2)
    assert np.max(np.abs(d.lift - circ)) < 1e-4 * circ[-1]
    kappa = path_curvature(el, np.linspace(0.0, el.phi_max, 50), p["radius"])
    assert np.allclose(kappa, 1.0 / p["rho"], rtol=1e-9)
    assert d.min_convex_radius == float("inf")


@pytest.mark.parametrize("tau_n,k_lo,k_hi", [(10.0, 100.0, 600.0), (5.0, 50.0, 200.0),
                                             (20.0, 150.0, 2000.0)])
def test_stiffness_range_design_round_trip_through_the_core_preset_solver(tmp_path, tau_n,
                                                                          k_lo, k_hi):
    from varistiff.identification.stiffness_design import _layout
    from varistiff.model.presets import stiffness_range

    target = tmp_path / "range.csv"
    pd.DataFrame({"tau": [tau_n], "k_min": [k_lo], "k_max": [k_hi]}).to_csv(target, index=False)
    d = design_cam(target, 1e5, travel=0.5)
    lo, hi = stiffness_range(d.element, tau_n)  # the core's own scan + Brent
    assert lo == pytest.approx(k_lo, rel=0.01) and hi == pytest.approx(k_hi, rel=0.01)
    c = d.target["c2"]
    # the least travel among quadratic cams: either neighbour needs more
    for f in (0.98, 1.02):
        try:
            assert _layout(1e5, f * c, tau_n, k_lo, k_hi)[3] >= d.travel_used
        except ValueError:  # beyond c_max: no solution at all
            assert f > 1
    out = tmp_path / "range.toml"
    p = _cli("design", "cam", "--target", target, "--spring-rate", 1e5, "--travel", 0.5,
             "--out", out)
    assert p.returncode == 0, p.stderr
    j = vs.Joint.from_file(out)
    assert j.element.params()["profile"] == "polynomial"
    assert stiffness_range(j, tau_n)[1] == pytest.approx(k_hi, rel=0.01)


@pytest.mark.parametrize(
    "rows,args,needle",
    [
        ({"tau": [10.0], "k_min": [100.0], "k_max": [600.0]}, [], "travel"),
        ({"tau": [10.0], "k_min": [600.0], "k_max": [100.0]}, ["--travel", 1], "k_max"),
        ({"tau": [10.0, 5.0], "k_min": [1.0, 1.0], "k_max": [2.0, 2.0]}, [], "one row"),
        ({"tau": [10.0], "k_min": [100.0], "k_max": [600.0]}, ["--preload", 0.01],
         "does not apply"),
    ],
)
def test_bad_stiffness_range_target_exit_2(tmp_path, rows, args, needle):
    target = tmp_path / "r.csv"
    pd.DataFrame(rows).to_csv(target, index=False)
    p = _cli("design", "cam", "--target", target, "--spring-rate", 1e5, *args)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and needle in p.stderr, p.stderr
    with pytest.raises(vs.VaristiffError):
        kw = {"preload": 0.01} if "--preload" in args else {}
        travel = float(args[1]) if args[:1] == ["--travel"] else 0.03
        design_cam(target, 1e5, travel=travel, **kw)

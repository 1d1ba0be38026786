"""The observer's options from the front ends (docs/safety.md): per-joint thresholds, the
band-pass on the residual, streaming with the observer, and a wall contact on a robot's
link."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pytest
import varistiff as vs
from scipy import signal
from varistiff.errors import ParameterError
from varistiff.sim import long_run
from varistiff.studies import robot_robustness as RR

IMPACT_T, WIDTH = 0.3, 0.02


def _run(**kw):
    arm = vs.robot("planar_2r")
    args = dict(reference="hold", q0=[0.3, -0.2], impact=(2, 20.0, WIDTH),
                impact_time=IMPACT_T, duration=0.5, model="reduced")  # fmt: skip
    args.update(kw)
    return vs.simulate(arm, "pd", **args)


def test_per_joint_thresholds_reach_the_detector():
    # joint 1 never detects; joint 2 detects where its own threshold is first crossed
    low = _run(observer=vs.Observer(threshold=[1e9, 1.0]))
    high = _run(observer=vs.Observer(threshold=[1e9, 4.0]))
    for res, thr in ((low, 1.0), (high, 4.0)):
        c = res.params["collision"]
        assert c["threshold"] == [1e9, thr] and c["detected"] and c["joint"] == 2, c
        t, r = np.asarray(res["t"]), np.abs(np.asarray(res["r_2"]))
        k = int(np.argmin(np.abs(t - c["t_detect"])))
        assert r[k] > thr and np.all(r[:k] <= thr), (thr, r[k])
    assert high.params["collision"]["t_detect"] > low.params["collision"]["t_detect"]
    # one number is one per joint
    one = _run(observer=vs.Observer(threshold=2.0)).params["collision"]
    assert one["threshold"] == [2.0, 2.0]
    with pytest.raises(ParameterError, match="2 joints"):
        _run(observer=vs.Observer(threshold=[1.0, 2.0, 3.0]))
    for bad in ([1.0, 0.0], [1.0, float("nan")], []):
        with pytest.raises(ParameterError, match="threshold"):
            vs.Observer(threshold=bad)


def test_the_band_pass_is_the_documented_first_order_filter_on_the_residual():
    band = (2.0, 40.0)
    plain = _run(observer=vs.Observer(threshold=1e9))
    res = _run(observer=vs.Observer(threshold=1e9, band=band))
    assert "r_bp_1" not in plain and res.params["collision"]["band"] == band
    # the raw residual and the run are the band's own; only the detector's input changes
    for name in plain.names:
        assert np.array_equal(plain[name], res[name]), name
    # Tustin of s/(s + w_low) then w_high/(s + w_high) at the control rate, from rest
    fs = 1.0 / float(np.diff(res["t"])[0])
    hp = signal.bilinear([1.0, 0.0], [1.0, 2 * math.pi * band[0]], fs)
    lp = signal.bilinear([2 * math.pi * band[1]], [1.0, 2 * math.pi * band[1]], fs)
    for i in (1, 2):
        r = np.asarray(res[f"r_{i}"])
        want = signal.lfilter(*lp, signal.lfilter(*hp, r))
        err = np.max(np.abs(want - np.asarray(res[f"r_bp_{i}"])))
        assert err < 1e-9 * max(1.0, np.max(np.abs(r))), (i, err)
    # auto thresholds are calibrated on the band-passed residual: with noisy sensors
    # they differ from the raw residual's
    noise = vs.SensorNoise(q_std=1e-4, theta_std=1e-4, dq_std=5e-3, dtheta_std=5e-3, seed=3)
    a = _run(observer=vs.Observer(), noise=noise).params["collision"]["threshold"]
    b = _run(observer=vs.Observer(band=(5.0, 100.0)), noise=noise).params["collision"]
    assert min(a) > 0.05 and a != b["threshold"], (a, b)
    for bad in ((-1.0, 10.0), (5.0, 5.0), (math.inf, math.inf), (1.0,), "x"):
        with pytest.raises(ParameterError, match="band"):
            vs.Observer(band=bad)


def test_the_high_pass_separates_an_impact_from_the_model_error_of_a_move(tmp_path):
    # planar_2r under gravity, its links 20 % heavier than the observer's model: during a
    # 0.5 s move the residual shows the model error (inertia and gravity, slow against an
    # impact); a 5 Hz high-pass lowers its peak relative to a 5 N m, 20 ms impact's
    arm = vs.robot("planar_2r")
    plant = vs.Robot(RR.scaled_urdf(arm.urdf, (1.2, 1.2), tmp_path / "p.urdf"), joints=arm.joints)
    kw = dict(model="reduced", controller_robot=arm, preset=1.0, q0=[0.0, 0.0], q1=[0.6, 0.6],
              reference="step", t0=0.2, move_duration=0.5, duration=1.2,
              observer=vs.Observer(threshold=1e9, band=(5.0, math.inf)))  # fmt: skip
    free = vs.simulate(plant, "pd", **kw)
    hit = vs.simulate(plant, "pd", impact=(2, 5.0, WIDTH), impact_time=0.55, **kw)

    def ratio(col):
        impact = np.max(np.abs(np.asarray(hit[col]) - np.asarray(free[col])))
        return np.max(np.abs(free[col])) / impact

    raw, band = ratio("r_2"), ratio("r_bp_2")
    assert raw > 1.5, raw  # the raw model error is larger than the impact's residual
    assert band < 0.75 * raw, (raw, band)


def test_an_observer_run_streams_its_residual_and_detection(tmp_path, monkeypatch):
    monkeypatch.setattr(long_run, "STREAM_SEGMENT", 64)
    obs = vs.Observer(threshold=[1.5, 1.5], band=(1.0, math.inf))
    whole = _run(observer=obs, reaction="stiffness")
    segments = []
    part = _run(observer=obs, reaction="stiffness", stream=lambda s: segments.append(dict(s)))
    assert len(segments) == math.ceil(len(whole["t"]) / 64)
    for name in ("t", "q_2", "r_1", "r_2", "tau_ext_2", "r_bp_2"):
        got = np.concatenate([np.asarray(s[name]) for s in segments])
        assert np.array_equal(got, np.asarray(whole[name])), name
    assert part.params["collision"] == whole.params["collision"]
    assert whole.params["collision"]["detected"]
    # to a file: the observer's columns after the robot's, the same numbers
    path = tmp_path / "log.csv"
    _run(observer=obs, reaction="stiffness", stream=path)
    with open(path) as f:
        rows = list(csv.reader(f))
    head = rows[0]
    assert head[-6:] == ["r_1", "tau_ext_1", "r_bp_1", "r_2", "tau_ext_2", "r_bp_2"]
    col = np.array([float(r[head.index("r_2")]) for r in rows[1:]])
    assert np.array_equal(col, np.asarray(whole["r_2"]))


def test_a_wall_on_a_robot_link_is_a_clamping_contact_the_observer_detects():
    # planar_2r moves joint 1 to 0.35 rad through a wall at 0.25 rad (docs/safety.md)
    wall = vs.Wall(q_wall=0.25, stiffness=5e3)
    kw = dict(reference="step", q0=[0.0, 0.0], q1=[0.35, 0.0], t0=0.1, move_duration=0.3,
              duration=0.8, model="reduced", disturbance={1: wall}, impact=None)  # fmt: skip
    res = _run(observer=vs.Observer(threshold=3.0), **kw)
    q, ext = np.asarray(res["q_1"]), np.asarray(res["tau_ext_1"])
    assert np.max(q) < 0.30 and abs(q[-1] - 0.25) < 0.02  # stopped short of 0.35 rad
    inside = q > 0.25
    # the wall pushes back inside it (it never pulls), nothing outside
    assert np.all(ext[inside] <= 0.0) and np.all(ext[~inside] == 0.0)
    assert np.mean(ext[inside] < 0.0) > 0.9 and np.min(ext) < -50.0
    c = res.params["collision"]
    t0 = float(np.asarray(res["t"])[np.argmax(inside)])
    assert c["contact_start"] == pytest.approx(t0)
    assert c["detected"] and c["joint"] == 1 and c["sign"] == -1.0 and 0 <= c["delay"] < 0.01
    # softening cuts the steady clamping torque
    soft = _run(observer=vs.Observer(threshold=3.0), reaction="stiffness", **kw)
    late = np.asarray(res["t"]) > 0.6
    assert np.max(np.abs(soft["tau_1"])[late]) < 0.5 * np.max(np.abs(res["tau_1"])[late])
    with pytest.raises(ParameterError, match="both"):
        _run(disturbance={2: wall})
    with pytest.raises(ParameterError, match="disturbance"):
        _run(disturbance={3: wall}, impact=None)
    with pytest.raises(ParameterError, match="disturbance"):
        _run(disturbance={1: 5.0}, impact=None)


def test_cli_per_joint_threshold_band_and_stream(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "varistiff.cli", "simulate", "--robot", "planar_2r",
         "--controller", "pd", "--reference", "hold", "--duration", "0.8", "--no-plot",
         "--out", str(tmp_path / "o"), "--impact", "2:20:0.02", "--observer",
         "--threshold", "1e9,2", "--band", "0.5:inf", "--stream"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    with open(tmp_path / "o" / "trajectory.csv") as f:
        header = next(csv.reader(f))
    assert "r_bp_2" in header and "tau_ext_2" in header
    c = json.loads((tmp_path / "o" / "summary.json").read_text())["collision"]
    assert c["threshold"] == [1e9, 2.0] and c["band"][0] == 0.5
    assert c["detected"] and c["joint"] == 2 and 0 <= c["delay"] <= 0.01


def test_cli_wall_is_a_clamping_contact_the_observer_detects(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "varistiff.cli", "simulate", "--robot", "planar_2r",
         "--controller", "pd", "--q1", "0.35,0", "--duration", "1.2", "--no-plot",
         "--out", str(tmp_path / "w"), "--wall", "1:0.25:5e3", "--observer", "--threshold",
         "3"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    summary = json.loads((tmp_path / "w" / "summary.json").read_text())
    assert summary["parameters"]["disturbance"]["1"]["q_wall"] == 0.25
    c = summary["collision"]
    # the move (0.5 s from t = 0.5 s) reaches 0.25 rad after its middle
    assert 0.75 < c["contact_start"] < 1.0 and c["joint"] == 1 and c["sign"] == -1.0
    assert 0 <= c["delay"] < 0.01

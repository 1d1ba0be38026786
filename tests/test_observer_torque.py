"""The collision observer fed by a simulated joint-torque sensor (``Observer(torque=
"sensor")``, ``--observer-torque sensor``; docs/safety.md) against tau_J from the measured
deflection: with an exact model both give the same residual; with the plant's spring 10 %
stiffer than the observer's model, the sensor's residual still tracks tau_ext through the
first-order lag while the deflection's carries the element error. Front ends without the
plant's true state refuse the sensor."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import varistiff as vs
from varistiff.errors import ParameterError
from varistiff.model.joints import Joint
from varistiff.model.model_errors import scaled_element

IMPACT_T, WIDTH, GAIN = 0.3, 0.02, 50.0


def _lag(t, u, k):
    """dr/dt = k (u - r), r(0) = 0, exactly for u linear between samples."""
    r = np.zeros_like(u)
    for i in range(1, len(t)):
        h = t[i] - t[i - 1]
        a = np.exp(-k * h)
        slope = (u[i] - u[i - 1]) / h
        r[i] = a * r[i - 1] + u[i] - a * u[i - 1] - slope * (1 - a) / k
    return r


def _stiffer(arm, factor):
    joints = []
    for j in arm.joints:
        i = j.inertias
        joints.append(Joint(scaled_element(j.element, factor), j_theta=i["J_theta"],
                            j_q=i["J_q"], j_c=i["J_c"], j_r=i["J_r"], j_sigma=i["J_sigma"],
                            gear_ratio=i["gear_ratio"], tau_theta_max=i["tau_theta_max"],
                            name=f"{j.name}-stiffer"))  # fmt: skip
    return vs.Robot(arm.urdf, joints=joints)


def _run(plant, model, torque):
    return vs.simulate(plant, "pd", controller_robot=model, reference="step", q0=[0.3, -0.2],
                       q1=[0.0, 0.1], t0=0.05, move_duration=0.4, impact=(2, 20.0, WIDTH),
                       impact_time=IMPACT_T, duration=0.5, model="reduced",
                       observer=vs.Observer(gain=GAIN, threshold=1e9, torque=torque))  # fmt: skip


def _lag_error(res):
    t = np.asarray(res["t"])
    worst = 0.0
    for i in (1, 2):
        want = _lag(t, np.asarray(res[f"tau_ext_{i}"]), GAIN)
        worst = max(worst, float(np.max(np.abs(np.asarray(res[f"r_{i}"]) - want))))
    return worst


def test_sensor_and_deflection_agree_on_the_exact_model():
    arm = vs.robot("planar_2r")
    d, s = _run(arm, arm, "deflection"), _run(arm, arm, "sensor")
    assert s.params["collision"]["torque"] == "sensor"
    for i in (1, 2):
        np.testing.assert_allclose(s[f"r_{i}"], d[f"r_{i}"], rtol=0, atol=1e-9)
    assert _lag_error(s) < 0.01 * 20.0


def test_the_sensor_takes_the_element_error_out_of_the_residual():
    arm = vs.robot("planar_2r")
    plant = _stiffer(arm, 1.1)
    e_d = _lag_error(_run(plant, arm, "deflection"))
    e_s = _lag_error(_run(plant, arm, "sensor"))
    # measured: the deflection path's error is the element's 10 % of the spring torque
    assert e_s < 0.01 * 20.0, e_s
    assert e_d > 10 * e_s, (e_d, e_s)


def test_bad_or_unsupported_torque_sources_are_parameter_errors():
    with pytest.raises(ParameterError, match="torque"):
        vs.Observer(torque="strain")
    with pytest.raises(ParameterError, match="torque"):
        vs.Observer(torque=None)


def test_cli_observer_torque_sensor_runs_and_bad_values_exit_2(tmp_path):
    base = [sys.executable, "-m", "varistiff.cli", "simulate", "--robot", "planar_2r",
            "--controller", "pd", "--reference", "hold", "--duration", "0.8",
            "--impact", "2:20:0.02", "--no-plot"]  # fmt: skip
    ok = subprocess.run([*base, "--out", str(tmp_path / "a"), "--observer",
                         "--observer-torque", "sensor"], capture_output=True, text=True,
                        timeout=120)  # fmt: skip
    assert ok.returncode == 0, ok.stderr
    c = json.loads((tmp_path / "a" / "summary.json").read_text())["collision"]
    assert c["torque"] == "sensor" and c["detected"] and c["joint"] == 2
    for extra in (["--observer", "--observer-torque", "strain"], ["--observer-torque", "sensor"]):
        out = subprocess.run([*base, "--out", str(tmp_path / "b"), *extra],
                             capture_output=True, text=True, timeout=120)  # fmt: skip
        assert out.returncode == 2, out.stderr
        assert len(out.stderr.strip().splitlines()) == 1 and "observer" in out.stderr


def test_the_mujoco_front_ends_refuse_the_sensor():
    from varistiff.mujoco import export_mjcf

    sensor = vs.Observer(threshold=1.0, torque="sensor")
    with pytest.raises(ParameterError, match="MuJoCo plugin") as e:
        export_mjcf("planar_2r", controller="pd", observer=sensor)
    assert e.value.parameter == "observer.torque"
    from varistiff.mujoco import contact

    for run in (contact.run_case, contact.calibrate):
        with pytest.raises(ParameterError, match="MuJoCo plugin"):
            run("pd", 0.5, observer=sensor)
    # the default still goes through (the stepping API takes the sensor: the caller gives
    # the measured torques, tests/test_stepping_observer.py)
    plain = vs.Observer(threshold=1.0)
    assert "observer_gain" in export_mjcf("planar_2r", controller="pd", observer=plain)

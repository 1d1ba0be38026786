"""The collision observer inside the MuJoCo plugin against real contacts (docs/safety.md,
"In MuJoCo"; issue 30, part 6).

planar_2r swings its first joint into a fixed box (varistiff.mujoco.contact). The plugin's
momentum observer sees only what a robot measures: link q and dq, the spring torque from
the measured deflection through the element, and the URDF model's M(q), C and g(q). The
ground truth is MuJoCo's: the first physics step with a normal force on the box, and the
external joint torque J' f of the contacts (``qfrc_constraint``; the exported model has no
joint limits, equalities or passive forces, so it holds the contacts only).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import varistiff as vs

from tests.test_mujoco_plugin import _own_directory, plugin  # noqa: F401 (fixtures)

mujoco = pytest.importorskip("mujoco")

K = 50.0  # observer gain K_O (1/s)
T = 1e-3  # control period (s)
DT = 1e-4  # MuJoCo's step (s)
DURATION = 1.5  # the box is hit at 0.72 s; the last 0.5 s push on it


def _lag(tau_fine: np.ndarray, gain: float) -> np.ndarray:
    """tau_fine (row i: at the end of physics step i, held over the next; zero over the
    first) through 1/(1 + s/gain), exactly, at every control instant from t = 0."""
    a = 1.0 - math.exp(-gain * DT)
    y, held, out = np.zeros(tau_fine.shape[1]), np.zeros(tau_fine.shape[1]), []
    out.append(y.copy())
    for i, f in enumerate(tau_fine):
        y = y + a * (held - y)
        held = f
        if (i + 1) % round(T / DT) == 0:
            out.append(y.copy())
    return np.array(out)


@pytest.fixture(scope="module")
def hit(plugin):  # noqa: F811
    """State feedback at the stiffest preset into the box, the observer's threshold
    calibrated ("auto": the same run without the box, the core's rule)."""
    from varistiff.mujoco.contact import run_case

    return run_case(
        "state-feedback",
        1.0,
        "qa_joint",
        duration=DURATION,
        observer=vs.Observer(gain=K, threshold="auto"),
        record=True,
    )


def test_observer_detects_the_box_within_two_control_periods_of_the_first_contact(hit):
    """Detected on joint 1 with the sign of a box that stops the swing (tau_ext < 0
    against dq > 0), never before MuJoCo's first contact and at most 2 control periods
    (2 ms) after it: measured 0.5 ms. The auto thresholds are the rule's floor (0.05 N m):
    without the box the residual stays at 2e-5 N m, the model being MuJoCo's."""
    case, _ = hit
    c = case.collision
    assert c["threshold_rule"] == "auto" and min(c["threshold"]) >= 0.05, c
    assert c["detected"] and c["joint"] == 1 and c["sign"] == -1.0, c
    assert 0.7 < case.first_contact < 0.75, case.first_contact
    assert c["contact_start"] == case.first_contact
    assert 0.0 <= c["delay"] <= 2 * T + 1e-12, c["delay"]


def test_observer_residual_is_mujocos_contact_torque_through_the_lag_of_gain_k(hit):
    """On an exact model r = tau_ext / (1 + s/K_O) (rigid/momentum.rs). The observer
    integrates at the control period T (trapezoid, implicit in r) from the exact momentum,
    so its error against the exact lag of the true J' f is the trapezoid's on the lagged
    signal: per step at most T^2/8 of the variation of y' = K (tau - y), which sums to
    T^2/8 * 2K * TV(tau), and reaches r through K s/(s + K) with a gain up to K: at most
    (K T)^2/4 * TV(tau_ext). The tolerance is twice that (the margin covers the same
    rule's error on b = tau_J + C' dq - g, which K does not set, and MuJoCo's RK4), plus
    the residual's level before the contact (the model error, 2e-5 N m). Measured 0.043
    N m on joint 1 against a tolerance of 0.16 N m; lags of gain K/2 and 2K miss by 7.7
    and 8.8 N m, more than 5 tolerances: the test sees the gain."""
    case, s = hit
    r, tau_fine = s["r"], s["tau_ext_fine"]
    first = round(case.first_contact / T)  # the control instant at or after the contact
    assert np.abs(tau_fine).max() > 20.0  # the box pushes back hard (49 N m on joint 1)
    tv = np.abs(np.diff(tau_fine, axis=0)).sum(axis=0) + np.abs(tau_fine[0])
    floor = np.abs(r[: first - 1]).max(axis=0)
    tol = 2 * (K * T) ** 2 / 4 * tv + floor
    err = np.abs(r - _lag(tau_fine, K)).max(axis=0)
    assert np.all(err <= tol), (err, tol)
    for wrong in (0.5 * K, 2.0 * K):
        miss = np.abs(r - _lag(tau_fine, wrong)).max(axis=0)
        assert np.all(miss > 5 * tol), (wrong, miss, tol)
    # the summary reports the same comparison
    assert np.allclose(case.collision["residual_error"], err, rtol=1e-9, atol=1e-12)


def test_arm7_detects_the_box_and_its_residual_is_the_lagged_contact_torque(plugin):  # noqa: F811
    """arm7 (7 joints in 3-D, vs_joint): its base joint sweeps the bent wrist into a box.
    Detected at the floor threshold (0.05 N m; without the box the residual stays under
    5e-6 N m) within 2 control periods of the first contact (measured 0.8 ms), with the
    base joint's residual opposing its motion; on every joint the residual is the exact
    lag of MuJoCo's J' f within the tolerance above (measured at most 0.35 of it)."""
    from varistiff.mujoco.contact import run_case

    case, s = run_case(
        "state-feedback",
        1.0,
        robot_name="arm7",
        duration=1.05,
        observer=vs.Observer(gain=K, threshold=0.05),
        record=True,
    )
    c = case.collision
    assert c["detected"] and 0.0 <= c["delay"] <= 2 * T + 1e-12, c
    k = round(c["t_detect"] / T)
    assert s["r"][k, 0] < 0.0  # the box stops the base joint's sweep (dq_1 > 0)
    r, tau_fine = s["r"], s["tau_ext_fine"]
    first = round(case.first_contact / T)
    tv = np.abs(np.diff(tau_fine, axis=0)).sum(axis=0) + np.abs(tau_fine[0])
    tol = 2 * (K * T) ** 2 / 4 * tv + np.abs(r[: first - 1]).max(axis=0)
    err = np.abs(r - _lag(tau_fine, K)).max(axis=0)
    assert np.all(err <= tol), (err, tol)
    assert np.abs(tau_fine[:, :5]).max(axis=0).min() > 5.0  # five joints feel the box


@pytest.mark.parametrize("controller", ["state-feedback", "pd"])
def test_no_detection_without_the_box(plugin, controller):  # noqa: F811
    """The same swing without the box at the rule's floor threshold, 0.05 N m: no
    detection (measured max |r| 2e-5 N m under state feedback, 6e-5 N m under PD)."""
    from varistiff.mujoco.contact import run_case

    case, s = run_case(
        controller,
        1.0,
        "qa_joint",
        duration=DURATION,
        observer=vs.Observer(gain=K, threshold=0.05),
        box=False,
        record=True,
    )
    assert math.isnan(case.first_contact) and not s["tau_ext_fine"].any()
    assert not case.collision["detected"], case.collision
    assert case.collision["delay"] is None
    assert np.abs(s["r"]).max() < 0.05
    assert s["q"][-1, 0] > 0.55  # the arm did swing to 0.6 rad


def test_float_reaction_commands_gravity_only_and_lets_go_of_the_box(plugin, hit):  # noqa: F811
    """reaction="float" at a 2 N m threshold: the detection is where the lag of MuJoCo's
    J' f first crosses 2 N m (within one control period); from the next control step
    the motor command is g(q), MuJoCo's own gravity at the measured q (to 1e-9 N m), and
    the arm no longer pushes on the box (mean force over the last 0.5 s: 0 N against
    18.6 N without a reaction)."""
    from varistiff.mujoco.contact import model_xml, run_case

    case, s = run_case(
        "state-feedback",
        1.0,
        "qa_joint",
        duration=DURATION,
        observer=vs.Observer(gain=K, threshold=2.0),
        reaction="float",
        record=True,
    )
    c = case.collision
    assert c["detected"] and c["reaction"] == "float"
    lagged = _lag(s["tau_ext_fine"], K)
    cross = s["t"][np.nonzero(np.abs(lagged).max(axis=1) > 2.0)[0][0]]
    assert abs(c["t_detect"] - cross) <= T + 1e-12, (c["t_detect"], cross)
    # MuJoCo's gravity at each measured q after the detection (at rest: qfrc_bias = g)
    m = mujoco.MjModel.from_xml_string(model_xml("none", 1.0, "qa_joint", box=False))
    d = mujoco.MjData(m)
    after = np.nonzero(s["t"] > c["t_detect"] + 1e-9)[0]
    assert after.size > 100
    for k in after[::25]:
        d.qpos[:] = s["q"][k]
        d.qvel[:] = 0.0
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        g = np.zeros(m.nv)
        mujoco.mj_rne(m, d, 0, g)
        assert np.allclose(s["tau_theta"][k], g, rtol=0, atol=1e-9), (k, s["tau_theta"][k], g)
    held, _ = hit
    assert held.pushing_force > 10.0
    assert case.pushing_force < 0.05 * held.pushing_force, (case.pushing_force, held)


def test_retract_reaction_holds_the_reference_back_along_the_residual(plugin, hit):  # noqa: F811
    """reaction="retract" (state feedback, 2 N m): from the control step after the
    detection the reference is held at q + 0.1 rad r_filtered / max abs(r_filtered), from
    the q and residual at the detection (the core's rule), away from the box: the arm
    settles there (measured 8e-4 rad off after 0.8 s) and no longer pushes on it (0 N
    against 18.6 N without a reaction)."""
    from varistiff.mujoco.contact import run_case

    case, s = run_case(
        "state-feedback",
        1.0,
        "qa_joint",
        duration=DURATION,
        observer=vs.Observer(gain=K, threshold=2.0),
        reaction="retract",
        record=True,
    )
    c = case.collision
    assert c["detected"] and c["reaction"] == "retract"
    k = round(c["t_detect"] / T)
    rf = s["r_filtered"][k]
    target = s["q"][k] + 0.1 * rf / np.abs(rf).max()
    assert target[0] < s["q"][k][0] - 0.05  # back, away from the box (it stopped q_1 > 0)
    assert np.abs(s["q"][-1] - target).max() < 2e-3, (s["q"][-1], target)
    held, _ = hit
    assert case.pushing_force < 0.05 * held.pushing_force, (case.pushing_force, held)


def test_cli_contact_observer_reports_the_detection(plugin, capsys):  # noqa: F811
    """``varistiff mujoco contact --observer``: every case's collision in the JSON, each
    detected within 2 ms of MuJoCo's first contact."""
    import json

    from varistiff.cli import main

    argv = ["mujoco", "contact", "--presets", "1", "--duration", "1.05", "--observer"]
    assert main([*argv, "--reaction", "stiffness", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["observer"]["gain"] == 50.0 and report["reaction"] == "stiffness"
    assert [c["controller"] for c in report["cases"]] == ["pd", "state-feedback", "modal"]
    for case in report["cases"]:
        c = case["collision"]
        assert c["detected"] and c["threshold_rule"] == "auto", c
        assert 0.0 <= c["delay"] <= 2e-3, c


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["--observer", "--observer-gain", "0"], "gain"),
        (["--observer", "--threshold", "nan"], "threshold"),
        (["--observer", "--threshold", "1,2,3"], "threshold"),
        (["--observer", "--band", "5"], "--band"),
        (["--threshold", "1"], "--observer"),
        (["--observer", "--reaction", "fly"], "--reaction"),
    ],
)
def test_cli_contact_bad_observer_options_exit_2_with_one_line(argv, option, capsys):
    from varistiff.cli import main

    assert main(["mujoco", "contact", *argv]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and option in err, err


def _with_config(xml: str, key: str, value: str) -> str:
    """The MJCF with plugin attribute ``key`` set to ``value`` (added when absent)."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(xml)
    instance = root.find("extension/plugin/instance")
    assert instance is not None
    found = [c for c in instance.findall("config") if c.get("key") == key]
    if found:
        found[0].set("value", value)
    else:
        ET.SubElement(instance, "config", {"key": key, "value": value})
    return ET.tostring(root, encoding="unicode")


def test_plugin_rejects_bad_observer_attributes(plugin):  # noqa: F811
    """A bad observer attribute fails at load with MuJoCo's error naming it, never a
    crash; so does an observer attribute without observer_gain."""
    from varistiff.mujoco import export_mjcf

    xml = export_mjcf("planar_2r", controller="pd", observer=vs.Observer(gain=K, threshold=1.0))
    mujoco.MjModel.from_xml_string(xml)  # the good one loads
    for key, bad in [
        ("observer_gain", "-1"),
        ("observer_gain", "nan"),
        ("observer_threshold", "0"),
        ("observer_threshold", "1 2 3"),
        ("observer_band", "5"),
        ("observer_band", "10 5"),
        ("reaction", "fly"),
        ("retract_distance", "0.1"),  # without reaction retract
    ]:
        with pytest.raises(ValueError, match=key):
            mujoco.MjModel.from_xml_string(_with_config(xml, key, bad))
    retract = _with_config(xml, "reaction", "retract")
    mujoco.MjModel.from_xml_string(_with_config(retract, "retract_distance", "0.2"))
    with pytest.raises(ValueError, match="retract_distance"):
        mujoco.MjModel.from_xml_string(_with_config(retract, "retract_distance", "-1"))
    with pytest.raises(ValueError, match="needs a controller"):
        mujoco.MjModel.from_xml_string(_with_config(retract, "controller", "none"))
    plain = export_mjcf("planar_2r", controller="pd")
    with pytest.raises(ValueError, match="observer_gain"):
        mujoco.MjModel.from_xml_string(_with_config(plain, "reaction", "float"))

"""simulate / simulate_batch / the simulate CLI: results, export, batch determinism,
Python-callable controllers and typed errors."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pandas as pd
import pytest
import varistiff as vs
from varistiff.results.joint import COLUMNS

from .conftest import run_cli

STEP = vs.Step(0.0, 0.3, 0.2, 0.5)


def test_result_has_every_named_signal_and_exports_them(tmp_path):
    r = vs.simulate("qa_joint", reference=STEP, duration=1.0)
    assert r.completed and r.n_samples == 1001
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and tuple(df.columns) == COLUMNS
    path = r.to_csv(tmp_path / "t.csv")
    header = path.read_text().splitlines()[0].split(",")
    assert tuple(header) == COLUMNS
    back = pd.read_csv(path)
    np.testing.assert_allclose(back["q"], r.q, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r.phi, r.theta - r.q, atol=1e-12)


def test_batch_equals_sequential_bit_for_bit():
    cases = [
        dict(
            joint=name,
            preset=p,
            reference=STEP,
            duration=0.6,
            controller=c,
            noise=vs.SensorNoise(theta_std=1e-4, seed=7),
        )
        for name in ("vs_joint", "qa_joint")
        for p in (0.1, 1.0)
        for c in ("state-feedback", "pd")
    ]
    batch = vs.simulate_batch(cases)
    for case, rb in zip(cases, batch, strict=True):
        case = dict(case)
        rs = vs.simulate(case.pop("joint"), case.pop("controller"), **case)
        for c in COLUMNS:
            assert np.array_equal(rs[c], rb[c]), c


def test_python_callable_controller_matches_builtin_open_loop():
    def zero(meas, ref):
        assert set(meas) >= {"t", "theta", "q", "dtheta", "dq", "sigma"}
        return 0.0

    init = vs.InitialState(theta=0.05)
    a = vs.simulate("vs_joint", zero, duration=0.3, initial=init)
    b = vs.simulate("vs_joint", "none", duration=0.3, initial=init)
    np.testing.assert_array_equal(a.q, b.q)


def test_python_controller_exception_propagates():
    def bad(meas, ref):
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        vs.simulate("vs_joint", bad, duration=0.1)


@pytest.mark.parametrize(
    "kwargs, parameter",
    [
        (dict(physics_rate=0.0), "physics_rate"),
        (dict(physics_rate=12500.0), "control_dt"),
        (dict(duration=-1.0), "duration"),
        (dict(reference=vs.Step(0.0, math.nan, 0.0, 0.5)), "reference q1"),
        (dict(preset=1.5), "preset"),
    ],
)
def test_bad_simulation_input_is_a_typed_error(kwargs, parameter):
    with pytest.raises(vs.ParameterError) as info:
        vs.simulate("vs_joint", **kwargs)
    assert info.value.parameter == parameter, str(info.value)


def test_fixed_gains_damp_worse_away_from_their_design_stiffness():
    def residual(controller):
        r = vs.simulate(
            "vs_joint",
            controller,
            preset=0.1,
            reference=STEP,
            duration=3.0,
            initial=vs.InitialState(theta=0.1),
        )
        return float(np.std(r.q[r.t > 2.0] - r.q_d[r.t > 2.0]))

    assert residual("fixed-gain") > 10 * residual("state-feedback")


def test_cli_simulate_writes_trajectory_summary_and_plots(tmp_path):
    out = run_cli(
        "simulate",
        "--joint",
        "vs_joint",
        "--preset",
        "0.1",
        "--reference",
        "step",
        "--duration",
        "2",
        "--controller",
        "pd",
        "--out",
        str(tmp_path),
    )
    assert out.returncode == 0, out.stderr
    header = (tmp_path / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert tuple(header) == COLUMNS
    summary = json.loads((tmp_path / "summary.json").read_text())
    params = summary["parameters"]
    for key in ("J_theta", "J_q", "control_rate", "physics_rate", "controller", "joint"):
        assert key in params
    assert "settling_time" in summary["metrics"]
    assert (tmp_path / "trajectory.png").stat().st_size > 1000


@pytest.mark.parametrize(
    "args",
    [
        ("--duration", "-1"),
        ("--physics-rate", "12500"),
        ("--preset", "2"),
        ("--duration", "nan"),
        ("--joint", "nope"),
    ],
)
def test_cli_simulate_bad_input_exits_2_with_one_line(tmp_path, args):
    base = {"--joint": "vs_joint", "--duration": "1", "--out": str(tmp_path)}
    for k, v in zip(args[::2], args[1::2], strict=True):
        base[k] = v
    argv = [x for kv in base.items() for x in kv]
    out = run_cli("simulate", *argv)
    assert out.returncode == 2, out.stdout
    assert len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert "Traceback" not in out.stderr


def test_diverging_run_raises_with_the_partial_result():
    def destabilising(meas, ref):
        return 5000.0 * meas["theta"] + 200.0 * meas["dtheta"]  # positive feedback

    with pytest.raises(vs.SimulationError) as info:
        vs.simulate("sea", destabilising, duration=5.0, initial=vs.InitialState(theta=0.01))
    part = info.value.partial
    assert part is not None and 0 < part.n_samples < 5001
    assert not part.completed and "t =" in str(info.value)
    assert np.all(np.isfinite(part.q))


def _named_state(message: str) -> tuple[float, float, dict[str, list[float]]]:
    """The stop's time, the named state's time and its values from a divergence message."""
    m = re.search(r"stopped at t = (\S+) s: .*; state at t = (\S+) s: (.*)$", message)
    assert m, message
    values = {}
    for name, text in re.findall(r"(theta|q|dtheta|dq) = \[?([^\]a-z]*?)\]? rad", m[3]):
        values[name] = [float(x) for x in text.split(",")]
    return float(m[1]), float(m[2]), values


def test_an_adaptive_divergence_names_the_time_and_the_state():
    """Issue 31: a failed adaptive run names the time and the state it stopped at (theta,
    q, dtheta, dq; per joint for a robot), the last good step, from the log's last tick on
    and within the bounds the check enforces."""
    def destabilising(meas, ref):
        return 5000.0 * meas["theta"] + 200.0 * meas["dtheta"]  # positive feedback

    with pytest.raises(vs.SimulationError) as info:
        vs.simulate("sea", destabilising, duration=5.0, integrator="adaptive",
                    initial=vs.InitialState(theta=0.01))  # fmt: skip
    robot = vs.simulate(vs.robot("planar_2r"), "none", duration=1.0, integrator="adaptive",
                        impact=(2, 1e7, 0.01))  # fmt: skip
    for message, part, n in ((str(info.value), info.value.partial, 1), (robot.error, robot, 2)):
        t_stop, t_state, values = _named_state(message)
        assert sorted(values) == ["dq", "dtheta", "q", "theta"], message
        assert all(len(v) == n and np.all(np.isfinite(v)) for v in values.values()), message
        # the last good step: after the last logged tick, not after the stop, in bounds
        assert part["t"][-1] <= t_state <= t_stop, message
        assert max(abs(x) for x in values["dtheta"] + values["dq"]) <= 1e4, message
        assert max(abs(x) for x in values["theta"] + values["q"]) <= 1e3, message


def test_total_stiffness_mode_holds_the_link_and_gives_k_tot_against_a_load():
    """(15)-(17): a desired total stiffness k_tot, gravity on, online compensation (auto):
    the link reaches q_d, then a constant external torque deflects it by tau_ext / k_tot."""
    k_tot, tau_ext, q_d = 40.0, 2.0, 0.4
    spec = vs.ControllerSpec(k_tot=k_tot)
    common = dict(
        reference=vs.Hold(q_d),
        duration=6.0,
        gravity=vs.Gravity(1.0, 0.2),
        initial=vs.InitialState(theta=q_d, q=q_d),
    )
    free = vs.simulate("qa_joint", spec, **common)
    assert abs(free.q[-1] - q_d) < 1e-4
    loaded = vs.simulate("qa_joint", spec, disturbance=vs.ConstantTorque(tau_ext, t0=1.0), **common)
    deflection = loaded.q[-1] - free.q[-1]
    assert deflection == pytest.approx(tau_ext / k_tot, rel=0.01)


def test_the_converted_default_configs_are_each_runs_own():
    """A short run's default plant, scenario and settings dicts are converted once
    (simulation._converted); a caller that edits a run's params changes no later run, and
    settings equal as numbers but not as values (1 and 1.0 s, 0.0 and -0.0) stay apart."""
    from varistiff.sim.joint import _converted

    a = vs.simulate("vs_joint", "pd", duration=0.002)
    a.params["reference"]["q"] = 99.0
    b = vs.simulate("vs_joint", "pd", duration=0.002)
    assert b.params["reference"] == {"kind": "hold", "q": 0.0}
    assert np.array_equal(a["q"], b["q"])
    one, one_f = _converted(("t", repr(1)), lambda: _Dict(1)), _converted(
        ("t", repr(1.0)), lambda: _Dict(1.0))
    assert type(one["v"]) is int and type(one_f["v"]) is float
    z, nz = _converted(("t", repr(0.0)), lambda: _Dict(0.0)), _converted(
        ("t", repr(-0.0)), lambda: _Dict(-0.0))
    assert np.copysign(1.0, z["v"]) == 1.0 and np.copysign(1.0, nz["v"]) == -1.0


class _Dict:
    def __init__(self, v):
        self.v = v

    def to_dict(self):
        return {"v": self.v}

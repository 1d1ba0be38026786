"""Identification (issue 15): synthetic recovery, model choice, friction from simulated
loops, torque from deflection in the closed loop."""

from __future__ import annotations

import numpy as np
import pytest
import varistiff as vs
from varistiff.identification import identify
from varistiff.identification.loops import loop_rate, simulate_loops

NOISE = 0.005  # of the torque range


def _grid(el, sigmas, n=200, seed=0, noise=NOISE):
    rng = np.random.default_rng(seed)
    phi, sig = [], []
    for s in sigmas:
        m = el.phi_limit(s)
        phi.append(rng.uniform(-0.95 * m, 0.95 * m, n))
        sig.append(np.full(n, s))
    phi, sig = np.concatenate(phi), np.concatenate(sig)
    tau = el.torque(phi, sig)
    std = noise * np.ptp(tau)
    return {"phi": phi, "sigma": sig, "tau": tau + rng.normal(0.0, std, tau.size)}, std


CASES = {
    "quasi_antagonistic": (
        vs.ElasticElement.quasi_antagonistic(0.8, 7.0, 0.0, 0.3, 0.22),
        np.linspace(0.0, 0.3, 7),
        ("a", "b"),
    ),
    "linear": (vs.ElasticElement.linear(350.0, 0.1), [0.0], ("k",)),
    "sinh_antagonistic": (vs.joint("qbmove").element, np.linspace(0.0, 0.35, 7), ("k", "a")),
}


@pytest.mark.parametrize("kind", CASES)
def test_synthetic_parameters_recovered_within_one_percent(kind):
    el, sigmas, names = CASES[kind]
    data, std = _grid(el, sigmas)
    res = identify(data, element=kind)
    assert res.kind == kind and res.element.kind == kind
    truth = el.params()
    for name in names:
        rel = abs(res.params[name] / truth[name] - 1.0)
        assert rel < 0.01, (name, res.params[name], truth[name])
        # the reported standard error is consistent with the actual error
        assert abs(res.params[name] - truth[name]) < 4.0 * res.stderr[name]
    assert 0.9 < res.rmse / std < 1.1
    assert "RMSE" in res.report()
    assert res.correlation.shape == (len(names), len(names))


def test_bavs_recovered_from_several_sigma():
    el = vs.joint("bavs").element
    data, std = _grid(el, np.linspace(0.0, el.sigma_range[1], 7), n=300)
    res = identify(data, element="bavs")
    truth = el.params()
    for name in ("ka", "kb", "ke"):
        assert abs(res.params[name] - truth[name]) < 4.0 * res.stderr[name], name
        assert abs(res.params[name] / truth[name] - 1.0) < 0.05, name


def test_cam_spline_predicts_held_out_points_within_1_5_noise():
    el = vs.joint("vs_joint").element
    lo, hi = el.sigma_range
    data, std = _grid(el, np.linspace(lo, hi, 6), n=250, seed=1)
    rng = np.random.default_rng(2)
    n = data["phi"].size
    test = rng.random(n) < 0.25
    train = {k: v[~test] for k, v in data.items()}
    res = identify(train, element="cam_roller")
    assert res.knots is not None and res.knots[0] == 0.0 and len(res.knots) >= 4
    pred = res.element.torque(data["phi"][test], data["sigma"][test])
    held_out = np.sqrt(np.mean((pred - data["tau"][test]) ** 2))
    assert held_out <= 1.5 * std, (held_out, std)


def test_auto_picks_the_generating_kind_and_says_why():
    el, sigmas, _ = CASES["quasi_antagonistic"]
    data, _ = _grid(el, sigmas, n=100)
    res = identify(data, element="auto")
    assert res.kind == "quasi_antagonistic"
    assert res.selection is not None and res.selection["kind"].iloc[0] == res.kind
    assert any("smallest BIC" in n for n in res.notes)
    lin, _ = _grid(vs.ElasticElement.linear(200.0, 0.1), [0.0], n=300)
    assert identify(lin, element="auto").kind == "linear"


def _loops(joint, sigmas, tau_f, d_phi, noise=0.0):
    el = joint.element
    v_s = 0.02 * 0.35 * min(el.phi_limit(s) for s in sigmas) * min(
        loop_rate(joint, s) for s in sigmas
    )
    data = simulate_loops(joint, sigmas, tau_f_phi=tau_f, d_phi=d_phi, v_s=v_s, noise=noise)
    return data, v_s


def test_friction_recovered_within_ten_percent_from_simulated_loops():
    j = vs.joint("qa_joint")
    el = j.element
    sigmas = [el.sigma_from_fraction(f) for f in (0.2, 0.5, 0.9)]
    m = min(el.phi_limit(s) for s in sigmas)
    tau_f = 0.3 * float(el.torque(0.15 * m, sigmas[0]))
    peak_rate = 0.35 * m * loop_rate(j, sigmas[0])
    d_phi = 0.5 * tau_f / peak_rate  # viscous torque half the Coulomb torque at peak rate
    # a torque sensor with white noise of 0.5 % of the torque range of the loops
    clean, _ = _loops(j, sigmas, tau_f, d_phi)
    noise = NOISE * float(np.ptp(clean["tau"]))
    data, v_s = _loops(j, sigmas, tau_f, d_phi, noise=noise)
    res = identify(data, element="quasi_antagonistic", v_s=v_s)
    assert abs(res.friction["tau_f_phi"] / tau_f - 1.0) < 0.10, res.friction
    assert abs(res.friction["d_phi"] / d_phi - 1.0) < 0.10, res.friction
    for name in ("a", "b"):
        assert abs(res.params[name] / el.params()[name] - 1.0) < 0.01
    dz = res.dead_zone()
    assert dz["torque_band"] == pytest.approx(2 * res.friction["tau_f_phi"])
    k0 = el.stiffness(0.0, np.array(dz["sigma"]))
    assert np.allclose(dz["deflection_band"], 2 * res.friction["tau_f_phi"] / k0, rtol=0.02)
    # the identified model reproduces the simulated loops down to the sensor noise
    assert res.rmse < 1.05 * noise
    # and the joint built from it carries the friction back to the simulator
    back = res.joint("qa_joint")
    assert back.dissipation.tau_f_phi == res.friction["tau_f_phi"]
    assert back.dissipation.d_phi == res.friction["d_phi"]


def test_without_friction_no_dead_zone_is_reported():
    data = simulate_loops(vs.joint("qa_joint"), [0.1], v_s=1e-3)
    res = identify(data, element="quasi_antagonistic")
    assert res.friction["tau_f_phi"] < 0.02 * float(np.ptp(data["tau"]))


def test_identified_joint_drives_the_closed_loop_as_torque_estimate(tmp_path):
    """The controller's torque comes from the deflection through its joint model
    (controller_joint); with the identified joint it tracks like with the true one."""
    plant = vs.joint("qa_joint")
    el = plant.element
    data, _ = _grid(el, np.linspace(0.0, 0.3, 5), n=150)
    res = identify(data, element="quasi_antagonistic")
    path = tmp_path / "qa_identified.toml"
    res.joint("qa_joint").save(path)
    ident = vs.Joint.from_file(path)
    kw = dict(reference=vs.Step(0.0, 0.3, 0.2, 0.3), duration=1.5, preset=0.5)
    a = vs.simulate(plant, **kw)
    b = vs.simulate(plant, controller_joint=ident, **kw)
    assert np.max(np.abs(a["q"] - b["q"])) < 0.01 * 0.3


def test_deflection_rate_from_a_time_column():
    """Rate from t (gradient): a sine sweep with friction written by an independent oracle
    of the simulator's law tau + tau_f tanh(dphi / v_s) + d_phi dphi."""
    t = np.linspace(0.0, 20.0, 4001)
    phi = 0.1 * np.sin(0.5 * t)
    dphi = 0.05 * np.cos(0.5 * t)
    tau = 300.0 * phi + 0.4 * np.tanh(dphi / 1e-3) + 2.0 * dphi
    res = identify({"t": t, "phi": phi, "sigma": np.zeros_like(t), "tau": tau},
                   element="linear", v_s=1e-3)
    assert res.friction["tau_f_phi"] == pytest.approx(0.4, rel=0.02)
    assert res.friction["d_phi"] == pytest.approx(2.0, rel=0.05)
    assert res.params["k"] == pytest.approx(300.0, rel=1e-3)
    assert res.element.torque(0.05, 0.0) == pytest.approx(15.0, rel=1e-3)
    with pytest.raises(vs.ParameterError, match="deflection rate"):
        identify({"phi": phi, "sigma": 0 * t, "tau": tau}, element="linear", friction=True)


def test_plot_has_the_four_panels(tmp_path):
    data, _ = _grid(CASES["quasi_antagonistic"][0], [0.0, 0.15, 0.3], n=50)
    res = identify(data, element="quasi_antagonistic")
    fig = res.plot(tmp_path / "f.png")
    titles = [a.get_title() for a in fig.axes if a.get_title()]
    assert any("residuals vs phi" in x for x in titles)
    assert any("residuals vs sigma" in x for x in titles)
    assert any("hysteresis" in x for x in titles)
    assert (tmp_path / "f.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    "name,kind",
    [("qbmove", "sinh_antagonistic"), ("bavs", "bavs"), ("qa_joint", "quasi_antagonistic"),
     ("vs_joint", "cam_roller"), ("sea", "linear")],
)
def test_auto_identifies_every_builtin_kind(name, kind):
    """qbmove is BAVS with ka = kb (nested): BIC must still prefer the smaller model."""
    el = vs.joint(name).element
    lo, hi = el.sigma_range
    data, _ = _grid(el, np.linspace(lo, hi, 5) if hi > lo else [lo], n=150, seed=5)
    assert identify(data, element="auto").kind == kind

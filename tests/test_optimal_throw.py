"""The fastest throw (issue 29, docs/optimal-control.md): the CasADi element laws against
the core, the optimum against a bang-bang family and the replay through the simulator,
the rigid closed form, the gain of the built-in joints, and bad input from the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

casadi = pytest.importorskip("casadi")

from varistiff import ElasticElement, Joint  # noqa: E402
from varistiff.cli import main  # noqa: E402
from varistiff.errors import ConvergenceError, InfeasibleError, ParameterError  # noqa: E402
from varistiff.model.joints import builtin_joints, joint  # noqa: E402
from varistiff.optimal import commands  # noqa: E402
from varistiff.optimal.elements import spring_function  # noqa: E402
from varistiff.optimal.throw import ThrowProblem  # noqa: E402

from .nlp_derivatives import check_against_casadis_own  # noqa: E402

#: The brief's configuration: reduced QA-Joint, 0.4 s, N = 100.
T, N = 0.4, 100


@pytest.fixture(scope="module")
def qa(tmp_path_factory):
    """`optimize throw` on the QA-Joint: (problem, summary JSON, output directory)."""
    out = tmp_path_factory.mktemp("throw") / "opt"
    assert main(["optimize", "throw", "--joint", "qa_joint", "--horizon", str(T),
                 "--intervals", str(N), "--out", str(out), "--json", "--no-plot"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    return ThrowProblem(joint("qa_joint"), horizon=T, intervals=N), summary, out


def _elements():
    out = [(n, joint(n).element) for n in builtin_joints()]
    out.append(("polynomial_cam", ElasticElement.cam_roller_polynomial(
        50_000.0, [2.0, 30.0, 0.0, 100.0], 0.001, 0.02, 0.25)))
    # a spline through samples of a lift with curvature at 0 (k_phi(0) = k sigma f''(0))
    # and unevenly spaced knots
    phi_s = np.array([0.0, 0.03, 0.07, 0.1, 0.16, 0.22, 0.3])
    out.append(("spline_cam", ElasticElement.cam_roller_spline(
        50_000.0, phi_s, 0.02 * phi_s**2 + 0.05 * phi_s**4, 0.001, 0.02, 0.28)))
    return out


@pytest.mark.parametrize("name,el", _elements(), ids=[n for n, _ in _elements()])
def test_casadi_laws_equal_the_core(name, el):
    """tau, and k_phi, dtau/dsigma, j_r by CasADi's AD of the law, equal the core's
    evaluation to 1e-10 relative to each quantity's size on the domain."""
    f = spring_function(el)
    lo, hi = el.sigma_range
    worst = 0.0
    for sigma in np.linspace(lo, hi, 7):
        m = el.phi_limit(sigma)
        phi = np.linspace(-m, m, 41)
        core = el.evaluate(phi, np.full_like(phi, sigma))
        ad = [np.asarray(f(phi, np.full_like(phi, sigma))[i]).ravel() for i in range(5)]
        keys = ("tau", "k_phi", "dtau_dsigma", "j_r", "dj_r_dphi")
        for key, mine in zip(keys, ad, strict=True):
            ref = np.asarray(core[key])
            scale = max(np.abs(ref).max(), 1e-300)
            err = np.abs(mine - ref).max() / scale
            worst = max(worst, err)
            assert err <= 1e-10, (name, key, sigma, err)
    print(f"{name}: worst relative difference {worst:.2e}")


def test_replay_reproduces_the_optimum(qa, tmp_path):
    """commands.csv played by `simulate --controller none --commands` (the core's
    simulator at its default 10 kHz physics rate, the optimiser's RK4 ran at 500 Hz) gives
    the optimiser's dq(T) within 0.5 %."""
    p, summary, out = qa
    sim = tmp_path / "sim"
    assert main(["simulate", "--joint", "qa_joint", "--controller", "none", "--model",
                 "reduced", "--commands", str(out / "commands.csv"), "--out", str(sim),
                 "--no-plot"]) == 0
    final = json.loads((sim / "summary.json").read_text())["final"]
    assert final["t"] == pytest.approx(T)  # the log's last row is the state at T
    rel = abs(final["dq"] - summary["link_speed"]) / summary["link_speed"]
    print(f"optimiser dq(T) = {summary['link_speed']:.6f}, replay {final['dq']:.6f}, "
          f"relative {rel:.2e}")
    assert rel < 5e-3


def test_replay_full_model(tmp_path):
    """The same on the full model (4) of the VS-Joint (cam-roller inertia J_r j_r^2 and
    alpha^2 J_c): replayed on the full model within 0.5 %; the reduced model's replay of
    the same commands differs by more, so the check sees the model."""
    p = ThrowProblem(joint("vs_joint"), horizon=T, intervals=20, model="full")
    var = p.solve("variable")
    n = p.intervals
    f = tmp_path / "commands.csv"
    commands.write(f, var.t[:n], var.u[:, 0], var.u[:, 1], var.x[:n, 2])
    dq = {}
    for model in ("full", "reduced"):
        sim = tmp_path / model
        assert main(["simulate", "--joint", "vs_joint", "--controller", "none", "--model",
                     model, "--commands", str(f), "--out", str(sim), "--no-plot"]) == 0
        dq[model] = json.loads((sim / "summary.json").read_text())["final"]["dq"]
    rel = {m: abs(v - var.value) / var.value for m, v in dq.items()}
    print(f"full model: optimiser {var.value:.6f}, replay {dq}, relative {rel}")
    assert rel["full"] < 5e-3
    assert rel["reduced"] > rel["full"]


def test_a_spline_cam_joint_throws_and_replays(tmp_path):
    """A cam given by samples (a spline: a model as data) is a throw problem too: its
    CasADi lift is the core's spline piece by piece, so the optimum, a joint file and the
    replay through the core's simulator agree within 0.5 %, and the elastic joint beats
    the rigid one under the motor's speed limit."""
    phi = np.linspace(0.0, 0.3, 13)
    el = ElasticElement.cam_roller_spline(50_000.0, phi, 0.02 * phi**2 + 0.3 * phi**4,
                                          0.002, 0.03, 0.25)
    j = Joint(el, j_theta=0.5, j_q=0.05, tau_theta_max=100.0, dtheta_max=3.0,
              dsigma_max=0.05, name="spline_cam")
    p = ThrowProblem(j, horizon=T, intervals=20)
    var = p.solve("variable", max_guesses=1)
    rigid = p.solve("rigid")
    assert var.converged and var.max_violation < 1e-6
    assert var.value > 1.05 * rigid.value, (var.value, rigid.value)
    n = p.intervals
    f = tmp_path / "commands.csv"
    commands.write(f, var.t[:n], var.u[:, 0], var.u[:, 1], var.x[:n, 2])
    sim = tmp_path / "sim"
    assert main(["simulate", "--joint", str(_saved(j, tmp_path / "cam.toml")), "--controller",
                 "none", "--model", "reduced", "--commands", str(f), "--out", str(sim),
                 "--no-plot"]) == 0
    dq = json.loads((sim / "summary.json").read_text())["final"]["dq"]
    print(f"spline cam: optimiser {var.value:.6f}, replay {dq:.6f}, rigid {rigid.value:.4f}")
    assert abs(dq - var.value) / var.value < 5e-3


def test_speed_limits_in_joint_files(tmp_path):
    j = joint("qa_joint")
    assert j.limits == {"tau_theta_max": 100.0, "dtheta_max": 3.0,
                        "dsigma_max": pytest.approx(1.5)}
    back = type(j).from_file(_saved(j, tmp_path / "qa.toml"))
    assert back.limits == j.limits
    text = (tmp_path / "qa.toml").read_text().replace("dtheta_max = 3.0", "dtheta_max = -1.0")
    (tmp_path / "bad.toml").write_text(text)
    with pytest.raises(ParameterError, match="dtheta_max"):
        type(j).from_file(tmp_path / "bad.toml")
    lines = [x for x in (tmp_path / "qa.toml").read_text().splitlines()
             if not x.startswith(("dtheta_max", "dsigma_max"))]
    (tmp_path / "plain.toml").write_text("\n".join(lines) + "\n")
    plain = type(j).from_file(tmp_path / "plain.toml").limits
    assert plain["dtheta_max"] == plain["dsigma_max"] == float("inf")  # the core's default


def _saved(j, path):
    j.save(path)
    return path


def _family_best(p: ThrowProblem, sigma0: float) -> float:
    """The best link speed dq(T) of bang-bang motor torque with one switch (-, +) or two
    (+, -, +) at interval boundaries, at the constant preset sigma0, the motor held at its
    speed limit by the largest admissible torque (bisection) and members that leave
    |phi| <= phi_max excluded: an independent RK4 of the reduced model on the core's
    element evaluation, with the optimiser's grid and substeps."""
    el = p.element
    inr = p.joint.inertias
    jt, jq = inr["J_theta"], inr["J_q"]
    tmax, dmax = p.limits["tau_theta_max"], p.limits["dtheta_max"]
    n, m = p.intervals, p.substeps
    h = p.dt / m
    pmax = el.phi_limit(sigma0)
    signs = []
    for k1 in range(n + 1):
        signs.append(np.where(np.arange(n) < k1, -1.0, 1.0))
    for k1 in range(0, n, 4):
        for k2 in range(k1 + 4, n, 4):
            s = np.ones(n)
            s[k1:k2] = -1.0
            signs.append(s)
    S = np.array(signs)  # (B, n)
    B = len(S)

    def f(x, u):
        # clipped: members beyond the limit are excluded below, their dynamics do not count
        phi = np.clip(x[0] - x[1], -pmax, pmax)
        tau = np.asarray(el.evaluate(phi, np.full(B, sigma0))["tau"])
        return np.array([x[2], x[3], (u - tau) / jt, tau / jq])

    def interval(x, u):
        peak, phimax = np.full(B, -np.inf), np.zeros(B)
        for _ in range(m):
            k1 = f(x, u)
            k2 = f(x + 0.5 * h * k1, u)
            k3 = f(x + 0.5 * h * k2, u)
            k4 = f(x + h * k3, u)
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            peak = np.maximum(peak, np.abs(x[2]))
            phimax = np.maximum(phimax, np.abs(x[0] - x[1]))
        return x, peak, phimax

    x = np.zeros((4, B))
    ok = np.ones(B, dtype=bool)
    for k in range(n):
        s = S[:, k]
        xn, peak, ph = interval(x, s * tmax)
        over = peak > dmax
        if over.any():  # the largest s*u in [-tmax, tmax] keeping the speed limit
            lo_u, hi_u = -np.ones(B), np.ones(B)
            for _ in range(40):
                mid = 0.5 * (lo_u + hi_u)
                _, pk, _ = interval(x, s * mid * tmax)
                good = pk <= dmax
                lo_u = np.where(good, mid, lo_u)
                hi_u = np.where(good, hi_u, mid)
            u = np.where(over, s * lo_u * tmax, s * tmax)
            xn, peak, ph = interval(x, u)
        ok &= (peak <= dmax * (1 + 1e-12)) & (ph <= pmax)
        x = xn
    assert ok.any()
    return float(x[3][ok].max())


def test_optimum_beats_the_bang_bang_family(qa):
    p, summary, _ = qa
    var, fix = summary["link_speed"], summary["fixed_stiffness"]
    best = _family_best(p, fix["sigma"])
    print(f"bang-bang family at sigma0 = {fix['sigma']:.4g}: {best:.4f} rad/s; fixed optimum "
          f"{fix['value']:.4f}, variable optimum {var:.4f}")
    assert var >= best * (1 - 1e-9)
    assert fix["value"] >= best * (1 - 1e-9)
    assert var >= fix["value"]


def test_converged_with_small_violation(qa):
    _, summary, _ = qa
    assert summary["converged"]
    assert summary["max_violation"] < 1e-6
    assert summary["starts"]["variable"][0] >= 1 and summary["starts"]["fixed"][0] >= 1
    assert summary["limits"] == {"tau_theta_max": 100.0, "dtheta_max": 3.0,
                                 "dsigma_max": pytest.approx(1.5)}
    assert summary["rigid"]["value"] == pytest.approx(3.0, rel=1e-7)
    assert summary["gain"] == pytest.approx(summary["link_speed"] / summary["rigid"]["value"])
    print("stiffness profile:", summary["stiffness_profile"])


@pytest.mark.parametrize("name", ["qa_joint", "qbmove"])
def test_joint_derivatives_equal_casadis_own(name):
    """A joint's NLP (expanded to SX) gets IPOPT's constraint Jacobian and Hessian of
    the Lagrangian from the interval's own SX derivatives mapped over the intervals: they
    equal CasADi's AD of the whole NLP (to 1e-9 relative) at a point off the rollout with
    random multipliers, for the variable, fixed and rigid problems, with 8 substeps (path
    rows inside the intervals). QA-Joint (constant deflection limit): one row per
    two-sided path bound, the node unknowns in phi; qbmove (the limit depends on sigma):
    the two-row form of the robots."""
    p = ThrowProblem(joint(name), horizon=0.06, intervals=4, release_angle=0.01)
    assert p.substeps == 8
    rng = np.random.default_rng(3)
    rows = {}
    for kind in ("variable", "fixed", "rigid"):
        rows[kind] = check_against_casadis_own(p, kind, rng)
    # per interval 5 continuity rows and, at each of the 7 inner substeps, the deflection
    # and the motor speed (one row each, or two); the deflection at the 4 nodes after the
    # start (QA-Joint: bounds of the unknowns phi, no rows; qbmove: two rows each); the
    # release angle; sigma_d = sigma(0) at each interval (QA-Joint: in "fixed" only; qbmove:
    # in both, free in "variable")
    if name == "qa_joint":
        assert rows["variable"] == 4 * (5 + 7 * 2) + 1
        assert rows["fixed"] == rows["variable"] + 4
        assert rows["rigid"] == 4 * (2 + 7) + 1
    else:
        assert rows["variable"] == rows["fixed"] == 4 * (5 + 7 * 4) + 4 * 2 + 1 + 4
        assert rows["rigid"] == 4 * (2 + 7 * 2) + 1


@pytest.mark.parametrize("name", ["qa_joint", "vs_joint"])
def test_one_row_nlp_has_the_two_row_optimum(name, monkeypatch):
    """The joint's NLP (one row per two-sided path bound, phi in the node unknowns, no
    free rows: half the rows) is the same problem as the robots' two-row form: from the
    same start both reach the same optimum (to 1e-6 relative; IPOPT's iterates differ, and
    so do the optimal controls: the optimum is not unique), and the solution is returned
    in the model's states (theta = phi + q): the rollout of its controls from its start
    is its states, its deflection inside the bound."""
    sols, rows, problems = [], [], []
    for one in (True, False):
        monkeypatch.setattr(ThrowProblem, "_one_row", property(lambda s, one=one: one))
        p = ThrowProblem(joint(name), horizon=T, intervals=10)
        sols.append(p.solve("variable", max_guesses=1))
        rows.append(p._solver("variable")["lbg"].size)
        problems.append(p)
    assert rows[0] < 0.55 * rows[1]
    a, b = sols
    assert a.converged and b.converged
    assert a.value == pytest.approx(b.value, rel=1e-6)
    p = problems[0]
    x, u = p._scaled(a)
    assert np.allclose(p.rollout("variable", u, x[2, 0], x[:1, 0]), x, rtol=0, atol=1e-7)
    phi = a.block("theta") - a.block("q")
    assert np.abs(phi).max() <= joint(name).element.phi_max * (1 + 1e-7)


@pytest.mark.parametrize("tau_max", [100.0, 5.0])
def test_rigid_equals_its_closed_form(tau_max):
    """Constant maximal torque until the speed limit: min(tau T / (J_theta + J_q),
    dtheta_max); 100 N m reaches the 3 rad/s limit, 5 N m does not (2 rad/s)."""
    p = ThrowProblem(joint("qa_joint"), horizon=T, intervals=40,
                     limits={"tau_theta_max": tau_max})
    r = p.solve("rigid")
    cf = p.rigid_closed_form()
    assert cf == pytest.approx(min(tau_max * T / 1.0, 3.0))
    assert r.value == pytest.approx(cf, rel=1e-7)


@pytest.mark.parametrize("name", ["vs_joint", "qa_joint", "sea", "qbmove", "bavs"])
def test_gain_above_one_for_the_built_ins(name):
    """The spring pays for every built-in joint: the variable optimum beats the rigid
    actuator with the same motor (N = 20 intervals, to keep the test fast)."""
    p = ThrowProblem(joint(name), horizon=T, intervals=20)
    res = p.compare()
    var = res["variable"]
    el = p.element
    k = el.stiffness(np.zeros(var.x.shape[0]), var.x[:, 2])
    print(f"{name}: link {var.value:.4g} rad/s, fixed {res['fixed'].value:.4g}, rigid "
          f"{res['rigid'].value:.4g}, gain {res['gain']:.3g}; k_phi(0) from {k[0]:.4g} to "
          f"{k[-1]:.4g} (min {k.min():.4g}, max {k.max():.4g})")
    assert var.converged
    assert res["gain"] > 1.0


def _cli_error(capsys, argv):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    return err


def test_bad_input_exits_2_with_one_line(capsys, tmp_path):
    base = ["optimize", "throw", "--joint", "qa_joint", "--intervals", "10", "--json"]
    assert "horizon" in _cli_error(capsys, [*base, "--horizon", "-0.4"])
    assert "objective" in _cli_error(capsys, [*base, "--objective", "kick"])
    assert "dtheta_max" in _cli_error(capsys, [*base, "--dtheta-max", "0"])
    err = _cli_error(capsys, [*base, "--release-angle", "50"])
    assert "infeasible" in err
    assert capsys.readouterr().out == ""  # no result printed
    with pytest.raises(InfeasibleError, match="Infeasible_Problem_Detected"):
        ThrowProblem(joint("qa_joint"), intervals=10, release_angle=50.0).solve("variable")
    with pytest.raises(ParameterError):
        ThrowProblem(joint("qa_joint"), horizon=0.0)



def test_iteration_limit_is_a_convergence_error(capsys):
    """IPOPT stopped by its iteration limit proves nothing about feasibility: a
    ConvergenceError naming the status and the iterations (one per start), not an
    InfeasibleError; from the CLI exit 2 and one line, no result."""
    p = ThrowProblem(joint("qa_joint"), intervals=10, solver_options={"ipopt.max_iter": 1})
    with pytest.raises(ConvergenceError) as info:
        p.solve("variable", max_guesses=1)
    err = info.value
    assert not isinstance(err, InfeasibleError)
    assert err.status == "Maximum_Iterations_Exceeded"
    assert err.iterations == 1
    assert "Maximum_Iterations_Exceeded" in str(err) and "1 IPOPT iterations" in str(err)
    base = ["optimize", "throw", "--joint", "qa_joint", "--intervals", "10", "--json"]
    line = _cli_error(capsys, [*base, "--max-iter", "1"])
    assert "did not converge" in line and "Maximum_Iterations_Exceeded" in line
    assert "infeasible" not in line
    assert capsys.readouterr().out == ""
    assert "max-iter" in _cli_error(capsys, [*base, "--max-iter", "0"])

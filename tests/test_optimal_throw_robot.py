"""The fastest throw of a robot (issue 29, docs/optimal-control.md): the CasADi link
dynamics against the core's rigid-body functions (1e-10) and the tip against Pinocchio,
one optimiser interval against the core's robot plant, the planar_2r tip-speed optimum
(gain, convergence, replay through the core's plant, a bang-bang family, the rigid case)
and the CLI's JSON and bad input."""

from __future__ import annotations

import csv
import itertools
import json
import time

import numpy as np
import pytest

casadi = pytest.importorskip("casadi")

import varistiff as vs  # noqa: E402
from varistiff.cli import main  # noqa: E402
from varistiff.errors import ParameterError  # noqa: E402
from varistiff.model.rigid_body import load_rigid_body, robot_urdf  # noqa: E402
from varistiff.optimal import commands  # noqa: E402
from varistiff.optimal.links import UrdfChain  # noqa: E402
from varistiff.optimal.throw import ThrowProblem  # noqa: E402
from varistiff.stepping import Plant  # noqa: E402

from .nlp_derivatives import check_against_casadis_own  # noqa: E402

# one xdist worker runs this module (scripts/test.sh: --dist loadgroup), so that its
# module-scoped fixture is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("test_optimal_throw_robot")

#: planar_2r over 0.4 s on 20 intervals (whole 1e-4 s physics steps each, for the
#: replays): the issue's N = 100 solve is timed by benchmarks/throw_solve.py, not a test.
T, N = 0.4, 20
ROBOTS = ("planar_2r", "arm7")


def _dynamics(name):
    ch = UrdfChain(robot_urdf(name))
    n = ch.n
    q, dq, ddq = (casadi.SX.sym(s, n) for s in ("q", "dq", "ddq"))
    f = casadi.Function(
        "f",
        [q, dq, ddq],
        [
            ch.mass_matrix(casadi, q),
            ch.bias(casadi, q, dq),
            ch.rnea(casadi, q, dq, ddq),
            ch.rnea(casadi, q, casadi.DM.zeros(n), casadi.DM.zeros(n)),
            ch.forward(casadi, q, dq, ddq),
            ch.tip(casadi, q),
            casadi.jtimes(ch.tip(casadi, q), q, dq),
        ],
    )
    return ch, f


@pytest.mark.parametrize("name", ROBOTS)
def test_casadi_dynamics_equal_the_core(name):
    """M(q), h(q, dq) = C dq + g, the RNEA, g(q) and the forward dynamics of the CasADi
    expressions equal the core's RigidBody to 1e-10 relative, at random states."""
    body = load_rigid_body(name)
    ch, f = _dynamics(name)
    assert ch.joint_names == body.joint_names
    rng = np.random.default_rng(29)
    worst = 0.0
    for _ in range(25):
        q, dq, ddq = rng.uniform(-3.0, 3.0, (3, ch.n))
        m, h, tau, g, acc, _, _ = (np.asarray(v) for v in f(q, dq, ddq))
        pairs = [
            (m, body.mass_matrix(q)),
            (h.ravel(), body.nonlinear_effects(q, dq)),
            (tau.ravel(), body.rnea(q, dq, ddq)),
            (g.ravel(), body.gravity(q)),
            (acc.ravel(), body.aba(q, dq, ddq)),
        ]
        for mine, core in pairs:
            err = np.abs(mine - core).max() / max(1.0, np.abs(core).max())
            worst = max(worst, err)
    print(f"{name}: worst relative difference {worst:.2e}")
    assert worst <= 1e-10


@pytest.mark.parametrize("name", ROBOTS)
def test_tip_against_pinocchio(name):
    """The tip's position and velocity (J(q) dq by AD) against Pinocchio's frame
    kinematics, to 1e-10 m and m/s."""
    pin = pytest.importorskip("pinocchio")
    ch, f = _dynamics(name)
    model = pin.buildModelFromUrdf(str(robot_urdf(name)))
    data = model.createData()
    fid = model.getFrameId(ch.tip_link)
    assert [model.names[i] for i in range(1, model.njoints)] == ch.joint_names
    rng = np.random.default_rng(7)
    for _ in range(10):
        q, dq = rng.uniform(-3.0, 3.0, (2, ch.n))
        *_, p, v = (np.asarray(x).ravel() for x in f(q, dq, np.zeros(ch.n)))
        pin.forwardKinematics(model, data, q, dq)
        pin.updateFramePlacements(model, data)
        ref_p = data.oMf[fid].translation
        ref_v = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear
        assert np.abs(p - ref_p).max() < 1e-10
        assert np.abs(v - ref_v).max() < 1e-10


@pytest.mark.parametrize("model", ["reduced", "full"])
def test_one_interval_equals_the_core_plant(model):
    """The optimiser's interval (M RK4 substeps of the CasADi model) from an arbitrary
    state equals the core's robot plant stepped with RK4 at the same step (500 Hz), to
    1e-9: elements, adjuster law, full-model terms and rigid links together."""
    arm = vs.robot("planar_2r", joints=["vs_joint", "qbmove"])
    p = ThrowProblem(arm, horizon=T, intervals=N, model=model)
    F = p._step_function(casadi, rigid=False)
    n, lo, w = p.n, *p._sigma_scale()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-1.0, 1.0, n)
        sig = np.array([rng.uniform(*r) for r in p.sigma_ranges])
        phi = np.array(
            [
                0.5 * el.phi_limit(s) * rng.uniform(-1, 1)
                for el, s in zip(p.elements, sig, strict=True)
            ]
        )
        dth, dq = rng.uniform(-2.0, 2.0, (2, n))
        tau = rng.uniform(-0.5, 0.5, n) * p._lim["tau_theta_max"]
        sd = np.array([rng.uniform(*r) for r in p.sigma_ranges])
        x = np.concatenate([q + phi, q, (sig - lo) / w, dth, dq])
        u = np.concatenate([tau / p._lim["tau_theta_max"], (sd - lo) / w])
        mine = np.asarray(F(x, u)[0]).ravel()
        plant = Plant(arm, model=model, physics_rate=1.0 / (p.dt / p.substeps), integrator="rk4")
        plant.reset(np.concatenate([q + phi, q, sig, dth, dq, np.zeros(n)]))
        plant.step((tau, sd), p.dt)
        s = plant.state
        core = np.concatenate([s.theta, s.q, (s.sigma - lo) / w, s.dtheta, s.dq])
        assert np.abs(mine - core).max() < 1e-9, (mine, core)


@pytest.fixture(scope="module")
def throw2r(tmp_path_factory):
    """`optimize throw --robot planar_2r --objective tip-speed` at N intervals, timed:
    (problem, summary JSON, output directory, wall time)."""
    out = tmp_path_factory.mktemp("throw_robot") / "opt"
    t0 = time.perf_counter()
    assert (
        main(
            [
                "optimize",
                "throw",
                "--robot",
                "planar_2r",
                "--objective",
                "tip-speed",
                "--horizon",
                str(T),
                "--intervals",
                str(N),
                "--out",
                str(out),
                "--json",
                "--no-plot",
            ]
        )
        == 0
    )
    wall = time.perf_counter() - t0
    summary = json.loads((out / "summary.json").read_text())
    p = ThrowProblem(vs.robot("planar_2r"), horizon=T, intervals=N, objective="tip-speed")
    return p, summary, out, wall


@pytest.mark.slow
def test_tip_speed_gain_above_one(throw2r):
    p, s, out, wall = throw2r
    print(
        f"planar_2r tip-speed: variable {s['tip_speed']:.4f} m/s, fixed "
        f"{s['fixed_stiffness']['value']:.4f} (preset {s['fixed_stiffness']['preset']}), "
        f"rigid {s['rigid']['value']:.4f}, gain {s['gain']:.3f}; profiles "
        f"{[x['description'] for x in s['stiffness_profile']]}; solve times "
        f"{s['solve_time']}, starts {s['starts']}, whole command {wall:.1f} s"
    )
    for key in (
        "tip_speed",
        "value",
        "fixed_stiffness",
        "rigid",
        "gain",
        "converged",
        "max_violation",
        "limits",
        "link_speeds",
        "tip",
        "stiffness_profile",
    ):
        assert key in s
    assert set(s["limits"]) == {"tau_theta_max", "dtheta_max", "dsigma_max"}
    assert s["limits"]["dtheta_max"] == [3.0, 3.0]
    assert s["converged"] and s["max_violation"] < 1e-6
    assert s["gain"] > 1.0
    assert s["tip_speed"] >= s["fixed_stiffness"]["value"] * (1 - 1e-9)
    with open(out / "commands.csv") as fh:
        head = next(csv.reader(fh))
    assert head == ["t", "tau_m_1", "tau_m_2", "sigma_d_1", "sigma_d_2", "sigma_1", "sigma_2"]
    traj = (out / "trajectory.csv").read_text().splitlines()
    assert len(traj) == N + 2 and "dq_2" in traj[0].split(",")


@pytest.mark.slow
def test_replay_through_the_core_plant(throw2r):
    """commands.csv played open loop on the core's robot plant (10 kHz RK4, the plant's
    adjuster) gives the optimiser's tip speed within 0.5 %."""
    p, s, out, _ = throw2r
    rep = commands.replay_robot(p.robot, out / "commands.csv", model="reduced")
    assert rep["t"][-1] == pytest.approx(T)
    got = p.objective_value(rep["q"][-1], rep["dq"][-1])["value"]
    rel = abs(got - s["tip_speed"]) / s["tip_speed"]
    print(f"optimiser {s['tip_speed']:.6f} m/s, replay {got:.6f}, relative {rel:.2e}")
    assert rel < 5e-3
    # the same through the CLI: simulate --robot --controller none --commands
    sim = out.parent / "replay"
    assert (
        main(
            [
                "simulate",
                "--robot",
                "planar_2r",
                "--controller",
                "none",
                "--model",
                "reduced",
                "--commands",
                str(out / "commands.csv"),
                "--out",
                str(sim),
            ]
        )
        == 0
    )
    final = json.loads((sim / "summary.json").read_text())["final"]
    assert final["t"] == pytest.approx(T)
    cli = p.objective_value(np.array(final["q"]), np.array(final["dq"]))["value"]
    assert cli == pytest.approx(got, rel=1e-12)


def _family_best(p: ThrowProblem, sigma: np.ndarray) -> float:
    """The best tip speed of bang-bang motor torques at the constant presets ``sigma``:
    each motor i winds up against the throw direction (or, second pattern, with it) at
    full torque until its own switch interval k_i (every 10th interval), then throws at
    full torque; where an interval would pass 98 % of the motor speed limit or of the
    deflection limit at its end, its torque is scaled by the largest factor in [-1, 1]
    that keeps both (bisection); members where none does are excluded. Simulated on the
    core's robot plant (RK4 at 500 Hz), independent of the CasADi model."""
    n = p.n
    tmax, dmax = p._lim["tau_theta_max"], p._lim["dtheta_max"]
    sign = p._throw_signs()
    pmax = np.array([el.phi_limit(s) for el, s in zip(p.elements, sigma, strict=True)])
    plant = Plant(p.robot, physics_rate=500.0, integrator="rk4")
    best, members = -np.inf, 0

    def run(y, tau):
        plant.reset(y)
        plant.step((tau, sigma), p.dt)
        st = plant.state
        return st, bool(
            np.all(np.abs(st.dtheta) <= 0.98 * dmax)
            and np.all(np.abs(st.theta - st.q) <= 0.98 * pmax)
        )

    grid = range(0, p.intervals + 1, 10)
    for amp in (1.0,):
        for switch in itertools.product(grid, repeat=n):
            for pattern in (sign, -sign):
                y = np.concatenate([np.zeros(2 * n), sigma, np.zeros(3 * n)])
                ok = True
                for k in range(p.intervals):
                    tau = amp * tmax * pattern * np.where(k < np.array(switch), -1.0, 1.0)
                    st, good = run(y, tau)
                    if not good:
                        lo_a, hi_a = -1.0, 1.0
                        for _ in range(14):
                            mid = 0.5 * (lo_a + hi_a)
                            lo_a, hi_a = (mid, hi_a) if run(y, mid * tau)[1] else (lo_a, mid)
                        st, good = run(y, lo_a * tau)
                    if not good:
                        ok = False
                        break
                    y = np.concatenate([st.theta, st.q, st.sigma, st.dtheta, st.dq, st.dsigma])
                if ok:
                    members += 1
                    best = max(best, p.objective_value(st.q, st.dq)["value"])
    print(f"{members} feasible members")
    assert members > 0
    return best


@pytest.mark.slow
def test_optimum_beats_a_bang_bang_family(throw2r):
    p, s, _, _ = throw2r
    sigma = np.asarray(s["fixed_stiffness"]["sigma"])
    best = _family_best(p, sigma)
    print(
        f"bang-bang family at sigma = {sigma}: {best:.4f} m/s; fixed optimum "
        f"{s['fixed_stiffness']['value']:.4f}, variable {s['tip_speed']:.4f}"
    )
    assert s["fixed_stiffness"]["value"] >= best * (1 - 1e-6)
    assert s["tip_speed"] >= best * (1 - 1e-6)


@pytest.mark.slow
def test_rigid_case(throw2r):
    """The rigid arm: its tip speed is below the kinematic bound sum_i dtheta_max r_i
    (r_i the largest distance from joint i to the tip: 1.0 and 0.5 m) and at least the
    rollout of full torque along the throw until the speed limit (a feasible point)."""
    p, s, _, _ = throw2r
    rigid = s["rigid"]["value"]
    assert s["rigid"]["closed_form"] is None
    assert rigid <= 3.0 * (1.0 + 0.5) * (1 + 1e-8)  # IPOPT's bound tolerance
    sol = p.solve("rigid")
    assert sol.converged and sol.value == pytest.approx(rigid, rel=1e-6)
    # the motors at their speed limit at the release: a rigid throw is speed-limited
    assert np.abs(sol.block("dq")[-1]).max() == pytest.approx(3.0, rel=1e-4)
    print(f"rigid: {rigid:.4f} m/s, joint speeds at T {sol.block('dq')[-1]}")


@pytest.mark.slow
def test_distance_and_link_speed_objectives():
    """The other two objectives converge on a coarse grid (N = 10), each above its rigid
    reference; distance lands where the ballistic formula says. (The best fixed preset,
    three more starts, is the tip-speed comparison's above.)"""
    arm = vs.robot("planar_2r")
    for objective in ("link-speed", "distance"):
        p = ThrowProblem(arm, horizon=T, intervals=10, objective=objective)
        var, rigid = p.solve("variable"), p.solve("rigid")
        print(
            f"{objective}: {var.value:.4f}, rigid {rigid.value:.4f}, gain "
            f"{var.value / rigid.value:.3f}, link speeds {var.extra['link_speeds']}"
        )
        assert var.converged and var.max_violation < 1e-6
        assert rigid.converged and var.value > rigid.value > 0.0
        if objective == "distance":
            (x, _, z), (vx, _, vz) = var.extra["tip_position"], var.extra["tip_velocity"]
            h = z - p.ground
            t_land = (vz + np.sqrt(vz * vz + 2 * 9.81 * h)) / 9.81
            assert var.value == pytest.approx(x + vx * t_land, rel=1e-6)
            assert h >= -1e-9


def test_release_angle_is_the_elevation_of_the_tip_velocity():
    """A robot's release angle a fixes the launch angle of the ball: at the optimum and at
    the rigid reference, the tip's velocity at T points a above the horizontal (and
    forwards). The free optimum throws almost flat (-0.07 rad), so a = 0.6 rad is active.
    Coarse on purpose (N = 10 of 3 RK4 substeps, one start each)."""
    a = 0.6
    p = ThrowProblem(
        vs.robot("planar_2r"),
        horizon=T,
        intervals=10,
        substeps=3,
        objective="tip-speed",
        release_angle=a,
    )
    var, rigid = p.solve("variable", max_guesses=1), p.solve("rigid", max_guesses=1)
    for sol in (var, rigid):
        assert sol.converged and sol.max_violation < 1e-6
        vx, vy, vz = sol.extra["tip_velocity"]
        assert np.arctan2(vz, vx) == pytest.approx(a, abs=1e-7)
        assert sol.extra["release_elevation"] == pytest.approx(a, abs=1e-7)
        assert vx > 0.0 and abs(vy) < 1e-12
    assert var.value > rigid.value > 0.0


def _cli_error(capsys, argv):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1
    return err


def test_bad_robot_input_exits_2_with_one_line(capsys, tmp_path):
    base = ["optimize", "throw", "--robot", "planar_2r", "--intervals", "10", "--json"]
    assert "objective" in _cli_error(capsys, [*base, "--objective", "kick"])
    assert "horizon" in _cli_error(capsys, [*base, "--horizon", "-1"])
    assert "link" in _cli_error(capsys, [*base, "--link", "3"])
    assert "direction" in _cli_error(
        capsys, [*base, "--objective", "distance", "--direction", "0,0,1"]
    )
    assert "direction" in _cli_error(capsys, [*base, "--direction", "1,x,0"])
    assert "release_angle" in _cli_error(capsys, [*base, "--release-angle", "1.6"])
    assert "direction" in _cli_error(
        capsys, [*base, "--release-angle", "0.5", "--direction", "0,0,1"]
    )
    assert "ground" in _cli_error(capsys, [*base, "--ground", "0"])  # tip-speed: no floor
    assert "joints" in _cli_error(capsys, [*base, "--joints", "qa_joint,sea,sea"])
    assert "robot" in _cli_error(capsys, [*base, "--joint", "qa_joint"])
    assert "--robot" in _cli_error(
        capsys, ["optimize", "throw", "--joint", "qa_joint", "--direction", "1,0,0"]
    )
    assert "dtheta_max" in _cli_error(capsys, [*base, "--dtheta-max", "-3"])
    err = _cli_error(capsys, [*base, "--joints", "qbmove", "--q0", "1.5"])
    assert "infeasible" in err and "joint 1" in err  # the springs cannot hold the arm there
    sim = [
        "simulate",
        "--robot",
        "planar_2r",
        "--commands",
        str(tmp_path / "missing.csv"),
        "--out",
        str(tmp_path / "x"),
    ]
    assert "controller" in _cli_error(capsys, [*sim, "--controller", "pd"])
    assert "missing.csv" in _cli_error(capsys, [*sim, "--controller", "none"])
    assert capsys.readouterr().out == ""
    with pytest.raises(ParameterError, match="tip"):
        ThrowProblem(vs.robot("planar_2r"), objective="tip-speed", tip="base")


@pytest.mark.slow
def test_start_against_gravity(tmp_path):
    """From rest at q0 = (0.3, 0.2) rad the springs hold gravity at the start (tau_i(phi_i,
    sigma_i) = g_i(q0)), and the replay from the same rest state on the core's plant
    reproduces the optimum (N = 10) within 0.5 %."""
    q0 = [0.3, 0.2]
    p = ThrowProblem(vs.robot("planar_2r"), horizon=T, intervals=10, objective="tip-speed", q0=q0)
    sol = p.solve("variable")
    assert sol.converged
    phi0 = sol.block("theta")[0] - sol.block("q")[0]
    tau0 = [
        float(el.torque(f, s)) for el, f, s in zip(p.elements, phi0, sol.sigma_start, strict=True)
    ]
    assert tau0 == pytest.approx(load_rigid_body("planar_2r").gravity(q0), rel=1e-8)
    n = p.intervals
    f = tmp_path / "commands.csv"
    commands.write(
        f,
        sol.t[:n],
        sol.block("tau_m"),
        sol.block("sigma_d"),
        sol.block("sigma")[:n],
        suffixes=["_1", "_2"],
    )
    rep = commands.replay_robot(p.robot, f, model="reduced", q0=q0)
    got = p.objective_value(rep["q"][-1], rep["dq"][-1])["value"]
    print(f"q0 = {q0}: optimiser {sol.value:.6f} m/s, replay {got:.6f}")
    assert got == pytest.approx(sol.value, rel=5e-3)


def test_interval_derivatives_equal_casadis_own():
    """The robot NLP's constraint Jacobian and Hessian of the Lagrangian, built from the
    interval's own SX derivatives mapped over the intervals, equal CasADi's AD of the whole
    MX graph (to 1e-9 relative), at a point off the rollout with random multipliers, on
    both models (vs_joint and qbmove: a constant and a sigma-dependent deflection limit)."""
    arm = vs.robot("planar_2r", joints=["vs_joint", "qbmove"])
    rng = np.random.default_rng(7)
    for model in ("reduced", "full"):
        p = ThrowProblem(arm, horizon=0.2, intervals=4, model=model, objective="tip-speed",
                         release_angle=0.3)
        check_against_casadis_own(p, "variable", rng)


@pytest.mark.parametrize("name", ROBOTS)
def test_built_in_starts_inside_the_motor_limits(name):
    """The built-in starts of the variable and fixed problems (wind up, then throw) are
    rollouts inside the motor speed limit |dtheta| <= dtheta_max and the deflection limit
    |phi| <= (1 - margin) phi_max(sigma) at every node and substep (the NLP's own model,
    no solve). Without the cap (the static deflection bound alone) arm7's motors leave
    the limit: IPOPT started far from feasible there (docs/optimal-control.md)."""
    p = ThrowProblem(vs.robot(name), horizon=T, intervals=N, objective="tip-speed")
    n = p.n
    dmax = np.array(p.limits["dtheta_max"])[:, None]
    lo, w = p._sigma_scale()
    for kind in ("variable", "fixed"):
        starts = p._guesses(kind)
        assert len(starts) == (1 if kind == "variable" else 3)
        for x, u in starts:
            x2, path = p._rollout(kind, u, x[2 * n:3 * n, 0], x[:n, 0])
            assert np.array_equal(x2, x)  # the start is its own rollout
            assert np.all(np.abs(x[3 * n:4 * n]) <= dmax), (kind, np.abs(x[3 * n:]).max(1))
            sigma = lo[:, None] + w[:, None] * x[2 * n:3 * n]
            bound = (1.0 - p.deflection_margin) * np.array(
                [[el.phi_limit(s) for s in row] for el, row in zip(p.elements, sigma,
                                                                  strict=True)])
            assert np.all(np.abs(x[:n] - x[n:2 * n]) <= bound)
            assert np.all(path <= 0.0)  # the substeps inside the intervals
            assert np.all(p.start_excess(kind, x, path) <= 1.0)
    if name == "arm7":
        # the variable start's wind-up at the amplitude of the static deflection bound
        # alone, min(0.3, half the torque at phi_max / tau_theta_max): outside the limit
        x, u = p._guesses("variable")[0]
        tmax = np.array(p.limits["tau_theta_max"])
        sig0 = lo + w * x[2 * n:3 * n, 0]
        edge = np.array([abs(el.torque(el.phi_limit(s), s)) for el, s in
                         zip(p.elements, sig0, strict=True)])
        amp = np.minimum(0.3, 0.5 * edge / tmax)
        t = (np.arange(N) + 0.5) / N
        wide = u.copy()
        wide[:n] = (p.g_start / tmax)[:, None] + (p._throw_signs() * amp)[:, None] * np.where(
            t < 0.5, -1.0, 1.0)
        xw, pw = p._rollout("variable", wide, x[2 * n:3 * n, 0], x[:n, 0])
        assert np.abs(xw[3 * n:4 * n]).max() > 2.0 * dmax.max()
        assert np.nanmax(p.start_excess("variable", xw, pw)) > 2.0

"""The C ABI's examples (examples/c, examples/cpp) against the Python API and CLI: the C
closed loop through the ABI reproduces `varistiff simulate` (same scenario, same CSV
columns) to 1e-9 rad on q, the C++ wrapper reproduces the C example, and the C error
test passes. `make -C examples/c` builds them (and the static library with cargo)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import varistiff as vs
from varistiff import simulate
from varistiff.model.scenario import Step

from .conftest import run_cli

ROOT = Path(__file__).resolve().parents[1]
C_DIR = ROOT / "examples" / "c"

pytestmark = pytest.mark.skipif(
    shutil.which("make") is None or shutil.which("gcc") is None or shutil.which("g++") is None,
    reason="needs make, gcc and g++ to build the C examples",
)


@pytest.fixture(scope="module")
def built() -> Path:
    out = subprocess.run(
        ["make", "-C", str(C_DIR), "all"], capture_output=True, text=True, timeout=1800
    )
    assert out.returncode == 0, out.stdout + out.stderr
    return C_DIR


def _run(exe: Path, *args: str) -> str:
    out = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    return out.stdout


def _csv(text: str) -> tuple[list[str], np.ndarray]:
    lines = text.strip().splitlines()
    header = lines[0].split(",")
    data = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    return header, data


ARGS = ("--joint", "vs_joint", "--preset", "0.1", "--duration", "3")


@pytest.mark.parametrize("design", [None, "paper"])
def test_c_closed_loop_agrees_with_the_cli(built: Path, tmp_path: Path, design) -> None:
    # None: neither the C example nor the CLI names a design, each takes its default (the
    # core's); the two must then be the same run
    pick = () if design is None else ("--design", design)
    cli = run_cli("simulate", *ARGS, "--reference", "step", *pick, "--out", str(tmp_path),
                  "--no-plot")  # fmt: skip
    assert cli.returncode == 0, cli.stderr
    py_header, py = _csv((tmp_path / "trajectory.csv").read_text())
    c_header, c = _csv(_run(built / "closed_loop", *ARGS, *pick))
    assert c_header == py_header
    assert c.shape == py.shape == (3001, len(py_header))
    q = py_header.index("q")
    # the CLI writes 10 significant digits: compare q to 1e-9 rad, the rest relatively
    assert np.max(np.abs(c[:, q] - py[:, q])) <= 1e-9
    assert np.allclose(c, py, rtol=1e-9, atol=1e-12)
    # the run is not trivial: the link follows the 0.5 rad step
    assert abs(c[-1, q] - 0.5) < 1e-3 and np.max(np.abs(np.diff(c[:, q]))) > 0


def test_the_c_default_design_is_not_the_papers(built: Path) -> None:
    # the two designs differ on this scenario, so the default run above tells them apart
    header, default = _csv(_run(built / "closed_loop", *ARGS))
    paper = _csv(_run(built / "closed_loop", *ARGS, "--design", "paper"))[1]
    q = header.index("q")
    assert np.max(np.abs(default[:, q] - paper[:, q])) > 1e-4


def test_c_closed_loop_is_the_python_run_at_full_precision(built: Path) -> None:
    res = simulate("vs_joint", vs.ControllerSpec(kind="state-feedback", design="paper"),
                   preset=0.1, reference=Step(0.0, 0.5, 0.5, 0.5), duration=3.0)  # fmt: skip
    header, c = _csv(_run(built / "closed_loop", *ARGS, "--design", "paper"))
    for name in ("q", "theta", "tau_m", "kp", "ks", "E_pot", "E_kin"):
        col = c[:, header.index(name)]
        assert np.max(np.abs(col - res[name])) <= 1e-12 * max(1.0, np.max(np.abs(col))), name


def test_c_adaptive_closed_loop_is_the_python_run(built: Path) -> None:
    # the ABI's joint plant with the adaptive pair (VstPlantConfig.integrator, rtol, atol)
    # is simulate's with the same integrator: one vst_plant_step per control period
    tol = {"rtol": 1e-8, "atol": 1e-10}
    res = simulate("vs_joint", vs.ControllerSpec(kind="state-feedback", design="paper"),
                   preset=0.1, reference=Step(0.0, 0.5, 0.5, 0.5), duration=3.0,
                   integrator="adaptive", **tol)  # fmt: skip
    picks = ("--integrator", "adaptive", "--rtol", str(tol["rtol"]), "--atol", str(tol["atol"]))
    header, c = _csv(_run(built / "closed_loop", *ARGS, "--design", "paper", *picks))
    for name in ("q", "theta", "tau_m", "kp", "ks", "E_pot", "E_kin", "E_diss", "W_in"):
        col = c[:, header.index(name)]
        assert np.max(np.abs(col - res[name])) <= 1e-12 * max(1.0, np.max(np.abs(col))), name
    # the integrator reached the plant: RK4's run is another (near) trajectory
    rk4 = _csv(_run(built / "closed_loop", *ARGS, "--design", "paper"))[1]
    q = header.index("q")
    assert 0.0 < np.max(np.abs(rk4[:, q] - c[:, q])) < 1e-7


def test_the_abi_default_budget_stays_near_the_unbounded_run(built: Path) -> None:
    # the ABI's default budget (a bounded worst case per step) against the CLI's unbounded
    # optimiser (the example's default): the bounds bind on this scenario, so the runs
    # differ, but the bounded one still follows the step
    header, free = _csv(_run(built / "closed_loop", *ARGS))
    bounded = _csv(_run(built / "closed_loop", *ARGS, "--budget", "-1"))[1]  # the ABI's
    q = header.index("q")
    gap = np.max(np.abs(bounded[:, q] - free[:, q]))
    assert 0.0 < gap < 0.01 * 0.5
    assert abs(bounded[-1, q] - 0.5) < 1e-3


def test_cpp_wrapper_example_reproduces_the_c_example(built: Path) -> None:
    c = _run(built / "closed_loop", *ARGS)
    cpp = _run(ROOT / "examples" / "cpp" / "closed_loop_cpp", *ARGS)
    assert cpp == c


def test_c_error_handling(built: Path) -> None:
    out = _run(built / "error_handling")
    assert out.strip().endswith(" 0 failures"), out
    assert int(out.split()[-4]) >= 100  # the number of checks


def test_closed_loop_reports_bad_input(built: Path) -> None:
    out = subprocess.run([str(built / "closed_loop"), "--joint", "nope"], capture_output=True,
                         text=True, timeout=60)  # fmt: skip
    assert out.returncode == 2
    assert "VST_ERR_UNKNOWN_NAME" in out.stderr and len(out.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "robot_name, kind, controller",
    [
        ("arm7", "modal", "modal"),
        ("planar_2r", "state-feedback", "state-feedback"),
        ("planar_2r", "pd", "pd"),
    ],
)
def test_c_robot_loop_is_the_python_robot_run(built: Path, robot_name, kind, controller):
    """examples/c/robot_loop (robot, controller and plant through the ABI) ends where
    vs.simulate(robot, ...) ends, to 1e-9 rad on every link."""
    import varistiff as vs

    arm = vs.robot(robot_name, joints="vs_joint")
    out = _run(
        built / "robot_loop",
        str(arm.urdf),
        "--controller",
        kind,
        "--preset",
        "0.5",
        "--amplitude",
        "0.2",
        "--duration",
        "1.5",
    )
    q_c = np.array([float(v) for v in out.splitlines()[0].split()[1:]])
    # the ABI's controller without a period is the continuous design
    r = vs.simulate(
        arm,
        controller,
        preset=0.5,
        reference="step",
        amplitude=0.2,
        t0=0.2,
        move_duration=0.5,
        duration=1.5,
        sampling_aware=False,
    )
    assert r.completed, r.error
    q_py = r.joint("q")[:, -1]
    assert np.max(np.abs(q_c - q_py)) < 1e-9, (q_c, q_py)
    assert "step_us p50" in out


def test_c_robot_loop_times_the_observer_and_its_residual_is_pythons(built: Path) -> None:
    """The collision observer in the C real-time loop (robot_loop --observer): it changes no
    command (the same final links, bit for bit), each step is timed, a collision-free move
    detects nothing, and the largest residual is the one of vs.simulate's observer on the
    same run."""
    arm = vs.robot("arm7", joints="vs_joint")
    args = (str(arm.urdf), "--controller", "modal", "--preset", "0.5", "--amplitude", "0.2",
            "--duration", "1.5")  # fmt: skip
    plain = _run(built / "robot_loop", *args)
    observed = _run(built / "robot_loop", *args, "--observer", "50", "--threshold", "1")
    assert observed.splitlines()[0] == plain.splitlines()[0]
    line = next(ln for ln in observed.splitlines() if ln.startswith("observer_us"))
    words = line.split()
    p50, p99, worst = float(words[2]), float(words[4]), float(words[6])
    assert 0.0 < p50 <= p99 <= worst
    assert line.endswith("detected no"), line
    r_c = float(words[words.index("max_abs_residual") + 1])
    r = vs.simulate(arm, "modal", preset=0.5, reference="step", amplitude=0.2, t0=0.2,
                    move_duration=0.5, duration=1.5, sampling_aware=False,
                    observer=vs.Observer(gain=50.0, threshold=1.0))  # fmt: skip
    assert r.completed, r.error
    r_py = max(float(np.max(np.abs(r[f"r_{i + 1}"]))) for i in range(arm.n))
    assert r_py > 1e-6  # a residual to compare: the full model's motor-link coupling
    assert abs(r_c - r_py) <= 1e-6 * r_py + 1e-9, (r_c, r_py)


@pytest.mark.parametrize(
    "robot_name, kind, controller",
    [
        ("arm7", "modal", "modal"),
        ("planar_2r", "state-feedback", "state-feedback"),
        ("planar_2r", "pd", "pd"),
    ],
)
def test_cpp_robot_loop_is_the_python_robot_run(built: Path, robot_name, kind, controller):
    """examples/cpp/robot_loop (the C++ wrapper's Robot, RobotController, RobotPlant) ends
    where vs.simulate(robot, ...) ends, to 1e-9 rad on every link."""
    arm = vs.robot(robot_name, joints="vs_joint")
    out = _run(ROOT / "examples" / "cpp" / "robot_loop_cpp", str(arm.urdf), "--controller",
               kind, "--preset", "0.5", "--amplitude", "0.2", "--duration", "1.5")  # fmt: skip
    q_cpp = np.array([float(v) for v in out.splitlines()[0].split()[1:]])
    # the ABI's controller without a period is the continuous design
    r = vs.simulate(arm, controller, preset=0.5, reference="step", amplitude=0.2, t0=0.2,
                    move_duration=0.5, duration=1.5, sampling_aware=False)  # fmt: skip
    assert r.completed, r.error
    q_py = r.joint("q")[:, -1]
    assert q_cpp.shape == q_py.shape == (len(arm.joints),)
    assert np.max(np.abs(q_cpp - q_py)) < 1e-9, (q_cpp, q_py)
    assert "step_us p50" in out


@pytest.mark.parametrize("kind", ["state-feedback", "modal", "fixed-gain", "pd"])
def test_cpp_robot_loop_reproduces_the_c_robot_loop(built: Path, kind: str) -> None:
    # every robot controller kind of the core, through the C ABI's one spec entry point
    urdf = str(vs.robot("planar_2r", joints="vs_joint").urdf)
    args = (urdf, "--controller", kind, "--duration", "1.0")
    cpp = ROOT / "examples" / "cpp" / "robot_loop_cpp"
    q_c = np.array([float(v) for v in _run(built / "robot_loop", *args).split()[1:3]])
    q_cpp = np.array([float(v) for v in _run(cpp, *args).split()[1:3]])
    assert np.max(np.abs(q_cpp - q_c)) < 1e-9, (q_cpp, q_c)
    assert np.max(np.abs(q_c)) > 0.1  # the arm moved


@pytest.mark.parametrize(
    "kind, controller", [("modal", "modal"), ("state-feedback", "state-feedback")]
)
def test_c_and_cpp_robot_loop_run_the_sampling_aware_design(built: Path, kind, controller):
    """the spec's sampling_aware = true (C and C++) on arm7
    at the stiffest preset: both end where vs.simulate(..., sampling_aware=True) ends, to
    1e-9 rad on every link, and away from the continuous design's end (its wrist
    limit-cycles at 1 kHz there)."""
    arm = vs.robot("arm7", joints="vs_joint")
    args = (str(arm.urdf), "--controller", kind, "--preset", "1.0", "--amplitude", "0.1",
            "--duration", "1.5", "--sampling-aware", "1")  # fmt: skip
    cpp = ROOT / "examples" / "cpp" / "robot_loop_cpp"
    q_c, q_cpp = (
        np.array([float(v) for v in _run(exe, *args).splitlines()[0].split()[1:]])
        for exe in (built / "robot_loop", cpp)
    )
    kw = dict(preset=1.0, reference="step", amplitude=0.1, t0=0.2, move_duration=0.5, duration=1.5)
    aware = vs.simulate(arm, controller, sampling_aware=True, **kw)
    plain = vs.simulate(arm, controller, sampling_aware=False, **kw)
    q_py = aware.joint("q")[:, -1]
    assert np.max(np.abs(q_c - q_py)) < 1e-9, (q_c, q_py)
    assert np.max(np.abs(q_cpp - q_c)) < 1e-9, (q_cpp, q_c)
    assert np.max(np.abs(plain.joint("q")[:, -1] - q_py)) > 1e-9


def test_cpp_robot_loop_reports_bad_input(built: Path, tmp_path: Path) -> None:
    # the wrapper throws varistiff::Error (status and message) on a failed create
    exe = str(ROOT / "examples" / "cpp" / "robot_loop_cpp")
    for args, status in [((str(tmp_path / "missing.urdf"),), "VST_ERR_INVALID_ARGUMENT"),
                         ((str(vs.robot("planar_2r").urdf), "--joint", "nope"),
                          "VST_ERR_UNKNOWN_NAME")]:  # fmt: skip
        out = subprocess.run([exe, *args], capture_output=True, text=True, timeout=60)
        assert out.returncode == 1, out.stdout
        assert status in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr

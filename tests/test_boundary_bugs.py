"""One test per bug of issue 10 part 4, each one that would have caught it."""

from __future__ import annotations

import ast
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import varistiff as vs
from varistiff import _core
from varistiff.cli import build_parser
from varistiff.results.joint import COLUMNS, UNITS

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "python" / "varistiff"


def test_constant_torque_starts_at_t0():
    r = vs.simulate(
        "vs_joint", "none", disturbance=vs.ConstantTorque(tau=2.0, t0=0.3), duration=0.6
    )
    before, after = r.t < 0.3 - 1e-9, r.t >= 0.3 - 1e-9
    np.testing.assert_array_equal(r.tau_ext[before], 0.0)
    np.testing.assert_array_equal(r.tau_ext[after], 2.0)
    np.testing.assert_array_equal(r.q[before], 0.0)  # nothing moves before the torque
    assert abs(r.q[-1]) > 1e-4
    default = vs.simulate("vs_joint", "none", disturbance=vs.ConstantTorque(2.0), duration=0.1)
    np.testing.assert_array_equal(default.tau_ext, 2.0)  # t0 defaults to 0


def test_smooth_pulse_is_the_documented_raised_cosine():
    amp, t0, width = 3.0, 0.1, 0.1
    r = vs.simulate(
        "qa_joint", "pd", disturbance=vs.Pulse(amp, t0, width=width), duration=0.3
    )
    u = (r.t - t0) / width
    inside = (u >= 0) & (u < 1)
    want = np.where(inside, amp * 0.5 * (1 - np.cos(2 * np.pi * u)), 0.0)
    np.testing.assert_allclose(r.tau_ext, want, atol=1e-12)
    half_sine = np.where(inside, amp * np.sin(np.pi * u), 0.0)
    assert np.max(np.abs(r.tau_ext - half_sine)) > 0.5  # the shape is not a half-sine
    assert "raised cosine" in vs.Pulse.__doc__ and "half-sine" not in vs.Pulse.__doc__
    rect = vs.simulate(
        "qa_joint",
        "pd",
        disturbance=vs.Pulse(amp, t0, width=width, shape="rectangular"),
        duration=0.3,
    )
    np.testing.assert_array_equal(rect.tau_ext, np.where(inside, amp, 0.0))


def test_the_signal_names_are_the_cores():
    # the table's lines: `Variant "name" ["unit"] "description"` in signals.rs
    src = (ROOT / "crates/varistiff-core/src/signals.rs").read_text()
    block = src[src.index("signal_table! {") :]
    rust = tuple(re.findall(r'^    [A-Z]\w* "([^"]+)" \["', block, re.M))
    assert COLUMNS == rust == tuple(_core.SIGNAL_NAMES)
    assert tuple(n for n, _, _ in _core.SIGNALS) == COLUMNS
    assert set(UNITS) == set(COLUMNS) and UNITS["k_phi"] == "N m/rad"
    r = vs.simulate("vs_joint", duration=0.01)
    assert tuple(r) == COLUMNS and len(r) == len(rust)
    for name in ("sigma_d", "tau_d", "W_in"):  # the three Python used to drop
        assert r[name].shape == r.t.shape


def _imports(path: Path) -> set[str]:
    """Absolute names of every module ``path`` imports (relative imports resolved)."""
    module = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join([*parts, base] if base else parts)
            out.add(base)
            out.update(f"{base}.{a.name}" for a in node.names)
    return out


def test_the_library_never_imports_the_cli():
    offenders = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE)
        if rel.parts[0] == "cli" or rel.name == "__main__.py":
            continue  # the CLI itself and `python -m varistiff`, its entry point
        bad = {m for m in _imports(path) if m == "varistiff.cli" or m.startswith("varistiff.cli.")}
        if bad:
            offenders[str(rel)] = sorted(bad)
    assert not offenders, offenders
    # the checker itself sees a relative import of the CLI
    assert "varistiff.cli._common" in _imports(PACKAGE / "cli" / "bench_cmd.py")


def test_one_default_model_in_the_core():
    core = _core.config_defaults()["plant"]["model"]
    assert core == "full"
    parser = build_parser()
    args = parser.parse_args(["simulate", "--joint", "vs_joint", "--out", "x"])
    assert args.model == core
    cfg = _core.config_defaults()["config"]
    assert args.duration == cfg["duration"]
    assert (args.control_rate, args.physics_rate) == (1 / cfg["control_dt"], 1 / cfg["physics_dt"])
    kw = dict(reference=vs.Step(0.0, 0.3, 0.05, 0.2), duration=0.3)
    default = vs.simulate("vs_joint", **kw)
    assert default.params["model"] == core
    np.testing.assert_array_equal(default.q, vs.simulate("vs_joint", model="full", **kw).q)
    assert not np.array_equal(default.q, vs.simulate("vs_joint", model="reduced", **kw).q)


def test_the_paper_scenarios_say_they_use_the_reduced_model():
    from varistiff.paper import scenarios

    assert scenarios.MODEL == "reduced"
    r = scenarios.impact("pd")
    assert r.params["model"] == "reduced"


@pytest.fixture(scope="module")
def installed_copy(tmp_path_factory) -> Path:
    """The package alone, as a wheel installs it: no repository around it."""
    site = tmp_path_factory.mktemp("site")
    shutil.copytree(PACKAGE, site / "varistiff", ignore=shutil.ignore_patterns("__pycache__"))
    return site


def _run_installed(site: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "varistiff", *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=site,
        env={"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"},
    )


def test_the_installed_copy_is_the_one_imported(installed_copy):
    out = subprocess.run(
        [sys.executable, "-c", "import varistiff; print(varistiff.__file__)"],
        capture_output=True,
        text=True,
        cwd=installed_copy,
        env={"PYTHONPATH": str(installed_copy)},
    )
    assert out.stdout.strip().startswith(str(installed_copy)), out


def test_bench_outside_a_clone_says_so_in_one_line(installed_copy):
    help_ = _run_installed(installed_copy, "bench", "--help")
    assert help_.returncode == 0 and "--quick" in help_.stdout, help_.stderr
    out = _run_installed(installed_copy, "bench", "--quick", "--json")
    assert out.returncode == 2, out.stderr
    assert out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "source checkout" in lines[0], out.stderr


def test_bench_help_from_outside_the_repository(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "varistiff", "bench", "--help"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert out.returncode == 0 and "--quick" in out.stdout, out.stderr


def test_fixed_gains_are_designed_on_the_controllers_model_not_the_plant():
    """The gains of "fixed-gain" used to be designed on the simulated plant's element even
    when the controller had its own model (``controller_joint``): a leak of the true plant
    into the controller, which changed the robustness study's fixed-gain results."""
    from varistiff.studies.robustness import scaled_element

    nominal = vs.joint("qa_joint")
    i = nominal.inertias
    stiffer = vs.Joint(
        scaled_element(nominal.element, 1.3),
        j_theta=i["J_theta"],
        j_q=i["J_q"],
        j_c=i["J_c"],
        j_r=i["J_r"],
        j_sigma=i["J_sigma"],
        gear_ratio=i["gear_ratio"],
    )
    kw = dict(preset=0.5, duration=0.05)
    own = vs.simulate(nominal, "fixed-gain", **kw)
    modelled = vs.simulate(stiffer, "fixed-gain", controller_joint=nominal, **kw)
    plant_design = vs.simulate(stiffer, "fixed-gain", **kw)
    for g in ("kp", "kd", "kt", "ks"):
        np.testing.assert_array_equal(modelled[g], own[g])
    assert plant_design.kp[0] != own.kp[0]

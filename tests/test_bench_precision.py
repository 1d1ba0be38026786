"""`varistiff bench --precision` (issue 31): the JSON has every case, row field and ratio;
errors shrink with the tolerance (ours adaptive and SciPy DOP853 on the joint, ours on the
2R free swing); the equal-error rule; bad option combinations exit 2 with one line. No
timing is asserted (the machine is shared)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

for mod in ("scipy", "mujoco"):
    pytest.importorskip(mod)

from varistiff.bench import baselines as bench  # noqa: E402
from varistiff.bench import precision as bench_precision  # noqa: E402
from varistiff.cli import main  # noqa: E402

# one xdist worker runs this module (scripts/test.sh: --dist loadgroup), so that its
# module-scoped fixture is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("test_bench_precision")

CASES = ("joint_step_100", "joint_step_10", "joint_free", "planar_2r_free", "planar_2r_move",
         "arm7_move")
TARGETS = (
    "single joint 100 % step: SciPy DOP853 / ours at equal error (<= 1e-8 rad)",
    "single joint 100 % step: MuJoCo from Python / ours at equal error (<= 1e-8 rad)",
    "single joint 100 % step: default rk4 10 kHz / ours adaptive (<= 1e-8 rad)",
    "arm7 move: default rk4 10 kHz / ours adaptive (<= 1e-6 rad)",
)


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "varistiff", "bench", *args],
                          capture_output=True, text=True, timeout=300, cwd=ROOT)


def _baselines_on_path() -> None:
    """``benchmarks.baselines`` importable (without ``benchmarks.compare``'s imports)."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))


@pytest.fixture(scope="module")
def quick_json() -> dict:
    p = _cli("--precision", "--quick", "--json")
    assert p.returncode == 0, p.stderr[-2000:]
    return json.loads(p.stdout)


@pytest.mark.slow
def test_quick_json_has_every_section_and_ratio(quick_json):
    for key in ("machine", "settings", "cases", "ratios", "targets", "total_wall_s"):
        assert key in quick_json, key
    m = quick_json["machine"]
    assert m["cores_usable"] >= 1 and m["loadavg_1min"] is not None
    assert quick_json["settings"]["quick"] is True
    assert set(quick_json["cases"]) == set(CASES)
    families = set()
    for name, case in quick_json["cases"].items():
        assert case["rows"], name
        for r in case["rows"]:
            assert set(r) == {"family", "setting", "error", "error_end", "cost_per_sim_s",
                              "evaluations"}
            assert r["error"] >= r["error_end"] >= 0.0 and r["cost_per_sim_s"] > 0
            families.add(r["family"])
        assert any(r["setting"] == bench_precision.DEFAULT for r in case["rows"]), name
    assert {"ours rk4", "ours adaptive", "scipy DOP853", "scipy Radau", "scipy LSODA",
            "mujoco RK4", "mujoco implicitfast"} <= families
    assert set(TARGETS) == set(quick_json["targets"])
    for name, v in quick_json["ratios"].items():
        assert set(v) == {"value", "at_error", "other", "ours", "target", "op", "met"}, name
        assert v["value"] is None or v["value"] > 0
        assert v["met"] in (True, False, None)
        if v["target"] is not None and v["value"] is not None:
            assert v["met"] is (v["value"] >= v["target"])
    fig = bench_precision.figure(quick_json)  # the diagram draws every case
    assert sum(1 for ax in fig.axes if ax.lines) == len(CASES)
    # the references agree with the independent checks far below the errors compared
    for name in ("joint_step_100", "joint_step_10", "planar_2r_move", "arm7_move"):
        assert quick_json["cases"][name]["reference_check"]["value"] < 1e-10, name


def test_errors_shrink_with_the_tolerance_on_the_joint():
    """A physics check: the joint released from 0.2 rad with the controller off, logged at
    10 Hz so the tolerance sets the step."""
    _baselines_on_path()
    case = bench_precision.joint_free(quick=True, repeats=1, say=lambda _m: None,
                                      scipy_runs=[("DOP853", t) for t in (1e-5, 1e-7, 1e-9)])
    for family in ("ours adaptive", "scipy DOP853"):
        rows = sorted((r for r in case["rows"] if r["family"] == family),
                      key=lambda r: -float(r["setting"].split()[-1]))
        errs = [r["error"] for r in rows]
        assert len(errs) >= 3, family
        assert all(b < 0.2 * a for a, b in zip(errs, errs[1:], strict=False)), (family, errs)
        for r in rows:  # within 100x of the tolerance (measured: below 30x)
            assert r["error"] < 100 * float(r["setting"].split()[-1]), r
    # the 10 kHz default sits at the floor of the comparison
    default = next(r for r in case["rows"] if r["setting"] == bench_precision.DEFAULT)
    assert default["error"] < 1e-10


def test_errors_shrink_with_the_tolerance_on_the_2r_free_swing():
    pytest.importorskip("pinocchio")
    _baselines_on_path()
    case = bench_precision.planar_2r_free(quick=True, repeats=1, say=lambda _m: None,
                                          scipy_runs=[("DOP853", 1e-7)])
    rows = sorted((r for r in case["rows"] if r["family"] == "ours adaptive"),
                  key=lambda r: -float(r["setting"].split()[-1]))
    errs = [r["error"] for r in rows]
    assert all(b < 0.2 * a for a, b in zip(errs, errs[1:], strict=False)), errs
    mj = [r for r in case["rows"] if r["family"] == "mujoco RK4"]
    assert mj and mj[0]["error"] < 1e-4  # the plugin integrates the same arm


def test_equal_error_takes_the_cheapest_run_at_or_below_the_target():
    rows = [
        {"family": "scipy DOP853", "setting": "a", "error": 1e-6, "cost_per_sim_s": 1.0},
        {"family": "scipy DOP853", "setting": "b", "error": 1e-9, "cost_per_sim_s": 4.0},
        {"family": "ours rk4", "setting": "c", "error": 1e-7, "cost_per_sim_s": 0.01},
        {"family": "ours adaptive", "setting": "d", "error": 1e-10, "cost_per_sim_s": 0.02},
    ]
    scipy = bench_precision._is("scipy")
    ours = bench_precision._is("ours")
    r = bench_precision.equal_error_ratio(rows, scipy, ours, 1e-8)
    assert (r["other"], r["ours"], r["value"]) == ("b", "d", 200.0)
    r = bench_precision.equal_error_ratio(rows, scipy, ours, 1e-6)
    assert (r["other"], r["ours"], r["value"]) == ("a", "c", 100.0)
    # the baseline never reaches 1e-12: compared at its own best error
    r = bench_precision.equal_error_ratio(rows, scipy, ours, 1e-12)
    assert (r["at_error"], r["other"], r["ours"]) == (1e-9, "b", "d")
    # ours never reaches the baseline's error: no ratio
    r = bench_precision.equal_error_ratio(rows[:2] + rows[2:3], scipy, ours, 1e-9)
    assert r["value"] is None


@pytest.mark.parametrize(
    "args", [["--precision", "--no-arm"], ["--precision", "--clock", "bogus"],
             ["--precision", "--quick", "extra"], ["--plot", "wp.png"]]
)
def test_bad_option_combinations_exit_2_with_one_line(args, capsys):
    with pytest.raises(SystemExit) as exc:  # argparse errors exit; ours return 2
        raise SystemExit(main(["bench", *args]))
    assert exc.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines


def test_outside_a_checkout_is_one_line_and_exit_2(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(bench, "_candidate_roots", lambda: [tmp_path])
    assert main(["bench", "--precision", "--quick"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "benchmarks" in lines[0], lines

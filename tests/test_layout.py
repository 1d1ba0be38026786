"""The package's layout by layer (issue 25, docs/architecture.md): the top level holds only
the entry points, the errors and the subpackages, and every module path from before the
move still imports, as the moved module itself."""

from __future__ import annotations

import importlib
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import varistiff as vs

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "varistiff"
TOP_LEVEL = {"__init__.py", "__main__.py", "errors.py", "paths.py", "_core.pyi"}


def test_the_top_level_holds_only_entry_points_errors_and_subpackages():
    modules = {p.name for p in PACKAGE.glob("*.py*") if not p.name.endswith(".so")}
    assert modules <= TOP_LEVEL, sorted(modules - TOP_LEVEL)


def test_every_old_module_path_names_an_existing_module():
    for old, new in vs._MOVED.items():
        assert (PACKAGE / (new.replace(".", "/") + ".py")).is_file(), (old, new)
        assert not (PACKAGE / f"{old}.py").exists(), old


@pytest.mark.parametrize("old", sorted(vs._ALIASED))
def test_an_old_module_path_is_the_moved_module(old):
    new = importlib.import_module(f"varistiff.{vs._MOVED[old]}")
    assert importlib.import_module(f"varistiff.{old}") is new
    assert new.__name__ == new.__spec__.name == f"varistiff.{vs._MOVED[old]}"
    assert getattr(vs, old) is new or old == "robot"


def test_old_imports_as_the_docs_wrote_them():
    from varistiff.results import COLUMNS, SimulationResult
    from varistiff.scenario import Step
    from varistiff.simulation import ControllerSpec

    assert Step is vs.Step and ControllerSpec is vs.ControllerSpec
    assert SimulationResult is vs.SimulationResult and COLUMNS == vs.results.joint.COLUMNS
    assert vs.control.GainBounds is vs.model.control.GainBounds
    from varistiff.bench import import_compare
    from varistiff.bench.baselines import import_compare as new

    assert import_compare is new


def test_the_aliases_are_lazy_and_leave_vs_robot_the_function():
    """A fresh interpreter: ``import varistiff`` loads no study or benchmark; importing one
    by its old path loads it then; ``import varistiff.robot`` (the module) leaves
    ``vs.robot`` the loader function."""
    code = textwrap.dedent("""
        import sys
        import varistiff as vs
        assert "varistiff.bench.arm" not in sys.modules
        assert "varistiff.studies.collision" not in sys.modules
        import varistiff.bench_arm as old
        assert old is sys.modules["varistiff.bench.arm"] is sys.modules["varistiff.bench_arm"]
        import varistiff.robot
        from varistiff.robot import simulate_robot
        assert callable(vs.robot) and not isinstance(vs.robot, type(sys))
        assert simulate_robot is vs.sim.robot.simulate_robot
        print("ok")
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_an_unknown_name_is_still_an_attribute_error():
    with pytest.raises(AttributeError):
        vs.no_such_module  # noqa: B018
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("varistiff.no_such_module")

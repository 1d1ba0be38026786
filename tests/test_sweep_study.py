"""Study files of ``varistiff sweep`` (docs/sweeps.md): parsing, round trip, the cases they
make, and every malformed file giving one line and exit status 2 from the CLI."""

from __future__ import annotations

import math

import pytest
import varistiff as vs
from varistiff.cli import main
from varistiff.files import joint_file
from varistiff.sweep import StudyError, load_study, loads_study
from varistiff.sweep import study as S
from varistiff.sweep.robustness_kind import robustness_study, study_file
from varistiff.sweep.run import case_config, joint_kwargs

GOOD = """\
schema_version = 1
name = "demo"

[system]
joint = "qa_joint"

[scenario]
duration = 1.5
model = "reduced"

[controller]
kind = "state-feedback"
bounds = { max = [1e4, 500.0, 10.0, 1.0] }

[grid]
"scenario.preset" = [0.25, 0.5, 1.0]
controller.damping = [0.0, 0.05]

[random]
seed = 3
draws = 4

[random.params]
"joint.inertias.J_q" = { uniform = [0.4, 0.6] }
"controller.delay_steps" = { integers = [0, 2] }
"scenario.reference" = { choice = ["step", "ramp"] }
"""


def test_parse_and_cases():
    s = loads_study(GOOD, "demo.toml")
    assert s.n_cases == 3 * 2 * 4
    assert s.swept == [
        "scenario.preset", "controller.damping", "joint.inertias.J_q",
        "controller.delay_steps", "scenario.reference",
    ]
    # grid in C order (last key fastest), draws innermost
    assert [s.case(i).values["scenario.preset"] for i in (0, 7, 8, 23)] == [0.25, 0.25, 0.5, 1.0]
    assert [s.case(i).values["controller.damping"] for i in (0, 3, 4, 8)] == [0, 0, 0.05, 0]
    for i in range(s.n_cases):
        v = s.case(i).values
        assert 0.4 <= v["joint.inertias.J_q"] <= 0.6
        assert v["controller.delay_steps"] in (0, 1, 2)
        assert v["scenario.reference"] in ("step", "ramp")
    # a case depends on its id and the seed only, never on what else runs
    again = loads_study(GOOD.replace("draws = 4", "draws = 4\n"), "other.toml")
    assert [again.case(i) for i in range(s.n_cases)] == [s.case(i) for i in range(s.n_cases)]
    seeds = {s.case(i).seed for i in range(s.n_cases)}
    assert len(seeds) == s.n_cases
    other = loads_study(GOOD.replace("seed = 3", "seed = 4"), "demo.toml")
    assert other.case(5).values != s.case(5).values
    with pytest.raises(IndexError):
        s.case(s.n_cases)


def test_case_config_reaches_the_simulation():
    s = loads_study(GOOD, "demo.toml")
    case = s.case(13)
    kw = joint_kwargs(case_config(s, case))
    assert kw["joint"].J_q == pytest.approx(case.values["joint.inertias.J_q"], rel=0, abs=0)
    assert kw["preset"] == case.values["scenario.preset"]
    assert kw["controller"].damping == case.values["controller.damping"]
    assert kw["controller"].delay_steps == case.values["controller.delay_steps"]
    assert kw["controller"].bounds.max == (1e4, 500.0, 10.0, 1.0)
    assert type(kw["reference"]).__name__.lower() == case.values["scenario.reference"]
    assert kw["model"] == "reduced" and kw["duration"] == 1.5
    # the other joint parameters are the built-in joint's
    nominal = vs.joint("qa_joint")
    assert kw["joint"].J_theta == nominal.J_theta
    assert kw["joint"].element.params() == nominal.element.params()


def test_round_trip(tmp_path):
    s = loads_study(GOOD, "demo.toml")
    path = tmp_path / "again.toml"
    path.write_text(S.dumps(s))
    back = load_study(path)
    assert back.digest() == s.digest()
    assert [back.case(i) for i in range(s.n_cases)] == [s.case(i) for i in range(s.n_cases)]
    assert back.base == s.base and back.grid == s.grid and back.draws_spec == s.draws_spec


def test_joint_file_and_relative_path(tmp_path):
    j = vs.joint("vs_joint")
    (tmp_path / "joints").mkdir()
    joint_file.save(j, tmp_path / "joints" / "mine.toml")
    text = GOOD.replace('joint = "qa_joint"', 'joint = "joints/mine.toml"').replace(
        '"joint.inertias.J_q" = { uniform = [0.4, 0.6] }',
        '"joint.element.k" = { uniform = [1, 2] }',
    )
    (tmp_path / "study.toml").write_text(text)
    s = load_study(tmp_path / "study.toml")
    assert s.joint_tables == joint_file.to_dict(j)
    assert 1.0 <= s.case(0).values["joint.element.k"] <= 2.0


def test_robot_study():
    s = loads_study(
        'schema_version = 1\n[system]\nrobot = "planar_2r"\njoints = "qa_joint"\n'
        '[controller]\nkind = "pd"\n[grid]\n"controller.kp" = [100.0, 200.0]\n',
        "arm.toml",
    )
    assert s.system == "robot" and "<robot" in s.robot_urdf and s.n_cases == 2
    assert s.metrics == S.METRICS["robot"]


def test_shipped_robustness_study():
    s = load_study(study_file())
    assert s.kind == "robustness" and s.n_cases == 3 * 50
    t = robustness_study("vs_joint", 7, 9)
    assert (t.n_cases, t.seed, t.draws, t.system_label) == (21, 9, 7, "vs_joint")
    assert t.case(7).values == {"controller": "pd", "draw": 0}


# Malformed study files: (text, words the one line must hold) ------------------------------
BAD = {
    "missing_schema_version": (
        GOOD.replace("schema_version = 1\n", ""), ["schema_version", "missing"]
    ),
    "missing_system": (
        GOOD.replace('[system]\njoint = "qa_joint"\n', ""), ["system", "missing"]
    ),
    "missing_draws_robustness": (
        'schema_version = 1\nkind = "robustness"\n[system]\njoint = "qa_joint"\n',
        ["random.draws", "missing", "[1, 100000]"],
    ),
    "unknown_top_key": ("colour = 1\n" + GOOD, ["colour", "unknown", "valid keys"]),
    "unknown_scenario_key": (
        GOOD.replace("duration = 1.5", "durration = 1.5"), [":8:", "scenario.durration", "unknown"]
    ),
    "unknown_grid_field": (
        GOOD.replace('"scenario.preset" = [', '"scenario.presett" = ['),
        [":16:", "grid.scenario.presett", "names no field", "scenario.preset"],
    ),
    "wrong_type": (GOOD.replace("duration = 1.5", 'duration = "long"'),
                   [":8:", "scenario.duration", "wrong type", "a number"]),
    "wrong_type_grid": (
        GOOD.replace("controller.damping = [0.0, 0.05]", "controller.damping = 0.1"),
        [":17:", "grid.controller.damping", "wrong type", "array"],
    ),
    "out_of_range": (GOOD.replace("[0.25, 0.5, 1.0]", "[0.25, 1.5]"),
                     [":16:", "grid.scenario.preset", "1.5", "outside", "[0, 1]"]),
    "out_of_range_draws": (GOOD.replace("draws = 4", "draws = 0"),
                           [":21:", "random.draws", "outside", "[1, 1e+06]"]),
    "bad_choice": (GOOD.replace('model = "reduced"', 'model = "exact"'),
                   [":9:", "scenario.model", "'exact'", "'full', 'reduced'"]),
    "bad_distribution": (
        GOOD.replace("{ uniform = [0.4, 0.6] }", "{ beta = [0.4, 0.6] }"),
        [":24:", "random.params.joint.inertias.J_q", "wrong type", "uniform, normal"],
    ),
    "bad_schema_version": (GOOD.replace("schema_version = 1", "schema_version = 2"),
                           [":1:", "schema_version", "= 2", "not supported", "[1, 1]"]),
    "not_toml": ("schema_version = 1\n[system\njoint = 'x'\n", ["not a valid TOML", "line 2"]),
    "unknown_joint": (GOOD.replace('"qa_joint"', '"no_such_joint"'),
                      [":5:", "system.joint", "vs_joint"]),
    "grid_and_random": (
        GOOD + '"controller.damping" = { uniform = [0.0, 0.1] }\n',
        ["random.params.controller.damping", "grid"],
    ),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_malformed_study_one_line_exit_2(name, tmp_path, capsys):
    text, words = BAD[name]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(StudyError):
        load_study(path)
    code = main(["sweep", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert str(path) in err, err
    for w in words:
        assert w in err, (w, err)
    assert not (tmp_path / "out").exists()  # nothing written for a bad study


def test_study_error_is_typed():
    with pytest.raises(StudyError) as info:
        loads_study(GOOD.replace("[0.25, 0.5, 1.0]", "[0.25, 1.5]"), "x.toml")
    e = info.value
    assert isinstance(e, vs.ParameterError)
    assert (e.parameter, e.value, e.valid_min, e.valid_max) == ("grid.scenario.preset", 1.5, 0, 1)


def test_missing_file_and_bad_options(tmp_path, capsys):
    assert main(["sweep", str(tmp_path / "none.toml"), "--out", str(tmp_path)]) == 2
    assert "cannot read the study file" in capsys.readouterr().err
    good = tmp_path / "s.toml"
    good.write_text(GOOD)
    for opt in (["--workers", "0"], ["--chunk-size", "x"]):
        assert main(["sweep", str(good), "--out", str(tmp_path / "o"), *opt]) == 2
        assert capsys.readouterr().err.count("\n") == 1


def test_drawn_value_outside_the_field_is_that_case_error():
    s = loads_study(
        GOOD.replace("{ uniform = [0.4, 0.6] }", "{ normal = [0.5, 0.2] }").replace(
            "draws = 4", "draws = 200"
        ),
        "n.toml",
    )
    bad = [c for c in (s.case(i) for i in range(s.n_cases)) if c.values["joint.inertias.J_q"] <= 0]
    assert math.isfinite(s.case(0).values["joint.inertias.J_q"])
    # J_q <= 0 is caught by the joint's constructor when the case is built: a ParameterError
    for c in bad[:1]:
        with pytest.raises(vs.ParameterError):
            joint_kwargs(case_config(s, c))


def test_error_with_control_characters_stays_one_line(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(GOOD.replace('"scenario.preset" = [', '"scenario.\\u001epreset" = ['))
    assert main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "\\x1e" in err, err


def test_out_dir_holding_a_sweep(tmp_path, capsys):
    from varistiff.sweep.run import _row
    from varistiff.sweep.store import Store

    s = loads_study(GOOD, "demo.toml")
    out = tmp_path / "out"
    Store(out, s)
    Store(out, loads_study(GOOD.replace("seed = 3", "seed = 4"), "d.toml"))  # no parts yet
    store = Store(out, s)
    store.write_chunk([_row(s, s.case(0)), _row(s, s.case(1))], {})
    assert store.done_ids() == {0, 1}
    with pytest.raises(StudyError, match="holds a sweep already"):
        Store(out, s)
    with pytest.raises(StudyError, match="different study"):
        Store(out, loads_study(GOOD.replace("seed = 3", "seed = 4"), "d.toml"), resume=True)
    assert Store(out, s, resume=True).done_ids() == {0, 1}
    path = tmp_path / "s.toml"
    path.write_text(GOOD)
    assert main(["sweep", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--resume" in err
    table = Store(out, s, resume=True).merge()
    assert table.column("case_id").to_pylist() == [0, 1]


def test_a_robot_study_sweeps_the_total_stiffness():
    """controller.k_tot (and gravity_compensation) of a robot study reach the run: each
    case's metrics equal a direct run with that k_tot, and the cases differ."""
    from varistiff.sim.robot import robot, simulate_robot
    from varistiff.sweep.run import _robot_metrics, run_chunk

    s = loads_study(
        'schema_version = 1\n[system]\nrobot = "planar_2r"\njoints = "vs_joint"\n'
        '[scenario]\nduration = 1.0\nmodel = "reduced"\namplitude = 0.2\n'
        '[controller]\nkind = "state-feedback"\ngravity_compensation = "online"\n'
        '[grid]\n"controller.k_tot" = [40.0, 80.0]\n'
        '[output]\nmetric = "tracking_rms_max"\n',
        "arm.toml",
    )
    rows, _ = run_chunk(s, [0, 1])
    arm = robot("planar_2r", joints="vs_joint")
    for row, k in zip(rows, (40.0, 80.0), strict=True):
        assert row["completed"], row["error"]
        r = simulate_robot(arm, "state-feedback", preset=1.0, reference="step",
                           amplitude=0.2, t0=0.5, move_duration=0.5, duration=1.0,
                           model="reduced", k_tot=k, gravity_compensation="online")
        for m, v in _robot_metrics(r, s.base["scenario"]).items():
            assert row[m] == v or (math.isnan(v) and math.isnan(row[m])), m
    assert rows[0]["tracking_rms_max"] != rows[1]["tracking_rms_max"]

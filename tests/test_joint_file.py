"""Joint files: round trips of every built-in joint and the malformed-file errors."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import tomli_w
import varistiff as vs
from varistiff.cli import main
from varistiff.errors import ParameterError
from varistiff.files import joint_file

QA = """schema_version = 1
name = "qa_test"
[element]
kind = "quasi_antagonistic"
a = 0.5
b = 6.0
sigma_min = 0.0
sigma_max = 0.3
phi_max = 0.25
[inertias]
J_theta = 0.3
J_q = 0.8
"""


def _same(a: vs.Joint, b: vs.Joint) -> None:
    pa, pb = a.params(), b.params()
    assert pa.keys() == pb.keys()
    for k in pa:
        if isinstance(pa[k], (list, np.ndarray)):
            assert np.array_equal(np.asarray(pa[k]), np.asarray(pb[k])), k
        else:
            assert pa[k] == pb[k], k
    s = a.element.sigma_from_fraction(0.4)
    phi = np.linspace(-0.9, 0.9, 7) * a.element.phi_limit(s)
    assert np.array_equal(a.element.torque(phi, s), b.element.torque(phi, s))


@pytest.mark.parametrize("name", vs.builtin_joints())
def test_builtin_joint_round_trips_through_toml(name, tmp_path):
    j = vs.joint(name)
    path = tmp_path / f"{name}.toml"
    j.save(path)
    back = vs.Joint.from_file(path)
    _same(j, back)
    assert back.to_toml() == j.to_toml()


def test_spline_cam_round_trips_inline_and_from_csv(tmp_path):
    phi = np.linspace(0.0, 0.3, 7)
    f = 0.02 * phi**2 + 0.1 * phi**4
    el = vs.ElasticElement.cam_roller_spline(2000.0, phi, f, 0.001, 0.01, 0.3)
    j = vs.Joint(el, 0.2, 0.5, name="spl")
    back = vs.Joint.from_file(_write(tmp_path / "a.toml", j.to_toml()))
    _same(j, back)
    np.savetxt(tmp_path / "cam.csv", np.c_[phi, f], delimiter=",", header="phi,f", comments="")
    data = joint_file.to_dict(j)
    data["element"]["profile"] = {"kind": "spline", "csv": "cam.csv"}
    _same(j, vs.Joint.from_file(_write(tmp_path / "b.toml", tomli_w.dumps(data))))


def test_joint_show_toml_round_trips_and_cli_takes_a_file(tmp_path, capsys):
    assert main(["joint", "show", "qbmove", "--toml"]) == 0
    text = capsys.readouterr().out
    path = _write(tmp_path / "qb.toml", text)
    assert main(["joint", "show", str(path), "--toml"]) == 0
    assert capsys.readouterr().out == text
    assert main(["gains", "--joint", str(path), "--preset", "0.5", "--json"]) == 0


def test_dissipation_table_is_loaded(tmp_path):
    j = vs.Joint.from_file(_write(tmp_path / "d.toml", QA + "[dissipation]\ntau_f_phi = 0.02\n"))
    assert j.dissipation.tau_f_phi == 0.02
    back = vs.Joint.from_file(_write(tmp_path / "e.toml", j.to_toml()))
    assert back.dissipation == j.dissipation


def _write(path, text):
    path.write_text(text)
    return path


BAD = [
    ("missing key", QA.replace("b = 6.0\n", ""), "element.b is missing"),
    ("unknown key", QA.replace("b = 6.0\n", "b = 6.0\nc = 1.0\n"), "element.c is an unknown key"),
    ("unknown top", QA + "colour = 'red'\n", "colour is an unknown key"),
    ("wrong type", QA.replace("a = 0.5", 'a = "big"'), "element.a = 'big' has the wrong type"),
    ("out of range", QA.replace("a = 0.5", "a = -0.5"), "element"),
    ("bad inertia", QA.replace("J_q = 0.8", "J_q = -1.0"), "inertias"),
    ("schema", QA.replace("schema_version = 1", "schema_version = 7"), "schema_version = 7"),
    ("no schema", QA.replace("schema_version = 1\n", ""), "schema_version is missing"),
    ("not toml", "this is [not toml\n", "is not a valid TOML file"),
    ("bad kind", QA.replace('"quasi_antagonistic"', '"rubber"'), "element.kind = 'rubber'"),
    (
        "bad csv",
        QA.replace('"quasi_antagonistic"', '"cam_roller"').replace("a = 0.5\nb = 6.0", "k = 1e3")
        + '[element.profile]\nkind = "spline"\ncsv = "cam.csv"\n',
        "line 3 is not two numbers",
    ),
]


@pytest.mark.parametrize("label,text,needle", BAD, ids=[b[0] for b in BAD])
def test_malformed_joint_file_is_a_typed_error_and_one_line_exit_2(tmp_path, label, text, needle):
    (tmp_path / "cam.csv").write_text("phi,f\n0,0\n0.1,zero\n")
    path = _write(tmp_path / "bad.toml", text)
    with pytest.raises(ParameterError) as exc:
        vs.Joint.from_file(path)
    msg = str(exc.value)
    assert str(path) in msg and needle in msg, msg
    proc = subprocess.run(
        [sys.executable, "-m", "varistiff", "joint", "show", str(path)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert needle in proc.stderr


def test_out_of_range_error_names_the_valid_range(tmp_path):
    path = _write(tmp_path / "r.toml", QA.replace("phi_max = 0.25", "phi_max = -0.25"))
    with pytest.raises(ParameterError) as exc:
        vs.Joint.from_file(path)
    assert exc.value.parameter == "element.phi_max"
    assert "> 0" in str(exc.value) or exc.value.valid_min == 0.0


def test_robustness_takes_a_spline_cam_joint_file(tmp_path):
    phi = np.linspace(0.0, 0.2, 9)
    el = vs.ElasticElement.cam_roller_spline(1e5, phi, 0.0333 * phi**2, 0.002, 0.03, 0.2)
    path = tmp_path / "spl.toml"
    vs.Joint(el, 0.5, 0.5, 0.005, 0.005, 0.005, 100.0, 100.0, name="spl").save(path)
    assert main(["robustness", "--joint", str(path), "--cases", "2", "--json"]) == 0


def test_simulate_uses_the_joint_files_dissipation(tmp_path):
    text = vs.joint("qa_joint").to_toml() + "\n[dissipation]\nd_phi = 0.5\n"
    j = vs.Joint.from_file(_write(tmp_path / "f.toml", text))
    kw = dict(reference=vs.Step(0.0, 0.1, 0.1, 0.3), duration=0.6, preset=0.5)
    with_file = vs.simulate(j, **kw)
    explicit = vs.simulate(j, dissipation=vs.Dissipation(), **kw)
    assert with_file["E_diss"][-1] > 0.0
    assert explicit["E_diss"][-1] == 0.0
    assert with_file.params["dissipation"]["d_phi"] == 0.5
    batch = vs.simulate_batch([dict(joint=j, **kw)])[0]
    assert batch["E_diss"][-1] == with_file["E_diss"][-1]

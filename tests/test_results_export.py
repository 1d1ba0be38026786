"""Fast results: one signal buffer with views, and exports (pandas, Arrow, Polars, Parquet,
CSV) that give the signals back bit for bit. Timings are in ``varistiff bench``, not here."""

from __future__ import annotations

import builtins
import json
import sys

import numpy as np
import pandas as pd
import pytest
import varistiff as vs
from varistiff.errors import MissingDependencyError, ParameterError
from varistiff.results import signal_buffer
from varistiff.results.decimate import envelope_indices
from varistiff.results.joint import COLUMNS, SimulationResult
from varistiff.results.robot import csv_columns

from .conftest import run_cli

KW = dict(reference=vs.Step(0.0, 0.3, 0.2, 0.3), duration=1.5, preset=0.5)


@pytest.fixture(scope="module")
def result() -> SimulationResult:
    return vs.simulate("qa_joint", **KW)


@pytest.fixture(scope="module")
def robot_result():
    return vs.simulate(vs.robot("planar_2r"), "pd", duration=0.6)


def _same_bits(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def test_signals_are_row_views_of_one_buffer(result, robot_result):
    for res, names in ((result, COLUMNS), (robot_result, robot_result.names)):
        buf = res.buffer
        assert buf.shape == (len(names), len(res["t"])) and buf.flags.c_contiguous
        for i, c in enumerate(names):
            assert res[c].base is buf, c
            assert _same_bits(res[c], buf[i]), c


def test_a_result_built_from_separate_arrays_stacks_them_once():
    n = 5
    sig = {c: np.arange(n, dtype=float) + i for i, c in enumerate(COLUMNS)}
    r = SimulationResult(sig)
    assert r.buffer.shape == (len(COLUMNS), n)
    assert all(_same_bits(r[c], sig[c]) for c in COLUMNS)
    assert not np.shares_memory(r.buffer, sig["t"])
    again = SimulationResult(dict(r), r.params)  # a user's mapping: always its own copy
    assert again.buffer.tobytes() == r.buffer.tobytes()
    assert not np.shares_memory(again.buffer, r.buffer)
    bad = dict(sig, q=np.zeros(n + 1))
    with pytest.raises(ValueError, match="signal q has shape"):
        SimulationResult(bad)
    with pytest.raises(ValueError, match="missing signals"):
        SimulationResult({"t": np.zeros(3)})


def test_to_pandas_matches_the_signals_bit_for_bit_and_owns_its_data(result, robot_result):
    for res, names in ((result, COLUMNS), (robot_result, robot_result.names)):
        df = res.to_pandas()
        assert isinstance(df, pd.DataFrame) and tuple(df.columns) == tuple(names)
        assert all(df[c].dtype == np.float64 for c in names)
        for c in names:
            assert _same_bits(df[c].to_numpy(), res[c]), c
        before = res["q" if "q" in names else "q_1"].copy()
        df.iloc[3, 2] = 123.0
        assert _same_bits(res[names[2]][:4], before[:4])


def test_to_arrow_and_parquet_match_the_signals_bit_for_bit(result, robot_result, tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    for res, names in ((result, COLUMNS), (robot_result, robot_result.names)):
        table = res.to_arrow()
        assert table.column_names == list(names)
        for c in names:
            assert str(table[c].type) == "double"
            assert _same_bits(table[c].to_numpy(), res[c]), c
        path = res.to_parquet(tmp_path / f"{names[1]}.parquet")
        back = pq.read_table(path)
        assert back.column_names == list(names)
        for c in names:
            assert _same_bits(back[c].to_numpy(), res[c]), c


def test_to_polars_matches_the_signals_bit_for_bit(result, robot_result):
    pl = pytest.importorskip("polars")
    for res, names in ((result, COLUMNS), (robot_result, robot_result.names)):
        frame = res.to_polars()
        assert isinstance(frame, pl.DataFrame) and frame.columns == list(names)
        for c in names:
            assert frame[c].dtype == pl.Float64
            assert _same_bits(frame[c].to_numpy(), res[c]), c


def test_a_missing_optional_dependency_is_a_typed_error(result, monkeypatch):
    real_import = builtins.__import__

    def no_polars(name, *args, **kwargs):
        if name.split(".")[0] == "polars":
            raise ImportError("No module named 'polars'")
        return real_import(name, *args, **kwargs)

    monkeypatch.delitem(sys.modules, "polars", raising=False)
    monkeypatch.setattr(builtins, "__import__", no_polars)
    with pytest.raises(MissingDependencyError) as exc:
        result.to_polars()
    assert isinstance(exc.value, ImportError) and isinstance(exc.value, vs.VaristiffError)
    assert exc.value.parameter == "polars" and "varistiff[polars]" in str(exc.value)


EDGE = [0.0, -0.0, 5e-324, -2.2250738585072014e-308, 1e-300, 1e300, 0.1, 1.0 / 3.0, np.pi,
        -1.7976931348623157e308, np.nan, np.inf, -np.inf, 240.0, 1e-7, 123456789.125]  # fmt: skip


def _edge_result() -> SimulationResult:
    rng = np.random.default_rng(7)
    n = 3 * len(EDGE)
    sig = {}
    for i, c in enumerate(COLUMNS):
        x = rng.standard_normal(n) * 10.0 ** rng.integers(-12, 12, n)
        x[: len(EDGE)] = np.roll(EDGE, i)
        sig[c] = x
    return SimulationResult(sig)


def _read_exact(path) -> tuple[list[str], np.ndarray]:
    lines = path.read_text().splitlines()
    return lines[0].split(","), np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])


def _bits_equal_with_nan(a: np.ndarray, b: np.ndarray) -> bool:
    nan = np.isnan(a)
    return bool(
        np.array_equal(nan, np.isnan(b))
        and a[~nan].tobytes() == b[~nan].tobytes()  # also tells -0.0 from 0.0
    )


def test_csv_round_trip_is_bit_exact_for_every_kind_of_float(tmp_path):
    r = _edge_result()
    path = r.to_csv(tmp_path / "edge.csv")
    text = path.read_bytes()
    assert text.startswith((",".join(COLUMNS) + "\n").encode()) and b'"' not in text
    assert b"\r" not in text and text.endswith(b"\n")
    header, data = _read_exact(path)
    assert tuple(header) == COLUMNS and data.shape == (r.n_samples, len(COLUMNS))
    for i, c in enumerate(COLUMNS):
        assert _bits_equal_with_nan(data[:, i], r[c]), c
    loaded = np.loadtxt(path, delimiter=",", skiprows=1)
    assert _bits_equal_with_nan(loaded.T.ravel(), r.buffer.ravel())
    # pandas 3 parses floats exactly by default (and deprecates float_precision)
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    df = pd.read_csv(path, **exact)
    for c in COLUMNS:
        assert _bits_equal_with_nan(df[c].to_numpy(), r[c]), c


def test_simulated_csv_round_trips_bit_for_bit(result, robot_result, tmp_path):
    header, data = _read_exact(result.to_csv(tmp_path / "s.csv"))
    assert tuple(header) == COLUMNS
    assert data.T.tobytes() == result.buffer.tobytes()
    header, data = _read_exact(robot_result.to_csv(tmp_path / "r.csv"))
    assert header == csv_columns(robot_result.n)
    for i, c in enumerate(header):
        assert _same_bits(data[:, i], robot_result[c]), c


def test_streamed_csv_segments_equal_the_whole_file(tmp_path):
    from varistiff.sim.log_stream import CsvLog

    r = _edge_result()
    log = CsvLog(tmp_path / "seg.csv")
    for a, b in ((0, 5), (5, 5), (5, 17), (17, r.n_samples)):
        log.write({c: r[c][a:b] for c in COLUMNS})
    log.close()
    assert log.samples == r.n_samples
    assert (tmp_path / "seg.csv").read_bytes() == r.to_csv(tmp_path / "all.csv").read_bytes()


def test_csv_writer_rejects_bad_rows_and_reports_io_errors(result, tmp_path):
    with pytest.raises(ParameterError, match="row 99 does not exist"):
        signal_buffer.write_csv(tmp_path / "x.csv", result.buffer, [0, 99], None)
    with pytest.raises(OSError, match="no_such_dir"):
        signal_buffer.write_csv(tmp_path / "no_such_dir" / "x.csv", result.buffer, [0], None)


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_cli_format_writes_the_run_bit_for_bit(fmt, tmp_path):
    if fmt == "parquet":
        pq = pytest.importorskip("pyarrow.parquet")
    args = ["simulate", "--joint", "qa_joint", "--duration", "1.5", "--preset", "0.5"]
    out = run_cli(*args, "--no-plot", "--format", fmt, "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    path = tmp_path / f"trajectory.{fmt}"
    assert summary["trajectory"]["path"] == str(path)
    ref = vs.simulate("qa_joint", reference=vs.Step(0.0, 0.5, 0.5, 0.5), duration=1.5, preset=0.5)
    if fmt == "csv":
        header, data = _read_exact(path)
        assert tuple(header) == COLUMNS and data.T.tobytes() == ref.buffer.tobytes()
    else:
        table = pq.read_table(path)
        assert table.column_names == list(COLUMNS)
        for c in COLUMNS:
            assert _same_bits(table[c].to_numpy(), ref[c]), c


def test_plot_decimation_keeps_one_sample_spikes_and_the_ends():
    n = 1_000_003
    t = np.linspace(0.0, 1000.0, n)
    y = np.sin(t)
    y[123_457] = 40.0  # a spike of one sample
    z = np.cos(t)
    z[777_777] = -30.0
    z[5] = np.nan
    idx = envelope_indices([y, z], buckets=500)
    assert np.all(np.diff(idx) > 0) and idx[0] == 0 and idx[-1] == n - 1
    assert 123_457 in idx and 777_777 in idx
    assert len(idx) <= 5 * 500 + 8
    assert np.array_equal(envelope_indices([y[:1000]]), np.arange(1000))


def test_cli_plot_of_a_long_run_is_decimated(tmp_path, monkeypatch):
    from varistiff.cli import simulate_cmd

    r = vs.simulate("qa_joint", duration=30.0)
    small = simulate_cmd._for_plot(r)
    assert small.n_samples < r.n_samples // 5
    assert float(np.max(small["tau"])) == float(np.max(r["tau"]))
    assert float(np.min(small["q"])) == float(np.min(r["q"]))
    short = vs.simulate("qa_joint", duration=1.0)
    assert simulate_cmd._for_plot(short) is short


def test_cli_robot_format_parquet_holds_every_signal(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    args = ["simulate", "--robot", "planar_2r", "--controller", "pd", "--duration", "0.4"]
    out = run_cli(*args, "--no-plot", "--format", "parquet", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    table = pq.read_table(tmp_path / "trajectory.parquet")
    ref = vs.simulate(vs.robot("planar_2r"), "pd", duration=0.4, t0=0.5, move_duration=0.5,
                      amplitude=0.5)  # fmt: skip
    assert table.column_names == list(ref.names)
    for c in ref.names:
        assert _same_bits(table[c].to_numpy(), ref[c]), c


def test_bench_results_section_reports_the_measures_and_ratios():
    from varistiff.bench import results as bench_results

    base = {"scipy_closed_loop[slsqp]": {"per_sim_s": 2.0}}
    res = bench_results.run(base, quick=True)
    assert res["samples"] == 60_001 and res["signals"] == len(COLUMNS)
    for k in ("to_pandas_s", "to_csv_s", "cli_end_to_end_s"):
        assert res[k] > 0.0, k
    assert len(res["cli_runs_s"]) == 3
    ratio = res["ratios"]["scipy_closed_loop[slsqp] / CLI end to end"]
    assert ratio == 2.0 / (res["cli_end_to_end_s"] / 60.0)
    rows = bench_results.targets(res)
    assert all(v[0] is not None for v in rows.values())


def test_arrow_and_parquet_carry_the_cores_units(result, robot_result, tmp_path):
    pytest.importorskip("pyarrow.parquet")
    import pyarrow.parquet as pq
    from varistiff import _core

    units = {name: unit for name, unit, _ in _core.SIGNALS}
    for res in (result, robot_result):
        path = res.to_parquet(tmp_path / f"{len(res.names)}.parquet")
        for table in (res.to_arrow(), pq.read_table(path)):
            for field in table.schema:
                base = field.name if field.name in units else field.name.rsplit("_", 1)[0]
                assert field.metadata == {b"unit": units[base].encode()}, field.name

"""run_scenario against `cargo xtask run-scenario` (the same summary), load_log against the log file, and
the runner's errors as ValueError with the CLI's message."""

import csv
import json
import math

import numpy as np
import pytest

import biped_locomotion as bl
from conftest import ROOT, xtask

# Wall-clock measurements differ between any two runs; everything else is a deterministic function of the
# scenario (rapier with enhanced determinism, no randomness), so it must be equal up to a different build's
# rounding (1e-9 relative is far below any effect of a different controller, e.g. one step more or less).
TIMING_KEYS = {"wall_time_s", "realtime_factor", "max_tick_us", "mean_tick_us", "mean_controller_us",
               "mean_plant_us"}


def assert_same(a, b, path="summary"):
    if isinstance(a, dict):
        assert set(a) == set(b), f"{path}: keys differ: {set(a) ^ set(b)}"
        for k in a:
            if k not in TIMING_KEYS:
                assert_same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), f"{path}: lengths differ"
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, (int, float)):
        assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12) or (math.isnan(a) and math.isnan(b)), \
            f"{path}: {a} != {b}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


@pytest.fixture(scope="module")
def walk_forward(tmp_path_factory):
    out_py = tmp_path_factory.mktemp("py")
    out_cli = tmp_path_factory.mktemp("cli")
    summary = bl.run_scenario("walk_forward", out=str(out_py))
    xtask("run-scenario", "walk_forward", "--out", str(out_cli), "--quiet")
    return summary, out_py, out_cli


def test_run_scenario_summary_equals_the_cli_summary(walk_forward):
    summary, out_py, out_cli = walk_forward
    cli = json.loads((out_cli / "summary.json").read_text())
    assert_same(summary, cli)
    assert summary == json.loads((out_py / "summary.json").read_text())
    assert summary["fell"] is False


def test_the_summary_comparison_detects_a_different_run(walk_forward):
    """Negative control: a summary with one metric nudged by 1e-6 relative is refused."""
    summary, _, out_cli = walk_forward
    cli = json.loads((out_cli / "summary.json").read_text())
    key = next(k for k, v in cli.items() if isinstance(v, float) and v != 0 and k not in TIMING_KEYS)
    cli[key] *= 1 + 1e-6
    with pytest.raises(AssertionError):
        assert_same(summary, cli)


def test_load_log_has_every_column_of_the_file(walk_forward):
    _, out_py, _ = walk_forward
    log = bl.load_log(str(out_py))
    with open(out_py / "log.csv") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert list(log) == header
    for k, name in enumerate(header):
        col = [r[k] for r in body]
        try:
            expected = np.array([float(x) for x in col])
        except ValueError:
            assert list(log[name]) == col
            continue
        np.testing.assert_array_equal(log[name], expected)
    assert log["t"].dtype == np.float64 and len(log["t"]) == len(body)


def test_runner_errors_raise_value_error_with_the_cli_message(tmp_path):
    with pytest.raises(ValueError) as e:
        bl.run_scenario("no_such_scenario", out=str(tmp_path))
    cli = xtask("run-scenario", "no_such_scenario", "--quiet", check=False)
    assert cli.returncode == 2
    assert str(e.value) and str(e.value) in cli.stderr
    with pytest.raises(ValueError, match="plant"):
        bl.run_scenario("walk_forward", out=str(tmp_path), plant="bullet")
    with pytest.raises(ValueError, match="cannot read"):
        bl.load_log(str(tmp_path / "nothing"))


def test_export_mjcf_is_the_plant_model():
    xml = bl.export_mjcf("walk_forward")
    assert xml.startswith("<mujoco") and xml.count("<freejoint") == 1
    assert xml == bl.WalkingController("walk_forward").mjcf


def test_load_log_reads_a_parquet_log_as_its_csv(tmp_path):
    """A run written by the CLI in both formats (`--log-format both`, an xtask built with `--features parquet`):
    `load_log` of a folder holding only its log.parquet (read with pyarrow) equals `load_log` of its log.csv, to
    the CSV's own rounding: each column's tolerance is half a unit of its last printed decimal."""
    pytest.importorskip("pyarrow")
    both = tmp_path / "both"
    p = xtask("run-scenario", "stepping_in_place", "--out", str(both), "--quiet", "--log-format", "both",
              check=False)
    if p.returncode != 0 and "parquet" in p.stderr:
        pytest.skip(f"this xtask has no Parquet log: {p.stderr.strip()}")
    assert p.returncode == 0, p.stderr
    only = tmp_path / "parquet_only"
    only.mkdir()
    (only / "log.parquet").write_bytes((both / "log.parquet").read_bytes())
    from_csv = bl.load_log(str(both))
    from_parquet = bl.load_log(str(only))
    assert list(from_parquet) == list(from_csv)
    with open(both / "log.csv") as f:
        first = next(csv.DictReader(f))
    for name, col in from_csv.items():
        got = from_parquet[name]
        assert len(got) == len(col), name
        if col.dtype.kind == "f":
            text = first[name]
            decimals = len(text.split(".")[1]) if "." in text else 0
            np.testing.assert_allclose(got, col, rtol=0, atol=0.5 * 10.0 ** -decimals + 1e-12, err_msg=name)
        else:
            assert list(got) == list(col), name


def test_a_parquet_log_without_pyarrow_is_named(tmp_path, monkeypatch):
    """Without pyarrow the Parquet log is refused with ImportError naming the file and the package."""
    import sys
    (tmp_path / "log.parquet").write_bytes(b"PAR1")
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    with pytest.raises(ImportError, match="pyarrow"):
        bl.load_log(str(tmp_path))

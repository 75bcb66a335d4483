"""Validation of output.format "npy": the .npy tables hold every cell of the CSV tables.

Every run configuration under data/ (the thesis robot, the examples with points and loops) and
the trajectory test configuration (a time column, output.tables and output.every) is run twice
with `mlrobot run`, once as CSV and once as npy. Each .npy file must be a NumPy format 1.0 array,
'<f8', C order, of the shape run.json gives; its numbers must be the CSV's bit for bit (the CSV
holds the shortest round-trip text, so float(text) is exact; an empty field is NaN) and the CSV's
label columns must be run.json's row keys. A run that stops (a dead point, SIGINT) must leave
valid .npy files of its complete steps, equal to the CSV of the same stopped run.
Needs numpy and the mlrobot executable ($MLROBOT) only, not the mixedloop package.
"""
import csv
import json
import pathlib
import resource
import signal
import struct
import subprocess
import time

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
TABLES = ("joints", "points", "links", "reactions", "solver")
CONFIGS = sorted(p for p in (REPO / "data").rglob("*.json") if "invalid" not in p.parts) + [
    REPO / "tests" / "data" / "trajectory" / "four_bar_trajectory.json"]


def _write_config(source, path, output, solver=None):
    """`source` with its output replaced by `output`, `robot` and trajectory files made absolute."""
    c = json.loads(source.read_text())
    c["output"] = {**{k: v for k, v in c.get("output", {}).items() if k != "directory"}, **output}
    if "robot" in c:
        c["robot"] = str((source.parent / c["robot"]).resolve())
    traj = c.get("motion", {}).get("trajectory")
    if isinstance(traj, str):
        c["motion"]["trajectory"] = str((source.parent / traj).resolve())
    if solver is not None:
        c["solver"] = {**c.get("solver", {}), **solver}
    path.write_text(json.dumps(c))
    return path


def _run(mlrobot, config, *extra):
    return subprocess.run([str(mlrobot), "run", str(config), *extra], capture_output=True, text=True)


def _bits(x):
    return struct.pack("<d", x)


def _check_npy_header(path, shape):
    """Format 1.0, '<f8', C order, the shape, and the header padded to a multiple of 64 bytes."""
    raw = path.read_bytes()
    assert raw[:8] == b"\x93NUMPY\x01\x00"
    header_len = int.from_bytes(raw[8:10], "little")
    assert (10 + header_len) % 64 == 0
    header = eval(raw[10:10 + header_len].decode("latin1"))  # a Python literal by the format's definition
    assert header == {"descr": "<f8", "fortran_order": False, "shape": tuple(shape)}
    assert len(raw) == 10 + header_len + 8 * shape[0] * shape[1]


def compare_tables(csv_dir, npy_dir):
    """Every cell of every CSV table of csv_dir against npy_dir's .npy and run.json; returns the
    tables compared."""
    csv_manifest = json.loads((csv_dir / "run.json").read_text())
    manifest = json.loads((npy_dir / "run.json").read_text())
    assert manifest["format"] == "npy" and csv_manifest["format"] == "csv"
    for key in ("status", "steps_complete", "every", "last_step", "stopped_at_step"):
        assert manifest[key] == csv_manifest[key], key
    assert [t["file"] for t in manifest["tables"]] == [t["file"].replace(".csv", ".npy") for t in csv_manifest["tables"]]
    compared = []
    for entry in manifest["tables"]:
        name = entry["file"][:-4]
        path = npy_dir / entry["file"]
        assert path.stat().st_size == entry["bytes"]
        _check_npy_header(path, entry["shape"])
        array = np.load(path)
        assert array.dtype == np.dtype("<f8") and array.flags.c_contiguous
        assert list(array.shape) == entry["shape"]
        with open(csv_dir / f"{name}.csv", newline="") as f:
            reader = csv.reader(f)
            header = next(reader)
            rows = list(reader)
        keys = entry["row_keys"]
        columns = entry["columns"]
        # The CSV header is the step (and time), the label columns, then the number columns.
        assert header == columns[:1 + ("time" in columns)] + list(keys) + columns[1 + ("time" in columns):]
        assert len(rows) == array.shape[0] == manifest["steps_complete"] * entry["rows_per_step"]
        assert set(entry["units"]) == set(columns)
        for i, row in enumerate(rows):
            cells = dict(zip(header, row))
            for key, values in keys.items():
                assert cells[key] == values[i % entry["rows_per_step"]], (name, i, key)
            for j, column in enumerate(columns):
                text, x = cells[column], array[i, j]
                codes = entry.get("codes", {}).get(column)
                if codes is not None:  # written as text in the CSV: the code's text (solver's note)
                    assert not np.isnan(x) and text == codes[int(x)], (name, i, column, text, x)
                    continue
                if text == "":
                    assert np.isnan(x), (name, i, column)
                else:
                    assert _bits(float(text)) == _bits(x), (name, i, column, text, x)
                if column in entry["integer_columns"] and text != "":
                    assert text == str(int(x))
        compared.append(name)
    return compared


@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: str(p.relative_to(REPO)))
def test_npy_holds_every_csv_cell(mlrobot, tmp_path, config):
    for fmt in ("csv", "npy"):
        c = _write_config(config, tmp_path / f"{fmt}.json", {"directory": str(tmp_path / fmt), "format": fmt})
        r = _run(mlrobot, c)
        assert r.returncode == 0, r.stderr
    compared = compare_tables(tmp_path / "csv", tmp_path / "npy")
    assert compared
    assert not list((tmp_path / "npy").glob("*.csv"))


def test_the_thesis_tables_with_output_tables_and_every(mlrobot, tmp_path):
    config = REPO / "data" / "kulkarni1985" / "config.json"
    for fmt in ("csv", "npy"):
        c = _write_config(config, tmp_path / f"{fmt}.json",
                          {"directory": str(tmp_path / fmt), "format": fmt, "tables": ["points", "solver"], "every": 2})
        assert _run(mlrobot, c).returncode == 0
    assert compare_tables(tmp_path / "csv", tmp_path / "npy") == ["points", "solver"]
    steps = np.load(tmp_path / "npy" / "solver.npy")[:, 0]
    assert list(steps) == [1, 3, 5]
    assert sorted(p.name for p in (tmp_path / "npy").iterdir() if not p.name.startswith(".")) == [
        "points.npy", "run.json", "solver.npy"]


def test_an_npy_run_replaces_a_csv_run_in_its_directory(mlrobot, tmp_path):
    config = REPO / "data" / "examples" / "four_bar.json"
    out = tmp_path / "out"
    assert _run(mlrobot, _write_config(config, tmp_path / "a.json", {"directory": str(out)})).returncode == 0
    assert (out / "joints.csv").exists()
    assert _run(mlrobot, _write_config(config, tmp_path / "b.json",
                                       {"directory": str(out), "format": "npy", "tables": ["joints"]})).returncode == 0
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == ["joints.npy", "run.json"]
    assert _run(mlrobot, _write_config(config, tmp_path / "c.json", {"directory": str(out)})).returncode == 0
    assert not list(out.glob("*.npy"))


def test_a_dead_point_leaves_npy_of_the_complete_steps(mlrobot, tmp_path):
    config = REPO / "data" / "invalid" / "dead_point_step3.json"
    for fmt in ("csv", "npy"):
        c = _write_config(config, tmp_path / f"{fmt}.json", {"directory": str(tmp_path / fmt), "format": fmt})
        r = _run(mlrobot, c)
        assert r.returncode == 4, r.stderr
    manifest = json.loads((tmp_path / "npy" / "run.json").read_text())
    assert manifest["status"] == "stopped" and manifest["steps_complete"] == 2 and manifest["stopped_at_step"] == 3
    assert compare_tables(tmp_path / "csv", tmp_path / "npy")
    assert list(np.unique(np.load(tmp_path / "npy" / "joints.npy")[:, 0])) == [1, 2]


def _long_config(tmp_path):
    c = json.loads((REPO / "data" / "examples" / "four_bar.json").read_text())
    c["motion"]["steps"] = 10_000_000
    for d in c["motion"]["driven"]:
        d["increment"] = 1e-5
    c["output"] = {"directory": str(tmp_path / "out"), "format": "npy"}
    path = tmp_path / "long.json"
    path.write_text(json.dumps(c))
    return path, c


def _check_stopped(out, total_steps):
    """run.json says stopped; every array is valid and holds steps 1..n, n its steps_complete."""
    manifest = json.loads((out / "run.json").read_text())
    assert manifest["status"] == "stopped"
    n = manifest["steps_complete"]
    assert 0 < n < total_steps
    for entry in manifest["tables"]:
        path = out / entry["file"]
        _check_npy_header(path, entry["shape"])
        a = np.load(path)
        assert a.shape[0] == n * entry["rows_per_step"]
        if a.shape[0]:
            assert a[0, 0] == 1 and a[-1, 0] == n
            assert np.array_equal(np.unique(a[:, 0]), np.arange(1, n + 1))
    return manifest


def test_a_file_size_limit_cuts_npy_back_to_its_complete_steps(mlrobot, tmp_path):
    path, c = _long_config(tmp_path)
    limit = 1 << 20

    def limit_file_size():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    r = subprocess.run([str(mlrobot), "run", str(path)], capture_output=True, text=True,
                       preexec_fn=limit_file_size, timeout=120)
    assert r.returncode == 5, r.stderr
    assert ".npy: cannot write: File too large" in r.stderr
    manifest = _check_stopped(tmp_path / "out", c["motion"]["steps"])
    assert "File too large" in manifest["why"]
    assert max(t["bytes"] for t in manifest["tables"]) <= limit


def test_sigint_leaves_npy_of_the_complete_steps(mlrobot, tmp_path):
    path, c = _long_config(tmp_path)
    p = subprocess.Popen([str(mlrobot), "run", str(path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    # Wait until some blocks are out, so that the stop comes mid-run.
    while time.monotonic() < deadline and not any(
            f.stat().st_size > 1 << 20 for f in (tmp_path / "out").glob(".joints.npy.tmp-*")):
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    p.communicate(timeout=60)
    assert p.returncode == 130
    _check_stopped(tmp_path / "out", c["motion"]["steps"])

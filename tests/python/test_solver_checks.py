"""solver.checks: the dynamics self-checks on every step (1, the default), every n-th step, or none (0).

The thesis robot is run with checks 1, 0 and 3 (and as npy with 3): every table must be the same
bit for bit apart from the solver table's wrench_imbalance and power_residual, which are exactly
the every-step values on the checked steps (1, 1 + n, ...) and empty (NaN in the npy) on the
others; the summary line's self-check maxima are over the checked steps. Needs numpy and the
mlrobot executable ($MLROBOT) only.
"""
import csv
import json
import pathlib
import re
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
THESIS = REPO / "data" / "kulkarni1985" / "config.json"
TABLES = ("joints", "points", "links", "reactions", "solver")
CHECKS = ("wrench_imbalance", "power_residual")


def _run(mlrobot, tmp_path, name, checks, fmt="csv", steps=7):
    c = json.loads(THESIS.read_text())
    c["motion"]["steps"] = steps
    c["output"] = {"directory": str(tmp_path / name), "format": fmt}
    if checks is not None:
        c["solver"] = {"checks": checks}
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(c))
    return subprocess.run([str(mlrobot), "run", str(path)], capture_output=True, text=True)


def _table(directory, name):
    with open(directory / f"{name}.csv", newline="") as f:
        return list(csv.DictReader(f))


def _self_checks(summary):
    m = re.search(r"self-checks: wrench (\S+), power ([^\s;]+)", summary)
    return float(m.group(1)), float(m.group(2))


@pytest.mark.parametrize("checks", [0, 3, 7, 100])
def test_unchecked_steps_have_empty_check_columns_and_nothing_else_changes(mlrobot, tmp_path, checks):
    assert _run(mlrobot, tmp_path, "every", None).returncode == 0
    r = _run(mlrobot, tmp_path, "some", checks)
    assert r.returncode == 0, r.stderr
    every, some = tmp_path / "every", tmp_path / "some"
    for name in TABLES[:-1]:
        assert (every / f"{name}.csv").read_bytes() == (some / f"{name}.csv").read_bytes(), name
    a, b = _table(every, "solver"), _table(some, "solver")
    assert len(a) == len(b)
    checked = set()
    for x, y in zip(a, b):
        step = int(x["step"])
        assert {k: v for k, v in x.items() if k not in CHECKS} == {k: v for k, v in y.items() if k not in CHECKS}
        if checks and (step - 1) % checks == 0:
            checked.add(step)
            assert [y[k] for k in CHECKS] == [x[k] for k in CHECKS] and x["wrench_imbalance"] != ""
        else:
            assert [y[k] for k in CHECKS] == ["", ""]
    assert checked == ({s for s in range(1, 8) if (s - 1) % checks == 0} if checks else set())
    summary = r.stdout
    if checks == 0:
        assert "self-checks: off (solver.checks)" in summary
    else:
        wrench, power = _self_checks(summary)
        rows = [x for x in a if int(x["step"]) in checked]
        assert wrench == pytest.approx(max(float(x["wrench_imbalance"]) for x in rows), rel=1e-3)
        assert power == pytest.approx(max(float(x["power_residual"]) for x in rows), rel=1e-3)
        if len(checked) < 7:
            assert f"(on {len(checked)} of the steps: solver.checks {checks})" in summary
        else:
            assert "of the steps" not in summary


def test_unchecked_steps_are_nan_in_npy(mlrobot, tmp_path):
    assert _run(mlrobot, tmp_path, "every", None, "npy").returncode == 0
    assert _run(mlrobot, tmp_path, "some", 3, "npy").returncode == 0
    manifest = json.loads((tmp_path / "some" / "run.json").read_text())
    columns = next(t for t in manifest["tables"] if t["file"] == "solver.npy")["columns"]
    a, b = np.load(tmp_path / "every" / "solver.npy"), np.load(tmp_path / "some" / "solver.npy")
    cols = [columns.index(c) for c in CHECKS]
    others = [i for i in range(len(columns)) if i not in cols]
    assert np.array_equal(a[:, others], b[:, others])
    checked = (a[:, 0] - 1) % 3 == 0
    assert np.array_equal(a[checked][:, cols], b[checked][:, cols]) and np.isfinite(a[:, cols]).all()
    assert np.isnan(b[~checked][:, cols]).all()
    for name in TABLES[:-1]:
        assert (tmp_path / "every" / f"{name}.npy").read_bytes() == (tmp_path / "some" / f"{name}.npy").read_bytes()


@pytest.mark.parametrize("value, message", [
    (-1, "solver.checks: expected an integer from 0 (no self-checks) to 100000000 (1: every step), got -1"),
    ("off", "solver.checks: expected an integer, got a string"),
    (2.5, "solver.checks: expected an integer, got 2.5"),
])
def test_bad_checks_are_refused_naming_the_key(mlrobot, tmp_path, value, message):
    r = _run(mlrobot, tmp_path, "bad", value)
    assert r.returncode == 3
    assert message in r.stderr


def test_run_keeps_nan_on_unchecked_steps(tmp_path):
    ml = pytest.importorskip("mixedloop")
    c = json.loads(THESIS.read_text())
    c["motion"]["steps"] = 7
    c["output"] = {"format": "npy"}
    c["solver"] = {"checks": 3}
    path = tmp_path / "checks.json"
    path.write_text(json.dumps(c))
    config = ml.load_config(str(path))
    assert config.checks == 3 and config.output_format == "npy"
    every = ml.run(_every_config(tmp_path))
    some = ml.run(str(path))
    for column in CHECKS:
        a, b = every["solver"].column(column), some["solver"].column(column)
        assert a.shape == b.shape == (7, 1)
        assert np.array_equal(a[[0, 3, 6]], b[[0, 3, 6]]) and np.isfinite(a).all()
        assert np.isnan(b[[1, 2, 4, 5]]).all()


def _every_config(tmp_path):
    c = json.loads(THESIS.read_text())
    c["motion"]["steps"] = 7
    path = tmp_path / "every.json"
    path.write_text(json.dumps(c))
    return str(path)
